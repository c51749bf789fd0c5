#!/usr/bin/env bash
# Sets everything up, builds, and runs the whole test suite with CTest. Arguments go to ctest.
#
#   scripts/test.sh --sanitize [CTEST ARGS…]
#     instead builds build-asan/ (AddressSanitizer + UndefinedBehaviorSanitizer, RelWithDebInfo) and
#     runs the whole suite there, then builds build-tsan/ (ThreadSanitizer) and runs the tests of
#     the parallel code (archipelago, islands, evaluator, collision checker). Any report fails.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${CELLSCHED_BUILD_DIR:-$root/build}"

if [ "${1:-}" != "--sanitize" ]; then
  "$root/scripts/setup.sh"
  cd "$build_dir"
  ctest --output-on-failure -j"$(nproc)" "$@"
  exit
fi
shift

asan_dir="${CELLSCHED_ASAN_BUILD_DIR:-$root/build-asan}"
tsan_dir="${CELLSCHED_TSAN_BUILD_DIR:-$root/build-tsan}"
# Test suites (GoogleTest suite names, a ctest -R regex) and test programs of the ThreadSanitizer run.
tsan_tests='^(Archipelago|Island|Evaluator|BatchEvaluator|Collision|Batch|Determinism)'
tsan_programs='^test_(archipelago|island|evaluator|collision|batch|determinism)[a-z_]*$'

"$root/scripts/setup.sh" --sanitize --no-build

# configure DIR SANITIZERS: a RelWithDebInfo sanitizer build (benchmarks left out).
configure() {
  if [ ! -f "$1/build.ninja" ]; then
    cmake -S "$root" -B "$1" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCELLSCHED_SANITIZE="$2" \
          -DCELLSCHED_BUILD_BENCH=OFF ${CELLSCHED_CMAKE_ARGS:-} >/dev/null
  fi
}
# build DIR [TARGETS…]
build() {
  local dir="$1" targets=()
  shift
  (($# == 0)) || targets=(--target "$@")
  # pipefail: the pipeline fails when the build does (grep finding no line is not a failure).
  cmake --build "$dir" "${targets[@]}" -- -j"$(nproc)" | { grep -v '^\[' || true; }
}

# Leak checking stays on (ASan's default); UBSan is fatal via -fno-sanitize-recover at build time.
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:strict_string_checks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
# tsan.supp, where present, holds the suppressions of reports from outside our code (each justified).
tsan_options="halt_on_error=1:second_deadlock_stack=1"
[ ! -f "$root/tsan.supp" ] || tsan_options+=":suppressions=$root/tsan.supp"
export TSAN_OPTIONS="${TSAN_OPTIONS:-$tsan_options}"

start=$SECONDS
echo "test.sh: AddressSanitizer + UndefinedBehaviorSanitizer build in $asan_dir" >&2
configure "$asan_dir" "address,undefined"
build "$asan_dir"
(cd "$asan_dir" && ctest --output-on-failure -j"$(nproc)" "$@")
echo "test.sh: asan+ubsan build and run took $((SECONDS - start)) s" >&2

start=$SECONDS
echo "test.sh: ThreadSanitizer build in $tsan_dir" >&2
configure "$tsan_dir" "thread"
mapfile -t programs < <(cd "$root/tests" && ls test_*.cpp | sed 's/\.cpp$//' |
                        grep -E "$tsan_programs" || true)
if ((${#programs[@]} == 0)); then
  echo "test.sh: no test program matches $tsan_programs" >&2
  exit 1
fi
build "$tsan_dir" cellsched "${programs[@]}"
(cd "$tsan_dir" && ctest --output-on-failure -j"$(nproc)" -R "$tsan_tests" "$@")
echo "test.sh: tsan build and run took $((SECONDS - start)) s" >&2
