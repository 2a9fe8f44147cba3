"""Scene files: a TOML description of a Scene, read with the standard library's tomllib.

`load_scene(path)` returns a `LoadedScene`, which unpacks as (scene, width, height) and also holds
the render settings of [render] (samples, color_space, alpha; `loaded.renderer()` makes a Renderer
with them) and, in `origins`, the index of the [[objects]] entry each of scene.objects was made from
(an asset's parts all come from one entry).
The file mirrors the library API one to one, and every key left out takes the
API's default (the defaults are not repeated here: only the keys written are
passed on):

  [render]    width, height (512 each), background        -> Scene(background=...)
              samples, color_space, alpha                 -> Renderer(...)
  [camera]    projection = "perspective" | "orthographic" | "frustum"
                                                           -> Camera.perspective / .orthographic / .frustum
              and that constructor's keyword arguments (fovy, aspect / left, right, bottom, top;
              near, far, eye, target, up); or placed by a pose, instead of eye, target and up:
              pose = 4 rows of 4 (world_from_camera, OpenGL axes)    -> Camera.from_pose (fovy, aspect,
                                                                        near, far)
              intrinsics = { fx, fy, cx, cy, width, height }         -> Camera.from_intrinsics, with pose
                                                                        (identity unless given), convention,
                                                                        near, far; width and height
                                                                        default to [render]'s
  [[lights]]  Light's keyword arguments (position, ambient, diffuse, specular, attenuation, space,
              shadows, shadow_resolution, shadow_softness)
  [[objects]] mesh = "file.obj" | { path = "file.obj", normals = "auto", crease_angle = 30 } -> load_mesh
                   | { path = "file.glb", asset = true, normals = ... }         -> load_asset: every part
                                                                                   its own object
                   | { primitive = "tetra_sphere", subdivisions = 3, ... }      -> raster.primitives
              transform = 4x4 rows, or any of scale (a number or 3), rotate = [ax, ay, az, degrees],
              translate = [x, y, z], composed as T * R * S
              [objects.material] Material's keyword arguments, or with kind = "pbr" PBRMaterial's;
              left out, the mesh file's own material (OBJ/MTL, glTF) is used, else Material().
              Keys given override the file's material (each part's, for an asset); without a
              kind, a glTF material's table is PBR when its keys all are PBRMaterial's, else
              the lecture's Material nearest it. diffuse_texture = "image.png" (a path, as each
              of PBRMaterial's maps); [objects.material.texture] filter, wrap: how they (or the
              file's textures) are sampled.

Paths are relative to the scene file. Every error in the file is reported, as a
compiler does, each on its own line "FILE: KEY.PATH: reason", in one
SceneFileError whose `errors` attribute holds the lines; an unknown key lists
the valid ones. A part in error (a light, an object's mesh, material or
transform) is left out and the rest is still checked; a mesh that failed is
reported where it is first used. A TOML syntax error ("FILE: line L, column C:
...") stops the reading, and so do MAX_ERRORS errors. Nothing is returned from
a file that failed to load.
"""

import contextlib
import inspect
import math
import numbers
import os
import re
import sys
import tomllib

import numpy as np

from ..model import primitives
from ..model.camera import Camera
from ..errors import RasterError, SceneFileError
from ..pipeline.memory import check_size
from ..settings import CHECKS
from .inputs import InputError, read_input
from ..model.light import Light
from ..pipeline.limits import MAX_SCENE_FILE_BYTES
from ..model.material import Material, PBRMaterial, phong_from_pbr
from ..model.asset import AssetPart, load_asset, load_mesh
from ..model.mesh import NORMAL_MODES, Mesh
from ..model.scene import Scene
from ..model.texture import FILTERS, WRAPS, Texture

DEFAULT_SIZE = 512
PROJECTIONS = {"perspective": Camera.perspective, "orthographic": Camera.orthographic, "frustum": Camera.frustum}
POSE_KEYS = ("pose", "fovy", "aspect", "near", "far")
INTRINSICS_KEYS = ("intrinsics", "pose", "convention", "near", "far")
# Every public function defined in raster.primitives makes a mesh; found here so a new one works at once.
PRIMITIVES = {name: f for name, f in inspect.getmembers(primitives, inspect.isfunction)
              if f.__module__ == primitives.__name__ and not name.startswith("_")}
