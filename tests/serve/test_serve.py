#!/usr/bin/env python3
"""`cellsched serve` over real HTTP on 127.0.0.1 (docs/model.md §10), with only Python's stdlib.

usage: test_serve.py CELLSCHED SOURCE_DIR [unittest args, e.g. Lifecycle]
"""
import http.client
import json
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import unittest

CLI = ""
SOURCE = ""


def write_json(path, value):
    with open(path, "w") as f:
        json.dump(value, f)


def config(name="paper_case1.json"):
    with open(os.path.join(SOURCE, "configs", name)) as f:
        return json.load(f)


class Server:
    """A `cellsched serve` process on a free port with its own --data directory."""

    def __init__(self, data, *extra):
        self.data = data
        start = os.path.getsize(data + ".log") if os.path.exists(data + ".log") else 0
        self.log = open(os.path.join(data + ".log"), "ab")
        self.proc = subprocess.Popen(
            [CLI, "serve", "--listen", "127.0.0.1:0", "--data", data, *extra],
            stdout=self.log, stderr=self.log)
        self.port = None
        deadline = time.time() + 20
        while time.time() < deadline and self.port is None:
            with open(data + ".log") as f:
                f.seek(start)
                found = re.findall(r"listening on http://127\.0\.0\.1:(\d+)", f.read())
            if found:
                self.port = int(found[-1])
            elif self.proc.poll() is not None:
                raise RuntimeError("serve exited: " + open(data + ".log").read())
            else:
                time.sleep(0.05)
        if self.port is None:
            raise RuntimeError("serve did not start")

    def request(self, method, path, body=None, headers=None, raw=None, timeout=30):
        conn = http.client.HTTPConnection("127.0.0.1", self.port, timeout=timeout)
        data = raw if raw is not None else (None if body is None else json.dumps(body))
        conn.request(method, path, body=data, headers=headers or {})
        res = conn.getresponse()
        text = res.read().decode()
        conn.close()
        try:
            parsed = json.loads(text) if text else None
        except json.JSONDecodeError:
            parsed = text
        return res.status, parsed

    def kill9(self):
        self.proc.send_signal(signal.SIGKILL)
        self.proc.wait()

    def stop(self):
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                self.kill9()
        self.log.close()


def wait_for(server, job_id, condition, timeout=60):
    deadline = time.time() + timeout
    while time.time() < deadline:
        status, job = server.request("GET", "/jobs/" + job_id)
        if status == 200 and condition(job):
            return job
        time.sleep(0.05)
    raise AssertionError("timed out waiting on job " + job_id + ": " + json.dumps(job))


def ended(job):
    return job["status"] not in ("queued", "running")


class ServeTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="cellsched-serve-")
        self.servers = []

    def tearDown(self):
        for s in self.servers:
            s.stop()
        shutil.rmtree(self.tmp, ignore_errors=True)

    def server(self, name="data", *extra):
        s = Server(os.path.join(self.tmp, name), *extra)
        self.servers.append(s)
        return s

    def solve_cli(self, cfg, options):
        """The same job run by `cellsched solve`: its result JSON."""
        path = os.path.join(self.tmp, "cli-config.json")
        merged = dict(cfg)
        merged["search"] = {**cfg.get("search", {}), **options}
        with open(path, "w") as f:
            json.dump(merged, f)
        out = os.path.join(self.tmp, "cli-result.json")
        subprocess.run([CLI, "solve", path, "--quiet", "--out", out], check=True)
        with open(out) as f:
            return json.load(f)


LONG = {"generations": 1000000, "population": 30, "islands": 2, "migrants": 3, "seed": 5}


