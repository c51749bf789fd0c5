#!/usr/bin/env bash
# One command for the memetic quality study of docs/studies.md (issue 6; scripts/studies.py
# study_quality says what it runs): sets up and builds the CLI, then writes out/studies/quality.csv
# and the "quality" section of docs/studies.md.
#
#   scripts/quality_study.sh [--quick] [studies.py options…]    --quick: 2 cells, 2 seeds, short budgets
#
# Full size: 20 cells (N = 8…12) × 10 seeds × (memetic 2 s, paper default, paper 2 s) plus
# 10 cells N = 18 × 3 seeds × (memetic 10 s, paper 10 s), one run at a time on 2 threads:
# about 30 minutes. Honours CELLSCHED_BUILD_DIR (default build/).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${CELLSCHED_BUILD_DIR:-$root/build}"
"$root/scripts/setup.sh" --no-build
cmake -S "$root" -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build_dir" --target cellsched -- -j2
exec python3 "$root/scripts/studies.py" quality --cli "$build_dir/cellsched" "$@"
