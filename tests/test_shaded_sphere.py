"""The lecture's ShadedSphere variants: tetra_sphere(3) at 512 x 512.

Orthographic (-3, 3, -3, 3, -10, 10) from (0, 0, 1.5), a camera-space
directional light (1, 1, 1, 0) with ambient 0.2 and diffuse and specular 1;
material ambient (1, 0, 1), diffuse (1, 0.8, 0), specular 1, shininess 20.
With these numbers the channels separate the terms:
  red = 0.2 + l.n + s,  green = 0.8 l.n + s,  blue = 0.2 + s
so blue is ambient plus specular alone and 255 (green - blue) + 51 = 204 l.n
is the diffuse term alone (where neither channel is clamped).
"""

import numpy as np
import pytest

import raster
import reference
from raster.cli.demo import shaded_spheres

SIZE = 512
VARIANTS = [("true", "gouraud"), ("true", "phong"), ("face", "gouraud"), ("face", "phong")]
# Where the sphere's normal has n_z > MIN_FACING, its diffuse 204 l.n changes by at
# most 204 * (1 + 0.954 / 0.3) / sqrt 3 * (6 / 512) = 5.8 levels from one pixel to
# the next, plus 2 for rounding green and blue: a larger step is a discontinuity.
MIN_FACING = 0.3
SMOOTH_MAX_STEP = 12
# One diffuse value per face: green and blue each round by up to half a level.
FACET_MAX_SPREAD = 2
# Faces this small are mostly edge pixels
MIN_FACE_PIXELS = 20


def scene(normals, shading):
    camera = raster.Camera.orthographic(-3, 3, -3, 3, -10, 10, eye=(0, 0, 1.5), target=(0, 0, 0), up=(0, 1, 0))
    light = raster.Light((1, 1, 1, 0), ambient=(0.2, 0.2, 0.2), diffuse=(1, 1, 1), specular=(1, 1, 1), space="camera")
    s = raster.Scene(camera=camera, lights=[light], background=(1, 1, 1))
    s.add(raster.primitives.tetra_sphere(3, normals=normals),
          raster.Material(ambient=(1, 0, 1), diffuse=(1, 0.8, 0), specular=(1, 1, 1), shininess=20, shading=shading))
    return s


@pytest.fixture(scope="module")
def renders():
    """{variant: (engine Frame, reference frame)}"""
    renderer = raster.Renderer(SIZE, SIZE)
    return {v: (renderer.render(scene(*v)), reference.render(scene(*v), SIZE, SIZE)) for v in VARIANTS}


def diffuse_levels(frame):
    """(204 l.n in 8-bit levels, where it is valid: unclamped, drawn, and not grazing)."""
    c = frame.color.astype(int)
    rows, cols = np.mgrid[0:SIZE, 0:SIZE] + 0.5
    x, y = (cols / SIZE * 2 - 1) * 3, (1 - rows / SIZE * 2) * 3
    facing = x * x + y * y < 1 - MIN_FACING ** 2
    valid = facing & (frame.object_id == 0) & (c[..., 1] < 255) & (c[..., 2] < 255)
    return c[..., 1] - c[..., 2] + 51, valid


def neighbour_steps(values, valid):
    steps = []
    for axis in (0, 1):
        both = np.logical_and(np.take(valid, range(SIZE - 1), axis), np.take(valid, range(1, SIZE), axis))
        steps.append(np.abs(np.diff(values, axis=axis))[both])
    return np.concatenate(steps)


def face_spreads(levels, valid, face_id):
    spreads = []
    for face in np.unique(face_id[valid]):
        mask = valid & (face_id == face)
        if mask.sum() >= MIN_FACE_PIXELS:
            spreads.append(levels[mask].max() - levels[mask].min())
    return np.array(spreads)


def test_shaded_spheres_builds_the_four_variants(renders, assert_matches_reference):
    """shaded_spheres() is the four scenes above side by side, and each matches the reference."""
    image = shaded_spheres(SIZE)
    assert image.shape == (SIZE, 4 * SIZE, 3) and image.dtype == np.uint8
    for k, variant in enumerate(VARIANTS):
        frame, ref = renders[variant]
        np.testing.assert_array_equal(image[:, k * SIZE:(k + 1) * SIZE], frame.color, err_msg=str(variant))
        assert_matches_reference(frame, ref)


@pytest.mark.parametrize("shading", ["gouraud", "phong"])
def test_true_normals_are_smooth(renders, shading):
    """The diffuse term varies inside faces and never jumps between neighbouring pixels."""
    frame, ref = renders["true", shading]
    levels, valid = diffuse_levels(frame)
    steps = neighbour_steps(levels, valid)
    assert steps.max() <= SMOOTH_MAX_STEP, f"{np.sum(steps > SMOOTH_MAX_STEP)} steps above {SMOOTH_MAX_STEP}"
    assert np.median(face_spreads(levels, valid, ref.face_id)) >= 10


@pytest.mark.parametrize("shading", ["gouraud", "phong"])
def test_face_normals_are_faceted(renders, shading):
    """One diffuse value per face, and jumps between faces."""
    frame, ref = renders["face", shading]
    levels, valid = diffuse_levels(frame)
    spreads = face_spreads(levels, valid, ref.face_id)
    assert len(spreads) > 50 and spreads.max() <= FACET_MAX_SPREAD, spreads.max()
    assert np.sum(neighbour_steps(levels, valid) > SMOOTH_MAX_STEP) > 500
    assert len(np.unique(levels[valid])) > 40, "faces should differ from one another"


def test_phong_highlight_is_brighter_and_sharper_than_gouraud(renders):
    """Blue is 0.2 + s. Phong shading reaches the peak s = 1 (n = h at some pixel), so blue saturates;
    Gouraud interpolates vertex values, so its peak is at most the brightest vertex's, computed here,
    and its highlight is smeared: more pixels above any fraction of its own peak."""
    mesh = raster.primitives.tetra_sphere(3)
    n = mesh.positions  # true normals; the view only translates, by (0, 0, -1.5)
    v = reference.normalize(-(mesh.positions - (0, 0, 1.5)))
    h = reference.normalize(np.ones(3) / np.sqrt(3) + v)
    vertex_s = np.maximum(np.sum(n * h, axis=1), 0) ** 20
    brightest_vertex = np.floor(255 * (0.2 + vertex_s[n[:, 2] > 0].max()) + 0.5)
    assert brightest_vertex < 230

    gouraud, _ = renders["true", "gouraud"]
    phong, _ = renders["true", "phong"]
    blue = {name: f.color[..., 2][f.object_id == 0].astype(int) - 51 for name, f in
            (("gouraud", gouraud), ("phong", phong))}
    assert blue["phong"].max() == 255 - 51
    assert brightest_vertex - 51 - 3 <= blue["gouraud"].max() <= brightest_vertex - 51
    for fraction in (0.5, 0.25, 0.1):
        areas = {name: np.sum(b >= fraction * b.max()) for name, b in blue.items()}
        assert areas["phong"] < areas["gouraud"], (fraction, areas)
