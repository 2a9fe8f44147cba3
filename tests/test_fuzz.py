"""Property tests over random triangle soups, cameras, materials and lights (Hypothesis).

  arbitrary arguments   any value, valid or not, for every public constructor and render:
                        only a documented RasterError comes out, and a render that starts
                        finishes with well-formed outputs
  the reference         coverage, object ids, colours and depth equal to tests/reference.py's
  closed fans           drawn one triangle at a time, no pixel is drawn twice, and together the
                        triangles draw exactly what the whole fan draws
  ranges                depth within [near, far]; every colour within what the lighting
                        contract can produce for its material and lights
  attributes and copies attributes of the camera, materials, lights, objects, scene and renderer
                        set after construction, valid or not: only a RasterError, and a refused
                        assignment changes nothing; a render then finishes well formed, and a
                        deep copy or pickle of the scene and renderer draws it bit-identically

CI runs the fast profile (FUZZ_EXAMPLES examples per test). A long campaign runs
the same tests with RASTER_FUZZ_EXAMPLES set, in parts of distinct seeds, with numpy's
RuntimeWarnings as errors (none may reach the user), e.g.
  RASTER_FUZZ_EXAMPLES=2000 python -m pytest -W error::RuntimeWarning --hypothesis-seed=1010 tests/test_fuzz.py
The campaigns run so far, seed by seed, and what each found, are logged in docs/fuzzing.md
(the site's Fuzzing log): add each new part there.
"""

import copy
import math
import os
import pickle

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, event, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import reference
from compare import compare_to_reference
from raster import Camera, CameraError, Light, Material, Mesh, RasterError, Renderer, Scene
from raster.model.camera import PARAMETERS, PROJECTIONS
from raster.model.light import SPACES
from raster.model.material import MODELS, SHADINGS
from tolerances import DEPTH_ATOL, DEPTH_RTOL, MAX_AMBIGUOUS_FRACTION, NORMAL_ATOL

FUZZ_EXAMPLES = int(os.environ.get("RASTER_FUZZ_EXAMPLES", "40"))
# CI's fast profile draws the same examples every run, so that a red build always reproduces;
# a campaign (RASTER_FUZZ_EXAMPLES set) explores new ones each time.
FUZZ = settings(max_examples=FUZZ_EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.too_slow],
                derandomize="RASTER_FUZZ_EXAMPLES" not in os.environ)


def unorm8(value):
    return np.floor(255.0 * np.clip(value, 0.0, 1.0) + 0.5)


# ---- valid scenes ----

unit_floats = st.floats(0.0, 1.0)
colours = st.tuples(unit_floats, unit_floats, unit_floats)


def vectors(low, high):
    return st.tuples(*[st.floats(low, high)] * 3)


@st.composite
def cameras(draw):
    """Cameras 3-8 from the origin looking near it, where `scenes` puts its soups.

    They keep every vertex within the guard band, so that the reference's exact triangles apply:
    a vertex at most 13 from the eye, in front of near >= 0.1, with fovy >= 30 degrees and at most
    72 rows, projects within 3.8 * 72 * 13 / 0.2 < 18,000 px of the viewport (the band reaches 32,768).
    """
    direction = np.array(draw(vectors(-1, 1)))
    assume(np.linalg.norm(direction) > 1e-3)
    eye = direction / np.linalg.norm(direction) * draw(st.floats(3.0, 8.0))
    target = draw(vectors(-1, 1))
    up = draw(vectors(-1, 1))
    try:
        if draw(st.booleans()):
            near = draw(st.floats(0.1, 2.0))
            return Camera.perspective(draw(st.floats(30.0, 150.0)), near, near * draw(st.floats(1.5, 100.0)), eye,
                                      target, up)
        half_width, half_height = draw(st.floats(0.5, 6.0)), draw(st.floats(0.5, 6.0))
        near = draw(st.floats(-5.0, 5.0))
        return Camera.orthographic(-half_width, half_width, -half_height, half_height, near,
                                   near + draw(st.floats(0.5, 30.0)), eye, target, up)
    except CameraError:  # up along the view direction: rare, and covered by test_validation
        assume(False)


