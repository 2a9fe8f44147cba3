"""Fill rule: meshes render without cracks, and no pixel is drawn by two triangles.

The engine's per-triangle coverage is observed directly: triangles whose
pixel bounding boxes (grown by a margin) are disjoint are drawn together in one
render, each as its own object, so `object_id == k` is exactly triangle k's
coverage. From those masks the tests count how many triangles drew each
pixel, check the union against a render of the whole mesh, and check each
mask against the reference's.
"""

import math

import numpy as np
import pytest
from scipy import ndimage
from scipy.spatial import ConvexHull

import raster
import reference
from raster import primitives
from scenes import pixel_camera

WIDTH, HEIGHT = 96, 80
# Pixels between two triangles drawn in the same pass, so that neither can
# reach the other's pixels without the disagreement showing.
PASS_MARGIN = 2
# Pixel centres farther than this inside (outside) a convex silhouette must be
# covered (uncovered); nearer ones depend on the snapped vertex positions.
HULL_MARGIN = 0.01


def single_triangles(mesh):
    """Each face of `mesh` as its own one-triangle Mesh, with its vertex normals."""
    return [raster.Mesh(mesh.positions[face], [[0, 1, 2]], mesh.normals[face]) for face in mesh.faces]


def screen_positions(camera, mesh, transform, width, height):
    """Unsnapped screen positions (N, 2) of the mesh's vertices (all in front of the near plane)."""
    scene = raster.Scene(camera=camera)
    scene.add(mesh, transform=transform)
    clip = reference.vertex_stage(scene, width, height)[0].clip
    assert np.all((clip[:, 2] >= -clip[:, 3]) & (clip[:, 2] <= clip[:, 3])), "test meshes must need no clipping"
    ndc = clip[:, :2] / clip[:, 3:]
    return np.column_stack([(ndc[:, 0] * 0.5 + 0.5) * width, (0.5 - ndc[:, 1] * 0.5) * height])


def engine_coverage_per_triangle(camera, mesh, transform, width, height, double_sided=False):
    """(faces, H, W) bool: the pixels the engine draws for each face of `mesh` alone."""
    screen = screen_positions(camera, mesh, transform, width, height)
    corners = screen[mesh.faces]
    low = np.floor(corners.min(axis=1)).astype(int) - PASS_MARGIN
    high = np.ceil(corners.max(axis=1)).astype(int) + PASS_MARGIN
    passes = []  # [(occupied (H + pad, W + pad) bool, [face])]
    pad = PASS_MARGIN + 1
    for f in range(len(mesh.faces)):
        x0, y0 = np.clip(low[f], -pad, None) + pad
        x1, y1 = np.minimum(high[f] + pad, (width + 2 * pad - 1, height + 2 * pad - 1))
        for occupied, members in passes:
            if not occupied[y0:y1 + 1, x0:x1 + 1].any():
                break
        else:
            occupied, members = np.zeros((height + 2 * pad, width + 2 * pad), dtype=bool), []
            passes.append((occupied, members))
        occupied[y0:y1 + 1, x0:x1 + 1] = True
        members.append(f)
    triangles = single_triangles(mesh)
    material = raster.Material(shading="unlit", double_sided=double_sided)
    renderer = raster.Renderer(width, height)
    coverage = np.zeros((len(mesh.faces), height, width), dtype=bool)
    for _, members in passes:
        scene = raster.Scene(camera=camera)
        for f in members:
            scene.add(triangles[f], material, transform)
        ids = renderer.render(scene).object_id
        for k, f in enumerate(members):
            coverage[f] = ids == k
    return coverage


def reference_coverage_per_triangle(camera, mesh, transform, width, height, double_sided=False):
    scene = raster.Scene(camera=camera)
    scene.add(mesh, raster.Material(shading="unlit", double_sided=double_sided), transform)
    coverage = np.zeros((len(mesh.faces), height, width), dtype=bool)
    for tri in reference.raster_triangles(scene, width, height):
        rows, cols = tri.covered.shape
        coverage[tri.face, tri.y0:tri.y0 + rows, tri.x0:tri.x0 + cols] |= tri.covered
    return coverage


def whole_mesh_coverage(camera, mesh, transform, width, height, double_sided=False):
    scene = raster.Scene(camera=camera)
    scene.add(mesh, raster.Material(shading="unlit", double_sided=double_sided), transform)
    return raster.Renderer(width, height).render(scene).object_id >= 0


def pixel_centres_inside_hull(points, width, height, margin):
    """(inside by more than margin, outside by more than margin) for every pixel centre."""
    hull = ConvexHull(points)
    ys, xs = np.mgrid[0:height, 0:width] + 0.5
    centres = np.column_stack([xs.ravel(), ys.ravel()])
    # hull.equations rows (a, b, c) with unit (a, b): a x + b y + c <= 0 inside
    distance = (centres @ hull.equations[:, :2].T + hull.equations[:, 2]).max(axis=1).reshape(height, width)
    return distance < -margin, distance > margin


