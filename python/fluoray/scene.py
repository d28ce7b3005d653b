"""Scenes: what to render, as the scene files of docs/scene-format.md, with attribute
access by the files' key names. A Scene holds the datasets and meshes it shows, so a
render reads nothing."""

import copy
import json
import os

import numpy as np

from . import _fluoray
from .data import Dataset, Volume


def _plain(value):
    """A value as JSON holds it (NumPy scalars and arrays, tuples to numbers and lists)."""
    if isinstance(value, _Node):
        return value._data
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, (tuple, list)):
        return [_plain(v) for v in value]
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    return value


def _wrap(value, path):
    if isinstance(value, dict):
        return _Node(value, path)
    if isinstance(value, list) and any(isinstance(v, dict) for v in value):
        return _List(value, path)
    return value  # numbers, strings and lists of numbers (mutable in place)


class _Node:
    """A JSON object of the scene; its keys are attributes. Unknown keys are errors,
    so a misspelt parameter never passes silently."""

    __slots__ = ("_data", "_path")

    def __init__(self, data, path):
        object.__setattr__(self, "_data", data)
        object.__setattr__(self, "_path", path)

    def __getattr__(self, key):
        data = object.__getattribute__(self, "_data")
        if key in data:
            return _wrap(data[key], f"{self._path}/{key}")
        raise AttributeError(f"{self._path or '/'}: no key {key!r} (keys: {', '.join(data)})")

    def __setattr__(self, key, value):
        if key not in self._data:
            raise AttributeError(
                f"{self._path or '/'}: no key {key!r} (keys: {', '.join(self._data)})")
        self._data[key] = _plain(value)

    __getitem__ = __getattr__
    __setitem__ = __setattr__

    def __contains__(self, key):
        return key in self._data

    def __dir__(self):
        return list(self._data)

    def keys(self):
        return self._data.keys()

    def to_dict(self):
        return copy.deepcopy(self._data)

    def __repr__(self):
        return json.dumps(self._data, indent=1)


class _List:
    __slots__ = ("_data", "_path")

    def __init__(self, data, path):
        self._data, self._path = data, path

    def __len__(self):
        return len(self._data)

    def __getitem__(self, i):
        return _wrap(self._data[i], f"{self._path}/{i}")

    def __setitem__(self, i, value):
        self._data[i] = _plain(value)

    def __iter__(self):
        return (self[i] for i in range(len(self)))

    def append(self, value):
        self._data.append(_plain(value))

    def __repr__(self):
        return json.dumps(self._data, indent=1)