class Lifecycle(ServeTest):
    def test_submit_poll_events_stop_and_the_result_validates(self):
        s = self.server()
        status, created = s.request("POST", "/jobs", {"config": config(), "options": LONG})
        self.assertEqual(status, 202, created)
        job_id = created["id"]
        self.assertRegex(job_id, r"^[0-9a-f]{32}$")
        wait_for(s, job_id, lambda j: j["status"] == "running" and j["generation"] > 0)
        # Server-Sent Events: progress at least once a second.
        conn = http.client.HTTPConnection("127.0.0.1", s.port, timeout=10)
        conn.request("GET", created["links"]["events"])
        res = conn.getresponse()
        self.assertEqual(res.status, 200)
        self.assertIn("text/event-stream", res.getheader("Content-Type"))
        times, generations, names, t0 = [], [], [], time.time()
        while time.time() - t0 < 2.5:
            line = res.fp.readline().decode()
            if line.startswith("event: "):
                names.append(line[7:].strip())
            if line.startswith("data: "):
                times.append(time.time())
                generations.append(json.loads(line[6:])["generation"])
        conn.close()
        self.assertGreaterEqual(len(times), 3, "at least 1 Hz")
        gaps = [b - a for a, b in zip(times, times[1:])]
        self.assertLess(max(gaps), 1.3, gaps)
        self.assertGreater(generations[-1], generations[0], "progress changes")
        self.assertEqual(names[0], "best", "the best so far comes first")
        self.assertIn("progress", names)
        # The list and the best so far while it runs.
        status, listing = s.request("GET", "/jobs")
        self.assertEqual([j["id"] for j in listing["jobs"]], [job_id])
        status, best = s.request("GET", created["links"]["result"])
        self.assertEqual((status, best["status"]), (200, "running"))
        # DELETE stops within 1 s and keeps the best so far.
        t0 = time.time()
        status, stopped = s.request("DELETE", "/jobs/" + job_id)
        self.assertLess(time.time() - t0, 1.0)
        self.assertEqual((status, stopped["status"]), (200, "interrupted"))
        status, result = s.request("GET", created["links"]["result"])
        self.assertEqual((status, result["status"]), (200, "interrupted"))
        # The result validates with `cellsched evaluate`, to the same objective.
        cfg_path, res_path = os.path.join(self.tmp, "c.json"), os.path.join(self.tmp, "r.json")
        write_json(cfg_path, config())
        write_json(res_path, result)
        ev = subprocess.run([CLI, "evaluate", cfg_path, res_path], capture_output=True, text=True)
        self.assertEqual(ev.returncode, 0, ev.stderr)
        self.assertEqual(json.loads(ev.stdout)["objective"], result["objective"])
        # POST /evaluate gives the same.
        status, scored = s.request("POST", "/evaluate", {"config": config(), "schedule": result})
        self.assertEqual((status, scored["objective"]), (200, result["objective"]))
        status, report = s.request("GET", created["links"]["report"])
        self.assertEqual(status, 200)
        self.assertIn("<html", report)


class Certification(ServeTest):
    def test_a_memetic_job_on_a_small_cell_is_certified_first_as_solve_does(self):
        s = self.server()
        options = {"preset": "memetic", "seed": 3}
        status, created = s.request("POST", "/jobs", {"config": config(), "options": options})
        self.assertEqual(status, 202, created)
        job = wait_for(s, created["id"], ended)
        self.assertEqual((job["status"], job["generation"]), ("completed", 0))
        status, result = s.request("GET", created["links"]["result"])
        self.assertEqual(status, 200)
        self.assertTrue(result["search"]["certified"])
        self.assertEqual(result["search"]["certify"]["stop_reason"], "optimal")
        cli = self.solve_cli(config(), options)
        self.assertTrue(cli["search"]["certified"])
        self.assertEqual(result["objective"], cli["objective"])
        self.assertEqual(result["robots"], cli["robots"])


