"""raster.primitives refuse sizes beyond raster's limits before allocating anything: the face limit
(limits.MAX_FACES, the 195,225,786 of docs/errors-and-limits.md) and the memory the system has available."""

import tracemalloc

import numpy as np
import pytest

import raster
import raster.model.primitives
from raster import MeshError, primitives
from raster.pipeline.limits import MAX_FACES

OVER_LIMIT = [  # the examples, then each count argument of each primitive, alone and in product
    (primitives.plane, dict(divisions=(100000, 100000)),
     r"plane divisions\[0\] 100000 and divisions\[1\] 100000 make 20,000,000,000 faces; at most 195,225,786"),
    (primitives.torus, dict(major_segments=10**5, minor_segments=10**5),
     r"torus major_segments 100000 and minor_segments 100000 make 20,000,000,000 faces"),
    (primitives.uv_sphere, dict(rings=10**5, segments=10**5), r"uv_sphere rings 100000 and segments 100000 make "),
    (primitives.plane, dict(divisions=(9223372036854775807, 1)),
     r"plane divisions\[0\] must be at most [\d,]+.*; got 9223372036854775807"),
    (primitives.plane, dict(divisions=(1, MAX_FACES + 1)), r"plane divisions\[1\] must be at most 195,225,786"),
    (primitives.plane, dict(divisions=(1, MAX_FACES // 2 + 1)), r"make 195,225,788 faces; at most 195,225,786"),
    (primitives.torus, dict(major_segments=MAX_FACES + 1), r"torus major_segments must be at most 195,225,786"),
    (primitives.torus, dict(minor_segments=2**62), r"torus minor_segments must be at most"),
    (primitives.uv_sphere, dict(rings=MAX_FACES + 1), r"uv_sphere rings must be at most"),
    (primitives.uv_sphere, dict(segments=10**12), r"uv_sphere segments must be at most"),
    (primitives.icosphere, dict(subdivisions=10), r"icosphere subdivisions must be <= 9"),
    (primitives.tetra_sphere, dict(subdivisions=2**63), r"tetra_sphere subdivisions must be (<= 10|at most)"),
]


@pytest.mark.parametrize("function, arguments, message", OVER_LIMIT)
def test_sizes_over_the_face_limit_are_refused_before_allocating(function, arguments, message):
    tracemalloc.start()
    try:
        with pytest.raises(MeshError, match=message):
            function(**arguments)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 2**20, f"{peak:,} bytes allocated before the error"


@pytest.mark.parametrize("function, arguments, faces", [
    (primitives.plane, dict(divisions=(300, 200)), 120000),
    (primitives.torus, dict(major_segments=300, minor_segments=200), 120000),
    (primitives.uv_sphere, dict(rings=201, segments=300), 120000),
])
def test_sizes_the_memory_cannot_build_are_refused_and_others_built(monkeypatch, function, arguments, faces):
    assert len(function(**arguments).faces) == faces  # the counts _check_size computes are the real ones
    monkeypatch.setattr(raster.primitives, "available_memory", lambda: faces * 100)
    with pytest.raises(MeshError, match=f"make {faces:,} faces, which need about {faces * 400:,} bytes to build, "
                                        f"but only {faces * 100:,} bytes of memory are available"):
        function(**arguments)
    monkeypatch.setattr(raster.primitives, "available_memory", lambda: None)  # unknown: no memory check
    assert len(function(**arguments).faces) == faces


@pytest.mark.parametrize("function, arguments", [
    (primitives.torus, dict(major_radius=10**400)), (primitives.torus, dict(minor_radius=-10**400)),
    (primitives.box, dict(size=(10**400, 1, 1))), (primitives.plane, dict(size=(1, 10**400))),
    (primitives.plane, dict(divisions=(10**400, 1))), (primitives.uv_sphere, dict(rings=10**400)),
    (primitives.uv_sphere, dict(segments=10**5000)), (primitives.torus, dict(major_segments=-10**400)),
    (primitives.icosphere, dict(subdivisions=10**400)), (primitives.tetra_sphere, dict(subdivisions=10**400)),
])
def test_python_big_integers_are_mesh_errors(function, arguments):
    # (the reals rely on raster.validate's converters refusing integers beyond the float range)
    with pytest.raises(MeshError, match=f"{function.__name__} {next(iter(arguments))}"):
        function(**arguments)


# ---- texture coordinates: analytic, unmirrored, seams, and a texture drawn on them ----

# each with the most of u or v one face spans: a face across a seam would span nearly all of it
TEXTURED = [(primitives.uv_sphere(6, 12), 1 / 6), (primitives.uv_sphere(5, 7, normals="face"), 1 / 5),
            (primitives.box((1.0, 2.0, 3.0)), 1.0), (primitives.plane((2.0, 4.0), (3, 2)), 1 / 2),
            (primitives.torus(1.0, 0.35, 9, 5), 1 / 5)]


@pytest.mark.parametrize("mesh, span", TEXTURED, ids=["uv_sphere", "faceted_uv_sphere", "box", "plane", "torus"])
def test_textured_primitives_are_unmirrored_seen_from_outside_and_no_face_spans_a_seam(mesh, span):
    p, f, uv = mesh.positions, mesh.faces, mesh.uv
    assert uv is not None and uv.min() >= 0.0 and uv.max() <= 1.0
    outward = np.cross(p[f[:, 1]] - p[f[:, 0]], p[f[:, 2]] - p[f[:, 0]])
    assert np.all(np.einsum("ij,ij->i", outward, mesh.normals[f].mean(axis=1)) > 0)  # faces counter-clockwise
    t1, t2 = uv[f[:, 1]] - uv[f[:, 0]], uv[f[:, 2]] - uv[f[:, 0]]
    assert np.all(t1[:, 0] * t2[:, 1] - t1[:, 1] * t2[:, 0] > 0)  # and so in uv: the image is not mirrored
    assert np.ptp(uv[f], axis=1).max() <= span + 1e-12


def test_uv_sphere_uv_is_longitude_and_latitude():
    mesh = primitives.uv_sphere(8, 16)
    x, y, z = mesh.positions.T
    u, v = mesh.uv.T
    assert np.allclose(v, 1.0 - np.arccos(np.clip(y, -1, 1)) / np.pi, atol=1e-12)
    body = np.abs(y) < 1.0 - 1e-9  # off the poles, u is the longitude from +x toward -z, 1 on the seam
    longitude = np.mod(np.arctan2(-z[body], x[body]) / (2 * np.pi), 1.0)
    seam = np.isclose(u[body], 1.0)
    assert np.allclose(np.where(seam, 0.0, u[body]), longitude, atol=1e-12)
    assert seam.sum() == 7  # one seam vertex per ring, sharing the first longitude's position exactly
    start = body & np.isclose(u, 0.0)
    assert np.array_equal(mesh.positions[body & np.isclose(u, 1.0)], mesh.positions[start])


def test_box_sides_carry_the_whole_image_upright():
    mesh = primitives.box((2.0, 4.0, 6.0))
    corners = mesh.positions[mesh.faces]  # a face's normal tells its side; up is +y on the four sides
    normal = np.round(mesh.normals[mesh.faces[:, 0]]).astype(int)
    for k, n in enumerate(normal):
        uv = mesh.uv[mesh.faces[k]]
        up = np.array([0.0, 0.0, -n[1]]) if n[1] else np.array([0.0, 1.0, 0.0])
        assert np.allclose(uv[:, 1], 0.5 + corners[k] @ up / (2 * np.abs(np.array([1.0, 2.0, 3.0]) @ up)))
    assert {tuple(row) for row in mesh.uv.tolist()} == {(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)}


def test_a_texture_on_a_primitive_is_drawn_as_the_reference_draws_it(assert_matches_reference):
    import reference

    rng = np.random.default_rng(5)
    texture = raster.Texture((rng.random((16, 32, 3)) * 255).astype(np.uint8), filter="bilinear")
    scene = raster.Scene(camera=raster.Camera.perspective(40.0, 0.5, 20.0, eye=(2.5, 2.0, 4.0), target=(0, 0, 0)),
                         lights=[raster.Light(position=(1, 2, 3, 0))])
    for i, mesh in enumerate((primitives.uv_sphere(12, 24), primitives.box(), primitives.torus(0.8, 0.3, 24, 12))):
        transform = np.eye(4)
        transform[:3, 3] = (1.6 * (i - 1), 0.0, 0.0)
        scene.add(mesh, raster.Material(diffuse_texture=texture), transform)
    ref = reference.render_textured(scene, 96, 64)
    assert assert_matches_reference(raster.render(scene, 96, 64), ref) > 1500
