#!/usr/bin/python3
"""Load test of `fluoray serve` on loopback (docs/serve.md, "Speed").

Starts the server over a folder holding the benchmark volume (bench/bench_volume.h,
512x512x128 u16, written by build/write_bench_volume) and measures:
  1. one session, N view changes: preview latency from the PATCH to the decoded image;
  2. S concurrent sessions, N view changes each (the same, all at once): latency p50/p99,
     frames dropped (superseded), errors, the server's peak RSS;
  3. full-quality 1024x1024 frames against `fluoray render` of the same scene: the
     server's render time (X-Render-Ms) and end-to-end time, `fluoray render`'s own
     render time (the "N ms" it prints).
Each client behaves as the viewer does: one frame request in flight, the next change
sent when the frame has arrived.

usage: bench/serve_load.py BUILD_DIR [--sessions 8] [--changes 200] [--size 512x512]
"""
import argparse
import http.client
import io
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import threading
import time

from PIL import Image

# The benchmark's transfer function and camera (bench/bench_volume.h): transparent below
# the background level, one sample per voxel, azimuth 30, elevation 20, zoom 1.4.
BENCH_CHANNEL = {"low": 0.07 * 4095 / 65535, "sample_rate": 1.0, "alpha": 0.7,
                 "color": [0.3, 1.0, 0.4]}


def percentile(values, p):
    v = sorted(values)
    if not v:
        return float("nan")
    k = (len(v) - 1) * p / 100.0
    lo = int(k)
    hi = min(lo + 1, len(v) - 1)
    return v[lo] + (v[hi] - v[lo]) * (k - lo)


class Client:
    def __init__(self, port):
        self.conn = http.client.HTTPConnection("127.0.0.1", port, timeout=300)

    def call(self, method, path, body=None):
        self.conn.request(method, path, body=None if body is None else json.dumps(body),
                          headers={"Content-Type": "application/json"})
        r = self.conn.getresponse()
        return r.status, dict(r.getheaders()), r.read()


def open_session(port, dataset):
    c = Client(port)
    status, _, body = c.call("POST", "/api/sessions", {"dataset": dataset})
    assert status == 201, body
    sid = json.loads(body)["id"]
    status, _, body = c.call("PATCH", f"/api/sessions/{sid}/scene", {
        "view": {"camera": {"azimuth": 30, "elevation": 20, "zoom": 1.4}},
        "layers": [{"group": {"channels": [BENCH_CHANNEL]}}]})
    assert status == 200, body
    return c, sid


def drive(port, dataset, changes, size, out, start_barrier=None):
    """One viewer: `changes` turns of the view, each followed by a preview frame."""
    c, sid = open_session(port, dataset)
    # One full frame first, as the viewer's first picture (and the file read).
    c.call("GET", f"/api/sessions/{sid}/frame?size={size}&quality=full&format=png")
    if start_barrier:
        start_barrier.wait()
    lat, errors, dropped, sizes = [], 0, 0, []
    for i in range(changes):
        t0 = time.perf_counter()
        status, _, body = c.call("PATCH", f"/api/sessions/{sid}/scene",
                                 {"view": {"camera": {"azimuth": 30 + 1.8 * (i + 1)}}})
        if status != 200:
            errors += 1
            continue
        status, headers, body = c.call(
            "GET", f"/api/sessions/{sid}/frame?size={size}&quality=preview&format=jpeg&seq={i}")
        if status == 409:
            dropped += 1
            continue
        if status != 200:
            errors += 1
            continue
        img = Image.open(io.BytesIO(body))
        img.load()
        lat.append((time.perf_counter() - t0) * 1000.0)
        sizes.append(headers.get("X-Frame-Size"))
    c.call("DELETE", f"/api/sessions/{sid}")
    out.append({"lat": lat, "errors": errors, "dropped": dropped, "sizes": sizes})


