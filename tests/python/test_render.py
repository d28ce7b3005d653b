# fluoray.render against `fluoray render` of the same voxels written to a TIFF by
# tifffile: the same image, bit for bit. Then the convenience keywords, errors, and the
# GIL released while rendering; a multiresolution file rendered at the view's level.
import json
import threading
import time

import numpy as np
import pytest
import tifffile

import fluoray
from helpers import blobs, same_bits, write_imagej


def cli_render(cli, tmp_path, input_path, *flags):
    out = tmp_path / "cli.tif"
    cli("render", input_path, "-o", out, *flags)
    return tifffile.imread(out)  # float32 RGBA, as stored in the Image


@pytest.mark.parametrize("dtype, axes, spacing", [
    (np.uint16, "ZYX", (2.0, 0.5, 0.5)),
    (np.uint8, "CZYX", (1.5, 0.4, 0.6)),
    (np.float32, "ZYX", (1.0, 1.0, 1.0)),
])
def test_render_of_array_equals_cli_render_of_tiff(cli, tmp_path, dtype, axes, spacing):
    a = blobs((14, 30, 36), dtype, channels=3 if axes == "CZYX" else None)
    path = tmp_path / "vol.tif"
    write_imagej(path, a, spacing, axes)
    want = cli_render(cli, tmp_path, path, "--size", "72x60")
    vol = fluoray.Volume(a, spacing=spacing, axes=axes)
    got = fluoray.render(fluoray.Scene.from_data(vol), size=(72, 60))
    assert got.shape == (60, 72, 4) and got.dtype == np.float32
    assert float(got[..., 3].max()) > 0.1  # something was drawn
    assert same_bits(got, want)


def test_default_scene_and_keywords_equal_cli_flags(cli, tmp_path):
    # No size: 512 on the long side with the x-y aspect (DefaultScene), as the CLI.
    a = blobs((10, 20, 40), np.uint16)
    path = tmp_path / "vol.tif"
    write_imagej(path, a, (2.0, 1.0, 1.0), "ZYX")
    vol = fluoray.Volume(a, spacing=(2.0, 1.0, 1.0))
    want = cli_render(cli, tmp_path, path, "--mode", "mip", "--azimuth", "30", "--elevation",
                      "-20", "--zoom", "1.3")
    got = fluoray.render(vol, mode="mip", azimuth=30, elevation=-20, zoom=1.3)
    assert got.shape == (256, 512, 4)
    assert same_bits(got, want)
    want = cli_render(cli, tmp_path, path, "--size", "40x30", "--gamma3d", "1.0", "--alpha",
                      "0.5", "--color", "0,1,0.5")
    got = fluoray.render(vol, size=(40, 30),
                         channels=[{"gamma3d": 1.0, "alpha": 0.5, "color": (0, 1, 0.5)}])
    assert same_bits(got, want)


def test_depth_equals_cli_exr_and_threads_and_engine_give_the_same_image(cli, tmp_path):
    a = blobs((12, 20, 24), np.uint16)
    path = tmp_path / "vol.tif"
    write_imagej(path, a, (2.0, 1.0, 1.0), "ZYX")
    scene = fluoray.Scene.from_data(fluoray.Volume(a, spacing=(2, 1, 1)))
    img, depth = fluoray.render(scene, size=(48, 40), depth=True, threads=1)
    assert depth.shape == (40, 48) and depth.dtype == np.float32
    assert np.isfinite(depth).any() and (img[..., 3][np.isfinite(depth)] > 0).all()
    cli("render", path, "-o", tmp_path / "cli.exr", "--size", "48x40")
    exr = fluoray.read_image(tmp_path / "cli.exr")  # the EXR's Z channel
    assert same_bits(depth, exr.depth) and same_bits(img, exr)
    assert same_bits(img, fluoray.render(scene, size=(48, 40), threads=2))
    assert same_bits(img, fluoray.render(scene, size=(48, 40), engine="reference"))
    assert scene.size != (48, 40)  # keywords change a copy only


