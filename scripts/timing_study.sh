#!/usr/bin/env bash
# One command for the timing study of docs/studies.md (see scripts/studies.py for what it runs):
# sets up and builds, then writes out/studies/timing*.csv and this study's section of docs/studies.md.
#
#   scripts/timing_study.sh [--quick] [studies.py options…]    --quick: few cells/seeds, a smoke test
#
# Honours CELLSCHED_BUILD_DIR (default build/). Plots need gnuplot (installed here if missing).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${CELLSCHED_BUILD_DIR:-$root/build}"
"$root/scripts/setup.sh"
if ! command -v gnuplot >/dev/null 2>&1; then
  sudo_cmd=""
  [ "$(id -u)" -eq 0 ] || sudo_cmd="sudo"
  echo "timing_study: installing gnuplot-nox for the plots" >&2
  { $sudo_cmd apt-get update -qq && DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq gnuplot-nox >/dev/null; } ||
    echo "timing_study: could not install gnuplot-nox; going on without plots" >&2
fi
exec python3 "$root/scripts/studies.py" timing --cli "$build_dir/cellsched" "$@"
