"""Geometry against analytic expectations: the normal matrix, clipping, orthographic with negative near,
double-sided materials, depth and object ids.

Clipped coverage depends on the engine's exact clipped vertices, so clipped
scenes are checked against ray casting with a one-pixel band of slack along
the visible region's edge.
"""

import math

import numpy as np
import pytest
from scipy import ndimage

import raster
from raster import primitives
from scenes import pixel_camera
from tolerances import DEPTH_RTOL, NORMAL_ATOL

# icosphere(3) facets: interpolated normals against the smooth surface's at the same point
TESSELLATION_DEGREES = 1.5


def ray_directions(width, height, fovy, aspect=None):
    """Eye-space directions (H, W, 3) through the pixel centres, with z = -1."""
    aspect = width / height if aspect is None else aspect
    t = math.tan(math.radians(fovy) / 2)
    rows, cols = np.mgrid[0:height, 0:width] + 0.5
    ndc_x = cols / width * 2 - 1
    ndc_y = 1 - rows / height * 2
    return np.stack([ndc_x * t * aspect, ndc_y * t, -np.ones_like(ndc_x)], axis=-1)


def near_edge(mask):
    """The pixels within one pixel (8-neighbourhood) of the boundary of `mask`."""
    structure = np.ones((3, 3), dtype=bool)
    return ndimage.binary_dilation(mask, structure) & ~ndimage.binary_erosion(mask, structure, border_value=1)


def assert_coverage_near(drawn, expected):
    """drawn equals expected except within a pixel of expected's edge."""
    assert expected.any() and (~expected).any()
    wrong = (drawn != expected) & ~near_edge(expected)
    assert not wrong.any(), f"{wrong.sum()} pixels wrongly {'drawn' if drawn[wrong][0] else 'missed'}, " \
                            f"e.g. (row, col) {np.argwhere(wrong)[:5].tolist()}"


def rotation_z(degrees):
    a = math.radians(degrees)
    m = np.eye(4)
    m[:2, :2] = [[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]]
    return m


def orthographic_ray_cast(positions, faces, xs, ys):
    """The front-most (largest z) triangle under each (x, y): (face, barycentrics (..., 3)); face -1 where none."""
    best_z = np.full(xs.shape, -np.inf)
    face_hit = np.full(xs.shape, -1)
    bary = np.zeros(xs.shape + (3,))
    for f, face in enumerate(faces):
        (x0, y0, z0), (x1, y1, z1), (x2, y2, z2) = positions[face]
        area = (x1 - x0) * (y2 - y0) - (y1 - y0) * (x2 - x0)
        if area == 0:
            continue
        b1 = ((xs - x0) * (y2 - y0) - (ys - y0) * (x2 - x0)) / area
        b2 = ((x1 - x0) * (ys - y0) - (y1 - y0) * (xs - x0)) / area
        b0 = 1 - b1 - b2
        z = b0 * z0 + b1 * z1 + b2 * z2
        better = (b0 >= 0) & (b1 >= 0) & (b2 >= 0) & (z > best_z)
        best_z[better] = z[better]
        face_hit[better] = f
        bary[better] = np.stack([b0, b1, b2], axis=-1)[better]
    return face_hit, bary


