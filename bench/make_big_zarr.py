#!/usr/bin/python3
"""Writes a large multiresolution OME-Zarr (NGFF 0.4, Zarr v2) for bench/big_zarr.sh.

    /usr/bin/python3 bench/make_big_zarr.py OUT.zarr [--size 4096x4096x1024] [--levels 5]
                                   [--chunk 64] [--compressor zlib|none]

Level 0 is SIZE u8 voxels of 1 um (4096 x 4096 x 1024 = 16 GiB by default); each further
level halves x, y and z. The voxels are an analytic, separable pattern (products of
squared sines: bright blobs on a lattice), evaluated at each level's voxel centres, so
that any level can be checked against the formula and no level needs the one above it
in memory. Chunks are CHUNK^3, zlib level 1 by default ('/' separator). Written one row of
chunks at a time (CHUNK x CHUNK x width voxels of one level).
Write it outside the repository (under /work/bigdata/).
"""
import argparse
import json
import os
import zlib

import numpy as np


def axis_profile(n, scale, period):
    # Voxel i of a level `scale` times coarser covers level-0 voxels [i*scale, (i+1)*scale):
    # its centre in level-0 index coordinates is (i + 0.5) * scale - 0.5.
    centres = (np.arange(n, dtype=np.float64) + 0.5) * scale - 0.5
    return np.sin(centres * np.pi / period) ** 2


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--size", default="4096x4096x1024")
    ap.add_argument("--levels", type=int, default=5)
    ap.add_argument("--chunk", type=int, default=64)
    ap.add_argument("--compressor", default="zlib", choices=["zlib", "none"])
    a = ap.parse_args()
    nx, ny, nz = (int(v) for v in a.size.split("x"))
    c = a.chunk
    os.makedirs(a.out, exist_ok=True)
    with open(os.path.join(a.out, ".zgroup"), "w") as f:
        f.write('{"zarr_format": 2}')
    datasets = []
    for level in range(a.levels):
        s = 1 << level
        lx, ly, lz = max(1, nx >> level), max(1, ny >> level), max(1, nz >> level)
        d = os.path.join(a.out, str(level))
        os.makedirs(d, exist_ok=True)
        zarray = {"zarr_format": 2, "shape": [lz, ly, lx], "chunks": [c, c, c], "dtype": "|u1",
                  "compressor": {"id": "zlib", "level": 1} if a.compressor == "zlib" else None,
                  "fill_value": 0, "order": "C", "filters": None, "dimension_separator": "/"}
        with open(os.path.join(d, ".zarray"), "w") as f:
            json.dump(zarray, f)
        datasets.append({"path": str(level), "coordinateTransformations": [
            {"type": "scale", "scale": [float(s), float(s), float(s)]}]})
        px = axis_profile(lx, s, 97.0).astype(np.float32)
        py = axis_profile(ly, s, 131.0).astype(np.float32)
        pz = axis_profile(lz, s, 53.0).astype(np.float32)
        for z0 in range(0, lz, c):
            z1 = min(lz, z0 + c)
            for y0 in range(0, ly, c):
                # One row of chunks at a time: CHUNK^2 x width voxels (64 MiB of floats for
                # the default size) rather than a whole slab.
                row = (255.0 * pz[z0:z1, None, None] * py[None, y0:y0 + c, None] *
                       px[None, None, :]).astype(np.uint8)
                for x0 in range(0, lx, c):
                    chunk = np.zeros((c, c, c), np.uint8)
                    part = row[:, :, x0:x0 + c]
                    chunk[:part.shape[0], :part.shape[1], :part.shape[2]] = part
                    raw = chunk.tobytes()
                    p = os.path.join(d, str(z0 // c), str(y0 // c))
                    os.makedirs(p, exist_ok=True)
                    with open(os.path.join(p, str(x0 // c)), "wb") as f:
                        f.write(zlib.compress(raw, 1) if a.compressor == "zlib" else raw)
            print("level %d: z %d/%d" % (level, z1, lz), flush=True)
    axes = [{"name": n, "type": "space", "unit": "micrometer"} for n in "zyx"]
    with open(os.path.join(a.out, ".zattrs"), "w") as f:
        json.dump({"multiscales": [{"version": "0.4", "axes": axes, "datasets": datasets}]}, f)


if __name__ == "__main__":
    main()
