"""The lighting contract against values worked out by hand.

The scenes are tiny: a 9 x 9 orthographic view of the square [-1, 1]^2 of
the plane z = 0, seen from the eye at (0, 0, 2). In eye space the plane is
z = -2 with normal (0, 0, 1); the centre pixel (row 4, col 4) sees the world
origin, eye point P = (0, 0, -2), where v = (0, 0, 1); pixel (row 4, col 0)
sees world (-8/9, 0, 0), P = (-8/9, 0, -2). The expected colours below are a
few lines of arithmetic on those numbers.
"""

import math

import numpy as np
import pytest

import raster

SIZE = 9
CENTRE = (4, 4)
LEFT = (4, 0)
LEFT_X = -8.0 / 9.0
# An expected 8-bit value this close to a rounding half would make an exact
# check depend on float noise; the tests choose their numbers to stay clear.
HALF_MARGIN = 0.01
LIT_SHADINGS = ("flat", "gouraud", "phong")
MODELS = ("blinn-phong", "phong")


def camera():
    return raster.Camera.orthographic(-1, 1, -1, 1, 0.1, 10, eye=(0, 0, 2), target=(0, 0, 0), up=(0, 1, 0))


def fan_quad():
    """The square [-2, 2]^2 of z = 0 cut into four triangles around a vertex at the origin.

    The centre pixel's centre is exactly on that vertex, so Gouraud gives it the vertex's own colour.
    """
    positions = [(0, 0, 0), (-2, -2, 0), (2, -2, 0), (2, 2, 0), (-2, 2, 0)]
    return raster.Mesh(positions, [(0, 1, 2), (0, 2, 3), (0, 3, 4), (0, 4, 1)], [(0, 0, 1)] * 5)


def big_triangle():
    """One triangle covering the whole view with its centroid at the origin (where flat shading lights it)."""
    return raster.Mesh([(-3, -3, 0), (3, -3, 0), (0, 6, 0)], [(0, 1, 2)], [(0, 0, 1)] * 3)


def render(material, lights, mesh=None, transform=None, cam=None):
    if mesh is None:
        mesh = big_triangle() if material.shading == "flat" else fan_quad()
    scene = raster.Scene(camera=cam or camera(), lights=lights)
    scene.add(mesh, material, transform)
    frame = raster.Renderer(SIZE, SIZE).render(scene)
    assert np.all(frame.object_id == 0), "the surface should fill the view"
    return frame.color


def unorm(colour):
    """The 8-bit pixel for a linear colour, refusing values too near a rounding half."""
    scaled = 255.0 * np.clip(np.asarray(colour, dtype=float), 0.0, 1.0)
    assert np.all(np.abs(scaled % 1.0 - 0.5) > HALF_MARGIN), f"ill-chosen test values: 255 c = {scaled}"
    return np.floor(scaled + 0.5).astype(np.uint8)


def material(shading, model="blinn-phong", ambient=(0, 0, 0), diffuse=(0, 0, 0), specular=(0, 0, 0), shininess=10.0):
    return raster.Material(ambient=ambient, diffuse=diffuse, specular=specular, shininess=shininess,
                           shading=shading, model=model)


def unit(*v):
    v = np.array(v, dtype=float)
    return v / np.linalg.norm(v)


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("shading", LIT_SHADINGS)
def test_ambient_only(shading, model):
    """A light with only ambient intensity: every pixel is k_a I_a."""
    light = raster.Light((0, 0, 1, 0), ambient=(0.7, 0.8, 0.35), diffuse=(0, 0, 0), specular=(0, 0, 0))
    m = material(shading, model, ambient=(0.5, 0.25, 1.0), diffuse=(1, 1, 1), specular=(1, 1, 1))
    colour = render(m, [light])
    expected = unorm([0.5 * 0.7, 0.25 * 0.8, 1.0 * 0.35])
    assert np.all(colour == expected), (np.unique(colour.reshape(-1, 3), axis=0), expected)