def check_watertight(camera, mesh, transform, double_sided=False):
    """The checks shared by the closed-mesh and plane tests; returns the per-pixel draw count."""
    engine = engine_coverage_per_triangle(camera, mesh, transform, WIDTH, HEIGHT, double_sided)
    ref = reference_coverage_per_triangle(camera, mesh, transform, WIDTH, HEIGHT, double_sided)
    differs = [f for f in range(len(mesh.faces)) if not np.array_equal(engine[f], ref[f])]
    assert not differs, f"faces {differs[:10]} cover different pixels in the engine and the reference"
    count = engine.sum(axis=0)
    union = count > 0
    assert union.sum() > 0.1 * WIDTH * HEIGHT
    whole = whole_mesh_coverage(camera, mesh, transform, WIDTH, HEIGHT, double_sided)
    assert np.array_equal(whole, union), (
        f"the whole mesh's render covers {np.sum(whole & ~union)} pixels no triangle alone covers "
        f"and misses {np.sum(union & ~whole)} that one does")
    holes = ndimage.binary_fill_holes(union) & ~union
    assert not holes.any(), f"cracks: {holes.sum()} uncovered pixels enclosed by the mesh, e.g. {np.argwhere(holes)[:5]}"
    return count


def orbit_camera(kind, azimuth, elevation, distance=3.2):
    a, e = math.radians(azimuth), math.radians(elevation)
    eye = distance * np.array([math.cos(e) * math.sin(a), math.sin(e), math.cos(e) * math.cos(a)])
    if kind == "perspective":
        return raster.Camera.perspective(45.0, 0.5, 10.0, eye=eye, target=(0, 0, 0), up=(0, 1, 0))
    return raster.Camera.orthographic(-1.5, 1.5, -1.25, 1.25, 0.5, 10.0, eye=eye, target=(0, 0, 0), up=(0, 1, 0))


VIEWS = [("perspective", 0, 0), ("perspective", 37, 61), ("perspective", 200, -33), ("orthographic", 123, 17),
         ("orthographic", 300, -80)]


@pytest.mark.parametrize("kind,azimuth,elevation", VIEWS)
def test_closed_mesh_has_no_cracks_and_no_double_draws(kind, azimuth, elevation):
    """A convex icosphere: its front faces tile its silhouette, each pixel drawn exactly once."""
    mesh = primitives.icosphere(2)
    transform = np.diag([1.0, 0.9, 1.1, 1.0])
    camera = orbit_camera(kind, azimuth, elevation)
    count = check_watertight(camera, mesh, transform)
    assert count.max() == 1, f"{np.sum(count > 1)} pixels drawn by two or more faces, e.g. {np.argwhere(count > 1)[:5]}"
    # the projection of a convex mesh is the convex hull of its projected vertices
    inside, outside = pixel_centres_inside_hull(screen_positions(camera, mesh, transform, WIDTH, HEIGHT),
                                                WIDTH, HEIGHT, HULL_MARGIN)
    assert np.all(count[inside] == 1), f"{np.sum(inside & (count == 0))} pixels inside the silhouette not drawn"
    assert np.all(count[outside] == 0), f"{np.sum(outside & (count > 0))} pixels outside the silhouette drawn"


def test_double_sided_closed_mesh_draws_each_pixel_twice():
    """Double-sided, every pixel of the silhouette gets exactly one front and one back face."""
    mesh = primitives.icosphere(2)
    camera = orbit_camera("perspective", 37, 61)
    count = check_watertight(camera, mesh, np.eye(4), double_sided=True)
    assert set(np.unique(count)) == {0, 2}, f"draw counts {np.unique(count).tolist()}, expected only 0 and 2"


def jittered_plane(rng, divisions, jitter):
    """primitives.plane cut into divisions^2 quads, interior vertices moved by up to `jitter` cells."""
    base = primitives.plane((2.0, 2.0), (divisions, divisions))
    positions = base.positions.copy()
    cell = 2.0 / divisions
    interior = np.all(np.abs(positions[:, [0, 2]]) < 1 - cell / 2, axis=1)
    positions[interior, 0] += rng.uniform(-jitter, jitter, interior.sum()) * cell
    positions[interior, 2] += rng.uniform(-jitter, jitter, interior.sum()) * cell
    positions[interior, 1] += rng.uniform(-0.05, 0.05, interior.sum()) * cell
    return raster.Mesh(positions, base.faces)


