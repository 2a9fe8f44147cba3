"""Dataset specs: the TOML file `raster dataset` renders, read and checked into a `Spec`.

  [dataset]    inputs (globs of mesh or scene files, relative to the spec; required), width, height (256),
               aov (any of the AOVs with files, raster/aovs.py: "depth", "normals" or "normal",
               "object_id" or "id", "mask"; colour always), seed (0), background (the input's),
               normals ("auto"), crease_angle (30): how mesh files are read (raster.load_asset), up ("y"; "z"
               for STL and CAD files: the inputs' up axis, which orbit and random views turn about),
               color_space ("auto": each input as `raster render` writes it, a scene file's own and a mesh
               file with glTF materials sRGB, any other linear; or "linear", "srgb"),
               formats (any of formats.FORMATS: "nerfstudio", "colmap", "nerf_synthetic"; written from the
               index at the end of a run, the AOVs they read added), units_mm (1000: millimetres per world
               unit)
  [views]      kind = "orbit": count views per elevation, azimuths 360 k / count, elevation = a number or a
                               list of them (degrees; default [20.0])
                      "random": count directions uniform on the sphere, or on the band between
                                elevation = [min, max]
                      "poses":  poses = a list of 4x4 world_from_camera, or a .npy / .json file of them;
                                convention = "opengl" (default) or "opencv" says their axes
               distance = "fit" (default: each input's bounding sphere fills the view, Camera.framing) or a
               number (world units from the sphere's centre); fovy (30.0 degrees)
  [lighting]   optional; without it a mesh file gets `raster render`'s key and fill lights and a scene file
               its own. With it every input is lit by a key and a fill light placed relative to the camera:
               key_azimuth (-30), key_elevation (40) in degrees, key_intensity (0.85), fill_intensity (0.35),
               ambient (0.15); each a number or [low, high], drawn uniformly for each image from the seed
  [materials]  optional; diffuse = [low, high] (each channel of each part's diffuse and ambient colour),
               specular = [low, high] (grey), shininess = [low, high], each drawn from the seed for each part,
               per = "image" (default) or "input" (every view of an input in the same colours)

`read_spec(path)` returns the Spec or raises one SpecError (a SceneFileError) listing every error in the
file, each line "FILE: KEY: reason", as scene files do: unknown keys (the valid ones listed), wrong types,
out-of-range values, a glob that matches no file.
"""

import io
import json
import math
import os
import re
from dataclasses import dataclass

import numpy as np

from ..model.camera import Camera
from ..model.framing import UP_AXES
from ..errors import RasterError, SceneFileError
from ..pipeline.memory import check_size
from ..model.mesh import NORMAL_MODES
from ..aovs import AOVS, FILE_AOVS, canonical, spellings
from ..io.inputs import InputError, file_limit, read_input
from ..io.scenefile import _describe, _digits, _Failed, _is_number, _Loader
from . import paths
from .formats import FORMATS
from .index import FAILURES, INDEX, INDEX_LINES
from .lock import LOCK_FILE

TOP_KEYS = ("dataset", "views", "lighting", "materials")
DATASET_KEYS = ("inputs", "width", "height", "aov", "seed", "background", "normals", "crease_angle", "up",
                "color_space", "formats", "units_mm")
# [dataset] color_space: "auto" writes each input as `raster render` does (a scene file's own color_space; a
# mesh file with glTF materials sRGB, any other linear)
COLOR_SPACES = ("auto", "linear", "srgb")
VIEW_KINDS = ("orbit", "random", "poses")
VIEW_KEYS = {"orbit": ("kind", "count", "elevation", "distance", "fovy"),
             "random": ("kind", "count", "elevation", "distance", "fovy"),
             "poses": ("kind", "poses", "convention", "fovy")}
CONVENTIONS = ("opengl", "opencv")
# [lighting] keys and their values when not given (close to the CLI's key and fill lights)
LIGHTING_DEFAULTS = {"key_azimuth": -30.0, "key_elevation": 40.0, "key_intensity": 0.85, "fill_intensity": 0.35,
                     "ambient": 0.15}
MATERIAL_KEYS = ("diffuse", "specular", "shininess", "per")
MATERIAL_PER = ("image", "input")
MESH_SUFFIXES_HINT = "mesh files (.obj, .glb, .ply, ...) or scene files (.toml)"
DEFAULT_SIZE = 256
DEFAULT_FOVY = 30.0
DEFAULT_ELEVATION = (20.0,)
# Views of an input are numbered 0 to count - 1 in the index's int32 view column
MAX_VIEWS = 2**31 - 1
# The files OUT keeps at its top: no input's folder may take their names
RESERVED_NAMES = (INDEX, INDEX_LINES, FAILURES, LOCK_FILE)


