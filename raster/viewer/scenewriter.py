"""Save scene: the view a tab shows, as a scene file that `raster render` draws to the same pixels.

`scene_toml(state)` returns the TOML text (raster/scenefile.py reads it): the
full-size [render] width, height and background; the camera as it is now
(projection, its parameters, eye, target, up; no aspect, since the viewer's
follows the frame); the lights that are on; every object with its mesh
(primitive and arguments, or the mesh file's absolute path and normals), its
world_from_object as 4 rows and every key of its material. Floats are written
with repr, which reads back as the same float, so the file reproduces the
view exactly. A tab showing a mesh built in Python cannot be saved (a scene
file names meshes by file or primitive): MessageError says so.
"""

import math

from .protocol import MessageError
from .state import MATERIAL_FIELDS, light_fields


def _value(value):
    """A TOML value for a bool, int, float, str, sequence or dict."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f"a scene file cannot hold {value!r}")
        return repr(float(value))  # repr of a numpy float64 is not TOML
    if isinstance(value, str):
        return '"' + "".join(_character(c) for c in value) + '"'
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{_key(k)} = {_value(v)}" for k, v in value.items()) + " }"
    if hasattr(value, "tolist"):
        return _value(value.tolist())
    return "[" + ", ".join(_value(v) for v in value) + "]"


def _character(c):
    if c in '"\\':
        return "\\" + c
    if ord(c) < 0x20 or ord(c) == 0x7F:
        return f"\\u{ord(c):04x}"
    return c


def _key(name):
    return name if name.replace("_", "").replace("-", "").isalnum() and name.isascii() else _value(name)


def _table(lines, header, items):
    lines.append(header)
    lines.extend(f"{_key(k)} = {_value(v)}" for k, v in items.items())
    lines.append("")


def scene_toml(state):
    """The scene file of `state` (a ViewState) at its full size; see the module docstring."""
    unsaved = [i for i, o in enumerate(state.objects) if o.source.scene_file_value() is None]
    if unsaved:
        raise MessageError(f"save_scene: object {unsaved[0]} has a mesh built in Python; a scene file can only "
                           "name mesh files and primitives")
    spec = state.frame_spec()
    camera = spec.camera
    lines = [f"# {state.template.name}, saved by raster view. `raster render` on this file draws the view as it was.",
             ""]
    render = dict(width=spec.width, height=spec.height, background=[float(c) for c in spec.background])
    if spec.samples != 1:
        render["samples"] = spec.samples
    _table(lines, "[render]", render)
    _table(lines, "[camera]", dict(projection=camera.projection, **camera.params, eye=camera.eye,
                                   target=camera.target, up=camera.up))
    switched_off = sum(not s.enabled for s in state.lights)
    if switched_off:
        lines += [f"# {switched_off} light(s) switched off in the viewer are left out", ""]
    for light in spec.lights:
        _table(lines, "[[lights]]", light_fields(light))
    for o in state.objects:
        _table(lines, "[[objects]]", dict(mesh=o.source.scene_file_value(), transform=o.transform))
        material = {name: getattr(o.material, name) for name in MATERIAL_FIELDS}
        _table(lines, "[objects.material]", material)
    return "\n".join(lines)
