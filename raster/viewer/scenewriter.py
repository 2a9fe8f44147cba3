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

An object drawn by a PBRMaterial (a glTF part's, or a kind = "pbr" table's) gets a kind = "pbr" table:
the input's, the PBR fields changed in the viewer (the same for every part of an asset) and its
double-sided, over the file's own material; an asset whose parts are drawn some by their glTF material
and some by a Material is refused.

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
from ..model.material import PBRMaterial
from .state import MATERIAL_FIELDS, PBR_FIELDS, light_fields, material_fields

INHERITED = ("ambient", "diffuse", "specular", "shininess")  # taken from the mesh file unless the table gives them
MAP_KEYS = ("diffuse_texture", *PBRMaterial.MAPS)  # a material table's texture paths
TEXTURE_KEYS = (*MAP_KEYS, "texture")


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
    common, untouched = _comparisons(group, objects, numbers)
    table = {k: v for k, v in (group.material or {}).items() if k not in TEXTURE_KEYS}
    if table.get("kind") == "pbr":  # the input's PBR table, its parts drawn by Materials now: every key given
        return {name: common(name) for name in MATERIAL_FIELDS}
    # Colours and shininess come from the file unless the table gives them; the rest from the table or
    # Material's defaults, so a table written at all gives them all.
    changed = {name: common(name) for name in MATERIAL_FIELDS if not untouched(name)}
    if group.material is None and not changed:
        return None
    for name in MATERIAL_FIELDS:
        if name not in INHERITED and name not in changed:
            changed[name] = common(name)
    return table | changed


def _pbr_table(group, objects, numbers):
    """The kind = "pbr" table of an entry whose objects are drawn by PBRMaterials: the input's table and each
    PBR field whose value now is not what the scene file would give without it (the table's value, else
    the mesh file's own material's, else PBRMaterial's default), the same for every part; None when none
    is needed."""
    common, _ = _comparisons(group, objects, numbers)
    written = {k: v for k, v in (group.material or {}).items() if k not in TEXTURE_KEYS}

    def loaded(o, name):
        if name in written:
            return np.asarray(written[name])[:3] if name == "base_color" else written[name]
        own = o.mesh.material if isinstance(o.mesh.material, PBRMaterial) else PBRMaterial()
        return material_fields(own)[name]

    changed = {name: common(name) for name in PBR_FIELDS
               if not all(_same(np.asarray(material_fields(o.material)[name]), np.asarray(loaded(o, name)))
                          for o in objects)}
    if group.material is None and not changed:
        return None
    if "base_color" in changed:  # its alpha too (the viewer edits the colour alone)
        changed["base_color"] = common("base_color", lambda material: material.base_color)
    return written | {"kind": "pbr"} | changed


def _comparisons(group, objects, numbers):
    """(common(name), untouched(name)) over an entry's objects' material fields (state.material_fields)."""

    def common(name, field=None):
        values = [field(o.material) if field else material_fields(o.material)[name] for o in objects]
        if not all(_same(v, values[0]) for v in values):
            raise MessageError(f"save_scene: objects {numbers} are the parts of one asset "
                               f"({objects[0].source.name}), which a scene file gives one material table; their "
                               f"{name}s differ now: make them equal to save the scene")
        return values[0]

    def untouched(name):
        return all(o.material is o.initial or (name in material_fields(o.initial) and _same(
            material_fields(o.material)[name], material_fields(o.initial)[name])) for o in objects)

    return common, untouched


def _material(group, objects):
    textures = {k: v for k, v in (group.material or {}).items() if k in TEXTURE_KEYS}
    numbers = ", ".join(map(str, group.objects))
    pbr = [isinstance(o.material, PBRMaterial) for o in objects]
    if any(pbr) and not all(pbr):
        raise MessageError(f"save_scene: objects {numbers} are the parts of one asset ({objects[0].source.name}), "
                           f"which a scene file gives one material table; some are drawn by their file's glTF "
                           f"material and some by a Material now: give them all a shading other than 'pbr', or "
                           f"all 'pbr', to save the scene")
    lecture_over_pbr = not any(pbr) and (group.material or {}).get("kind") == "pbr"
    if lecture_over_pbr:  # the input's PBR maps: a Material's texture is its base colour map
        textures = {key: value for key, value in (("diffuse_texture", textures.get("base_color_texture")),
                                                  ("texture", textures.get("texture"))) if value is not None}
    if all(pbr):
        table = _pbr_table(group, objects, numbers)
    elif len(objects) == 1:
        table = {name: getattr(objects[0].material, name) for name in MATERIAL_FIELDS}
    else:
        table = _one_table(group, objects, numbers)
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
