"""Errors raised by raster, and the warning for what a mesh file holds that is not drawn.

Every error a user can cause derives from `RasterError`. The concrete classes
also derive from `ValueError` or `TypeError`, so `except ValueError` catches a
bad value wherever it came from. Messages name the argument, the offending
index or value, and what was expected.
"""

import os
import sys
import warnings

_PACKAGE = os.path.dirname(os.path.abspath(__file__)) + os.sep


class RasterError(Exception):
    """Base class of every error raster raises for bad input.

    Raised at the API boundary, before any compiled code runs. Each concrete class also derives from
    ValueError or TypeError, so ``except ValueError`` works too.

    Examples
    --------
    >>> import raster
    >>> try:
    ...     raster.Mesh([(0, 0, 0), (1, 0, 0), (0, 1, 0)], [(0, 1, 3)])
    ... except raster.RasterError as error:
    ...     print(type(error).__name__, isinstance(error, ValueError))
    ...     print(error)
    MeshError True
    Mesh faces[0][2] = 3 is out of range: expected 0 <= index < 3 (the number of positions); 1 indices are out of range
    """


class RasterValueError(RasterError, ValueError):
    """An argument has the right type but a value outside what is accepted."""


class RasterTypeError(RasterError, TypeError):
    """An argument has the wrong type, shape or dtype."""


class MeshError(RasterValueError):
    """A mesh's positions, faces or normals are invalid."""


class MaterialError(RasterValueError):
    """A material's colours, shininess or mode names are invalid."""


class LightError(RasterValueError):
    """A light's position, colours, attenuation or space are invalid."""


class CameraError(RasterValueError):
    """A camera's placement or projection is invalid."""


class RenderError(RasterValueError):
    """A render's size is invalid or its buffers cannot be allocated."""


class MeshFileError(RasterValueError):
    """A mesh file is missing, unreadable, unsupported or holds no triangles."""


class TextureError(RasterValueError):
    """A texture's file is missing or not an image, or its values, size, filter or wrap are invalid."""


class SceneFileError(RasterValueError):
    """A scene file is missing, malformed or holds an invalid value.

    Its message lists every error found in the file, one per line ("FILE: KEY: reason"), and its
    ``errors`` attribute holds the lines.
    """


class AssetWarning(UserWarning):
    """Something a mesh file (or trimesh) holds is dropped or approximated: said once per file.

    A warning, not an error: the file is drawn without what it lists (``warnings.simplefilter("error",
    raster.AssetWarning)`` makes it one).
    """


def caller_stacklevel():
    """warnings.warn's stacklevel, called from the function that warns, of the first frame outside raster: the
    caller's line, however deep inside raster (load_asset, Scene.add_asset, load_scene, the CLI) it warns."""
    level, frame = 1, sys._getframe(1)
    while frame is not None and frame.f_code.co_filename.startswith(_PACKAGE):
        frame, level = frame.f_back, level + 1
    return level


def warn_dropped(where, notes):
    """One AssetWarning listing `notes` (each once, in order), if there are any, at the caller's line."""
    if notes:
        warnings.warn(f"{where}: not drawn as given: {'; '.join(dict.fromkeys(notes))}", AssetWarning,
                      stacklevel=caller_stacklevel())
