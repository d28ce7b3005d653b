# fluoray.open against the C++ reader as the CLI uses it, for every file in
# ../shared/data: the same metadata as `fluoray info --json` (ranges included, so every
# voxel is counted), the same render as `fluoray render`, or the same error.
import csv
import json
import os

import numpy as np
import pytest
import tifffile

import fluoray
from helpers import same_bits


def manifest(data_dir):
    with open(os.path.join(data_dir, "MANIFEST.tsv"), newline="") as f:
        return [row["filename"] for row in csv.DictReader(f, delimiter="\t")]


def test_every_shared_file_opens_as_the_cli_reads_it(cli, data_dir, tmp_path):
    names = manifest(data_dir)
    assert names, "MANIFEST.tsv lists no files"
    opened = 0
    for name in names:
        path = os.path.join(data_dir, name)
        try:
            want = json.loads(cli("info", "--json", path))
            # A multiresolution file: the module's arrays are level 0, while the CLI
            # describes the coarsest level unless asked for another; both render the
            # level the view picks.
            level = ["--level", "0"] if "levels" in want else []
            if level:
                want = json.loads(cli("info", "--json", *level, path))
        except RuntimeError as e:
            # The CLI cannot read it: neither can the module, with the library's message.
            with pytest.raises(fluoray.Error) as err:
                fluoray.open(path)
            assert str(err.value) in str(e), name
            continue
        ds = fluoray.open(path)
        assert ds.info == want, name
        assert (ds.channels, ds.frames) == (want["channels"], want["frames"])
        v = ds.volume(ds.channels - 1, ds.frames - 1)
        assert v.shape == (want["size"]["z"], want["size"]["y"], want["size"]["x"]), name
        for c in range(ds.channels):  # the arrays hold the voxels the reader counted
            vals = [ds.volume(c, t) for t in range(ds.frames)]
            vals = [x[np.isfinite(x)] if x.dtype == np.float32 else x for x in vals]
            lo, hi = min(float(x.min()) for x in vals), max(float(x.max()) for x in vals)
            assert [lo, hi] == pytest.approx(want["range"][c], rel=1e-6), name
        out = tmp_path / "cli.tif"
        cli("render", path, "-o", out, "--size", "40x32")
        got = fluoray.render(fluoray.Scene.from_data(ds), size=(40, 32))
        assert same_bits(got, tifffile.imread(out)), name
        opened += 1
    assert opened > 0


def test_tiff_voxels_equal_tifffiles(data_dir):
    # An independent reader: tifffile's (z, y, x) planes of an ImageJ stack.
    path = os.path.join(data_dir, "neubias_xyzc_16bit__spots.tif")
    if not os.path.exists(path):
        pytest.skip(f"{path} absent")
    ref = tifffile.imread(path)  # (z, c, y, x)
    ds = fluoray.open(path)
    for c in range(ds.channels):
        np.testing.assert_array_equal(ds.volume(c), ref[:, c])


def test_missing_and_bad_files_raise_with_the_path(tmp_path):
    with pytest.raises(fluoray.Error, match="nope.tif"):
        fluoray.open(tmp_path / "nope.tif")
    bad = tmp_path / "bad.tif"
    bad.write_bytes(b"II*\0garbage")
    with pytest.raises(fluoray.Error, match="bad.tif"):
        fluoray.open(bad)


def test_views_of_an_opened_file_outlive_the_dataset(data_dir):
    path = os.path.join(data_dir, "stardist_img3d.tif")
    if not os.path.exists(path):
        pytest.skip(f"{path} absent")
    ds = fluoray.open(path)
    v = ds.volume()
    expect = v.copy()
    del ds
    import gc
    gc.collect()
    np.testing.assert_array_equal(v, expect)