@pytest.mark.parametrize("kind,seed", [("perspective", 0), ("orthographic", 1)])
def test_jittered_plane_has_no_cracks_and_no_double_draws(kind, seed):
    """A finely cut plane with randomly moved shared vertices still tiles its outline exactly once."""
    rng = np.random.default_rng(seed)
    mesh = jittered_plane(rng, 24, 0.3)
    transform = np.diag([1.2, 1.0, 0.9, 1.0])
    camera = orbit_camera(kind, 20 + 50 * seed, 50)
    count = check_watertight(camera, mesh, transform)
    assert count.max() == 1, f"{np.sum(count > 1)} pixels drawn twice, e.g. {np.argwhere(count > 1)[:5]}"
    # the outer boundary is not jittered: the outline is the projected 2 x 2 square
    corners = np.array([[-1, 0, -1], [1, 0, -1], [1, 0, 1], [-1, 0, 1]], dtype=float)
    outline = raster.Mesh(corners, [[0, 2, 1], [0, 3, 2]])
    inside, outside = pixel_centres_inside_hull(screen_positions(camera, outline, transform, WIDTH, HEIGHT),
                                                WIDTH, HEIGHT, HULL_MARGIN)
    assert np.all(count[inside] == 1) and np.all(count[outside] == 0)


# Hand-checkable pixel-aligned cases: world units are pixels (see pixel_camera).

def screen_mesh(points, faces, height):
    """A mesh from screen-space points (x right, y down), each face turned to face the camera."""
    points = np.asarray(points, dtype=float)
    faces = np.array(faces)
    for face in faces:
        (x0, y0), (x1, y1), (x2, y2) = points[face]
        if (x1 - x0) * (y2 - y0) - (y1 - y0) * (x2 - x0) > 0:  # clockwise on screen is the back face
            face[1], face[2] = face[2], face[1]
    return raster.Mesh(np.column_stack([points[:, 0], height - points[:, 1], np.zeros(len(points))]), faces)


def draws_per_triangle(mesh, width, height):
    """Each triangle rendered alone: (faces, H, W) bool."""
    camera = pixel_camera(width, height)
    renderer = raster.Renderer(width, height)
    masks = []
    for triangle in single_triangles(mesh):
        scene = raster.Scene(camera=camera)
        scene.add(triangle, raster.Material(shading="unlit"))
        masks.append(renderer.render(scene).object_id == 0)
    return np.array(masks)


@pytest.mark.parametrize("diagonal", ["down", "up"])
def test_square_with_corners_on_pixel_centres(diagonal):
    """Square with corners on the centres of pixels (3, 2) and (12, 11), cut along a diagonal through centres.

    By the top-left rule (worked out by hand below) the square's left and top
    edges are drawn and its right and bottom ones are not, so it covers exactly
    columns 3..11 of rows 2..10; each centre on the diagonal goes to the
    triangle for which the diagonal is a left edge.
    """
    width, height = 16, 14
    points = [(3.5, 2.5), (12.5, 2.5), (12.5, 11.5), (3.5, 11.5)]
    row, col = np.mgrid[0:height, 0:width]
    square = (col >= 3) & (col <= 11) & (row >= 2) & (row <= 10)
    if diagonal == "down":  # (3.5, 2.5) to (12.5, 11.5): centres with col - row == 1 lie on it
        faces = [(0, 1, 2), (0, 2, 3)]
        expected = [square & (col - row >= 1), square & (col - row < 1)]
    else:  # (12.5, 2.5) to (3.5, 11.5): centres with col + row == 14 lie on it
        faces = [(0, 1, 3), (1, 2, 3)]
        expected = [square & (col + row < 14), square & (col + row >= 14)]
    masks = draws_per_triangle(screen_mesh(points, faces, height), width, height)
    np.testing.assert_array_equal(masks[0], expected[0])
    np.testing.assert_array_equal(masks[1], expected[1])


def test_fan_around_a_vertex_on_a_pixel_centre():
    """Nine triangles meet at a vertex on the centre of pixel (20, 18): exactly one of them draws it.

    The rim vertices are on pixel centres too, so many centres lie on the shared spokes.
    """
    width, height = 40, 36
    centre = (20.5, 18.5)
    rim = [(15, 0), (7, 7), (0, 11), (-5, 5), (-9, 0), (-6, -6), (0, -12), (4, -4), (10, -9)]
    points = [centre] + [(centre[0] + dx, centre[1] + dy) for dx, dy in rim]
    faces = [(0, 1 + k, 1 + (k + 1) % len(rim)) for k in range(len(rim))]
    mesh = screen_mesh(points, faces, height)
    masks = draws_per_triangle(mesh, width, height)
    count = masks.sum(axis=0)
    assert count[18, 20] == 1
    assert count.max() == 1, f"pixels drawn twice: {np.argwhere(count > 1).tolist()}"
    assert not (ndimage.binary_fill_holes(count > 0) & (count == 0)).any(), "cracks between the fan's triangles"
    ref = reference_coverage_per_triangle(pixel_camera(width, height), mesh, np.eye(4), width, height)
    np.testing.assert_array_equal(masks, ref)
