"""Rendered images as NumPy arrays: tone mapping, comparison, files, notebook display."""

import os
import tempfile

import numpy as np

from . import _fluoray


class Image(np.ndarray):
    """A (height, width, 4) float32 array of premultiplied RGBA, row 0 at the top, as
    ``fluoray render`` writes it. ``depth`` is the (height, width) depth buffer (microns
    from the eye, +inf where nothing was hit) when the render computed one. In a
    notebook the image shows itself as the 8-bit PNG ``fluoray render -o x.png`` writes."""

    depth = None
    render_seconds = None

    def __array_finalize__(self, obj):
        if obj is not None:
            self.depth = getattr(obj, "depth", None)

    def _repr_png_(self):
        if self.ndim != 3 or self.shape[2] not in (3, 4):
            return None
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "image.png")
            write(path, self)
            with open(path, "rb") as f:
                return f.read()


def _image(color, depth=None):
    img = np.asarray(color).view(Image)
    img.depth = depth
    return img


def _components(value, name):
    v = np.broadcast_to(np.asarray(value, dtype=np.float64), (3,))
    return tuple(float(x) for x in v)


def tonemap(image, gamma=1.0, luminance=1.0, equalize=0.0):
    """The 2D tone map of spec section 4, as ``fluoray tonemap``: `gamma` as FluoRender
    shows it (0.1-4, applied as the exponent 1/gamma), `luminance` the brightness B,
    `equalize` the scale-space equalization H (0-1); each one value or (r, g, b).
    Colour is premultiplied; alpha and depth pass through."""
    g = _components(gamma, "gamma")
    if any(not 0.1 <= x <= 4.0 for x in g):
        raise _fluoray.Error(f"gamma: {g} is outside 0.1 to 4")
    lum = _components(luminance, "luminance")
    if any(not 0.0 <= x <= 2.0 for x in lum):
        raise _fluoray.Error(f"luminance: {lum} is outside 0 to 2")
    eq = _components(equalize, "equalize")
    if any(not 0.0 <= x <= 1.0 for x in eq):
        raise _fluoray.Error(f"equalize: {eq} is outside 0 to 1")
    depth = getattr(image, "depth", None)
    color, d = _fluoray.tonemap(np.asarray(image), depth, tuple(1.0 / x for x in g), lum, eq)
    return _image(color, d if depth is not None else None)


def compare(render, reference):
    """The metrics of ``fluoray compare --json`` (render/compare.h) as a dict: "whole"
    and "lit" (the lit region's) each with ssim, ssim_rgb, psnr (inf when identical),
    nrmse and p99, and "lit_region" {x0, x1, y0, y1} (None when nothing is lit). Either
    image may be an array or a file path."""
    if isinstance(render, (str, os.PathLike)):
        render = read_image(render)
    if isinstance(reference, (str, os.PathLike)):
        reference = read_image(reference)
    return _fluoray.compare(np.asarray(render), np.asarray(reference))


def write(path, image, depth=None, bits=0):
    """Writes an image by extension: .png (8-bit, or bits=16), .tif (float32, or
    bits=16), .exr (float32 RGBA plus Z: `depth`, else the image's own depth)."""
    if depth is None:
        depth = getattr(image, "depth", None)
    _fluoray.write(os.fspath(path), np.asarray(image), depth, int(bits))


def read_image(path):
    """Reads an EXR, PNG or TIFF image (8/16-bit scaled to [0, 1]); depth from an EXR's Z."""
    color, depth = _fluoray.read_image(os.fspath(path))
    return _image(color, depth)