@st.composite
def materials(draw):
    return Material(ambient=draw(colours), diffuse=draw(colours), specular=draw(colours),
                    shininess=draw(st.floats(0.5, 200.0)), shading=draw(st.sampled_from(SHADINGS)),
                    model=draw(st.sampled_from(MODELS)), double_sided=draw(st.booleans()))


@st.composite
def lights(draw):
    if draw(st.booleans()):
        direction = draw(vectors(-1, 1))
        assume(any(direction))
        position = (*direction, 0.0)
    else:
        position = (*draw(vectors(-6, 6)), 1.0)
    return Light(position, ambient=draw(colours), diffuse=draw(colours), specular=draw(colours),
                 attenuation=(draw(st.floats(0.1, 2.0)), draw(st.floats(0.0, 1.0)), draw(st.floats(0.0, 1.0))),
                 space=draw(st.sampled_from(("world", "camera"))))


@st.composite
def soups(draw):
    """A pool of up to 10 vertices and up to 12 faces indexing it: shared, repeated, degenerate and
    inconsistently wound faces all come up."""
    count = draw(st.integers(3, 10))
    # distinct coordinates, or Hypothesis's favourite values (0.0 everywhere) would make every face degenerate
    positions = draw(hnp.arrays(np.float64, (count, 3), elements=st.floats(-2.5, 2.5), unique=True))
    faces = draw(st.lists(st.tuples(*[st.integers(0, count - 1)] * 3), min_size=1, max_size=12))
    return positions, faces


@st.composite
def transforms(draw):
    """A rotation, a scale in [0.5, 2] per axis and a translation within 1: soup vertices stay within 10 of the origin."""
    a, b, c = draw(vectors(-math.pi, math.pi))
    rx = np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])
    ry = np.array([[math.cos(b), 0, math.sin(b)], [0, 1, 0], [-math.sin(b), 0, math.cos(b)]])
    rz = np.array([[math.cos(c), -math.sin(c), 0], [math.sin(c), math.cos(c), 0], [0, 0, 1]])
    m = np.eye(4)
    m[:3, :3] = rx @ ry @ rz @ np.diag(draw(vectors(0.5, 2.0)))
    m[:3, 3] = draw(vectors(-1, 1))
    return m


class ReproducibleScene(Scene):
    """A Scene whose repr is the code that builds it, so that a falsifying example can be run again."""

    def __repr__(self):
        lines = [f"scene = Scene(camera={self.camera!r}, lights={list(self.lights)!r}, "
                 f"background={self.background.tolist()!r})"]
        for item in self.objects:
            lines.append(f"scene.add(Mesh({item.mesh.positions.tolist()!r}, {item.mesh.faces.tolist()!r}), "
                         f"{item.material!r}, {item.transform.tolist()!r})")
        return "\n".join(lines)


@st.composite
def scenes(draw):
    scene = ReproducibleScene(camera=draw(cameras()), lights=draw(st.lists(lights(), max_size=3)),
                              background=draw(colours))
    for _ in range(draw(st.integers(1, 3))):
        positions, faces = draw(soups())
        scene.add(Mesh(positions, faces), draw(materials()), draw(st.none() | transforms()))
    return scene


sizes = st.tuples(st.integers(8, 72), st.integers(8, 72))


def needs_near_far_clipping(scene, width, height):
    """Whether any face has a corner outside the near or far plane (the reference then approximates its edges)."""
    for item, vertices in zip(scene.objects, reference.vertex_stage(scene, width, height)):
        z, w = vertices.clip[:, 2], vertices.clip[:, 3]
        if ((z < -w) | (z > w))[item.mesh.faces].any():
            return True
    return False


