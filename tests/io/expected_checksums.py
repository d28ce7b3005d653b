#!/usr/bin/python3
"""Expected voxel checksums of the shared data files, from readers independent of fluoray.

Run once with Debian's Python (apt-get install python3-tifffile python3-olefile):
    /usr/bin/python3 tests/io/expected_checksums.py /work/shared/data
and paste its output into tests/io/real_data_test.cpp.

Checksum of a dataset: its voxels in (t, c, z, y, x) order, x fastest, as unsigned
integers v_i (i = 0, 1, ...): sum = sum(v_i) and weighted = sum((i + 1) * v_i), both mod 2^64.

Independent readers:
- TIFF, ImageJ, OME-TIFF and the two file series: tifffile 2023.2.3 (Debian bookworm);
  LZW-compressed pages (which tifffile cannot decode without imagecodecs, absent from
  Debian) are decoded by Pillow 9.4 (python3-pil), with tifffile's shape and axes.
- OIB: olefile 0.46 opens the compound file, OibInfo.txt maps streams to s_C00N.tif, which
  tifffile decodes.
- ND2 and CZI: small numpy parsers written here from the formats' layout descriptions
  (ND2: chunk map at the end, ImageDataSeq|N! = 8-byte timestamp + interleaved pixels,
  frame N = t * Z + z; CZI: ZISRAW directory entries, subblock data after a 256-byte
  header plus metadata) -- not from fluoray's code.
"""
import glob
import os
import re
import struct
import sys

import numpy as np
import tifffile


def checksum(a):
    """a: array in (T, C, Z, Y, X) order of unsigned integers."""
    v = np.ascontiguousarray(a).astype(np.uint64).ravel()
    idx = np.arange(1, v.size + 1, dtype=np.uint64)
    with np.errstate(over="ignore"):
        return int(v.sum(dtype=np.uint64)), int((idx * v).sum(dtype=np.uint64))


def to_tczyx(arr, axes):
    axes = axes.replace("I", "Z").replace("Q", "Z")
    for ax in "TCZYX":
        if ax not in axes:
            arr = arr[np.newaxis]
            axes = ax + axes
    # Drop unknown length-1 axes (e.g. 'S' of 1 sample).
    for ax in list(axes):
        if ax not in "TCZYX":
            i = axes.index(ax)
            assert arr.shape[i] == 1, axes
            arr = arr.squeeze(i)
            axes = axes.replace(ax, "")
    return np.transpose(arr, [axes.index(a) for a in "TCZYX"])


def read_tiff(path):
    with tifffile.TiffFile(path) as tf:
        s = tf.series[0]
        try:
            arr = s.asarray()
        except ValueError:
            # LZW needs imagecodecs, which Debian lacks: Pillow decodes the pages instead,
            # tifffile still gives the shape and axes.
            from PIL import Image, ImageSequence
            with Image.open(path) as im:
                pages = [np.array(f) for f in ImageSequence.Iterator(im)]
            arr = np.stack(pages).astype(s.dtype).reshape(s.shape)
        return to_tczyx(arr, s.axes)


def read_nd2(path):
    d = open(path, "rb").read()
    (off,) = struct.unpack("<Q", d[-8:])
    nl, dl = struct.unpack("<IQ", d[off + 4:off + 16])
    m = d[off + 16 + nl:off + 16 + nl + dl]
    chunks, p = {}, 0
    while True:
        e = m.index(b"!", p) + 1
        name = m[p:e]
        if name.startswith(b"ND2 CHUNK MAP"):
            break
        chunks[name] = struct.unpack("<QQ", m[e:e + 16])[0]
        p = e + 16
    T, Z, Y, X, C = 3, 10, 31, 38, 2  # from MANIFEST.tsv (TZYXC)
    out = np.zeros((T, C, Z, Y, X), np.uint16)
    for t in range(T):
        for z in range(Z):
            o = chunks[b"ImageDataSeq|%d!" % (t * Z + z)]
            nl2 = struct.unpack("<I", d[o + 4:o + 8])[0]
            start = o + 16 + nl2 + 8  # chunk header, name, timestamp
            px = np.frombuffer(d, np.uint16, Y * X * C, start).reshape(Y, X, C)
            out[t, :, z] = np.moveaxis(px, 2, 0)
    return out


