"""The engine against the reference rasterizer on random and structured scenes.

compare_to_reference (compare.py) requires identical coverage and object ids
pixel for pixel, colours within 1/255 and close depth and normals wherever
both drew the same object.
"""

import math

import numpy as np
import pytest

import raster
import reference
from raster import primitives
from raster.pipeline.kernels import MODELS as MODEL_IDS, SHADINGS
from scenes import perspective_camera, pixel_camera

# Image sizes that are not multiples of the 64 px tile, one spanning several tiles
SIZES = [(97, 75), (160, 130)]
MODELS = tuple(MODEL_IDS)
# Triangle soups stay within this distance of the origin, so that with the
# cameras below and scenes.perspective_camera (eye 4 from the origin, near 0.5,
# far 20) nothing is clipped by near or far and the comparison can be exact.
SOUP_RADIUS = 2.2
MAX_SCALE = 1.3


def orthographic_camera():
    return raster.Camera.orthographic(-2.4, 2.4, -1.8, 1.8, 0.5, 20.0, eye=(0.3, -0.2, 4.0), target=(0, 0, 0),
                                      up=(0.1, 1, 0))


def mirrored_orthographic_camera():
    """left > right mirrors the image, turning counter-clockwise faces clockwise on screen (culled)."""
    return raster.Camera.orthographic(2.4, -2.4, -1.8, 1.8, 0.5, 20.0, eye=(0.3, -0.2, 4.0), target=(0, 0, 0),
                                      up=(0, 1, 0))


def wide_aspect_camera():
    """An explicit aspect that is not the image's, and an up vector not perpendicular to the view."""
    return raster.Camera.perspective(50.0, 0.5, 20.0, eye=(0.3, 0.4, 4.0), target=(0, 0, 0), up=(1, 1, 0.3),
                                     aspect=2.5)


CAMERAS = {"perspective": perspective_camera, "orthographic": orthographic_camera,
           "mirrored-orthographic": mirrored_orthographic_camera, "wide-aspect": wide_aspect_camera}


def rotation(axis, degrees):
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    a = math.radians(degrees)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    m = np.eye(4)
    m[:3, :3] = np.eye(3) + math.sin(a) * k + (1 - math.cos(a)) * k @ k
    return m


def scale(x, y, z):
    return np.diag([x, y, z, 1.0])


def translate(x, y, z):
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m


def random_soup(rng, count):
    """`count` independent triangles of mixed kinds, each with its own three vertices.

    Vertex normals are the face normal tilted by noise, so interpolated normals
    never come near zero length.
    """
    triangles = []
    for _ in range(count):
        kind = rng.choice(["large", "small", "sliver", "degenerate"], p=[0.45, 0.35, 0.15, 0.05])
        centre = rng.uniform(-1, 1, 3) * SOUP_RADIUS * 0.6
        if kind == "large":
            corners = centre + rng.normal(0, 0.8, (3, 3))
        elif kind == "small":
            corners = centre + rng.normal(0, 0.05, (3, 3))
        elif kind == "sliver":
            a, b = centre + rng.normal(0, 0.8, (2, 3))
            corners = np.array([a, b, a + rng.uniform(0.2, 0.8) * (b - a) + rng.normal(0, 0.01, 3)])
        else:
            a, b = centre + rng.normal(0, 0.5, (2, 3))
            corners = np.array([a, b, a + 0.5 * (b - a)]) if rng.random() < 0.5 else np.array([a, a, b])
        length = np.linalg.norm(corners, axis=1, keepdims=True)
        corners = np.where(length > SOUP_RADIUS, corners / length * SOUP_RADIUS, corners)
        triangles.append(corners)
    positions = np.concatenate(triangles)
    faces = np.arange(len(positions)).reshape(-1, 3)
    face_normal = reference.normalize(np.cross(positions[1::3] - positions[::3], positions[2::3] - positions[::3]))
    face_normal[np.linalg.norm(face_normal, axis=1) == 0] = (0, 0, 1)
    normals = np.repeat(face_normal, 3, axis=0) + rng.normal(0, 0.3, (len(positions), 3))
    return raster.Mesh(positions, faces, normals)


