"""The unit of work: one input and a chunk of its views, rendered where a worker runs it.

`render_unit(unit, shipped=None, threads=None)` is the task: a plain function of small, picklable arguments (a `Unit`,
and with --ship-inputs the input's bytes) that returns a small `UnitResult`: the index rows of the views it
rendered, their files' bytes when the client gathers them (unit.out None), and the error that stopped it,
if any; it never raises for a bad input. It runs the same in a Dask worker and in the calling process.

For each view it writes, through raster.output (each file whole or not at all), what `view_files` names:
IMAGE.png, the AOVs as `raster render --aov` writes them beside it, and last IMAGE.json, the view's index
row with the recipe token that tells a rerun the view is complete and current.

Each worker thread keeps its heavy state in a cache: the loaded inputs (their Scene, packed once) and a
warm Renderer per size, so the chunks of one input that reach a worker load it once.
"""

import collections
import dataclasses
import hashlib
import json
import math
import os
import shutil
import tempfile
import threading
import traceback
from dataclasses import dataclass

import numpy as np

from ..errors import RasterError, SceneFileError
from ..cli.jobs import error_message, mesh_color_space, mesh_scene
from ..aovs import AOVS, FILE_COLUMNS
from ..io.output import per_object_files, write_aovs, write_bytes, write_image
from ..surface import neighbour_flows
from .formats import mask_box
from . import paths
from . import views as drawn
from .spec import Recipe, SourceFile

CACHED_INPUTS = 2  # loaded inputs a worker thread keeps (each holds its meshes and packed arrays)
MAX_INT32, MAX_INT64 = 2**31 - 1, 2**63 - 1
MAX_ROW_BYTES = 16 * 2**20  # a view's json is a few hundred bytes and its objects' names; more is not one
# The smallest files a view can have (least_view_bytes): a PNG's signature, IHDR, one IDAT and IEND chunk
# and zlib's header and checksum; an .npy's header (numpy pads it to 128 bytes for these arrays); a json row
# with single-digit numbers and one-letter names (a real one is about 600 bytes)
PNG_OVERHEAD = 8 + 25 + 12 + 6 + 12
NPY_HEADER = 128
MIN_ROW_BYTES = 300


@dataclass(frozen=True)
class Unit:
    source: SourceFile
    views: tuple  # view numbers, ascending
    recipe: Recipe
    out: str  # the OUT folder the worker writes into, or None: the files come back in the result


@dataclass(frozen=True)
class Shipped:
    """An input's files (the mesh or scene file and those it refers to), sent with its tasks."""
    files: tuple  # (path relative to `root`, bytes); the input's own first
    token: str  # sha256 of the files


@dataclass
class UnitResult:
    rows: list  # the index row of every view rendered, in order
    files: dict  # path relative to OUT -> bytes, when gathered
    error: str = None  # what stopped the unit: its views from len(rows) on are not rendered
    details: str = None  # the traceback of an internal error


# ---------------------------------------------------------------- files of a view

def _written(root, relative):
    """The files under `root` a view_files path names: itself, or a per-object pattern's ({id}) files."""
    if "{id}" not in relative:
        return [relative]
    return [os.path.relpath(path, root).replace(os.sep, "/")
            for path in per_object_files(os.path.join(root, relative))]


def view_files(recipe, name, view):
    """{column: path relative to OUT, with /} of a view's files: image, the AOVs asked for (their rows' files,
    raster/aovs.py; a per-object AOV's a pattern holding {id}), json."""
    digits = max(4, len(str(recipe.views.count - 1)))
    stem = f"{name}/{view:0{digits}d}"
    files = {"image": stem + ".png"}
    for aov in recipe.aovs:
        files.update({file.column: stem + file.suffix for file in AOVS[aov].files})
    files["json"] = stem + ".json"
    return files