@pytest.mark.parametrize("shading", LIT_SHADINGS)
def test_diffuse_from_directional_light(shading):
    """Light from (1, 0, 1): l.n = cos 45 deg everywhere, colour k_d I_d / sqrt 2 on every pixel."""
    light = raster.Light((1, 0, 1, 0), diffuse=(1.0, 0.8, 0.6), specular=(0, 0, 0))
    colour = render(material(shading, diffuse=(0.9, 0.5, 0.2)), [light])
    expected = unorm(np.array([0.9 * 1.0, 0.5 * 0.8, 0.2 * 0.6]) / math.sqrt(2))
    assert np.all(colour == expected), (np.unique(colour.reshape(-1, 3), axis=0), expected)


def test_diffuse_ignores_light_below_the_surface():
    light = raster.Light((0.3, 0.2, -1, 0), ambient=(0.22, 0.22, 0.22), diffuse=(1, 1, 1))
    colour = render(material("phong", ambient=(1, 0.5, 0.3), diffuse=(1, 1, 1)), [light])
    assert np.all(colour == unorm([0.22, 0.11, 0.066]))


# Specular at the centre pixel, v = n = (0, 0, 1), light from l = (1, 0, 1) / sqrt 2:
# Blinn-Phong h = normalize(l + v) is 22.5 deg from n, so s = cos(22.5 deg)^shininess;
# Phong r = 2 (l.n) n - l = (-1, 0, 1) / sqrt 2, so s = (r.v)^shininess = cos(45 deg)^shininess.
SPECULAR_BASE = {"blinn-phong": math.cos(math.pi / 8), "phong": math.cos(math.pi / 4)}


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("shading", LIT_SHADINGS)
def test_specular_at_the_centre(shading, model):
    shininess = 6.0
    light = raster.Light((1, 0, 1, 0), diffuse=(0, 0, 0), specular=(1.0, 0.9, 0.5))
    colour = render(material(shading, model, specular=(1.0, 0.5, 0.25), shininess=shininess), [light])
    s = SPECULAR_BASE[model] ** shininess
    expected = unorm(np.array([1.0 * 1.0, 0.5 * 0.9, 0.25 * 0.5]) * s)
    # flat lights the centroid, which is the origin; gouraud gives the centre pixel the centre vertex's colour
    pixels = colour.reshape(-1, 3) if shading == "flat" else colour[CENTRE][None]
    assert np.all(pixels == expected), (np.unique(pixels, axis=0), expected)


@pytest.mark.parametrize("model", MODELS)
def test_specular_per_pixel_off_centre(model):
    """Phong shading at pixel (4, 0): v = normalize(8/9, 0, 2) differs from n, computed by hand here."""
    shininess = 5.0
    l = unit(1, 0, 1)
    v = unit(-LEFT_X, 0, 2)
    n = np.array([0.0, 0.0, 1.0])
    if model == "blinn-phong":
        base = n @ unit(*(l + v))
    else:
        base = (2 * (l @ n) * n - l) @ v
    light = raster.Light((1, 0, 1, 0), diffuse=(0.5, 0.5, 0.5), specular=(1, 1, 1))
    colour = render(material("phong", model, diffuse=(0.3, 0.2, 0.1), specular=(0.6, 0.7, 0.8),
                             shininess=shininess), [light])
    expected = unorm(np.array([0.3, 0.2, 0.1]) * 0.5 * (l @ n) + np.array([0.6, 0.7, 0.8]) * base ** shininess)
    assert np.array_equal(colour[LEFT], expected), (colour[LEFT], expected)


@pytest.mark.parametrize("shading,model", [("phong", "blinn-phong"), ("phong", "phong"), ("flat", "blinn-phong"),
                                           ("gouraud", "blinn-phong")])
def test_no_specular_when_light_is_below_the_surface(shading, model):
    """l.n < 0: s = 0, though h (and for Phong at pixel (4, 0) also r) still leans towards v.

    Light l = normalize(-1, 0, -0.05). Blinn-Phong: n.h > 0.8 everywhere. Phong at
    pixel (4, 0): r.v = 2 (l.n)(n.v) - l.v = 0.36; at the centre (flat, gouraud)
    r.v = l.n < 0 already, so only Blinn-Phong tests the rule there.
    """
    l = unit(-1, 0, -0.05)
    v = unit(-LEFT_X, 0, 2)
    n = np.array([0.0, 0.0, 1.0])
    assert l @ n < 0 and (2 * (l @ n) * (n @ v) - l @ v) > 0.3 and n @ unit(*(l + v)) > 0.8
    light = raster.Light((*l, 0), ambient=(0.3, 0.3, 0.3), diffuse=(1, 1, 1), specular=(1, 1, 1))
    colour = render(material(shading, model, ambient=(0.9, 0.6, 0.3), diffuse=(1, 1, 1), specular=(1, 1, 1),
                             shininess=1.0), [light])
    pixel = colour[LEFT] if shading == "phong" else colour[CENTRE]
    assert np.array_equal(pixel, unorm([0.27, 0.18, 0.09])), pixel


