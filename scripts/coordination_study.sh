#!/usr/bin/env bash
# scripts/coordination_study.sh [BIN] [GENERATIONS]: penalty vs wait coordination (docs/model.md
# §3b) on generated cells with dwells: per cell T in both modes (memetic preset, same seeds and
# generations, so equal search effort; E, which is T when collision-free), the gap of each to exact's relaxed optimum T*, the total
# and largest wait and the number of interlocks of the wait-mode best. Markdown on stdout
# (docs/studies.md, "Coordination by waiting").
set -euo pipefail
bin=${1:-build/cellsched}
gens=${2:-40}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "| cell | N | E penalty | E wait | gain | T* (s) | gap penalty | gap wait | total wait (s) | largest wait (s) | interlocks |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
cells="facing:8:1 facing:10:2 facing:12:3 facing:14:4 facing:16:5 facing:18:6 facing:8:7 facing:12:8
       mixed:8:9 mixed:10:10 mixed:12:11 mixed:14:12 mixed:16:13 mixed:18:14 mixed:10:15 mixed:14:16
       side-by-side:8:17 side-by-side:12:18 side-by-side:16:19 side-by-side:18:20"
for spec in $cells; do
  IFS=: read -r layout n seed <<<"$spec"
  "$bin" generate --points "$n" --seed "$seed" --layout "$layout" --eligibility 0.5 --out "$tmp/c.json"
  # Dwells of 0.5–1.5 s on every second task, then the two modes of the same cell.
  python3 - "$tmp/c.json" <<'PY'
import json, sys
p = sys.argv[1]
c = json.load(open(p))
for i, t in enumerate(c["tasks"]):
    if i % 2 == 0:
        t["dwell_s"] = 0.5 + (i % 3) * 0.5
for mode in ("penalty", "wait"):
    c["coordination"] = {"mode": mode}
    json.dump(c, open(p.replace(".json", "." + mode + ".json"), "w"))
PY
  for mode in penalty wait; do
    "$bin" solve "$tmp/c.$mode.json" --preset memetic --generations "$gens" --seed 1 --threads 2 \
      --quiet --out "$tmp/$mode.json"
  done
  rm -f "$tmp/exact.json"
  "$bin" exact "$tmp/c.penalty.json" --budget 20 --out "$tmp/exact.json" 2>/dev/null || true
  python3 - "$tmp" "$layout-$seed" "$n" <<'PY'
import json, os, sys
d, name, n = sys.argv[1], sys.argv[2], sys.argv[3]
p = json.load(open(os.path.join(d, "penalty.json")))
w = json.load(open(os.path.join(d, "wait.json")))
star = None
if os.path.exists(os.path.join(d, "exact.json")):
    star = json.load(open(os.path.join(d, "exact.json")))["search"].get("relaxed_optimum_s")
waits = [v["wait_s"] for r in w["robots"] for v in r["tour"]]
tp, tw = p["objective"], w["objective"]
gap = lambda t: "—" if not star else f"{(t / star - 1) * 100:.1f} %"
print(f"| {name} | {n} | {tp:.3f} | {tw:.3f} | {(1 - tw / tp) * 100:.1f} % | "
      f"{star if star is None else round(star, 3)} | {gap(tp)} | {gap(tw)} | {sum(waits):.3f} | "
      f"{max(waits):.3f} | {len(w['interlocks'])} |")
open(os.path.join(d, "gains"), "a").write(f"{(1 - tw / tp) * 100}\n")
PY
done
python3 - "$tmp/gains" <<'PY'
import sys
g = [float(x) for x in open(sys.argv[1])]
up = sum(x > 0.05 for x in g)
down = sum(x < -0.05 for x in g)
print(f"\nCells where wait mode's best is lower: {up} of {len(g)} ({up / len(g) * 100:.0f} %); "
      f"higher: {down}; equal (within 0.05 %): {len(g) - up - down}.")
PY
