#!/usr/bin/python3
"""Soak test of `fluoray serve`: random valid and hostile requests on loopback.

    scripts/soak_serve.py [--binary build/fluoray] [--minutes 10] [--clients 3]

Serves a folder holding two small generated volumes (NRRD, 64x64x32 u8 and 48x40x24 u16,
two channels), with a file beside the folder that must never be served, and runs
CLIENTS threads that each send, for MINUTES, a random mix of

- valid requests: open a session, turn the view, change the transfer function, frames
  (preview and full, up to 128x128, PNG and JPEG), stills, histograms, auto-contrast,
  scene reads, dataset listings, closing the session; several clients render at once;
- hostile requests: JSON that does not parse or nests deeply, bodies of the wrong
  type, path traversal (`..`, absolute paths, URL-encoded dots, NUL bytes, symlinks out
  of the root), image sizes far beyond the limit or zero or negative, unknown routes,
  methods and session ids, scene patches with values out of
  range or arrays beyond the scene's, bodies beyond the size limit (bounded: 2 MiB),
  histograms with bad bins, movies of absurd frame counts;
- query strings of garbage after a frame request.

Query strings of garbage after a valid frame request ("odd") are not errors by design
(unknown parameters are ignored): they must get an answer that is not a 5xx.

Checks: the server stays up (every request answered); every hostile request is answered
with a 4xx status; no valid request gets a 5xx; the server's resident memory (VmRSS,
sampled every 5 s) stays under 1 GiB and does not grow: the peak of the last third of
the run exceeds the peak of the first third by at most 48 MiB. Prints the counts per
status, the RSS samples' first, peak and last values, and exits non-zero on a failure.
"""
import argparse
import http.client
import json
import os
import random
import re
import shutil
import struct
import subprocess
import sys
import tempfile
import threading
import time
import urllib.parse


