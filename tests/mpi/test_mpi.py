#!/usr/bin/env python3
"""cellsched-mpi against in-process `cellsched solve` (docs/model.md §6b), over real Open MPI jobs
on this machine: the same islands and seed give the same result for 1, 2 and 3 ranks (3 does not
divide 4 islands) and any --threads per rank, and a checkpoint written by R ranks resumes with
R' ranks or in-process to the same result.

    test_mpi.py CELLSCHED CELLSCHED_MPI MPIEXEC SOURCE_DIR CASE

CASE: Paper | Memetic | Checkpoint | Stop | Signal | Died. Exit 0 when it holds, 1 (with the
difference) otherwise.
"""
import json
import os
import shutil
import subprocess
import signal
import sys
import tempfile
import time

CLI, MPI_CLI, MPIEXEC, SOURCE, CASE = sys.argv[1:6]
# Open MPI refuses to start as root unless both of these say so (CI runs as root in a throwaway
# container; the variables change nothing for other users).
ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
           OMPI_MCA_rmaps_base_oversubscribe="1")
# Fields that differ between runs of the same search: the clock, and where it ran.
RUN_FIELDS = ("wall_time_s", "members_per_s", "threads", "ranks", "rank_islands", "exchanges",
              "shared_bytes", "state_exchanges", "state_bytes", "share_s")


def solve(ranks, config, out, *args):
    """`solve` in-process (ranks = 0) or under mpirun with that many ranks; returns the result."""
    cmd = [CLI] if ranks == 0 else [MPIEXEC, "--oversubscribe", "-np", str(ranks), MPI_CLI]
    cmd += ["solve", config, "--out", out, *args]
    done = subprocess.run(cmd, env=ENV, capture_output=True, text=True, timeout=240)
    if done.returncode != 0:
        sys.exit(f"{' '.join(cmd)}: exit {done.returncode}\n{done.stderr[-3000:]}")
    with open(out, encoding="utf-8") as f:
        return json.load(f)


def without_run_fields(result):
    for key in RUN_FIELDS:
        result["search"].pop(key, None)
    return result


def expect_same(a, b, what):
    a, b = without_run_fields(a), without_run_fields(b)
    if a != b:
        for key in sorted(set(a) | set(b)):
            if a.get(key) != b.get(key):
                print(f"{what}: '{key}' differs:\n  {str(a.get(key))[:300]}\n  {str(b.get(key))[:300]}")
        sys.exit(1)


def generated(tmp, points, *extra):
    path = os.path.join(tmp, f"cell{points}.json")
    subprocess.run([CLI, "generate", "--points", str(points), "--seed", "4", "--out", path, *extra],
                   check=True, capture_output=True)
    return path


def case_paper(tmp):
    config = generated(tmp, 14)
    args = ["--islands", "4", "--generations", "40", "--seed", "5"]
    base = solve(0, config, os.path.join(tmp, "in.json"), *args, "--threads", "2")
    for ranks, threads in ((1, 1), (2, 1), (3, 1), (2, 2)):
        got = solve(ranks, config, os.path.join(tmp, f"r{ranks}.json"), *args, "--threads",
                    str(threads))
        if got["search"].get("ranks", 1) != ranks or (ranks > 1 and len(got["search"]["rank_islands"]) != ranks):
            sys.exit(f"{ranks} ranks: the search block says {got['search'].get('ranks')}")
        expect_same(json.loads(json.dumps(base)), got, f"{ranks} rank(s) × {threads} thread(s)")


def case_memetic(tmp):
    config = generated(tmp, 24, "--layout", "line", "--robots", "3")
    # --certify-share 0: exact's certification first runs in one process only (model.md §6a).
    args = ["--preset", "memetic", "--island-presets", "memetic,paper", "--islands", "5",
            "--generations", "8", "--seed", "2", "--certify-share", "0"]
    base = solve(0, config, os.path.join(tmp, "in.json"), *args, "--threads", "2")
    for ranks, more in ((2, ()), (3, ("--checkpoint", os.path.join(tmp, "m.ckpt"), "--checkpoint-every", "0"))):
        got = solve(ranks, config, os.path.join(tmp, f"r{ranks}.json"), *args, "--threads", "1", *more)
        expect_same(json.loads(json.dumps(base)), got, f"memetic and paper islands, {ranks} ranks")


