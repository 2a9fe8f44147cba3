"""What `raster view INPUT` opens: a scene file, a mesh file or a primitive, as a Template.

`open_input(text)` returns a Template: the raster.Scene to start every browser
tab from, one MeshSource per object (how its mesh was made, so the viewer can
rebuild it with other parameters and a saved scene file can name it), one
ObjectGroup per entry a scene file would have (an asset's parts are one entry),
the input's own image size and render settings (samples, color_space, alpha),
and a name for saved files. `template_from_scene` makes one from a Scene built
in Python (its meshes cannot be rebuilt or named in a scene file).

  scene file (.toml)  raster.load_scene, exactly as `raster render` reads it; the [[objects]] entries are
                      read again for how each mesh was made (path and its normals and crease_angle, asset,
                      or primitive and its arguments), the transform and material tables as written
  mesh file           raster.load_asset and the scene `raster render` draws for a mesh file
                      (raster.cli.jobs.mesh_scene: framed, a key and a fill light, the file's materials),
                      at its size (MESH_SIZE square)
  primitive name      a function of raster.primitives ("sphere" is tetra_sphere, the lecture's),
                      with the lecture's material and camera-space light (ShadedSphere2), framed

So the first frame at the input's size is what `raster render` draws for a
scene or mesh file. Meshes are built in MeshLibrary, which caches them: every
tab showing the same mesh shares its (read-only) arrays.
"""

import inspect
import math
import os
import threading
import tomllib
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

import raster
from raster.cli.jobs import MESH_SIZE, mesh_color_space, mesh_scene
from raster.io.inputs import read_input
from raster.io.scenefile import PRIMITIVES
from raster.model.mesh import NORMAL_MODES
from raster.pipeline.limits import MAX_SCENE_FILE_BYTES

SCENE_SUFFIX = ".toml"
DEFAULT_SIZE = (800, 600)
FRAMING_FOVY = 30.0  # degrees
FRAMING_MARGIN = 1.3  # the eye this much farther than where the bounding sphere would touch the view's edges
FILE_NORMALS = NORMAL_MODES  # load_mesh's and load_asset's normals: "auto", "vertex", "face"
FILE_OPTIONS = ("normals", "crease_angle")  # how a mesh file is read (its scene-file keys)
TRANSFORM_KEYS = ("transform", "scale", "rotate", "translate")  # an [[objects]] entry's placement
SPHERE = "sphere"  # `raster view sphere`: the lecture's tetrahedron sphere
# The lecture's ShadedSphere material and light (shading-lecture.txt, Angel's ShadedSphere examples)
LECTURE_MATERIAL = dict(ambient=(1.0, 0.0, 1.0), diffuse=(1.0, 0.8, 0.0), specular=(1.0, 1.0, 1.0), shininess=20.0,
                        shading="phong")
LECTURE_LIGHT = dict(position=(1.0, 1.0, 1.0, 0.0), ambient=(0.2, 0.2, 0.2), diffuse=(1.0, 1.0, 1.0),
                     specular=(1.0, 1.0, 1.0), space="camera")


def _file_options(options):
    """A mesh file's reading options with load_mesh's defaults filled in, so equal meshes compare equal."""
    parameters = inspect.signature(raster.load_mesh).parameters
    full = {key: parameters[key].default for key in FILE_OPTIONS} | dict(options)
    return tuple(sorted(full.items()))


