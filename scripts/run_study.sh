#!/usr/bin/env bash
# The shared body of the one-command study scripts (compare.sh, timing_study.sh, island_study.sh,
# scale_study.sh): sets up and builds, installs gnuplot for the plots if it is missing, then runs
# `scripts/studies.py STUDY --cli BUILD/cellsched ARGS…`.
#
#   scripts/run_study.sh STUDY [studies.py options…]
#
# Honours CELLSCHED_BUILD_DIR (default build/).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${CELLSCHED_BUILD_DIR:-$root/build}"
study="$1"
shift
"$root/scripts/setup.sh"
if ! command -v gnuplot >/dev/null 2>&1; then
  sudo_cmd=""
  [ "$(id -u)" -eq 0 ] || sudo_cmd="sudo"
  echo "$study: installing gnuplot-nox for the plots" >&2
  { $sudo_cmd apt-get update -qq && DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq gnuplot-nox >/dev/null; } ||
    echo "$study: could not install gnuplot-nox; going on without plots" >&2
fi
exec python3 "$root/scripts/studies.py" "$study" --cli "$build_dir/cellsched" "$@"