TOP_KEYS = ("render", "camera", "lights", "objects")
RENDER_KEYS = ("width", "height", "background", "samples", "color_space", "alpha")
OBJECT_KEYS = ("mesh", "material", "transform", "scale", "rotate", "translate")
# [objects.material] kind: the class its keys are the keyword arguments of, and that class's texture keys
MATERIAL_KINDS = {"material": Material, "pbr": PBRMaterial}
MATERIAL_MAPS = {"material": ("diffuse_texture",), "pbr": PBRMaterial.MAPS}
INT64 = (-2**63, 2**63 - 1)  # TOML's integers: a file's larger ones are refused as the TOML spec asks
MAX_ERRORS = 20  # reported from one file; a file with more is likely not a scene file at all


class LoadedScene(tuple):
    """What a scene file describes: the Scene, the size to render it at, and how ([render]'s samples,
    color_space and alpha: Renderer's arguments). It unpacks as (scene, width, height).

    Attributes
    ----------
    scene : Scene
        The scene.
    width, height : int
        ``[render]``'s size (512 x 512 unless given).
    samples, color_space, alpha
        ``[render]``'s Renderer settings.
    """

    def __new__(cls, scene, width, height, samples=1, color_space="linear", alpha=False, origins=None):
        loaded = super().__new__(cls, (scene, width, height))
        loaded.samples, loaded.color_space, loaded.alpha = samples, color_space, alpha
        # for each of scene.objects, the index of the [[objects]] entry it came from
        loaded.origins = tuple(range(len(scene.objects))) if origins is None else tuple(origins)
        return loaded

    scene = property(lambda self: self[0])
    width = property(lambda self: self[1])
    height = property(lambda self: self[2])

    def renderer(self, width=None, height=None):
        """A Renderer for the scene as the file asks (its size unless given).

        Parameters
        ----------
        width, height : int, optional
            Another size to render at.

        Returns
        -------
        Renderer
            With the file's samples, color_space and alpha.
        """
        from ..renderer import Renderer  # here: loading a scene file does not load the engine

        return Renderer(width or self.width, height or self.height, samples=self.samples,
                        color_space=self.color_space, alpha=self.alpha)


# Stands in for an object's mesh that failed to load, so that the rest of the object is still checked
_NO_MESH = Mesh(np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int32))


def _parameters(function):
    return tuple(inspect.signature(function).parameters)


def _keys(value):
    return ", ".join(value)


class _Failed(Exception):
    """Leaves one part of the file once its error is recorded; the other parts are still checked."""


