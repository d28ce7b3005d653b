"""Datasets: channels x time points of volumes, from files (open) or arrays (Volume)."""

import itertools
import json
import math
import os

import numpy as np

from . import _fluoray

_DTYPES = (np.uint8, np.uint16, np.float32)
# FluoRender's spacing for axes nothing calibrates: x = y = 1, z = 3 (spec section 1).
_DEFAULT_SPACING_ZYX = (3.0, 1.0, 1.0)
_names = itertools.count(1)


class Dataset:
    """Channels x time points of volumes sharing one grid, with the metadata
    ``fluoray info --json`` shows (``info``). ``volume(c, t)`` is a (z, y, x) array that
    shares the dataset's memory; it stays valid after the dataset is gone."""

    def __init__(self, handle):
        self._handle = handle
        self._info = None

    @property
    def name(self):
        """The file's path, or the name of an array volume (what scenes call `file`)."""
        return self._handle.name

    @property
    def info(self):
        if self._info is None:
            self._info = json.loads(self._handle.info_json())
        return self._info

    @property
    def channels(self):
        return self._handle.channels

    @property
    def frames(self):
        return self._handle.frames

    @property
    def shape(self):
        """(z, y, x) voxels."""
        s = self.info["size"]
        return (s["z"], s["y"], s["x"])

    @property
    def spacing(self):
        """(z, y, x) voxel size in `info["unit"]` (microns unless the file says)."""
        s = self.info["spacing"]
        return (s["z"], s["y"], s["x"])

    @property
    def dtype(self):
        return np.dtype({"u8": np.uint8, "u16": np.uint16, "f32": np.float32}[self.info["dtype"]])

    def volume(self, channel=0, frame=0):
        """Channel `channel` at time point `frame` as a (z, y, x) array, no copy."""
        return self._handle.array(int(channel), int(frame))

    def frame(self, frame=0):
        """Every channel at time point `frame`: a list of (z, y, x) arrays, no copy."""
        return [self.volume(c, frame) for c in range(self.channels)]

    def channel(self, channel=0):
        """Channel `channel` at every time point: a list of (z, y, x) arrays, no copy."""
        return [self.volume(channel, t) for t in range(self.frames)]

    def to_array(self):
        """Every volume in one new (t, c, z, y, x) array (a copy)."""
        return np.stack([np.stack(self.frame(t)) for t in range(self.frames)])

    def __repr__(self):
        i = self.info
        return (f"<fluoray.{type(self).__name__} {self.name!r}: {self.shape} voxels "
                f"{i['dtype']}, {self.channels} channel(s), {self.frames} time point(s), "
                f"spacing {self.spacing} {i['unit']}>")


def open(path, series=True, scene=0):
    """Reads a data file (TIFF, OME-TIFF, LSM, CZI, OIB/OIF, ND2, NRRD, or a file series
    when `series`) into memory, as ``fluoray info`` and ``fluoray render`` read it."""
    return Dataset(_fluoray.open(os.fspath(path), bool(series), int(scene)))


def _spatial_spacing(spacing, name):
    if spacing is None:
        return _DEFAULT_SPACING_ZYX
    try:
        values = tuple(float(s) for s in spacing)
    except TypeError:
        values = (float(spacing),) * 3
    if len(values) != 3:
        raise _fluoray.Error(f"{name}: spacing needs 3 values (z, y, x), got {len(values)}")
    for axis, s in zip("zyx", values):
        if not math.isfinite(s) or s <= 0:
            raise _fluoray.Error(f"{name}: spacing {axis} must be a positive finite number, got {s}")
    return values


class Volume(Dataset):
    """A dataset over NumPy arrays: ``Volume(array, spacing=(z, y, x), axes="ZYX")``.

    `array` is uint8, uint16 or float32 with the axes `axes` names: Z, Y, X once each,
    optionally C (channels) and T (time points), in any order ("ZYX", "CZYX", "TCZYX",
    ImageJ's "TZCYX"). Each channel's (z, y, x) block that is C-contiguous in the array
    is used in place (the volume keeps the array alive, so do not write to it while
    rendering); other layouts are copied once. `spacing` defaults to FluoRender's
    (3, 1, 1) for (z, y, x)."""

    def __init__(self, array, spacing=None, axes="ZYX", name=None, channel_names=None):
        name = name or f"array:{next(_names)}"
        if not isinstance(array, np.ndarray):
            array = np.asarray(array)
        axes = str(axes).upper()
        if not array.dtype.isnative and array.dtype.kind in "uf":
            array = array.astype(array.dtype.newbyteorder("="))  # a copy in native order
        if array.dtype not in _DTYPES:
            raise _fluoray.Error(
                f"{name}: voxels must be uint8, uint16 or float32, got {array.dtype}")
        if len(axes) != array.ndim:
            raise _fluoray.Error(
                f"{name}: axes {axes!r} name {len(axes)} axes but the array has "
                f"{array.ndim} (shape {array.shape})")
        if sorted(axes) != sorted(set(axes)) or not set("ZYX") <= set(axes) or \
                not set(axes) <= set("TCZYX"):
            raise _fluoray.Error(
                f"{name}: axes {axes!r} must name Z, Y and X once each, and optionally "
                "C and T")
        if array.size == 0:
            raise _fluoray.Error(f"{name}: the array is empty (shape {array.shape})")
        spacing = _spatial_spacing(spacing, name)
        # To (t, c, z, y, x): views, so each (z, y, x) block keeps the caller's memory.
        order = [axes.index(a) for a in "TCZYX" if a in axes]
        a = array.transpose(order)
        if "C" not in axes:
            a = a[np.newaxis] if "T" not in axes else a[:, np.newaxis]
        if "T" not in axes:
            a = a[np.newaxis]
        frames = [[self._block(a[t, c]) for c in range(a.shape[1])] for t in range(a.shape[0])]
        names = list(channel_names) if channel_names is not None else []
        if len(names) not in (0, a.shape[1]):
            raise _fluoray.Error(
                f"{name}: {len(names)} channel names for {a.shape[1]} channels")
        z, y, x = spacing
        super().__init__(_fluoray.dataset_from_arrays(frames, (x, y, z), name,
                                                      [str(n) for n in names]))

    @staticmethod
    def _block(block):
        if block.flags.c_contiguous and block.flags.aligned:
            return block
        return np.ascontiguousarray(block)  # the one copy