def unit_rows(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


@pytest.mark.parametrize("shading", ["phong", "normals"])
def test_normal_matrix_under_non_uniform_scale(shading):
    """A unit sphere scaled (1, 3, 1) then turned 30 deg about z: the normals are the ellipsoid's.

    The ellipsoid is {M u : |u| = 1} with M = R S, and its normal at p is along
    M^-T M^-1 p. Each pixel's ray (orthographic, along -z) is cast into the
    transformed mesh. Exactly: the pixel's normal is the renormalised
    interpolation of the ellipsoid's normals at the hit facet's vertices.
    Within the tessellation's error: it is the ellipsoid's normal at the hit
    point. Transforming normals by M instead would tilt them by up to 53 deg,
    by M^-1 (no transpose) by up to 108 deg.
    """
    width, height = 64, 96
    camera = raster.Camera.orthographic(-2, 2, -3, 3, 0.1, 20, eye=(0, 0, 5), target=(0, 0, 0), up=(0, 1, 0))
    transform = rotation_z(30) @ np.diag([1.0, 3.0, 1.0, 1.0])
    mesh = primitives.icosphere(3)
    scene = raster.Scene(camera=camera, lights=[raster.Light((0, 0, 1, 0))])
    scene.add(mesh, raster.Material(shading=shading), transform)
    frame = raster.Renderer(width, height).render(scene, aovs=("normals",))

    rows, cols = np.mgrid[0:height, 0:width] + 0.5
    x = (cols / width * 2 - 1) * 2
    y = (1 - rows / height * 2) * 3
    world = mesh.positions @ transform[:3, :3].T
    face, bary = orthographic_ray_cast(world, mesh.faces, x, y)
    hit = face >= 0
    drawn = frame.object_id == 0
    assert hit.sum() > 2000 and np.sum(hit != drawn) < 0.02 * hit.sum(), "outline differs beyond its edge pixels"
    compare = hit & drawn
    inverse = np.linalg.inv(transform[:3, :3])
    ellipsoid_normal = inverse.T @ inverse  # the normal at p is along this times p
    corners = mesh.faces[face[compare]]  # (N, 3) vertex indices
    lam = bary[compare]
    vertex_normals = unit_rows(world[corners] @ ellipsoid_normal.T)  # (N, 3, 3)
    # the view only translates (eye on +z looking at the origin), so eye-space normals are world normals
    interpolated = unit_rows(np.einsum("nk,nki->ni", lam, vertex_normals))
    np.testing.assert_allclose(frame.normals[compare], interpolated, atol=NORMAL_ATOL)
    at_hit = unit_rows(np.einsum("nk,nki->ni", lam, world[corners]) @ ellipsoid_normal.T)
    angle = np.degrees(np.arccos(np.clip(np.sum(frame.normals[compare] * at_hit, axis=-1), -1, 1)))
    assert angle.max() < TESSELLATION_DEGREES, angle.max()
    if shading == "normals":
        expected = np.floor(255 * (0.5 * interpolated + 0.5) + 0.5)
        assert np.abs(frame.color[compare] - expected).max() <= 1


@pytest.mark.parametrize("size,near,far", [(200.0, 0.1, 1000.0), (2e5, 1e-3, 1e6)])
def test_ground_plane_behind_the_camera_renders_to_the_horizon(size, near, far):
    """A size x size ground plane of two triangles around an eye 1 above it, looking along the horizon.

    The plane's far edge is size / 2 away, at most 1/100 below the horizon,
    which at this fovy and image size is at most 0.42 px below the middle row's
    top edge: rows 24..47 are wholly drawn and rows 0..23 not at all. (The
    larger plane also reaches far beyond the guard band.) Each pixel's depth is
    the distance along the view axis at which its ray meets the ground.
    """
    width, height, fovy = 64, 48, 60.0
    camera = raster.Camera.perspective(fovy, near, far, eye=(0, 1, 0), target=(0, 1, -1), up=(0, 1, 0))
    scene = raster.Scene(camera=camera)
    scene.add(primitives.plane((size, size), (1, 1)), raster.Material(shading="unlit"))
    frame = raster.Renderer(width, height).render(scene)
    drawn = frame.object_id == 0
    assert drawn[24:].all() and not drawn[:24].any(), \
        f"drawn rows {np.flatnonzero(drawn.any(axis=1)).tolist()}, fully drawn {np.flatnonzero(drawn.all(axis=1)).tolist()}"
    d = ray_directions(width, height, fovy)[24:]
    t = 1.0 / -d[..., 1]  # eye-space z of the ray is -t, and it meets y = -1 (the ground) at t
    np.testing.assert_allclose(frame.depth[24:], t, rtol=DEPTH_RTOL)


def ray_cast_triangle(corners, width, height, fovy, near, far):
    """Eye-space triangle seen from the eye at the origin: (covered, -z_eye of the hit) per pixel."""
    d = ray_directions(width, height, fovy)
    p0, p1, p2 = (np.asarray(c, dtype=float) for c in corners)
    normal = np.cross(p1 - p0, p2 - p0)
    t = (normal @ p0) / (d @ normal)
    hit = t[..., None] * d
    inside = t > 0
    for a, b in ((p0, p1), (p1, p2), (p2, p0)):
        inside &= np.einsum("hwi,i->hw", np.cross(b - a, hit - a), normal) >= 0
    inside &= (t >= near) & (t <= far)  # d has z = -1, so t is the distance along the view axis
    return inside, t


def front_facing(corners):
    """corners reordered to be counter-clockwise seen from the eye at the origin."""
    p0, p1, p2 = (np.asarray(c, dtype=float) for c in corners)
    return [p0, p1, p2] if np.cross(p1 - p0, p2 - p0) @ -p0 > 0 else [p0, p2, p1]


EYE_CAMERA = dict(eye=(0, 0, 0), target=(0, 0, -1), up=(0, 1, 0))


@pytest.mark.parametrize("side", ["front", "back-double-sided", "back-culled"])
@pytest.mark.parametrize("corners", [
    [(-2, -1, -3), (2, -1.5, -3), (0.5, 0.8, 3)],  # one vertex behind the eye
    [(-1, -1, -2), (1.5, -1, -2), (0.3, 1, 0)],  # one vertex exactly at w = 0 (in the eye's plane)
    [(-3, -1, 2), (3, -1.2, 2.5), (0.2, 0.5, -4)],  # two vertices behind the eye
], ids=["vertex-behind-eye", "vertex-at-w0", "two-behind-eye"])
def test_near_plane_clipping_against_ray_casting(corners, side):
    """A triangle crossing the eye's plane, wound to face the eye or away from it."""
    width, height, fovy, near, far = 64, 48, 90.0, 0.5, 50.0
    corners = front_facing(corners)
    if side != "front":
        corners = corners[::-1]
    camera = raster.Camera.perspective(fovy, near, far, **EYE_CAMERA)
    scene = raster.Scene(camera=camera)
    scene.add(raster.Mesh(corners, [(0, 1, 2)]), raster.Material(shading="unlit", double_sided=side != "back-culled"))
    frame = raster.Renderer(width, height).render(scene, aovs=("normals",))
    if side == "back-culled":
        assert np.all(frame.object_id == -1)
        return
    expected, t = ray_cast_triangle(corners, width, height, fovy, near, far)
    assert expected.sum() > 100
    assert_coverage_near(frame.object_id == 0, expected)
    both = expected & (frame.object_id == 0)
    np.testing.assert_allclose(frame.depth[both], t[both], rtol=DEPTH_RTOL)
    # the normal shown faces the eye either way (a back face's is flipped)
    p0, p1, p2 = corners
    facing = unit_rows(np.cross(p1 - p0, p2 - p0)) * (1 if side == "front" else -1)
    np.testing.assert_allclose(frame.normals[both], np.broadcast_to(facing, (both.sum(), 3)), atol=NORMAL_ATOL)


@pytest.mark.parametrize("double_sided", [False, True])
def test_triangle_wholly_behind_the_eye_draws_nothing(double_sided):
    """Projected without clipping it would appear mirrored in the middle of the view."""
    camera = raster.Camera.perspective(90.0, 0.5, 50.0, **EYE_CAMERA)
    scene = raster.Scene(camera=camera)
    for corners in ([(-1, -1, 2), (1, -1, 2), (0, 1, 2)], [(-1, -1, 2), (0, 1, 2), (1, -1, 2)]):
        scene.add(raster.Mesh(corners, [(0, 1, 2)]), raster.Material(shading="unlit", double_sided=double_sided))
    assert np.all(raster.Renderer(32, 32).render(scene).object_id == -1)


def quad(x0, x1, y0, y1, z0, z1=None):
    """Rectangle [x0, x1] x [y0, y1] facing +z, z going from z0 at y0 to z1 at y1."""
    z1 = z0 if z1 is None else z1
    return raster.Mesh([(x0, y0, z0), (x1, y0, z0), (x1, y1, z1), (x0, y1, z1)], [(0, 1, 2), (0, 2, 3)])


def test_orthographic_with_negative_near():
    """glOrtho near = -5, far = 5 from the eye: z_eye in [-5, 5] is visible, behind the eye included.

    32 x 32 pixels over [-2, 2]^2, so x maps to column 8 (x + 2) and y to row 16 - 8 y.
    """
    camera = raster.Camera.orthographic(-2, 2, -2, 2, -5, 5, **EYE_CAMERA)
    scene = raster.Scene(camera=camera)
    depth_kernel = raster.Material(shading="depth")
    scene.add(quad(-1.5, -0.5, -1, 1, 1.5), depth_kernel)  # 1.5 behind the eye: visible
    scene.add(quad(0.5, 1.5, -1.5, -1, 6), depth_kernel)  # beyond near: hidden
    scene.add(quad(0.5, 1.5, -1.5, -1, -6), depth_kernel)  # beyond far: hidden
    scene.add(quad(0.5, 1.5, -1.5, 1.5, 7, -1), depth_kernel)  # clipped by near where z > 5, i.e. y < -0.75
    frame = raster.Renderer(32, 32).render(scene)
    expected = np.full((32, 32), -1)
    expected[8:24, 4:12] = 0  # x in [-1.5, -0.5], y in [-1, 1]
    expected[4:22, 20:28] = 3  # x in [0.5, 1.5], y in [-0.75, 1.5]
    np.testing.assert_array_equal(frame.object_id, expected)
    # depth is -z_eye, negative behind the eye
    np.testing.assert_allclose(frame.depth[expected == 0], -1.5, rtol=DEPTH_RTOL)
    # window depth: z_ndc = -2 z_eye / (far - near) = -0.3, so 0.35; as grey 255 * 0.35 = 89.25
    assert np.all(frame.color[expected == 0] == 89)


def back_facing(flat):
    """Seen from +z, the back of a surface covering [-1, 1]^2 of z = 0, its normals pointing to -z.

    For flat shading one triangle with its centroid at the origin (where it is lit), else
    four triangles around a vertex at the origin (the centre pixel's centre).
    """
    if flat:
        return raster.Mesh([(-3, -3, 0), (0, 6, 0), (3, -3, 0)], [(0, 1, 2)], [(0, 0, -1)] * 3)
    return raster.Mesh([(0, 0, 0), (-2, -2, 0), (2, -2, 0), (2, 2, 0), (-2, 2, 0)],
                       [(0, 2, 1), (0, 3, 2), (0, 4, 3), (0, 1, 4)], [(0, 0, -1)] * 5)


@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong", "normals"])
def test_double_sided_back_face(shading):
    """A back face is culled when single-sided, else lit with the flipped normal.

    Orthographic 9 x 9 view of [-1, 1]^2 from (0, 0, 2), light from (1, 0, 1) in camera space.
    Flipped, n = (0, 0, 1): diffuse l.n = 1/sqrt 2, and at the centre pixel (v = n) Blinn-Phong
    s = cos(22.5 deg)^4. Unflipped, l.n < 0 would leave only ambient.
    """
    camera = raster.Camera.orthographic(-1, 1, -1, 1, 0.1, 10, eye=(0, 0, 2), target=(0, 0, 0), up=(0, 1, 0))
    light = raster.Light((1, 0, 1, 0), ambient=(0.3, 0.3, 0.3), diffuse=(1, 1, 1), specular=(1, 1, 1), space="camera")
    frames = {}
    for double_sided in (False, True):
        scene = raster.Scene(camera=camera, lights=[light], background=(0.2, 0.4, 0.6))
        scene.add(back_facing(shading == "flat"),
                  raster.Material(ambient=(0.3, 0.5, 0.7), diffuse=(0.6, 0.4, 0.2), specular=(0.2, 0.3, 0.1),
                                  shininess=4, shading=shading, double_sided=double_sided))
        frames[double_sided] = raster.Renderer(9, 9).render(scene, aovs=("normals",))
    culled, lit = frames[False], frames[True]
    assert np.all(culled.object_id == -1) and np.all(culled.color == (51, 102, 153))
    assert np.all(lit.object_id == 0)
    np.testing.assert_allclose(lit.normals.reshape(-1, 3), [[0, 0, 1]] * 81, atol=1e-6)
    if shading == "normals":  # 0.5 n + 0.5 = (0.5, 0.5, 1)
        assert np.all(lit.color[..., 2] == 255) and np.all(np.abs(lit.color[..., :2].astype(int) - 127.5) == 0.5)
        return
    s = math.cos(math.pi / 8) ** 4
    expected = np.array([0.09, 0.15, 0.21]) + np.array([0.6, 0.4, 0.2]) / math.sqrt(2) + np.array([0.2, 0.3, 0.1]) * s
    np.testing.assert_array_equal(lit.color[4, 4], np.floor(255 * expected + 0.5))


def test_sphere_depth_against_analytic():
    """Perspective view of icosphere(4) from 5 away: the depth lies between the unit sphere's and that of
    the sphere inscribed in the mesh (radius: the nearest face plane); at the centre pixel, in [4, 5 - r_in]."""
    size, fovy = 65, 30.0
    mesh = primitives.icosphere(4)
    p = mesh.positions[mesh.faces]
    face_normals = unit_rows(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]))
    r_in = np.min(np.abs(np.sum(face_normals * p[:, 0], axis=1)))
    assert 0.99 < r_in < 1
    camera = raster.Camera.perspective(fovy, 1.0, 10.0, eye=(0, 0, 5), target=(0, 0, 0), up=(0, 1, 0))
    scene = raster.Scene(camera=camera)
    scene.add(mesh, raster.Material(shading="unlit"))
    frame = raster.Renderer(size, size).render(scene)

    d = ray_directions(size, size, fovy)
    centre = np.array([0.0, 0.0, -5.0])  # the sphere's centre in eye space

    def nearest_hit(radius):
        """Ray parameter t (= -z_eye, as d has z = -1) of the near intersection with the sphere, nan if none."""
        a = np.sum(d * d, axis=-1)
        b = d @ centre
        disc = b * b - a * (centre @ centre - radius * radius)
        with np.errstate(invalid="ignore"):
            return (b - np.sqrt(disc)) / a

    outer, inner = nearest_hit(1.0), nearest_hit(r_in)
    assert frame.object_id[32, 32] == 0 and 4.0 <= frame.depth[32, 32] <= 5 - r_in
    inside = ~np.isnan(inner)
    assert inside.sum() > 1000 and np.all(frame.object_id[inside] == 0)
    slack = DEPTH_RTOL * 5
    assert np.all(frame.depth[inside] >= outer[inside] - slack) and np.all(frame.depth[inside] <= inner[inside] + slack)
    assert np.all(frame.depth[np.isnan(outer)] == 0) and np.all(frame.object_id[np.isnan(outer)] == -1)


