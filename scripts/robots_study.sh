#!/usr/bin/env bash
# One command for the three-robot quality study of docs/studies.md (issue 13; scripts/studies.py
# study_robots says what it runs): sets up and builds the CLI, then writes out/studies/robots.csv
# and the "robots" section of docs/studies.md.
#
#   scripts/robots_study.sh [--quick] [studies.py options…]    --quick: 2 cells, 2 seeds, short budgets
#
# Full size: 12 three-robot cells (ring and line, N = 8…10, with and without robot-specific
# tasks) × 5 seeds × memetic 5 s, one run at a time on 2 threads, after `exact` certifies each
# cell: about 8 minutes. Honours CELLSCHED_BUILD_DIR (default build/).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${CELLSCHED_BUILD_DIR:-$root/build}"
"$root/scripts/setup.sh" --no-build
cmake -S "$root" -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build_dir" --target cellsched -- -j2
exec python3 "$root/scripts/studies.py" robots --cli "$build_dir/cellsched" "$@"