class _Loader:
    """Reads one scene file, checking every part of it; `load` raises SceneFileError listing every error."""

    def __init__(self, path):
        self.path = os.fspath(path)
        self.folder = os.path.dirname(self.path)
        self.meshes = {}  # one Mesh per distinct mesh spec, so objects drawing it share its packed arrays
        self.errors = []
        self.origins = []  # the [[objects]] index of each object added to the scene

    def note(self, key, reason):
        """Record an error at `key` (a key path, or None for the whole file) and go on checking."""
        self.errors.append(f"{self.path}: {key}: {reason}" if key else f"{self.path}: {reason}")
        if len(self.errors) == MAX_ERRORS:
            raise self.error(f"{self.path}: stopped after {MAX_ERRORS} errors") from None

    def fail(self, key, reason):
        """Record an error and leave the part of the file it is in."""
        self.note(key, reason)
        raise _Failed

    @contextlib.contextmanager
    def part(self):
        """A part of the file checked on its own (a table, a light, an object's mesh ...)."""
        try:
            yield
        except _Failed:
            pass

    def error(self, *more):
        lines = self.errors + list(more)
        error = SceneFileError("\n".join(lines))
        error.errors = tuple(lines)
        return error

    def read(self):
        try:
            data = read_input(self.path, "a scene file", MAX_SCENE_FILE_BYTES)
        except InputError as exc:
            self.fail(None, "no such scene file" if exc.missing else exc.reason)
        try:
            text = data.decode("utf-8")
        except UnicodeDecodeError as exc:
            line = data[:exc.start].count(b"\n") + 1
            self.fail(f"line {line}", "not UTF-8 text (TOML files must be UTF-8)")
        try:
            document = tomllib.loads(text)
        except RecursionError:
            self.fail(None, "TOML arrays or tables nested too deeply to read")
        except tomllib.TOMLDecodeError as exc:
            message = str(exc)
            # Python 3.11's TOMLDecodeError carries the position only in its message.
            at = re.search(r" \(at line (\d+), column (\d+)\)$", message)
            if at:
                self.fail(f"line {at[1]}, column {at[2]}", f"TOML syntax error: {message[:at.start()]}")
            end = message.endswith(" (at end of document)")
            line = text.count("\n") + (0 if text.endswith("\n") else 1)
            self.fail(f"line {line}" + (" (end of file)" if end else ""),
                      f"TOML syntax error: {message.removesuffix(' (at end of document)')}")
        except ValueError:  # Python refuses to convert an integer of more than 4,300 digits
            self.fail(None, f"holds an integer of more than {sys.get_int_max_str_digits():,} digits (TOML integers "
                            f"are 64-bit: {INT64[0]:,} to {INT64[1]:,})")
        too_big = [(key, value) for key, value in _integers(document) if not INT64[0] <= value <= INT64[1]]
        for key, value in too_big:
            self.note(key, f"{_digits(value)} is not a TOML integer (TOML integers are 64-bit: "
                           f"{INT64[0]:,} to {INT64[1]:,}); write a float for a larger value")
        if too_big:
            raise _Failed  # the file is not TOML: none of it is used
        return document

    def table(self, key, value, valid):
        """`value`, which must be a table, without its unknown keys (each of which is an error)."""
        if not isinstance(value, dict):
            self.fail(key, f"must be a table; got {_describe(value)}")
        for name in value:
            if name not in valid:
                self.note(f"{key}.{name}" if key else name, f"unknown key; expected one of {_keys(valid)}")
        return {name: item for name, item in value.items() if name in valid}

    def tables(self, key, value, header):
        if not isinstance(value, list) or not all(isinstance(item, dict) for item in value):
            self.fail(key, f"must be an array of tables (write each as [[{header}]]); got {_describe(value)}")
        return value

    def call(self, key, function, arguments):
        """function(**arguments); an error from the API is reported at the key that caused it."""
        try:
            return function(**arguments)
        except (RasterError, TypeError, ValueError) as exc:
            # Try each argument alone to find those at fault; a clash between several names the table.
            alone_failed = False
            for name, value in arguments.items():
                try:
                    function(**{name: value})
                except (RasterError, TypeError, ValueError) as alone:
                    self.note(f"{key}.{name}", _reason(alone, name))
                    alone_failed = True
            if not alone_failed:
                self.note(key, str(exc))
            raise _Failed from None

    def load(self):
        try:
            document = self.table(None, self.read(), TOP_KEYS)
        except _Failed:
            raise self.error() from None
        render = {}
        with self.part():
            render = self.table("render", document.get("render", {}), RENDER_KEYS)
        width, height = render.get("width", DEFAULT_SIZE), render.get("height", DEFAULT_SIZE)
        for name, size in (("width", (width, 1)), ("height", (1, height))):
            try:
                check_size(*size)
            except RasterError as exc:
                self.note(f"render.{name}", _reason(exc, name))
        options = {}
        for name in ("samples", "color_space", "alpha"):
            if name in render:
                try:
                    CHECKS[name](render[name])  # checked as Renderer checks it
                    options[name] = render[name]
                except RasterError as exc:
                    self.note(f"render.{name}", _reason(exc, name))
        scene = Scene()
        if "background" in render:
            try:
                scene.background = render["background"]
            except RasterError as exc:
                self.note("render.background", _reason(exc, "background"))
        with self.part():
            scene.camera = self.camera(document.get("camera"), width, height)
        lights = []
        with self.part():
            for i, spec in enumerate(self.tables("lights", document.get("lights", []), "lights")):
                with self.part():
                    lights.append(self.call(f"lights[{i}]", Light,
                                            self.table(f"lights[{i}]", spec, _parameters(Light))))
        scene.lights = lights
        with self.part():
            for i, spec in enumerate(self.tables("objects", document.get("objects", []), "objects")):
                with self.part():
                    added = len(scene.objects)
                    self.add_object(scene, f"objects[{i}]", spec)
                    self.origins += [i] * (len(scene.objects) - added)
        if self.errors:
            raise self.error()
        return LoadedScene(scene, width, height, **options, origins=self.origins)

    def camera(self, spec, width, height):
        if spec is None:
            return Camera.perspective()
        if isinstance(spec, dict) and ("pose" in spec or "intrinsics" in spec):
            return self.placed_camera(spec, width, height)
        arguments = self.table("camera", spec, ("projection",) + tuple(dict.fromkeys(
            _parameters(Camera.perspective) + _parameters(Camera.orthographic))))
        projection = arguments.pop("projection", "perspective")
        if not isinstance(projection, str) or projection not in PROJECTIONS:
            self.fail("camera.projection", f"must be one of {_keys(repr(p) for p in PROJECTIONS)}; "
                                           f"got {_describe(projection)}")
        factory = PROJECTIONS[projection]
        valid = _parameters(factory)
        for name in arguments:
            if name not in valid:
                self.note(f"camera.{name}", f"not used by projection = {projection!r}; "
                                            f"expected one of projection, {_keys(valid)}")
        return self.call("camera", factory, {name: value for name, value in arguments.items() if name in valid})

    def placed_camera(self, spec, width, height):
        """[camera] with pose (Camera.from_pose) or intrinsics (Camera.from_intrinsics)."""
        if "intrinsics" in spec:
            spec = self.table("camera", spec, INTRINSICS_KEYS)
            intrinsics = self.table("camera.intrinsics", spec["intrinsics"], ("fx", "fy", "cx", "cy", "width",
                                                                                "height"))
            missing = [name for name in ("fx", "fy", "cx", "cy") if name not in intrinsics]
            if missing:
                self.fail("camera.intrinsics", f"needs fx, fy, cx and cy (pixels); {', '.join(missing)} missing")
            arguments = dict(width=width, height=height) | intrinsics | {
                name: spec[name] for name in ("near", "far", "convention") if name in spec}
            if "pose" in spec:
                arguments["world_from_camera"] = spec["pose"]
            function = Camera.from_intrinsics
        else:
            spec = self.table("camera", spec, POSE_KEYS)
            arguments = {("world_from_camera" if name == "pose" else name): value for name, value in spec.items()}
            function = Camera.from_pose
        try:
            return function(**arguments)
        except RasterError as exc:
            # "Camera.from_intrinsics fx must ...": the argument, and the key it came from
            named = re.match(r"^Camera\.\w+ (\w+)", str(exc))
            name = named[1] if named else None
            where = {"world_from_camera": "camera.pose"}.get(name, f"camera.intrinsics.{name}"
                                                              if name in ("fx", "fy", "cx", "cy", "width", "height")
                                                              else f"camera.{name}")
            self.fail(where if name else "camera", _reason(exc, name) if name else str(exc))

    def mesh(self, key, spec):
        if isinstance(spec, str):
            spec = {"path": spec}
        if not isinstance(spec, dict):
            self.fail(key, f"must be a file path or a table {{ path = ... }} or {{ primitive = ... }}; "
                           f"got {_describe(spec)}")
        if ("path" in spec) == ("primitive" in spec):
            self.fail(key, "needs exactly one of path (a mesh file) or primitive "
                           f"({_keys(PRIMITIVES)})")
        cache_key = repr(sorted(spec.items()))
        if cache_key in self.meshes:
            if self.meshes[cache_key] is None:
                raise _Failed  # reported where it was first used
            return self.meshes[cache_key]
        self.meshes[cache_key] = None
        if "path" in spec:
            spec = self.table(key, spec, _parameters(load_mesh) + ("asset",))
            if not isinstance(spec["path"], str):
                self.fail(f"{key}.path", f"must be a string; got {_describe(spec['path'])}")
            if spec.get("normals", "auto") not in NORMAL_MODES:
                self.fail(f"{key}.normals", f"must be one of {_keys(repr(m) for m in NORMAL_MODES)}; "
                                            f"got {_describe(spec['normals'])}")
            asset = spec.get("asset", False)
            if not isinstance(asset, bool):
                self.fail(f"{key}.asset", f"must be true (each part of the file its own object) or false; "
                                          f"got {_describe(asset)}")
            options = {name: value for name, value in spec.items() if name in ("normals", "crease_angle")}
            path = os.path.join(self.folder, spec["path"])
            try:
                mesh = load_asset(path, **options) if asset else load_mesh(path, **options)
            except RasterError as exc:
                self.fail(key, re.sub(r"^load_(mesh|asset): ", "", str(exc)))
        else:
            name = spec["primitive"]
            if not isinstance(name, str) or name not in PRIMITIVES:
                self.fail(f"{key}.primitive", f"unknown primitive {_describe(name)}; expected one of "
                                              f"{_keys(PRIMITIVES)}")
            function = PRIMITIVES[name]
            spec = self.table(key, spec, ("primitive",) + _parameters(function))
            mesh = self.call(key, function, {k: v for k, v in spec.items() if k != "primitive"})
            mesh.name = mesh.name or name
        self.meshes[cache_key] = mesh
        return mesh

    def add_object(self, scene, key, spec):
        """Check an object's mesh, material and transform, each on its own, and add it to `scene`."""
        spec = self.table(key, spec, OBJECT_KEYS)
        mesh = None
        with self.part():
            if "mesh" not in spec:
                self.fail(key, "needs a mesh (a file path, or a table with path or primitive)")
            mesh = self.mesh(f"{key}.mesh", spec["mesh"])
        parts = [] if mesh is None else mesh if isinstance(mesh, list) else [raster_part(mesh)]
        # a mesh in error (None) still has its material table checked
        targets = parts or [None]
        materials = [None] * len(targets)
        with self.part():
            materials = [self.material(key, spec, part and part.mesh, part and part.material) for part in targets]
        transform, transform_key = self.transform(key, spec)
        try:
            if isinstance(mesh, list):
                scene.add_asset([part._replace(material=m or part.material) for part, m in zip(parts, materials)],
                                transform)
            else:
                # A mesh in error is stood in for by an empty one, so that the transform is still checked.
                scene.add(mesh if mesh is not None else _NO_MESH, materials[0] if mesh is not None else None,
                          transform)
        except RasterError as exc:
            self.fail(transform_key, _reason(exc, "transform"))

    def material(self, key, spec, mesh, base):
        """The material of [objects.material] over the file's `base` (None when the table is left out);
        mesh None: the object's mesh is in error (its uv cannot be checked)."""
        if "material" not in spec:
            return None
        table = spec["material"]
        if not isinstance(table, dict):
            self.fail(f"{key}.material", f"must be a table; got {_describe(table)}")
        kind = table.get("kind", _default_kind(table, base))
        if not isinstance(kind, str) or kind not in MATERIAL_KINDS:
            self.fail(f"{key}.material.kind", f"must be one of {_keys(repr(k) for k in MATERIAL_KINDS)}; "
                                              f"got {_describe(kind)}")
        cls = MATERIAL_KINDS[kind]
        given = dict(self.table(f"{key}.material", table, _parameters(cls) + ("texture", "kind")))
        given.pop("kind", None)
        sampling = self.table(f"{key}.material.texture", given.pop("texture", {}), ("filter", "wrap"))
        for name, valid in (("filter", FILTERS), ("wrap", WRAPS)):
            if name in sampling and sampling[name] not in valid:
                self.fail(f"{key}.material.texture.{name}", f"must be one of {_keys(repr(v) for v in valid)}; "
                                                           f"got {_describe(sampling[name])}")
        slots = MATERIAL_MAPS[kind]
        for slot in slots:
            if slot in given:
                path = given[slot]
                if not isinstance(path, str):
                    self.fail(f"{key}.material.{slot}", f"must be an image file path; got {_describe(path)}")
                try:
                    given[slot] = Texture(os.path.join(self.folder, path), **sampling)
                except RasterError as exc:
                    self.fail(f"{key}.material.{slot}", str(exc).removeprefix("Texture: "))
        # A mesh file's material is the starting point; the keys written override it.
        inherited = _inherited(kind, base)
        self.call(f"{key}.material", cls, given)
        material = cls(**(inherited | given))
        if sampling:  # the file's maps are sampled as [texture] says too
            kept = [slot for slot in slots if slot not in given and getattr(material, slot) is not None]
            if not kept and not any(slot in given for slot in slots):
                self.fail(f"{key}.material.texture", f"no texture to sample: give {slots[0]} (or a mesh file "
                                                     f"with one)")
            for slot in kept:
                setattr(material, slot, Texture(getattr(material, slot), **sampling))
        mapped = [slot for slot in slots if getattr(material, slot) is not None]
        if mapped and mesh is not None and mesh.uv is None:
            self.fail(f"{key}.material.{mapped[0]}", f"the mesh {mesh.name or ''} has no uv (texture "
                                                     f"coordinates) to sample a texture by".replace("  ", " "))
        return material

    def transform(self, key, spec):
        """The object's world_from_object matrix and the key to blame if Scene.add rejects it."""
        parts = [name for name in ("scale", "rotate", "translate") if name in spec]
        if "transform" in spec:
            if parts:
                self.fail(key, f"give either transform or {', '.join(parts)}, not both")
            matrix = spec["transform"]
            if (not isinstance(matrix, list) or len(matrix) != 4
                    or not all(isinstance(row, list) and len(row) == 4 and all(map(_is_number, row))
                               for row in matrix)):
                self.fail(f"{key}.transform", f"must be 4 rows of 4 numbers; got {_describe(matrix)}")
            return matrix, f"{key}.transform"
        if not parts:
            return None, key
        values = {}
        for name, default, count, expected in (("scale", 1.0, 3, "a number or 3 numbers [sx, sy, sz]"),
                                               ("rotate", [0.0, 0.0, 1.0, 0.0], 4,
                                                "4 numbers [axis x, axis y, axis z, degrees]"),
                                               ("translate", [0.0, 0.0, 0.0], 3, "3 numbers [x, y, z]")):
            value = spec.get(name, default)
            if name == "scale" and _is_number(value):
                value = [value] * 3
            with self.part():
                values[name] = self.numbers(f"{key}.{name}", value, count, expected)
        if len(values) < 3:
            raise _Failed
        scale, rotate, translate = values["scale"], values["rotate"], values["translate"]
        if not np.linalg.norm(rotate[:3]) > 0:
            self.fail(f"{key}.rotate", f"the axis must be non-zero; got {rotate[:3].tolist()}")
        matrix = np.eye(4)
        matrix[:3, :3] = _rotation(rotate[:3], rotate[3]) * scale  # R * S: column j of R scaled by s_j
        matrix[:3, 3] = translate
        return matrix, f"{key}.{parts[0]}" if len(parts) == 1 else key

    def numbers(self, key, value, count, expected):
        if not (isinstance(value, list) and len(value) == count and all(map(_is_number, value))):
            self.fail(key, f"must be {expected}; got {_describe(value)}")
        array = np.array(value, dtype=np.float64)
        if not np.all(np.isfinite(array)):
            self.fail(key, f"must be finite; got {value}")
        return array


