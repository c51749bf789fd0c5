#!/usr/bin/env bash
# One command for the compare study of docs/studies.md (see scripts/studies.py for what it runs):
# sets up and builds, then writes out/studies/compare*.csv and this study's section of docs/studies.md.
#
#   scripts/compare.sh [--quick] [studies.py options…]    --quick: few cells/seeds, a smoke test
#
# Honours CELLSCHED_BUILD_DIR (default build/). Plots need gnuplot (installed here if missing).
exec "$(dirname "${BASH_SOURCE[0]}")/run_study.sh" compare "$@"