class SpecError(SceneFileError):
    """A dataset spec is missing, malformed or holds an invalid value; `errors` holds one line per error.

    A SceneFileError (and so a RasterError and a ValueError).
    """


@dataclass(frozen=True)
class SourceFile:
    """One input of the dataset."""
    path: str  # absolute
    key: str  # the path relative to the spec's folder, with /: what the index and the seed know it by
    name: str  # its folder in OUT

    @property
    def kind(self):
        return "scene" if self.path.lower().endswith(".toml") else "mesh"


@dataclass(frozen=True)
class Views:
    kind: str
    count: int  # views in all
    elevations: tuple  # orbit: the elevations; random: (min, max); poses: ()
    distance: object  # "fit" or a number
    fovy: float
    poses: tuple  # kind "poses": world_from_camera as 4 rows of 4, OpenGL axes


@dataclass(frozen=True)
class Recipe:
    """Everything but the inputs that decides the pixels of an image: what a worker needs to render one."""
    width: int
    height: int
    aovs: tuple
    seed: int
    background: tuple  # or None: the input's own
    normals: str
    crease_angle: float
    views: Views
    lighting: tuple  # ((name, value or (low, high)), ...) in LIGHTING_DEFAULTS order, or None
    materials: tuple  # ((name, (low, high)), ...) of those given, or None
    material_per: str
    up: str = "y"  # the inputs' up axis (framing.UP_AXES): orbit and random views turn about it
    color_space: str = "auto"  # the images' (COLOR_SPACES)


@dataclass(frozen=True)
class Spec:
    """A dataset spec, read and checked (`read_spec`).

    Attributes
    ----------
    path : str
        The spec file.
    inputs : tuple of SourceFile
        Each input (its absolute ``path``, its ``key`` relative to the spec's folder, its ``name``:
        its folder in OUT), in the order the globs list them, each once.
    recipe : Recipe
        Everything but the inputs that decides an image's pixels: size, AOVs, seed, background, how
        mesh files are read, the views, the lighting and the materials.
    formats : tuple of str
        The dataset formats written from the index at the end of a run (raster/dataset/formats.py).
    units_mm : float
        Millimetres per world unit, for those formats' depth images and points.

    Examples
    --------
    >>> import os, tempfile, trimesh, raster.dataset
    >>> folder = tempfile.mkdtemp()
    >>> for name in ("b.obj", "a.obj"):
    ...     _ = trimesh.creation.box().export(os.path.join(folder, name))
    >>> with open(os.path.join(folder, "spec.toml"), "w") as file:
    ...     _ = file.write('[dataset]\\ninputs = ["*.obj"]\\naov = ["id"]\\n[views]\\ncount = 6\\n')
    >>> spec = raster.dataset.read_spec(os.path.join(folder, "spec.toml"))
    >>> [source.key for source in spec.inputs], spec.recipe.width, spec.recipe.aovs, spec.recipe.views.count
    (['a.obj', 'b.obj'], 256, ('object_id',), 6)
    """
    path: str
    inputs: tuple  # SourceFile, in the order the globs list them, each once
    recipe: Recipe
    formats: tuple = ()  # names of formats.FORMATS written once the index is
    units_mm: float = 1000.0  # millimetres per world unit, for the formats' depth and points


def _range(loader, key, value, low=None, high=None, allow_number=True):
    """A number or [low, high] within [low, high] bounds, as a float or a (low, high) tuple."""
    bounds = []
    if low is not None:
        bounds.append(f">= {low:g}")
    if high is not None:
        bounds.append(f"<= {high:g}")
    within = f" ({' and '.join(bounds)})" if bounds else ""
    expected = ("a number or [low, high]" if allow_number else "[low, high]") + within
    if allow_number and _is_number(value):
        values = [float(value)]
    elif isinstance(value, list) and len(value) == 2 and all(map(_is_number, value)):
        values = [float(v) for v in value]
    else:
        loader.fail(key, f"must be {expected}; got {_describe(value)}")
    if not all(math.isfinite(v) and (low is None or v >= low) and (high is None or v <= high) for v in values):
        loader.fail(key, f"must be {expected}; got {value!r}")
    if len(values) == 2 and values[0] > values[1]:
        loader.fail(key, f"low must be <= high; got {value!r}")
    return values[0] if len(values) == 1 else tuple(values)


