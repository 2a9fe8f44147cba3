"""Scenes: a camera, lights, a background and objects drawn in the order added.

`Scene` is where Python objects become the flat arrays the compiled stages
read; `pack_geometry` and `pack_frame` are that one boundary.

Packed geometry (cached per scene, rebuilt only when the list of meshes changes):
  positions      (V, 3) float64   object-space positions of every object's vertices
  normals        (V, 3) float64   object-space unit normals
  faces          (F, 3) int32     indices into positions (already offset per object)
  vertex_object  (V,)   int32     which object each vertex belongs to
  face_object    (F,)   int32     which object each face belongs to
Packed per frame:
  clip_from_object   (O, 4, 4) float64
  view_from_object   (O, 4, 4) float64
  normal_from_object (O, 3, 3) float64   inverse transpose of view_from_object's 3x3
  materials          (O, 10)   float64   k_a rgb, k_d rgb, k_s rgb, shininess
  object_modes       (O, 3)    int32     shading kernel id, reflection model id, double-sided
  lights             (L, 16)   float64   eye-space position xyzw (a directional light's xyz normalised),
                                         I_a rgb, I_d rgb, I_s rgb, attenuation abc
  ambient            (O, 3)    float64   k_a * sum over lights of I_a
  products           (O, L, 6) float64   k_d * I_d and k_s * I_s per object and light
"""

import warnings

import numpy as np

from .asset import AssetPart, load_asset
from .camera import Camera, unit
from .errors import RasterError, RasterTypeError, RasterValueError
from .light import Light
from .material import Material
from .mesh import DEFAULT_CREASE_ANGLE, MAX_ELEMENTS, MAX_FACES, Mesh
from .shading import kernel_id, model_id
from .validate import MAX_TRANSFORMED, MAX_VALUE, matrix4, rgb

# A transform's 3x3 must be invertible well enough for its inverse transpose to
# carry the normals: condition number and scale (largest singular value) bounds.
MAX_CONDITION = 1e12
SCALE_RANGE = (1.0 / MAX_VALUE, MAX_VALUE)


class SceneObject:
    """One drawn instance: a mesh, its material and its `world_from_object` transform, each checked when set."""

    def __init__(self, mesh, material, transform):
        self.mesh = mesh
        self.material = material
        self.transform = transform

    @property
    def mesh(self):
        return self._mesh

    @mesh.setter
    def mesh(self, value):
        if not isinstance(value, Mesh):
            raise RasterTypeError(f"Scene object mesh must be a raster.Mesh; got {type(value).__name__}")
        self._mesh = value

    @property
    def material(self):
        return self._material

    @material.setter
    def material(self, value):
        if not isinstance(value, Material):
            raise RasterTypeError(f"Scene object material must be a raster.Material; got {type(value).__name__}")
        self._material = value

    @property
    def transform(self):
        return self._transform

    @transform.setter
    def transform(self, value):
        world_from_object = np.eye(4) if value is None else matrix4("transform", value, RasterValueError)
        if not np.array_equal(world_from_object[3], (0.0, 0.0, 0.0, 1.0)):
            raise RasterValueError(f"transform must be affine (last row 0, 0, 0, 1); got {world_from_object[3].tolist()}")
        singular = np.linalg.svd(world_from_object[:3, :3], compute_uv=False)
        largest, smallest = singular[0], singular[2]
        if not (smallest > 0 and largest / smallest <= MAX_CONDITION
                and SCALE_RANGE[0] <= largest <= SCALE_RANGE[1]):
            raise RasterValueError(
                f"transform's upper 3x3 must be invertible, with a condition number at most {MAX_CONDITION:g} "
                f"and a scale in [{SCALE_RANGE[0]:g}, {SCALE_RANGE[1]:g}], so that normals can be transformed "
                f"(a scale of 0 flattens the object); its singular values are {singular.tolist()}")
        world_from_object.flags.writeable = False
        self._transform = world_from_object