def screen_rect(cols, rows, z, height):
    """Quad covering pixel columns cols[0]..cols[1]-1 and rows rows[0]..rows[1]-1 (edges on pixel edges)."""
    return quad(cols[0], cols[1], height - rows[1], height - rows[0], z)


def test_object_ids_and_depths_of_overlapping_objects():
    """Added in an order unrelated to depth; the nearer wins, and on equal depth the earlier-added."""
    width, height = 32, 24
    scene = raster.Scene(camera=pixel_camera(width, height))
    unlit = raster.Material(shading="unlit")
    scene.add(screen_rect((2, 20), (2, 14), -1.0, height), unlit)  # 0: depth 1
    scene.add(screen_rect((10, 28), (6, 20), 0.5, height), unlit)  # 1: depth -0.5 (behind the eye)
    scene.add(screen_rect((0, 14), (10, 24), -3.0, height), unlit)  # 2: depth 3, the farthest
    scene.add(screen_rect((14, 30), (16, 22), 0.5, height), unlit)  # 3: as deep as 1, added later
    frame = raster.Renderer(width, height).render(scene)
    expected = np.full((height, width), -1)
    expected[10:24, 0:14] = 2
    expected[2:14, 2:20] = 0
    expected[16:22, 14:30] = 3
    expected[6:20, 10:28] = 1
    np.testing.assert_array_equal(frame.object_id, expected)
    depth_of = {-1: 0.0, 0: 1.0, 1: -0.5, 2: 3.0, 3: -0.5}
    np.testing.assert_array_equal(frame.depth, np.vectorize(depth_of.get)(expected).astype(np.float32))


