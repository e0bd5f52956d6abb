#!/usr/bin/env python3
"""Fuzz a real `granular serve` with mutated sweep bodies and worker-protocol messages.

Starts `granular serve --jobs 0` on a fresh database in a temporary folder, sends N sweep bodies
(POST /api/campaigns) and N worker messages (lease, heartbeat, provenance, checkpoint, fail,
release, extend, cancel, retry), each either a byte mutation or a structural mutation (values of
the wrong type, out-of-range numbers, deep nesting, long and control-character strings, unknown
and duplicate keys) of a valid one, and checks what a careful client expects of a service that
holds a core-year of results:

- every request gets an HTTP answer (no reset, no timeout), and none is a 5xx;
- every error answer is a JSON object with "error";
- the server process is alive at the end and /api/health answers 200;
- the store still opens and passes `PRAGMA quick_check`.

Exit status 0 when all hold; otherwise 1, with the first failures printed.

    scripts/fuzz_serve.py [--binary build/bin/granular] [--sweeps 10000] [--messages 10000] [--seed 1]
"""
import argparse
import http.client
import json
import os
import random
import socket
import sqlite3
import subprocess
import sys
import tempfile
import time

VALID_SWEEP = {
    "name": "fuzz-base",
    "grid": {"S": [100, 1000], "I": {"logspace": [0.001, 0.1], "count": 5}, "mu_p": [0.0, 0.4]},
    "system": {"grains": 150, "height": 14, "polydispersity": 0.2, "restitution": 0.5, "seed": 1},
    "convergence": {"transient_strain": 1, "min_strain": 2, "max_strain": 4, "rel_tol": 0.05},
    "measure": {"sample_strain": 0.02},
}

INTERESTING_VALUES = [
    None, True, False, 0, -1, 1, -0.0, 1e-300, 1e300, 1e308, -1e308, 2**63, -(2**63), 2**64, 0.5, 3.7, "", "x",
    "\u00e9", "\x00", "\x1b[31mred", "line\nbreak", "\ud7ff", "a" * 10000, [], {}, [None], [1e300], {"": 1},
    {"logspace": [0, 0], "count": 3}, {"logspace": [1e-9, 1e9], "count": 1000000}, {"linspace": [0.1, 0.2], "count": -1},
]

BYTES_INTERESTING = list(b'{}[]",:\\\x00\xc3\xa9\xff\x80-e0')
FRAGMENTS = [b"\xc3\xa9", b'"\xc3\xa9"', b"1e400", b"-0", b"null", b"true", b"[]", b"{}", b'"\\u00', b'"\\ud800"',
             b"\xe2\x82", b"\xf0\x9f\x98\x80", b"NaN", b"Infinity", b'"name": "dup", "name": "dup2"']


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def byte_mutation(rng, text: bytes) -> bytes:
    data = bytearray(text)
    for _ in range(1 + rng.randrange(3)):
        at = rng.randrange(len(data)) if data else 0
        op = rng.randrange(6)
        if op == 0 and data:
            del data[at:at + 1 + rng.randrange(4)]
        elif op == 1:
            data[at:at] = bytes([rng.choice(BYTES_INTERESTING)])
        elif op == 2:
            data[at:at] = rng.choice(FRAGMENTS)
        elif op == 3 and data:
            data[at] = rng.randrange(256)
        elif op == 4:
            del data[at:]
        elif data:
            data[at:at] = data[at:at + 1 + rng.randrange(8)]
    return bytes(data)


def paths_of(value, prefix=()):
    yield prefix
    if isinstance(value, dict):
        for k, v in value.items():
            yield from paths_of(v, prefix + (k,))
    elif isinstance(value, list):
        for i, v in enumerate(value):
            yield from paths_of(v, prefix + (i,))


def set_path(root, path, new):
    if not path:
        return new
    node = root
    for p in path[:-1]:
        node = node[p]
    node[path[-1]] = new
    return root


def deep(rng):
    depth = rng.choice([10, 63, 64, 65, 200, 5000, 70000])
    opener, closer = rng.choice([("[", "]"), ('{"a":', "}")])
    return (opener * depth + "1" + closer * depth).encode()


