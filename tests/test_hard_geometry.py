"""Geometry that is legal but hard: rendered correctly, without error.

Coverage is checked against an analytic answer: each triangle is clipped to
near <= -z <= far in eye space (exact, in float64), projected, and a pixel
centre is expected drawn when it lies more than MARGIN px inside the projected
polygon and undrawn when more than MARGIN px outside; only centres within
MARGIN of an edge (where the 1/256 px snapping decides) are not compared.
Depth is checked against the ray-plane intersection at the pixel centre.
Where a scene needs no guard-band clipping the engine is also compared with
the reference rasterizer (tests/reference.py) pixel for pixel.
"""

import math

import numpy as np
import pytest

import reference
from tolerances import DEPTH_RTOL
from raster import Camera, Light, Material, Mesh, Renderer, Scene
from scenes import grid_mesh

WIDTH, HEIGHT = 96, 64
FOVY = 60.0
# Snapping moves a vertex by at most 1/512 px per axis; 0.01 px leaves room for that.
MARGIN = 0.01
UNLIT = Material(shading="unlit", diffuse=(0.4, 0.6, 0.8), double_sided=True)


def eye_camera(near, far, fovy=FOVY):
    """The eye at the origin looking down -z with +y up: eye space is world space."""
    return Camera.perspective(fovy, near=near, far=far, eye=(0, 0, 0), target=(0, 0, -1), up=(0, 1, 0))


def clip_to_depth_range(polygon, near, far):
    """Clip an eye-space polygon to near <= -z <= far."""
    return reference.clip_polygon(polygon, (lambda p: -p[2] - near, lambda p: far + p[2]))


def pixel_centres(width, height):
    ys, xs = np.mgrid[0:height, 0:width] + 0.5
    return xs, ys


def analytic_coverage(triangle, near, far, width=WIDTH, height=HEIGHT, fovy=FOVY):
    """(inside, unsure) (H, W) masks of an eye-space triangle under eye_camera, either winding."""
    inside = np.zeros((height, width), dtype=bool)
    unsure = np.zeros((height, width), dtype=bool)
    polygon = clip_to_depth_range([np.asarray(p, dtype=float) for p in triangle], near, far)
    if not polygon:
        return inside, unsure
    f = 1.0 / math.tan(math.radians(fovy) / 2.0)
    aspect = width / height
    points = np.array([((f / aspect * p[0] / -p[2]) * 0.5 * width + 0.5 * width,
                        (0.5 - f * p[1] / -p[2] * 0.5) * height) for p in polygon])
    return polygon_coverage(points, width, height)


def polygon_coverage(points, width, height):
    """(inside, unsure) masks of a convex screen-space polygon (K, 2), either winding."""
    xs, ys = pixel_centres(width, height)
    signed_area = np.sum(points[:, 0] * np.roll(points[:, 1], -1) - np.roll(points[:, 0], -1) * points[:, 1])
    if signed_area == 0:
        return np.zeros(xs.shape, dtype=bool), np.zeros(xs.shape, dtype=bool)
    distance = np.full(xs.shape, np.inf)
    for a, b in zip(points, np.roll(points, -1, axis=0)):
        edge = b - a
        length = math.hypot(*edge)
        if length > 0:
            distance = np.minimum(distance, np.sign(signed_area) * (edge[0] * (ys - a[1]) - edge[1] * (xs - a[0]))
                                  / length)
    return distance > MARGIN, np.abs(distance) <= MARGIN


def analytic_depth(triangle, width=WIDTH, height=HEIGHT, fovy=FOVY):
    """-z of the triangle's plane along each pixel centre's ray (eye_camera)."""
    p0, p1, p2 = (np.asarray(p, dtype=float) for p in triangle)
    normal = np.cross(p1 - p0, p2 - p0)
    xs, ys = pixel_centres(width, height)
    tan = math.tan(math.radians(fovy) / 2.0)
    rays = np.stack([(xs / width * 2 - 1) * tan * width / height, (1 - ys / height * 2) * tan, -np.ones(xs.shape)], -1)
    with np.errstate(divide="ignore", invalid="ignore"):
        return (normal @ p0) / (rays @ normal)


def render_triangles(triangles, near, far, material=UNLIT, width=WIDTH, height=HEIGHT):
    scene = Scene(camera=eye_camera(near, far))
    for triangle in triangles:
        scene.add(Mesh(np.asarray(triangle, dtype=float), [[0, 1, 2]]), material)
    return scene, Renderer(width, height).render(scene)


def analytic_frame(triangles, near, far):
    """(object id, unsure, depth) (H, W): the nearest triangle covering each pixel centre, -1 for none."""
    ids = np.full((HEIGHT, WIDTH), -1)
    unsure = np.zeros((HEIGHT, WIDTH), dtype=bool)
    depth = np.full((HEIGHT, WIDTH), np.inf)
    for k, triangle in enumerate(triangles):
        inside, edge = analytic_coverage(triangle, near, far)
        d = analytic_depth(triangle)
        # a depth tie between two triangles is the depth test's to decide, not ours
        unsure |= edge | (inside & np.isclose(d, depth, rtol=1e-6))
        nearer = inside & (d < depth)
        ids[nearer] = k
        depth[nearer] = d[nearer]
    return ids, unsure, depth


