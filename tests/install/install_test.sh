#!/usr/bin/env bash
# CTest Install.FindPackageConsumer (cmake/install.cmake): installs the build into a temporary
# prefix, checks the layout, builds tests/install/consumer against it with find_package(cellsched)
# and once more with pkg-config, and checks that the consumer's cycle time of a schedule is the one
# the installed `cellsched evaluate` reports.
#
#   install_test.sh BUILD_DIR SOURCE_DIR VERSION
# Environment (set by CMake): CELLSCHED_CXX, CELLSCHED_CXX_LAUNCHER (may be empty),
# CELLSCHED_GENERATOR.
set -euo pipefail
build="$1" src="$2" version="$3"
tmp="$(mktemp -d "${TMPDIR:-/tmp}/cellsched-install.XXXXXX")"
trap 'rm -rf "$tmp"' EXIT
prefix="$tmp/prefix"
fail() { echo "install_test: $*" >&2; exit 1; }
start=$SECONDS

cmake --install "$build" --prefix "$prefix" >"$tmp/install.log" || { cat "$tmp/install.log"; exit 1; }

# Layout. The library directory is GNUInstallDirs' (lib, or lib/<multiarch> for prefix /usr).
lib="$(find "$prefix" -name 'libcellsched_core.so' -print -quit)"
[ -n "$lib" ] || fail "no libcellsched_core.so under $prefix"
libdir="$(dirname "$lib")"
soname="$(readelf -d "$lib" | sed -n 's/.*(SONAME).*\[\(.*\)\]/\1/p')"
[[ "$soname" == libcellsched_core.so.* ]] || fail "SONAME '$soname' is not libcellsched_core.so.N"
[ -f "$libdir/$soname" ] || fail "no $soname beside $lib"
[ -f "$libdir/libcellsched_core.so.$version" ] || fail "no libcellsched_core.so.$version"
for f in bin/cellsched include/cellsched/evaluator.hpp include/cellsched/io/config.hpp \
         share/cellsched/schema/cell.schema.json share/cellsched/configs/facing_pumas.json \
         share/doc/cellsched/README.md share/doc/cellsched/docs/model.md \
         share/man/man1/cellsched.1 share/bash-completion/completions/cellsched; do
  [ -f "$prefix/$f" ] || fail "not installed: $f"
done
[ -f "$libdir/cmake/cellsched/cellschedConfig.cmake" ] || fail "no cellschedConfig.cmake in $libdir/cmake"
[ -f "$libdir/cmake/cellsched/cellschedConfigVersion.cmake" ] || fail "no config version file"
[ -f "$libdir/pkgconfig/cellsched.pc" ] || fail "no cellsched.pc in $libdir/pkgconfig"
grep -q '^\.TH CELLSCHED "\?1' "$prefix/share/man/man1/cellsched.1" || fail "cellsched.1 has no .TH line"
grep -q '^\.SS "cellsched evaluate"' "$prefix/share/man/man1/cellsched.1" ||
  fail "cellsched.1 does not describe the evaluate subcommand"
bash -n "$prefix/share/bash-completion/completions/cellsched" || fail "completion is not valid bash"

# loads_installed_lib BINARY: the libcellsched_core that BINARY loads (no LD_LIBRARY_PATH) is
# the installed one.
loads_installed_lib() {
  local path
  path="$(env -u LD_LIBRARY_PATH ldd "$1" | sed -n 's/.*libcellsched_core[^ ]* => \([^ ]*\) .*/\1/p')"
  [ -n "$path" ] && [ "$(dirname "$(readlink -f "$path")")" = "$(readlink -f "$libdir")" ] ||
    fail "$1 loads libcellsched_core from '${path:-nowhere}', not from $libdir"
}

# The installed program runs from the prefix, on the installed library, with no LD_LIBRARY_PATH.
cli="$prefix/bin/cellsched"
[ "$(env -u LD_LIBRARY_PATH "$cli" --version)" = "cellsched $version" ] || fail "installed --version"
loads_installed_lib "$cli"

# A schedule of an installed example cell, and its cycle time as `cellsched evaluate` reports it.
config="$prefix/share/cellsched/configs/facing_pumas.json"
"$cli" two-phase "$config" --out "$tmp/schedule.json" 2>"$tmp/two_phase.log" ||
  { cat "$tmp/two_phase.log"; fail "cellsched two-phase failed"; }
expected="$("$cli" evaluate "$config" "$tmp/schedule.json" | sed -n 's/^  "cycle_time_s": \([^,]*\),\{0,1\}$/\1/p')"
[ -n "$expected" ] || fail "no top-level cycle_time_s in the output of cellsched evaluate"

# same NAME GOT: the consumer's number equals evaluate's (both parsed as doubles).
same() {
  awk -v a="$2" -v b="$expected" 'BEGIN { exit !(a + 0 == b + 0 && a != "") }' ||
    fail "$1 prints cycle time '$2', cellsched evaluate '$expected'"
}
launcher=()
if [ -n "${CELLSCHED_CXX_LAUNCHER:-}" ]; then
  launcher=("$CELLSCHED_CXX_LAUNCHER")
  export CCACHE_BASEDIR="$tmp"  # the prefix's headers hash alike from run to run
fi

# 1. find_package(cellsched 0.x CONFIG REQUIRED) with the prefix as the only way to find it.
consumer="$tmp/consumer"
cmake -S "$src/tests/install/consumer" -B "$consumer" -G "${CELLSCHED_GENERATOR:-Ninja}" \
      -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$prefix" \
      -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DCMAKE_FIND_USE_SYSTEM_PACKAGE_REGISTRY=OFF \
      ${CELLSCHED_CXX:+-DCMAKE_CXX_COMPILER="$CELLSCHED_CXX"} \
      ${CELLSCHED_CXX_LAUNCHER:+-DCMAKE_CXX_COMPILER_LAUNCHER="$CELLSCHED_CXX_LAUNCHER"} \
      >"$tmp/consumer_configure.log" 2>&1 || { cat "$tmp/consumer_configure.log"; fail "consumer configure"; }
grep -q "^cellsched_DIR:PATH=$libdir/cmake/cellsched$" "$consumer/CMakeCache.txt" ||
  fail "the consumer found cellsched elsewhere: $(grep '^cellsched_DIR' "$consumer/CMakeCache.txt")"
cmake --build "$consumer" >"$tmp/consumer_build.log" 2>&1 || { cat "$tmp/consumer_build.log"; fail "consumer build"; }
loads_installed_lib "$consumer/cycle_time"
same "the find_package consumer" "$(env -u LD_LIBRARY_PATH "$consumer/cycle_time" "$config" "$tmp/schedule.json")"

# 2. The same program built with the flags of cellsched.pc.
export PKG_CONFIG_PATH="$libdir/pkgconfig"
[ "$(pkg-config --modversion cellsched)" = "$version" ] || fail "pkg-config --modversion cellsched"
read -r -a pc_flags <<<"$(pkg-config --cflags --libs cellsched)"
"${launcher[@]}" "${CELLSCHED_CXX:-c++}" -std=c++20 -O1 "$src/tests/install/consumer/main.cpp" \
    "${pc_flags[@]}" -o "$tmp/cycle_time_pc" || fail "build with pkg-config flags: ${pc_flags[*]}"
same "the pkg-config consumer" "$(LD_LIBRARY_PATH="$libdir" "$tmp/cycle_time_pc" "$config" "$tmp/schedule.json")"

echo "install_test: installed, consumers built and agree with cellsched evaluate" \
     "(cycle time $expected s) in $((SECONDS - start)) s"