def random_material(rng, shading=None, model=None, double_sided=None):
    return raster.Material(ambient=rng.uniform(0, 0.5, 3), diffuse=rng.uniform(0, 1, 3),
                           specular=rng.uniform(0, 1, 3), shininess=float(rng.uniform(1, 80)),
                           shading=shading or str(rng.choice(SHADINGS)), model=model or str(rng.choice(MODELS)),
                           double_sided=bool(rng.random() < 0.4) if double_sided is None else double_sided)


def random_lights(rng):
    lights = []
    for _ in range(rng.integers(1, 4)):
        w = float(rng.integers(0, 2))
        xyz = rng.normal(0, 3, 3)
        if w == 0 and not xyz.any():
            xyz = np.ones(3)
        lights.append(raster.Light(position=(*xyz, w), ambient=rng.uniform(0, 0.3, 3),
                                   diffuse=rng.uniform(0, 0.8, 3), specular=rng.uniform(0, 0.8, 3),
                                   attenuation=(1.0, rng.uniform(0, 0.3), rng.uniform(0, 0.1)),
                                   space=str(rng.choice(["world", "camera"]))))
    return lights


def random_transform(rng):
    """Rotation about a random axis and a non-uniform (sometimes mirroring) scale within MAX_SCALE."""
    s = rng.uniform(0.7, MAX_SCALE, 3)
    if rng.random() < 0.25:
        s[rng.integers(3)] *= -1
    return rotation(rng.normal(size=3), rng.uniform(0, 360)) @ scale(*s)


@pytest.mark.parametrize("camera", sorted(CAMERAS))
@pytest.mark.parametrize("seed", range(4))
def test_random_soup_matches_reference(seed, camera, assert_matches_reference):
    """Three objects of 40 mixed triangles, random kernels, models, sidedness, lights and transforms."""
    rng = np.random.default_rng(seed)
    width, height = SIZES[seed % len(SIZES)]
    scene = raster.Scene(camera=CAMERAS[camera](), lights=random_lights(rng), background=rng.uniform(0, 1, 3))
    for _ in range(3):
        scene.add(random_soup(rng, 40), random_material(rng), random_transform(rng))
    frame = raster.Renderer(width, height).render(scene, aovs=("normals",))
    ref = reference.render(scene, width, height)
    assert not ref.clipped.any()
    compared = assert_matches_reference(frame, ref)
    assert compared > 0.2 * width * height


@pytest.mark.parametrize("width,height", [(1, 1), (1, 70), (65, 1), (2, 3), (64, 64), (129, 65)])
def test_odd_image_sizes_match_reference(width, height, assert_matches_reference):
    """Single rows and columns, tile-sized and one pixel past a tile: the edges of the tile grid."""
    rng = np.random.default_rng(width * 1000 + height)
    scene = raster.Scene(camera=perspective_camera(), lights=random_lights(rng))
    for _ in range(3):
        scene.add(random_soup(rng, 60), random_material(rng, double_sided=True), random_transform(rng))
    assert_matches_reference(raster.Renderer(width, height).render(scene, aovs=("normals",)),
                             reference.render(scene, width, height))


