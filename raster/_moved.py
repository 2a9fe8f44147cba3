"""The modules that moved into subpackages, still importable by their old names.

raster was once a flat package (raster.mesh, raster.shading, ...); its modules now live in
raster.model, raster.pipeline, raster.io and raster.cli. `import raster.mesh` (or `raster.mesh` as an
attribute) still works and gives the module at its new place, with a DeprecationWarning naming it;
raster.primitives is public API and moved without one.
"""

import importlib
import importlib.abc
import importlib.util
import sys
import warnings

MOVED = {
    **{f"raster.{name}": f"raster.pipeline.{name}" for name in (
        "binning", "clip", "framebuffer", "layout", "lighting", "limits", "parallel", "rasterize", "sampler",
        "shading", "shadows", "tiles", "vertex")},
    **{f"raster.{name}": f"raster.model.{name}" for name in (
        "asset", "camera", "light", "material", "mesh", "primitives", "scene", "texture")},
    **{f"raster.{name}": f"raster.io.{name}" for name in ("inputs", "output", "scenefile")},
    **{f"raster.{name}": f"raster.cli.{name}" for name in ("demo", "jobs", "options")},
}
# public names under their old path: no warning
PUBLIC = {"raster.primitives"}


def _stacklevel():
    """warnings.warn's stacklevel of the first frame outside this module, raster.__getattr__ and the import
    machinery (whose frames warnings itself skips, so they are not counted)."""
    level, frame = 1, sys._getframe(1)
    while frame is not None:
        name = frame.f_code.co_filename
        if "importlib" in name and "_bootstrap" in name:
            frame = frame.f_back
            continue
        if name != __file__ and frame.f_code.co_name != "__getattr__":
            return level
        frame, level = frame.f_back, level + 1
    return level


def moved(old):
    """The module `old` names (a key of MOVED), imported at its new place; warns unless it is public."""
    new = MOVED[old]
    if old not in PUBLIC:
        warnings.warn(f"{old} has moved to {new}; import it from there (the old name will be removed)",
                      DeprecationWarning, stacklevel=_stacklevel())
    return importlib.import_module(new)


class _Finder(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Finds an old name and hands over the module at its new place (the same module object)."""

    def find_spec(self, fullname, path, target=None):
        if fullname not in MOVED:
            return None
        return importlib.util.spec_from_loader(fullname, self)

    def create_module(self, spec):
        module = moved(spec.name)
        self._spec = module.__spec__
        return module

    def exec_module(self, module):
        # the import system set the old name's spec on the module: it keeps its own
        module.__spec__ = self._spec


def install():
    if not any(isinstance(finder, _Finder) for finder in sys.meta_path):
        sys.meta_path.insert(0, _Finder())
