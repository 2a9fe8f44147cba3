"""Scenes: a camera, lights, a background and objects drawn in the order added.

`Scene` is where Python objects become the arrays the compiled stages read;
`pack_geometry` (a layout.Geometry, cached and rebuilt only when an object's
mesh changes) and `pack_frame` (a layout.FrameData: matrices, materials and
eye-space lights of one frame) are that one boundary. What they pack is
checked as packed: nothing reaches compiled code that was not validated in
the form it is in there. They pack from arrays the objects keep frozen
(validate.frozen), which nothing can change after their checks.
"""

import numpy as np

from .asset import AssetPart, load_asset
from .camera import Camera
from ..matrices import unit
from ..errors import CameraError, RasterError, RasterTypeError, RasterValueError
from ..pipeline.layout import FrameData, Geometry, Lights, Materials, Textures, Transforms
from .light import Light
from ..pipeline.light_kinds import KINDS, LIGHT_KINDS
from ..pipeline.limits import MAX_CONDITION, MAX_ELEMENTS, MAX_FACES, MAX_TRANSFORMED, MAX_VALUE, SCALE_RANGE
from .material import Material, PBRMaterial, texture_maps
from .mesh import DEFAULT_CREASE_ANGLE, Mesh
from ..pipeline.kernels import KERNELS, MODELS, MODULATED_KERNELS, PBR
from ..validate import Checked, checked, matrix4, rgb


# A material's texture slots as packed: column k of Scene._texture_ids, a field of layout.Materials each
TEXTURE_SLOTS = {"diffuse_texture": 0, "base_color_texture": 0, "metallic_roughness_texture": 1,
                 "occlusion_texture": 2, "emissive_texture": 3, "normal_texture": 4}


def _object_mesh(value):
    if not isinstance(value, Mesh):
        raise RasterTypeError(f"Scene object mesh must be a raster.Mesh; got {type(value).__name__}")
    return value


def _object_material(value):
    if not isinstance(value, (Material, PBRMaterial)):
        raise RasterTypeError(f"Scene object material must be a raster.Material or raster.PBRMaterial; got "
                              f"{type(value).__name__}")
    return value


def _object_name(value):
    if not isinstance(value, str):
        raise RasterTypeError(f"Scene object name must be a str; got {type(value).__name__}")
    return value


def _world_from_object(value):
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
    return world_from_object


class SceneObject(Checked):
    """One drawn instance: a mesh, its material, its `world_from_object` transform and its name (an asset
    part's, else the mesh's; "" for none), each checked when set."""

    mesh = checked("mesh", _object_mesh)
    material = checked("material", _object_material)
    transform = checked("transform", _world_from_object)
    name = checked("name", _object_name)

    def __init__(self, mesh, material, transform, name=""):
        self.mesh = mesh
        self.material = material
        self.transform = transform
        self.name = name


def _camera(value):
    if not isinstance(value, Camera):
        raise RasterTypeError(f"Scene camera must be a raster.Camera; got {type(value).__name__}")
    return value


def _lights(value):
    try:
        value = tuple(value)
    except TypeError:
        raise RasterTypeError(f"Scene lights must be a sequence of raster.Light; got {type(value).__name__}") \
            from None
    for i, light in enumerate(value):
        if not isinstance(light, Light):
            raise RasterTypeError(f"Scene lights[{i}] must be a raster.Light; got {type(light).__name__}")
    return value


def _restored_scene(cls, camera, lights, background, objects):
    """A copied or unpickled Scene: its parts added again, so that each is checked and nothing packed is kept."""
    scene = cls(camera, lights, background)
    for mesh, material, transform, *name in objects:  # a Scene pickled before objects had names: three
        scene.add(mesh, material, transform, *name)
    return scene