def recipe_token(recipe, key, view):
    """A digest of everything that decides a view's files: a rerun skips a view only if its json holds it.

    The AOVs are digested by their files' stems ("normal", "id"), the names dataset specs had before the
    AOVs were named after Frame's attributes, and the default up axis and colour space are left out, as
    specs had none: a view rendered then is still current."""
    fields = dict(dataclasses.asdict(recipe), aovs=[AOVS[aov].stem for aov in recipe.aovs])
    if fields["up"] == "y":
        del fields["up"]
    if fields["color_space"] == "auto":  # likewise
        del fields["color_space"]
    text = json.dumps([fields, key, view], sort_keys=True)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def row_json(row, token):
    return json.dumps(dict(row, object_names={str(k): v for k, v in row["object_names"].items()}, recipe=token)) + "\n"


def read_row(path, token):
    """The row of a view's json if it holds `token` and a row of the index's columns, else None (written for
    another recipe, unreadable, or not a row: the view is rendered again)."""
    try:
        with open(path, "rb") as file:
            data = json.loads(file.read(MAX_ROW_BYTES + 1).decode("utf-8"))
    except (OSError, ValueError, RecursionError):
        return None
    if not isinstance(data, dict) or data.pop("recipe", None) != token:
        return None
    for column in FILE_COLUMNS + ("objects",):  # a row written before a column was added has none
        data.setdefault(column, None)
    if not _is_row(data):
        return None
    data["object_names"] = {int(k): v for k, v in data["object_names"].items()}
    return data


def _is_row(data):
    """Whether a json object holds an index row: each column of the index, of its type."""
    from .index import COLUMNS

    if set(data) != set(COLUMNS):
        return False

    def integer(value, low, high):
        return isinstance(value, int) and not isinstance(value, bool) and low <= value <= high

    def matrix(value, n):
        return (isinstance(value, list) and len(value) == n and all(
            isinstance(row, list) and len(row) == n and all(
                isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in row)
            for row in value))
    names = data["object_names"]
    objects = data["objects"]
    if not (objects is None or isinstance(objects, list) and all(_is_object(o) for o in objects)):
        return False
    return (all(isinstance(data[c], str) for c in ("input", "name", "image"))
            and all(data[c] is None or isinstance(data[c], str) for c in FILE_COLUMNS)
            and integer(data["view"], 0, MAX_INT32) and integer(data["width"], 1, MAX_INT32)
            and integer(data["height"], 1, MAX_INT32) and integer(data["seed"], 0, MAX_INT64)
            and all(isinstance(data[c], (int, float)) and not isinstance(data[c], bool) for c in ("near", "far"))
            and matrix(data["K"], 3) and matrix(data["world_from_camera"], 4)
            and isinstance(names, dict) and all(isinstance(v, str) and k.lstrip("-").isdigit()
                                                and -2**31 <= int(k) < 2**31 for k, v in names.items()))


def _is_object(value):
    """Whether a json value is an entry of a row's `objects` (object_stats)."""
    def box(b):
        return isinstance(b, list) and len(b) == 4 and all(isinstance(v, int) and not isinstance(v, bool) for v in b)

    keys = {"id", "name", "world_from_object", "bbox_visib", "bbox_amodal", "px_count_visib", "px_count_all",
            "visib_fract", "bbox_3d"}
    amodal = value.get("px_count_all") if isinstance(value, dict) else None  # None: no masks were made
    return (isinstance(value, dict) and set(value) == keys and isinstance(value["id"], int)
            and isinstance(value["name"], str) and box(value["bbox_visib"])
            and isinstance(value["px_count_visib"], int)
            and (box(value["bbox_amodal"]) and isinstance(amodal, int)
                 and isinstance(value["visib_fract"], (int, float))
                 or value["bbox_amodal"] is None and amodal is None and value["visib_fract"] is None)
            and isinstance(value["world_from_object"], list) and len(value["world_from_object"]) == 4
            and isinstance(value["bbox_3d"], list) and len(value["bbox_3d"]) == 8)


