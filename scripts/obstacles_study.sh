#!/usr/bin/env bash
# Members per second of the paper preset with and without static obstacles (issue 14, docs/model.md
# §3a): `generate --points 18 --obstacles 10` (a table and 9 posts) plus the 1,344-triangle fixture
# mesh on the table, against the same cell with no obstacles. Each run is a full `solve` (400
# generations, one island); members/s = (evaluations + cache hits) / wall time, medians of REPEAT.
#
#   scripts/obstacles_study.sh [BUILD_DIR] [REPEAT] [THREADS]
set -euo pipefail
build=${1:-build}
repeat=${2:-3}
threads=${3:-1}
bin="$build/cellsched"
here=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$bin" generate --points 18 --seed 3 --obstacles 10 --out "$work/with.json"
cp "$here/configs/meshes/fixture.stl" "$work/fixture.stl"
python3 - "$work" <<'PY'
import json, sys
work = sys.argv[1]
cell = json.load(open(f"{work}/with.json"))
table = next(o for o in cell["obstacles"] if o["name"] == "table")
x, y, z = table["pose"]["xyz"]
top = z + table["box"]["size"][2] / 2
cell["obstacles"].append({"name": "fixture", "pose": {"xyz": [x, y, top]},
                          "mesh": {"file": "fixture.stl", "scale": 0.0005}})
json.dump(cell, open(f"{work}/with.json", "w"), indent=2)
plain = dict(cell)
plain.pop("obstacles"); plain.pop("floor", None)
json.dump(plain, open(f"{work}/without.json", "w"), indent=2)
print("obstacles:", len(cell["obstacles"]), "(", ", ".join(o["name"] for o in cell["obstacles"]), ")")
PY
for kind in without with; do
  for i in $(seq "$repeat"); do
    "$bin" solve "$work/$kind.json" --seed "$i" --threads "$threads" --quiet --out "$work/r.json"
    python3 -c "
import json; r = json.load(open('$work/r.json')); s = r['search']
print('$kind', s['evaluations'] + s.get('cache_hits', 0), s['wall_time_s'],
      (s['evaluations'] + s.get('cache_hits', 0)) / s['wall_time_s'], r['objective'],
      r['collisions'], r.get('obstacle_collisions', '-'))"
  done
done | tee "$work/rows.txt"
python3 - "$work/rows.txt" <<'PY'
import statistics, sys
rows = [l.split() for l in open(sys.argv[1])]
rate = {k: statistics.median(float(r[3]) for r in rows if r[0] == k) for k in ("without", "with")}
print(f"members/s without {rate['without']:.0f}, with {rate['with']:.0f}: "
      f"{100 * rate['with'] / rate['without']:.1f} %")
PY