def _default_kind(table, base):
    """[objects.material]'s kind when it says none: the file's material's kind ("pbr" for a glTF one) when
    every key written is one of that kind's, else "material" (over a glTF material: its nearest Material)."""
    if isinstance(base, PBRMaterial) and set(table) - {"texture"} <= set(_parameters(PBRMaterial)):
        return "pbr"
    return "material"


def _inherited(kind, base):
    """The keyword arguments of a `kind` material that start from the mesh file's material `base`."""
    if base is None:
        return {}
    if kind == "pbr":
        if isinstance(base, PBRMaterial):
            return {name: getattr(base, name) for name in _parameters(PBRMaterial)}
        # an OBJ's Material under PBR keys: its diffuse colour and texture are the base colour
        return dict(base_color=base.diffuse, base_color_texture=base.diffuse_texture)
    if isinstance(base, PBRMaterial):
        base = phong_from_pbr(base)
    return dict(ambient=base.ambient, diffuse=base.diffuse, specular=base.specular, shininess=base.shininess,
                diffuse_texture=base.diffuse_texture)


def raster_part(mesh):
    """A Mesh as the one part of itself, in its file's material (None when it has none)."""
    return AssetPart(mesh, mesh.material, np.eye(4), mesh.name or "")


def _integers(document):
    """(key path, value) of every integer in a parsed TOML document, walked without recursion (an array
    nested as deeply as tomllib allows would exhaust Python's stack)."""
    pending = [(None, document)]
    while pending:
        key, value = pending.pop()
        if isinstance(value, dict):
            pending += [(f"{key}.{name}" if key else name, item) for name, item in reversed(value.items())]
        elif isinstance(value, list):
            pending += [(f"{key}[{i}]", item) for i, item in reversed(list(enumerate(value)))]
        elif isinstance(value, int) and not isinstance(value, bool):
            yield key, value