@pytest.mark.parametrize("first", ["A", "B"])
def test_equal_depth_faces_of_one_object_keep_the_first(first):
    """Two coplanar quads in one mesh overlap in columns 8..15: the faces listed first stay.

    The "normals" kernel tells them apart by blue: A's normal (0, 0, 1) gives 255, B's (0.8, 0, 0.6) 204.
    """
    width, height = 24, 16
    a = screen_rect((2, 16), (2, 14), -1.0, height)
    b = screen_rect((8, 22), (4, 12), -1.0, height)
    quads = [(a, (0, 0, 1)), (b, (0.8, 0, 0.6))]
    if first == "B":
        quads.reverse()
    positions = np.concatenate([q.positions for q, _ in quads])
    normals = np.concatenate([[n] * 4 for _, n in quads])
    faces = np.concatenate([quads[0][0].faces, quads[1][0].faces + 4])
    scene = raster.Scene(camera=pixel_camera(width, height))
    scene.add(raster.Mesh(positions, faces, normals), raster.Material(shading="normals"))
    blue = raster.Renderer(width, height).render(scene).color[..., 2].astype(int)
    expected = np.zeros((height, width), dtype=int)
    expected[2:14, 2:16] = 255
    expected[4:12, 8:22] = 204
    expected[4:12, 8:16] = 255 if first == "A" else 204
    np.testing.assert_array_equal(blue, expected)