class Restart(ServeTest):
    def test_kill9_then_restart_finishes_every_job_as_if_never_killed(self):
        s = self.server("data", "--checkpoint-every", "0")
        a_opts = {"generations": 1500, "population": 30, "islands": 2, "migrants": 3, "seed": 3,
                  "migration_interval": 7}
        b_opts = {"generations": 50, "population": 20, "islands": 1, "seed": 4}
        _, a = s.request("POST", "/jobs", {"config": config(), "options": a_opts})
        _, b = s.request("POST", "/jobs", {"config": config("paper_case2.json"), "options": b_opts})
        wait_for(s, a["id"], lambda j: j["generation"] >= 300)
        s.kill9()
        self.assertTrue(os.path.exists(os.path.join(s.data, "jobs", a["id"], "checkpoint.json")))
        s2 = self.server("data", "--checkpoint-every", "0")
        _, listing = s2.request("GET", "/jobs")
        self.assertEqual([j["id"] for j in listing["jobs"]], [a["id"], b["id"]])
        self.assertEqual(listing["jobs"][1]["status"], "queued")
        a_done = wait_for(s2, a["id"], ended)
        with open(s.data + ".log") as f:
            self.assertIn("job " + a["id"] + ": resumed from its checkpoint", f.read())
        b_done = wait_for(s2, b["id"], ended)
        self.assertEqual((a_done["status"], b_done["status"]), ("completed", "completed"))
        self.assertLessEqual(a_done["finished_s"], b_done["finished_s"], "FIFO order")
        _, served = s2.request("GET", "/jobs/" + a["id"] + "/result")
        reference = self.solve_cli(config(), a_opts)
        self.assertEqual(json.dumps(served["robots"]), json.dumps(reference["robots"]))
        self.assertEqual(repr(served["objective"]), repr(reference["objective"]))
        self.assertEqual([r["best"] for r in served["history"]],
                         [r["best"] for r in reference["history"]])
        # Finished jobs are still served after another restart.
        s2.stop()
        s3 = self.server("data")
        status, again = s3.request("GET", "/jobs/" + a["id"] + "/result")
        self.assertEqual((status, again["objective"]), (200, served["objective"]))


    def test_sigterm_saves_the_running_job_and_a_restart_finishes_it(self):
        s = self.server("data")
        opts = {"generations": 20000, "population": 30, "islands": 2, "migrants": 3, "seed": 3}
        _, a = s.request("POST", "/jobs", {"config": config(), "options": opts})
        wait_for(s, a["id"], lambda j: j["generation"] >= 200)
        s.stop()
        self.assertEqual(s.proc.returncode, 0)
        s2 = self.server("data")
        done = wait_for(s2, a["id"], ended)
        self.assertEqual(done["status"], "completed")
        with open(s.data + ".log") as f:
            self.assertIn("job " + a["id"] + ": resumed from its checkpoint", f.read())
        _, served = s2.request("GET", "/jobs/" + a["id"] + "/result")
        reference = self.solve_cli(config(), opts)
        self.assertEqual(json.dumps(served["robots"]), json.dumps(reference["robots"]))
        self.assertEqual(repr(served["objective"]), repr(reference["objective"]))