def _digits(value):
    """A large integer for a message: its sign and number of digits (log10, as str() of a huge one is slow)."""
    return f"{'-' if value < 0 else ''}an integer of {math.floor(math.log10(abs(value))) + 1} digits"


def _is_number(value):
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def _describe(value):
    """A TOML value and its type, for 'got ...' in messages."""
    if isinstance(value, dict):
        return "a table"
    kind = {bool: "boolean", int: "integer", float: "float", str: "string", list: "array"}.get(
        type(value), type(value).__name__)
    return f"{value!r} ({kind})"


def _reason(error, key):
    """An API error's message without the API's own name for the argument ('Material.shininess must ...')."""
    message = str(error)
    match = re.match(rf"^(?:[\w.]+[ .])?{re.escape(key)}(?:\[\d+\])? (?=must |is |has )", message)
    return message[match.end():] if match else message


def _rotation(axis, degrees):
    """The 3x3 rotation by `degrees` counter-clockwise about `axis` (right-handed, like glRotate)."""
    x, y, z = axis / np.linalg.norm(axis)
    c, s = math.cos(math.radians(degrees)), math.sin(math.radians(degrees))
    return np.array([
        [x * x * (1 - c) + c, x * y * (1 - c) - z * s, x * z * (1 - c) + y * s],
        [y * x * (1 - c) + z * s, y * y * (1 - c) + c, y * z * (1 - c) - x * s],
        [z * x * (1 - c) - y * s, z * y * (1 - c) + x * s, z * z * (1 - c) + c],
    ])


