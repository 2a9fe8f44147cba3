"""Copies and pickles of every public object, and arrays that cannot be made writable again.

A validated object's arrays live in immutable memory (raster.validate.frozen): numpy refuses
`flags.writeable = True`, so nothing reaches the kernels that its check did not see. copy.copy,
copy.deepcopy and pickle build each object again through its checks, since unpickled arrays are
writable and a pickle may come from anywhere: a copy is frozen again, draws exactly as its
original, and a tampered payload is refused with the constructor's error.
"""

import copy
import pickle

import numpy as np
import pytest

import raster
from raster import (AssetPart, Camera, CameraError, Frame, Light, LightError, Material, MaterialError, Mesh,
                    MeshError, RasterTypeError, Renderer, Scene, Texture, TextureError)

COPIES = {"copy": copy.copy, "deepcopy": copy.deepcopy, "pickle": lambda o: pickle.loads(pickle.dumps(o))}


def textured_mesh():
    mesh = raster.primitives.uv_sphere(8, 12)
    colours = np.linspace(0.0, 1.0, 3 * len(mesh.positions)).reshape(-1, 3)
    uv = mesh.positions[:, :2] * 0.5 + 0.5
    return Mesh(mesh.positions, mesh.faces, mesh.normals, uv, colours, name="ball")


def texture():
    image = np.arange(5 * 7 * 3, dtype=np.uint8).reshape(5, 7, 3) * 2  # odd sizes: every mipmap path
    return Texture(image, filter="trilinear", wrap="mirror")


def scene():
    s = Scene(camera=Camera.perspective(40, 0.5, 20, eye=(0.5, 1, 4), aspect=1.25),
              lights=[Light((1, 2, 3, 1), ambient=(0.1, 0.1, 0.1), shadows=True, shadow_resolution=64),
                      Light(space="camera")], background=(0.1, 0.2, 0.3))
    s.add(textured_mesh(), Material(specular=(1, 1, 1), shininess=20, diffuse_texture=texture()),
          np.diag([1.0, 2.0, 1.0, 1.0]))
    s.add(raster.primitives.box((4, 0.2, 4)), Material(shading="gouraud"), np.array(
        [[1, 0, 0, 0], [0, 1, 0, -1.2], [0, 0, 1, 0], [0, 0, 0, 1]], dtype=float))
    return s


def arrays(value):
    """The state of a public object, as plain values with its arrays, for comparison (and its arrays)."""
    if isinstance(value, Mesh):
        return dict(positions=value.positions, faces=value.faces, normals=value.normals, uv=value.uv,
                    colors=value.colors, name=value.name)
    if isinstance(value, (Material, Light)):
        names = [n for n in dir(type(value)) if isinstance(getattr(type(value), n), property) and n != "kind"]
        state = {n: getattr(value, n) for n in names}
        if state.get("diffuse_texture") is not None:
            state["diffuse_texture"] = arrays(state["diffuse_texture"])
        return state
    if isinstance(value, Camera):
        return dict(projection=value.projection, params=dict(value.params), eye=value.eye, target=value.target,
                    up=value.up, aspect=value.aspect)
    if isinstance(value, Texture):
        return dict(texels=value.texels, level_offsets=value.level_offsets, level_shape=value.level_shape,
                    filter=value.filter, wrap=value.wrap, source=value.source)
    if isinstance(value, Scene):
        return dict(camera=arrays(value.camera), lights=[arrays(light) for light in value.lights],
                    background=value.background,
                    objects=[(arrays(o.mesh), arrays(o.material), o.transform) for o in value.objects])
    raise AssertionError(type(value))


def frozen_arrays(state):
    """Every array in a state from `arrays`, flattened."""
    if isinstance(state, np.ndarray):
        return [state]
    if isinstance(state, dict):
        state = list(state.values())
    if isinstance(state, (list, tuple)):
        return [a for v in state for a in frozen_arrays(v)]
    return []


def equal(a, b):
    if isinstance(a, np.ndarray):
        return isinstance(b, np.ndarray) and a.dtype == b.dtype and np.array_equal(a, b)
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(equal(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)):
        return len(a) == len(b) and all(equal(x, y) for x, y in zip(a, b))
    return a == b


def assert_frozen(state):
    found = frozen_arrays(state)
    assert found
    for array in found:
        assert not array.flags.writeable
        with pytest.raises(ValueError, match="cannot set WRITEABLE flag"):
            array.flags.writeable = True
        if array.size:
            with pytest.raises(ValueError, match="read-only"):
                array.flat[0] = array.flat[0]


OBJECTS = {"Mesh": textured_mesh, "Material": lambda: Material(diffuse=(0.1, 0.2, 0.3), shading="flat",
                                                                diffuse_texture=texture(), double_sided=True),
           "Light": lambda: Light((0, 1, 0, 0), specular=(0.5, 0.5, 0.5), shadows=True, shadow_softness=2.0),
           "Camera": lambda: Camera.frustum(-0.2, 0.1, -0.1, 0.15, 0.3, 30, eye=(1, 2, 3), up=(0, 0, 1)),
           "Texture": texture, "Scene": scene}


@pytest.mark.parametrize("how", COPIES)
@pytest.mark.parametrize("kind", OBJECTS)
def test_a_copy_equals_its_original_and_its_arrays_cannot_be_made_writable(kind, how):
    original = OBJECTS[kind]()
    duplicate = COPIES[how](original)
    assert type(duplicate) is type(original)
    assert equal(arrays(duplicate), arrays(original))
    assert_frozen(arrays(original))
    assert_frozen(arrays(duplicate))


