"""raster: a CPU tile rasterizer compiled with Numba.

Flat, Gouraud and Phong shading with the Phong and Blinn-Phong reflection
models, point and directional lights with distance attenuation, computed as
OpenGL computes them; meshes from files with their parts, materials, textures
and vertex colours (load_asset). README.md has the quick start; docs/ (an mkdocs
site: `mkdocs build`) the guide, the API reference and the architecture.
"""

import importlib.util
from typing import TYPE_CHECKING

from ._version import __version__
from .errors import (AssetWarning, CameraError, LightError, MaterialError, MeshError, MeshFileError,
                     RasterError, RasterTypeError, RasterValueError, RenderError, SceneFileError, TextureError)
from . import _moved

if TYPE_CHECKING:  # what the lazy names below are, for type checkers and the API reference
    from . import dataset
    from ._warmup import warmup
    from .image import Frame
    from .io.scenefile import load_scene
    from .model import primitives
    from .model.asset import AssetPart, load_asset, load_mesh
    from .model.camera import Camera
    from .model.light import Light
    from .model.material import Material, PBRMaterial
    from .model.mesh import Mesh
    from .model.scene import Scene
    from .model.texture import Texture
    from .renderer import Renderer, render
    from .surface import flow

_moved.install()


# Loaded at first use, so that `import raster` costs next to nothing: the model imports NumPy (and
# starts its BLAS threads), the renderer and what calls it the compiled engine (Numba: about half a
# second), and the command line sets the process up before either (raster/cli/__init__.py).
_LAZY = {"AssetPart": ("model.asset", "AssetPart"), "load_asset": ("model.asset", "load_asset"),
         "load_mesh": ("model.asset", "load_mesh"), "Camera": ("model.camera", "Camera"),
         "Frame": ("image", "Frame"), "Light": ("model.light", "Light"),
         "Material": ("model.material", "Material"), "PBRMaterial": ("model.material", "PBRMaterial"),
         "Mesh": ("model.mesh", "Mesh"),
         "Scene": ("model.scene", "Scene"), "Texture": ("model.texture", "Texture"),
         "primitives": ("model.primitives", None),
         "Renderer": ("renderer", "Renderer"), "render": ("renderer", "render"),
         "load_scene": ("io.scenefile", "load_scene"), "warmup": ("_warmup", "warmup"),
         "dataset": ("dataset", None), "flow": ("surface", "flow")}


def __getattr__(name):
    if name in _LAZY:
        module, attribute = _LAZY[name]
        loaded = importlib.import_module(f"raster.{module}")
        value = loaded if attribute is None else getattr(loaded, attribute)
        globals()[name] = value
        return value
    # a module that moved into a subpackage, asked for by its old name (raster.mesh, raster.shading, ...)
    if f"raster.{name}" in _moved.MOVED:
        return _moved.moved(f"raster.{name}")
    # a subpackage or module not imported yet (raster.image, raster.pipeline, ...), as an eager package has
    if not name.startswith("_") and importlib.util.find_spec(f"raster.{name}") is not None:
        return importlib.import_module(f"raster.{name}")
    raise AttributeError(f"module 'raster' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__))


__all__ = [
    "AssetPart", "Camera", "Frame", "Light", "Material", "PBRMaterial", "Mesh", "Renderer", "Scene", "Texture", "load_asset",
    "load_mesh", "load_scene", "primitives", "render", "warmup", "dataset", "flow",
    "RasterError", "RasterValueError", "RasterTypeError", "MeshError", "MeshFileError", "MaterialError",
    "LightError", "CameraError", "RenderError", "SceneFileError", "TextureError", "AssetWarning",
]
