#!/usr/bin/env bash
# One command for the island study of docs/studies.md (see scripts/studies.py for what it runs):
# sets up and builds, then writes out/studies/island*.csv and this study's section of docs/studies.md.
#
#   scripts/island_study.sh [--quick] [studies.py options…]    --quick: few cells/seeds, a smoke test
#
# Honours CELLSCHED_BUILD_DIR (default build/). Plots need gnuplot (installed here if missing).
exec "$(dirname "${BASH_SOURCE[0]}")/run_study.sh" island "$@"
