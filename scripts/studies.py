#!/usr/bin/env python3
"""The studies of docs/studies.md: Table 1 (compare), the timing study, the island study, the
pagmo2 peer and the memetic quality study.

Python 3 standard library only (the scale study's plot uses matplotlib when it is installed and
writes its SVG itself when not). Called by scripts/compare.sh, scripts/timing_study.sh,
scripts/island_study.sh and scripts/peer_study.sh (which build the CLI first); run directly as

    scripts/studies.py {compare|timing|island|peer|quality|robots|scale} --cli build/cellsched [--quick] [--jobs J]

(`peer` runs build/bench/peer_pagmo, next to the CLI's build/bench/, which prints its own table.)

Every run's raw figures go to a CSV under out/studies/; the summary table replaces this study's
section of docs/studies.md (between `<!-- study:NAME begin/end -->` markers, other sections kept).
Plots are drawn with gnuplot when it is installed; without it the study says so and goes on.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import csv
import fcntl
import json
import math
import os
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PAPER_CASES = ["paper_case1", "paper_case2", "paper_case3"]
# What the paper's Table 1 reports next to our paper_case cells (docs/studies.md, Table 1).
PAPER_TABLE1_NOTE = (
    "`paper_case1…3` are the project's own layouts in the spirit of the paper's test cases I–III: "
    "the paper publishes no coordinates, so their times cannot be compared with the paper's. The "
    "paper's Table 1 reports for its cases I, II, III: integrated GA 13.7, 16.1 and 15.4 s; "
    "two-phase 9.4 + 5.8, 12.9 + 7.2 and 11.6 + 6.2 s, i.e. 15.2, 20.1 and 17.8 s. Those two-phase "
    "totals are the *sum* of the two robots' times, not the max of its Eq. 5 that every cycle time "
    "here is.")


# ----------------------------------------------------------------------------- running the CLI

class RunError(RuntimeError):
    """A CLI run that exited non-zero."""


def run_timed(cmd: list[str]) -> tuple[float, float, str]:
    """Runs `cmd`; returns (wall seconds, CPU seconds user+sys of that child, stderr).

    CPU time comes from wait4's rusage of that very child, so it is exact even when several runs
    go on at once in threads."""
    start = time.perf_counter()
    with subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE) as p:
        err = p.stderr.read().decode(errors="replace")
        _, status, usage = os.wait4(p.pid, 0)
        p.returncode = os.waitstatus_to_exitcode(status)
    wall = time.perf_counter() - start
    if p.returncode != 0:
        raise RunError(f"{' '.join(cmd)} exited {p.returncode}: {err.strip()[-400:]}")
    return wall, usage.ru_utime + usage.ru_stime, err


def load(path: Path) -> dict:
    with open(path) as f:
        return json.load(f)


def parallel(jobs: int, fn, items):
    """Maps `fn` over `items` with `jobs` worker threads (each one runs a CLI process); keeps order."""
    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, jobs)) as ex:
        return list(ex.map(fn, items))


def generate(cli: str, n: int, seed: int, out: Path, layout: str = "facing") -> Path:
    if not out.exists():
        subprocess.run([cli, "generate", "--points", str(n), "--seed", str(seed), "--layout",
                        layout, "--out", str(out)], check=True)
    return out


def ga_run(cli: str, config: Path, seed: int, out: Path, extra: list[str] | None = None,
           threads: int = 1, history: Path | None = None) -> dict:
    cmd = [cli, "solve", str(config), "--preset", "paper", "--seed", str(seed), "--threads",
           str(threads), "--quiet", "--out", str(out)] + (extra or [])
    if history is not None:
        cmd += ["--history", str(history)]
    wall, cpu, _ = run_timed(cmd)
    r = load(out)
    return {"cycle_time_s": r["cycle_time_s"], "objective": r["objective"],
            "collisions": r["collisions"], "evaluations": r["search"].get("evaluations"),
            "cache_hits": r["search"].get("cache_hits"),
            "members": (r["search"].get("evaluations") or 0) + (r["search"].get("cache_hits") or 0),
            "generations": r["search"].get("generations"), "status": r.get("status"),
            "wall_s": wall, "cpu_s": cpu, "reported_wall_s": r["search"].get("wall_time_s")}


# ----------------------------------------------------------------------------- statistics

def quantile(xs: list[float], q: float) -> float:
    """Linear-interpolation quantile (the usual 'type 7')."""
    s = sorted(xs)
    if not s:
        return math.nan
    pos = (len(s) - 1) * q
    lo, hi = math.floor(pos), math.ceil(pos)
    return s[lo] + (s[hi] - s[lo]) * (pos - lo)


def least_squares(xs: list[float], ys: list[float]) -> tuple[float, float, float]:
    """Fit y = a + b x; returns (a, b, R²)."""
    n = len(xs)
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    sxy = sum((x - mx) * (y - my) for x, y in zip(xs, ys))
    syy = sum((y - my) ** 2 for y in ys)
    b = sxy / sxx
    a = my - b * mx
    r2 = (sxy * sxy / (sxx * syy)) if syy > 0 else 1.0
    return a, b, r2


def sign_test(xs: list[float], ys: list[float]) -> tuple[int, int, float]:
    """Paired two-sided exact sign test of xs vs ys; ties dropped.

    Returns (wins of xs = xs < ys, losses, p-value)."""
    wins = sum(1 for x, y in zip(xs, ys) if x < y)
    losses = sum(1 for x, y in zip(xs, ys) if x > y)
    n = wins + losses
    if n == 0:
        return 0, 0, 1.0
    k = min(wins, losses)
    tail = sum(math.comb(n, i) for i in range(k + 1)) / 2 ** n
    return wins, losses, min(1.0, 2 * tail)


def fmt(x, digits: int = 3) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "–"
    return f"{x:.{digits}f}"


def pct(a, b) -> str:
    """(a - b) / b in percent, or a dash."""
    if a is None or b is None or b == 0 or any(isinstance(v, float) and math.isnan(v) for v in (a, b)):
        return "–"
    return f"{100.0 * (a - b) / b:+.1f} %"


# ----------------------------------------------------------------------------- docs and plots

DOC_HEADER = """# Studies