@pytest.mark.slow  # FUZZ_EXAMPLES scenes and their references: 2-3 s
@FUZZ
@given(scene=scenes(), size=sizes)
def test_random_scenes_match_the_reference(scene, size):
    width, height = size
    frame = Renderer(width, height).render(scene, aovs=("normals",))
    ref = reference.render(scene, width, height)
    if (ref.object_id >= 0).any():
        assume(ref.ambiguous.mean() <= MAX_AMBIGUOUS_FRACTION)
        event(f"compared {compare_to_reference(frame, ref) // 100 * 100}+ pixels")
    elif not needs_near_far_clipping(scene, width, height):
        event("nothing to draw")
        assert (frame.object_id == -1).all()


@pytest.mark.slow  # FUZZ_EXAMPLES scenes drawn: 2-3 s
@FUZZ
@given(scene=scenes(), size=sizes)
def test_depth_and_colours_stay_in_range(scene, size):
    width, height = size
    frame = Renderer(width, height).render(scene, aovs=("normals",))
    camera = scene.camera
    ids = frame.object_id
    assert ids.min() >= -1 and ids.max() < len(scene.objects)
    background = ids < 0
    assert (frame.color[background] == unorm8(scene.background)).all()
    assert (frame.depth[background] == 0).all() and (frame.normals[background] == 0).all()
    drawn = ~background
    depth = frame.depth[drawn]
    assert np.all(depth >= camera.near - DEPTH_RTOL * abs(camera.near) - DEPTH_ATOL)
    assert np.all(depth <= camera.far + DEPTH_RTOL * abs(camera.far) + DEPTH_ATOL)
    assert np.allclose(np.linalg.norm(frame.normals[drawn], axis=1), 1.0, atol=NORMAL_ATOL)
    ambient_light = sum((light.ambient for light in scene.lights), np.zeros(3))
    for o, item in enumerate(scene.objects):
        pixels = frame.color[ids == o].astype(int)
        if not len(pixels):
            continue
        m = item.material
        if m.shading in ("flat", "gouraud", "phong"):
            # f, l.n and s are each within [0, 1]
            low = m.ambient * ambient_light
            high = low + sum((m.diffuse * light.diffuse + m.specular * light.specular for light in scene.lights),
                             np.zeros(3))
            assert np.all(pixels >= unorm8(low) - 1) and np.all(pixels <= unorm8(high) + 1)
        elif m.shading == "unlit":
            assert (pixels == unorm8(m.diffuse)).all()
        elif m.shading == "depth":
            assert (pixels == pixels[:, :1]).all()  # grey: the window depth in every channel


@st.composite
def closed_fans(draw):
    """A fan of 3-12 triangles around a centre, its rim closed, in a random plane: (positions, faces)."""
    count = draw(st.integers(3, 12))
    # star-shaped: rim points in angular order, each gap under pi (weights within [1, 1.9] of each other),
    # each at its own radius, so consecutive triangles never overlap
    weights = np.array(draw(st.lists(st.floats(1.0, 1.9), min_size=count, max_size=count)))
    angles = draw(st.floats(0.0, 2 * math.pi)) + 2 * math.pi * np.concatenate([[0.0], np.cumsum(weights)[:-1]]) \
        / weights.sum()
    radii = draw(hnp.arrays(np.float64, count, elements=st.floats(0.2, 4.0)))
    rim = np.column_stack([radii * np.cos(angles), radii * np.sin(angles), np.zeros(count)])
    positions = np.vstack([(0.0, 0.0, 0.0), rim]) @ draw(transforms())[:3, :3].T + draw(vectors(-2, 2))
    k = np.arange(count)
    return positions, np.column_stack([np.zeros(count, dtype=int), 1 + k, 1 + (k + 1) % count])


