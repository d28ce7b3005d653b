"""fluoray: FluoRender's volume rendering on the CPU, from NumPy arrays and files.

    import fluoray
    vol = fluoray.Volume(array, spacing=(2.0, 0.5, 0.5), axes="CZYX")
    scene = fluoray.Scene.from_data(vol)
    scene.channels[0].gamma3d = 1.0
    image = fluoray.render(scene, mode="mip", azimuth=30)
    fluoray.write("out.png", image)

Conventions, stated once:
- Arrays are in NumPy's order: the slowest axis first, (z, y, x) for a volume, with
  time (T) and channel (C) axes named by ``axes=`` as napari and tifffile name them.
- Spacing is in microns per voxel in the order of the spatial axes, (z, y, x).
- Images are (height, width, 4) float32 arrays of premultiplied RGBA, row 0 at the top,
  exactly what ``fluoray render`` writes to a float TIFF or EXR.
- Scenes are the scene files of docs/scene-format.md, held as JSON and read through
  attributes with the files' key names (``scene.view.camera.azimuth``,
  ``scene.channels[0].gamma3d``); the library checks them at every render.
- Errors from the library are ``fluoray.Error`` carrying its message.
"""

from ._fluoray import Error
from .data import Dataset, Volume, open
from .image import Image, compare, read_image, tonemap, write
from .scene import Scene
from .render import movie, render, turntable

__all__ = [
    "Error",
    "Dataset",
    "Volume",
    "open",
    "Image",
    "compare",
    "read_image",
    "tonemap",
    "write",
    "Scene",
    "render",
    "movie",
    "turntable",
]