def health(port):
    c = Client(port)
    return json.loads(c.call("GET", "/api/health")[2])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("build")
    ap.add_argument("--sessions", type=int, default=8)
    ap.add_argument("--changes", type=int, default=200)
    ap.add_argument("--size", default="512x512")
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args()
    fluoray = os.path.join(args.build, "fluoray")
    work = tempfile.mkdtemp(prefix="fluoray-serve-load-")
    vol = os.path.join(work, "bench.nrrd")
    subprocess.run([os.path.join(args.build, "write_bench_volume"), vol], check=True)
    server = subprocess.Popen([fluoray, "serve", work, "--port", "0", "--threads",
                               str(args.threads), "--cache-mb", "1024",
                               "--max-sessions", str(max(16, args.sessions + 2))],
                              stdout=subprocess.PIPE, text=True)
    try:
        port = None
        while port is None:
            line = server.stdout.readline()
            if not line:
                sys.exit("fluoray serve did not start")
            m = re.search(r":(\d+)/", line)
            if m:
                port = int(m.group(1))
        print(f"fluoray serve on port {port}, {args.threads} threads; volume 512x512x128 u16")

        # 1. One session.
        out = []
        drive(port, "bench.nrrd", args.changes, args.size, out)
        r = out[0]
        print(f"1 session, {args.changes} changes, preview {args.size} requested: "
              f"p50 {percentile(r['lat'], 50):.1f} ms, p99 {percentile(r['lat'], 99):.1f} ms, "
              f"dropped {r['dropped']}, errors {r['errors']}; preview sizes "
              f"{statistics.mode(r['sizes']) if r['sizes'] else '-'} (most common)")

        # 2. Concurrent sessions.
        out = []
        barrier = threading.Barrier(args.sessions)
        threads = [threading.Thread(target=drive, args=(port, "bench.nrrd", args.changes,
                                                        args.size, out, barrier))
                   for _ in range(args.sessions)]
        t0 = time.perf_counter()
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        wall = time.perf_counter() - t0
        lat = [x for r in out for x in r["lat"]]
        sizes = [x for r in out for x in r["sizes"]]
        errors = sum(r["errors"] for r in out) + args.sessions - len(out)
        dropped = sum(r["dropped"] for r in out)
        h = health(port)
        print(f"{args.sessions} sessions x {args.changes} changes: p50 {percentile(lat, 50):.1f} ms, "
              f"p99 {percentile(lat, 99):.1f} ms, {len(lat)} frames in {wall:.1f} s, "
              f"dropped {dropped}, errors {errors}; preview sizes "
              f"{statistics.mode(sizes) if sizes else '-'} (most common); "
              f"server peak RSS {h['peak_rss_bytes'] / 2**20:.0f} MiB, cache peak "
              f"{h['cache']['peak_bytes'] / 2**20:.0f} MiB")

        # 3. Full quality at 1024x1024 against `fluoray render`.
        c, sid = open_session(port, "bench.nrrd")
        server_ms, e2e_ms = [], []
        for _ in range(6):
            t0 = time.perf_counter()
            status, headers, body = c.call(
                "GET", f"/api/sessions/{sid}/frame?size=1024x1024&quality=full&format=png")
            assert status == 200, body
            Image.open(io.BytesIO(body)).load()
            e2e_ms.append((time.perf_counter() - t0) * 1000.0)
            server_ms.append(float(headers["X-Render-Ms"]))
        scene = json.loads(c.call("GET", f"/api/sessions/{sid}/scene")[2])
        for layer in scene["layers"]:
            for ch in layer["group"]["channels"]:
                ch["file"] = vol
        scene_path = os.path.join(work, "scene.json")
        with open(scene_path, "w") as f:
            json.dump(scene, f)
        render_ms = []
        for _ in range(5):
            res = subprocess.run([fluoray, "render", scene_path, "-o", os.path.join(work, "r.png"),
                                  "--size", "1024x1024", "--threads", str(args.threads)],
                                 capture_output=True, text=True, check=True)
            render_ms.append(float(re.search(r"(\d+) ms on", res.stdout).group(1)))
        s_med, r_med = statistics.median(server_ms[1:]), statistics.median(render_ms)
        print(f"full 1024x1024: serve render {s_med:.0f} ms (end to end "
              f"{statistics.median(e2e_ms[1:]):.0f} ms with PNG encoding and transfer), "
              f"fluoray render {r_med:.0f} ms: {100 * (s_med / r_med - 1):+.1f}%")
    finally:
        server.terminate()
        server.wait(timeout=30)
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