def least_view_bytes(recipe):
    """(files, bytes): the files of a view and the fewest bytes they can take: the .npy arrays exactly, each
    PNG at deflate's best ratio (1032:1) plus its chunks, the json at its shortest."""
    width, height = recipe.width, recipe.height

    def png(channels):
        return PNG_OVERHEAD + -(-height * (1 + width * channels) // 1032)
    sizes = {"image": png(3), "json": MIN_ROW_BYTES}
    for aov in recipe.aovs:
        row = AOVS[aov]
        sizes.update({file.column: NPY_HEADER + row.bytes_per_pixel * width * height if file.suffix.endswith(".npy")
                      else png(file.pixel_bytes) for file in row.files})
    files = view_files(recipe, "", 0)
    return len(files), sum(sizes[column] for column in files)


# ---------------------------------------------------------------- inputs

def companion_files(path):
    """The files the loader reads for the input at `path` besides itself (an OBJ's MTL and its textures, a
    glTF's buffers and images, a scene file's meshes and textures, and theirs), by the loader's own rules
    (raster.io.references for mesh files): what --ship-inputs sends. A reference the loader refuses (one
    that leaves a mesh file's folder, a file that is not a regular file) is not read, so not sent."""
    found, todo = [], [path]
    while todo:
        for target in filter(None, _read_by(todo.pop())):  # None: a reference that reads nothing
            target = os.path.normpath(target)
            if target != path and target not in found and os.path.isfile(target):
                found.append(target)
                todo.append(target)
    return found


def _read_by(path):
    """The paths the loader reads for the one file at `path` (not recursively); [] when it cannot be read
    (the loader on the worker says why)."""
    import tomllib

    from ..io import references
    from ..io.inputs import InputError, file_limit, read_input

    folder, lower = os.path.dirname(path), path.lower()
    if not lower.endswith((".obj", ".gltf", ".glb", ".toml")):
        return []
    try:
        data = read_input(path, "an input", file_limit())
        if lower.endswith(".toml"):  # a scene file's paths are joined to its folder (raster.io.scenefile)
            document = tomllib.loads(data.decode("utf-8"))
            named = []
            objects = document.get("objects")
            for item in (item for item in objects if isinstance(item, dict)) if isinstance(objects, list) else ():
                mesh, material = item.get("mesh"), item.get("material")
                mesh = mesh.get("path") if isinstance(mesh, dict) else mesh
                texture = material.get("diffuse_texture") if isinstance(material, dict) else None
                named += [os.path.join(folder, n) for n in (mesh, texture) if isinstance(n, str)]
            return named
        if lower.endswith(".obj"):  # its one MTL, and the MTL's textures, both found from the OBJ's folder
            library = references.obj_library(data.decode("utf-8", errors="replace"))
            mtl = references.resolve(folder, library) if library is not None else None
            if mtl is None or mtl.path is None:
                return []
            text = read_input(mtl.path, "a material file", file_limit()).decode("utf-8", errors="replace")
            return [mtl.path] + [references.resolve(folder, name).path for _, name in references.mtl_textures(text)]
        parsed = references.gltf_header(data)
        return [references.resolve(folder, uri).path for _, uri in references.gltf_files(parsed[0])] if parsed else []
    except (InputError, UnicodeDecodeError, ValueError, AttributeError):
        return []


def ship(path):
    """A Shipped of the input at `path` and its companion files."""
    paths = [path] + companion_files(path)
    root = os.path.commonpath([os.path.dirname(p) for p in paths])
    files, digest = [], hashlib.sha256()
    for p in paths:
        with open(p, "rb") as file:
            data = file.read()
        relative = os.path.relpath(p, root)
        files.append((relative, data))
        digest.update(relative.encode() + b"\0" + hashlib.sha256(data).digest())
    return Shipped(tuple(files), digest.hexdigest())


class _Loaded:
    """An input as a worker renders it: its Scene (geometry packed at the first render) and what each view
    resets: the objects' own materials and the input's own lights."""

    def __init__(self, source, recipe, path):
        from ..model.asset import load_asset
        from ..io.scenefile import load_scene

        if source.kind == "scene":
            loaded = load_scene(path)
            scene, own_space = loaded.scene, loaded.color_space
            self.names = {i: o.name or f"object {i}" for i, o in enumerate(scene.objects)}
        else:
            parts = load_asset(path, normals=recipe.normals, crease_angle=recipe.crease_angle)
            scene, own_space = mesh_scene(parts, recipe.width, recipe.height, recipe.up), mesh_color_space(parts)
            self.names = {i: part.name for i, part in enumerate(parts)}
        self.color_space = own_space if recipe.color_space == "auto" else recipe.color_space
        if not scene.objects:
            raise SceneFileError("the scene file has no objects to render")
        if recipe.background is not None:
            scene.background = recipe.background
        self.scene = scene
        self.lights = scene.lights
        self.materials = [o.material for o in scene.objects]
        self.points = np.concatenate([o.mesh.positions @ o.transform[:3, :3].T + o.transform[:3, 3]
                                      for o in scene.objects])
        self.bounds = [o.mesh.bounds for o in scene.objects]  # object space, for the index's bbox_3d


_local = threading.local()


def _cached(name, key, make, size):
    cache = _local.__dict__.setdefault(name, collections.OrderedDict())
    if key in cache:
        cache.move_to_end(key)
        return cache[key]
    value = make()
    cache[key] = value
    while len(cache) > size:
        cache.popitem(last=False)
    return value


def _load(unit, shipped):
    """The _Loaded input of `unit`, from the worker's cache when it is there."""
    source, recipe = unit.source, unit.recipe
    options = (recipe.width, recipe.height, recipe.normals, recipe.crease_angle, recipe.background, recipe.up,
               recipe.color_space)
    if shipped is None:
        stat = os.stat(source.path)  # a file changed since it was cached is loaded again
        return _cached("inputs", (source.path, stat.st_mtime_ns, stat.st_size) + options,
                       lambda: _Loaded(source, recipe, source.path), CACHED_INPUTS)

    def load_shipped():
        folder = tempfile.mkdtemp(prefix="raster-dataset-")
        try:
            for relative, data in shipped.files:
                target = os.path.join(folder, relative)
                os.makedirs(os.path.dirname(target), exist_ok=True)
                with open(target, "wb") as file:
                    file.write(data)
            main = os.path.join(folder, shipped.files[0][0])
            try:
                return _Loaded(source, recipe, main)
            except Exception as exc:  # say where the file is on the client, not in this temporary folder
                exc.args = tuple(a.replace(main, source.path) if isinstance(a, str) else a for a in exc.args)
                raise
        finally:
            shutil.rmtree(folder, ignore_errors=True)
    return _cached("inputs", (shipped.token,) + options, load_shipped, CACHED_INPUTS)


def _renderer(width, height, color_space):
    from ..renderer import Renderer

    return _cached("renderers", (width, height, color_space), lambda: Renderer(width, height, color_space=color_space),
                   2)


def object_stats(scene, frame, K, world_from_camera, names, bounds):
    """The index row's `objects`: per object of `scene`, from the frame's object ids and, when it has them, its
    amodal masks (see index.py's COLUMNS; without masks bbox_amodal, px_count_all and visib_fract are None:
    a mask costs a depth-only pass an object, paid only when asked for). bounds: each object's mesh's bounds."""
    camera_from_world = np.linalg.inv(np.asarray(world_from_camera) @ np.diag([1.0, -1.0, -1.0, 1.0]))  # OpenCV
    stats = []
    for k, placed in enumerate(scene.objects):
        visible = frame.object_id == k
        amodal = frame.mask[k] if frame.mask is not None else None
        seen = int(visible.sum())
        whole = int(amodal.sum()) if amodal is not None else None
        low, high = bounds[k]
        corners = np.array([(x, y, z, 1.0) for x in (low[0], high[0]) for y in (low[1], high[1])
                            for z in (low[2], high[2])])
        camera = corners @ (camera_from_world @ placed.transform).T
        projected = camera[:, :3] @ np.asarray(K).T
        bbox_3d = [[float(p[0] / p[2]), float(p[1] / p[2])] if c[2] > 0 else None
                   for p, c in zip(projected, camera)]
        stats.append({"id": k, "name": names.get(k, f"object {k}"), "world_from_object": placed.transform.tolist(),
                      "bbox_visib": mask_box(visible), "bbox_amodal": mask_box(amodal) if amodal is not None else None,
                      "px_count_visib": seen, "px_count_all": whole,
                      "visib_fract": None if whole is None else seen / whole if whole else 0.0, "bbox_3d": bbox_3d})
    return stats


def _set_threads(threads):
    """This task's render threads: numba.set_num_threads, which holds for the calling thread only, so that
    each task of a worker running several at once has its own; None leaves Numba's setting."""
    if threads is not None:
        import numba

        numba.set_num_threads(max(1, min(threads, numba.config.NUMBA_NUM_THREADS)))


# ---------------------------------------------------------------- the task

def _render_view(loaded, renderer, unit, view, root):
    """Render one view and write its files under `root`; returns its index row."""
    recipe, source = unit.recipe, unit.source
    scene = loaded.scene
    camera = drawn.camera(recipe, source.key, view, loaded.points)
    scene.camera = camera
    lights = drawn.lights(recipe, source.key, view)
    scene.lights = loaded.lights if lights is None else lights
    for placed, material in zip(scene.objects, drawn.materials(recipe, source.key, view, loaded.materials)):
        placed.material = material
    frame = renderer.render(scene, aovs=tuple(aov for aov in recipe.aovs if not AOVS[aov].views))
    if "flow" in recipe.aovs:  # to the next view and the previous one (the last orbit view's next is view 0)
        count = recipe.views.count
        frame.flow = neighbour_flows(frame, scene, *(drawn.camera(recipe, source.key, (view + step) % count,
                                                                  loaded.points) for step in (1, -1)))
    K = camera.intrinsics(recipe.width, recipe.height)
    files = view_files(recipe, source.name, view)
    image = paths.inside(root, files["image"])
    write_aovs(image, frame, recipe.aovs)
    write_image(image, frame.color)
    row = {"input": source.key, "name": source.name, "view": view,
           **{column: files.get(column) for column in ("image",) + FILE_COLUMNS},
           "width": recipe.width, "height": recipe.height,
           "K": K.tolist(),
           "world_from_camera": camera.world_from_camera.tolist(),
           "near": float(camera.near), "far": float(camera.far), "seed": recipe.seed,
           "object_names": dict(loaded.names),
           "objects": object_stats(scene, frame, K, camera.world_from_camera, loaded.names, loaded.bounds)}
    write_bytes(paths.inside(root, files["json"]), row_json(row, recipe_token(recipe, source.key, view)).encode())
    return row


def render_unit(unit, shipped=None, threads=None):
    """Render the views of `unit` on `threads` render threads (None: as many as Numba has); returns a
    UnitResult (see the module docstring)."""
    result = UnitResult(rows=[], files={})
    gathering = unit.out is None
    root = tempfile.mkdtemp(prefix="raster-dataset-out-") if gathering else unit.out
    writing = None
    try:
        _set_threads(threads)
        loaded = _load(unit, shipped)
        renderer = _renderer(unit.recipe.width, unit.recipe.height, loaded.color_space)
        for view in unit.views:
            writing = view
            result.rows.append(_render_view(loaded, renderer, unit, view, root))
        if gathering:
            for row in result.rows:
                for pattern in view_files(unit.recipe, unit.source.name, row["view"]).values():
                    for relative in _written(root, pattern):
                        with open(os.path.join(root, relative), "rb") as file:
                            result.files[relative] = file.read()
    except OSError as exc:
        target = exc.filename or f"view {writing}"
        result.error = f"{unit.source.key}: cannot write {target}: {exc.strerror or exc}"
    except Exception as exc:
        result.error = error_message(exc, unit.source.key, debug=True)
        if not isinstance(exc, RasterError):  # a bug: its traceback goes to failures.jsonl
            result.details = traceback.format_exc()
    finally:
        if gathering:
            shutil.rmtree(root, ignore_errors=True)
    return result
