"""What `raster view INPUT` opens: a scene file, a mesh file or a primitive, as a Template.

`open_input(text)` returns a Template: the raster.Scene to start every browser
tab from, one MeshSource per object (how its mesh was made, so the viewer can
rebuild it with other parameters and a saved scene file can name it), the
input's own image size, and a name for saved files. `template_from_scene`
makes one from a Scene built in Python (its meshes cannot be rebuilt or named
in a scene file).

  scene file (.toml)  raster.load_scene; the objects' mesh tables are read again for their sources
  mesh file           raster.load_mesh, a grey material, a key and a camera-space fill light
  primitive name      a function of raster.primitives ("sphere" is tetra_sphere, the lecture's),
                      with the lecture's material and camera-space light (ShadedSphere2)

Mesh files and primitives get a perspective camera framing their bounding
sphere. Meshes are built in MeshLibrary, which caches them: every tab showing
the same mesh shares its (read-only) arrays.
"""

import inspect
import math
import os
import threading
import tomllib
from dataclasses import dataclass

import numpy as np

import raster
from raster.io.inputs import read_input
from raster.pipeline.limits import MAX_SCENE_FILE_BYTES
from raster.io.scenefile import PRIMITIVES

SCENE_SUFFIX = ".toml"
DEFAULT_SIZE = (800, 600)
FRAMING_FOVY = 30.0  # degrees
FRAMING_MARGIN = 1.3  # the eye this much farther than where the bounding sphere would touch the view's edges
FILE_NORMALS = ("vertex", "face")  # load_mesh's normals
SPHERE = "sphere"  # `raster view sphere`: the lecture's tetrahedron sphere
# The lecture's ShadedSphere material and light (shading-lecture.txt, Angel's ShadedSphere examples)
LECTURE_MATERIAL = dict(ambient=(1.0, 0.0, 1.0), diffuse=(1.0, 0.8, 0.0), specular=(1.0, 1.0, 1.0), shininess=20.0,
                        shading="phong")
LECTURE_LIGHT = dict(position=(1.0, 1.0, 1.0, 0.0), ambient=(0.2, 0.2, 0.2), diffuse=(1.0, 1.0, 1.0),
                     specular=(1.0, 1.0, 1.0), space="camera")


@dataclass(frozen=True)
class MeshSource:
    """How an object's mesh was made: kind "primitive" (name = the function), "file" (name = its absolute
    path, arguments = its normals) or "python" (built in code; name = the mesh's name)."""
    kind: str
    name: str
    arguments: tuple = ()  # sorted (keyword, value) pairs

    @classmethod
    def primitive(cls, name, arguments):
        """A primitive with every keyword argument given (defaults filled in), so equal meshes compare equal."""
        parameters = inspect.signature(PRIMITIVES[name]).parameters
        full = {key: p.default for key, p in parameters.items()} | dict(arguments)
        return cls("primitive", name, tuple(sorted((k, tuple(v) if isinstance(v, list) else v)
                                                   for k, v in full.items())))

    @classmethod
    def file(cls, path, normals="vertex"):
        return cls("file", os.path.abspath(path), (("normals", normals),))

    @property
    def options(self):
        return dict(self.arguments)

    def changed(self, **changes):
        return MeshSource(self.kind, self.name, tuple(sorted((self.options | changes).items())))

    def editable(self):
        """The parameters the viewer offers for this mesh: {name: current value}."""
        if self.kind == "python":
            return {}
        return {k: v for k, v in self.options.items() if k in ("subdivisions", "normals")}

    def normal_modes(self):
        """The normals this mesh can be rebuilt with."""
        if self.kind == "file":
            return FILE_NORMALS
        if "normals" in self.options:
            return tuple(raster.primitives.SPHERE_NORMALS)
        return ()

    def build(self):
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
        if mesh is None:
            mesh = source.build()
            with self._lock:
                mesh = self._meshes.setdefault(source, mesh)
        return mesh


