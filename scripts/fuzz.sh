#!/usr/bin/env bash
# Fuzzes config and schedule parsing + validation with libFuzzer (fuzz/fuzz_*.cpp) under
# AddressSanitizer and UndefinedBehaviorSanitizer. Not part of CI.
#
#   scripts/fuzz.sh [SECONDS]     SECONDS per target, default 60
#
# Builds with clang in build-fuzz/ (CELLSCHED_FUZZ=ON), then runs each target from its seed corpus
# (configs/ and fuzz/corpus/<target>/); new inputs go to build-fuzz/corpus/<target>/, crashing
# inputs to build-fuzz/artifacts/. A crash makes the script fail: fix it, and copy the input to
# fuzz/regressions/<target>/ so that tests/test_hostile_input.cpp replays it from then on.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seconds="${1:-60}"
build_dir="${CELLSCHED_FUZZ_BUILD_DIR:-$root/build-fuzz}"
[[ "$seconds" =~ ^[0-9]+$ ]] || { echo "usage: scripts/fuzz.sh [SECONDS]" >&2; exit 2; }

"$root/scripts/setup.sh" --fuzz --no-build
if [ ! -f "$build_dir/build.ninja" ]; then
  cmake -S "$root" -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
        -DCMAKE_CXX_COMPILER=clang++-14 -DCELLSCHED_FUZZ=ON -DCELLSCHED_BUILD_TESTS=OFF \
        -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
        -DCELLSCHED_BUILD_BENCH=OFF >/dev/null
fi
# pipefail: the pipeline fails when the build does (grep finding no line is not a failure).
cmake --build "$build_dir" --target fuzz_config fuzz_schedule -- -j"$(nproc)" | { grep -v '^\[' || true; }

export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
failed=()
for target in config schedule; do
  corpus="$build_dir/corpus/$target"
  mkdir -p "$corpus" "$build_dir/artifacts"
  seeds=("$root/fuzz/corpus/$target" "$root/fuzz/regressions/$target")
  [ "$target" = config ] && seeds+=("$root/configs")
  existing=()
  for d in "${seeds[@]}"; do [ -d "$d" ] && existing+=("$d"); done
  log="$build_dir/fuzz_$target.log"
  echo "fuzz.sh: fuzz_$target for $seconds s (log: $log)" >&2
  status=0
  "$build_dir/fuzz/fuzz_$target" -max_total_time="$seconds" -max_len=16384 -timeout=10 \
      -rss_limit_mb=2048 -dict="$root/fuzz/json.dict" -print_final_stats=1 \
      -artifact_prefix="$build_dir/artifacts/$target-" "$corpus" "${existing[@]}" >"$log" 2>&1 ||
    status=$?
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  echo "fuzz.sh: fuzz_$target: exit $status, ${runs:-?} inputs run, corpus $(ls "$corpus" | wc -l) files" >&2
  if ((status != 0)); then
    grep -E "ERROR|SUMMARY|Test unit written|runtime error|uncaught" "$log" >&2 || tail -20 "$log" >&2
    failed+=("$target")
  fi
done
if ((${#failed[@]})); then
  echo "fuzz.sh: crashes in: ${failed[*]} (inputs in $build_dir/artifacts/)" >&2
  exit 1
fi
echo "fuzz.sh: no crash" >&2
