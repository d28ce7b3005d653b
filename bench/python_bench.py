#!/usr/bin/python3
"""The Python module's cost over the library (issue 21), two rows:

1. overhead: what one fluoray.render call adds to RenderScene's own time (measured
   inside the module around the C++ call): scene JSON out and parsed, the provider,
   the image handed to NumPy, the GIL released and taken back. Median over N calls of
   (wall time of the Python call - RenderScene's time), on a small frame and a large one
   (the overhead does not grow with the image: the image is not copied).
2. turntable: a 36-frame turn of a real stack written as PNG frames, from Python
   (fluoray.turntable + fluoray.write) against `fluoray movie --rotate y:360 --frames 36`.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_bench.py [build/fluoray] [data.tif]
"""

import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

import fluoray

HERE = os.path.dirname(os.path.abspath(__file__))
BINARY = sys.argv[1] if len(sys.argv) > 1 else os.path.join(HERE, "..", "build", "fluoray")
DATA = sys.argv[2] if len(sys.argv) > 2 else os.path.join(
    HERE, "..", "..", "shared", "data", "neubias_xyzc_16bit__dna_conf_wf.tif")
CALLS = int(os.environ.get("FLUORAY_BENCH_CALLS", "200"))


def overhead(scene, size, calls):
    extra, wall = [], []
    for i in range(calls + 5):
        t0 = time.perf_counter()
        img = fluoray.render(scene, size=size)
        t = time.perf_counter() - t0
        if i >= 5:  # warm-up: grids cached, pages faulted in
            extra.append(t - img.render_seconds)
            wall.append(t)
    return statistics.median(extra) * 1e3, statistics.median(wall) * 1e3


def main():
    print(f"fluoray module {fluoray.__file__}, {fluoray._fluoray.thread_count()} threads")
    rng = np.random.default_rng(1)
    small = fluoray.Volume(rng.integers(0, 4000, (16, 32, 32), dtype=np.uint16),
                           spacing=(1, 1, 1))
    scene = fluoray.Scene.from_data(small)
    for size in ((32, 32), (512, 512)):
        extra, wall = overhead(scene, size, CALLS if size[0] < 100 else max(20, CALLS // 10))
        print(f"overhead  32x32x16 u16 volume, {size[0]}x{size[1]} image: "
              f"{extra:.3f} ms per call over RenderScene (call {wall:.2f} ms, median)")
    ds = fluoray.open(DATA)
    big = fluoray.Scene.from_data(ds)
    extra, wall = overhead(big, None, 20)
    print(f"overhead  {os.path.basename(DATA)} {ds.shape[::-1]} x{ds.channels}, "
          f"{big.size[0]}x{big.size[1]} image: {extra:.3f} ms per call over RenderScene "
          f"(call {wall:.1f} ms, median of 20)")

    with tempfile.TemporaryDirectory() as d:
        runs_py, runs_cli = [], []
        for _ in range(2):  # alternating, the second pair after both are warm
            t0 = time.perf_counter()
            scene = fluoray.Scene.from_file(DATA)
            for i, frame in enumerate(fluoray.turntable(scene, frames=36)):
                fluoray.write(os.path.join(d, f"py_{i:04d}.png"), frame)
            runs_py.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            subprocess.run([BINARY, "movie", DATA, "-o", os.path.join(d, "cli_%04d.png"),
                            "--rotate", "y:360", "--frames", "36"], check=True,
                           capture_output=True)
            runs_cli.append(time.perf_counter() - t0)
        same = all(open(os.path.join(d, f"py_{i:04d}.png"), "rb").read() ==
                   open(os.path.join(d, f"cli_{i:04d}.png"), "rb").read() for i in range(36))
        print(f"turntable 36 frames {big.size[0]}x{big.size[1]} PNG: Python "
              f"{', '.join(f'{t:.2f}' for t in runs_py)} s, CLI movie "
              f"{', '.join(f'{t:.2f}' for t in runs_cli)} s; frames identical: {same}")


if __name__ == "__main__":
    main()