def _pose_file(loader, key, path):
    """The poses in a .npy or .json file, as nested lists; a SpecError at `key` naming the file otherwise."""
    try:
        data = read_input(path, "a poses file", file_limit())
    except InputError as exc:
        loader.fail(key, f"no such file: {path}" if exc.missing else f"{path} {exc.reason}")
    if path.lower().endswith(".npy"):
        stream = io.BytesIO(data)
        try:  # the header first: a shape or dtype that is not poses is refused before numpy allocates for it
            version = np.lib.format.read_magic(stream)
            header = np.lib.format.read_array_header_1_0 if version == (1, 0) else np.lib.format.read_array_header_2_0
            shape, _, dtype = header(stream)
        except Exception as exc:  # numpy parses the header with ast.literal_eval: any error of a bad one
            loader.fail(key, f"{path} is not a .npy file numpy can read: {_first_line(exc)}")
        if dtype.kind not in "iuf" or len(shape) != 3 or shape[1:] != (4, 4) or not shape[0]:
            loader.fail(key, f"{path} must hold an (N, 4, 4) array of numbers (world_from_camera); got shape "
                             f"{shape}, dtype {dtype}")
        if shape[0] * 16 * dtype.itemsize != len(data) - stream.tell():
            loader.fail(key, f"{path} holds {len(data) - stream.tell():,} bytes of data, not the "
                             f"{shape[0] * 16 * dtype.itemsize:,} its header says")
        return np.load(io.BytesIO(data), allow_pickle=False).tolist()
    try:
        return json.loads(data.decode("utf-8"))
    except UnicodeDecodeError:
        loader.fail(key, f"{path} is not UTF-8 text (a .json file of poses must be)")
    except RecursionError:
        loader.fail(key, f"{path}: JSON arrays nested too deeply to read (poses are lists of 4 rows of 4)")
    except ValueError as exc:  # JSONDecodeError, or an integer of more than 4,300 digits
        loader.fail(key, f"{path} is not JSON: {_first_line(exc)}")


def _first_line(exc):
    return (str(exc).strip().splitlines() or [type(exc).__name__])[0]


def _pose_matrix(pose):
    """(4x4 float64 array, None) of a pose as nested lists, or (None, the reason it is not one)."""
    if not (isinstance(pose, list) and len(pose) == 4 and all(isinstance(r, list) and len(r) == 4 for r in pose)):
        got = _describe(pose) if not isinstance(pose, list) else (
            f"{len(pose)} rows of {', '.join(str(len(r)) for r in pose[:5])}{' ...' if len(pose) > 5 else ''}"
            if all(isinstance(r, list) for r in pose) else f"a list of {len(pose)} items, not all rows")
        return None, f"must be 4 rows of 4 numbers; got {got}"
    values = []
    for i, row in enumerate(pose):
        for j, value in enumerate(row):
            if not _is_number(value):
                return None, f"[{i}][{j}] must be a number; got {_describe(value)}"
            try:
                values.append(float(value))
            except OverflowError:
                return None, f"[{i}][{j}] = {_digits(value)} is beyond the float range"
    return np.array(values, dtype=np.float64).reshape(4, 4), None


def _pose_rows(loader, key, value):
    """A list of 4x4 poses (from the spec or the file it names) as tuples of 4 rows."""
    source = None
    if isinstance(value, str):
        source = os.path.join(os.path.dirname(loader.path), value)
        value = _pose_file(loader, key, source)
    if not isinstance(value, list) or not value:
        got = _describe(value) if not isinstance(value, list) else "an empty list"
        loader.fail(key, f"must be a non-empty list of 4x4 matrices (world_from_camera), or a .npy or .json file "
                         f"of them; got {got}" if source is None else
                         f"{source} must hold a non-empty list of 4x4 matrices (world_from_camera); got {got}")
    if len(value) > MAX_VIEWS:
        loader.fail(key, f"holds {len(value):,} poses; at most {MAX_VIEWS:,} (the index's view column is int32)")
    def note(i, reason):  # a pose of a file is named by the file and its number in it
        if source is None:
            loader.note(f"{key}[{i}]", reason)
        else:
            loader.note(key, f"{source}: pose {i} {reason}" if reason.startswith(("must", "is")) else
                        f"{source}: pose {i}{reason}" if reason.startswith("[") else f"{source}: pose {i}: {reason}")
    poses = []
    for i, pose in enumerate(value):
        matrix, reason = _pose_matrix(pose)
        if matrix is None:
            note(i, reason)
            continue
        try:
            Camera.from_pose(matrix)
        except RasterError as exc:
            note(i, re.sub(r"^Camera\.from_pose world_from_camera ?", "", str(exc)))
            continue
        poses.append(tuple(tuple(row) for row in matrix.tolist()))
    if len(poses) < len(value):
        raise _Failed
    return tuple(poses)


