"""raster: a CPU tile rasterizer compiled with Numba.

Flat, Gouraud and Phong shading with the Phong and Blinn-Phong reflection
models, point and directional lights with distance attenuation, computed as
OpenGL computes them; meshes from files with their parts, materials, textures
and vertex colours (load_asset). See README.md for the quick start and the API.
"""

from ._version import __version__
from . import _numba_cache

# Every module that defines a compiled kernel is imported here, so that all of them cache in raster's own
# folder (see _numba_cache.py).
with _numba_cache.kernels():
    from . import primitives
    from .asset import AssetPart, load_asset, load_mesh
    from .camera import Camera
    from .errors import (AssetWarning, CameraError, LightError, MaterialError, MeshError, MeshFileError,
                         RasterError, RasterTypeError, RasterValueError, RenderError, SceneFileError, TextureError)
    from .image import Frame
    from .light import Light
    from .material import Material
    from .mesh import Mesh
    from .renderer import Renderer, render
    from .scene import Scene
    from .scenefile import load_scene
    from .texture import Texture
from . import dataset  # raster.dataset.render, load_index: Dask is imported only when a run starts

__all__ = [
    "AssetPart", "Camera", "Frame", "Light", "Material", "Mesh", "Renderer", "Scene", "Texture", "load_asset",
    "load_mesh", "load_scene", "primitives", "render", "dataset",
    "RasterError", "RasterValueError", "RasterTypeError", "MeshError", "MeshFileError", "MaterialError",
    "LightError", "CameraError", "RenderError", "SceneFileError", "TextureError", "AssetWarning",
]