def test_the_issues_example_a_copied_mesh_cannot_be_given_an_out_of_range_index():
    mesh = Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    for duplicate in (copy.deepcopy(mesh), pickle.loads(pickle.dumps(mesh)), mesh):
        with pytest.raises(ValueError, match="cannot set WRITEABLE flag"):
            duplicate.faces.flags.writeable = True
        with pytest.raises(ValueError, match="read-only"):
            duplicate.faces[0, 2] = 10**6
        assert duplicate.faces.tolist() == [[0, 1, 2]]
        # nor through the memory they are views of
        base = duplicate.faces.base
        while isinstance(base, np.ndarray):
            base = base.base
        assert isinstance(base, bytes)


@pytest.mark.parametrize("how", COPIES)
def test_copies_of_a_scene_and_a_renderer_draw_exactly_as_the_originals(how):
    original, renderer = scene(), Renderer(40, 32, samples=4, color_space="srgb")
    expected = renderer.render(original, aovs=("normals",))
    assert (expected.object_id == 0).sum() > 50 and (expected.object_id == 1).sum() > 50
    duplicate, renderer_copy = COPIES[how](original), COPIES[how](renderer)
    assert (renderer_copy.width, renderer_copy.height, renderer_copy.samples, renderer_copy.color_space,
            renderer_copy.alpha) == (40, 32, 4, "srgb", False)
    for frame in (renderer_copy.render(duplicate, aovs=("normals",)), renderer.render(duplicate, aovs=("normals",))):
        for name in ("color", "depth", "object_id", "normals", "alpha"):
            assert np.array_equal(getattr(frame, name), getattr(expected, name)), name


@pytest.mark.parametrize("how", COPIES)
def test_a_copied_frame_holds_the_same_images_and_keeps_them(how):
    renderer = Renderer(24, 16)
    frame = renderer.render(scene(), aovs=("normals",))
    duplicate = COPIES[how](frame)
    assert isinstance(duplicate, Frame) and (duplicate.width, duplicate.height) == (24, 16)
    images = {name: np.array(getattr(frame, name)) for name in ("color", "depth", "object_id", "normals", "alpha")}
    del frame
    renderer.render(Scene(background=(1, 0, 0)), aovs=("normals",))  # may reuse the original's arrays, never a deep copy's
    if how != "copy":
        for name, image in images.items():
            assert np.array_equal(getattr(duplicate, name), image), name


def test_an_asset_part_copies_its_mesh_and_material_through_their_checks():
    part = AssetPart(textured_mesh(), Material(), np.eye(4), "part")
    duplicate = pickle.loads(pickle.dumps(part))
    assert equal(arrays(duplicate.mesh), arrays(part.mesh)) and equal(arrays(duplicate.material),
                                                                       arrays(part.material))
    assert_frozen(arrays(duplicate.mesh))
    s = Scene()
    s.add(duplicate.mesh, duplicate.material, duplicate.world_from_object)
    assert_frozen(s.objects[0].transform)


def tampered(value, change):
    """What unpickling `value` gives after `change` edits its pickled arguments (a payload from anywhere)."""
    function, args = value.__reduce__()[:2]
    return function(*change(list(args)))


def test_a_tampered_pickle_is_refused_with_the_constructors_error():
    mesh = Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])

    def faces(args):
        args[1] = np.array([[0, 1, 99]])  # positions, faces, normals, uv, colors, material, name
        return args

    def positions(args):
        args[0] = np.array([[0, 0, 0], [1, 0, 0], [0, np.nan, 0]])
        return args

    def normals(args):
        args[2] = np.zeros((3, 3))
        return args

    with pytest.raises(MeshError, match=r"Mesh faces\[0\]\[2\] = 99 is out of range"):
        tampered(mesh, faces)
    with pytest.raises(MeshError, match=r"Mesh positions\[2\] must be finite"):
        tampered(mesh, positions)
    with pytest.raises(MeshError, match=r"Mesh normals\[0\] has zero length"):
        tampered(mesh, normals)

    def state(name, value):
        def change(args):
            args[1] = dict(args[1], **{name: value})  # (class, {attribute: value})
            return args
        return change

    with pytest.raises(MaterialError, match=r"Material.shininess must be > 0"):
        tampered(Material(), state("shininess", -1.0))
    with pytest.raises(LightError, match=r"Light.position w must be 0"):
        tampered(Light(), state("position", np.array([1.0, 1.0, 1.0, 0.5])))

    def camera(args):
        args[1] = dict(fovy=45.0, near=0.0, far=5e-324)  # projection, params, eye, target, up, aspect
        return args

    with pytest.raises(CameraError, match=r"Camera.perspective near must be > 0"):
        tampered(Camera.perspective(), camera)

    def image(args):
        args[0] = np.full((2, 2, 3), 2.0)  # image, filter, wrap, source
        return args

    with pytest.raises(TextureError, match=r"is out of range: float images must be finite and in \[0, 1\]"):
        tampered(texture(), image)

    def objects(args):
        args[4] = [(mesh, "not a material", None)]  # class, camera, lights, background, objects
        return args

    with pytest.raises(RasterTypeError, match=r"Scene.add material must be a raster.Material"):
        tampered(Scene(), objects)


def test_a_restored_mesh_keeps_unit_normals_exactly_and_normalises_others():
    mesh = raster.primitives.icosphere(3)
    restored = pickle.loads(pickle.dumps(mesh))
    assert np.array_equal(restored.normals, mesh.normals)

    def longer(args):
        args[2] = np.asarray(args[2]) * 3.0
        return args

    assert np.allclose(np.linalg.norm(tampered(mesh, longer).normals, axis=1), 1.0, atol=1e-12)
