#!/usr/bin/env python3
"""Load on `cellsched serve` (bench/RESULTS.md): 20 clients poll GET /jobs/ID at 100 requests/s in
total for 10 s while 2 jobs run; prints the latency percentiles, then each job's members/s against
the same solve from the CLI (run alone, before the service starts).

usage: serve_load.py CELLSCHED CONFIG [--generations G] [--threads T]
"""
import argparse
import http.client
import json
import os
import re
import subprocess
import tempfile
import threading
import time


def request(port, method, path, body=None):
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
    conn.request(method, path, body=None if body is None else json.dumps(body))
    res = conn.getresponse()
    data = res.read()
    conn.close()
    return res.status, json.loads(data)


def start_server(cli, data, threads):
    log_path = data + ".log"
    log = open(log_path, "wb")
    proc = subprocess.Popen([cli, "serve", "--listen", "127.0.0.1:0", "--data", data, "--jobs", "2",
                             "--threads", str(threads)], stdout=log, stderr=log)
    for _ in range(400):
        found = re.findall(r"listening on http://127\.0\.0\.1:(\d+)", open(log_path).read())
        if found:
            return proc, int(found[0])
        time.sleep(0.05)
    raise RuntimeError("serve did not start")


def poll(port, path, rate, seconds, latencies):
    """One client: `rate` requests a second for `seconds`, each on a new connection."""
    conn_start = time.time()
    n = 0
    while time.time() - conn_start < seconds:
        due = conn_start + n / rate
        if due > time.time():
            time.sleep(due - time.time())
        t0 = time.perf_counter()
        status, _ = request(port, "GET", path)
        latencies.append(((time.perf_counter() - t0) * 1000, status))
        n += 1


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("cli")
    ap.add_argument("config")
    ap.add_argument("--generations", type=int, default=40000)
    ap.add_argument("--threads", type=int, default=1)
    a = ap.parse_args()
    cfg = json.load(open(a.config))
    options = {"generations": a.generations, "population": 40, "islands": 2, "migrants": 4}
    tmp = tempfile.mkdtemp(prefix="cellsched-load-")
    # The same solve from the CLI, alone.
    merged = dict(cfg, search={**cfg.get("search", {}), **options, "seed": 1})
    json.dump(merged, open(os.path.join(tmp, "cfg.json"), "w"))
    subprocess.run([a.cli, "solve", os.path.join(tmp, "cfg.json"), "--quiet", "--threads",
                    str(a.threads), "--out", os.path.join(tmp, "cli.json")], check=True)
    cli_rate = json.load(open(os.path.join(tmp, "cli.json")))["search"]["members_per_s"]
    proc, port = start_server(a.cli, os.path.join(tmp, "data"), a.threads)
    try:
        ids = [request(port, "POST", "/jobs", {"config": cfg, "options": dict(options, seed=1)})[1]["id"]
               for _ in range(2)]
        time.sleep(1.0)
        latencies = []
        clients = [threading.Thread(target=poll, args=(port, "/jobs/" + ids[i % 2], 5.0, 10.0, latencies))
                   for i in range(20)]
        for c in clients:
            c.start()
        for c in clients:
            c.join()
        running = [request(port, "GET", "/jobs/" + i)[1]["status"] for i in ids]
        while any(request(port, "GET", "/jobs/" + i)[1]["status"] in ("queued", "running") for i in ids):
            time.sleep(0.2)
        rates = [request(port, "GET", "/jobs/" + i + "/result")[1]["search"]["members_per_s"] for i in ids]
    finally:
        proc.terminate()
        proc.wait()
    ms = sorted(l for l, _ in latencies)
    pct = lambda p: ms[min(len(ms) - 1, int(p / 100 * len(ms)))]
    errors = sum(1 for _, s in latencies if s != 200)
    print(f"requests {len(ms)} in 10 s ({len(ms) / 10:.0f}/s), errors {errors}, jobs during the load: {running}")
    print(f"latency ms: p50 {pct(50):.2f}  p90 {pct(90):.2f}  p99 {pct(99):.2f}  max {ms[-1]:.2f}")
    print(f"members/s: CLI alone {cli_rate:.0f}; service jobs {rates[0]:.0f}, {rates[1]:.0f} "
          f"({100 * (rates[0] / cli_rate - 1):+.1f} %, {100 * (rates[1] / cli_rate - 1):+.1f} %)")


if __name__ == "__main__":
    main()
