#!/usr/bin/env bash
# scripts/check_schedule.sh BIN CONFIG RESULT: re-checks a study's schedule with `cellsched
# evaluate`; fails (naming RESULT) unless it recomputes the same E and collision count.
set -euo pipefail
checked=$(mktemp)
trap 'rm -f "$checked"' EXIT
"$1" evaluate "$2" "$3" > "$checked"
python3 - "$3" "$checked" <<'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
assert a["objective"] == b["objective"] and a["collisions"] == b["collisions"], sys.argv[1]
PY