The studies of issue 5, each made by one command (see each section). Raw per-run figures are in
`out/studies/*.csv` (not committed); the sections below are rewritten by the scripts, each between
its own markers, so one study can be rerun without touching the others.
"""


def update_doc(doc: Path, name: str, body: str) -> None:
    """Replaces the section between this study's markers (or appends it), under a file lock."""
    begin, end = f"<!-- study:{name} begin -->", f"<!-- study:{name} end -->"
    section = f"{begin}\n{body.rstrip()}\n{end}\n"
    doc.parent.mkdir(parents=True, exist_ok=True)
    with open(doc.with_suffix(".lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        text = doc.read_text() if doc.exists() else DOC_HEADER
        if begin in text and end in text:
            head, rest = text.split(begin, 1)
            _, tail = rest.split(end, 1)
            text = head + section + tail.lstrip("\n")
        else:
            text = text.rstrip() + "\n\n" + section
        tmp = doc.with_name("." + doc.name + ".tmp")
        tmp.write_text(text)
        tmp.replace(doc)
    try:
        doc.with_suffix(".lock").unlink()
    except FileNotFoundError:
        pass


def gnuplot(script: str) -> bool:
    """Runs a gnuplot script; False (with a note) when gnuplot is missing or fails."""
    exe = shutil.which("gnuplot")
    if exe is None:
        print("studies: gnuplot not installed; plot skipped", file=sys.stderr)
        return False
    p = subprocess.run([exe], input=script.encode(), capture_output=True)
    if p.returncode != 0:
        print("studies: gnuplot failed: " + p.stderr.decode(errors="replace"), file=sys.stderr)
        return False
    return True


def write_csv(path: Path, rows: list[dict]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    keys: list[str] = []
    for r in rows:
        keys += [k for k in r if k not in keys]
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)


def command_line(script: str, quick: bool) -> str:
    return f"scripts/{script}" + (" --quick" if quick else "")


def stamp() -> str:
    """When the study ran, with the machine's load then (wall times depend on it)."""
    load1, _, load15 = os.getloadavg()
    return (time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
            + f" on {os.cpu_count()} cores, load average {load1:.1f} (15 min: {load15:.1f})")


# ----------------------------------------------------------------------------- Table 1

def study_compare(a: argparse.Namespace) -> None:
    out = a.out_dir
    work = out / "compare"
    work.mkdir(parents=True, exist_ok=True)
    seeds = list(range(1, (3 if a.quick else 10) + 1))
    n_generated = 2 if a.quick else 20
    budget = 2 if a.quick else 10
    cells: list[tuple[str, Path]] = [(c, ROOT / "configs" / f"{c}.json")
                                     for c in (PAPER_CASES[:1] if a.quick else PAPER_CASES)]
    for i in range(n_generated):
        n = 8 + i % 5
        name = f"facing_n{n}_s{i + 1}"
        cells.append((name, generate(a.cli, n, i + 1, work / f"{name}.json")))

    def per_cell(cell):
        name, cfg = cell
        row: dict = {"cell": name, "n": len(load(cfg)["tasks"])}
        wall, cpu, _ = run_timed([a.cli, "two-phase", str(cfg), "--out", str(work / f"{name}.2p.json")])
        tp = load(work / f"{name}.2p.json")
        row.update(two_phase_cycle_s=tp["cycle_time_s"], two_phase_objective=tp["objective"],
                   two_phase_collisions=tp["collisions"], two_phase_wall_s=wall)
        try:
            wall, cpu, _ = run_timed([a.cli, "exact", str(cfg), "--budget", str(budget), "--threads",
                                      "1", "--out", str(work / f"{name}.exact.json")])
            ex = load(work / f"{name}.exact.json")
            s = ex["search"]
            row.update(t_star_s=s.get("relaxed_optimum_s"), lower_bound_s=s.get("lower_bound_s"),
                       certified=bool(s.get("certified")), exact_cycle_s=ex["cycle_time_s"],
                       exact_objective=ex["objective"], exact_collisions=ex["collisions"],
                       exact_wall_s=wall)
        except RunError as e:
            print(f"studies: exact on {name} failed: {e}", file=sys.stderr)
        return row

    rows = parallel(a.jobs, per_cell, cells)
    ga_jobs = [(name, cfg, s) for name, cfg in cells for s in seeds]
    ga = parallel(a.jobs, lambda j: dict(cell=j[0], seed=j[2], **ga_run(
        a.cli, j[1], j[2], work / f"{j[0]}.ga{j[2]}.json")), ga_jobs)
    write_csv(out / "compare_runs.csv", ga)

    for row in rows:
        runs = sorted((g for g in ga if g["cell"] == row["cell"]), key=lambda g: g["objective"])
        best, med = runs[0], runs[(len(runs) - 1) // 2]  # the median run: the lower median, a real run
        row.update(ga_best_objective=best["objective"], ga_best_cycle_s=best["cycle_time_s"],
                   ga_best_collisions=best["collisions"], ga_median_objective=med["objective"],
                   ga_median_cycle_s=med["cycle_time_s"], ga_median_collisions=med["collisions"],
                   ga_median_wall_s=statistics.median(g["wall_s"] for g in runs),
                   ga_collision_free_runs=sum(1 for g in runs if g["collisions"] == 0),
                   ga_runs=len(runs))
    write_csv(out / "compare.csv", rows)

    def cell_t(t, coll) -> str:
        return f"{t:.3f}" + (f" ({coll} coll.)" if coll else "")

    def impr(r, key):
        """Relative improvement in cycle time of the GA run `key` over two-phase; None when either collides."""
        if r["two_phase_collisions"] or r[f"ga_{key}_collisions"]:
            return None
        return (r["two_phase_cycle_s"] - r[f"ga_{key}_cycle_s"]) / r["two_phase_cycle_s"]

    def gap(t, coll, t_star) -> str:
        return "coll." if coll else pct(t, t_star)

    lines = [
        "## Table 1: integrated GA vs two-phase vs T*",
        "",
        f"Made by `{command_line('compare.sh', a.quick)}` on {stamp()} ({len(cells)} cells: "
        + ("`paper_case1`" if a.quick else "`paper_case1…3`")
        + f" and {n_generated} cells of `generate --layout facing --points N --seed i`, "
        f"N = 8 + (i−1) mod 5; GA = `solve --preset paper --threads 1`, seeds 1…{len(seeds)}; "
        f"`exact --budget {budget}`). Cycle time T in seconds; a schedule with collisions shows "
        "their count (its objective E = T·e^(penalty·collisions) is then far above T). *GA median* "
        "is the run of median objective (the lower median, so a real run). *Impr.* is the relative "
        "improvement of the GA over two-phase, (T_2p − T_GA)/T_2p, for collision-free pairs; *gap* "
        "is (T − T*)/T*, with T* the relaxed optimum (collisions ignored: a lower bound). *Opt.* is "
        "the optimum under the collision model where `exact` certified it within the budget.",
        "",
        PAPER_TABLE1_NOTE,
        "",
        "| Cell | N | Two-phase T | GA best T | GA median T | GA runs coll.-free | Impr. best | "
        "Impr. median | T* | Opt. | Gap 2p | Gap GA best | Gap GA median | Gap opt. |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        t_star = r.get("t_star_s")
        opt = r.get("exact_cycle_s") if r.get("certified") else None
        ib, im = impr(r, "best"), impr(r, "median")
        lines.append(
            f"| {r['cell']} | {r['n']} | {cell_t(r['two_phase_cycle_s'], r['two_phase_collisions'])} | "
            f"{cell_t(r['ga_best_cycle_s'], r['ga_best_collisions'])} | "
            f"{cell_t(r['ga_median_cycle_s'], r['ga_median_collisions'])} | "
            f"{r['ga_collision_free_runs']}/{r['ga_runs']} | "
            f"{'–' if ib is None else f'{100 * ib:.1f} %'} | {'–' if im is None else f'{100 * im:.1f} %'} | "
            f"{fmt(t_star)} | {fmt(opt)} | "
            f"{gap(r['two_phase_cycle_s'], r['two_phase_collisions'], t_star)} | "
            f"{gap(r['ga_best_cycle_s'], r['ga_best_collisions'], t_star)} | "
            f"{gap(r['ga_median_cycle_s'], r['ga_median_collisions'], t_star)} | "
            f"{pct(opt, t_star)} |")
    ib = [x for x in (impr(r, "best") for r in rows) if x is not None]
    im = [x for x in (impr(r, "median") for r in rows) if x is not None]
    tp_coll = sum(1 for r in rows if r["two_phase_collisions"])
    lines.append("")
    if ib:
        lines.append(
            f"Relative improvement of the GA over two-phase on the {len(ib)} cells where both are "
            f"collision-free: best run median {100 * statistics.median(ib):.1f} % (range "
            f"{100 * min(ib):.1f} … {100 * max(ib):.1f} %); median run median "
            f"{100 * statistics.median(im):.1f} % over {len(im)} cells (range {100 * min(im):.1f} … "
            f"{100 * max(im):.1f} %). With this formula the paper's Table 1 gives 9.9, 19.9 and "
            "13.5 % (its own 10–25 % divides by the GA's time instead).")
    lines.append(
        f"Two-phase schedules with collisions: {tp_coll} of {len(rows)}; GA best runs with "
        f"collisions: {sum(1 for r in rows if r['ga_best_collisions'])}. Certified optima: "
        f"{sum(1 for r in rows if r.get('certified'))} of {len(rows)}. Raw figures: "
        "`out/studies/compare.csv` (per cell), `out/studies/compare_runs.csv` (per GA run).")
    update_doc(a.doc, "compare", "\n".join(lines))
    print("\n".join(lines))


# ----------------------------------------------------------------------------- timing study

def study_timing(a: argparse.Namespace) -> None:
    out = a.out_dir
    work = out / "timing"
    work.mkdir(parents=True, exist_ok=True)
    ns = [8, 13, 18] if a.quick else list(range(8, 19))
    cells_per_n = 1 if a.quick else 5
    seeds = [1] if a.quick else [1, 2, 3]
    jobs = []
    for n in ns:
        for c in range(1, cells_per_n + 1):
            cfg = generate(a.cli, n, 1000 * n + c, work / f"facing_n{n}_c{c}.json")
            jobs += [(n, c, cfg, s) for s in seeds]
    # Run one at a time by default: wall time per run is only meaningful without contention.
    runs = parallel(a.jobs, lambda j: dict(n=j[0], cell=j[1], seed=j[3], **ga_run(
        a.cli, j[2], j[3], work / f"n{j[0]}_c{j[1]}_s{j[3]}.json")), jobs)
    write_csv(out / "timing.csv", runs)

    by_n = {n: [r for r in runs if r["n"] == n] for n in ns}
    summary = [{"n": n, "cpu_median_s": statistics.median(r["cpu_s"] for r in rs),
                "cpu_q1_s": quantile([r["cpu_s"] for r in rs], 0.25),
                "cpu_q3_s": quantile([r["cpu_s"] for r in rs], 0.75),
                "wall_median_s": statistics.median(r["wall_s"] for r in rs),
                "evaluations_median": statistics.median(r["evaluations"] for r in rs),
                "runs": len(rs)} for n, rs in by_n.items()]
    write_csv(out / "timing_summary.csv", summary)
    xs_log = [math.log(r["n"]) for r in runs]
    ys_log = [math.log(r["cpu_s"]) for r in runs]
    la, lb, lr2 = least_squares(xs_log, ys_log)
    a0, a1, ar2 = least_squares([float(r["n"]) for r in runs], [r["cpu_s"] for r in runs])
    wa, wb, wr2 = least_squares(xs_log, [math.log(r["wall_s"]) for r in runs])

    img = a.doc.parent / "img" / "timing.png"
    img.parent.mkdir(parents=True, exist_ok=True)
    data = work / "timing_plot.dat"
    data.write_text("".join(f"{r['n']} {r['cpu_s']} {r['wall_s']}\n" for r in runs))
    med = work / "timing_median.dat"
    med.write_text("".join(f"{s['n']} {s['cpu_median_s']} {s['cpu_q1_s']} {s['cpu_q3_s']}\n"
                           for s in summary))
    plotted = gnuplot(f"""
set terminal pngcairo size 800,520 noenhanced
set output '{img}'
set title 'cellsched solve --preset paper --threads 1: CPU time vs N'
set xlabel 'task points N'; set ylabel 'CPU time per run (s)'
set key top left; set grid
f(x) = {a0!r} + {a1!r}*x
g(x) = exp({la!r}) * x**{lb!r}
plot '{data}' using 1:2 with points pt 7 ps 0.6 lc rgb '#9999cc' title 'runs (CPU)', \\
     '{med}' using 1:2:3:4 with yerrorlines lw 2 lc rgb '#0000aa' title 'median, quartiles', \\
     f(x) lw 1 dt 2 lc rgb '#aa0000' title sprintf('linear fit %.4f + %.4f N', {a0!r}, {a1!r}), \\
     g(x) lw 1 dt 3 lc rgb '#008800' title sprintf('power fit N^%.2f', {lb!r})
""")
    lines = [
        "## Timing study (paper Fig. 12)",
        "",
        f"Made by `{command_line('timing_study.sh', a.quick)}` on {stamp()}: N ∈ {{{', '.join(map(str, ns))}}}, "
        f"{cells_per_n} generated facing cell(s) per N × {len(seeds)} seed(s), "
        "`solve --preset paper --threads 1` (150 members, 400 generations), "
        f"{a.jobs} run(s) at a time. CPU = user + sys of the run's process (wait4 rusage); "
        "wall = its elapsed time (inflated when the machine is loaded: see the load average).",
        "",
        "| N | runs | CPU median (s) | CPU quartiles (s) | wall median (s) | evaluations (median) |",
        "|---:|---:|---:|---:|---:|---:|",
    ]
    for s in summary:
        lines.append(f"| {s['n']} | {s['runs']} | {fmt(s['cpu_median_s'])} | "
                     f"{fmt(s['cpu_q1_s'])} … {fmt(s['cpu_q3_s'])} | {fmt(s['wall_median_s'])} | "
                     f"{s['evaluations_median']:.0f} |")
    lines += ["",
              f"Least squares over all {len(runs)} runs: log(CPU) = {la:.3f} + **{lb:.3f}**·log(N) "
              f"(R² = {lr2:.3f}), so CPU time grows like N^{lb:.2f}; linear fit CPU = {a0:.4f} + "
              f"{a1:.4f}·N s (R² = {ar2:.3f}). Wall time: exponent {wb:.3f} (R² = {wr2:.3f}).",
              ""]
    lines.append("![CPU time vs N](img/timing.png)" if plotted else
                 "(No plot: gnuplot was not installed when this ran.)")
    lines.append("")
    lines.append("Raw figures: `out/studies/timing.csv`, `out/studies/timing_summary.csv`.")
    update_doc(a.doc, "timing", "\n".join(lines))
    print("\n".join(lines))


# ----------------------------------------------------------------------------- island study

BASE_GENERATIONS = 400
BASE_POPULATION = 150


def study_island(a: argparse.Namespace) -> None:
    out = a.out_dir
    work = out / "island"
    work.mkdir(parents=True, exist_ok=True)
    n_seeds = 4 if a.quick else 20
    n_points = 18
    cfg = generate(a.cli, n_points, 18, work / "facing_n18.json")
    settings = [(1, "none")] + [(k, t) for k in (2, 4, 8) for t in ("ring", "fully_connected")]
    if a.quick:
        settings = [(1, "none"), (2, "ring"), (4, "fully_connected")]
    threads = max(1, a.threads)

    # Equal evaluations: every island keeps the paper's 150 members (so selection pressure, migrant
    # share and operator rates are those of the paper) and the generation budget is divided by K,
    # so K·150·(400/K) = 60 000 evaluations for every K.
    # Equal wall time: the paper's generation budget is lifted and each run stops at --time-limit,
    # set to the median wall time of the one-island equal-evaluation runs (all on `threads` threads).
    def equal_evals(job):
        (k, topo), seed = job
        tag = f"evals_k{k}_{topo}_s{seed}"
        return dict(mode="equal_evaluations", islands=k, topology=topo, seed=seed, **ga_run(
            a.cli, cfg, seed, work / f"{tag}.json", threads=threads, history=work / f"{tag}.csv",
            extra=["--islands", str(k), "--topology", topo, "--generations",
                   str(BASE_GENERATIONS // k)]))

    seeds = list(range(1, n_seeds + 1))
    runs = [equal_evals(((k, t), s)) for k, t in settings for s in seeds]
    time_limit = statistics.median(r["reported_wall_s"] or r["wall_s"] for r in runs
                                   if r["islands"] == 1)
    time_limit = max(0.05, round(time_limit, 3))

    def equal_time(job):
        (k, topo), seed = job
        tag = f"time_k{k}_{topo}_s{seed}"
        return dict(mode="equal_wall_time", islands=k, topology=topo, seed=seed, **ga_run(
            a.cli, cfg, seed, work / f"{tag}.json", threads=threads, history=work / f"{tag}.csv",
            extra=["--islands", str(k), "--topology", topo, "--generations", "1000000",
                   "--time-limit", str(time_limit)]))

    runs += [equal_time(((k, t), s)) for k, t in settings for s in seeds]
    write_csv(out / "island.csv", runs)

    lines = [
        "## Island study",
        "",
        f"Made by `{command_line('island_study.sh', a.quick)}` on {stamp()}: one generated facing "
        f"cell with N = {n_points} (`generate --points 18 --seed 18`), {n_seeds} seeds per setting, "
        f"`solve --preset paper --threads {threads}`, runs one after another.",
        "",
        "* **Equal evaluations**: each island keeps the paper's 150 members and the 400 generations "
        "are divided by the island count K (K·150·400/K = 60 000 evaluations for every K), so the "
        "per-island dynamics (selection, migrant share, rates) stay the paper's and only the split "
        "of the budget changes.",
        f"* **Equal wall time**: no generation budget, each run stops at `--time-limit {time_limit}` "
        "(the median wall time of the one-island equal-evaluation runs).",
        "",
        "Final objective E (= cycle time when collision-free); sign test = paired two-sided exact "
        "binomial test against one island over the same seeds (ties dropped); W/L = seeds where "
        "the setting is better / worse than one island.",
        "",
        "| Mode | K | Topology | median E | Q1 … Q3 | collision-free | median members (evaluator calls) | "
        "W/L vs K=1 | sign-test p |",
        "|---|---:|---|---:|---:|---:|---:|---:|---:|",
    ]
    summary = []
    for mode in ("equal_evaluations", "equal_wall_time"):
        base = {r["seed"]: r["objective"] for r in runs if r["mode"] == mode and r["islands"] == 1}
        for k, topo in settings:
            rs = sorted((r for r in runs if r["mode"] == mode and r["islands"] == k
                         and r["topology"] == topo), key=lambda r: r["seed"])
            objs = [r["objective"] for r in rs]
            w, l, p = sign_test(objs, [base[r["seed"]] for r in rs]) if k > 1 else (0, 0, math.nan)
            s = {"mode": mode, "islands": k, "topology": topo, "median": statistics.median(objs),
                 "q1": quantile(objs, 0.25), "q3": quantile(objs, 0.75),
                 "collision_free": sum(1 for r in rs if r["collisions"] == 0), "runs": len(rs),
                 "evaluations_median": statistics.median(r["evaluations"] for r in rs),
                 "members_median": statistics.median(r["members"] for r in rs),
                 "wins": w, "losses": l, "p": p}
            summary.append(s)
            lines.append(f"| {mode.replace('_', ' ')} | {k} | {topo} | {fmt(s['median'])} | "
                         f"{fmt(s['q1'])} … {fmt(s['q3'])} | {s['collision_free']}/{s['runs']} | "
                         f"{s['members_median']:.0f} ({s['evaluations_median']:.0f}) | "
                         + (f"{w}/{l} | {p:.3g} |" if k > 1 else "– | – |"))
    write_csv(out / "island_summary.csv", summary)

    # Convergence: median over seeds of the best E against evaluations, per setting.
    img = a.doc.parent / "img" / "island_convergence.png"
    img.parent.mkdir(parents=True, exist_ok=True)
    plots = []
    for k, topo in settings:
        curve = convergence(work, "evals", k, topo, seeds)
        dat = work / f"conv_k{k}_{topo}.dat"
        dat.write_text("".join(f"{e} {b}\n" for e, b in curve))
        plots.append(f"'{dat}' using 1:2 with lines lw 2 title 'K={k} {topo}'")
    plotted = gnuplot(f"""
set terminal pngcairo size 800,520 noenhanced
set output '{img}'
set title 'Island study, equal evaluations: median best E over {n_seeds} seeds (N = {n_points})'
set xlabel 'members evaluated (evaluator calls + cache hits)'; set ylabel 'best objective E'
set grid; set key top right
plot {', '.join(plots)}
""")
    lines += ["", "![convergence](img/island_convergence.png)" if plotted else
              "(No plot: gnuplot was not installed when this ran.)", "",
              "Raw figures: `out/studies/island.csv`, `out/studies/island_summary.csv`; per-run "
              "histories `out/studies/island/*.csv`."]
    update_doc(a.doc, "island", "\n".join(lines))
    print("\n".join(lines))


def convergence(work: Path, mode: str, k: int, topo: str, seeds: list[int]):
    """Median over seeds of the best E at the evaluation counts of the first seed's history."""
    histories = []
    for s in seeds:
        with open(work / f"{mode}_k{k}_{topo}_s{s}.csv") as f:
            histories.append([(int(r["evaluations"]) + int(r.get("cache_hits") or 0), float(r["best"])) for r in csv.DictReader(f)])
    grid = [e for e, _ in histories[0]]

    def best_at(h, e):
        b = math.inf
        for ev, v in h:
            if ev > e:
                break
            b = v
        return b if b < math.inf else h[0][1]

    return [(e, statistics.median(best_at(h, e) for h in histories)) for e in grid]


# ----------------------------------------------------------------------------- memetic quality

def solve_run(cli: str, config: Path, preset: str, seed: int, out: Path, threads: int,
              time_limit: float | None) -> dict:
    """One `solve` run; with a time limit the generation budget is lifted so the clock stops it.
    `--certify-share 0`: the GA itself, not exact's certification first (docs/model.md §6a)."""
    cmd = [cli, "solve", str(config), "--preset", preset, "--seed", str(seed), "--threads",
           str(threads), "--certify-share", "0", "--quiet", "--out", str(out)]
    if time_limit is not None:
        cmd += ["--time-limit", str(time_limit), "--generations", "100000000"]
    wall, cpu, _ = run_timed(cmd)
    r = load(out)
    return {"objective": r["objective"], "cycle_time_s": r["cycle_time_s"],
            "collisions": r["collisions"], "generations": r["search"].get("generations"),
            "status": r.get("status"), "wall_s": wall, "cpu_s": cpu}


def private_cli(a: argparse.Namespace, name: str) -> Path:
    """The study's work folder under out_dir, with a private copy of the binary in it (a.cli now
    names the copy), so that a rebuild during a long study cannot disturb it."""
    work = a.out_dir / name
    work.mkdir(parents=True, exist_ok=True)
    cli_copy = work / "cellsched"
    tmp = work / ".cellsched.tmp"
    shutil.copy2(a.cli, tmp)
    tmp.replace(cli_copy)  # a rename, so that a copy still running elsewhere is no obstacle
    a.cli = str(cli_copy)
    return work


def reached(objective: float, optimum: float) -> bool:
    """Whether a run's E equals the certified optimum (to the result file's rounding)."""
    return objective <= optimum * (1 + 1e-6)


def study_quality(a: argparse.Namespace) -> None:
    work = private_cli(a, "quality")
    threads = 2
    if a.quick:
        small = [(8, 1), (10, 2)]
        seeds, large_seeds, large_cells = [1, 2], [1], [1]
        short_s, long_s = 0.5, 1.0
    else:
        small = [(n, c) for n in (8, 9, 10, 11, 12) for c in (1, 2, 3, 4)]
        seeds, large_seeds, large_cells = list(range(1, 11)), [1, 2, 3], list(range(1, 11))
        short_s, long_s = 2.0, 10.0
    started = stamp()
    rows: list[dict] = []

    # Part A: N = 8…12 against the certified optimum.
    part_a = []
    for n, c in small:
        cell = generate(a.cli, n, 1000 * n + c, work / f"cell_n{n}_{c}.json")
        ex = work / f"cell_n{n}_{c}.exact.json"
        run_timed([a.cli, "exact", str(cell), "--threads", str(threads), "--budget", "120",
                   "--out", str(ex)])
        e = load(ex)
        tp = work / f"cell_n{n}_{c}.two_phase.json"
        run_timed([a.cli, "two-phase", str(cell), "--out", str(tp)])
        two = load(tp)["objective"]
        certified = bool(e["search"]["certified"])
        optimum = e["objective"]
        runs = {"memetic": [], "paper": [], "paper_eq": []}
        jobs = [(label, preset, seed, limit) for seed in seeds
                for label, preset, limit in (("memetic", "memetic", short_s),
                                             ("paper", "paper", None),
                                             ("paper_eq", "paper", short_s))]

        def one_a(job, cell=cell, n=n, optimum=optimum, certified=certified, two=two):
            label, preset, seed, limit = job
            r = solve_run(a.cli, cell, preset, seed, work / f"run_{cell.stem}_{label}_{seed}.json",
                          threads, limit)
            r.update({"part": "A", "cell": cell.stem, "n": n, "method": label, "seed": seed,
                      "optimum": optimum, "certified": certified, "two_phase": two,
                      "reached": certified and reached(r["objective"], optimum)})
            return r

        for r in parallel(a.jobs, one_a, jobs):
            rows.append(r)
            runs[r["method"]].append(r)
        part_a.append((cell.stem, n, certified, optimum, two, runs))
        print(f"quality: {cell.stem} done", file=sys.stderr)

    # Part B: N = 18, gap to the best known and to the relaxed bound T*.
    part_b = []
    for c in large_cells:
        cell = generate(a.cli, 18, 18000 + c, work / f"cell_n18_{c}.json")
        ex = work / f"cell_n18_{c}.exact.json"
        try:
            run_timed([a.cli, "exact", str(cell), "--threads", str(threads), "--budget", "20",
                       "--max-memory", "4G", "--out", str(ex)])
            e = load(ex)["search"]
            t_star = e.get("relaxed_optimum_s")
            exact_obj = load(ex)["objective"] if e.get("certified") else None
        except RunError:
            t_star, exact_obj = None, None
        tp = work / f"cell_n18_{c}.two_phase.json"
        run_timed([a.cli, "two-phase", str(cell), "--out", str(tp)])
        two = load(tp)["objective"]
        runs = {"memetic": [], "paper_eq": []}
        jobs_b = [(label, preset, seed) for seed in large_seeds
                  for label, preset in (("memetic", "memetic"), ("paper_eq", "paper"))]

        def one_b(job, cell=cell, t_star=t_star, two=two):
            label, preset, seed = job
            r = solve_run(a.cli, cell, preset, seed, work / f"run_{cell.stem}_{label}_{seed}.json",
                          threads, long_s)
            r.update({"part": "B", "cell": cell.stem, "n": 18, "method": label, "seed": seed,
                      "t_star": t_star, "two_phase": two})
            return r

        for r in parallel(a.jobs, one_b, jobs_b):
            rows.append(r)
            runs[r["method"]].append(r)
        candidates = [r["objective"] for rs in runs.values() for r in rs] + [two]
        if exact_obj is not None:
            candidates.append(exact_obj)
        part_b.append((cell.stem, t_star, exact_obj, two, min(candidates), runs))
        print(f"quality: {cell.stem} done", file=sys.stderr)
    write_csv(a.out_dir / "quality.csv", rows)

    # Summary.
    def med(rs, key="objective"):
        return statistics.median(r[key] for r in rs)

    certified_cells = [x for x in part_a if x[2]]
    hits = {m: sum(r["reached"] for x in certified_cells for r in x[5][m]) for m in
            ("memetic", "paper", "paper_eq")}
    total = sum(len(x[5]["memetic"]) for x in certified_cells)
    share = {m: (100.0 * hits[m] / total if total else math.nan) for m in hits}
    paper_wall = [r["wall_s"] for x in part_a for r in x[5]["paper"]]
    eq_wins = sum(1 for x in part_a if med(x[5]["memetic"]) < med(x[5]["paper_eq"]))
    eq_ties = sum(1 for x in part_a if med(x[5]["memetic"]) == med(x[5]["paper_eq"]))
    b_wins = sum(1 for x in part_b if med(x[5]["memetic"]) < med(x[5]["paper_eq"]))
    rel_two_a = [100.0 * (x[4] - med(x[5]["memetic"])) / x[4] for x in part_a]
    rel_two_b = [100.0 * (x[3] - med(x[5]["memetic"])) / x[3] for x in part_b]
    within_1 = sum(1 for x in part_b if med(x[5]["memetic"]) <= 1.01 * x[4])

    L = [f"## Memetic preset against the certified optimum (issue 6)", "",
         f"Command: `{command_line('quality_study.sh', a.quick)}`; {started} at the start, "
         f"{stamp()} at the end. Every run on {threads} threads, {a.jobs} run(s) at a time. The machine "
         "is shared with other engineers' builds and tests, so the wall-time budgets bought less "
         "CPU than on an idle machine: read the load averages with the figures.", "",
         f"Part A: {len(part_a)} generated facing cells, N = 8…12 (`cellsched generate --points N "
         f"--seed 1000·N + c --layout facing`, c = 1…{len(small) // 5 if not a.quick else 1}), "
         f"{len(seeds)} seeds each. `memetic`: `--preset memetic --certify-share 0 --time-limit {short_s:g}`; "
         "`paper`: `--preset paper` at its default budget (400 generations × 150); `paper, equal "
         f"time`: `--preset paper --time-limit {short_s:g}` with the generation cap lifted. "
         "Optimum: `cellsched exact` (certified on "
         f"{len(certified_cells)} of {len(part_a)} cells). A run reaches it when its E is within "
         "a relative 10⁻⁶.", "",
         "| cell | N | certified optimum E | two-phase | memetic median | reached | paper median | "
         "reached | paper equal time median | reached |",
         "|---|---|---|---|---|---|---|---|---|---|"]
    for stem, n, cert, opt, two, runs in part_a:
        def hit(m):
            return f"{sum(r['reached'] for r in runs[m])}/{len(runs[m])}" if cert else "–"
        L.append(f"| {stem} | {n} | {fmt(opt, 4)}{'' if cert else ' (not certified)'} | "
                 f"{fmt(two, 4)} | {fmt(med(runs['memetic']), 4)} | {hit('memetic')} | "
                 f"{fmt(med(runs['paper']), 4)} | {hit('paper')} | {fmt(med(runs['paper_eq']), 4)} | "
                 f"{hit('paper_eq')} |")
    target_a = share["memetic"] >= 95.0
    L += ["",
          f"- **Memetic reaches the certified optimum in {hits['memetic']}/{total} runs "
          f"({fmt(share['memetic'], 1)} %) within {short_s:g} s on {threads} threads** "
          f"(target ≥ 95 %: {'met' if target_a else 'NOT met'}).",
          f"- Paper preset at its default budget: {hits['paper']}/{total} "
          f"({fmt(share['paper'], 1)} %), median wall time {fmt(statistics.median(paper_wall), 2)} s; "
          f"at equal wall time ({short_s:g} s): {hits['paper_eq']}/{total} "
          f"({fmt(share['paper_eq'], 1)} %).",
          f"- Equal wall time, median E per cell: memetic lower on {eq_wins} of {len(part_a)} "
          f"cells, equal on {eq_ties}, higher on {len(part_a) - eq_wins - eq_ties} "
          f"(target: lower on every cell: {'met' if eq_wins == len(part_a) else 'NOT met'}"
          f"{'; equal medians are cells where both reach the optimum' if eq_ties else ''}).",
          f"- Against two-phase: mean relative improvement (two-phase E − memetic median E) / "
          f"two-phase E {fmt(statistics.mean(rel_two_a), 1)} % (median "
          f"{fmt(statistics.median(rel_two_a), 1)} %) on N = 8…12"
          + (f", {fmt(statistics.mean(rel_two_b), 1)} % (median "
             f"{fmt(statistics.median(rel_two_b), 1)} %) on N = 18" if rel_two_b else "")
          + "; a colliding two-phase schedule counts with its penalised E.", ""]
    if part_b:
        L += [f"Part B: {len(part_b)} generated facing cells with N = 18 (seed 18000 + c), "
              f"{len(large_seeds)} seeds each, memetic and paper both with `--time-limit {long_s:g}`. "
              "Best known: the least E of every run of this study on that cell, two-phase and "
              "`exact` where it certified within its 20 s budget (there are no longer runs). "
              "T*: the relaxed optimum from `exact` where its Held–Karp finished.", "",
              "| cell | T* | best known E | memetic median | gap to best | gap to T* | "
              "paper median (equal time) | two-phase |", "|---|---|---|---|---|---|---|---|"]
        for stem, t_star, exact_obj, two, best, runs in part_b:
            m = med(runs["memetic"])
            L.append(f"| {stem} | {fmt(t_star, 4)} | {fmt(best, 4)}"
                     f"{' (certified)' if exact_obj is not None and exact_obj <= best else ''} | "
                     f"{fmt(m, 4)} | {pct(m, best)} | {pct(m, t_star)} | "
                     f"{fmt(med(runs['paper_eq']), 4)} | {fmt(two, 4)} |")
        L += ["",
              f"- **Memetic median within 1 % of the best known on {within_1} of {len(part_b)} cells** "
              f"in {long_s:g} s (target: every cell: "
              f"{'met' if within_1 == len(part_b) else 'NOT met'}); lower median than the paper "
              f"preset at equal time on {b_wins} of {len(part_b)}. Where `exact` did not certify, "
              "the best known is this study's own best run, so there the 1 % figure only says "
              "that the memetic runs agree with each other.", ""]
    update_doc(a.doc, "quality", "\n".join(L))


# ----------------------------------------------------------------------------- many robots

def study_robots(a: argparse.Namespace) -> None:
    """Memetic preset on generated 3-robot cells (N ≤ 10) against `exact`'s certified optimum."""
    work = private_cli(a, "robots")
    threads, limit = 2, 5.0
    if a.quick:
        cells = [("ring", 8, 1, 0.0), ("line", 9, 1, 0.3)]
        seeds, limit = [1, 2], 1.0
    else:
        cells = [(layout, n, c, elig) for layout in ("ring", "line") for n in (8, 9, 10)
                 for c, elig in ((1, 0.0), (2, 0.3))]
        seeds = list(range(1, 6))
    started = stamp()
    rows: list[dict] = []
    table = []
    for layout, n, c, elig in cells:
        stem = f"{layout}3_n{n}_{c}"
        cell = work / f"{stem}.json"
        if not cell.exists():
            subprocess.run([a.cli, "generate", "--points", str(n), "--seed", str(100 * n + c),
                            "--layout", layout, "--robots", "3", "--eligibility", str(elig),
                            "--out", str(cell)], check=True)
        ex = work / f"{stem}.exact.json"
        wall_exact, _, _ = run_timed([a.cli, "exact", str(cell), "--threads", str(threads),
                                      "--budget", "300", "--out", str(ex)])
        e = load(ex)
        certified, optimum = bool(e["search"]["certified"]), e["objective"]

        def one(seed, cell=cell, stem=stem, optimum=optimum, certified=certified, n=n):
            r = solve_run(a.cli, cell, "memetic", seed, work / f"run_{stem}_{seed}.json", threads,
                          limit)
            r.update({"cell": stem, "n": n, "seed": seed, "optimum": optimum,
                      "certified": certified,
                      "reached": certified and reached(r["objective"], optimum)})
            return r

        runs = parallel(a.jobs, one, seeds)
        rows += runs
        table.append((stem, n, elig, certified, optimum, wall_exact, runs))
        print(f"robots: {stem} done", file=sys.stderr)
    write_csv(a.out_dir / "robots.csv", rows)
    cert = [x for x in table if x[3]]
    hits = sum(r["reached"] for x in cert for r in x[6])
    total = sum(len(x[6]) for x in cert)
    share = 100.0 * hits / total if total else math.nan
    L = ["## Three robots: memetic against the certified optimum (issue 13)", "",
         f"Command: `{command_line('robots_study.sh', a.quick)}`; {started} at the start, "
         f"{stamp()} at the end. Cells: `cellsched generate --robots 3 --layout ring|line "
         "--points N --seed 100·N + c --eligibility S` (S = 0.3: that share of the tasks "
         "only for some robots). Optimum: `cellsched exact` (certified on "
         f"{len(cert)} of {len(table)} cells). Memetic: `--preset memetic --certify-share 0 --time-limit {limit:g}` "
         f"on {threads} threads, {len(seeds)} seeds per cell, one run at a time; a run reaches "
         "the optimum when its E is within a relative 10⁻⁶. The machine is shared, so a time "
         "budget buys less CPU than on an idle one.", "",
         "| cell | N | robot-specific share | certified optimum E | exact wall (s) | memetic median E "
         "| reached |", "|---|---|---|---|---|---|---|"]
    for stem, n, elig, c_ok, opt, wall, runs in table:
        med = statistics.median(r["objective"] for r in runs)
        hit = f"{sum(r['reached'] for r in runs)}/{len(runs)}" if c_ok else "–"
        L.append(f"| {stem} | {n} | {elig:g} | {fmt(opt, 4)}{'' if c_ok else ' (not certified)'}"
                 f" | {fmt(wall, 1)} | {fmt(med, 4)} | {hit} |")
    L += ["", f"- **Memetic reaches the certified optimum in {hits}/{total} runs "
          f"({fmt(share, 1)} %) within {limit:g} s on {threads} threads** (target ≥ 95 %: "
          f"{'met' if share >= 95.0 else 'NOT met'}).", ""]
    update_doc(a.doc, "robots", "\n".join(L))


# ----------------------------------------------------------------------------- scale (issue 19)

def validate(cli: str, config: Path, result: Path) -> bool:
    """Whether `cellsched evaluate` recomputes the result's E and collisions."""
    checked = result.with_name(result.stem + ".evaluated.json")
    run_timed([cli, "evaluate", str(config), str(result), "--out", str(checked)])
    r, e = load(result), load(checked)
    return (math.isclose(r["objective"], e["objective"], rel_tol=1e-9)
            and r["collisions"] == e["collisions"])


def plot_gap(points: dict[str, list[tuple[int, float]]], out: Path) -> None:
    """Gap to the bound against N, one line per series: matplotlib, else a hand-written SVG."""
    out.parent.mkdir(parents=True, exist_ok=True)
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(6, 3.6))
        for name, pts in points.items():
            ax.plot([n for n, _ in pts], [g for _, g in pts], marker="o", label=name)
        ax.set_xlabel("tasks N")
        ax.set_ylabel("gap 1 − bound / E (%)")
        ax.set_xscale("log", base=2)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(out)
        plt.close(fig)
        return
    except ImportError:
        pass
    w, h, pad = 600, 360, 50
    ns = sorted({n for pts in points.values() for n, _ in pts}) or [1]
    top = max([g for pts in points.values() for _, g in pts] + [1.0])
    lo, hi = math.log2(ns[0]), math.log2(ns[-1]) if ns[-1] > ns[0] else math.log2(ns[0]) + 1
    def xy(n: float, g: float) -> tuple[float, float]:
        return (pad + (w - 2 * pad) * (math.log2(n) - lo) / (hi - lo),
                h - pad - (h - 2 * pad) * g / top)
    colours = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b"]
    svg = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-size="11">',
           f'<rect width="{w}" height="{h}" fill="white"/>',
           f'<line x1="{pad}" y1="{h - pad}" x2="{w - pad}" y2="{h - pad}" stroke="black"/>',
           f'<line x1="{pad}" y1="{pad}" x2="{pad}" y2="{h - pad}" stroke="black"/>',
           f'<text x="{w / 2}" y="{h - 12}" text-anchor="middle">tasks N</text>',
           f'<text x="14" y="{h / 2}" transform="rotate(-90 14 {h / 2})" text-anchor="middle">'
           'gap 1 − bound / E (%)</text>']
    for n in ns:
        x, _ = xy(n, 0)
        svg.append(f'<text x="{x:.1f}" y="{h - pad + 14}" text-anchor="middle">{n}</text>')
    for k in range(5):
        g = top * k / 4
        _, y = xy(ns[0], g)
        svg.append(f'<text x="{pad - 4}" y="{y + 4:.1f}" text-anchor="end">{g:.0f}</text>')
    for k, (name, pts) in enumerate(points.items()):
        c = colours[k % len(colours)]
        path = " ".join(f"{x:.1f},{y:.1f}" for x, y in (xy(n, g) for n, g in pts))
        svg.append(f'<polyline points="{path}" fill="none" stroke="{c}"/>')
        for n, g in pts:
            x, y = xy(n, g)
            svg.append(f'<circle cx="{x:.1f}" cy="{y:.1f}" r="3" fill="{c}"/>')
        svg.append(f'<text x="{w - pad - 150}" y="{pad + 14 * k}" fill="{c}">{name}</text>')
    svg.append("</svg>")
    out.write_text("\n".join(svg) + "\n")


def gap_to(bound: float, e: float, collisions: int) -> float:
    """1 − bound / E for a collision-free schedule; NaN where it collides (E is a penalty)."""
    return 1.0 - bound / e if collisions == 0 else math.nan


def study_scale(a: argparse.Namespace) -> None:
    """Memetic (10 s, 60 s), two-phase and the lower bound on generated cells of N = 25…200 tasks,
    two and four robots; every schedule validated with `cellsched evaluate`."""
    work = private_cli(a, "scale")
    threads = 2
    sizes = [int(x) for x in a.points.split(",")] if a.points else [25, 50, 100, 200]
    robots = [2, 4]
    limits = [10.0] if a.quick else [10.0, 60.0]
    seeds = [1] if a.quick else [1, 2, 3]
    # s; two-phase grows steeply with N
    two_phase_limit = a.two_phase_limit or (30 if a.quick else 600)
    started = stamp()
    rows: list[dict] = []
    table = []
    for m in robots:
        for n in sizes:
            layout = "facing" if m == 2 else "line"
            stem = f"{layout}{m}_n{n}"
            cell = work / f"{stem}.json"
            if not cell.exists():
                subprocess.run([a.cli, "generate", "--points", str(n), "--seed", "1", "--layout",
                                layout, "--robots", str(m), "--out", str(cell)], check=True)
            bound_out = work / f"{stem}.bound.json"
            run_timed([a.cli, "exact", str(cell), "--bound-only", "--out", str(bound_out)])
            b = load(bound_out)["search"]
            bound, bound_s = b["relaxed_lower_bound_s"], b.get("bound_time_s")
            two = work / f"{stem}.two_phase.json"
            two_e, two_coll, two_ok = None, 0, True
            if not two.exists():  # kept from an earlier run of the study (it is deterministic)
                try:
                    subprocess.run([a.cli, "two-phase", str(cell), "--out", str(two)], check=True,
                                   timeout=two_phase_limit, stdout=subprocess.DEVNULL)
                except subprocess.TimeoutExpired:
                    print(f"scale: two-phase on {stem} over {two_phase_limit} s, left out",
                          file=sys.stderr)
            if two.exists():
                t = load(two)
                two_e, two_coll, two_ok = t["objective"], t["collisions"], validate(a.cli, cell, two)
            runs = {}
            for limit in limits:
                runs[limit] = []
                for seed in seeds:
                    out = work / f"run_{stem}_{limit:g}_{seed}.json"
                    if a.reuse and out.exists():  # --reuse: the run already on disk
                        x = load(out)
                        r = {"objective": x["objective"], "collisions": x["collisions"],
                             "generations": x["search"].get("generations")}
                    else:
                        r = solve_run(a.cli, cell, "memetic", seed, out, threads, limit)
                    r.update({"cell": stem, "n": n, "robots": m, "seed": seed, "limit_s": limit,
                              "bound_s": bound, "valid": validate(a.cli, cell, out),
                              "gap": gap_to(bound, r["objective"], r["collisions"])})
                    runs[limit].append(r)
                    rows.append(r)
            table.append((stem, n, m, bound, bound_s, (two_e, two_coll), two_ok, runs))
            print(f"scale: {stem} done", file=sys.stderr)
    # A run over some sizes only (--points) gets its own section, CSV and plot beside the full one.
    name = "scale" + ("-n" + a.points.replace(",", "-") if a.points else "")
    base = name.replace("-", "_")
    write_csv(a.out_dir / f"{base}.csv", rows)
    img = ROOT / "docs" / "img" / f"{base}_gap.svg"

    def median_run(rs: list[dict]) -> tuple[float, int]:
        """The median E over the seeds and that run's collisions (a lower E never collides more)."""
        r = sorted(rs, key=lambda r: r["objective"])[(len(rs) - 1) // 2]
        return r["objective"], r["collisions"]

    def shown(e: float | None, coll: int, bound: float) -> str:
        """E and the gap as table cells; a colliding schedule's E is its penalty, so no gap."""
        if e is None:
            return "– | –"
        if coll > 0:
            return f"collides ({coll}) | –"
        return f"{fmt(e, 3)} | {100.0 * gap_to(bound, e, coll):.1f} %"

    series: dict[str, list[tuple[int, float]]] = {}
    for _, n, m, bound, _, (two_e, two_coll), _, runs in table:
        for limit, rs in runs.items():
            med, coll = median_run(rs)
            if coll == 0:
                series.setdefault(f"memetic {limit:g} s, M = {m}", []).append(
                    (n, 100.0 * gap_to(bound, med, coll)))
        if two_e is not None and two_coll == 0:
            series.setdefault(f"two-phase, M = {m}", []).append(
                (n, 100.0 * gap_to(bound, two_e, two_coll)))
    if len(sizes) > 1:  # one size makes no plot against N
        plot_gap(series, img)
    reused = ""
    if a.reuse:  # when the memetic runs were really made: their files' times
        times = sorted(os.path.getmtime(work / f"run_{x['cell']}_{x['limit_s']:g}_{x['seed']}.json")
                       for x in rows)
        span = [time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime(t)) for t in (times[0], times[-1])]
        reused = f" (table re-made with --reuse; the memetic runs ended {span[0]} – {span[1]})"
    all_valid = all(r["valid"] for r in rows) and all(x[6] for x in table)
    L = ["## Search that scales: gap to the lower bound against N (issue 19"
         f"{', N = ' + a.points if a.points else ''})", "",
         f"Command: `{command_line('scale_study.sh', a.quick)}"
         f"{' --points ' + a.points if a.points else ''}{' --reuse' if a.reuse else ''}` "
         f"({'quick mode: one seed, 10 s only' if a.quick else 'full: 3 seeds, 10 s and 60 s'}); "
         f"{started} at the start, {stamp()} at the end{reused}. Cells: `cellsched generate --points N "
         "--seed 1 --layout facing` (M = 2) or `--layout line --robots 4` (M = 4). Bound: `exact "
         "--bound-only` (search.relaxed_lower_bound_s, docs/model.md §7). Memetic: `solve "
         f"--preset memetic --certify-share 0 --time-limit L --generations 100000000 --threads {threads}`, one run "
         "at a time on the shared machine, so a time budget buys less CPU than on an idle one. "
         "Gap = 1 − bound / E (E: the median run over the seeds, generations of each run in "
         "brackets); *collides (k)*: the schedule has k collisions, so its E is a penalty and no "
         "gap is given. Every schedule (memetic and two-phase) was re-evaluated with `cellsched "
         "evaluate`: "
         f"{'all agree (same E and collisions)' if all_valid else 'SOME DISAGREE (see the CSV)'}."
         f" Two-phase is left out (–) where it took over {two_phase_limit} s.",
         "", "| cell | N | M | bound (s) | bound time (s) | two-phase E | gap | "
         + " | ".join(f"memetic {lim:g} s: median E (generations) | gap" for lim in limits) + " |",
         "|---|---|---|---|---|---|---|" + "---|---|" * len(limits)]
    for stem, n, m, bound, bound_s, (two_e, two_coll), _, runs in table:
        cells = []
        for limit in limits:
            med, coll = median_run(runs[limit])
            gens = "/".join(str(r["generations"]) for r in runs[limit])
            e_cell, gap_cell = shown(med, coll, bound).split(" | ")
            cells.append(f"{e_cell} ({gens}) | {gap_cell}")
        L.append(f"| {stem} | {n} | {m} | {fmt(bound, 3)} | {fmt(bound_s, 3)} | "
                 f"{shown(two_e, two_coll, bound)} | " + " | ".join(cells) + " |")
    if len(sizes) > 1:
        L += ["", f"![gap to the bound against N](img/{img.name})"]
    L += ["", f"Raw figures: `out/studies/{base}.csv`.", ""]
    update_doc(a.doc, name, "\n".join(L))


# ----------------------------------------------------------------------------- main

# ----------------------------------------------------------------------------- pagmo2 peer

def study_peer(a: argparse.Namespace) -> None:
    peer = Path(a.cli).parent / "bench" / "peer_pagmo"
    if not peer.exists():
        raise SystemExit(f"studies: {peer} is missing: install libpagmo-dev (scripts/setup.sh) "
                         "and rebuild")
    raw = a.out_dir / "peer_pagmo.json"
    a.out_dir.mkdir(parents=True, exist_ok=True)
    args = ["--points", "18", "--cell-seed", "1", "--islands", "4", "--population", "150",
            "--generations", "100", "--seeds", "20", "--threads", str(a.threads), "--sga", "both",
            "--count-repeats", "--memetic"]
    if a.quick:
        args = ["--points", "10", "--islands", "2", "--population", "40", "--generations", "20",
                "--seeds", "3", "--threads", str(a.threads), "--sga", "both", "--count-repeats", "--memetic"]
    cmd = [str(peer), *args, "--json", str(raw)]
    p = subprocess.run(cmd, stdout=subprocess.PIPE)
    if p.returncode != 0:
        raise RunError(f"{' '.join(cmd)} exited with {p.returncode}")
    shown = "build/bench/peer_pagmo " + " ".join(args)
    body = (f"## Peer: pagmo2\n\nMade by `{command_line('peer_study.sh', a.quick)}` on {stamp()}, "
            f"which runs `{shown}`. Both sides get the same cell, evaluator, island count, "
            "population, generations, ring migration and threads; every run is timed on its own "
            "(wall and process CPU time). *Members* are the schedules a search assessed: for "
            "cellsched its evaluator calls plus its cache hits, for pagmo its fitness calls (pagmo "
            "has no cache, so they are all evaluator calls). The last column is the share of "
            "(pagmo run, cellsched run) pairs in which the pagmo run ends with the lower E.\n\n"
            + p.stdout.decode() + f"\nRaw figures: `out/studies/{raw.name}`.\n")
    update_doc(Path(a.doc), "peer", body)


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("study", choices=["compare", "timing", "island", "peer", "quality", "robots",
                                     "scale"])
    p.add_argument("--cli", required=True, help="path of the cellsched binary")
    p.add_argument("--quick", action="store_true", help="few cells and seeds, for smoke testing")
    p.add_argument("--jobs", type=int, default=None,
                   help="runs at a time (default: 2 for compare, 1 for timing, island and quality)")
    p.add_argument("--threads", type=int, default=min(2, os.cpu_count() or 1),
                   help="solver threads per run (island study, peer)")
    p.add_argument("--points", default=None,
                   help="scale: comma-separated task counts (default 25,50,100,200)")
    p.add_argument("--reuse", action="store_true",
                   help="scale: take the memetic runs already in out_dir instead of running them")
    p.add_argument("--two-phase-limit", type=int, default=None,
                   help="scale: seconds two-phase may take per cell (default 30 quick, else 600)")
    p.add_argument("--out-dir", type=Path, default=ROOT / "out" / "studies")
    p.add_argument("--doc", type=Path, default=ROOT / "docs" / "studies.md")
    a = p.parse_args()
    a.cli = str(Path(a.cli).resolve())
    if a.jobs is None:
        a.jobs = min(2, os.cpu_count() or 1) if a.study == "compare" else 1
    start = time.perf_counter()
    {"compare": study_compare, "timing": study_timing, "island": study_island,
     "peer": study_peer, "quality": study_quality, "robots": study_robots,
     "scale": study_scale}[a.study](a)
    print(f"studies: {a.study} took {time.perf_counter() - start:.0f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