class Scene:
    """What to draw: a camera, lights, a background colour and objects drawn in the order added.

    Every attribute is checked when it is set, in the constructor or later; the Scene is also where
    the renderer packs Python objects into the arrays its compiled stages read (`pack_geometry`,
    `pack_frame`, `pack_textures`), checked again as packed.

    Parameters
    ----------
    camera : Camera, optional
        The camera; None is ``Camera.perspective()`` (from (0, 0, 3) looking at the origin). `frame`
        sets one that sees everything added.
    lights : sequence of Light
        The lights, kept as a tuple (assign a new sequence to change them).
    background : sequence of 3 float
        The background colour, linear RGB in [0, 1].

    Attributes
    ----------
    camera : Camera
        The camera.
    lights : tuple of Light
        The lights.
    background : numpy.ndarray
        (3,) float64, read-only.
    objects : tuple
        The objects added, each with its ``mesh``, ``material``, ``transform`` (world_from_object) and
        ``name``, which may be assigned (and are checked when they are).
    triangle_count : int
        Faces over every object.

    Raises
    ------
    RasterTypeError
        A camera that is not a Camera, a light that is not a Light.
    RasterValueError
        A background that is not three numbers in [0, 1].

    Examples
    --------
    >>> import numpy as np, raster
    >>> scene = raster.Scene(lights=[raster.Light(position=(0, 2, 2, 1), attenuation=(1, 0.1, 0))],
    ...                      background=(0.1, 0.1, 0.1))
    >>> scene.add(raster.primitives.box((2, 0.1, 2)))               # a floor
    0
    >>> scene.add(raster.primitives.icosphere(2), raster.Material(diffuse=(0.9, 0.2, 0.2)),
    ...           transform=np.array([[1, 0, 0, 0], [0, 1, 0, 1.05], [0, 0, 1, 0], [0, 0, 0, 1.0]]))
    1
    >>> len(scene.objects), scene.triangle_count
    (2, 332)
    >>> scene.objects[1].transform[:3, 3].tolist()
    [0.0, 1.05, 0.0]
    """

    def __init__(self, camera=None, lights=(), background=(0.0, 0.0, 0.0)):
        self.camera = Camera.perspective() if camera is None else camera
        self.lights = lights
        self.background = background
        self._objects = []
        self._faces = self._vertices = 0
        self._geometry = None
        self._packed_meshes = ()  # the meshes self._geometry was packed from, held so that none is freed
        self._packed_textured = False  # whether uv were packed: some material had a texture
        self._textures = None
        self._packed_textures = ()  # likewise for self._textures

    camera = checked("camera", _camera)
    lights = checked("lights", _lights, "The lights (a tuple: assign a new sequence to change them, so that each is "
                                        "checked).")
    background = checked("background", lambda value: rgb("Scene background", value, RasterValueError))

    def __reduce__(self):
        return _restored_scene, (type(self), self.camera, self.lights, self.background,
                                 [(o.mesh, o.material, o.transform, o.name) for o in self._objects])

    def add(self, mesh, material=None, transform=None, name=None):
        """Add `mesh` drawn with `material`, placed by the 4x4 `transform` (world_from_object).

        Parameters
        ----------
        mesh : Mesh or trimesh.Trimesh
            The mesh; a trimesh is converted by `Mesh.from_trimesh`, with its uv, colours and material.
            For a file or trimesh.Scene of several parts use `add_asset`.
        material : Material, optional
            None takes the mesh file's material if it had one, else ``Material()``.
        transform : array_like, optional
            (4, 4) world_from_object, affine, invertible (condition number at most 10^12, scale within
            [10^-30, 10^30]); None is the identity.
        name : str, optional
            What `raster info`, the viewer and a dataset's index call the object; None is the mesh's
            name ("" when it has none).

        Returns
        -------
        int
            The object's index: the value `Frame.object_id` holds for its pixels.

        Raises
        ------
        RasterTypeError
            `mesh` or `material` of the wrong class.
        RasterValueError
            A bad transform; a material with a diffuse texture on a mesh without uv; a scene beyond
            195,225,786 faces or 2^31 - 1 vertices.

        Examples
        --------
        >>> import numpy as np, raster
        >>> scene = raster.Scene()
        >>> scene.add(raster.primitives.tetra_sphere(2), transform=np.diag([1.0, 2.0, 1.0, 1.0]))
        0
        >>> scene.objects[0].material.shading       # Material() when none is given
        'phong'
        """
        if not isinstance(mesh, Mesh):
            if type(mesh).__module__.split(".")[0] != "trimesh":
                raise RasterTypeError(f"Scene.add mesh must be a raster.Mesh or a trimesh.Trimesh; "
                                      f"got {type(mesh).__name__}")
            mesh = Mesh.from_trimesh(mesh)
        if material is None:
            material = mesh.material if mesh.material is not None else Material()
        if not isinstance(material, (Material, PBRMaterial)):
            raise RasterTypeError(f"Scene.add material must be a raster.Material or raster.PBRMaterial; got "
                                  f"{type(material).__name__}")
        maps = texture_maps(material)
        if maps and mesh.uv is None:
            raise RasterValueError(f"Scene.add: the material has a {maps[0][0]}, but the mesh {mesh!r} has no "
                                   f"uv (texture coordinates) to sample it by")
        self._faces += len(mesh.faces)
        self._vertices += len(mesh.positions)
        try:
            _check_counts("Scene.add", self._faces, self._vertices)
            self._objects.append(SceneObject(mesh, material, transform, (mesh.name or "") if name is None else name))
        except RasterError:
            self._faces -= len(mesh.faces)
            self._vertices -= len(mesh.positions)
            raise
        return len(self._objects) - 1

    def add_asset(self, asset, transform=None, *, normals="auto", crease_angle=DEFAULT_CREASE_ANGLE):
        """Add every part of an asset, each its own object in its own material.

        Either every part is added or, on an error, none is.

        Parameters
        ----------
        asset : str, os.PathLike, trimesh.Scene, trimesh.Trimesh, AssetPart or list of AssetPart
            A mesh file, or a trimesh object (read by `load_asset` with `normals` and `crease_angle`),
            or the parts `load_asset` returned.
        transform : array_like, optional
            (4, 4) world_from_asset: each part is placed by ``transform @ part.world_from_object``;
            None is the identity.
        normals : {"auto", "vertex", "face"}
            How a file's normals are made (`load_asset`).
        crease_angle : float
            Degrees, for ``normals="auto"``.

        Returns
        -------
        list of int
            The objects' indices, one per part, in order.

        Raises
        ------
        MeshFileError
            A file that cannot be read (`load_asset`).
        RasterTypeError
            A list holding something other than AssetPart.
        RasterValueError
            As `add`.

        Examples
        --------
        >>> import trimesh, raster
        >>> assembly = trimesh.Scene([trimesh.creation.box(), trimesh.creation.icosphere()])
        >>> scene = raster.Scene()
        >>> scene.add_asset(assembly)
        [0, 1]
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
            return [self.add(part.mesh, part.material, world_from_asset @ part.world_from_object, part.name)
                    for part in parts]
        except RasterError:
            del self._objects[count:]
            self._faces, self._vertices = faces, vertices
            raise

    @property
    def objects(self):
        """The objects in the order added (a tuple: add them with `add`).

        Each has a ``mesh``, a ``material``, a ``transform`` (world_from_object) and a ``name`` (an asset
        part's, else the mesh's), which may be assigned and are checked when they are.
        """
        return tuple(self._objects)

    def frame(self, fovy=30.0, direction=(0.5, 0.35, 1.0), aspect=None, up=(0, 1, 0)):
        """Point the camera at everything added so far.

        The camera is `Camera.framing` of the objects' world-space vertices (each placed by its
        transform): a perspective camera looking at their bounding sphere from `direction`, close enough
        that the sphere touches the narrower sides of the view, near and far just around it.

        Parameters
        ----------
        fovy : float
            The vertical field of view in degrees, in (0, 180).
        direction : sequence of 3 float
            Where the eye is, seen from the sphere's centre; the default is a three-quarter view from
            the front, right and above.
        aspect : float, optional
            The width / height the view is fitted for; None uses each render's and fits a square or
            wider image (pass it for a portrait one).
        up : sequence of 3 float
            The camera's up direction.

        Returns
        -------
        Camera
            The camera, also set as `scene.camera`.

        Raises
        ------
        CameraError
            No vertices to frame, a vertex beyond 10^30, or a bad `fovy`, `direction` or `aspect`.

        Examples
        --------
        >>> import raster
        >>> scene = raster.Scene()
        >>> scene.add(raster.primitives.icosphere(1))
        0
        >>> camera = scene.frame(fovy=45.0, direction=(0, 0, 1))
        >>> camera.target.tolist(), bool(camera.eye[2] > 1)
        ([0.0, 0.0, 0.0], True)
        """
        points = [o.mesh.positions @ o.transform[:3, :3].T + o.transform[:3, 3] for o in self.objects]
        points = np.concatenate(points) if points else np.zeros((0, 3))
        if len(points) == 0:
            raise CameraError("Scene.frame: the scene has no vertices to frame; add objects first")
        far = np.flatnonzero(~(np.abs(points) <= MAX_VALUE).all(axis=1))
        if len(far):
            raise CameraError(f"Scene.frame: world-space vertex {points[far[0]].tolist()} is beyond the "
                              f"coordinate limit {MAX_VALUE:g} a camera can be placed in; scale the scene down")
        self.camera = Camera.framing(points, fovy=fovy, direction=direction, aspect=aspect, up=up)
        return self.camera

    @property
    def triangle_count(self):
        """The number of faces over every object."""
        return sum(len(o.mesh.faces) for o in self.objects)

    def pack_geometry(self):
        """The scene's meshes concatenated, as the compiled stages read them; cached until an object's mesh
        changes, or whether any material has a texture.

        Returns
        -------
        layout.Geometry
            Positions, normals, faces (offset per object), the object of each vertex and face, uv when
            some mesh has them and some material a texture, colours when some mesh has them
            (raster/pipeline/layout.py).

        Raises
        ------
        RasterValueError
            The meshes as they are now hold more than 195,225,786 faces or 2^31 - 1 vertices.
        """
        meshes = tuple(o.mesh for o in self.objects)
        # uv only for a scene that samples a texture: primitives and files carry uv that nothing else reads
        textured = any(texture_maps(o.material) for o in self.objects)
        if (self._geometry is None or len(meshes) != len(self._packed_meshes) or textured != self._packed_textured
                or any(a is not b for a, b in zip(meshes, self._packed_meshes))):
            # again, with the meshes as they are now: an object's mesh may have been replaced since `add`
            _check_counts("Scene", sum(len(m.faces) for m in meshes), sum(len(m.positions) for m in meshes))
            vertex_counts = np.array([len(m.positions) for m in meshes], dtype=np.int64)
            face_counts = np.array([len(m.faces) for m in meshes], dtype=np.int64)
            vertex_start = np.concatenate([[0], np.cumsum(vertex_counts)])
            objects = np.arange(len(meshes), dtype=np.int32)
            # uv and colours are packed only for a scene with some; a mesh without gets 0 and 1
            any_uv = textured and any(m.uv is not None for m in meshes)
            any_colors = any(m.colors is not None for m in meshes)
            self._geometry = Geometry(
                positions=np.concatenate([m.positions for m in meshes] + [np.zeros((0, 3))]),
                normals=np.concatenate([m.normals for m in meshes] + [np.zeros((0, 3))]),
                faces=np.concatenate([m.faces + np.int32(s) for m, s in zip(meshes, vertex_start)]
                                     + [np.zeros((0, 3), np.int32)]).astype(np.int32, copy=False),
                vertex_object=np.repeat(objects, vertex_counts),
                face_object=np.repeat(objects, face_counts),
                face_on_a_line=np.concatenate([_faces_on_a_line(m) for m in meshes] + [np.zeros(0, dtype=np.bool_)]),
                uv=np.concatenate([m.uv if m.uv is not None else np.zeros((len(m.positions), 2)) for m in meshes]
                                  + [np.zeros((0, 2))]) if any_uv else np.zeros((0, 2)),
                colors=np.concatenate([m.colors[:, :3] if m.colors is not None else np.ones((len(m.positions), 3))
                                       for m in meshes] + [np.zeros((0, 3))]) if any_colors else np.zeros((0, 3)),
            )
            self._packed_meshes, self._packed_textured = meshes, textured
        return self._geometry

    def pack_textures(self):
        """Every distinct diffuse texture of the objects' materials, packed; cached until the set of textures
        changes (a Texture never changes).

        Returns
        -------
        layout.Textures
            Every texture's mipmap levels concatenated (raster/model/texture.py's layout).
        """
        textures = self._distinct_textures()
        if self._textures is None or len(textures) != len(self._packed_textures) or any(
                a is not b for a, b in zip(textures, self._packed_textures)):
            offsets, texels, first, level_offset, level_shape = 0, [], [], [], []
            for texture in textures:
                first.append(len(level_shape))
                level_offset.extend(texture.level_offsets + offsets)
                level_shape.extend(texture.level_shape)
                texels.append(texture.texels)
                offsets += len(texture.texels)
            self._textures = Textures(
                texels=np.concatenate(texels + [np.zeros((0, 4), np.uint8)]),
                level_offset=np.array(level_offset, dtype=np.int64),
                level_shape=np.array(level_shape, dtype=np.int64).reshape(-1, 2),
                first_level=np.array(first, dtype=np.int64),
                levels=np.array([t.level_count for t in textures], dtype=np.int64),
                filter=np.array([t.filter_id for t in textures], dtype=np.int32),
                wrap=np.array([t.wrap_id for t in textures], dtype=np.int32))
            self._packed_textures = textures
        return self._textures

    def _distinct_textures(self):
        seen = {}
        for o in self.objects:
            for _, texture in texture_maps(o.material):
                seen.setdefault(id(texture), texture)
        return tuple(seen.values())

    def _texture_ids(self):
        """Each object's index in pack_textures of each map (TEXTURE_SLOTS, -1 for none), (O, 5) int32,
        checked against its mesh as it is now."""
        ids = {id(t): k for k, t in enumerate(self._distinct_textures())}
        result = np.full((len(self.objects), len(TEXTURE_SLOTS)), -1, dtype=np.int32)
        for i, o in enumerate(self.objects):
            _check_drawn(i, o.material)
            for slot, texture in texture_maps(o.material):
                if o.mesh.uv is None:
                    # the material or mesh may have changed since add: a kernel would read uv it does not have
                    raise RasterValueError(f"Scene object {i}: its material has a {slot}, but its mesh "
                                           f"{o.mesh!r} has no uv (texture coordinates) to sample it by")
                result[i, TEXTURE_SLOTS[slot]] = ids[id(texture)]
        return result

    def pack_frame(self, width, height):
        """This frame's matrices, materials and eye-space lights, as the compiled stages read them.

        Parameters
        ----------
        width, height : int
            The render's size, for the camera's projection.

        Returns
        -------
        layout.FrameData
            Transforms (clip_from_object, view_from_object, normal_from_object per object), Materials
            (names replaced by kernel and model ids, reflectances times the lights' intensities) and
            Lights (in eye space).

        Raises
        ------
        RasterValueError
            An object whose eye- or clip-space coordinates could exceed 10^60, or a textured material on
            a mesh without uv.
        """
        view_from_world = self.camera.view_from_world
        clip_from_view = self.camera.clip_from_view(width, height)
        count = len(self.objects)
        world_from_object = np.array([o.transform for o in self.objects]).reshape(count, 4, 4)
        with np.errstate(over="ignore", invalid="ignore"):  # inf and NaN products are refused by _check_ranges
            view_from_object = view_from_world @ world_from_object
            clip_from_object = clip_from_view @ view_from_object
        self._check_ranges(view_from_object, clip_from_object)
        normal_from_object = np.transpose(np.linalg.inv(view_from_object[:, :3, :3]), (0, 2, 1))
        lights = self.lights
        casts = np.array([light.shadows for light in lights], dtype=np.bool_)
        positions = np.zeros((len(lights), 3))
        for i, light in enumerate(lights):
            position = light.position if light.space == "camera" else view_from_world @ light.position
            # w = 0: a direction, packed unit length (light_kinds.py)
            positions[i] = unit(position[:3]) if KINDS[light.kind].w == 0.0 else position[:3]
        packed_lights = Lights(
            kind=np.array([LIGHT_KINDS[light.kind] for light in lights], dtype=np.int32),
            position=positions,
            ambient=np.array([light.ambient for light in lights]).reshape(-1, 3),
            diffuse=np.array([light.diffuse for light in lights]).reshape(-1, 3),
            specular=np.array([light.specular for light in lights]).reshape(-1, 3),
            attenuation=np.array([light.attenuation for light in lights]).reshape(-1, 3),
            # the shadow-casting lights are numbered in order, as shadows.ShadowCache packs their maps
            shadow=np.where(casts, np.cumsum(casts) - 1, -1).astype(np.int32),
        )
        materials = [o.material for o in self.objects]
        textures = self._texture_ids()
        pbr = np.array([isinstance(m, PBRMaterial) for m in materials], dtype=np.bool_)
        # a textured or vertex-coloured object is drawn by the modulated variant of its kernel
        kernels = [PBR if pbr[i] else MODULATED_KERNELS[m.shading]
                   if (textures[i, 0] >= 0 or o.mesh.colors is not None) and m.shading in MODULATED_KERNELS
                   else KERNELS[m.shading] for i, (o, m) in enumerate(zip(self.objects, materials))]
        # a PBRMaterial's rows: reflectances of 1, so that lit_ambient and lit_diffuse hold the lights' own
        # intensities, which its colour (per pixel, from factors and maps) multiplies in lighting.pbr_batch
        ones, zeros = (1.0, 1.0, 1.0), (0.0, 0.0, 0.0)
        ambient = np.array([ones if p else m.ambient for p, m in zip(pbr, materials)]).reshape(count, 3)
        diffuse = np.array([ones if p else m.diffuse for p, m in zip(pbr, materials)]).reshape(count, 3)
        specular = np.array([zeros if p else m.specular for p, m in zip(pbr, materials)]).reshape(count, 3)
        packed_materials = Materials(
            ambient=ambient, diffuse=diffuse, specular=specular,
            shininess=np.array([1.0 if p else m.shininess for p, m in zip(pbr, materials)], dtype=np.float64),
            kernel=np.array(kernels, dtype=np.int32),
            model=np.array([0 if p else MODELS[m.model] for p, m in zip(pbr, materials)], dtype=np.int32),
            double_sided=np.array([m.double_sided for m in materials], dtype=np.bool_),
            texture=np.ascontiguousarray(textures[:, 0]),
            lit_ambient=ambient * packed_lights.ambient.sum(axis=0),
            lit_diffuse=diffuse[:, None, :] * packed_lights.diffuse[None, :, :],
            lit_specular=specular[:, None, :] * packed_lights.specular[None, :, :],
            sampled=(textures >= 0).any(axis=1),
            base_color=np.array([m.base_color[:3] if p else zeros for p, m in zip(pbr, materials)]).reshape(count, 3),
            metallic=np.array([m.metallic if p else 0.0 for p, m in zip(pbr, materials)], dtype=np.float64),
            roughness=np.array([m.roughness if p else 0.0 for p, m in zip(pbr, materials)], dtype=np.float64),
            occlusion_strength=np.array([m.occlusion_strength if p else 0.0 for p, m in zip(pbr, materials)],
                                        dtype=np.float64),
            emissive=np.array([m.emissive * m.emissive_strength if p else zeros
                               for p, m in zip(pbr, materials)]).reshape(count, 3),
            metallic_roughness_texture=np.ascontiguousarray(textures[:, 1]),
            occlusion_texture=np.ascontiguousarray(textures[:, 2]),
            emissive_texture=np.ascontiguousarray(textures[:, 3]),
        )
        transforms = Transforms(clip_from_object=clip_from_object, view_from_object=view_from_object,
                                normal_from_object=normal_from_object)
        return FrameData(transforms, packed_materials, packed_lights)

    def _check_ranges(self, view_from_object, clip_from_object):
        """Refuse a frame whose eye- or clip-space coordinates could exceed MAX_TRANSFORMED (or are NaN).

        The bound for each object is exact arithmetic on its matrices and the
        largest position component of its mesh, so it holds for every vertex.
        """
        extent = np.array([max(o.mesh.extent, 1.0) for o in self.objects]).reshape(-1, 1)
        for space, matrices in (("eye", view_from_object[:, :3]), ("clip", clip_from_object)):
            with np.errstate(over="ignore", invalid="ignore"):
                reach = (np.abs(matrices[:, :, :3]).sum(axis=2) * extent + np.abs(matrices[:, :, 3])).max(
                    axis=1, initial=0.0)
            far = np.flatnonzero(~(reach <= MAX_TRANSFORMED))
            if len(far):
                o = int(far[0])
                raise RasterValueError(
                    f"Scene object {o}: its mesh (positions up to {self.objects[o].mesh.extent:g}), transform and "
                    f"the camera reach coordinates of {reach[o]:g} in {space} space; at most {MAX_TRANSFORMED:g} "
                    f"are supported (scale the scene or the camera's range down)")


def _check_drawn(i, material):
    """Refuse what a PBRMaterial holds that no kernel draws yet, rather than draw it as something else."""
    if isinstance(material, PBRMaterial):
        if material.normal_texture is not None:
            raise RasterValueError(f"Scene object {i}: its PBRMaterial has a normal_texture, which raster does not "
                                   f"draw yet; set it to None to draw the material without it")
        if material.alpha_mode != "opaque":
            raise RasterValueError(f"Scene object {i}: its PBRMaterial's alpha_mode is {material.alpha_mode!r}, "
                                   f"which raster does not draw yet; only 'opaque' is drawn")


def _faces_on_a_line(mesh):
    """clip.on_a_line of a mesh's faces, kept on the Mesh (whose arrays never change): found once."""
    from ..pipeline.clip import on_a_line  # the engine: loaded by the render that packs the scene

    cached = getattr(mesh, "_faces_on_a_line", None)
    if cached is None:
        cached = mesh._faces_on_a_line = on_a_line(mesh.positions, mesh.faces)
    return cached


def _check_counts(where, faces, vertices):
    if faces > MAX_FACES or vertices > MAX_ELEMENTS:
        raise RasterValueError(f"{where}: the scene would hold {faces} faces and {vertices} vertices; at most "
                               f"{MAX_FACES} faces and {MAX_ELEMENTS} vertices are supported")