# Point light on the axis: world (0, 0, 1) is eye (0, 0, -1), 1 from the centre point; ambient is never attenuated.
@pytest.mark.parametrize("shading", LIT_SHADINGS)
@pytest.mark.parametrize("attenuation,f", [((1.0, 0.5, 0.5), 0.5), ((0.25, 0.0, 0.0), 1.0), ((0.5, 0.0, 1.5), 0.5)])
def test_point_light_attenuation_at_distance_one(shading, attenuation, f):
    """f = min(1, 1 / (a + b d + c d^2)) with d = 1; (0.25, 0, 0) would give 4, clamped to 1.

    l = v = n, so l.n = 1 and s = 1: both diffuse and specular are scaled by f.
    """
    light = raster.Light((0, 0, 1, 1), ambient=(0.5, 0.5, 0.5), diffuse=(1, 1, 1), specular=(1, 1, 1),
                         attenuation=attenuation)
    m = material(shading, ambient=(0.2, 0.2, 0.2), diffuse=(0.7, 0.55, 0.3), specular=(0.12, 0.2, 0.31))
    colour = render(m, [light])
    expected = unorm(0.1 + f * (np.array([0.7, 0.55, 0.3]) + np.array([0.12, 0.2, 0.31])))
    pixel = colour[CENTRE]
    assert np.array_equal(pixel, expected), (pixel, expected)


def test_point_light_quadratic_attenuation_per_pixel():
    """Light at world (0, 0, 3), behind the eye: d = 3 at the centre; d = sqrt((8/9)^2 + 9) at pixel (4, 0)."""
    a, b, c = 1.0, 0.5, 0.25
    light = raster.Light((0, 0, 3, 1), diffuse=(1, 1, 1), specular=(0, 0, 0), attenuation=(a, b, c))
    colour = render(material("phong", diffuse=(0.9, 0.8, 0.7)), [light])
    k_d = np.array([0.9, 0.8, 0.7])
    # centre: l = (0, 0, 1), l.n = 1, f = 1 / (1 + 1.5 + 2.25)
    assert np.array_equal(colour[CENTRE], unorm(k_d / 4.75))
    d = math.hypot(LEFT_X, 3.0)
    assert np.array_equal(colour[LEFT], unorm(k_d * (3.0 / d) / (a + b * d + c * d * d)))


def test_directional_and_point_light_at_the_same_position_differ():
    """(0.5, 0, 1, w) at pixel (4, 0): w = 0 gives l = normalize(0.5, 0, 1) everywhere and f = 1; w = 1 is a
    point at eye (0.5, 0, -1), so l = normalize(0.5 + 8/9, 0, 1) there, attenuated by its distance."""
    k_d = np.array([0.9, 0.6, 0.3])
    for w, ln in ((0.0, 1.0 / math.hypot(0.5, 1.0)), (1.0, 1.0 / math.hypot(0.5 - LEFT_X, 1.0))):
        light = raster.Light((0.5, 0, 1, w), diffuse=(1, 1, 1), specular=(0, 0, 0), attenuation=(1, 0, 0.3))
        colour = render(material("phong", diffuse=k_d), [light])
        f = 1.0 if w == 0 else 1.0 / (1.0 + 0.3 * (1.0 / ln) ** 2)  # d = 1 / cos for a unit height above P
        assert np.array_equal(colour[LEFT], unorm(k_d * ln * f)), (w, colour[LEFT])