def write_nrrd(path, w, h, d, channels, bits, seed):
    rng = random.Random(seed)
    kind = "uint8" if bits == 8 else "uint16"
    sizes = ("%d %d %d %d" % (channels, w, h, d)) if channels > 1 else "%d %d %d" % (w, h, d)
    dims = 4 if channels > 1 else 3
    head = ("NRRD0004\ntype: %s\ndimension: %d\nsizes: %s\nendian: little\nencoding: raw\n"
            "spacings: %s1 1 2\n\n" % (kind, dims, sizes, "nan " if channels > 1 else ""))
    top = (1 << bits) - 1
    out = bytearray()
    for z in range(d):
        for y in range(h):
            for x in range(w):
                r = ((x - w / 2) ** 2 + (y - h / 2) ** 2 + (2 * (z - d / 2)) ** 2) ** 0.5
                for c in range(channels):
                    v = max(0, int(top * (1 - r / (w / 2)))) if r < w / 2 else rng.randrange(top // 8)
                    out += struct.pack("<B" if bits == 8 else "<H", (v >> c) & top)
    with open(path, "wb") as f:
        f.write(head.encode() + bytes(out))


class Client:
    def __init__(self, port):
        self.port = port
        self.conn = None

    def call(self, method, path, body=None, raw=None, headers=None):
        data = raw if raw is not None else (None if body is None else json.dumps(body).encode())
        h = {"Content-Type": "application/json"}
        h.update(headers or {})
        for attempt in range(2):
            try:
                if self.conn is None:
                    self.conn = http.client.HTTPConnection("127.0.0.1", self.port, timeout=120)
                self.conn.request(method, path, body=data, headers=h)
                r = self.conn.getresponse()
                payload = r.read()
                if r.getheader("Connection", "").lower() == "close":
                    self.conn.close()
                    self.conn = None
                return r.status, payload
            except (ConnectionError, http.client.HTTPException, OSError):
                # The server may close a connection after an error answer (a body over the
                # limit); one reconnect, then it counts as no answer.
                if self.conn:
                    self.conn.close()
                self.conn = None
                if attempt == 1:
                    return None, b""
        return None, b""


class Stats:
    def __init__(self):
        self.lock = threading.Lock()
        self.counts = {}  # (kind, status) -> n
        self.failures = []

    def add(self, kind, name, status, payload):
        with self.lock:
            key = (kind, status)
            self.counts[key] = self.counts.get(key, 0) + 1
            bad = status is None or (kind == "hostile" and not 400 <= status < 500) or (
                kind != "hostile" and status >= 500)
            if bad and len(self.failures) < 50:
                self.failures.append("%s %s -> %s %s" % (kind, name, status, payload[:200]))


HOSTILE_DATASETS = ["../secret.nrrd", "/etc/passwd", "%2e%2e/secret.nrrd", "a\u0000b.nrrd",
                    "link_out.nrrd", "..", "", "nowhere.nrrd", "ball.nrrd/../../secret.nrrd",
                    "x" * 5000]


def hostile(c, sid, rng):
    """One hostile request: (name, method, path, body or raw)."""
    k = rng.randrange(20)
    s = "/api/sessions/%s" % sid
    if k == 0:
        return "bad json", "POST", "/api/sessions", None, b'{"dataset": "ball.nrrd"'
    if k == 1:
        return "deep nesting", "PATCH", s + "/scene", None, b"[" * 10000 + b"]" * 10000
    if k == 2:
        d = rng.choice(HOSTILE_DATASETS)
        return "traversal " + repr(d[:40]), "POST", "/api/sessions", {"dataset": d}, None
    if k == 3:
        d = urllib.parse.quote(rng.choice(HOSTILE_DATASETS[:4]), safe="")
        return "traversal in path", "GET", "/api/datasets/" + d, None, None
    if k == 4:
        size = rng.choice(["100000x100000", "0x0", "-5x10", "9000x9000", "64x", "x", "1e9x2"])
        return "frame size " + size, "GET", s + "/frame?size=" + size, None, None
    if k == 5:
        size = rng.choice(["100000x100000", "0x16", "8193x8"])
        return "still size " + size, "GET", s + "/still?size=" + size + "&format=png", None, None
    if k == 6:
        return "unknown route", rng.choice(["GET", "POST"]), "/api/" + rng.choice(
            ["nope", "sessions/x/y/z", "datasets/../../etc", "jobs/999999"]), None, None
    if k == 7:
        return "unknown session", "GET", "/api/sessions/%032x/frame" % rng.getrandbits(128), None, None
    if k == 8:
        return "wrong method", rng.choice(["PUT", "PATCH", "DELETE"]), "/api/datasets", None, None
    if k == 9:
        return "patch out of range", "PATCH", s + "/scene", {"layers": [{"group": {"channels": [
            {"alpha": rng.choice([2, -1, "x", 1e30])}]}}]}, None
    if k == 10:
        return "patch array beyond", "PATCH", s + "/scene", {"layers": [{}] * 50}, None
    if k == 11:
        return "huge view size", "PATCH", s + "/scene", {"view": {"size": [1 << 30, 1 << 30]}}, None
    if k == 12:
        return "body over limit", "PATCH", s + "/scene", None, b"{" + b" " * (2 << 20) + b"}"
    if k == 13:
        return "body not an object", "POST", "/api/sessions", None, b"[1,2,3]"
    if k == 14:
        bins = rng.choice(["0", "-1", "7", "1000000", "abc"])
        return "histogram bins " + bins, "GET", s + "/histogram?channel=0&bins=" + bins, None, None
    if k == 15:
        return "histogram channel", "GET", s + "/histogram?channel=99", None, None
    if k == 16:
        return "movie frames", "POST", s + "/movies", {"frames": rng.choice([-3, 10 ** 9, "many"])}, None
    if k == 17:
        return "frame format", "GET", s + "/frame?format=" + rng.choice(["gif", "../x", ""]) + "&size=16x16", None, None
    if k == 18:
        return "unknown key", "POST", "/api/sessions", {"dataset": "ball.nrrd", "nope": 1}, None
    return "garbage query", "GET", s + "/frame?size=16x16&" + "".join(
        rng.choice("&=%?#/x0") for _ in range(rng.randrange(1, 60))), None, None


def valid(c, sid, rng):
    s = "/api/sessions/%s" % sid
    k = rng.randrange(9)
    size = "%dx%d" % (rng.randrange(16, 129), rng.randrange(16, 129))
    if k == 0:
        return "turn", "PATCH", s + "/scene", {"view": {"camera": {
            "azimuth": rng.uniform(0, 360), "elevation": rng.uniform(-80, 80),
            "zoom": rng.uniform(0.5, 3)}}}, None
    if k == 1:
        return "tf", "PATCH", s + "/scene", {"layers": [{"group": {"channels": [
            {"alpha": rng.uniform(0, 1), "gamma3d": rng.uniform(0.3, 3),
             "mode": rng.choice(["dvr", "mip"])}]}}]}, None
    if k in (2, 3):
        return "frame", "GET", s + "/frame?size=%s&quality=%s&format=%s&seq=%d" % (
            size, rng.choice(["preview", "full"]), rng.choice(["png", "jpeg"]),
            rng.randrange(1 << 20)), None, None
    if k == 4:
        return "still", "GET", s + "/still?size=%s&format=%s" % (
            size, rng.choice(["png", "png16", "tiff", "exr"])), None, None
    if k == 5:
        return "histogram", "GET", s + "/histogram?channel=0&bins=256", None, None
    if k == 6:
        return "auto-contrast", "POST", s + "/auto-contrast", {"percent": rng.uniform(0, 5)}, None
    if k == 7:
        return "scene", "GET", s + "/scene", None, None
    return "datasets", "GET", "/api/datasets", None, None


def client_loop(port, deadline, seed, stats):
    rng = random.Random(seed)
    c = Client(port)
    sid = None
    while time.time() < deadline:
        if sid is None or rng.random() < 0.02:
            if sid is not None:
                st, p = c.call("DELETE", "/api/sessions/" + sid)
                stats.add("valid", "close", st, p)
            st, p = c.call("POST", "/api/sessions", {"dataset": rng.choice(["ball.nrrd", "two.nrrd"])})
            stats.add("valid", "open", st, p)
            sid = json.loads(p)["id"] if st == 201 else None
            if sid is None:
                time.sleep(0.5)  # sessions full: another client closes one
                continue
        kind = "hostile" if rng.random() < 0.5 else "valid"
        name, method, path, body, raw = (hostile if kind == "hostile" else valid)(c, sid, rng)
        if name == "garbage query":
            kind = "odd"  # unknown query parameters are ignored by design: any non-5xx answer
        st, p = c.call(method, path, body=body, raw=raw)
        if kind == "valid" and st == 409:  # a frame superseded by a newer one: by design
            st = 200
        stats.add(kind, name, st, p)
    if sid is not None:
        c.call("DELETE", "/api/sessions/" + sid)


def rss_kib(pid):
    with open("/proc/%d/status" % pid) as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    return 0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--binary", default="build/fluoray")
    ap.add_argument("--minutes", type=float, default=10.0)
    ap.add_argument("--clients", type=int, default=3)
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args()
    work = tempfile.mkdtemp(prefix="fluoray-soak-serve-")
    root = os.path.join(work, "data")
    os.makedirs(root)
    write_nrrd(os.path.join(root, "ball.nrrd"), 64, 64, 32, 1, 8, 1)
    write_nrrd(os.path.join(root, "two.nrrd"), 48, 40, 24, 2, 16, 2)
    write_nrrd(os.path.join(work, "secret.nrrd"), 8, 8, 8, 1, 8, 3)
    os.symlink(os.path.join(work, "secret.nrrd"), os.path.join(root, "link_out.nrrd"))
    server = subprocess.Popen([args.binary, "serve", root, "--port", "0", "--threads",
                               str(args.threads), "--cache-mb", "64", "--max-sessions",
                               str(args.clients + 1)], stdout=subprocess.PIPE,
                              stderr=subprocess.DEVNULL, text=True)
    ok = True
    try:
        port = None
        while port is None:
            line = server.stdout.readline()
            if not line:
                sys.exit("fluoray serve did not start")
            m = re.search(r":(\d+)/", line)
            if m:
                port = int(m.group(1))
        start = time.time()
        deadline = start + 60.0 * args.minutes
        stats = Stats()
        threads = [threading.Thread(target=client_loop, args=(port, deadline, i, stats), daemon=True)
                   for i in range(args.clients)]
        for t in threads:
            t.start()
        samples = []  # (seconds, RSS KiB)
        while any(t.is_alive() for t in threads):
            if server.poll() is not None:
                break
            samples.append((time.time() - start, rss_kib(server.pid)))
            time.sleep(5)
        for t in threads:
            t.join()
        alive = server.poll() is None
        if alive:
            samples.append((time.time() - start, rss_kib(server.pid)))
        cpu = 0.0
        try:
            with open("/proc/%d/stat" % server.pid) as f:
                fields = f.read().rsplit(")", 1)[1].split()
                cpu = (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
        except OSError:
            pass
        total = sum(stats.counts.values())
        print("fluoray serve soak: %.1f min, %d clients, %d render threads, %d requests"
              % ((time.time() - start) / 60, args.clients, args.threads, total))
        for kind in ("valid", "hostile", "odd"):
            by = {st: n for (k, st), n in stats.counts.items() if k == kind}
            print("  %s: %d requests, statuses %s" % (
                kind, sum(by.values()),
                ", ".join("%s: %d" % (st, n) for st, n in sorted(by.items(), key=lambda x: str(x[0])))))
        print("  server CPU: %.0f s" % cpu)
        kib = [r for _, r in samples]
        if kib:
            third = max(1, len(kib) // 3)
            first, last = max(kib[:third]), max(kib[-third:])
            print("  RSS: first %.1f MiB, peak %.1f MiB, last %.1f MiB; peak of the first third "
                  "%.1f MiB, of the last third %.1f MiB (%d samples)" % (
                      kib[0] / 1024, max(kib) / 1024, kib[-1] / 1024, first / 1024, last / 1024,
                      len(kib)))
            if max(kib) > 1024 * 1024:
                ok = False
                print("FAIL: RSS above 1 GiB")
            if last > first + 48 * 1024:
                ok = False
                print("FAIL: RSS grew by more than 48 MiB")
        if not alive:
            ok = False
            print("FAIL: the server died (exit %s)" % server.returncode)
        if stats.failures:
            ok = False
            print("FAIL: %d unexpected answers, first ones:" % len(stats.failures))
            for f in stats.failures[:20]:
                print("  " + f)
        print("PASS" if ok else "FAIL")
    finally:
        if server.poll() is None:
            server.terminate()
            try:
                server.wait(timeout=30)
            except subprocess.TimeoutExpired:
                server.kill()
        shutil.rmtree(work, ignore_errors=True)
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