def case_checkpoint(tmp):
    config = generated(tmp, 14)
    args = ["--islands", "4", "--seed", "5"]
    ckpt_in, ckpt_2 = os.path.join(tmp, "in.ckpt"), os.path.join(tmp, "r2.ckpt")
    solve(0, config, os.path.join(tmp, "a.json"), *args, "--generations", "20", "--checkpoint", ckpt_in)
    # Every epoch checkpointed (the whole states gathered between epochs too): the same last state.
    solve(2, config, os.path.join(tmp, "b.json"), *args, "--generations", "20", "--checkpoint", ckpt_2,
          "--checkpoint-every", "0")
    with open(ckpt_in, encoding="utf-8") as f:
        state_in = json.load(f)
    with open(ckpt_2, encoding="utf-8") as f:
        state_2 = json.load(f)
    for s in (state_in, state_2):  # the clock, and the checksum that covers it
        s["state"].pop("elapsed_s", None)
        s.pop("checksum", None)
    if state_in != state_2:
        sys.exit("the checkpoint of 2 ranks differs from the in-process one")
    # Resumed (cache empty either way) in-process from the in-process checkpoint, and with 3 ranks
    # and in-process from the 2-rank one: the same run.
    base = solve(0, config, os.path.join(tmp, "c.json"), *args, "--generations", "40", "--resume", ckpt_in)
    for ranks in (3, 0):
        copy = os.path.join(tmp, f"copy{ranks}.ckpt")
        shutil.copy(ckpt_2, copy)
        got = solve(ranks, config, os.path.join(tmp, f"d{ranks}.json"), *args, "--generations", "40",
                    "--resume", copy)
        expect_same(json.loads(json.dumps(base)), got, f"2-rank checkpoint resumed with {ranks or 'no'} ranks")


def case_stop(tmp):
    config = generated(tmp, 14)
    got = solve(2, config, os.path.join(tmp, "t.json"), "--islands", "4", "--generations",
                "100000000", "--time-limit", "1.5", "--threads", "1")
    if got["search"]["status"] != "time_limit" or got["search"]["generations"] < 1:
        sys.exit(f"time limit over 2 ranks: status {got['search']['status']}")
    # Bad input is reported once, by rank 0, with exit code 2 from the job (and no rank left
    # waiting in a collective for it).
    broken = os.path.join(tmp, "broken.json")
    with open(broken, "w") as f:
        f.write('{"robots": 3}')
    cases = [(what, [config, option, os.path.join(tmp, "no-such-dir", "x.json")])
             for what, option in (("unwritable --out", "--out"),
                                  ("unwritable --checkpoint", "--checkpoint"))]
    cases += [("a bad config", [broken]), ("a bad option", [config, "--checkpoint-every", "-1"])]
    for what, args in cases:
        bad = subprocess.run([MPIEXEC, "--oversubscribe", "-np", "3", MPI_CLI, "solve", *args],
                             env=ENV, capture_output=True, text=True, timeout=60)
        if bad.returncode != 2 or bad.stderr.count("cellsched: error:") != 1:
            sys.exit(f"{what} over 3 ranks: exit {bad.returncode}, stderr:\n{bad.stderr[-2000:]}")
    if "/robots: expected an array" not in bad.stderr and "--checkpoint-every" not in bad.stderr:
        sys.exit(f"a bad option over 3 ranks: no message naming it:\n{bad.stderr[-2000:]}")


# A run of about a second with small populations, stopped near its start (a resumed run must keep
# the budget, so a shorter budget makes the resumed runs shorter).
LONG_RUN = ["--islands", "4", "--population", "40", "--generations", "600"]