class Scene:
    """A scene: ``view`` (size, camera, background, mode, tone, fog), ``layers`` (groups
    and bare channels) and ``meshes``, named as in scene files. Shortcuts: ``camera``
    (= view.camera), ``channels`` (every channel of every layer, in order), ``size``,
    ``mode`` (= view.mode, the channel mode), ``tone`` (= view.tone)."""

    def __init__(self, data=None, provider=None):
        self._data = data if data is not None else {"version": 1, "layers": []}
        self._provider = provider if provider is not None else _fluoray._Provider()
        self.keyframes = None
        self.warnings = []

    # Making scenes ---------------------------------------------------------------------

    @classmethod
    def from_data(cls, data, channel=-1, channel_colors="file"):
        """FluoRender's default scene (api/default_scene.h) for one or more datasets:
        every channel (or `channel` alone) in one composite group, the shipped transfer
        function, 512 pixels on the long side. Colours: those the files state, else
        red/green/blue/white; with `channel_colors="spec"`, red/green/blue/white always.
        `data`: a Dataset (fluoray.open), a Volume, a NumPy (z, y, x) array, or a list
        of them."""
        items = data if isinstance(data, (list, tuple)) else [data]
        scene = cls()
        names = [scene._hold(d) for d in items]
        if not names:
            raise _fluoray.Error("Scene.from_data: no data")
        scene._data = json.loads(
            scene._provider.default_scene(names, int(channel), str(channel_colors)))
        return scene

    @classmethod
    def from_file(cls, path, channel_colors="file"):
        """A scene file (.json, with its key frames), a FluoRender project (.vrp) or a
        data file (its default scene, coloured as `channel_colors` says: see
        from_data), opened as ``fluoray render`` opens it (api/open_scene.h); the files
        it shows are read now."""
        path = os.fspath(path)
        scene = cls()
        text, warnings = scene._provider.open_scene(path, str(channel_colors))
        scene._data = json.loads(text)
        scene.warnings = list(warnings)
        if path.lower().endswith(".json"):
            with open(path, encoding="utf-8") as f:
                scene.keyframes = json.load(f).get("keyframes")
        return scene

    def copy(self):
        """An independent scene showing the same data (the datasets are shared)."""
        s = Scene(copy.deepcopy(self._data), self._provider)
        s.keyframes = copy.deepcopy(self.keyframes)
        return s

    def _hold(self, data):
        if isinstance(data, np.ndarray):
            data = Volume(data)
        if not isinstance(data, Dataset):
            raise _fluoray.Error(
                f"expected a fluoray.Dataset, fluoray.Volume or NumPy array, got {type(data).__name__}")
        self._provider.add_dataset(data.name, data._handle)
        return data.name

    def add_data(self, data, channel=-1, channel_colors="file"):
        """Adds the channels of another dataset as a new group with the default look
        (colours as from_data gives them)."""
        name = self._hold(data)
        extra = json.loads(
            self._provider.default_scene([name], int(channel), str(channel_colors)))
        self._data.setdefault("layers", []).extend(extra["layers"])
        return self

    def add_mesh(self, path=None, vertices=None, triangles=None, normals=None, name=None,
                 **look):
        """Adds a mesh from a file (OBJ, PLY, STL) or from arrays: `vertices` (n, 3) in
        microns, `triangles` (m, 3) vertex indices, optional `normals` (n, 3). `look`
        keys are the scene file's mesh keys (color, alpha, ambient, specular, shininess,
        transform, visible)."""
        if path is not None:
            path = os.path.abspath(os.fspath(path))
            self._provider.add_mesh_file(path, path)
            file = path
        else:
            if vertices is None or triangles is None:
                raise _fluoray.Error("add_mesh: give a file or vertices and triangles")
            file = name or f"mesh:{id(vertices):x}:{len(self._data.get('meshes', []))}"
            self._provider.add_mesh_arrays(file, np.asarray(vertices), np.asarray(triangles),
                                           None if normals is None else np.asarray(normals))
        layer = {"file": file}
        if name is not None:
            layer["name"] = name
        layer.update(_plain(look))
        self._data.setdefault("meshes", []).append(layer)
        self._data = json.loads(_fluoray.canonical_scene(json.dumps(self._data)))
        return self

    # Reading and writing ---------------------------------------------------------------

    def to_json(self):
        """The scene file's text, every parameter written out (and the key frames, when
        the scene has them); raises fluoray.Error naming the JSON path of a bad value."""
        text = _fluoray.canonical_scene(self._json_text())
        if not self.keyframes:
            return text
        data = json.loads(text)
        data["keyframes"] = self.keyframes
        return json.dumps(data, indent=2) + "\n"

    def save(self, path):
        with open(os.fspath(path), "w", encoding="utf-8") as f:
            f.write(self.to_json())

    def to_dict(self):
        return copy.deepcopy(self._data)

    def _json_text(self):
        return json.dumps(self._data)

    def _sync_files(self):
        """Opens channel files a scene names that it does not hold yet (set by hand)."""
        for layer in self._data.get("layers", []):
            for ch in (layer.get("group", {}).get("channels", []) if "group" in layer
                       else [layer.get("channel", {})]):
                f = ch.get("file")
                if isinstance(f, str) and f and not self._provider.has_dataset(f) and \
                        os.path.exists(f):
                    self._provider.load_file(f)

    # Attribute access ------------------------------------------------------------------

    def __getattr__(self, key):
        data = self.__dict__.get("_data")
        if data is not None and key in data:
            return _wrap(data[key], f"/{key}")
        raise AttributeError(f"Scene has no attribute {key!r}")

    @property
    def view(self):
        return _wrap(self._data.setdefault("view", {}), "/view")

    @property
    def camera(self):
        return self.view.camera

    @property
    def tone(self):
        return self.view.tone

    @property
    def mode(self):
        return self._data["view"]["mode"]

    @mode.setter
    def mode(self, value):
        self._data["view"]["mode"] = str(value)

    @property
    def size(self):
        return tuple(self._data["view"]["size"])

    @size.setter
    def size(self, value):
        w, h = value
        self._data["view"]["size"] = [int(w), int(h)]

    @property
    def layers(self):
        return _List(self._data.setdefault("layers", []), "/layers")

    @property
    def channels(self):
        """Every channel of every layer in order (groups' members and bare channels)."""
        out = []
        for i, layer in enumerate(self._data.get("layers", [])):
            if "group" in layer:
                for j, ch in enumerate(layer["group"].get("channels", [])):
                    out.append(_Node(ch, f"/layers/{i}/group/channels/{j}"))
            elif "channel" in layer:
                out.append(_Node(layer["channel"], f"/layers/{i}/channel"))
        return out

    @property
    def groups(self):
        return [_Node(layer["group"], f"/layers/{i}/group")
                for i, layer in enumerate(self._data.get("layers", [])) if "group" in layer]

    def __repr__(self):
        chans = self.channels
        w, h = self.size if "view" in self._data else (0, 0)
        return f"<fluoray.Scene {w}x{h}, {len(chans)} channel(s), {len(self._data.get('meshes', []))} mesh(es)>"