def assert_matches_analytic(triangles, near, far, min_drawn=1):
    """Render the triangles, one object each; check coverage, ids and depth against the analytic answer."""
    scene, frame = render_triangles(triangles, near, far)
    ids, unsure, depth = analytic_frame([np.asarray(t, dtype=float) for t in triangles], near, far)
    wrong = (frame.object_id != ids) & ~unsure
    assert not wrong.any(), f"{wrong.sum()} pixels differ from the analytic answer, e.g. {np.argwhere(wrong)[:3]}"
    drawn = ids >= 0
    assert drawn.sum() >= min_drawn
    sure = drawn & ~unsure
    assert np.allclose(frame.depth[sure], depth[sure], rtol=DEPTH_RTOL, atol=0)
    seen = frame.object_id >= 0
    assert np.all((frame.depth[seen] >= near * (1 - DEPTH_RTOL)) & (frame.depth[seen] <= far * (1 + DEPTH_RTOL)))
    assert (frame.color[seen] == (102, 153, 204)).all()
    return int(drawn.sum())


# ---- the near plane and the eye plane ----

@pytest.mark.parametrize("triangle", [
    # a floor from 5 behind the eye to 20 in front: crosses the near plane and the eye plane
    [(-20, -1, 5), (20, -1, 5), (0, -1, -20)],
    # one vertex behind the eye, two in front
    [(-1, -1, -2), (1, -1, -2), (0, 1, 3)],
    # two vertices behind, one in front, high above and to the side
    [(-3, 2, 4), (3, 2, 4), (0.5, -0.5, -2)],
], ids=["floor", "one-behind", "two-behind"])
def test_triangles_crossing_the_near_plane(triangle):
    assert_matches_analytic([triangle], near=0.5, far=50.0, min_drawn=200)


@pytest.mark.parametrize("triangle", [
    [(-1, -1, 0), (1, -1, -2), (0, 1, -2)],  # one vertex on the eye plane (w = 0), off-axis
    [(-1, -1, 0), (1, -1, 0), (0, 1, -2)],  # two vertices with w = 0
    [(0.5, -1, 0), (-2, 1, 0), (1, 1, -3)],
], ids=["one-w0", "two-w0", "two-w0-skew"])
def test_vertices_exactly_on_the_eye_plane(triangle):
    assert_matches_analytic([triangle], near=0.1, far=20.0, min_drawn=200)


def test_a_triangle_through_the_eye_draws_nothing():
    # its plane contains the eye, so it projects to a line; a vertex at the eye itself has w = 0 and x = y = 0
    _, frame = render_triangles([[(0, 0, 0), (1, -1, -2), (0, 1, -2)], [(0, 0, 2), (0, 0, -5), (1, 1, -3)]],
                                near=0.1, far=20.0)
    assert (frame.object_id == -1).all()


@pytest.mark.parametrize("triangle", [
    [(-1, -1, 2), (1, -1, 2), (0, 1, 2)],  # the mirror image of a triangle in front: projects onto the screen
    [(-1e6, -1e6, 1), (1e6, -1e6, 1), (0, 1e6, 1)],  # huge, just behind the eye
    [(-1, -1, 0.0), (1, -1, 1e-9), (0, 1, 3)],  # touching the eye plane from behind
])
def test_triangles_entirely_behind_the_camera_draw_nothing(triangle):
    _, frame = render_triangles([triangle], near=0.1, far=20.0)
    assert (frame.object_id == -1).all()


# ---- extreme coordinates ----

SOLID = [[(-1.0, -1.2, -3.0), (1.5, -0.8, -4.0), (0.2, 1.1, -2.5)], [(-2.0, 0.5, -5.0), (0.5, 0.1, -2.2), (-0.3, 1.6, -4.4)]]


@pytest.mark.parametrize("scale", [1e7, 1e-7])
def test_coordinates_from_1e_minus_7_to_1e7(scale):
    """Two overlapping triangles and the camera's range, all scaled: coverage, occlusion and depth hold."""
    triangles = [np.array(t) * scale for t in SOLID]
    assert assert_matches_analytic(triangles, near=0.5 * scale, far=10.0 * scale, min_drawn=800)


