#!/usr/bin/env bash
# Sets everything up, then does the main job on an example cell: schedules it with the paper's GA
# (`cellsched solve`, progress and the schedule on stderr), writes the result JSON, and has
# `cellsched evaluate` check it independently, then writes the HTML report of the result
# (`cellsched report`: open it in a browser, it works offline) and prints its path.
#
#   scripts/run.sh [CONFIG [solve options…]]     e.g. scripts/run.sh configs/paper_case2.json --islands 4
#
# The result goes to $CELLSCHED_RESULT (default: <build dir>/results/<config name>.result.json),
# the report beside it (<name>.report.html).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${CELLSCHED_BUILD_DIR:-$root/build}"
"$root/scripts/setup.sh"
config="${1:-$root/configs/paper_case1.json}"
(($# > 0)) && shift
name="$(basename "${config%.json}")"
result="${CELLSCHED_RESULT:-$build_dir/results/$name.result.json}"
mkdir -p "$(dirname "$result")"

"$build_dir/cellsched" solve "$config" --out "$result" "$@"

# Independent check of the written schedule: every derived field recomputed from task + config.
checked="$(mktemp)"
trap 'rm -f "$checked"' EXIT
"$build_dir/cellsched" evaluate "$config" "$result" --out "$checked"
field() { grep -m1 "^  \"$1\":" "$2" | sed -e 's/^[^:]*: *//' -e 's/,$//'; }
echo "result: $result"
echo "evaluate: objective $(field objective "$checked"), cycle time $(field cycle_time_s "$checked") s," \
     "collisions $(field collisions "$checked"), unreachable $(field unreachable "$checked")"

report="${result%.result.json}"
report="${report%.json}.report.html"
"$build_dir/cellsched" report "$result" --config "$config" --out "$report" >/dev/null
echo "report: $report  (open it in a browser, e.g. xdg-open \"$report\")"