@pytest.mark.slow  # FUZZ_EXAMPLES fans drawn: 2-3 s
@FUZZ
@given(fan=closed_fans(), camera=cameras(), size=sizes)
def test_a_closed_fan_draws_each_pixel_at_most_once(fan, camera, size):
    positions, faces = fan
    width, height = size
    renderer = Renderer(width, height)
    material = Material(shading="unlit", double_sided=True)

    def coverage(selected):
        scene = Scene(camera=camera)
        scene.add(Mesh(positions, selected), material)
        return renderer.render(scene).object_id == 0

    # seen edge-on, a fan folds onto a line and snapping may turn some of its triangles over, so that they
    # overlap: the property holds for a fan whose snapped triangles all face one way
    whole = Scene(camera=camera)
    whole.add(Mesh(positions, faces), material)
    facing = {triangle.back for triangle in reference.raster_triangles(whole, width, height)}
    assume(len(facing) <= 1)
    times = sum(coverage(faces[k:k + 1]).astype(int) for k in range(len(faces)))
    event("drawn" if times.any() else "off screen")
    assert times.max() <= 1, f"{int((times > 1).sum())} pixels drawn twice"
    assert np.array_equal(times == 1, coverage(faces))


# ---- arbitrary arguments ----

junk = st.one_of(st.none(), st.booleans(), st.text(max_size=3), st.integers(-2**70, 2**70),
                 st.sampled_from([10**400, -10**400, 10**5000]),  # Python integers beyond float64, and str()
                 st.floats(allow_nan=True, allow_infinity=True), st.lists(st.floats(-10, 10), max_size=5),
                 st.lists(st.integers(-3, 3), min_size=3, max_size=3))
wild_floats = st.one_of(st.floats(-10, 10), st.floats(allow_nan=True, allow_infinity=True),
                        st.sampled_from([0.0, -0.0, 5e-324, 1e-300, 1e30, -1e30, 3e30, 1e200]))


def maybe(draw, valid):
    """Usually a valid value, one time in 30 junk, so that many examples get as far as a render."""
    # Hypothesis favours the ends of a range, so the junk is picked by a value in its middle
    return draw(junk if draw(st.integers(0, 29)) == 13 else valid)


@st.composite
def arbitrary_calls(draw):
    """Thunks that build a scene from possibly invalid arguments; each step may raise."""
    columns = draw(st.sampled_from([3] * 29 + [2, 4]))
    rows = draw(st.integers(0, 8))
    positions = draw(hnp.arrays(np.float64, (rows, columns), elements=st.floats(-10, 10)))
    normals = draw(st.none() | st.none() | hnp.arrays(np.float64, (rows, columns), elements=st.floats(-1, 1)))
    for array in (positions, normals):
        # one time in four, one wild value (NaN, inf, huge, tiny) somewhere
        if array is not None and array.size and draw(st.integers(0, 3)) == 2:
            array.flat[draw(st.integers(0, array.size - 1))] = draw(wild_floats)
    face_dtype = draw(st.sampled_from([np.int64, np.int32, np.uint64, np.float64, np.int8]))
    valid_index = st.integers(0, max(rows - 1, 0))
    any_index = st.integers(-1 if face_dtype != np.uint64 else 0, rows + 1)
    face_elements = st.integers(0, 99).flatmap(lambda k: any_index if k == 37 else valid_index)
    faces = draw(hnp.arrays(face_dtype, (draw(st.integers(0, 8)), draw(st.sampled_from([3] * 29 + [2]))),
                            elements=face_elements))
    material = {key: maybe(draw, valid) for key, valid in [
        ("ambient", colours), ("diffuse", colours), ("specular", colours),
        ("shininess", st.floats(1e-3, 1e6) | wild_floats), ("shading", st.sampled_from(SHADINGS)),
        ("model", st.sampled_from(MODELS)), ("double_sided", st.booleans())] if draw(st.booleans())}
    light = {key: maybe(draw, valid) for key, valid in [
        ("position", st.tuples(wild_floats, wild_floats, wild_floats, st.sampled_from([0.0, 1.0]))),
        ("diffuse", colours), ("attenuation", st.tuples(wild_floats, unit_floats, unit_floats)),
        ("space", st.sampled_from(("world", "camera")))] if draw(st.booleans())}
    perspective = draw(st.booleans())
    camera = {key: maybe(draw, valid) for key, valid in [
        ("eye", st.tuples(wild_floats, wild_floats, wild_floats)), ("target", vectors(-1, 1)),
        ("up", vectors(-1, 1)), ("near", wild_floats), ("far", wild_floats)]
        + ([("fovy", st.floats(-10, 200))] if perspective else [("left", wild_floats), ("right", wild_floats)])
        if draw(st.booleans())}
    transform = draw(st.one_of(st.none(), transforms(), transforms(), hnp.arrays(np.float64, (4, 4),
                                                                                  elements=wild_floats)))
    size = (maybe(draw, st.integers(1, 48)), maybe(draw, st.integers(1, 48)))
    return dict(positions=positions, faces=faces, normals=normals, material=material, light=light,
                perspective=perspective, camera=camera, transform=transform, size=size)