def structured_scene(camera, shading, model, double_sided=False, plane_tilt=80):
    """Closed meshes that interpenetrate, a plane behind them and a box, all drawn with one kernel.

    plane_tilt 80 turns the plane's front to the camera, -100 its back.
    """
    lights = [raster.Light((2, 3, 4, 1), ambient=(0.1, 0.1, 0.1), diffuse=(0.8, 0.7, 0.6), specular=(1, 1, 1),
                           attenuation=(1, 0.05, 0.01)),
              raster.Light((-1, 0.5, 1, 0), diffuse=(0.2, 0.3, 0.5), specular=(0.5, 0.5, 0.5), space="camera")]
    scene = raster.Scene(camera=camera, lights=lights, background=(0.2, 0.1, 0.05))

    def material(diffuse):
        return raster.Material(ambient=(0.2, 0.2, 0.2), diffuse=diffuse, specular=(0.7, 0.7, 0.7), shininess=25,
                               shading=shading, model=model, double_sided=double_sided)
    scene.add(primitives.icosphere(2), material((0.9, 0.2, 0.2)), translate(-0.5, 0, 0) @ scale(1, 0.8, 0.8))
    scene.add(primitives.torus(0.8, 0.3, 24, 12), material((0.2, 0.8, 0.3)),
              translate(0.4, 0.1, 0.2) @ rotation((1, 0, 0), 60))
    scene.add(primitives.plane((4, 3), (6, 5)), material((0.5, 0.5, 0.9)),
              translate(0, 0, -1.2) @ rotation((1, 0, 0), plane_tilt))
    scene.add(primitives.box((0.6, 0.6, 0.6)), material((0.9, 0.9, 0.2)),
              translate(0.9, -0.7, 0.5) @ rotation((1, 1, 0), 35))
    scene.add(primitives.uv_sphere(8, 12, normals="face"), material((0.6, 0.3, 0.8)),
              translate(-1.0, 0.8, 0.6) @ scale(0.4, 0.4, 0.4))
    return scene


def each_kernel_once(shading, model):
    """(shading, model) as a parameter, marked slow but for each kernel in the first model and the phong
    kernel in every model: the fast loop draws each kernel and each model once (they share lighting.py's
    light_terms), CI every pair."""
    fast = model == MODELS[0] or shading == "phong"
    return pytest.param(shading, model, marks=[] if fast else [pytest.mark.slow])


@pytest.mark.parametrize("shading, model", [each_kernel_once(s, m) for s in SHADINGS for m in MODELS])
def test_structured_scene_matches_reference(shading, model, assert_matches_reference):
    width, height = SIZES[1]
    scene = structured_scene(perspective_camera(), shading, model)
    frame = raster.Renderer(width, height).render(scene, aovs=("normals",))
    assert_matches_reference(frame, reference.render(scene, width, height))


# the fast loop: a face-lit and a pixel-lit kernel (1-1.5 s each)
@pytest.mark.parametrize("shading", ("flat", pytest.param("gouraud", marks=pytest.mark.slow), "phong",
                                     pytest.param("normals", marks=pytest.mark.slow)))
def test_double_sided_structured_scene_matches_reference(shading, assert_matches_reference):
    """Orthographic, double-sided, the plane turned away: its back faces show, lit with flipped normals."""
    width, height = SIZES[0]
    scene = structured_scene(orthographic_camera(), shading, "blinn-phong", double_sided=True, plane_tilt=-100)
    frame = raster.Renderer(width, height).render(scene, aovs=("normals",))
    ref = reference.render(scene, width, height)
    assert ref.back.sum() > 500, "the plane's back should be in view"
    assert_matches_reference(frame, ref)


def test_renderer_reuse_matches_reference(assert_matches_reference):
    """One Renderer drawing a large scene, then a small one, then the large one again: no state leaks."""
    width, height = SIZES[0]
    rng = np.random.default_rng(7)
    large = raster.Scene(camera=perspective_camera(), lights=random_lights(rng))
    for _ in range(3):
        large.add(random_soup(rng, 60), random_material(rng), random_transform(rng))
    small = raster.Scene(camera=orthographic_camera(), lights=random_lights(rng))
    small.add(random_soup(rng, 12), random_material(rng, shading="phong", double_sided=True))
    renderer = raster.Renderer(width, height)
    for scene in (large, small, large):
        assert_matches_reference(renderer.render(scene, aovs=("normals",)), reference.render(scene, width, height))