def read_czi(path, scene=0):
    d = open(path, "rb").read()
    (dirpos,) = struct.unpack("<q", d[32 + 52:32 + 60])
    (count,) = struct.unpack("<i", d[dirpos + 32:dirpos + 36])
    o = dirpos + 32 + 128
    planes = {}
    for _ in range(count):
        ptype, fpos = struct.unpack("<iq", d[o + 2:o + 14])
        (ndim,) = struct.unpack("<i", d[o + 28:o + 32])
        dims = {}
        for k in range(ndim):
            q = o + 32 + 20 * k
            dims[d[q:q + 4].rstrip(b"\0").decode()] = struct.unpack("<ii", d[q + 4:q + 12])
        o += 32 + 20 * ndim
        if dims.get("S", (0, 1))[0] != scene:
            continue
        assert ptype == 1  # Gray16
        msize, _, dsize = struct.unpack("<iiq", d[fpos + 32:fpos + 48])
        (n2,) = struct.unpack("<i", d[fpos + 32 + 16 + 28:fpos + 32 + 16 + 32])
        data = fpos + 32 + max(256, 16 + 32 + 20 * n2) + msize
        X, Y = dims["X"][1], dims["Y"][1]
        planes[(dims.get("T", (0,))[0], dims.get("C", (0,))[0], dims.get("Z", (0,))[0])] = (
            np.frombuffer(d, np.uint16, X * Y, data).reshape(Y, X))
    ts, cs, zs = (sorted({k[i] for k in planes}) for i in range(3))
    y, x = next(iter(planes.values())).shape
    out = np.zeros((len(ts), len(cs), len(zs), y, x), np.uint16)
    for (t, c, z), p in planes.items():
        out[ts.index(t), cs.index(c), zs.index(z)] = p
    return out


def read_oib(path):
    import io
    import olefile
    ole = olefile.OleFileIO(path)
    info = ole.openstream("OibInfo.txt").read().decode("utf-16")
    streams = {"/".join(e): e for e in ole.listdir()}
    base = {e[-1]: e for e in ole.listdir()}
    files = {}
    for line in info.splitlines():
        m = re.match(r"(Stream\d+)=(.*s_C(\d+)\.tif)$", line.strip())
        if m:
            files[int(m.group(3))] = base[m.group(1)]
    planes = [tifffile.imread(io.BytesIO(ole.openstream(files[c]).read())) for c in sorted(files)]
    return np.stack(planes)[np.newaxis, :, np.newaxis]  # T, C, Z, Y, X


def natural(paths):
    return sorted(paths, key=lambda p: [int(t) if t.isdigit() else t for t in re.split(r"(\d+)", p)])


def main(root):
    rows = []
    for name in sorted(os.listdir(root)):
        path = os.path.join(root, name)
        if name.endswith((".tif", ".tiff")):
            a = read_tiff(path)
        elif name.endswith(".nd2"):
            a = read_nd2(path)
        elif name.endswith(".czi"):
            a = read_czi(path)
        elif name.endswith(".oib"):
            a = read_oib(path)
        elif name == "bdp2_microglia_series":
            files = natural(glob.glob(os.path.join(path, "*.tif")))
            a = np.concatenate([read_tiff(f) for f in files], axis=0)  # along T
            name += "/" + os.path.basename(files[0])
        elif name == "scifio_leica_stack":
            files = natural(glob.glob(os.path.join(path, "*.tif")))
            a = np.concatenate([read_tiff(f) for f in files], axis=2)  # along Z
            name += "/" + os.path.basename(files[0])
        else:
            continue
        s, w = checksum(a)
        t, c, z, y, x = a.shape
        rows.append('    {"%s", %d, %d, %d, %d, %d, %s, %du, %du},' % (
            name, x, y, z, c, t, "VoxelType::U8" if a.dtype == np.uint8 else "VoxelType::U16", s, w))
    print("\n".join(rows))


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "/work/shared/data")