def test_a_floor_1e7_wide_seen_from_one_unit_above():
    # clip-space coordinates of 1e7 and more: the guard band and the far plane cut it to the horizon
    floor = [(-1e7, -1.0, 1e7), (1e7, -1.0, 1e7), (0.0, -1.0, -1e7)]
    drawn = assert_matches_analytic([floor], near=0.1, far=1e3, min_drawn=WIDTH * HEIGHT // 3)
    assert drawn <= WIDTH * HEIGHT // 2  # nothing above the horizon


@pytest.mark.parametrize("triangle, expected", [
    # covering the whole viewport, corners a million viewport widths out
    ([(-1e7, -1e7, -5), (1e7, -1e7, -5), (0, 1e7, -5)], "all"),
    # the lower edge crosses the viewport: y = 0.1 x + 0.3 on the plane z = -5
    ([(-1e7, -1e6 + 0.3, -5), (1e7, 1e6 + 0.3, -5), (0, 1e7, -5)], "part"),
    # a slanted huge triangle crossing the near plane, one corner far behind
    ([(-1e7, -2, 1e7), (1e7, 3, -1e7), (0, 1e7, -1e7)], "part"),
])
def test_triangles_much_larger_than_the_viewport(triangle, expected):
    drawn = assert_matches_analytic([triangle], near=0.1, far=1e8, min_drawn=100)
    assert (drawn == WIDTH * HEIGHT) == (expected == "all")


# ---- slivers and shared vertices ----

def test_slivers_match_the_reference(assert_matches_reference):
    """Needles 0.002-0.5 px wide and 5-60 px long at random angles, each its own object at its own depth."""
    rng = np.random.default_rng(7)
    width, height = 80, 64
    camera = Camera.orthographic(0, width, 0, height, 0.5, 100.0, eye=(0, 0, 10), target=(0, 0, 0))
    scene = Scene(camera=camera)
    for k in range(60):
        start = rng.uniform((5, 5), (width - 5, height - 5))
        angle = rng.uniform(0, 2 * math.pi)
        direction = np.array([math.cos(angle), math.sin(angle)])
        end = start + direction * rng.uniform(5, 60)
        thickness = 10 ** rng.uniform(-2.7, -0.3)
        tip = (start + end) / 2 + thickness * np.array([-direction[1], direction[0]])
        z = -k * 0.5  # ortho camera units are pixels; depth order fixed by k
        scene.add(Mesh([(*start, z), (*end, z), (*tip, z)], [[0, 1, 2]]), UNLIT)
    frame = Renderer(width, height).render(scene)
    assert_matches_reference(frame, reference.render(scene, width, height))


def fan(count, radius, centre=(0.0, 0.0)):
    """A disk of `count` triangles around one centre vertex (index 0), counter-clockwise seen from +z."""
    angles = np.linspace(0, 2 * math.pi, count, endpoint=False) + 0.123
    rim = np.column_stack([centre[0] + radius * np.cos(angles), centre[1] + radius * np.sin(angles),
                           np.zeros(count)])
    positions = np.vstack([(centre[0], centre[1], 0.0), rim])
    k = np.arange(count)
    return positions, np.column_stack([np.zeros(count, dtype=int), 1 + k, 1 + (k + 1) % count])


def test_a_vertex_shared_by_thousands_of_faces():
    """4,000 faces around one vertex, slivers 0.04 px wide at the rim: a closed disk, each pixel drawn once."""
    width = height = 64
    count = 4000
    # orthographic, 1 unit = 1 px, centre off the pixel grid
    camera = Camera.orthographic(0, width, 0, height, 0.5, 10.0, eye=(0, 0, 5), target=(0, 0, 0))
    positions, faces = fan(count, 28.0, centre=(31.7, 32.3))
    mesh = Mesh(positions, faces)
    assert np.allclose(mesh.normals, (0, 0, 1))  # every face's normal, averaged over 4,000 of them
    light = Light(position=(0, 0, 1, 0), ambient=(0.1, 0.1, 0.1), diffuse=(1, 1, 1), specular=(0, 0, 0))
    renderer = Renderer(width, height)
    scene = Scene(camera=camera, lights=[light])
    scene.add(mesh, Material(ambient=(1, 1, 1), diffuse=(0.5, 0.25, 0.0), shading="phong"))
    frame = renderer.render(scene)
    # the polygon on screen: y flips (row 0 at the top)
    rim = np.column_stack([positions[1:, 0], height - positions[1:, 1]])
    inside, unsure = polygon_coverage(rim, width, height)
    drawn = frame.object_id == 0
    assert not ((drawn != inside) & ~unsure).any() and inside.sum() > 2000
    # lit head-on: k_a I_a + k_d I_d (l.n = 1) = (0.6, 0.35, 0.1)
    assert (frame.color[drawn] == (153, 89, 26)).all()
    # each pixel once: faces k = 0..3 (mod 4) drawn in separate passes, as separate objects; adjacent faces,
    # the only ones sharing an edge, are never in the same pass
    times_drawn = np.zeros((height, width), dtype=int)
    for residue in range(4):
        part = Scene(camera=camera)
        part.add(Mesh(positions, faces[residue::4]), UNLIT)
        times_drawn += renderer.render(part).object_id == 0
    assert times_drawn.max() == 1
    assert np.array_equal(times_drawn == 1, drawn)


# ---- non-manifold and inconsistently wound meshes ----

def test_non_manifold_meshes_are_drawn_as_given(assert_matches_reference):
    # three pages on one spine (an edge shared by three faces), a bow tie (two faces sharing only a vertex),
    # and a face listed twice
    positions = [(0, -1, 0), (0, 1, 0), (1.2, 0, 0.3), (-1.1, 0.2, 0.4), (0.2, 0.1, -1.2),
                 (1.5, 1.5, 0), (2.5, 1.0, 0), (2.5, 2.0, 0), (0.5, 1.0, 0), (0.5, 2.0, 0)]
    faces = [[0, 2, 1], [0, 1, 3], [0, 4, 1], [5, 6, 7], [5, 9, 8], [5, 6, 7]]
    scene = Scene(camera=Camera.perspective(50, 0.5, 20, eye=(0.5, 0.4, 4.0), target=(0.5, 0.3, 0)),
                  lights=[Light((0.3, 0.5, 1.0, 0.0))])
    scene.add(Mesh(positions, faces), Material(shading="phong", double_sided=True))
    width, height = 90, 70
    frame = Renderer(width, height).render(scene)
    assert_matches_reference(frame, reference.render(scene, width, height))


def test_inconsistently_wound_meshes_are_drawn_as_given():
    """A square of one counter-clockwise and one clockwise triangle: culling keeps one, double-sided both."""
    width = height = 40
    camera = Camera.orthographic(0, width, 0, height, 0.5, 10.0, eye=(0, 0, 5), target=(0, 0, 0))
    corners = [(8.3, 8.3, 0), (31.7, 8.3, 0), (31.7, 31.7, 0), (8.3, 31.7, 0)]
    lit = Light(position=(0, 0, 1, 0), ambient=(0, 0, 0))
    images = {}
    for double_sided in (False, True):
        scene = Scene(camera=camera, lights=[lit])
        # (0, 1, 2) counter-clockwise seen from the camera; (0, 2, 3) listed clockwise
        scene.add(Mesh(corners, [[0, 1, 2], [0, 3, 2]]),
                  Material(ambient=(0, 0, 0), diffuse=(0.6, 0.6, 0.6), shading="flat", double_sided=double_sided))
        images[double_sided] = Renderer(width, height).render(scene)
    xs, ys = pixel_centres(width, height)
    y_up = height - ys
    square = (xs > 8.3) & (xs < 31.7) & (y_up > 8.3) & (y_up < 31.7)
    below_diagonal = y_up < xs  # the counter-clockwise half, under the diagonal from (8.3, 8.3) to (31.7, 31.7)
    near_diagonal = np.abs(y_up - xs) < 0.01
    single, double = images[False].object_id == 0, images[True].object_id == 0
    assert np.array_equal(single[~near_diagonal], (square & below_diagonal)[~near_diagonal])
    assert np.array_equal(double, square)
    # both sides face the light: the back face's normal is flipped toward the viewer
    assert (images[True].color[double] == 153).all()


# ---- many objects, huge meshes ----

@pytest.mark.slow  # 10,000 objects packed and drawn: about 2 s
def test_ten_thousand_objects_of_one_triangle():
    """A 100 x 100 grid of one-triangle objects, each in its own 4 x 4 px cell, at a depth of its own."""
    width = height = 400
    camera = Camera.orthographic(0, width, 0, height, 0.5, 100.0, eye=(0, 0, 50), target=(0, 0, 0))
    scene = Scene(camera=camera, lights=[Light((0.2, 0.3, 1.0, 0.0))])
    material = Material(ambient=(0, 0, 0), diffuse=(0.8, 0.8, 0.8), shading="flat")
    corners = np.array([(0.3, 0.4, 0), (3.6, 0.6, 0), (1.5, 3.7, 0)])
    triangle = Mesh(corners, [[0, 1, 2]])
    for k in range(10_000):
        row, col = divmod(k, 100)
        transform = np.eye(4)
        transform[:3, 3] = (4 * col, 4 * row, -k * 1e-3)
        assert scene.add(triangle, material, transform) == k
    frame = Renderer(width, height).render(scene)
    # one unit is one pixel, so every cell holds the same pixels of its triangle: object k's cell is
    # rows 396 - 4 row .. 399 - 4 row (row 0 of the image at the top), columns 4 col .. 4 col + 3
    inside, unsure = polygon_coverage(np.column_stack([corners[:, 0], 4 - corners[:, 1]]), 4, 4)
    assert not unsure.any() and inside.sum() >= 4
    ids = np.arange(10_000).reshape(100, 100)[::-1]  # image rows run down, object rows up
    expected = np.where(np.tile(inside, (100, 100)), np.kron(ids, np.ones((4, 4), dtype=int)), -1)
    assert np.array_equal(frame.object_id, expected)
    # flat, lit at l.n = 1 / |(0.2, 0.3, 1)|: 0.8 * 0.9407 = 0.7526 -> 192
    assert (frame.color[expected >= 0] == 192).all()
    assert np.allclose(frame.depth[expected >= 0], 50 + np.kron(ids, np.ones((4, 4)))[expected >= 0] * 1e-3)


@pytest.mark.slow
def test_a_mesh_of_ten_million_triangles():
    """10,008,338 triangles (2237^2 quads), 5 million vertices: about 10 s and 3.5 GB here."""
    mesh = grid_mesh(2237)
    assert len(mesh.faces) >= 10_000_000
    width = height = 256
    camera = Camera.orthographic(-1.25, 1.25, -1.25, 1.25, 0.1, 10.0, eye=(0, 0, 3), target=(0, 0, 0))
    scene = Scene(camera=camera, lights=[Light((0, 0, 1, 0))], background=(0, 0, 1))
    scene.add(mesh, Material(ambient=(0.2, 0.2, 0.2), diffuse=(0.8, 0.4, 0.0), shading="phong"))
    frame = Renderer(width, height).render(scene)
    # pixel centres with |x|, |y| < 1 are on the square, the others are not (none is within 0.1 px of its edge)
    centres = (np.arange(width) + 0.5) / width * 2.5 - 1.25
    inside = np.abs(centres)[:, None] < 1
    inside = inside & inside.T
    assert np.array_equal(frame.object_id == 0, inside)
    # every covered pixel lit head-on: k_d I_d = (0.8, 0.4, 0) (the light has no ambient)
    assert (frame.color[inside] == (204, 102, 0)).all() and (frame.color[~inside] == (0, 0, 255)).all()
    assert np.allclose(frame.depth[inside], 3.0)


@pytest.mark.parametrize("size, far", [(1e18, 1e19), (1e30, 10.0)])
def test_a_triangle_1e18_wide_next_to_the_eye(size, far):
    # its bottom edge, 1e-3 in front of the eye, runs from x = -size to +size: x / w reaches 1e21 and more;
    # it covers the whole view (the depth of every pixel is under 2.5, well resolved however far is)
    assert_matches_analytic([[(-size, -1, -1e-3), (size, -1, -1e-3), (0, size, -size)]], near=1e-4, far=far,
                            min_drawn=WIDTH * HEIGHT)


def test_a_collinear_face_that_snapping_gives_a_pixel_shades_finitely():
    # found by the fuzz campaign: three collinear corners whose snapped projection has area, so one pixel
    # was covered, but whose barycentric planes are rounding noise (their sum is 0 at that pixel); a face
    # on a line is now drawn by no stage (limits.ON_A_LINE), and the frame stays finite
    corners = np.array([[-5.849234022996445, -5.849234022996445, 9.41976439440976],
                        [-5.849234022996445, -5.849234022996445, 0.0],
                        [-5.849234022996445, -5.849234022996445, -5.849234022996445]])
    transform = np.array([[0.9999460358078219, -1.149354977475831, 0.0, 0.0],
                          [-1.1691806273135699, -0.6072601032552236, -1.2364978040730588, 0.0],
                          [0.9196702894854917, 0.47766706179261653, -1.5719647516794082, 0.0],
                          [0.0, 0.0, 0.0, 1.0]])
    scene = Scene(camera=Camera.perspective(fovy=112.141653825251, target=(-0.542919237923066, 0.0, 0.0)),
                  lights=[Light()])
    scene.add(Mesh(corners, [[0, 2, 1]]), Material(), transform)
    frame = Renderer(9, 38).render(scene, aovs=("normals",))
    assert (frame.object_id == -1).all()
    assert np.all(np.isfinite(frame.depth)) and np.all(np.isfinite(frame.normals))


# about a second each, the reference's: the fast loop draws the first seed, CI all six
@pytest.mark.parametrize("seed", [0] + [pytest.param(seed, marks=pytest.mark.slow) for seed in range(1, 6)])
def test_faces_through_the_eye_match_the_reference_under_its_edge_on_rule(seed, assert_matches_reference):
    # found by the fuzz campaign (seeds 1031, 4343): a face in the plane y = 0 (corner y of 4e-288, 0,
    # 1.4e-45) seen by a camera at y = 0, rolled so that the plane projects onto a slanted line that
    # snapping gives a pixel or two; the reference's barycentric solve is singular there. The point seen
    # is any of a segment of the face: its depth lies between the corners' (the rule tests/reference.py
    # states), checked here by hand as well.
    rng = np.random.default_rng(seed)
    drawn_any = 0
    for _ in range(200):
        camera = Camera.perspective(50.0, 0.375, 7.0, eye=(0.0, 0.0, 3.0), target=(rng.uniform(-1, 1), 0.0, 0.0),
                                    up=tuple(rng.normal(size=3)))
        corners = np.column_stack([rng.uniform(-2, 2, 3), [4e-288, 0.0, 1.4e-45], rng.uniform(-2, 2, 3)])
        scene = Scene(camera=camera, lights=[Light(position=(1, 1, 1, 0))])
        scene.add(Mesh(corners, [[0, 1, 2]]), Material(shading=("phong", "gouraud", "flat")[seed % 3],
                                                       double_sided=True))
        width, height = int(rng.integers(4, 40)), int(rng.integers(4, 40))
        frame = Renderer(width, height).render(scene, aovs=("normals",))
        drawn = frame.object_id == 0
        if not drawn.any():
            continue
        drawn_any += 1
        eye_depth = -(camera.view_from_world @ np.column_stack([corners, np.ones(3)]).T)[2]
        low, high = np.clip([eye_depth.min(), eye_depth.max()], camera.near, camera.far)
        assert np.all((low * (1 - DEPTH_RTOL) <= frame.depth[drawn]) & (frame.depth[drawn] <= high * (1 + DEPTH_RTOL)))
        assert np.all(np.isfinite(frame.normals))
        ref = reference.render(scene, width, height)
        assert ref.undecided_normal[drawn].all() or scene.objects[0].material.shading == "flat"
        assert_matches_reference(frame, ref)
    assert drawn_any >= 1  # the search found faces the engine draws: the check above ran


def test_a_light_in_a_faces_plane_lights_it_with_or_without_the_specular_term(assert_matches_reference):
    # found by the fuzz campaign (seed 1030): a flat Blinn-Phong face in the plane x = 0 (corner x of 0,
    # 2.6e-103, 2.2e-313) under a point light at the origin, in that plane: n.l is a rounding error whose
    # sign two float orders round apart, so the specular term may count or not. The colour is one of the
    # two, each computed here from the lighting contract by hand.
    corners = np.array([[0.0, -1.0, -1.0], [2.6e-103, 1.0, -1.5], [2.2e-313, 0.2, 1.0]])
    light = Light(position=(0, 0, 0, 1), ambient=(0.1, 0.1, 0.1), diffuse=(0.5, 0.5, 0.5), specular=(1, 1, 1))
    material = Material(shading="flat", model="blinn-phong", ambient=(0.2, 0.2, 0.2), diffuse=(0.6, 0.6, 0.6),
                        specular=(0.6, 0.6, 0.6), shininess=1.0, double_sided=True)
    scene = Scene(camera=Camera.perspective(60.0, 0.5, 20.0, eye=(4, 0.5, 0.2), target=(0, 0, 0), up=(0, 1, 0)),
                  lights=[light])
    scene.add(Mesh(corners, [[0, 1, 2]]), material)
    frame = Renderer(32, 32).render(scene, aovs=("normals",))
    drawn = frame.object_id == 0
    assert drawn.sum() > 20
    # n.l ~ 0: no diffuse; ambient 0.02; the specular term at the centroid (f = 1: attenuation 1, 0, 0)
    centroid = corners.mean(axis=0)
    view = scene.camera.view_from_world
    p = (view @ np.append(centroid, 1))[:3]
    to_light = (view @ [0, 0, 0, 1])[:3] - p
    normal = view[:3, :3] @ np.cross(corners[1] - corners[0], corners[2] - corners[0])
    normal /= np.linalg.norm(normal)
    normal *= np.sign(normal @ -p)  # the side the camera sees
    h = to_light / np.linalg.norm(to_light) - p / np.linalg.norm(p)
    specular = 0.6 * max(normal @ (h / np.linalg.norm(h)), 0.0)
    without, with_ = round(255 * 0.02), round(255 * (0.02 + specular))
    assert with_ - without > 5  # the two readings are far apart: the rule decides something
    colours = frame.color[drawn][:, 0].astype(int)
    assert np.all((np.abs(colours - without) <= 1) | (np.abs(colours - with_) <= 1)), np.unique(colours)
    ref = reference.render(scene, width=32, height=32)
    assert ref.undecided_colour[drawn].all()


def test_a_point_light_at_a_vertex_to_within_rounding_leaves_the_gouraud_face_s_colour_undecided(
        assert_matches_reference):
    # found by the fuzz campaign (seed 5024): a Gouraud face with a corner at (1.2e-38, 6.5e-88, 4.2e-103)
    # under a point light at the origin. In eye space the two are 1.2e-38 apart: float64 names the direction
    # between them (along x), float32 cannot (its square underflows): the engine's vertex has no diffuse, the
    # reference's has, and the colour interpolated across the face differs by up to 109. The light's
    # direction there is undecided; lit from anywhere else the face is compared as before.
    corners = [[0.0, 1.25, 1.125], [1.1754943508222875e-38, 6.515806104449955e-88, 4.1819643676872054e-103],
               [-1.0, 1.0, 2.0]]
    camera = Camera.orthographic(-1.0, 1.0, -1.0, 1.0, 0.0, 4.0, eye=(0, 0, -3), target=(0, 0, 0), up=(0, 1, 0))
    material = Material(ambient=(0, 0, 0), diffuse=(0, 0, 1), specular=(0, 0, 0), shininess=1.0, shading="gouraud")
    for light_at, undecided in (((0.0, 0.0, 0.0), True), ((1e-3, 0.0, 0.0), False), ((0.0, 0.0, 1e-7), True)):
        scene = Scene(camera=camera, background=(0, 0, 0),
                      lights=[Light(position=(*light_at, 1.0), ambient=(0, 0, 0), diffuse=(0, 0, 1), specular=(0, 0, 0))])
        scene.add(Mesh(corners, [[0, 1, 2]]), material)
        frame = Renderer(8, 8).render(scene)
        ref = reference.render(scene, 8, 8)
        drawn = ref.object_id == 0
        assert drawn.sum() >= 4
        if light_at == (0.0, 0.0, 0.0):  # the case found: the reference lights it blue, the engine not
            assert ref.color[drawn][:, 2].max() > 40 and frame.color[drawn][:, 2].max() < 5
        assert ref.undecided_colour[drawn].all() if undecided else not ref.undecided_colour[drawn].any()
        assert_matches_reference(frame, ref)
    assert_matches_reference(frame, ref)


def test_edge_on_is_judged_from_the_cameras_centre_of_projection(assert_matches_reference):
    # found by the fuzz campaign (seed 4343): an orthographic camera's eye lies in this face's plane, but
    # its rays run parallel down the view axis, so the face is seen at an angle, not edge-on; the
    # reference first took the eye as every camera's centre and compared the face's normals as if edge-on
    perspective = Camera.perspective(50.0, 0.5, 20.0).clip_from_view(8, 8)
    ortho = Camera.orthographic(-1, 1, -1, 1, 0.0, 3.0).clip_from_view(8, 8)
    assert np.allclose(np.abs(reference.centre_of_projection(perspective)), [0, 0, 0, 1])
    assert np.allclose(np.abs(reference.centre_of_projection(ortho)), [0, 0, 1, 0])
    camera = Camera.orthographic(-1.0, 1.0, -1.0, 1.0, 0.0, 3.0, eye=(0.0, 0.0, 3.0), target=(0.0, 1.0, 0.0),
                                 up=(0.0, 0.0, 1.0))
    scene = Scene(camera=camera, lights=[])
    corners = [[0.65625, 0.0078125, 0.015625], [5.4e-31, 1.2e-38, -2.0], [-1.0, 0.6875, 0.625], [2.2e-311, 1.8e-156, 0.5]]
    scene.add(Mesh(corners, [[0, 1, 2], [2, 1, 3]]), Material(shading="unlit"))
    frame = Renderer(8, 8).render(scene, aovs=("normals",))
    ref = reference.render(scene, 8, 8)
    face = (ref.object_id == 0) & (ref.face_id == 1)
    assert face.any() and not ref.undecided_normal[face].any()
    assert_matches_reference(frame, ref)


def test_a_face_before_the_near_plane_that_a_far_plane_of_1e30_leaves_unclipped(assert_matches_reference):
    # found by the fuzz campaign (seed 5001): with far / near near 1e30 an orthographic projection's
    # (f + n) / (f - n) rounds to 1, so the near plane is lost and this face, wholly between the eye and
    # it (eye-space depths 0.61 to 3.03 against near = 3.59), is not clipped, in float64 as in GL's float32.
    # It is drawn, and the depth it writes is its corners' clamped to [near, far] (near), not below near.
    near = 3.594343508303389
    camera = Camera.orthographic(-0.5, 0.5, -0.9, 0.9, near, 1e30, eye=(0.0, -3.0, 0.0), target=(0.0, 0.0, 0.0),
                                 up=(0.0, 0.0, 0.4243672656140587))
    scene = Scene(camera=camera, lights=[])
    corners = [[2.4999999999999996, -2.3914883320071, -2.3584603758737654], [0.09375, 0.03125, 0.0625],
               [-1.0, 0.0, 0.5]]
    scene.add(Mesh(corners, [[0, 1, 2]]), Material(shading="unlit"))
    frame = Renderer(8, 8).render(scene, aovs=("depth",))
    drawn = frame.object_id == 0
    assert drawn.sum() >= 10
    assert (frame.depth[drawn] == np.float32(near)).all(), np.unique(frame.depth[drawn])
    assert_matches_reference(frame, reference.render(scene, 8, 8))


# Slivers whose corners lie on a line to within 1e-64 (fuzzing seed 5018): the near plane at the
# orthographic eye cuts them, and the clipped corners' rounding gave each one pixel, whose normal, depth and
# colour were the rounding's (a Gouraud one's (255, 0, 0) where its vertices are at most 0.39 red: weights
# extrapolated by barycentric planes that no plane backs). Neither the engine nor the reference draws such
# a face (limits.ON_A_LINE); the reference takes one that is merely too thin to name a plane for in eye
# space as edge-on (planeless).
SLIVER = [[3.24005801118106e-64, 1.5, 2.4928852161024074e-98],
          [2.2688257224884752e-147, 2.1620700367339834e-169, 1.9633135681469093e-204],
          [0.0, 0.5, 1.2669665896782373e-271]]
TURNED = [[2.1620700367339834e-169, 1.9633135681469093e-204, 2.2688257224884752e-147]]
GOURAUD_SLIVER = [[3.24005801118106e-64, 1.1445376755919194, 2.4928852161024074e-98],
                  [2.1620700367339834e-169, 1.9633135681469093e-204, -2.2688257224884752e-147],
                  [0.0, 1.0, -1.2669665896782373e-271]]


@pytest.mark.parametrize("eye, up, positions, face, transform, material", [
    ((0.0, -0.2681530940568737, 2.987991619490879), (0.75, 0.01, -0.58984375), SLIVER, [0, 1, 2],
     [[0.026238978130652655, 1.9993113974833026, 0.0, -0.3818355260098123],
      [0.9985118512355382, -0.052417908807496, -0.04782440434799511, 0.3203125],
      [-0.04780793834539832, 0.002509726999597067, -0.998855758530109, -0.05859375], [0, 0, 0, 1]],
     Material(shading="flat")),
    ((0.0, -0.6160907041063076, 2.9360572617566225), (0.751953125, 0.01, -0.58984375),
     SLIVER[:1] + TURNED + SLIVER[2:], [2, 0, 1],
     [[-0.8270042849013479, 1.1243912357445875, 0.0, 0.6181644739901877],
      [0.5620775032900047, 1.653661070595811, -0.020497467996159962, 0.3179675258444672],
      [-0.011523586684918718, -0.03390298772490507, -0.9997899048328835, -0.05859375], [0, 0, 0, 1]],
     Material(shading="flat")),
    ((0.0, -0.2569937554383481, 2.9889720991781936), (0.7515935125846656, 0.01, -0.5907189503798546),
     GOURAUD_SLIVER, [0, 1, 2],
     [[-0.7443038564112131, 1.0074541112767061, 4.835977445130373e-215, 0.6181644739901877],
      [0.5058397362192033, 1.481591759818666, -0.023211346578800474, 0.3179675258444672],
      [-0.011744385598365017, -0.034399007592258925, -0.9997305804015394, -0.05885126775092275], [0, 0, 0, 1]],
     Material(ambient=(0, 0, 0), diffuse=(0, 0, 0), specular=(0.7599741738345245, 0, 0),
              shininess=16.568752440087, shading="gouraud", double_sided=True)),
])
def test_a_sliver_on_a_line_to_within_rounding_is_drawn_by_neither(eye, up, positions, face, transform, material):
    scene = Scene(camera=Camera.orthographic(-2.19921875, 2.19921875, -3.86831066977745, 3.86831066977745, 0.0,
                                             4.0, eye=eye, target=(0, 0, 0), up=up),
                  lights=[Light((0, 0, 0, 1), ambient=(0, 0, 0), diffuse=(0, 0, 0), specular=(0.5146413469540995, 0, 0),
                                attenuation=(0.21033513534999626, 0, 0))])
    scene.add(Mesh(positions, [face]), material, np.array(transform))
    assert reference.on_a_line(np.array(positions)[face])  # a line to within 1e-64
    frame = Renderer(46, 66).render(scene, aovs=("normals",))
    ref = reference.render(scene, 46, 66)
    # before: one pixel each, its normal, depth or colour the rounding's
    assert (frame.object_id < 0).all() and (ref.object_id < 0).all()


def test_a_thin_face_with_a_plane_is_still_drawn():
    """The rule takes only faces on a line to within rounding: one 0.02 px tall across a row of pixel
    centres draws its middle half of that row."""
    scene = Scene(camera=Camera.orthographic(-1, 1, -1, 1, 0.5, 5.0, eye=(0, 0, 3), target=(0, 0, 0)))
    row = 1.0 / 64.0  # the centre of pixel row 31 of 64, in world units (1 px = 1 / 32)
    scene.add(Mesh([[-0.9, row - 0.0003, 0.0], [0.9, row - 0.0003, 0.0], [0.0, row + 0.0003, 0.0]], [[0, 1, 2]]),
              Material(shading="unlit"))
    assert not reference.on_a_line(scene.objects[0].mesh.positions)
    frame = Renderer(64, 64).render(scene)
    drawn = np.argwhere(frame.object_id == 0)
    assert len(drawn) >= 20 and (drawn[:, 0] == 31).all()


def test_the_engine_and_the_reference_take_the_same_faces_for_on_a_line():
    from raster.pipeline.clip import on_a_line

    rng = np.random.default_rng(5018)
    positions = rng.normal(size=(3000, 3)) * 10.0 ** rng.uniform(-6, 6, size=(3000, 1))
    faces = rng.integers(0, 3000, size=(3000, 3)).astype(np.int32)
    # a third of them on a line: the third corner on the first two's line, to within rounding or 1e-12
    k = np.arange(1000)
    positions[faces[k, 2]] = (positions[faces[k, 0]] + (positions[faces[k, 1]] - positions[faces[k, 0]]) * 0.3
                              + positions[faces[k, 0]] * 1e-12 * (k % 2)[:, None])
    engine = on_a_line(positions, faces)
    assert np.array_equal(engine, [reference.on_a_line(positions[f]) for f in faces])
    assert 300 < engine.sum() < 1500