@dataclass(frozen=True)
class MeshSource:
    """How an object's mesh was made.

    kind "primitive": name = the function, arguments = all its keyword arguments; "file": name = the mesh
    file's absolute path, arguments = normals and crease_angle (raster.load_mesh); "asset": the same, and
    `part`, the index of this object's part in raster.load_asset's list; "python": built in code (name = the
    mesh's name).
    """
    kind: str
    name: str
    arguments: tuple = ()  # sorted (keyword, value) pairs
    part: int = None

    @classmethod
    def primitive(cls, name, arguments):
        """A primitive with every keyword argument given (defaults filled in), so equal meshes compare equal."""
        parameters = inspect.signature(PRIMITIVES[name]).parameters
        full = {key: p.default for key, p in parameters.items()} | dict(arguments)
        return cls("primitive", name, tuple(sorted((k, tuple(v) if isinstance(v, list) else v)
                                                   for k, v in full.items())))

    @classmethod
    def file(cls, path, options=()):
        return cls("file", _absolute(path), _file_options(options))

    @classmethod
    def asset(cls, path, options, part):
        return cls("asset", _absolute(path), _file_options(options), part)

    @property
    def options(self):
        return dict(self.arguments)

    def changed(self, **changes):
        return MeshSource(self.kind, self.name, tuple(sorted((self.options | changes).items())), self.part)

    def editable(self):
        """The parameters the viewer offers for this mesh: {name: current value}."""
        if self.kind == "python":
            return {}
        return {k: v for k, v in self.options.items() if k in ("subdivisions", "normals")}

    def normal_modes(self):
        """The normals this mesh can be rebuilt with."""
        if self.kind in ("file", "asset"):
            return FILE_NORMALS
        if "normals" in self.options:
            return tuple(raster.primitives.SPHERE_NORMALS)
        return ()

    def build(self):
        """The mesh (for an asset, MeshLibrary reads the file's parts together)."""
        if self.kind == "primitive":
            mesh = PRIMITIVES[self.name](**{k: list(v) if isinstance(v, tuple) else v
                                            for k, v in self.arguments})
            mesh.name = mesh.name or self.name
            return mesh
        if self.kind == "file":
            return raster.load_mesh(self.name, **self.options)
        raise raster.RasterValueError(f"a mesh built in Python ({self.name or 'unnamed'}) cannot be rebuilt")

    def scene_file_value(self):
        """The object's `mesh = ...` in a scene file, as a dict; None for a mesh built in Python."""
        if self.kind == "primitive":
            return {"primitive": self.name, **{k: list(v) if isinstance(v, tuple) else v for k, v in self.arguments}}
        if self.kind == "file":
            return {"path": self.name, **self.options}
        if self.kind == "asset":
            return {"path": self.name, "asset": True, **self.options}
        return None


class MeshLibrary:
    """Meshes by source, built once and shared (thread-safe: meshes are built off the event loop)."""

    def __init__(self):
        self._meshes = {}
        self._lock = threading.Lock()

    def add(self, source, mesh):
        with self._lock:
            self._meshes.setdefault(source, mesh)

    def get(self, source):
        with self._lock:
            mesh = self._meshes.get(source)
        if mesh is not None:
            return mesh
        if source.kind == "asset":
            # one reading of the file gives every part: they are kept together, as the file is read
            parts = raster.load_asset(source.name, **source.options)
            if source.part >= len(parts):
                raise raster.RasterValueError(f"{source.name} now has {len(parts)} parts; it had more when the "
                                              "viewer opened it")
            for i, part in enumerate(parts):
                self.add(MeshSource(source.kind, source.name, source.arguments, i), part.mesh)
        else:
            self.add(source, source.build())
        with self._lock:
            return self._meshes[source]


class ObjectGroup(NamedTuple):
    """The objects one [[objects]] entry of a scene file makes (an asset's parts; else one object).

    transform: the entry's placement keys as written (TRANSFORM_KEYS; {} for none). material: its
    [objects.material] table as written, texture paths made absolute; None when it has none (the objects
    keep their mesh file's materials), {} for a table with no keys. unsavable: why the group cannot be
    written to a scene file, or None.
    """
    objects: tuple
    transform: dict
    material: dict = None
    unsavable: str = None


@dataclass
class Template:
    """What every tab starts from (see the module docstring)."""
    name: str
    scene: raster.Scene
    sources: tuple
    width: int
    height: int
    library: MeshLibrary
    groups: tuple
    samples: int = 1
    color_space: str = "linear"
    alpha: bool = False


def open_input(text, up="y"):
    """The Template for INPUT (a scene file, a mesh file or a primitive name); raises a RasterError. `up` is a
    mesh file's up axis (jobs.mesh_scene)."""
    if os.path.isdir(text):
        raise raster.RasterValueError(f"{text} is a folder; give a scene file, a mesh file or a primitive")
    if os.path.exists(text) and not text.lower().endswith(SCENE_SUFFIX):
        return _mesh_file(text, up)
    if up != "y":
        raise raster.RasterValueError(f"--up {up} frames a mesh file, and {text} is not one: a scene file's camera "
                                      f"gives its own up ([camera] up), a primitive is y-up")
    if os.path.exists(text):
        return _scene_file(text)
    name = "tetra_sphere" if text == SPHERE else text
    if name in PRIMITIVES:
        return _primitive(name, text)
    raise raster.RasterValueError(f"{text}: no such file, and not a primitive; give a scene file (.toml), a mesh "
                                  f"file or one of {SPHERE}, {', '.join(PRIMITIVES)}")


def template_from_scene(scene, width=DEFAULT_SIZE[0], height=DEFAULT_SIZE[1], name="scene"):
    """A Template showing a Scene built in Python (its meshes can be shown, not rebuilt or saved)."""
    sources = tuple(MeshSource("python", o.mesh.name or f"mesh {i}") for i, o in enumerate(scene.objects))
    groups = tuple(ObjectGroup((i,), {}, None, "its mesh was built in Python") for i in range(len(sources)))
    return Template(name, scene, sources, width, height, MeshLibrary(), groups)