class Scene:
    """What to draw: a camera, lights, a background colour and objects (see `add`)."""

    def __init__(self, camera=None, lights=(), background=(0.0, 0.0, 0.0)):
        self.camera = Camera.perspective() if camera is None else camera
        self.lights = lights
        self.background = background
        self._objects = []
        self._faces = self._vertices = 0
        self._geometry = None
        self._geometry_key = None

    @property
    def camera(self):
        return self._camera

    @camera.setter
    def camera(self, value):
        if not isinstance(value, Camera):
            raise RasterTypeError(f"Scene camera must be a raster.Camera; got {type(value).__name__}")
        self._camera = value

    @property
    def lights(self):
        """The lights (a tuple: assign a new sequence to change them, so that each is checked)."""
        return self._lights

    @lights.setter
    def lights(self, value):
        try:
            value = tuple(value)
        except TypeError:
            raise RasterTypeError(f"Scene lights must be a sequence of raster.Light; got {type(value).__name__}") \
                from None
        for i, light in enumerate(value):
            if not isinstance(light, Light):
                raise RasterTypeError(f"Scene lights[{i}] must be a raster.Light; got {type(light).__name__}")
        self._lights = value

    @property
    def background(self):
        return self._background

    @background.setter
    def background(self, value):
        self._background = rgb("Scene background", value, RasterValueError)

    def add(self, mesh, material=None, transform=None):
        """Add `mesh` drawn with `material` placed by the 4x4 `transform` (world_from_object).

        mesh: a raster.Mesh, or a trimesh.Trimesh (converted by Mesh.from_trimesh, with
        its uv, colours and material; for a file or trimesh.Scene of several parts use
        add_asset). material=None takes the mesh file's material if it had one, else
        `Material()`. Returns the object's index, the value `Frame.object_id` reports
        for its pixels.
        """
        if not isinstance(mesh, Mesh):
            if type(mesh).__module__.split(".")[0] != "trimesh":
                raise RasterTypeError(f"Scene.add mesh must be a raster.Mesh or a trimesh.Trimesh; "
                                      f"got {type(mesh).__name__}")
            mesh = Mesh.from_trimesh(mesh)
        if material is None:
            material = mesh.material if mesh.material is not None else Material()
        if not isinstance(material, Material):
            raise RasterTypeError(f"Scene.add material must be a raster.Material; got {type(material).__name__}")
        if material.diffuse_texture is not None and mesh.uv is None:
            raise RasterValueError(f"Scene.add: the material has a diffuse_texture, but the mesh {mesh!r} has no "
                                   f"uv (texture coordinates) to sample it by")
        if material.diffuse_texture is not None or mesh.colors is not None:
            # Until the renderer's texture and vertex-colour kernels land, say what it leaves out.
            warnings.warn("Scene.add: textures and vertex colours are not drawn by this version of the renderer "
                          "yet; the object is drawn in its material's colours", stacklevel=2)
        self._faces += len(mesh.faces)
        self._vertices += len(mesh.positions)
        try:
            _check_counts("Scene.add", self._faces, self._vertices)
            self._objects.append(SceneObject(mesh, material, transform))
        except RasterError:
            self._faces -= len(mesh.faces)
            self._vertices -= len(mesh.positions)
            raise
        return len(self._objects) - 1

    def add_asset(self, asset, transform=None, *, normals="auto", crease_angle=DEFAULT_CREASE_ANGLE):
        """Add every part of an asset, each its own object; returns their indices (a list).

        asset: a mesh file path, a trimesh.Scene or trimesh.Trimesh (read by raster.load_asset
        with `normals` and `crease_angle`), or a list of raster.AssetPart as load_asset returns.
        Each part is placed by transform @ part.world_from_object (transform: world_from_asset,
        identity when None) in its own material. Either every part is added or, on an error,
        none is.
        """
        if isinstance(asset, AssetPart):
            parts = [asset]
        elif isinstance(asset, (list, tuple)):
            parts = asset
        else:
            parts = load_asset(asset, normals, crease_angle)
        for i, part in enumerate(parts):
            if not isinstance(part, AssetPart):
                raise RasterTypeError(f"Scene.add_asset parts[{i}] must be a raster.AssetPart; got "
                                      f"{type(part).__name__}")
        world_from_asset = np.eye(4) if transform is None else matrix4("transform", transform, RasterValueError)
        count, faces, vertices = len(self._objects), self._faces, self._vertices
        try:
            return [self.add(part.mesh, part.material, world_from_asset @ part.world_from_object) for part in parts]
        except RasterError:
            del self._objects[count:]
            self._faces, self._vertices = faces, vertices
            raise

    @property
    def objects(self):
        """The objects in the order added (a tuple: add them with `add`)."""
        return tuple(self._objects)

    @property
    def triangle_count(self):
        return sum(len(o.mesh.faces) for o in self.objects)

    def pack_geometry(self):
        """The scene's meshes concatenated into flat arrays (see the module docstring); cached."""
        key = tuple(id(o.mesh) for o in self.objects)
        if self._geometry_key != key:
            meshes = [o.mesh for o in self.objects]
            # again, with the meshes as they are now: an object's mesh may have been replaced since `add`
            _check_counts("Scene", sum(len(m.faces) for m in meshes), sum(len(m.positions) for m in meshes))
            vertex_counts = np.array([len(m.positions) for m in meshes], dtype=np.int64)
            face_counts = np.array([len(m.faces) for m in meshes], dtype=np.int64)
            vertex_start = np.concatenate([[0], np.cumsum(vertex_counts)])
            objects = np.arange(len(meshes), dtype=np.int32)
            self._geometry = dict(
                positions=np.concatenate([m.positions for m in meshes] + [np.zeros((0, 3))]),
                normals=np.concatenate([m.normals for m in meshes] + [np.zeros((0, 3))]),
                faces=np.concatenate([m.faces + np.int32(s) for m, s in zip(meshes, vertex_start)]
                                     + [np.zeros((0, 3), np.int32)]).astype(np.int32, copy=False),
                vertex_object=np.repeat(objects, vertex_counts),
                face_object=np.repeat(objects, face_counts),
            )
            self._geometry_key = key
        return self._geometry

    def pack_frame(self, width, height):
        """Per-frame matrices, materials and eye-space lights (see the module docstring)."""
        view_from_world = self.camera.view_from_world
        clip_from_view = self.camera.clip_from_view(width, height)
        count = len(self.objects)
        world_from_object = np.array([o.transform for o in self.objects]).reshape(count, 4, 4)
        view_from_object = view_from_world @ world_from_object
        clip_from_object = clip_from_view @ view_from_object
        self._check_ranges(view_from_world, clip_from_view, view_from_object, clip_from_object)
        normal_from_object = np.transpose(np.linalg.inv(view_from_object[:, :3, :3]), (0, 2, 1))
        materials = np.zeros((count, 10))
        modes = np.zeros((count, 3), dtype=np.int32)
        for i, o in enumerate(self.objects):
            m = o.material
            materials[i] = (*m.ambient, *m.diffuse, *m.specular, m.shininess)
            modes[i] = (kernel_id(m.shading), model_id(m.model), int(m.double_sided))
        lights = np.zeros((len(self.lights), 16))
        for i, light in enumerate(self.lights):
            position = light.position if light.space == "camera" else view_from_world @ light.position
            if light.directional:
                position = np.append(unit(position[:3]), 0.0)
            lights[i] = (*position, *light.ambient, *light.diffuse, *light.specular, *light.attenuation)
        ambient = materials[:, 0:3] * lights[:, 4:7].sum(axis=0)
        products = np.concatenate([materials[:, None, 3:6] * lights[None, :, 7:10],
                                   materials[:, None, 6:9] * lights[None, :, 10:13]], axis=2)
        return dict(clip_from_object=clip_from_object, view_from_object=view_from_object,
                    normal_from_object=normal_from_object, materials=materials, object_modes=modes,
                    lights=lights, ambient=ambient, products=np.ascontiguousarray(products))

    def _check_ranges(self, view_from_world, clip_from_view, view_from_object, clip_from_object):
        """Refuse a frame whose eye- or clip-space coordinates could exceed MAX_TRANSFORMED.

        The bound for each object is exact arithmetic on its matrices and the
        largest position component of its mesh, so it holds for every vertex.
        """
        if not (np.all(np.isfinite(view_from_world)) and np.all(np.isfinite(clip_from_view))):
            raise RasterValueError(f"Scene camera: its view or projection matrix is not finite; the camera is "
                                   f"{self.camera!r}")
        extent = np.array([max(o.mesh.extent, 1.0) for o in self.objects]).reshape(-1, 1)
        for space, matrices in (("eye", view_from_object[:, :3]), ("clip", clip_from_object)):
            reach = (np.abs(matrices[:, :, :3]).sum(axis=2) * extent + np.abs(matrices[:, :, 3])).max(axis=1,
                                                                                                       initial=0.0)
            far = np.flatnonzero(~(reach <= MAX_TRANSFORMED))
            if len(far):
                o = int(far[0])
                raise RasterValueError(
                    f"Scene object {o}: its mesh (positions up to {self.objects[o].mesh.extent:g}), transform and "
                    f"the camera reach coordinates of {reach[o]:g} in {space} space; at most {MAX_TRANSFORMED:g} "
                    f"are supported (scale the scene or the camera's range down)")


def _check_counts(where, faces, vertices):
    if faces > MAX_FACES or vertices > MAX_ELEMENTS:
        raise RasterValueError(f"{where}: the scene would hold {faces} faces and {vertices} vertices; at most "
                               f"{MAX_FACES} faces and {MAX_ELEMENTS} vertices are supported")