def start_job(ranks, config, out, ckpt, *args):
    """A LONG_RUN `solve` over `ranks` ranks in the background, once its best-so-far file (and
    with --checkpoint-every its first checkpoint) is there; returns the job and each rank's pid.
    Rank 0 writes the best so far after the first exchange, so every rank is in the search (its
    signal handlers set) by then."""
    cmd = [MPIEXEC, "--oversubscribe", "-np", str(ranks), MPI_CLI, "solve", config, "--out", out,
           "--checkpoint", ckpt, *LONG_RUN, "--threads", "1", *args]
    job = subprocess.Popen(cmd, env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    files = [out, ckpt] if "--checkpoint-every" in args else [out]
    while not all(os.path.exists(f) for f in files):
        if job.poll() is not None or time.monotonic() > deadline:
            job.kill()
            sys.exit(f"{' '.join(cmd)}: no best-so-far file and checkpoint (exit {job.poll()})")
        time.sleep(0.01)
    return job, rank_pids(job.pid, ranks)


def rank_pids(mpirun_pid, ranks):
    """{rank: pid} of the job's processes (their OMPI_COMM_WORLD_RANK)."""
    pids = {}
    for name in os.listdir("/proc"):
        if not name.isdigit():
            continue
        try:
            with open(f"/proc/{name}/stat", encoding="utf-8") as f:
                parent = int(f.read().rsplit(")", 1)[1].split()[1])
            with open(f"/proc/{name}/environ", "rb") as f:
                env = dict(v.split(b"=", 1) for v in f.read().split(b"\0") if b"=" in v)
        except (OSError, ValueError, IndexError):
            continue
        if parent == mpirun_pid and b"OMPI_COMM_WORLD_RANK" in env:
            pids[int(env[b"OMPI_COMM_WORLD_RANK"])] = int(name)
    if sorted(pids) != list(range(ranks)):
        sys.exit(f"found the ranks {sorted(pids)} of mpirun {mpirun_pid}, not 0…{ranks - 1}")
    return pids


def wait_job(job, what):
    try:
        _, err = job.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        job.kill()
        sys.exit(f"{what}: the job still runs 60 s later (a rank waits for ever?)")
    return job.returncode, err


def expect_resumable(tmp, config, ckpt, result_path, ranks):
    """The result file is a whole result, and the checkpoint resumes with `ranks` ranks and
    in-process to the same result."""
    with open(result_path, encoding="utf-8") as f:
        result = json.load(f)
    if not result.get("robots") or "objective" not in result:
        sys.exit(f"{result_path} is no whole result: {str(result)[:300]}")
    got = []
    for r in (0, ranks):
        copy = os.path.join(tmp, f"resume{r}.ckpt")
        shutil.copy(ckpt, copy)
        got.append(solve(r, config, os.path.join(tmp, f"resumed{r}.json"), *LONG_RUN, "--resume", copy))
    if got[0]["search"]["status"] != "completed":
        sys.exit(f"the resumed run ended {got[0]['search']['status']}")
    expect_same(got[0], got[1], f"the checkpoint resumed in-process and with {ranks} ranks")
    return result


def case_signal(tmp):
    # SIGTERM to rank 2 of 3 alone: it asks the others to stop, all stop at their next generation,
    # rank 0 writes the best so far and the final checkpoint, and the job exits 130 (every rank's
    # code). The checkpoint resumes in-process and with 2 ranks to the same result.
    config = generated(tmp, 14)
    out, ckpt = os.path.join(tmp, "s.json"), os.path.join(tmp, "s.ckpt")
    job, pids = start_job(3, config, out, ckpt)
    os.kill(pids[2], signal.SIGTERM)
    code, err = wait_job(job, "SIGTERM to rank 2")
    if code != 130:
        sys.exit(f"SIGTERM to rank 2: exit {code}, stderr:\n{err[-2000:]}")
    result = expect_resumable(tmp, config, ckpt, out, 2)
    if result["search"]["status"] != "interrupted" or result["search"]["generations"] >= 600:
        sys.exit(f"SIGTERM to rank 2: status {result['search']['status']} after "
                 f"{result['search']['generations']} generations")


def case_died(tmp):
    # kill -9 of rank 1: mpirun ends the job at once, saying which rank died; rank 0's files,
    # written atomically, are whole and resume.
    config = generated(tmp, 14)
    out, ckpt = os.path.join(tmp, "k.json"), os.path.join(tmp, "k.ckpt")
    job, pids = start_job(2, config, out, ckpt, "--checkpoint-every", "0")
    os.kill(pids[1], signal.SIGKILL)
    code, err = wait_job(job, "kill -9 of rank 1")
    if code == 0 or "rank 1" not in err or "signal 9" not in err:
        sys.exit(f"kill -9 of rank 1: exit {code}, stderr:\n{err[-2000:]}")
    expect_resumable(tmp, config, ckpt, out, 3)


with tempfile.TemporaryDirectory() as tmp:
    {"Paper": case_paper, "Memetic": case_memetic, "Checkpoint": case_checkpoint,
     "Stop": case_stop, "Signal": case_signal, "Died": case_died}[CASE](tmp)
print(f"Mpi.{CASE}: ok")
