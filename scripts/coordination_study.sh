#!/usr/bin/env bash
# scripts/coordination_study.sh [BIN] [SECONDS] [SEEDS]: penalty vs wait coordination (docs/model.md
# §3b) on 20 generated cells with dwells. Per cell: the memetic preset with --time-limit SECONDS
# (default 10, no generation budget) and --threads 1 for each seed of SEEDS (default "1 2 3") in
# both modes, so equal search time; the median E of each mode over the seeds and the gain of wait's median; exact's
# relaxed optimum T* (a lower bound in both modes) and the gap of each median to it; exact's
# certified optimum in wait mode where it certifies within 10 s; and, for the wait-mode run of
# median E, the total and largest wait and the number of interlocks. Every schedule is checked
# with `cellsched evaluate`. Markdown on stdout (docs/studies.md, "Coordination by waiting").
set -euo pipefail
bin=${1:-build/cellsched}
seconds=${2:-10}
seeds=${3:-1 2 3}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "| cell | N | median E penalty | median E wait | gain | T* (s) | gap penalty | gap wait | exact wait | total wait (s) | largest wait (s) | interlocks |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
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
  for s in $seeds; do
    for mode in penalty wait; do  # alternated, so both modes see the same machine load
      # No generation budget: the time limit alone ends both, so both search equally long.
      "$bin" solve "$tmp/c.$mode.json" --preset memetic --time-limit "$seconds" \
        --generations 1000000000 --seed "$s" --threads 1 --quiet --out "$tmp/$mode.$s.json"
      "$(dirname "${BASH_SOURCE[0]}")/check_schedule.sh" "$bin" "$tmp/c.$mode.json" "$tmp/$mode.$s.json"
    done
  done
  rm -f "$tmp/exact.json" "$tmp/exact_wait.json"
  "$bin" exact "$tmp/c.penalty.json" --budget 10 --out "$tmp/exact.json" 2>/dev/null || true
  "$bin" exact "$tmp/c.wait.json" --budget 10 --out "$tmp/exact_wait.json" 2>/dev/null || true
  python3 - "$tmp" "$layout-$seed" "$n" "$seeds" <<'PY'
import json, os, statistics, sys
d, name, n, seeds = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4].split()
runs = {m: sorted((json.load(open(os.path.join(d, f"{m}.{s}.json"))) for s in seeds),
                  key=lambda r: r["objective"]) for m in ("penalty", "wait")}
med = {m: statistics.median(r["objective"] for r in runs[m]) for m in runs}
w = runs["wait"][len(seeds) // 2]  # the run of median E (odd number of seeds)
star = None
if os.path.exists(os.path.join(d, "exact.json")):
    star = json.load(open(os.path.join(d, "exact.json")))["search"].get("relaxed_optimum_s")
ex = "—"
if os.path.exists(os.path.join(d, "exact_wait.json")):
    e = json.load(open(os.path.join(d, "exact_wait.json")))
    ex = f"{e['objective']:.3f} (certified)" if e["search"]["certified"] else "not in 10 s"
waits = [v["wait_s"] for r in w["robots"] for v in r["tour"]]
tp, tw = med["penalty"], med["wait"]
gap = lambda t: "—" if not star else f"{(t / star - 1) * 100:.1f} %"
print(f"| {name} | {n} | {tp:.3f} | {tw:.3f} | {(1 - tw / tp) * 100:.1f} % | "
      f"{star if star is None else round(star, 3)} | {gap(tp)} | {gap(tw)} | {ex} | {sum(waits):.3f} | "
      f"{max(waits):.3f} | {len(w['interlocks'])} |")
open(os.path.join(d, "gains"), "a").write(f"{(1 - tw / tp) * 100}\n")
PY
done
python3 - "$tmp/gains" <<'PY'
import sys
g = [float(x) for x in open(sys.argv[1])]
up = sum(x > 0.05 for x in g)
down = sum(x < -0.05 for x in g)
print(f"\nCells where wait mode's median is lower: {up} of {len(g)} ({up / len(g) * 100:.0f} %); "
      f"higher: {down}; equal (within 0.05 %): {len(g) - up - down}.")
PY
