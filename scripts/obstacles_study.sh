#!/usr/bin/env bash
# Members per second of the paper preset with and without static obstacles (issue 14, docs/model.md
# §3a): `generate --points 18 --obstacles 10` (a table and 9 posts) plus the 1,344-triangle fixture
# mesh on the table, against the same cell with no obstacles. Each run is a full `solve` (400
# generations, one island); members/s = (evaluations + cache hits) / wall time, seeds 1…REPEAT.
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
# Seeds outer, the two cells alternating inside, so that drifting load on a shared machine falls
# on both alike; the figure is the median of the per-seed ratios (the searches differ by seed).
for i in $(seq "$repeat"); do
  for kind in without with; do
    "$bin" solve "$work/$kind.json" --seed "$i" --threads "$threads" --quiet --out "$work/r.json"
    python3 -c "
import json; r = json.load(open('$work/r.json')); s = r['search']
print('$kind', $i, s['evaluations'] + s.get('cache_hits', 0), s['wall_time_s'],
      (s['evaluations'] + s.get('cache_hits', 0)) / s['wall_time_s'], r['objective'],
      r['collisions'], r.get('obstacle_collisions', '-'))"
  done
done | tee "$work/rows.txt"
python3 - "$work/rows.txt" <<'PY'
import statistics, sys
rows = [l.split() for l in open(sys.argv[1])]
rate = {(r[0], r[1]): float(r[4]) for r in rows}
seeds = sorted({r[1] for r in rows}, key=int)
ratios = [rate[("with", s)] / rate[("without", s)] for s in seeds]
print(f"members/s median without {statistics.median(rate[('without', s)] for s in seeds):.0f}, "
      f"with {statistics.median(rate[('with', s)] for s in seeds):.0f}; median per-seed ratio "
      f"{100 * statistics.median(ratios):.1f} % (range {100 * min(ratios):.0f}-{100 * max(ratios):.0f} %)")
PY
