#!/usr/bin/env bash
# CTest Package.DebRuntimeOnly (cmake/package.cmake): runs `cpack -G DEB` for the build, checks
# the .deb's name, contents and Depends (computed, no -dev package), unpacks it with dpkg-deb -x
# and runs the unpacked program with only its own library directory added (LD_LIBRARY_PATH):
# every other library it loads must come from a package that Depends names.
#
#   package_test.sh BUILD_DIR VERSION
set -euo pipefail
build="$1" version="$2"
tmp="$(mktemp -d "${TMPDIR:-/tmp}/cellsched-deb.XXXXXX")"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "package_test: $*" >&2; exit 1; }
start=$SECONDS
for tool in cpack dpkg-deb dpkg-shlibdeps ldd readelf; do
  command -v "$tool" >/dev/null || fail "$tool not found (scripts/setup.sh installs dpkg-dev)"
done

# The package goes to the temporary folder (-B), not into the build folder.
(cd "$build" && cpack -G DEB -B "$tmp/pkg") >"$tmp/cpack.log" 2>&1 || { cat "$tmp/cpack.log"; fail "cpack"; }
deb="$tmp/pkg/cellsched_${version}_$(dpkg --print-architecture).deb"
[ -f "$deb" ] || fail "no $(basename "$deb"); cpack wrote: $(ls "$tmp/pkg")"

# Depends: computed (it names TBB's runtime package), runtime packages only.
depends="$(dpkg-deb -f "$deb" Depends)"
echo "package_test: Depends: $depends"
grep -q 'libtbb' <<<"$depends" || fail "Depends does not name oneTBB's runtime package"
if grep -Eq '(^|[ ,])[^ ,(]*-dev([ ,(]|$)' <<<"$depends"; then fail "Depends names a -dev package"; fi
# The names Depends lists (alternatives split, versions and architectures dropped).
mapfile -t dep_names < <(tr ',|' '\n\n' <<<"$depends" | sed -E 's/\(.*\)//; s/:.*//; s/ //g' | grep .)

# Contents: the runtime component, under /usr; no headers, CMake or pkg-config files.
dpkg-deb -c "$deb" | awk '{print $NF}' >"$tmp/contents"
for f in ./usr/bin/cellsched ./usr/share/man/man1/cellsched.1 ./usr/share/cellsched/schema/cell.schema.json \
         ./usr/share/cellsched/configs/paper_case1.json ./usr/share/doc/cellsched/README.md \
         ./usr/share/bash-completion/completions/cellsched; do
  grep -qxF "$f" "$tmp/contents" || fail "the .deb lacks $f"
done
if grep -Eq '/include/|/cmake/|\.pc$|libcellsched_core\.so$' "$tmp/contents"; then
  fail "the .deb holds development files: $(grep -E '/include/|/cmake/|\.pc$|\.so$' "$tmp/contents" | head -3)"
fi

# Unpacked, the program loads our library from the unpacked tree and nothing that is missing.
root="$tmp/root"
dpkg-deb -x "$deb" "$root"
bin="$root/usr/bin/cellsched"
lib="$(find "$root" -name 'libcellsched_core.so.*' -type f -print -quit)"
[ -n "$lib" ] || fail "no libcellsched_core.so.* in the .deb"
libdir="$(dirname "$lib")"
LD_LIBRARY_PATH="$libdir" ldd "$bin" >"$tmp/ldd"
if grep -q 'not found' "$tmp/ldd"; then cat "$tmp/ldd"; fail "missing libraries"; fi
grep -q "libcellsched_core.* => $libdir/" "$tmp/ldd" || { cat "$tmp/ldd"; fail "not our library"; }
# Every library the program or our library links directly (DT_NEEDED) belongs to a package in
# Depends; what those libraries pull in (httplib's brotli, say) is their packages' own Depends.
needed="$(readelf -d "$bin" "$lib" | sed -nE 's/.*\(NEEDED\).*\[(.*)\]/\1/p' | sort -u |
          grep -v '^libcellsched_core')"
grep -q '^libtbb' <<<"$needed" || fail "readelf found no oneTBB among the NEEDED libraries: $needed"
while read -r path; do
  owner="$(dpkg -S "$path" 2>/dev/null || dpkg -S "$(readlink -f "$path")" 2>/dev/null ||
           dpkg -S "/usr$path" 2>/dev/null || true)"
  owner="${owner%%:*}"
  owner="${owner%%,*}"
  [ -n "$owner" ] || fail "$path belongs to no Debian package"
  # The owner or a name it Provides (libspdlog1.10 provides libspdlog1.10-fmt9, which its shlibs
  # file names).
  provides="$(dpkg-query -W -f='${Provides}' "$owner" | tr ',' '\n' | sed -E 's/\(.*\)//; s/ //g')"
  printf '%s\n' "$owner" $provides | grep -qxFf <(printf '%s\n' "${dep_names[@]}") ||
    fail "$path comes from $owner, which Depends does not name"
done < <(grep -vF "$root" "$tmp/ldd" | grep -F -f <(sed 's/^/\t/; s/$/ =>/' <<<"$needed") |
         grep -oE '/[^ ]+\.so[^ ]*' | sort -u)

[ "$(LD_LIBRARY_PATH="$libdir" "$bin" --version)" = "cellsched $version" ] || fail "unpacked --version"
LD_LIBRARY_PATH="$libdir" "$bin" inspect "$root/usr/share/cellsched/configs/paper_case1.json" >/dev/null ||
  fail "the unpacked cellsched cannot inspect the unpacked paper_case1.json"
echo "package_test: $(basename "$deb") ($(du -k "$deb" | cut -f1) KiB) built, unpacked and run" \
     "in $((SECONDS - start)) s"
