# Tone map, comparison, image files and the notebook display, against the CLI's
# tonemap and compare; the turntable iterator against `fluoray movie`.
import json

import numpy as np
import pytest
import tifffile

import fluoray
from helpers import blobs, same_bits, write_imagej


@pytest.fixture(scope="module")
def volume():
    return fluoray.Volume(blobs((12, 30, 36), np.uint16, channels=2), spacing=(2.0, 0.5, 0.5),
                          axes="CZYX")


def test_tonemap_equals_cli_tonemap(cli, tmp_path, volume):
    img = fluoray.render(volume, size=(72, 60))
    src = tmp_path / "in.tif"
    fluoray.write(src, img)
    out = tmp_path / "out.tif"
    cli("tonemap", src, "-o", out, "--gamma", "1.2", "--luminance", "1.1,1,0.9", "--equalize",
        "0.5")
    got = fluoray.tonemap(img, gamma=1.2, luminance=(1.1, 1, 0.9), equalize=0.5)
    assert same_bits(got, tifffile.imread(out))
    assert not same_bits(got, img)
    with pytest.raises(fluoray.Error, match="gamma"):
        fluoray.tonemap(img, gamma=9)


def test_compare_equals_cli_compare(cli, tmp_path, volume):
    a = fluoray.render(volume, size=(72, 60))
    b = fluoray.render(volume, size=(72, 60), azimuth=4)
    pa, pb = tmp_path / "a.png", tmp_path / "b.png"
    fluoray.write(pa, a)
    fluoray.write(pb, b)
    want = json.loads(cli("compare", pa, pb, "--json"))
    got = fluoray.compare(a, b)
    for part in ("whole", "lit"):
        for k, v in want[part].items():
            assert got[part][k] == pytest.approx(v, rel=1e-12), (part, k)
    assert got["lit_region"] == want["lit_region"]
    same = fluoray.compare(a, a)
    assert same["whole"]["psnr"] == float("inf") and same["whole"]["ssim"] == 1.0
    with pytest.raises(fluoray.Error):
        fluoray.compare(a, a[:10])


def test_write_and_read_round_trip(tmp_path, volume):
    img, depth = fluoray.render(volume, size=(40, 30), depth=True)
    exr = tmp_path / "x.exr"
    fluoray.write(exr, img)
    back = fluoray.read_image(exr)
    assert same_bits(back, img) and same_bits(back.depth, depth)
    png = tmp_path / "x.png"
    fluoray.write(png, img)
    eight = fluoray.read_image(png)
    want = np.round(np.clip(img[..., :3], 0, 1) * 255) / 255
    np.testing.assert_allclose(eight[..., :3], want, atol=1e-6)
    with pytest.raises(fluoray.Error, match="x.bmp"):
        fluoray.write(tmp_path / "x.bmp", img)


def test_image_shows_itself_as_png(tmp_path, volume):
    img = fluoray.render(volume, size=(40, 30))
    png = img._repr_png_()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    p = tmp_path / "shown.png"
    p.write_bytes(png)
    fluoray.write(tmp_path / "written.png", img)
    assert p.read_bytes() == (tmp_path / "written.png").read_bytes()


def test_turntable_equals_cli_movie(cli, tmp_path):
    a = blobs((10, 24, 30), np.uint8)
    path = tmp_path / "vol.tif"
    write_imagej(path, a, (2.0, 0.5, 0.5), "ZYX")
    cli("movie", path, "-o", tmp_path / "f_%02d.tif", "--rotate", "y:360", "--frames", "4",
        "--size", "48x40")
    frames = list(fluoray.turntable(fluoray.Volume(a, spacing=(2.0, 0.5, 0.5)), frames=4,
                                    size=(48, 40)))
    assert len(frames) == 4
    for i, f in enumerate(frames):
        assert same_bits(f, tifffile.imread(tmp_path / f"f_{i:02d}.tif")), i
    assert not same_bits(frames[0], frames[1])


def test_time_lapse_movie_equals_cli_movie(cli, tmp_path):
    # Three time points, each dimmer than the last: the movie shows every one with the
    # first one's u16 maximum, as `fluoray movie` does (unless per_frame_range).
    a = np.stack([blobs((8, 20, 24), np.uint16, seed=s) * (3 - s) for s in range(3)])
    a = a[:, np.newaxis]  # (t, c, z, y, x)
    path = tmp_path / "series.tif"
    write_imagej(path, a, (2.0, 0.5, 0.5), "TCZYX")
    cli("movie", path, "-o", tmp_path / "t_%02d.tif", "--time", "0:2", "--size", "40x32")
    vol = fluoray.Volume(a, spacing=(2.0, 0.5, 0.5), axes="TCZYX")
    frames = list(fluoray.movie(vol, time="0:2", size=(40, 32)))
    assert len(frames) == 3
    for i, f in enumerate(frames):
        assert same_bits(f, tifffile.imread(tmp_path / f"t_{i:02d}.tif")), i
    own = list(fluoray.movie(vol, time="0:2", size=(40, 32), per_frame_range=True))
    assert same_bits(own[0], frames[0]) and not same_bits(own[2], frames[2])
