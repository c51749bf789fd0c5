#!/usr/bin/env bash
# Runs clang-tidy (checks in .clang-tidy) over every src/**/*.cpp with a build's
# compile_commands.json, and prints each finding once. Exit code 1 when there are findings.
#
#   scripts/lint.sh [BUILD_DIR]     default: build/ (configured here if it is not yet)
#   scripts/lint.sh [BUILD_DIR] -- FILE…   only these files
# CELLSCHED_LINT_JOBS: clang-tidy processes at once (default: nproc).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${CELLSCHED_BUILD_DIR:-$root/build}"
if (($#)) && [ "$1" != "--" ]; then build_dir="$(cd "$1" && pwd)"; shift; fi
[ "${1:-}" = "--" ] && shift

"$root/scripts/setup.sh" --lint --no-build
if [ ! -f "$build_dir/compile_commands.json" ]; then
  cmake -S "$root" -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
fi
tidy="$(command -v clang-tidy-14 || command -v clang-tidy)"

if (($#)); then
  files=("$@")
else
  mapfile -t files < <(cd "$root" && find src -name '*.cpp' | sort)
fi
log="$(mktemp)"
trap 'rm -f "$log"' EXIT
(cd "$root" && printf '%s\n' "${files[@]}" |
   xargs -P "${CELLSCHED_LINT_JOBS:-$(nproc)}" -n 1 "$tidy" -p "$build_dir" --quiet 2>/dev/null) >"$log" || true

# Each finding once (a header's findings repeat in every file that includes it), with its source
# line and caret.
findings="$(grep -E '^/.*: (warning|error): ' "$log" | sort -u || true)"
if [ -z "$findings" ]; then
  echo "lint.sh: clang-tidy found nothing in ${#files[@]} files" >&2
  exit 0
fi
echo "$findings"
echo "lint.sh: $(echo "$findings" | wc -l) findings in ${#files[@]} files" >&2
echo "$findings" | sed -E 's/.*\[([a-z0-9.,-]+)\]$/\1/' | sort | uniq -c | sort -rn >&2
exit 1