def _absolute(path):
    """`path` made absolute without normalising it: "a/../b" stays, so that it names the file the kernel
    opened even where a is a symbolic link."""
    path = os.fspath(path)
    return path if os.path.isabs(path) else os.path.join(os.getcwd(), path)


def _scene_file(path):
    loaded = raster.load_scene(path)
    scene = loaded.scene
    # load_scene has checked the file; its object entries are read again (as a regular file, bounded, as
    # load_scene reads it) only for how each mesh was made and what the entry wrote.
    document = tomllib.loads(read_input(path, "a scene file", MAX_SCENE_FILE_BYTES).decode("utf-8"))
    folder = os.path.dirname(_absolute(path))
    library, sources, groups = MeshLibrary(), [None] * len(scene.objects), []
    for index, entry in enumerate(document.get("objects", [])):
        members = tuple(k for k, origin in enumerate(loaded.origins) if origin == index)
        spec = entry["mesh"]
        spec = {"path": spec} if isinstance(spec, str) else dict(spec)
        if "path" in spec:
            options = {key: spec[key] for key in FILE_OPTIONS if key in spec}
            mesh_path = os.path.join(folder, spec["path"])
            made = ([MeshSource.asset(mesh_path, options, part) for part in range(len(members))]
                    if spec.get("asset", False) else [MeshSource.file(mesh_path, options)])
        else:
            made = [MeshSource.primitive(spec.pop("primitive"), spec)]
        for k, source in zip(members, made, strict=True):
            library.add(source, scene.objects[k].mesh)
            sources[k] = source
        material = entry.get("material")
        if material is not None:
            material = dict(material)
            for key in ("diffuse_texture", *raster.PBRMaterial.MAPS):  # a table's texture paths
                if key in material:
                    material[key] = os.path.join(folder, material[key])
        groups.append(ObjectGroup(members, {key: entry[key] for key in TRANSFORM_KEYS if key in entry}, material))
    return Template(os.path.splitext(os.path.basename(path))[0], scene, tuple(sources), loaded.width, loaded.height,
                    library, tuple(groups), loaded.samples, loaded.color_space, loaded.alpha)


def _mesh_file(path, up="y"):
    parts = raster.load_asset(path)
    scene = mesh_scene(parts, MESH_SIZE, MESH_SIZE, up)  # what `raster render` draws for a mesh file
    library, sources = MeshLibrary(), []
    for i, part in enumerate(parts):
        source = MeshSource.asset(path, {}, i)
        library.add(source, part.mesh)
        sources.append(source)
    # As a scene file: one asset entry with a material table (scenewriter fills it: mesh_scene's
    # double-sided, shading and model over each part's own colours and texture).
    group = ObjectGroup(tuple(range(len(parts))), {}, {})
    return Template(os.path.splitext(os.path.basename(path))[0], scene, tuple(sources), MESH_SIZE, MESH_SIZE,
                    library, (group,), color_space=mesh_color_space(parts))


def _primitive(name, label):
    source = MeshSource.primitive(name, {})
    mesh = source.build()
    # The lecture looks at its sphere head on; other shapes read better from a three-quarter view.
    direction = (0.0, 0.0, 1.0) if name == "tetra_sphere" else (0.5, 0.35, 1.0)
    scene = raster.Scene(camera=framing_camera(mesh, direction), lights=[raster.Light(**LECTURE_LIGHT)],
                         background=(1.0, 1.0, 1.0))
    scene.add(mesh, raster.Material(**LECTURE_MATERIAL))
    library = MeshLibrary()
    library.add(source, mesh)
    return Template(label, scene, (source,), *DEFAULT_SIZE, library, (ObjectGroup((0,), {}),))


def framing_camera(mesh, direction, fovy=FRAMING_FOVY):
    """A perspective camera looking at the mesh's bounding-box centre from `direction`, its bounding sphere
    filling most of the view's height; near and far keep the whole sphere in view."""
    centre = mesh.bounds.mean(axis=0)
    radius = float(np.max(np.linalg.norm(mesh.positions - centre, axis=1), initial=0.0)) or 1.0
    distance = FRAMING_MARGIN * radius / math.sin(math.radians(fovy) / 2.0)
    direction = np.asarray(direction, dtype=np.float64)
    eye = centre + distance * direction / np.linalg.norm(direction)
    return raster.Camera.perspective(fovy=fovy, near=(distance - radius) * 0.5, far=(distance + radius) * 2.0,
                                     eye=eye, target=centre, up=(0.0, 1.0, 0.0))