def test_bad_parameters_raise_clear_errors():
    scene = fluoray.Scene.from_data(fluoray.Volume(blobs((6, 8, 8), np.uint8)))
    with pytest.raises(fluoray.Error, match='/view/layers|mode: "fancy"'):
        fluoray.render(scene, mode="fancy")
    with pytest.raises(fluoray.Error, match="alpha: 1.5 is outside 0 to 1"):
        fluoray.render(scene, channels=[{"alpha": 1.5}])
    with pytest.raises(AttributeError, match="no key 'alhpa'"):
        scene.channels[0].alhpa = 0.5
    with pytest.raises(fluoray.Error, match="index 3 is outside 0 to 0"):
        fluoray.render(scene, channels={3: {"alpha": 0.5}})
    with pytest.raises(fluoray.Error, match="size"):
        fluoray.render(scene, size=(0, 10))
    with pytest.raises(fluoray.Error, match="threads"):
        fluoray.render(scene, threads=-1)
    with pytest.raises(fluoray.Error, match="engine"):
        fluoray.render(scene, engine="gpu")
    with pytest.raises(TypeError, match="azimut"):
        fluoray.render(scene, azimut=3)
    scene.channels[0].file = "array:no-such"
    with pytest.raises(fluoray.Error, match="array:no-such: no such dataset"):
        fluoray.render(scene)


def test_render_releases_the_gil():
    # Two Python threads render at once (their calls overlap in time), while this thread
    # keeps running Python code during the renders; with the GIL held, neither could.
    vols = [fluoray.Volume(blobs((40, 64, 64), np.uint16, seed=s), spacing=(1, 1, 1))
            for s in (1, 2)]
    scenes = [fluoray.Scene.from_data(v) for v in vols]
    spans, images = [None, None], [None, None]

    def work(i):
        t0 = time.perf_counter()
        images[i] = fluoray.render(scenes[i], size=(128, 128), threads=1, engine="reference")
        spans[i] = (t0, time.perf_counter())

    threads = [threading.Thread(target=work, args=(i,)) for i in (0, 1)]
    ticks = []
    for t in threads:
        t.start()
    while any(t.is_alive() for t in threads):
        ticks.append(time.perf_counter())
    for t in threads:
        t.join()
    (a0, a1), (b0, b1) = spans
    overlap = min(a1, b1) - max(a0, b0)
    assert overlap > 0.5 * min(a1 - a0, b1 - b0), spans
    inside = sum(1 for t in ticks if max(a0, b0) < t < min(a1, b1))
    assert inside > 1000, inside
    for i in (0, 1):
        assert same_bits(images[i], fluoray.render(scenes[i], size=(128, 128)))


def write_pyramid(path):
    """A 3-level OME-Zarr (NGFF 0.4, Zarr v2, raw chunks): 64 x 64 x 8 u8 voxels of 1 um,
    halved in x and y per level, each level's values offset by 60 so the level shows."""
    levels = []
    for level in range(3):
        n = 64 >> level
        z, y, x = np.meshgrid(np.arange(8), np.arange(n), np.arange(n), indexing="ij")
        a = ((z * 20 + y * 3 + x * 2 + 60 * level) % 256).astype(np.uint8)
        d = path / str(level)
        d.mkdir(parents=True)
        (d / ".zarray").write_text(json.dumps({
            "zarr_format": 2, "shape": list(a.shape), "chunks": list(a.shape), "dtype": "|u1",
            "compressor": None, "fill_value": 0, "order": "C", "filters": None}))
        (d / "0.0.0").write_bytes(a.tobytes())
        levels.append({"path": str(level), "coordinateTransformations": [
            {"type": "scale", "scale": [1.0, float(1 << level), float(1 << level)]}]})
    (path / ".zgroup").write_text('{"zarr_format": 2}')
    axes = [{"name": n, "type": "space", "unit": "micrometer"} for n in "zyx"]
    (path / ".zattrs").write_text(json.dumps(
        {"multiscales": [{"version": "0.4", "axes": axes, "datasets": levels}]}))


def test_multiresolution_file_renders_the_level_of_the_view_as_the_cli(cli, tmp_path):
    path = tmp_path / "pyr.zarr"
    write_pyramid(path)
    ds = fluoray.open(path)
    assert ds.volume(0).shape == (8, 64, 64)  # the arrays stay level 0
    scene = fluoray.Scene.from_data(ds)
    # 64 um over 16, 32, 64 pixels: levels 2, 1, 0 by the rule, as `fluoray render` reads.
    images = []
    for px in (16, 32, 64):
        got = fluoray.render(scene, size=(px, px))
        assert same_bits(got, cli_render(cli, tmp_path, path, "--size", f"{px}x{px}")), px
        images.append(got)
    # The coarse view is not level 0's (the levels' values differ).
    assert not same_bits(images[0], cli_render(cli, tmp_path, path, "--size", "16x16",
                                               "--level", "0"))
    assert same_bits(fluoray.render(scene, size=(16, 16)), images[0])
