#!/usr/bin/env bash
# Installs the Debian packages cellsched needs (skipping those already there), then configures a
# Release build with Ninja in build/ and builds it. Safe to run any number of times.
#
# Options (for the optional tool paths; the default stays lean):
#   --fuzz       also install clang and libFuzzer (scripts/fuzz.sh)
#   --sanitize   also install the sanitizer runtimes of g++ and clang (scripts/test.sh --sanitize)
#   --lint       also install clang-tidy (scripts/lint.sh)
#   --mpi        also install Open MPI and build cellsched-mpi (-DCELLSCHED_MPI=ON: islands over
#                the ranks of an MPI job, docs/model.md §6b); scripts/test.sh asks for it
#   --no-build   install packages only; configure and build nothing
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${CELLSCHED_BUILD_DIR:-$root/build}"

packages=(cmake ninja-build g++ libeigen3-dev libtbb-dev libspdlog-dev nlohmann-json3-dev
          libcli11-dev libgtest-dev libbenchmark-dev libpagmo-dev python3)
# The schema test validates every example config with a real validator (tests/schema).
packages+=(python3-jsonschema)
# Installing and packaging (cmake/install.cmake, cmake/package.cmake and their tests): the man
# page (help2man), the .deb's computed Depends (dpkg-shlibdeps), the pkg-config consumer.
packages+=(help2man dpkg-dev pkgconf)
# `cellsched serve`: HTTP (cpp-httplib) and the job records (SQLite).
packages+=(libcpp-httplib-dev libsqlite3-dev)
# The HTML report (`cellsched report`): three.js, inlined at build time (cmake/report.cmake), and
# its browser tests (tests/browser): headless chromium driven by playwright-core under Node.js.
packages+=(libjs-three chromium)
command -v node >/dev/null || packages+=(nodejs)
command -v npm >/dev/null || packages+=(npm)
build=1
mpi=0
for arg in "$@"; do
  case "$arg" in
    --fuzz) packages+=(clang-14 libclang-rt-14-dev libfuzzer-14-dev) ;;
    --sanitize) packages+=(libasan8 libubsan1 libtsan2 clang-14 libclang-rt-14-dev) ;;
    --lint) packages+=(clang-14 clang-tidy-14) ;;
    --mpi) packages+=(libopenmpi-dev openmpi-bin) mpi=1 ;;
    --no-build) build=0 ;;
    *) echo "setup: unknown option $arg (known: --fuzz --sanitize --lint --mpi --no-build)" >&2; exit 2 ;;
  esac
done
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}" >&2
  sudo_cmd=""
  [ "$(id -u)" -eq 0 ] || sudo_cmd="sudo"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq "${missing[@]}" >/dev/null
fi
# playwright-core for the browser tests, exactly as tests/browser/package-lock.json pins it (it
# drives /usr/bin/chromium and downloads no browser).
browser_tests="$root/tests/browser"
if [ ! -d "$browser_tests/node_modules/playwright-core" ] ||
   [ "$browser_tests/package-lock.json" -nt "$browser_tests/node_modules/.package-lock.json" ]; then
  echo "setup: npm ci in tests/browser" >&2
  (cd "$browser_tests" && npm ci --no-audit --no-fund --loglevel=error >/dev/null)
fi
((build)) || exit 0

if [ ! -f "$build_dir/build.ninja" ]; then
  cmake -S "$root" -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release ${CELLSCHED_CMAKE_ARGS:-} >/dev/null
fi
if ((mpi)) && ! grep -q '^CELLSCHED_MPI:BOOL=ON' "$build_dir/CMakeCache.txt"; then
  cmake -S "$root" -B "$build_dir" -DCELLSCHED_MPI=ON >/dev/null
fi
# pipefail: the pipeline fails when the build does (grep finding no line is not a failure; the
# former `|| true; test "${PIPESTATUS[0]}"` read the status of `true` and let a failed build pass).
cmake --build "$build_dir" -- -j"$(nproc)" | { grep -v '^\[' || true; }