class _SpecLoader(_Loader):
    """A scene file's reader and error reporting, checking the tables of a dataset spec instead."""

    def error(self, *more):
        lines = self.errors + list(more)
        error = SpecError("\n".join(lines))
        error.errors = tuple(lines)
        return error

    def load(self):
        try:
            document = self.table(None, self.read(), TOP_KEYS)
        except _Failed:
            raise self.error() from None
        if "dataset" not in document:
            self.note(None, "needs a [dataset] table with inputs = [...]")
        dataset = views = lighting = materials = inputs = None
        size = (DEFAULT_SIZE, DEFAULT_SIZE)
        with self.part():
            dataset = self.table("dataset", document.get("dataset", {}), DATASET_KEYS)
            inputs = self.inputs(dataset)
        dataset = dataset or {}
        with self.part():
            size = self.size(dataset)
        settings, written = {}, ((), 1000.0)
        with self.part():
            settings = self.settings(dataset)
        with self.part():
            written = self.formats(dataset)
        with self.part():
            views = self.views(document.get("views", {}))
        with self.part():
            lighting = self.lighting(document.get("lighting"))
        with self.part():
            materials = self.materials(document.get("materials"))
        if views is not None and views.count == 1 and "flow" in settings.get("aovs", ()):
            self.note("dataset.aov", "has flow, which goes from each view to the next and the previous one: "
                                     "[views] must give at least 2 views; it gives 1")
        if self.errors or inputs is None or views is None:
            raise self.error()
        per = materials.pop("per", "image") if materials is not None else "image"
        formats, units_mm = written
        needed = [aov.name for name in formats for aov in FORMATS[name].needs]
        settings["aovs"] = canonical(settings["aovs"] + tuple(needed), "dataset.aov", SpecError)  # the formats' too
        recipe = Recipe(width=size[0], height=size[1], views=views, lighting=lighting,
                        materials=tuple(materials.items()) if materials else None, material_per=per, **settings)
        return Spec(self.path, inputs, recipe, formats, units_mm)

    def formats(self, dataset):
        formats = dataset.get("formats", [])
        if not (isinstance(formats, list) and all(isinstance(f, str) and f in FORMATS for f in formats)):
            self.note("dataset.formats", f"must be a list of any of {', '.join(repr(f) for f in FORMATS)}; "
                                         f"got {_describe(formats)}")
            formats = []
        units_mm = dataset.get("units_mm", 1000.0)
        if not (_is_number(units_mm) and 0 < units_mm < 1e30):
            self.note("dataset.units_mm", f"must be a positive number (millimetres per world unit: 1000 for "
                                          f"metres); got {_describe(units_mm)}")
        if self.errors:
            raise _Failed
        return tuple(dict.fromkeys(formats)), float(units_mm)

    def inputs(self, dataset):
        if "inputs" not in dataset:
            self.fail("dataset.inputs", f"missing: give the {MESH_SUFFIXES_HINT} to render, as globs relative "
                                        f"to the spec, e.g. inputs = [\"meshes/**/*.glb\"]")
        patterns = dataset["inputs"]
        patterns = [patterns] if isinstance(patterns, str) else patterns
        if not isinstance(patterns, list) or not patterns or not all(isinstance(p, str) for p in patterns):
            self.fail("dataset.inputs", f"must be a glob or a non-empty list of globs (strings); "
                                        f"got {_describe(dataset['inputs'])}")
        import trimesh

        # a glob takes the mesh and scene files it matches, not the MTL files and textures beside them
        suffixes = tuple("." + f for f in trimesh.available_formats()) + (".toml",)
        folder = os.path.dirname(os.path.abspath(self.path))
        found, seen = [], set()
        for i, pattern in enumerate(patterns):
            where = f"dataset.inputs[{i}]" if isinstance(dataset["inputs"], list) else "dataset.inputs"
            absolute = os.path.join(folder, pattern)
            matches = [p for p in paths.expand(absolute) if os.path.isfile(p)]
            others = len(matches)
            if paths.has_magic(pattern):
                matches = [p for p in matches if p.lower().endswith(suffixes)]
            if not matches:
                self.note(where, f"{pattern!r} matches no file (relative to {folder or '.'})" if not others else
                          f"{pattern!r} matches {others} file{'s' if others != 1 else ''} but no {MESH_SUFFIXES_HINT}")
            for path in matches:
                real = os.path.realpath(path)
                if real not in seen:
                    seen.add(real)
                    found.append(os.path.abspath(path))
        if not found:
            raise _Failed
        keys = [os.path.relpath(path, folder).replace(os.sep, "/") for path in found]
        names = paths.output_names(found, reserved=RESERVED_NAMES)
        return tuple(SourceFile(path, key, name) for path, key, name in zip(found, keys, names))

    def size(self, dataset):
        width, height = dataset.get("width", DEFAULT_SIZE), dataset.get("height", DEFAULT_SIZE)
        for name, value in (("width", (width, 1)), ("height", (1, height))):
            try:
                check_size(*value)
            except RasterError as exc:
                self.note(f"dataset.{name}", str(exc).removeprefix(f"{name} "))
        if self.errors:
            raise _Failed
        return width, height

    def settings(self, dataset):
        aovs = dataset.get("aov", [])
        if not (isinstance(aovs, list) and all(isinstance(a, str) and a in AOVS and AOVS[a].name in FILE_AOVS
                                                for a in aovs)):
            self.note("dataset.aov", f"must be a list of any of {spellings(FILE_AOVS)} (colour is always "
                                     f"written); got {_describe(aovs)}")
            aovs = []
        seed = dataset.get("seed", 0)
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            self.note("dataset.seed", f"must be an integer >= 0; got {_describe(seed)}")
        background = dataset.get("background")
        if background is not None and not (isinstance(background, list) and len(background) == 3
                                            and all(_is_number(v) and 0 <= v <= 1 for v in background)):
            self.note("dataset.background", f"must be 3 numbers in [0, 1]; got {_describe(background)}")
        normals = dataset.get("normals", "auto")
        if normals not in NORMAL_MODES:
            self.note("dataset.normals", f"must be one of {', '.join(repr(m) for m in NORMAL_MODES)}; "
                                         f"got {_describe(normals)}")
        crease_angle = dataset.get("crease_angle", 30.0)
        if not (_is_number(crease_angle) and 0 <= crease_angle <= 180):
            self.note("dataset.crease_angle", f"must be a number of degrees in [0, 180]; got {_describe(crease_angle)}")
        up = dataset.get("up", "y")
        if up not in UP_AXES:
            self.note("dataset.up", f"must be one of {', '.join(repr(a) for a in UP_AXES)} (the inputs' up axis: "
                                    f"\"z\" for STL and CAD files); got {_describe(up)}")
        color_space = dataset.get("color_space", "auto")
        if not isinstance(color_space, str) or color_space not in COLOR_SPACES:
            self.note("dataset.color_space", f"must be one of {', '.join(repr(c) for c in COLOR_SPACES)} (\"auto\": "
                                             f"each input as raster render writes it); got {_describe(color_space)}")
            color_space = "auto"
        return dict(aovs=canonical(aovs, "dataset.aov", SpecError, among=FILE_AOVS), seed=seed,
                    color_space=color_space,
                    background=tuple(float(v) for v in background) if background is not None else None,
                    normals=normals, crease_angle=float(crease_angle) if _is_number(crease_angle) else 30.0,
                    up=up if up in UP_AXES else "y")

    def views(self, spec):
        if not isinstance(spec, dict):
            self.fail("views", f"must be a table; got {_describe(spec)}")
        kind = spec.get("kind", "orbit")
        if kind not in VIEW_KINDS:
            self.fail("views.kind", f"must be one of {', '.join(repr(k) for k in VIEW_KINDS)}; got {_describe(kind)}")
        spec = self.table("views", spec, VIEW_KEYS[kind])
        fovy = spec.get("fovy", DEFAULT_FOVY)
        if not (_is_number(fovy) and 0 < fovy < 180):
            self.note("views.fovy", f"must be a number of degrees in (0, 180); got {_describe(fovy)}")
        if kind == "poses":
            if "poses" not in spec:
                self.fail("views.poses", "missing: kind = \"poses\" needs poses = [4x4, ...] or a .npy / .json file")
            convention = spec.get("convention", "opengl")
            if convention not in CONVENTIONS:
                self.fail("views.convention", f"must be one of {', '.join(repr(c) for c in CONVENTIONS)}; "
                                              f"got {_describe(convention)}")
            poses = _pose_rows(self, "views.poses", spec["poses"])
            if convention == "opencv":  # stored, as rendered, in OpenGL axes
                flip = np.diag([1.0, -1.0, -1.0, 1.0])
                poses = tuple(tuple(map(tuple, (np.array(p) @ flip).tolist())) for p in poses)
            if self.errors:
                raise _Failed
            return Views("poses", len(poses), (), "fit", float(fovy), poses)
        count = spec.get("count", 24)
        if isinstance(count, bool) or not isinstance(count, int) or count <= 0:
            self.note("views.count", f"must be a positive integer; got {_describe(count)}")
        if kind == "orbit":
            elevations = spec.get("elevation", list(DEFAULT_ELEVATION))
            elevations = [elevations] if _is_number(elevations) else elevations
            if not (isinstance(elevations, list) and elevations
                    and all(_is_number(e) and -90 <= e <= 90 for e in elevations)):
                self.note("views.elevation", f"must be a number of degrees in [-90, 90] or a list of them; "
                                             f"got {_describe(spec['elevation'])}")
                elevations = []
            elevations = tuple(float(e) for e in elevations)
        else:
            elevations = _range(self, "views.elevation", spec.get("elevation", [-90.0, 90.0]), -90.0, 90.0,
                                allow_number=False)
        distance = spec.get("distance", "fit")
        if distance != "fit" and not (_is_number(distance) and 0 < distance < 1e30):
            self.note("views.distance", f"must be \"fit\" or a positive number (world units); "
                                        f"got {_describe(distance)}")
        if self.errors:
            raise _Failed
        total = count * (len(elevations) if kind == "orbit" else 1)
        if total > MAX_VIEWS:
            rings = f" x {len(elevations)} elevations = {total:,} views" if kind == "orbit" and len(elevations) > 1 else ""
            self.fail("views.count", f"{count:,}{rings} is more than the {MAX_VIEWS:,} views an input may have (the "
                                     f"index's view column is int32)")
        return Views(kind, total, elevations, distance if distance == "fit" else float(distance), float(fovy), ())

    def lighting(self, spec):
        if spec is None:
            return None
        spec = self.table("lighting", spec, tuple(LIGHTING_DEFAULTS))
        bounds = {"key_azimuth": (-360.0, 360.0), "key_elevation": (-90.0, 90.0)}
        values = []
        for name, default in LIGHTING_DEFAULTS.items():
            with self.part():
                low, high = bounds.get(name, (0.0, None))
                values.append((name, _range(self, f"lighting.{name}", spec.get(name, default), low, high)))
        if self.errors:
            raise _Failed
        return tuple(values)

    def materials(self, spec):
        if spec is None:
            return None
        spec = self.table("materials", spec, MATERIAL_KEYS)
        values = {}
        for name, low, high in (("diffuse", 0.0, None), ("specular", 0.0, None), ("shininess", 1e-6, 1e6)):
            if name in spec:
                with self.part():
                    values[name] = _range(self, f"materials.{name}", spec[name], low, high, allow_number=False)
        per = spec.get("per", "image")
        if per not in MATERIAL_PER:
            self.note("materials.per", f"must be one of {', '.join(repr(p) for p in MATERIAL_PER)}; "
                                       f"got {_describe(per)}")
        if self.errors:
            raise _Failed
        values["per"] = per
        return values


def read_spec(path):
    """The Spec of the dataset spec file at `path` (the module docstring lists its tables and keys).

    Parameters
    ----------
    path : str or os.PathLike
        The spec file (TOML); its inputs' globs are relative to its folder.

    Returns
    -------
    Spec
        Its ``inputs`` (SourceFile, in the order the globs list them, each once) and the ``recipe``
        every image follows.

    Raises
    ------
    SpecError
        Every error in the file, one line each ("FILE: KEY: reason"): unknown keys (the valid ones
        listed), wrong types, out-of-range values, a glob that matches no file.

    Examples
    --------
    >>> import os, tempfile, raster.dataset
    >>> folder = tempfile.mkdtemp()
    >>> with open(os.path.join(folder, "spec.toml"), "w") as file:
    ...     _ = file.write('[dataset]\\ninputs = ["meshes/*.obj"]\\n[views]\\ncount = 0\\n')
    >>> raster.dataset.read_spec(os.path.join(folder, "spec.toml"))
    Traceback (most recent call last):
    ...
    raster.dataset.spec.SpecError: ...
    """
    return _SpecLoader(os.fspath(path)).load()
