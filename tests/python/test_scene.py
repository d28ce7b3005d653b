# Scenes: FluoRender's defaults as the CLI makes them, scene files in and out, attribute
# access with the scene files' key names, meshes from files and from arrays.
import json
import os

import numpy as np
import pytest
import tifffile

import fluoray
from helpers import blobs, same_bits, write_imagej


@pytest.fixture
def stack(tmp_path):
    a = blobs((10, 24, 30), np.uint16, channels=2)
    path = tmp_path / "stack.tif"
    write_imagej(path, a, (2.0, 0.5, 0.5), "CZYX")
    return str(path), a


def test_default_scene_equals_cli_scene(cli, stack):
    path, a = stack
    want = json.loads(cli("scene", path))
    assert json.loads(fluoray.Scene.from_file(path).to_json()) == want
    assert json.loads(fluoray.Scene.from_data(fluoray.open(path)).to_json()) == want
    one = json.loads(cli("scene", path, "--channel", "1"))
    assert json.loads(fluoray.Scene.from_data(fluoray.open(path), channel=1).to_json()) == one


def test_attributes_are_the_scene_file_keys(stack):
    path, a = stack
    scene = fluoray.Scene.from_data(fluoray.Volume(a, spacing=(2.0, 0.5, 0.5), axes="CZYX"))
    scene.camera.azimuth = 30
    scene.channels[1].gamma3d = np.float32(1.25)
    scene.channels[1].color = np.array([0.0, 1.0, 0.5])
    scene.groups[0].tone.equalize = 0.25
    scene.mode = "layered"
    scene.size = (64, 48)
    j = json.loads(scene.to_json())
    assert j["view"]["camera"]["azimuth"] == 30
    assert j["view"]["size"] == [64, 48] and j["view"]["mode"] == "layered"
    ch = j["layers"][0]["group"]["channels"][1]
    assert ch["gamma3d"] == 1.25 and ch["color"] == [0.0, 1.0, 0.5]
    assert j["layers"][0]["group"]["tone"]["equalize"] in (0.25, [0.25, 0.25, 0.25])
    assert scene.view.camera.azimuth == 30 and scene.channels[1]["gamma3d"] == 1.25
    with pytest.raises(AttributeError, match="no key 'azimut'"):
        scene.camera.azimut = 3
    scene.channels[0].alpha = 2.0
    with pytest.raises(fluoray.Error, match="/layers/0/group/channels/0/alpha: 2 is outside"):
        scene.to_json()


def test_scene_file_round_trip_renders_the_same(cli, stack, tmp_path):
    path, a = stack
    scene = fluoray.Scene.from_file(path)
    scene.camera.elevation = 25
    scene.channels[0].mode = "mip"
    scene.size = (50, 40)
    saved = tmp_path / "scene.json"
    scene.save(saved)
    again = fluoray.Scene.from_file(saved)
    assert again.to_json() == scene.to_json()
    img = fluoray.render(again)
    assert same_bits(img, fluoray.render(scene))
    out = tmp_path / "cli.tif"
    cli("render", saved, "-o", out)
    assert same_bits(img, tifffile.imread(out))


def test_keyframes_of_a_scene_file_are_kept(cli, stack, tmp_path):
    path, a = stack
    j = json.loads(fluoray.Scene.from_file(path).to_json())
    j["keyframes"] = [{"frame": 0, "camera": {"azimuth": 0}},
                      {"frame": 4, "camera": {"azimuth": 90}}]
    p = tmp_path / "keys.json"
    p.write_text(json.dumps(j))
    s = fluoray.Scene.from_file(p)
    assert s.keyframes == j["keyframes"]
    # the movie of the key frames is the CLI's (5 frames: the last key + 1)
    s.size = (32, 24)
    s.save(p)
    cli("movie", p, "-o", tmp_path / "k_%02d.tif")
    frames = list(fluoray.movie(s))
    assert len(frames) == 5
    for i, f in enumerate(frames):
        assert same_bits(f, tifffile.imread(tmp_path / f"k_{i:02d}.tif")), i


def test_fluorender_project_opens_as_the_cli_renders_it(cli, tmp_path):
    here = os.path.dirname(os.path.abspath(__file__))
    ref = os.path.join(here, "..", "..", "..", "shared", "reference", "fluorender-2.26")
    vrp = os.path.join(ref, "mip_default_z4.vrp")
    if not os.path.exists(vrp):
        pytest.skip(f"{vrp} absent")
    try:
        scene = fluoray.Scene.from_file(vrp)
    except fluoray.Error as e:
        pytest.skip(f"the project's data is not here: {e}")
    out = tmp_path / "cli.tif"
    cli("render", vrp, "-o", out, "--size", "64x60")
    assert same_bits(fluoray.render(scene, size=(64, 60)), tifffile.imread(out))


def write_obj(path, vertices, triangles):
    with open(path, "w") as f:
        for v in vertices:
            f.write("v %r %r %r\n" % tuple(float(x) for x in v))
        for t in triangles:
            f.write("f %d %d %d\n" % tuple(int(i) + 1 for i in t))


def test_mesh_from_arrays_equals_mesh_from_file(cli, stack, tmp_path):
    path, a = stack
    # A tetrahedron inside the volume (15 x 12 x 20 microns).
    v = np.array([[3, 3, 4], [12, 3, 6], [7, 10, 5], [7, 6, 16]], np.float32)
    t = np.array([[0, 1, 2], [0, 1, 3], [1, 2, 3], [0, 2, 3]])
    obj = tmp_path / "tet.obj"
    write_obj(obj, v, t)
    base = fluoray.Scene.from_file(path)
    plain = fluoray.render(base, size=(60, 48))
    from_file = base.copy().add_mesh(obj, color=[1, 0.5, 0])
    from_arrays = fluoray.Scene.from_file(path).add_mesh(vertices=v, triangles=t, color=[1, 0.5, 0])
    a_img = fluoray.render(from_file, size=(60, 48))
    b_img = fluoray.render(from_arrays, size=(60, 48))
    assert not same_bits(a_img, plain)  # the mesh is drawn
    assert same_bits(a_img, b_img)
    out = tmp_path / "cli.tif"
    cli("render", path, "-o", out, "--size", "60x48", "--mesh", f"{obj}:1,0.5,0")
    assert same_bits(a_img, tifffile.imread(out))
    with pytest.raises(fluoray.Error, match="indexes vertex 9"):
        fluoray.Scene.from_file(path).add_mesh(vertices=v, triangles=[[0, 1, 9]])


def test_channel_colors_file_or_spec(data_dir):
    # The shared LIF's LUTs are Green and Red (MANIFEST.tsv): its default scene shows them,
    # and channel_colors="spec" gives FluoRender's red and green instead.
    lif = os.path.join(data_dir, "leica_PR2729_frameOrderCombinedScanTypes.lif")
    colors = lambda s: [list(c.color) for c in s.channels]
    assert colors(fluoray.Scene.from_file(lif)) == [[0, 1, 0], [1, 0, 0]]
    assert colors(fluoray.Scene.from_file(lif, channel_colors="spec")) == [[1, 0, 0], [0, 1, 0]]
    ds = fluoray.open(lif)
    assert colors(fluoray.Scene.from_data(ds)) == [[0, 1, 0], [1, 0, 0]]
    assert colors(fluoray.Scene.from_data(ds, channel_colors="spec")) == [[1, 0, 0], [0, 1, 0]]
    with pytest.raises(fluoray.Error, match="channel_colors"):
        fluoray.Scene.from_data(ds, channel_colors="lut")