def test_clipped_scene_matches_reference_away_from_clipped_edges(assert_matches_reference):
    """A camera inside a soup: near-plane clipping everywhere; exact except along the clipped edges."""
    rng = np.random.default_rng(11)
    camera = raster.Camera.perspective(70.0, 0.3, 4.0, eye=(0, 0, 0.5), target=(0, 0, -1), up=(0, 1, 0))
    scene = raster.Scene(camera=camera, lights=random_lights(rng))
    for shading in ("phong", "gouraud", "flat"):
        scene.add(random_soup(rng, 40), random_material(rng, shading=shading), scale(1.5, 1.5, 1.5))
    width, height = SIZES[0]
    ref = reference.render(scene, width, height)
    assert ref.clipped.mean() > 0.2, "the scene should exercise near/far clipping"
    assert_matches_reference(raster.Renderer(width, height).render(scene, aovs=("normals",)), ref)


@pytest.mark.parametrize("seed", range(3))
def test_pixel_grid_soup_matches_reference(seed, assert_matches_reference):
    """Vertices on the half-pixel grid: many pixel centres lie exactly on edges, so the tie rule decides."""
    rng = np.random.default_rng(100 + seed)
    width, height = 64, 48
    scene = raster.Scene(camera=pixel_camera(width, height), lights=random_lights(rng))
    for shading in ("unlit", "phong", "gouraud"):
        count = 60
        xy = rng.integers(-4, 2 * width + 4, (count, 3, 2)) / 2.0
        xy[count // 2:] = xy[count // 2:, :1] + rng.integers(-12, 13, (count - count // 2, 3, 2)) / 2.0
        z = rng.uniform(-5, 5, (count, 3, 1))
        positions = np.concatenate([xy, z], axis=2).reshape(-1, 3)
        normals = np.tile((0.0, 0.0, 1.0), (len(positions), 1)) + rng.normal(0, 0.3, positions.shape)
        mesh = raster.Mesh(positions, np.arange(len(positions)).reshape(-1, 3), normals)
        scene.add(mesh, random_material(rng, shading=shading, double_sided=True))
    frame = raster.Renderer(width, height).render(scene, aovs=("normals",))
    assert_matches_reference(frame, reference.render(scene, width, height))


@pytest.mark.parametrize("shininess", [0.05, 0.5, 1.0, 3.3, 20.0, 200.0, 5000.0, 1e6])
def test_specular_exponents_match_reference(shininess, assert_matches_reference):
    """Specular only (the pixel is 255 s itself), the highlight filling the view, from tiny to huge shininess.

    A point light at the eye over a plane facing it: at angle t off the axis,
    n.h = cos t, so s falls to 1/100 at t = sqrt(2 ln 100 / shininess) (when
    that is small); the field of view is set to span about that (at most 100 deg).
    """
    width = height = 48
    spread = min(math.sqrt(2 * math.log(100) / shininess), 1.0)
    camera = raster.Camera.perspective(math.degrees(2 * math.atan(1.2 * spread)), 0.5, 4.0, eye=(0, 0, 1),
                                       target=(0, 0, 0), up=(0, 1, 0))
    for model in MODELS:
        scene = raster.Scene(camera=camera, lights=[raster.Light((0, 0, 1, 1), ambient=(0, 0, 0), diffuse=(0, 0, 0))])
        scene.add(primitives.plane((4, 4), (2, 2)), raster.Material(ambient=(0, 0, 0), diffuse=(0, 0, 0),
                  specular=(1, 1, 1), shininess=shininess, model=model), rotation((1, 0, 0), 90))
        ref = reference.render(scene, width, height)
        s = ref.linear[..., 0]
        assert np.all(ref.object_id == 0) and s.max() > 0.9 and (spread == 1.0 or s.min() < 0.2)
        assert_matches_reference(raster.Renderer(width, height).render(scene, aovs=("normals",)), ref)