def structural_mutation(rng, message):
    """A valid message with one to three values replaced, keys added, or the whole made deep."""
    if rng.random() < 0.04:
        return deep(rng)
    value = json.loads(json.dumps(message))
    for _ in range(1 + rng.randrange(3)):
        paths = list(paths_of(value))
        path = rng.choice(paths)
        op = rng.randrange(5)
        if op <= 2:
            value = set_path(value, path, json.loads(json.dumps(rng.choice(INTERESTING_VALUES))))
        elif op == 3:
            node = value
            for p in path:
                node = node[p]
            if isinstance(node, dict):
                node[rng.choice(["nosuch", "maxstrain", "grains ", "Name", "\u00e9"])] = json.loads(json.dumps(rng.choice(INTERESTING_VALUES)))
        else:
            node = value
            for p in path:
                node = node[p]
            if isinstance(node, list) and node:
                del node[rng.randrange(len(node))]
            elif isinstance(node, dict) and node:
                del node[rng.choice(list(node))]
    text = json.dumps(value).encode()
    if rng.random() < 0.1 and text.startswith(b"{") and len(text) > 2:
        # A duplicate key, which a dict cannot express.
        text = b'{"name": "dup-a", ' + text[1:]
    return text


class ServerDied(Exception):
    pass


class Fuzzer:
    def __init__(self, args):
        self.args = args
        self.rng = random.Random(args.seed)
        self.failures = []
        self.statuses = {}
        self.sent = 0

    def connect(self):
        self.http = http.client.HTTPConnection("127.0.0.1", self.port, timeout=60)

    def request(self, method, path, body=None, content_type="application/json"):
        self.sent += 1
        headers = {"Content-Type": content_type} if body is not None else {}
        for attempt in range(2):
            try:
                self.http.request(method, path, body=body, headers=headers)
                answer = self.http.getresponse()
                data = answer.read()
                break
            except (ConnectionError, http.client.HTTPException, socket.timeout) as e:
                if attempt == 1 or self.server.poll() is not None:
                    self.fail(f"{method} {path}: no answer ({type(e).__name__}: {e})", body)
                    if self.server.poll() is not None:
                        raise ServerDied(f"serve exited with {self.server.returncode} on {method} {path}")
                    self.connect()
                    return None, None
                # The server may close a kept-alive connection between requests: one reconnect.
                self.http.close()
                self.connect()
        self.statuses[answer.status] = self.statuses.get(answer.status, 0) + 1
        if answer.status >= 500:
            self.fail(f"{method} {path}: {answer.status} {data[:300]!r}", body)
        elif answer.status >= 400:
            try:
                error = json.loads(data)
                if not isinstance(error, dict) or "error" not in error:
                    raise ValueError("no error key")
            except ValueError:
                self.fail(f"{method} {path}: {answer.status} with a body that is not a JSON error: {data[:200]!r}", body)
        return answer.status, data

    def fail(self, what, body):
        if len(self.failures) < 20:
            shown = body[:200] if isinstance(body, (bytes, str)) else body
            self.failures.append(f"{what}\n    body: {shown!r}")
        else:
            self.failures.append(what)

    def lease(self):
        status, data = self.request("POST", "/api/work/lease", json.dumps({"worker": "fuzz"}).encode())
        if status == 200:
            answer = json.loads(data)
            return answer["run_id"], answer["lease_id"]
        # Nothing ready: the base campaign back (the fuzz cancels it now and then) with more
        # strain, and its runs come back.
        self.request("POST", "/api/campaigns/fuzz-base/resume", b"{}")
        self.max_strain = getattr(self, "max_strain", 4) + 1
        self.request("POST", "/api/campaigns/fuzz-base/extend", json.dumps({"max_strain": self.max_strain}).encode())
        return None

    def sweeps(self, count):
        base = json.dumps(VALID_SWEEP).encode()
        for n in range(count):
            sweep = dict(VALID_SWEEP, name=f"fuzz-{n % 50}")
            if self.rng.random() < 0.5:
                body = byte_mutation(self.rng, json.dumps(sweep).encode())
            else:
                body = structural_mutation(self.rng, sweep)
            content_type = self.rng.choice(["application/json", "application/x-www-form-urlencoded", "text/plain"])
            self.request("POST", "/api/campaigns", body, content_type)
            self.progress("sweep bodies", n, count)
        del base

    def messages(self, count):
        lease = None
        templates = {
            "heartbeat": {"strain": 0.5, "mu": 0.31, "mu_err": 0.01},
            "provenance": {"note": "started", "host": "fuzz", "code_version": "v1", "compiler_flags": "-O3", "seed": 1},
            "fail": {"message": "fuzz"},
            "release": {},
            "lease": {"worker": "fuzz"},
            "extend": {"max_strain": 8},
            "cancel": {},
            "resume": {},
            "retry": {},
            "checkpoint": None,
        }
        for n in range(count):
            if lease is None:
                lease = self.lease()
            kind = self.rng.choice(list(templates))
            template = templates[kind]
            if template is None:
                body = byte_mutation(self.rng, b"GRANULAR checkpoint" + bytes(self.rng.randrange(256) for _ in range(64)))
                content_type = "application/octet-stream"
            elif self.rng.random() < 0.5:
                body = byte_mutation(self.rng, json.dumps(template).encode())
                content_type = "application/json"
            else:
                body = structural_mutation(self.rng, template)
                content_type = "application/json"
            run_id, lease_id = lease if lease else ("0123456789abcdef", 1)
            if self.rng.random() < 0.1:
                lease_id = self.rng.choice([0, -1, 2**70, "x", "", lease_id + 1 if isinstance(lease_id, int) else 1])
            if self.rng.random() < 0.05:
                run_id = self.rng.choice(["0", "f" * 64, "0123456789abcdef"])
            if kind == "lease":
                path = "/api/work/lease"
            elif kind in ("extend", "cancel", "retry", "resume"):
                path = f"/api/campaigns/{self.rng.choice(['fuzz-base', 'fuzz-1', '1', 'nosuch'])}/{kind}"
            else:
                query = f"?lease={lease_id}"
                if kind == "checkpoint":
                    query += f"&strain={self.rng.choice(['0.5', '-1', 'nan', 'inf', '1e308', 'x', ''])}"
                path = f"/api/work/{run_id}/{kind}{query}"
            status, data = self.request("POST", path, body, content_type)
            if kind in ("fail", "release") and status == 200 or kind == "cancel" and status == 200:
                lease = None
            elif status == 200 and data:
                try:
                    answer = json.loads(data)
                    if isinstance(answer, dict) and answer.get("outcome") not in (None, "stored"):
                        lease = None
                except ValueError:
                    pass
            self.progress("worker messages", n, count)

    def progress(self, what, n, count):
        if (n + 1) % 1000 == 0 or n + 1 == count:
            print(f"fuzz: {what} {n + 1}/{count}, answers {dict(sorted(self.statuses.items()))}, "
                  f"failures {len(self.failures)}", flush=True)

    def run(self):
        with tempfile.TemporaryDirectory(prefix="granular-fuzz-") as folder:
            db = os.path.join(folder, "fuzz.db")
            self.port = free_port()
            log = open(os.path.join(folder, "serve.log"), "w+")
            self.server = subprocess.Popen([self.args.binary, "serve", "--db", db, "--port", str(self.port), "--jobs", "0"],
                                           stdout=log, stderr=subprocess.STDOUT)
            try:
                self.wait_ready()
                self.connect()
                status, _ = self.request("POST", "/api/campaigns", json.dumps(VALID_SWEEP).encode())
                if status not in (200, 201):
                    self.fail(f"the base campaign was refused ({status})", None)
                try:
                    self.sweeps(self.args.sweeps)
                    self.messages(self.args.messages)
                except ServerDied as e:
                    self.failures.append(str(e))
                alive = self.server.poll() is None
                if not alive:
                    self.failures.append(f"serve exited with {self.server.returncode}")
                else:
                    status, _ = self.request("GET", "/api/health")
                    if status != 200:
                        self.failures.append(f"/api/health answered {status} after the fuzz")
            finally:
                if self.server.poll() is None:
                    self.server.terminate()
                    self.server.wait(timeout=60)
                log.seek(0)
                tail = log.read()[-2000:]
            try:
                check = sqlite3.connect(db).execute("PRAGMA quick_check").fetchone()[0]
                if check != "ok":
                    self.failures.append(f"the store fails quick_check: {check}")
            except sqlite3.Error as e:
                self.failures.append(f"the store does not open: {e}")
        print(f"fuzz: {self.sent} requests, answers {dict(sorted(self.statuses.items()))}")
        if self.failures:
            print(f"fuzz: {len(self.failures)} failures; the first:", *self.failures[:20], sep="\n  ")
            print("serve's log (tail):\n" + tail)
            return 1
        print("fuzz: zero 5xx, zero dropped connections, server healthy, store passes quick_check")
        return 0

    def wait_ready(self):
        deadline = time.time() + 30
        while time.time() < deadline:
            if self.server.poll() is not None:
                raise SystemExit(f"serve exited with {self.server.returncode} before answering")
            try:
                c = http.client.HTTPConnection("127.0.0.1", self.port, timeout=2)
                c.request("GET", "/api/health")
                if c.getresponse().status == 200:
                    return
            except OSError:
                time.sleep(0.1)
        raise SystemExit("serve did not answer /api/health within 30 s")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--binary", default=os.path.join(os.path.dirname(__file__), "..", "build", "bin", "granular"))
    parser.add_argument("--sweeps", type=int, default=10000, help="mutated sweep bodies (default 10000)")
    parser.add_argument("--messages", type=int, default=10000, help="mutated worker messages (default 10000)")
    parser.add_argument("--seed", type=int, default=1)
    sys.exit(Fuzzer(parser.parse_args()).run())


if __name__ == "__main__":
    main()
