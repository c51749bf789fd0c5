#!/usr/bin/env bash
# Sets everything up, builds, and runs the whole test suite with CTest. Arguments go to ctest.
#
#   scripts/test.sh --sanitize [CTEST ARGS…]
#     instead builds build-asan/ (AddressSanitizer + UndefinedBehaviorSanitizer) and runs the whole
#     suite there, then builds build-tsan/ (ThreadSanitizer) and runs the tests of the parallel code
#     (archipelago, islands, evaluator, collision checker, determinism). Any report fails.
#   scripts/test.sh --asan | --tsan [CTEST ARGS…]
#     only one of the two.
# Sanitizer builds are RelWithDebInfo at -O1 -g1 (line tables for the reports, quicker to build
# than -O2 -g); CELLSCHED_CMAKE_ARGS adds CMake arguments to every build this script configures.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${CELLSCHED_BUILD_DIR:-$root/build}"

run_asan=0 run_tsan=0
case "${1:-}" in
  --sanitize) run_asan=1 run_tsan=1 ;;
  --asan) run_asan=1 ;;
  --tsan) run_tsan=1 ;;
  *)
    # With cellsched-mpi and its tests (Mpi.*, real mpirun jobs of 1–3 ranks).
    "$root/scripts/setup.sh" --mpi
    cd "$build_dir"
    ctest --output-on-failure -j"$(nproc)" "$@"
    exit
    ;;
esac
shift

asan_dir="${CELLSCHED_ASAN_BUILD_DIR:-$root/build-asan}"
tsan_dir="${CELLSCHED_TSAN_BUILD_DIR:-$root/build-tsan}"
# The ThreadSanitizer run: its tests (a ctest -R regex over Suite.Test names: the archipelago and
# islands, the batch evaluator and collision checker, the parallel exact solver, and solve's
# byte-identical results over thread counts) and the test programs that hold them.
tsan_tests='^(Archipelago|Island|BatchEvaluator|CollisionChecker|LinkPairDistances|Exact|HeldKarp|Checkpoint|MultiExact|MultiRelaxed)\.|^SolveCli\.(ByteIdentical|Memetic)|^ManyRobots\.BothPresets'
tsan_programs='^test_(archipelago|collision|exact|exact_multi|many_robots|solve_cli|checkpoint)$'

"$root/scripts/setup.sh" --sanitize --no-build

# The ASan build uses clang when there is one, so that it is also the clang -Wall -Wextra
# -Wpedantic build of everything; the TSan build uses g++. CELLSCHED_ASAN_CXX / CELLSCHED_TSAN_CXX
# choose others.
asan_cxx="${CELLSCHED_ASAN_CXX:-$(command -v clang++-14 || command -v clang++ || echo g++)}"
tsan_cxx="${CELLSCHED_TSAN_CXX:-g++}"

# configure DIR SANITIZERS COMPILER: a RelWithDebInfo sanitizer build (benchmarks left out).
configure() {
  if [ ! -f "$1/build.ninja" ]; then
    cmake -S "$root" -B "$1" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCELLSCHED_SANITIZE="$2" \
          -DCMAKE_CXX_COMPILER="$3" \
          -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DCELLSCHED_BUILD_BENCH=OFF \
          ${CELLSCHED_CMAKE_ARGS:-} >/dev/null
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

# The sanitizers slow the code 3–15×: the two sampled-oracle sweeps run with fewer samples there
# (the full counts stay in the plain suite).
export CELLSCHED_COLLISION_SCHEDULES="${CELLSCHED_COLLISION_SCHEDULES:-90}"
export CELLSCHED_RT_SAMPLES="${CELLSCHED_RT_SAMPLES:-10000}"
# Leak checking stays on (ASan's default); UBSan is fatal via -fno-sanitize-recover at build time.
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:strict_string_checks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
# tsan.supp, where present, holds the suppressions of reports from outside our code (each justified).
tsan_options="halt_on_error=1:second_deadlock_stack=1"
[ ! -f "$root/tsan.supp" ] || tsan_options+=":suppressions=$root/tsan.supp"
export TSAN_OPTIONS="${TSAN_OPTIONS:-$tsan_options}"

if ((run_asan)); then
  start=$SECONDS
  echo "test.sh: AddressSanitizer + UndefinedBehaviorSanitizer build in $asan_dir" >&2
  configure "$asan_dir" "address,undefined" "$asan_cxx"
  build "$asan_dir"
  (cd "$asan_dir" && ctest --output-on-failure -j"$(nproc)" "$@")
  echo "test.sh: asan+ubsan build and run took $((SECONDS - start)) s" >&2
fi

if ((run_tsan)); then
  start=$SECONDS
  echo "test.sh: ThreadSanitizer build in $tsan_dir" >&2
  configure "$tsan_dir" "thread" "$tsan_cxx"
  mapfile -t programs < <(cd "$root/tests" && ls test_*.cpp | sed 's/\.cpp$//' |
                          grep -E "$tsan_programs" || true)
  if ((${#programs[@]} == 0)); then
    echo "test.sh: no test program matches $tsan_programs" >&2
    exit 1
  fi
  build "$tsan_dir" cellsched "${programs[@]}"
  (cd "$tsan_dir" && ctest --output-on-failure -j"$(nproc)" -R "$tsan_tests" "$@")
  echo "test.sh: tsan build and run took $((SECONDS - start)) s" >&2
fi
