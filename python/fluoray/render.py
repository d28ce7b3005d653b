"""fluoray.render: a scene to an image through the library's RenderScene, the frame path
of ``fluoray render`` (render/scene_renderer.h), with the GIL released."""

import copy
import json

import numpy as np

from . import _fluoray
from .data import Dataset
from .image import _image
from .scene import Scene, _plain

_CAMERA_KEYS = ("azimuth", "elevation", "roll", "zoom", "projection", "fov")


def _as_scene(scene):
    if isinstance(scene, Scene):
        return scene
    if isinstance(scene, (Dataset, np.ndarray, list, tuple)):
        return Scene.from_data(scene)
    raise _fluoray.Error(
        f"render: expected a fluoray.Scene, Dataset, Volume or array, got {type(scene).__name__}")


def _overridden(scene, size, mode, channel_mode, camera, channels):
    """The scene's JSON with the convenience keywords applied (a copy; `scene` is kept)."""
    data = scene._data
    if size is None and mode is None and channel_mode is None and not camera and not channels:
        return data
    data = copy.deepcopy(data)
    view = data.setdefault("view", {})
    if size is not None:
        w, h = size
        view["size"] = [int(w), int(h)]
    if channel_mode is not None:
        view["mode"] = str(channel_mode)
    cam = view.setdefault("camera", {})
    for k, v in camera.items():
        cam[k] = _plain(v)
    chans = Scene(data, scene._provider).channels
    if mode is not None:
        for ch in chans:
            ch.mode = str(mode)
    if channels:
        items = channels.items() if isinstance(channels, dict) else enumerate(channels)
        for i, over in items:
            if not -len(chans) <= i < len(chans):
                raise _fluoray.Error(
                    f"channels: index {i} is outside 0 to {len(chans) - 1}")
            for k, v in (over or {}).items():
                setattr(chans[i], k, v)
    return data


def render(scene, size=None, threads=None, depth=False, engine="fast", mode=None,
           channel_mode=None, channels=None, _range_frame=-1, **camera):
    """Renders `scene` (a Scene, or data for Scene.from_data) to an Image: (height,
    width, 4) float32 premultiplied RGBA, bit for bit what ``fluoray render`` writes to
    a float TIFF for the same scene; with ``depth=True``, returns (image, depth).

    Keywords change a copy of the scene for this render only: `size` (w, h); `mode` of
    every channel ("dvr", "mip", "cmip"); `channel_mode` (the view's "composite",
    "layered" or "depth"); camera keys `azimuth`, `elevation`, `roll`, `zoom`,
    `projection`, `fov`; `channels` per-channel overrides, a list (or {index: dict}) of
    dicts of channel keys, e.g. ``channels=[{"gamma3d": 1.0}, {"color": (0, 1, 0)}]``.
    `threads`: worker threads (None: every core; process-wide); `engine`: "fast" or
    "reference" (the same image, only slower)."""
    for k in camera:
        if k not in _CAMERA_KEYS:
            raise TypeError(f"render() got an unexpected keyword argument {k!r}")
    scene = _as_scene(scene)
    scene._sync_files()
    data = _overridden(scene, size, mode, channel_mode, camera, channels)
    threads = 0 if threads is None else int(threads)
    if threads < 0:
        raise _fluoray.Error(f"threads: must be positive (or None for every core), got {threads}")
    color, d, seconds = scene._provider.render(json.dumps(data), str(engine), threads,
                                               int(_range_frame))
    img = _image(color, d)
    img.render_seconds = seconds  # RenderScene's own time (bench/python_bench.py)
    return (img, d) if depth else img


def movie(scene, rotate=None, frames=0, time=None, easing="linear", per_frame_range=False,
          threads=None, **kwargs):
    """The frames of a movie as an iterator of Images, planned as ``fluoray movie``
    plans them (api/movie.h PlanMovie): `rotate` "AXIS[:DEGREES]" (frame i turns the
    camera by DEGREES * E(i / N) about x, y or z), `time` "START:END[:STEP]" (the time
    points to play), the scene's key frames (Scene.from_file of a .json), `frames` N (0:
    from the plan's rules), `easing` "linear" or "smoothstep". With none of them, a time
    series plays its time points and a still volume turns 360 degrees about y. Other
    keywords are render's, applied to every frame. As in the CLI, every time point is
    shown with the u16 maxima and f32 ranges of the movie's first one, unless
    `per_frame_range`."""
    scene = _as_scene(scene)
    scene._sync_files()
    keys = json.dumps({"keyframes": scene.keyframes}) if scene.keyframes else "{}"
    plan = scene._provider.plan_movie(json.dumps(scene._data), keys, rotate or "", time or "",
                                      int(frames), str(easing))
    scenes = [json.loads(text) for text in plan]
    fixed = -1 if per_frame_range or not scenes else int(scenes[0]["view"]["frame"])
    for data in scenes:
        yield render(Scene(data, scene._provider), threads=threads, _range_frame=fixed, **kwargs)


def turntable(scene, frames=36, degrees=360.0, axis="y", **kwargs):
    """A turntable: ``movie(scene, rotate=f"{axis}:{degrees}", frames=frames)``, the
    frames of ``fluoray movie --rotate AXIS:DEGREES --frames N``."""
    return movie(scene, rotate=f"{axis}:{float(degrees):g}", frames=frames, **kwargs)
