#!/usr/bin/env bash
# scripts/escape_study.sh [BIN] [SECONDS] [SEEDS] [THREADS]: does the memetic preset reach the
# certified optimum at N = 18 (issue 19)? Ten generated N = 18 cells that `exact` certifies (the
# first ten certified within 60 s on 2 threads of facing 1–5, side-by-side 1–3, mixed 1–4; here
# with a budget of 120 s): facing 1–5, side-by-side 3, mixed 1–4. Per cell: exact's certified
# optimum E* (its schedule checked too), then the memetic preset with --time-limit SECONDS
# (default 10, no generation budget) on THREADS threads (default 2) for each seed of SEEDS
# (default "1 2 3"); a run hits when its E is within a relative
# 1e-9 of E*. Every schedule is checked with `cellsched evaluate`. The time to the optimum is
# estimated from the history: SECONDS × (first generation at E*, + 1) / (generations run, + 1);
# with certification first (search.certify_share, docs/model.md §6a) its time comes first, and a
# run that exact certified takes that time alone. Extra `solve` options: $SOLVE_OPTIONS.
# Markdown on stdout (docs/studies.md, "Escaping the local optimum at N = 18").
set -euo pipefail
bin=${1:-build/cellsched}
seconds=${2:-10}
seeds=${3:-1 2 3}
threads=${4:-2}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "| cell | E* (exact, certified) | hits | certified first | E of each seed | est. time to E* (s) |"
echo "|---|---|---|---|---|---|"
cells="facing:1 facing:2 facing:3 facing:4 facing:5 side-by-side:3 mixed:1 mixed:2 mixed:3 mixed:4"
for spec in $cells; do
  IFS=: read -r layout seed <<<"$spec"
  "$bin" generate --points 18 --seed "$seed" --layout "$layout" --out "$tmp/c.json"
  "$bin" exact "$tmp/c.json" --budget 120 --threads "$threads" --out "$tmp/exact.json" 2>/dev/null || true
  for s in $seeds; do
    "$bin" solve "$tmp/c.json" --preset memetic --time-limit "$seconds" --generations 1000000000 \
      --seed "$s" --threads "$threads" ${SOLVE_OPTIONS:-} --quiet --out "$tmp/r.$s.json" --history "$tmp/h.$s.csv"
    "$(dirname "${BASH_SOURCE[0]}")/check_schedule.sh" "$bin" "$tmp/c.json" "$tmp/r.$s.json"
  done
  "$(dirname "${BASH_SOURCE[0]}")/check_schedule.sh" "$bin" "$tmp/c.json" "$tmp/exact.json"
  python3 - "$tmp" "$layout-$seed" "$seconds" "$seeds" <<'PY'
import csv, json, os, statistics, sys
d, name, seconds, seeds = sys.argv[1], sys.argv[2], float(sys.argv[3]), sys.argv[4].split()
ex = json.load(open(os.path.join(d, "exact.json")))
assert ex["search"]["certified"], f"{name}: exact did not certify"
star = ex["objective"]
hits, certified, values, times = 0, 0, [], []
def r_wall(d, s):
    return json.load(open(os.path.join(d, f"r.{s}.json")))["search"]["wall_time_s"]
for s in seeds:
    e = json.load(open(os.path.join(d, f"r.{s}.json")))["objective"]
    values.append(f"{e:.4f}")
    if abs(e - star) > 1e-9 * star:
        continue
    hits += 1
    r = json.load(open(os.path.join(d, f"r.{s}.json")))["search"]
    cert = r.get("certify", {})
    before = cert.get("wall_time_s", 0.0) if cert.get("ran") else 0.0
    if r.get("certified"):  # exact certified it first: no GA ran
        certified += 1
        times.append(before)
        continue
    rows = list(csv.DictReader(open(os.path.join(d, f"h.{s}.csv"))))
    first = next(int(r["generation"]) for r in rows
                 if abs(float(r["best"]) - star) <= 1e-9 * star)
    times.append(before + (r_wall(d, s) - before) * (first + 1) / (int(rows[-1]["generation"]) + 1))
t = f"{statistics.median(times):.2f}" if times else "—"
print(f"| {name} | {star:.4f} | {hits}/{len(seeds)} | {certified}/{len(seeds)} | {' '.join(values)} | {t} |")
with open(os.path.join(d, "totals"), "a") as f:
    f.write(f"{hits} {len(seeds)} {' '.join(f'{x:.4f}' for x in times)}\n")
PY
done
python3 - "$tmp/totals" <<'PY'
import statistics, sys
hits = runs = 0
times = []
for line in open(sys.argv[1]):
    h, n, *t = line.split()
    hits, runs = hits + int(h), runs + int(n)
    times += [float(x) for x in t]
med = f"{statistics.median(times):.2f} s" if times else "—"
print(f"\nCertified optimum reached in {hits} of {runs} runs ({hits / runs * 100:.0f} %); "
      f"median estimated time to it {med}.")
PY
