"""Save scene: the view a tab shows, as a scene file that `raster render` draws to the same pixels.

`scene_toml(state)` returns the TOML text (raster/io/scenefile.py reads it):
the full-size [render] width, height and background, and the input's samples,
color_space and alpha when they are not the defaults; the camera as it is now
(projection, its parameters at the full size, eye, target, up, and a
perspective camera's aspect when the input fixed one); the lights that are on;
one [[objects]] entry per entry of the input (inputs.ObjectGroup):

  primitive      { primitive = NAME, every argument }, its world_from_object as 4 rows, every key of
                 its material
  mesh file      { path = ABSOLUTE PATH, normals, crease_angle } (raster.load_mesh's options, as the view
                 used them), world_from_object, every key of its material; a texture the input's table
                 named (diffuse_texture, by absolute path, and [objects.material.texture]) is kept
  asset          { path, asset = true, normals, crease_angle }: every part of the file, placed by the
                 input's own transform keys; one part: every key of its material, as above; several:
                 one table for all of them (a scene file has no other), holding the input's table, the
                 keys changed in the viewer and the shading, model and double-sided of the parts, so
                 that each part's own colours and texture still come from the file

Floats are written with repr, which reads back as the same float, and strings
(paths, names) as TOML basic strings with every quote, backslash and control
character escaped, so nothing in a name can end a string or a line. The
input's name goes into the first comment escaped the same way. What a scene
file cannot hold is refused with a MessageError saying why: a mesh built in
Python, or the parts of one asset given different colours in the viewer.
"""

import math

import numpy as np

from .protocol import MessageError
from .state import MATERIAL_FIELDS, light_fields

INHERITED = ("ambient", "diffuse", "specular", "shininess")  # taken from the mesh file unless the table gives them
TEXTURE_KEYS = ("diffuse_texture", "texture")


def _value(value):
    """A TOML value for a bool, int, float, str, sequence or dict."""
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        if not math.isfinite(value):
            raise ValueError(f"a scene file cannot hold {value!r}")
        return repr(float(value))  # repr of a numpy float64 is not TOML
    if isinstance(value, str):
        return '"' + escaped(value) + '"'
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{_key(k)} = {_value(v)}" for k, v in value.items()) + " }"
    if hasattr(value, "tolist"):
        return _value(value.tolist())
    return "[" + ", ".join(_value(v) for v in value) + "]"


def escaped(text):
    """`text` with what a TOML basic string (or a comment) cannot hold escaped: quotes, backslashes, control
    characters and other unprintable ones (line and paragraph separators)."""
    return "".join(_character(c) for c in text)


def _character(c):
    if c in '"\\':
        return "\\" + c
    if not c.isprintable():
        return f"\\u{ord(c):04x}" if ord(c) <= 0xFFFF else f"\\U{ord(c):08x}"
    return c


def _key(name):
    return name if name.replace("_", "").replace("-", "").isalnum() and name.isascii() else _value(name)


def _table(lines, header, items):
    lines.append(header)
    lines.extend(f"{_key(k)} = {_value(v)}" for k, v in items.items())
    lines.append("")


def _same(a, b):
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return np.array_equal(a, b)
    return a == b


def _one_table(group, objects, numbers):
    """The material table of an asset entry drawing several objects (see the module docstring); None when
    none is needed (the parts keep their file's materials)."""

    def common(name):
        values = [getattr(o.material, name) for o in objects]
        if not all(_same(v, values[0]) for v in values):
            raise MessageError(f"save_scene: objects {numbers} are the parts of one asset "
                               f"({objects[0].source.name}), which a scene file gives one material table; their "
                               f"{name}s differ now: make them equal to save the scene")
        return values[0]

    def untouched(name):
        return all(_same(getattr(o.material, name), getattr(o.initial, name)) for o in objects)

    table = {k: v for k, v in (group.material or {}).items() if k not in TEXTURE_KEYS}
    # Colours and shininess come from the file unless the table gives them; the rest from the table or
    # Material's defaults, so a table written at all gives them all.
    changed = {name: common(name) for name in MATERIAL_FIELDS if not untouched(name)}
    if group.material is None and not changed:
        return None
    for name in MATERIAL_FIELDS:
        if name not in INHERITED and name not in changed:
            changed[name] = common(name)
    return table | changed


def _material(group, objects):
    textures = {k: v for k, v in (group.material or {}).items() if k in TEXTURE_KEYS}
    if len(objects) == 1:
        table = {name: getattr(objects[0].material, name) for name in MATERIAL_FIELDS}
    else:
        table = _one_table(group, objects, ", ".join(map(str, group.objects)))
        if table is None:
            return None, {}
    sampling = textures.pop("texture", {})
    return table | textures, sampling


def scene_toml(state):
    """The scene file of `state` (a ViewState) at its full size; see the module docstring."""
    groups = state.template.groups
    for group in groups:
        if group.unsavable:
            raise MessageError(f"save_scene: object {group.objects[0]} cannot be named in a scene file: "
                               f"{group.unsavable}; a scene file names mesh files and primitives")
    spec = state.frame_spec()
    camera = spec.camera
    lines = [f"# {escaped(state.template.name)}, saved by raster view. `raster render` on this file draws the view "
             "as it was.", ""]
    render = dict(width=spec.width, height=spec.height, background=[float(c) for c in spec.background])
    if spec.samples != 1:
        render["samples"] = spec.samples
    if spec.color_space != "linear":
        render["color_space"] = spec.color_space
    if spec.alpha:
        render["alpha"] = True
    _table(lines, "[render]", render)
    placement = dict(eye=camera.eye, target=camera.target, up=camera.up)
    if camera.aspect is not None:
        placement["aspect"] = camera.aspect
    _table(lines, "[camera]", dict(projection=camera.projection, **camera.params, **placement))
    switched_off = sum(not s.enabled for s in state.lights)
    if switched_off:
        lines += [f"# {switched_off} light(s) switched off in the viewer are left out", ""]
    for light in spec.lights:
        _table(lines, "[[lights]]", light_fields(light))
    for group in groups:
        objects = [state.objects[k] for k in group.objects]
        source = objects[0].source
        entry = dict(mesh=source.scene_file_value())
        if source.kind == "asset":
            entry |= group.transform  # the input's own keys: the parts are placed by them, as when it was read
        else:
            entry["transform"] = objects[0].transform
        material, sampling = _material(group, objects)
        _table(lines, "[[objects]]", entry)
        if material is not None:
            _table(lines, "[objects.material]", material)
        if sampling:
            _table(lines, "[objects.material.texture]", sampling)
    return "\n".join(lines)