class BadRequests(ServeTest):
    def setUp(self):
        super().setUp()
        self.s = self.server("data", "--max-queued", "1")

    def tearDown(self):
        status, _ = self.s.request("GET", "/healthz")
        self.assertEqual(status, 200, "the server still serves")
        super().tearDown()

    def test_invalid_json_names_line_and_column(self):
        status, body = self.s.request("POST", "/jobs", raw='{"config": {\n  "tasks": [1,, 2]}}')
        self.assertEqual(status, 400)
        self.assertIn("request body: line 2, column", body["error"])

    def test_a_bad_config_gets_the_message_the_cli_gives(self):
        cfg = config()
        cfg["tasks"][1]["dwell_s"] = -1
        path = os.path.join(self.tmp, "bad.json")
        write_json(path, cfg)
        cli = subprocess.run([CLI, "solve", path, "--quiet"], capture_output=True, text=True)
        self.assertEqual(cli.returncode, 2)
        status, body = self.s.request("POST", "/jobs", {"config": cfg})
        self.assertEqual(status, 400)
        expected = cli.stderr.strip().replace("cellsched: error: ", "").replace(path, "config")
        self.assertEqual(body["error"], expected)
        self.assertIn("task id", body["error"])

    def test_unknown_or_bad_options(self):
        status, body = self.s.request("POST", "/jobs", {"config": config(), "options": {"x": 1}})
        self.assertEqual(status, 400)
        self.assertIn("options: /x: unknown search setting", body["error"])
        status, body = self.s.request("POST", "/jobs",
                                      {"config": config(), "options": {"population": 1}})
        self.assertEqual(status, 400)
        self.assertIn("/search/population", body["error"])
        status, body = self.s.request("POST", "/jobs", {"configs": {}})
        self.assertEqual(status, 400)

    def test_a_body_over_16_mib_is_413(self):
        status, _ = self.s.request("POST", "/jobs", raw="x" * (16 * 1024 * 1024 + 1))
        self.assertEqual(status, 413)

    def test_unknown_ids_and_paths_are_404(self):
        for path in ["/jobs/" + "0" * 32, "/jobs/" + "0" * 32 + "/result", "/jobs/../jobs.sqlite",
                     "/jobs/%2e%2e%2fjobs.sqlite", "/jobs/ABC", "/nothing"]:
            status, _ = self.s.request("GET", path)
            self.assertEqual(status, 404, path)

    def test_wrong_methods_are_405(self):
        for method, path in [("PUT", "/jobs"), ("DELETE", "/jobs"), ("POST", "/healthz"),
                             ("GET", "/evaluate"), ("POST", "/jobs/" + "0" * 32)]:
            status, _ = self.s.request(method, path)
            self.assertEqual(status, 405, method + " " + path)

    def test_a_full_queue_is_429(self):
        body = {"config": config(), "options": LONG}
        status, running = self.s.request("POST", "/jobs", body)
        self.assertEqual(status, 202)
        wait_for(self.s, running["id"], lambda j: j["status"] == "running")
        status, first = self.s.request("POST", "/jobs", body)  # queued: the queue is full
        self.assertEqual(status, 202)
        first = first["id"]
        status, body = self.s.request("POST", "/jobs", body)
        self.assertEqual(status, 429)
        self.assertIn("the queue is full", body["error"])
        self.assertEqual(self.s.request("DELETE", "/jobs/" + first)[1]["status"], "interrupted")

    def test_stalled_clients_time_out(self):
        stalled = []
        for _ in range(4):
            c = socket.create_connection(("127.0.0.1", self.s.port))
            c.sendall(b"GET /healthz HTTP/1.1\r\nHost: x\r\n")  # never finished
            stalled.append(c)
        t0 = time.time()
        self.assertEqual(self.s.request("GET", "/jobs")[0], 200)
        self.assertLess(time.time() - t0, 1.0)
        for c in stalled:  # answered (408 or 400) and closed by the server's read timeout
            c.settimeout(10)
            while c.recv(4096):
                pass
            c.close()
        self.assertLess(time.time() - t0, 8.0)


class Token(ServeTest):
    def test_every_request_but_healthz_needs_the_token(self):
        token = os.path.join(self.tmp, "token")
        with open(token, "w") as f:
            f.write("s3cret-token\n")
        s = self.server("data", "--token-file", token)
        self.assertEqual(s.request("GET", "/healthz")[0], 200)
        self.assertEqual(s.request("GET", "/jobs")[0], 401)
        self.assertEqual(s.request("GET", "/jobs", headers={"Authorization": "Bearer nope"})[0],
                         401)
        self.assertEqual(s.request("GET", "/jobs",
                                   headers={"Authorization": "Bearer s3cret-token"})[0], 200)
        self.assertEqual(s.request("POST", "/jobs", {"config": config()})[0], 401)


if __name__ == "__main__":
    CLI, SOURCE = sys.argv[1], sys.argv[2]
    unittest.main(argv=[sys.argv[0]] + sys.argv[3:], verbosity=2)