@pytest.mark.parametrize("shading", LIT_SHADINGS)
def test_lights_sum(shading):
    """Each light adds its own ambient, diffuse and specular terms."""
    lights = [raster.Light((0, 0, 1, 0), ambient=(0.1, 0.2, 0.05), diffuse=(0.3, 0.2, 0.1), specular=(0, 0, 0)),
              raster.Light((0, 0, 1, 1), ambient=(0.2, 0.1, 0.1), diffuse=(0.4, 0.4, 0.2), specular=(0, 0, 0),
                           attenuation=(1.0, 1.0, 0.0)),
              raster.Light((-1, 0, 1, 0), ambient=(0, 0, 0), diffuse=(0.2, 0.3, 0.4), specular=(0, 0, 0))]
    m = material(shading, ambient=(0.5, 0.5, 0.5), diffuse=(0.8, 0.6, 1.0))
    colour = render(m, lights)
    k_a, k_d = np.array([0.5, 0.5, 0.5]), np.array([0.8, 0.6, 1.0])
    expected = (k_a * [0.1, 0.2, 0.05] + k_d * [0.3, 0.2, 0.1]                # directional, l.n = 1
                + k_a * [0.2, 0.1, 0.1] + 0.5 * k_d * [0.4, 0.4, 0.2]         # point at d = 1, f = 1/2
                + k_d * [0.2, 0.3, 0.4] / math.sqrt(2))                       # directional, l.n = cos 45 deg
    assert np.array_equal(colour[CENTRE], unorm(expected)), (colour[CENTRE], expected)


@pytest.mark.parametrize("shading", LIT_SHADINGS)
def test_no_lights_is_black(shading):
    """The colour is a sum over lights: with none, lit kernels give black, not the background."""
    scene = raster.Scene(camera=camera(), lights=[], background=(0.3, 0.6, 0.9))
    scene.add(big_triangle() if shading == "flat" else fan_quad(),
              material(shading, ambient=(1, 1, 1), diffuse=(1, 1, 1), specular=(1, 1, 1)))
    frame = raster.Renderer(SIZE, SIZE).render(scene)
    assert np.all(frame.object_id == 0) and np.all(frame.color == 0)


def test_sum_is_clamped_to_white():
    """Two lights: 2 (0.15 + 0.7 k_d) = (1.7, 0.44, 0.58); red is clamped to 1, the others not."""
    lights = [raster.Light((0, 0, 1, 0), ambient=(0.5, 0.5, 0.5), diffuse=(0.7, 0.7, 0.7), specular=(0, 0, 0))] * 2
    colour = render(material("phong", ambient=(0.3, 0.3, 0.3), diffuse=(1, 0.1, 0.2)), lights)
    assert np.all(colour == unorm([1.7, 0.44, 0.58]))


# Camera at (2, 0, 0) looking at the origin: the eye's x axis is world -z and its z axis world +x.
# The quad is turned to face +x, so in eye space its normal is (0, 0, 1) again.
SIDE_CAMERA = dict(eye=(2, 0, 0), target=(0, 0, 0), up=(0, 1, 0))
FACE_PLUS_X = np.array([[0, 0, 1, 0], [0, 1, 0, 0], [-1, 0, 0, 0], [0, 0, 0, 1]], dtype=float)


def side_render(light, shading="phong"):
    cam = raster.Camera.orthographic(-1, 1, -1, 1, 0.1, 10, **SIDE_CAMERA)
    mesh = big_triangle() if shading == "flat" else fan_quad()
    return render(material(shading, ambient=(0.22, 0.22, 0.22), diffuse=(0.62, 0.83, 0.44)), [light], mesh,
                  FACE_PLUS_X, cam)


@pytest.mark.parametrize("shading", LIT_SHADINGS)
def test_world_and_camera_space_directional_lights(shading):
    """(1, 0, 0, 0) in world space shines straight at the quad (eye (0, 0, 1)); in camera space it is eye +x,
    along the surface (l.n = 0). World (0, 0, 1, 0) is eye (-1, 0, 0), camera (0, 0, 1, 0) is head-on."""
    ambient = 0.22 * 0.5
    lit = unorm(ambient + np.array([0.62, 0.83, 0.44]))
    unlit = unorm([ambient] * 3)
    for position, space, expected in (((1, 0, 0, 0), "world", lit), ((1, 0, 0, 0), "camera", unlit),
                                      ((0, 0, 1, 0), "world", unlit), ((0, 0, 1, 0), "camera", lit)):
        light = raster.Light(position, ambient=(0.5, 0.5, 0.5), diffuse=(1, 1, 1), specular=(0, 0, 0), space=space)
        colour = side_render(light, shading)
        assert np.all(colour == expected), (position, space, np.unique(colour.reshape(-1, 3), axis=0), expected)