@FUZZ
@given(call=arbitrary_calls())
def test_arbitrary_arguments_raise_only_documented_errors(call):
    try:
        mesh = Mesh(call["positions"], call["faces"], call["normals"])
        material = Material(**call["material"])
        light = Light(**call["light"])
        make = Camera.perspective if call["perspective"] else Camera.orthographic
        camera = make(**call["camera"])
        scene = Scene(camera=camera, lights=[light])
        scene.add(mesh, material, call["transform"])
        renderer = Renderer(*call["size"])
    except RasterError as error:
        event(f"refused: {type(error).__name__}")
        return
    try:
        frame = renderer.render(scene, aovs=("normals",))
    except RasterError as error:
        # the only error a render of valid parts may raise: coordinates beyond the transformed range
        assert "reach coordinates of" in str(error)
        event("refused at render")
        return
    event("rendered")
    check_frame(frame, renderer, scene)
    width, height = renderer.width, renderer.height
    assert frame.color.shape == (height, width, 3) and frame.color.dtype == np.uint8
    assert set(np.unique(frame.object_id)) <= {-1, 0}
    drawn = frame.object_id == 0
    assert np.all(np.isfinite(frame.depth)) and np.all(np.isfinite(frame.normals))
    assert np.allclose(np.linalg.norm(frame.normals[drawn], axis=1), 1.0, atol=NORMAL_ATOL)
    assert (frame.depth[~drawn] == 0).all()


# ---- attributes set after construction, and copies ----

def check_frame(frame, renderer, scene):
    """A finished render's outputs are well formed: shapes, ids, finite depth within [near, far], unit normals."""
    assert frame.color.shape == (renderer.height, renderer.width, 3) and frame.color.dtype == np.uint8
    assert frame.object_id.min() >= -1 and frame.object_id.max() < len(scene.objects)
    drawn = frame.object_id >= 0
    # within [near, far] as float32 rounds them (a near of 1e-207 to 0, a far beyond float32's range to inf)
    depth = frame.depth[drawn]
    with np.errstate(over="ignore", under="ignore"):
        near, far = np.float32(scene.camera.near), np.float32(scene.camera.far)
    assert np.all(depth >= near) and np.all(depth <= far)
    assert (frame.depth[~drawn] == 0).all()
    assert np.all(np.isfinite(frame.normals))
    assert np.allclose(np.linalg.norm(frame.normals[drawn], axis=1), 1.0, atol=NORMAL_ATOL)


@st.composite
def camera_params(draw):
    projection = draw(st.sampled_from(PROJECTIONS))
    keys = list(PARAMETERS[projection])
    if draw(st.integers(0, 9)) == 0:
        keys = keys[:-1]  # one missing
    return {key: draw(wild_floats) if draw(st.integers(0, 5)) == 0 else
            {"fovy": 45.0, "near": 0.5, "far": 20.0, "left": -1.0, "right": 1.0, "bottom": -1.0, "top": 1.0}[key]
            * draw(st.floats(0.5, 2.0)) for key in keys}


