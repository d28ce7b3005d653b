"""Small fixtures shared by the tests: deterministic volumes and an ImageJ TIFF writer
(tifffile, independent of fluoray's readers)."""

import numpy as np
import tifffile


def blobs(shape, dtype, seed=1, channels=None):
    """A deterministic volume (z, y, x) (or (c, z, y, x)) of soft blobs plus noise."""
    rng = np.random.default_rng(seed)
    z, y, x = np.meshgrid(*(np.linspace(-1, 1, n) for n in shape), indexing="ij")
    out = []
    for c in range(channels or 1):
        v = np.zeros(shape)
        for _ in range(4):
            cz, cy, cx = rng.uniform(-0.6, 0.6, 3)
            v += np.exp(-((z - cz) ** 2 + (y - cy) ** 2 + (x - cx) ** 2) / 0.08)
        v = v / v.max() * 0.8 + rng.uniform(0, 0.2, shape)
        if dtype == np.uint8:
            v = np.round(v * 250)
        elif dtype == np.uint16:
            v = np.round(v * 3000 + 20 * c)
        out.append(v.astype(dtype))
    return np.stack(out) if channels else out[0]


def write_imagej(path, array, spacing_zyx, axes):
    """Writes `array` (axes "ZYX", "CZYX" or "TCZYX") as an ImageJ hyperstack with the
    given voxel size in microns."""
    dz, dy, dx = spacing_zyx
    a = array
    if axes == "ZYX":
        a = a[np.newaxis, :, np.newaxis]
    elif axes == "CZYX":
        a = a.transpose(1, 0, 2, 3)[np.newaxis]
    elif axes == "TCZYX":
        a = a.transpose(0, 2, 1, 3, 4)
    else:
        raise ValueError(axes)
    tifffile.imwrite(path, a, imagej=True, resolution=(1.0 / dx, 1.0 / dy),
                     metadata={"spacing": dz, "unit": "um", "axes": "TZCYX"})


def same_bits(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return a.shape == b.shape and a.dtype == b.dtype and np.array_equal(
        a.view(np.uint32), b.view(np.uint32))