def test_world_and_camera_space_point_lights():
    """Point (3, 0, 0): in world space eye (0, 0, 1), d = 3 from the centre point eye (0, 0, -2), head-on;
    in camera space eye (3, 0, 0), l = normalize(3, 0, 2), d = sqrt 13."""
    k_d = np.array([0.62, 0.83, 0.44])
    for space, ln, d in (("world", 1.0, 3.0), ("camera", 2 / math.sqrt(13), math.sqrt(13))):
        light = raster.Light((3, 0, 0, 1), diffuse=(1, 1, 1), specular=(0, 0, 0), attenuation=(1, 0, 0.1),
                             space=space)
        colour = side_render(light)
        expected = unorm(k_d * ln / (1 + 0.1 * d * d))
        assert np.array_equal(colour[CENTRE], expected), (space, colour[CENTRE], expected)


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("shininess", [1e3, 1e5, 1e6])
def test_a_sharp_highlight_keeps_its_float64_value_in_float32(model, shininess):
    """The lighting runs in float32 (8 lanes); a highlight at shininess up to 1e6 stays within 1/255 of
    the contract in float64, pixel by pixel across its whole fall-off.

    A 33 x 33 view of a patch of the plane small enough that s = base^shininess falls from 1 to a few
    hundredths across it (the light along the view axis: the highlight at the centre). Naive float32,
    base = n.h rounded to float32, is checked here to be much further off: this is the case that
    needs the gap form (lighting.light_terms).
    """
    size = 33
    half = 0.02 * (1e6 / shininess) ** 0.5
    cam = raster.Camera.orthographic(-half, half, -half, half, 0.1, 10, eye=(0, 0, 2), target=(0, 0, 0), up=(0, 1, 0))
    light = raster.Light((0, 0, 1, 0), ambient=(0, 0, 0), diffuse=(0, 0, 0), specular=(1, 1, 1))
    scene = raster.Scene(camera=cam, lights=[light])
    scene.add(fan_quad(), material("phong", model, specular=(1, 1, 1), shininess=shininess))
    frame = raster.Renderer(size, size).render(scene)
    assert np.all(frame.object_id == 0)
    centres = -half + (np.arange(size) + 0.5) * (2 * half / size)
    x, y = np.meshgrid(centres, centres[::-1])
    v = np.stack([-x, -y, np.full_like(x, 2.0)], axis=-1)
    v /= np.linalg.norm(v, axis=-1, keepdims=True)
    if model == "blinn-phong":  # n = l = (0, 0, 1): n.h = h_z
        h = v + (0.0, 0.0, 1.0)
        base = h[..., 2] / np.linalg.norm(h, axis=-1)
    else:  # r = 2 (l.n) n - l = (0, 0, 1): r.v = v_z
        base = v[..., 2]
    s = base ** shininess
    assert s.min() < 0.1 and s.max() > 0.99, "the view should hold the highlight's whole fall-off"
    expected = np.floor(255.0 * s + 0.5)
    error = np.abs(frame.color[..., 0].astype(float) - expected)
    assert error.max() <= 1, f"up to {error.max():.0f}/255 from float64 at shininess {shininess:g}"
    if shininess == 1e6:
        # the same formulas in naive float32: v, h normalised and the dot product taken in float32
        f = np.float32
        v32 = np.stack([-x, -y, np.full_like(x, 2.0)], axis=-1).astype(f)
        v32 = v32 / np.sqrt((v32 * v32).sum(axis=-1, dtype=f))[..., None]
        if model == "blinn-phong":
            h32 = v32 + np.array([0, 0, 1], dtype=f)
            base32 = h32[..., 2] / np.sqrt((h32 * h32).sum(axis=-1, dtype=f))
        else:
            base32 = v32[..., 2]
        naive = np.floor(255.0 * base32.astype(float) ** shininess + 0.5)
        assert np.abs(naive - expected).max() > 3, "naive float32 should fail here (else the test proves nothing)"
