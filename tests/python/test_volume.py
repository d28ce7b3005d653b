# fluoray.Volume over NumPy arrays: zero copy for C-contiguous input, one copy
# otherwise, clear errors for bad input, views that outlive their dataset.
import gc

import numpy as np
import pytest

import fluoray
from helpers import blobs


def address(a):
    return a.__array_interface__["data"][0]


def test_contiguous_array_is_used_in_place():
    a = blobs((12, 10, 8), np.uint16)
    vol = fluoray.Volume(a, spacing=(2.0, 0.5, 0.5))
    v = vol.volume(0, 0)
    assert address(v) == address(a)  # the volume's voxels are the array's memory
    assert vol._handle.address(0, 0) == address(a)
    a[3, 4, 5] = 1234  # the same memory, seen through the volume
    assert vol.volume()[3, 4, 5] == 1234


def test_channels_of_a_contiguous_czyx_array_are_used_in_place():
    a = blobs((6, 7, 9), np.uint8, channels=3)
    vol = fluoray.Volume(a, spacing=(1, 1, 1), axes="CZYX")
    assert vol.channels == 3 and vol.frames == 1
    for c in range(3):
        assert address(vol.volume(c)) == address(a[c])
        assert np.array_equal(vol.volume(c), a[c])


def test_other_layouts_are_copied_once_and_the_input_left_alone():
    a = blobs((6, 7, 9), np.uint16, channels=2)
    zcyx = np.ascontiguousarray(a.transpose(1, 0, 2, 3))  # ImageJ's order: not contiguous per channel
    before = zcyx.copy()
    vol = fluoray.Volume(zcyx, axes="ZCYX")
    for c in range(2):
        assert np.array_equal(vol.volume(c), a[c])
        assert address(vol.volume(c)) != address(zcyx)
    f = np.asfortranarray(a[0])
    vf = fluoray.Volume(f)
    assert np.array_equal(vf.volume(), a[0])
    assert np.array_equal(zcyx, before)


def test_tczyx_axes_give_time_points_and_channels():
    a = blobs((5, 6, 7), np.float32, channels=6).reshape(3, 2, 5, 6, 7)
    vol = fluoray.Volume(a, spacing=(3, 2, 1), axes="TCZYX")
    assert (vol.frames, vol.channels) == (3, 2)
    assert vol.spacing == (3.0, 2.0, 1.0)
    assert vol.shape == (5, 6, 7)
    for t in range(3):
        for c in range(2):
            assert address(vol.volume(c, t)) == address(a[t, c])
    assert np.array_equal(vol.to_array(), a)


def test_info_describes_the_array():
    a = blobs((4, 5, 6), np.uint16, channels=2)
    vol = fluoray.Volume(a, spacing=(2.0, 0.25, 0.5), axes="CZYX", channel_names=["dna", "actin"])
    i = vol.info
    assert i["size"] == {"x": 6, "y": 5, "z": 4}
    assert i["spacing"] == {"x": 0.5, "y": 0.25, "z": 2.0}
    assert i["dtype"] == "u16" and i["channels"] == 2 and i["frames"] == 1
    assert [c["name"] for c in i["channel_info"]] == ["dna", "actin"]
    assert i["range"][1] == [int(a[1].min()), int(a[1].max())]


@pytest.mark.parametrize("array, kwargs, message", [
    (np.zeros((4, 4), np.uint8), {}, "axes 'ZYX' name 3 axes but the array has 2"),
    (np.zeros((2, 4, 4, 4), np.uint8), {}, "name 3 axes but the array has 4"),
    (np.zeros((4, 4, 4), np.int32), {}, "uint8, uint16 or float32, got int32"),
    (np.zeros((4, 4, 4), np.float64), {}, "got float64"),
    (np.zeros((0, 4, 4), np.uint8), {}, "empty"),
    (np.zeros((4, 4, 4), np.uint8), {"spacing": (1, float("nan"), 1)}, "spacing y must be"),
    (np.zeros((4, 4, 4), np.uint8), {"spacing": (1, 1, -2)}, "spacing x must be"),
    (np.zeros((4, 4, 4), np.uint8), {"spacing": (1, 1)}, "spacing needs 3 values"),
    (np.zeros((4, 4, 4), np.uint8), {"axes": "ZZX"}, "must name Z, Y and X once"),
    (np.zeros((4, 4, 4, 4), np.uint8), {"axes": "QZYX"}, "must name Z, Y and X once"),
])
def test_bad_arrays_raise_clear_errors(array, kwargs, message):
    with pytest.raises(fluoray.Error, match=message.replace("(", r"\(").replace(")", r"\)")):
        fluoray.Volume(array, **kwargs)


def test_big_endian_input_is_read_as_its_values():
    a = blobs((4, 5, 6), np.uint16)
    vol = fluoray.Volume(a.astype(">u2"))
    assert np.array_equal(vol.volume(), a)


def test_view_outlives_its_dataset():
    a = blobs((8, 9, 10), np.uint16)
    vol = fluoray.Volume(np.asfortranarray(a))  # the copy is owned by the dataset alone
    v = vol.volume()
    del vol
    gc.collect()
    np.testing.assert_array_equal(v, a)
    # and an array the volume borrows stays alive through the volume's views
    b = blobs((8, 9, 10), np.uint8)
    expect = b.copy()
    view = fluoray.Volume(b).volume()
    del b
    gc.collect()
    np.testing.assert_array_equal(view, expect)
