"""raster: a CPU tile rasterizer compiled with Numba.

Flat, Gouraud and Phong shading with the Phong and Blinn-Phong reflection
models, point and directional lights with distance attenuation, computed as
OpenGL computes them; meshes from files with their parts, materials, textures
and vertex colours (load_asset). README.md has the quick start; docs/ (an mkdocs
site: `mkdocs build`) the guide, the API reference and the architecture.
"""

from ._version import __version__
from . import _numba_cache

# Every module that defines a compiled kernel is imported here, so that all of them cache in raster's own
# folder (see _numba_cache.py).
with _numba_cache.kernels():
    from .model import primitives
    from .model.asset import AssetPart, load_asset, load_mesh
    from .model.camera import Camera
    from .errors import (AssetWarning, CameraError, LightError, MaterialError, MeshError, MeshFileError,
                         RasterError, RasterTypeError, RasterValueError, RenderError, SceneFileError, TextureError)
    from .image import Frame
    from .model.light import Light
    from .model.material import Material
    from .model.mesh import Mesh
    from .renderer import Renderer, render
    from .model.scene import Scene
    from .io.scenefile import load_scene
    from .model.texture import Texture
from ._warmup import warmup
from . import dataset  # raster.dataset.render, load_index: Dask is imported only when a run starts
from . import _moved

_moved.install()


def __getattr__(name):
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
