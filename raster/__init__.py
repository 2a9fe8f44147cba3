"""raster: a CPU tile rasterizer compiled with Numba.

Flat, Gouraud and Phong shading with the Phong and Blinn-Phong reflection
models, point and directional lights with distance attenuation, computed as
OpenGL computes them; meshes from files with their parts, materials, textures
and vertex colours (load_asset). README.md has the quick start; docs/ (an mkdocs
site: `mkdocs build`) the guide, the API reference and the architecture.
"""

from typing import TYPE_CHECKING

from ._version import __version__
from .model import primitives
from .model.asset import AssetPart, load_asset, load_mesh
from .model.camera import Camera
from .errors import (AssetWarning, CameraError, LightError, MaterialError, MeshError, MeshFileError,
                     RasterError, RasterTypeError, RasterValueError, RenderError, SceneFileError, TextureError)
from .image import Frame
from .model.light import Light
from .model.material import Material
from .model.mesh import Mesh
from .model.scene import Scene
from .model.texture import Texture
from . import _moved

if TYPE_CHECKING:  # what the lazy names below are, for type checkers and the API reference
    from ._warmup import warmup
    from .io.scenefile import load_scene
    from .renderer import Renderer, render

_moved.install()


# Loaded at first use: the renderer and what calls it import the compiled engine (Numba: about half a
# second) and the dataset tool its own modules, so `import raster` and the model load without them.
_LAZY = {"Renderer": ("renderer", "Renderer"), "render": ("renderer", "render"),
         "load_scene": ("io.scenefile", "load_scene"), "warmup": ("_warmup", "warmup"),
         "dataset": ("dataset", None)}


def __getattr__(name):
    if name in _LAZY:
        import importlib

        module, attribute = _LAZY[name]
        loaded = importlib.import_module(f"raster.{module}")
        value = loaded if attribute is None else getattr(loaded, attribute)
        globals()[name] = value
        return value
    # a module that moved into a subpackage, asked for by its old name (raster.mesh, raster.shading, ...)
    if f"raster.{name}" in _moved.MOVED:
        return _moved.moved(f"raster.{name}")
    raise AttributeError(f"module 'raster' has no attribute {name!r}")

__all__ = [
    "AssetPart", "Camera", "Frame", "Light", "Material", "Mesh", "Renderer", "Scene", "Texture", "load_asset",
    "load_mesh", "load_scene", "primitives", "render", "warmup", "dataset",
    "RasterError", "RasterValueError", "RasterTypeError", "MeshError", "MeshFileError", "MaterialError",
    "LightError", "CameraError", "RenderError", "SceneFileError", "TextureError", "AssetWarning",
]