@pytest.mark.parametrize("clipped_first", [True, False])
def test_equal_depth_order_holds_for_clipped_faces(clipped_first):
    """A quad reaching far past the guard band (so clipped, drawn as a fan) and a small one at the same depth.

    Clipping keeps z = -1 and w = 1 exactly, so the depths tie and the first-added object wins everywhere.
    """
    width, height = 32, 24
    huge = quad(-1e5, 1e5, -1e5, 1e5, -1.0)
    small = screen_rect((8, 16), (4, 12), -1.0, height)
    scene = raster.Scene(camera=pixel_camera(width, height))
    for mesh in ((huge, small) if clipped_first else (small, huge)):
        scene.add(mesh, raster.Material(shading="unlit"))
    ids = raster.Renderer(width, height).render(scene).object_id
    expected = np.zeros((height, width), dtype=int)
    if not clipped_first:
        expected[:] = 1
        expected[4:12, 8:16] = 0
    np.testing.assert_array_equal(ids, expected)


def test_near_and_far_planes_exactly():
    """Orthographic near 1, far 3: a quad on the near plane has window depth 0 and is drawn; one on the far
    plane has window depth 1, which fails GL_LESS against the cleared 1.0, so it is not."""
    width, height = 16, 16
    camera = raster.Camera.orthographic(0, width, 0, height, 1, 3, **EYE_CAMERA)
    scene = raster.Scene(camera=camera, background=(0.5, 0.5, 0.5))
    scene.add(screen_rect((0, 8), (0, 16), -1.0, height), raster.Material(shading="depth"))
    scene.add(screen_rect((8, 16), (0, 16), -3.0, height), raster.Material(shading="depth"))
    frame = raster.Renderer(width, height).render(scene)
    assert np.all(frame.object_id[:, :8] == 0) and np.all(frame.object_id[:, 8:] == -1)
    assert np.all(frame.color[:, :8] == 0) and np.all(frame.depth[:, :8] == 1.0)


def test_empty_scene_is_background():
    frame = raster.Renderer(10, 7).render(raster.Scene(background=(0.2, 0.4, 2.0)), aovs=("normals",))
    assert np.all(frame.color == (51, 102, 255)) and np.all(frame.object_id == -1)
    assert np.all(frame.depth == 0) and np.all(frame.normals == 0)
