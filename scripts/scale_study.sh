#!/usr/bin/env bash
# One command for the scaling study of docs/studies.md (issue 19; scripts/studies.py study_scale
# says what it runs): sets up and builds (scripts/run_study.sh), then writes
# out/studies/scale.csv, the plot docs/img/scale_gap.svg and the "scale" section of
# docs/studies.md.
#
#   scripts/scale_study.sh [--quick] [--points 100] [studies.py options…]
#
# Full size: N ∈ {25, 50, 100, 200} × M ∈ {2, 4}: per cell the lower bound (exact --bound-only),
# two-phase, and the memetic preset at 10 s and 60 s on 2 threads for 3 seeds, one run at a time,
# every schedule validated with `cellsched evaluate`: about 30 minutes. --quick: one seed, 10 s
# only (about 3 minutes). --points N,…: only those sizes. --two-phase-limit S: two-phase gets S
# seconds a cell (default 600, quick 30), left out of the table where it takes longer. Honours
# CELLSCHED_BUILD_DIR (default build/).
set -euo pipefail
exec "$(dirname "${BASH_SOURCE[0]}")/run_study.sh" scale "$@"