def load_scene(path):
    """Read the scene file at `path` (TOML; the module docstring lists its tables and keys).

    The file mirrors the library API: each table holds the keyword arguments of one constructor, and
    every key left out takes that constructor's default. Paths in it are relative to the file.

    Parameters
    ----------
    path : str or os.PathLike
        The scene file, at most 4 MiB.

    Returns
    -------
    LoadedScene
        Unpacks as ``(scene, width, height)``; ``.renderer()`` makes the Renderer its ``[render]``
        table asks for.

    Raises
    ------
    SceneFileError
        Every error in the file, one line each ("FILE: KEY: reason", up to 20; also in the error's
        ``errors``): an unknown key (the valid ones listed), a wrong type, a value a constructor
        refuses, a mesh file that cannot be read, a TOML syntax error (its line and column).

    Examples
    --------
    >>> import os, tempfile, raster
    >>> path = os.path.join(tempfile.mkdtemp(), "sphere.toml")
    >>> with open(path, "w") as file:
    ...     _ = file.write('''
    ... [render]
    ... width = 64
    ... height = 48
    ... samples = 4
    ... [[lights]]
    ... position = [1.0, 1.0, 1.0, 0.0]
    ... [[objects]]
    ... mesh = { primitive = "tetra_sphere", subdivisions = 3 }
    ... [objects.material]
    ... shading = "gouraud"
    ... ''')
    >>> loaded = raster.load_scene(path)
    >>> scene, width, height = loaded
    >>> width, height, scene.objects[0].material.shading, loaded.renderer().samples
    (64, 48, 'gouraud', 4)
    >>> with open(path, "a") as file:
    ...     _ = file.write("shininess = 0\\n")
    >>> raster.load_scene(path)
    Traceback (most recent call last):
    ...
    raster.errors.SceneFileError: ...sphere.toml: objects[0].material.shininess: must be > 0 and at most 1e+06; got 0
    """
    return _Loader(path).load()