@dataclass
class Template:
    """What every tab starts from (see the module docstring)."""
    name: str
    scene: raster.Scene
    sources: tuple
    width: int
    height: int
    library: MeshLibrary


def open_input(text):
    """The Template for INPUT (a scene file, a mesh file or a primitive name); raises a RasterError."""
    if os.path.isdir(text):
        raise raster.RasterValueError(f"{text} is a folder; give a scene file, a mesh file or a primitive")
    if os.path.exists(text):
        if text.lower().endswith(SCENE_SUFFIX):
            return _scene_file(text)
        return _mesh_file(text)
    name = "tetra_sphere" if text == SPHERE else text
    if name in PRIMITIVES:
        return _primitive(name, text)
    raise raster.RasterValueError(f"{text}: no such file, and not a primitive; give a scene file (.toml), a mesh "
                                  f"file or one of {SPHERE}, {', '.join(PRIMITIVES)}")


def template_from_scene(scene, width=DEFAULT_SIZE[0], height=DEFAULT_SIZE[1], name="scene"):
    """A Template showing a Scene built in Python (its meshes can be shown, not rebuilt or saved)."""
    sources = tuple(MeshSource("python", o.mesh.name or f"mesh {i}") for i, o in enumerate(scene.objects))
    return Template(name, scene, sources, width, height, MeshLibrary())


def _scene_file(path):
    scene, width, height = raster.load_scene(path)
    # load_scene has checked the file; its object tables are read again (as a regular file, bounded, as
    # load_scene reads it) only for how each mesh was made.
    document = tomllib.loads(read_input(path, "a scene file", MAX_SCENE_FILE_BYTES).decode("utf-8"))
    folder = os.path.dirname(os.path.abspath(path))
    library, sources = MeshLibrary(), []
    for spec, placed in zip(document.get("objects", []), scene.objects):
        spec = spec["mesh"]
        spec = {"path": spec} if isinstance(spec, str) else dict(spec)
        if "path" in spec:
            source = MeshSource.file(os.path.join(folder, spec["path"]), spec.get("normals", "vertex"))
        else:
            source = MeshSource.primitive(spec.pop("primitive"), spec)
        library.add(source, placed.mesh)
        sources.append(source)
    return Template(os.path.splitext(os.path.basename(path))[0], scene, tuple(sources), width, height, library)


def _mesh_file(path):
    source = MeshSource.file(path)
    mesh = raster.load_mesh(path)
    base = mesh.material or raster.Material(ambient=(0.2, 0.2, 0.2), diffuse=(0.75, 0.75, 0.75),
                                            specular=(0.25, 0.25, 0.25), shininess=32.0)
    # double-sided: meshes from files are often open or inconsistently wound
    material = raster.Material(ambient=base.ambient, diffuse=base.diffuse, specular=base.specular,
                               shininess=base.shininess, double_sided=True)
    direction = np.array([0.5, 0.35, 1.0])  # a three-quarter view from above
    camera = framing_camera(mesh, direction)
    right = np.cross(camera.up, direction / np.linalg.norm(direction))
    key = raster.Light(position=(*(direction / np.linalg.norm(direction) + 0.9 * camera.up - 0.6 * right), 0.0),
                       ambient=(0.15, 0.15, 0.15), diffuse=(0.85, 0.85, 0.85), specular=(0.6, 0.6, 0.6))
    fill = raster.Light(position=(0.5, -0.2, 1.0, 0.0), diffuse=(0.35, 0.35, 0.35), specular=(0.0, 0.0, 0.0),
                        space="camera")
    scene = raster.Scene(camera=camera, lights=[key, fill], background=(1.0, 1.0, 1.0))
    scene.add(mesh, material)
    library = MeshLibrary()
    library.add(source, mesh)
    return Template(os.path.splitext(os.path.basename(path))[0], scene, (source,), *DEFAULT_SIZE, library)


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
    return Template(label, scene, (source,), *DEFAULT_SIZE, library)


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
