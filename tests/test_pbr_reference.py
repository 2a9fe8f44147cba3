"""The float64 reference of glTF's metallic-roughness BRDF (tests/reference.py's gltf_brdf, pbr_lighting),
held to values worked by hand from the specification's formulas, and to the BRDF's own symmetries.

Head-on (n = l = v, so n.h = v.h = 1): F = f0, D = 1 / (pi alpha^2) and V = 1 / 4 whatever alpha; at
roughness 1 (alpha = 1), D = 1 / pi. So a rough white dielectric gives f pi = (1 - 0.04) + 0.04 / 4 = 0.97,
and a rough metal of base colour c gives f pi = c / 4.
"""

import math

import numpy as np
import pytest

import raster
from reference import gltf_brdf, normalize, pbr_lighting

UP = np.array([[0.0, 0.0, 1.0]])


def test_head_on_a_rough_dielectric_and_a_rough_metal_are_the_hand_worked_values():
    white = gltf_brdf(UP, UP, UP, (1.0, 1.0, 1.0), 0.0, 1.0) * math.pi
    np.testing.assert_allclose(white, [[0.97, 0.97, 0.97]], rtol=1e-12)
    gold = gltf_brdf(UP, UP, UP, (1.0, 0.8, 0.3), 1.0, 1.0) * math.pi
    np.testing.assert_allclose(gold, [[0.25, 0.2, 0.075]], rtol=1e-12)


def test_a_smooth_surface_s_peak_is_one_over_pi_alpha_squared_times_its_visibility():
    roughness = 0.1
    alpha2 = roughness ** 4
    f = gltf_brdf(UP, UP, UP, (0.0, 0.0, 0.0), 0.0, roughness)  # black dielectric: specular only, F = 0.04
    d = 1.0 / (math.pi * alpha2)
    v = 1.0 / (1.0 + math.sqrt(alpha2 + (1 - alpha2))) ** 2  # = 1 / 4 whatever alpha at n.l = n.v = 1
    np.testing.assert_allclose(f, 0.04 * d * v * np.ones((1, 3)), rtol=1e-12)


def test_the_brdf_is_symmetric_in_light_and_eye_and_fresnel_is_whole_at_grazing():
    rng = np.random.default_rng(3)
    n = np.tile(UP, (200, 1))
    l, v = (normalize(rng.normal(size=(200, 3)) * (1, 1, 0.3) + (0, 0, 0.8)) for _ in range(2))
    for metallic, roughness in ((0.0, 0.3), (1.0, 0.05), (0.5, 1.0)):
        a = gltf_brdf(n, l, v, (0.6, 0.4, 0.2), metallic, roughness)
        b = gltf_brdf(n, v, l, (0.6, 0.4, 0.2), metallic, roughness)
        np.testing.assert_allclose(a, b, rtol=1e-12)
        assert (a >= 0).all()
    # v.h = 0: F = 1, the diffuse term is gone and only F D V is left
    l, v = normalize(np.array([[1.0, 0.0, 1e-9]])), normalize(np.array([[-1.0, 0.0, 1e-9]]))
    f = gltf_brdf(UP, l, v, (0.5, 0.5, 0.5), 0.0, 0.5)
    h = normalize(l + v)
    alpha2 = 0.5 ** 4
    d = alpha2 / (math.pi * ((h @ UP.T).item() ** 2 * (alpha2 - 1) + 1) ** 2)
    nl = (l @ UP.T).item()
    visibility = 1.0 / (abs(nl) + math.sqrt(alpha2 + (1 - alpha2) * nl * nl)) ** 2
    np.testing.assert_allclose(f, d * visibility * np.ones((1, 3)), rtol=1e-6)


@pytest.mark.parametrize("kind", ["directional", "point"])
def test_pbr_lighting_adds_ambient_times_occlusion_and_emissive_once_to_each_light_s_share(kind):
    position = (0.0, 0.0, 1.0, 0.0) if kind == "directional" else (0.0, 0.0, 3.0, 1.0)
    light = raster.Light(position=position, ambient=(0.1, 0.2, 0.3), diffuse=(1.0, 1.0, 1.0),
                         attenuation=(1.0, 0.5, 0.0))
    points, normals = np.array([[0.0, 0.0, -1.0]]), UP  # lit and seen head-on, 4 from a point light at z = 3
    colour = pbr_lighting(points, normals, np.array([1.0, 1.0, 1.0]), 0.0, 1.0, [(np.array(position), light)],
                          occlusion=0.5, emissive=(0.0, 0.0, 0.25))
    att = 1.0 if kind == "directional" else 1.0 / (1.0 + 0.5 * 4.0)
    np.testing.assert_allclose(colour, [[0.05 + 0.97 * att, 0.1 + 0.97 * att, 0.15 + 0.97 * att + 0.25]], rtol=1e-12)