# For each kind of object a scene holds: its attributes and values for them, valid and not
ASSIGNMENTS = {
    "camera": [("eye", vectors(-10, 10)), ("target", vectors(-1, 1)), ("up", vectors(-1, 1)),
               ("aspect", st.none() | st.floats(-1, 4) | wild_floats), ("params", camera_params()),
               ("near", st.floats(-1, 5) | wild_floats), ("far", st.floats(0, 50) | wild_floats),
               ("projection", st.sampled_from(PROJECTIONS + ("fisheye",)))],
    "material": [("ambient", colours), ("diffuse", colours), ("specular", colours),
                 ("shininess", st.floats(1e-3, 1e6) | wild_floats), ("shading", st.sampled_from(SHADINGS)),
                 ("model", st.sampled_from(MODELS)), ("double_sided", st.booleans())],
    "light": [("position", st.tuples(wild_floats, wild_floats, wild_floats, st.sampled_from([0.0, 1.0]))),
              ("ambient", colours), ("diffuse", colours), ("specular", colours),
              ("attenuation", st.tuples(wild_floats, unit_floats, unit_floats)), ("space", st.sampled_from(SPACES)),
              ("shadows", st.booleans()), ("shadow_resolution", st.sampled_from([16, 32, 64, 48, 0])),
              ("shadow_softness", st.floats(0, 9) | wild_floats)],
    "object": [("transform", st.none() | transforms() | hnp.arrays(np.float64, (4, 4), elements=wild_floats)),
               ("material", materials()), ("mesh", soups().map(lambda soup: Mesh(*soup)))],
    "scene": [("background", colours), ("lights", st.lists(lights(), max_size=2)), ("camera", cameras())],
    "renderer": [("width", st.integers(1, 48)), ("height", st.integers(1, 48)), ("samples", st.sampled_from([1, 4])),
                 ("alpha", st.booleans()), ("color_space", st.sampled_from(["linear", "srgb"]))],
}


@st.composite
def assignments(draw):
    """(kind, index of the object of that kind, attribute, value) to set after construction, 1 to 6 of them."""
    result = []
    for _ in range(draw(st.integers(1, 6))):
        kind = draw(st.sampled_from(sorted(ASSIGNMENTS)))
        attribute, valid = draw(st.sampled_from(ASSIGNMENTS[kind]))
        result.append((kind, draw(st.integers(0, 2)), attribute, maybe(draw, valid)))
    return result


def targets(kind, scene, renderer):
    """The objects of `kind` in a scene and its renderer."""
    return {"camera": [scene.camera], "material": [o.material for o in scene.objects],
            "light": list(scene.lights), "object": list(scene.objects), "scene": [scene],
            "renderer": [renderer]}[kind]


COPIES = (copy.deepcopy, lambda value: pickle.loads(pickle.dumps(value)))


@pytest.mark.slow  # FUZZ_EXAMPLES scenes drawn twice and more: 2-3 s
@FUZZ
@given(scene=scenes(), size=sizes, changes=assignments(), how=st.sampled_from(COPIES))
def test_attributes_set_later_are_checked_atomically_and_copies_draw_the_same(scene, size, changes, how):
    renderer = Renderer(*size)
    for kind, index, attribute, value in changes:
        found = targets(kind, scene, renderer)
        if not found:
            continue
        target = found[index % len(found)]
        before = pickle.dumps(target)  # the state as a copy would rebuild it
        try:
            setattr(target, attribute, value)
        except RasterError as error:
            event(f"refused: {kind}.{attribute}: {type(error).__name__}")
            assert pickle.dumps(target) == before, f"{kind}.{attribute} = {value!r} was refused but changed it"
        else:
            event(f"accepted: {kind}.{attribute}")
    try:
        frame = renderer.render(scene, aovs=("normals",))
    except RasterError as error:
        # what a render of checked parts may still refuse: coordinates beyond the transformed range, and a
        # material's texture on a mesh without uv (both depend on parts set apart)
        assert "reach coordinates of" in str(error) or "has no uv" in str(error), error
        event("refused at render")
        return
    check_frame(frame, renderer, scene)
    duplicate, renderer_copy = how(scene), how(renderer)
    again = renderer_copy.render(duplicate, aovs=("normals",))
    for name in ("color", "depth", "object_id", "normals", "alpha"):
        assert np.array_equal(getattr(again, name), getattr(frame, name)), name
    copied = how(frame)
    assert all(np.array_equal(getattr(copied, name), getattr(frame, name)) for name in ("color", "depth", "object_id"))
