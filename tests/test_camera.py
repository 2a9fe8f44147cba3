"""Cameras placed by a pose or by pinhole intrinsics, and the off-axis (glFrustum) projection.

The decisive test renders tiny markers: a triangle of inradius a tenth of a
pixel around a point that the intrinsics project onto a pixel centre covers that
pixel, and only that pixel, only if the render puts the point within a tenth of
a pixel of where the intrinsics say.
"""

import math

import numpy as np
import pytest

import raster
import reference
from raster import Camera, CameraError, RasterTypeError

OPENCV_FROM_OPENGL = np.diag([1.0, -1.0, -1.0, 1.0])


def rotation(axis, degrees):
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    a = math.radians(degrees)
    return np.eye(3) + math.sin(a) * k + (1 - math.cos(a)) * k @ k


def pose(axis, degrees, position):
    m = np.eye(4)
    m[:3, :3] = rotation(axis, degrees)
    m[:3, 3] = position
    return m


def render_markers(camera, width, height, points_in_camera, world_from_camera_cv, fx, fy):
    """Render one tiny triangle per OpenCV camera-space point (inradius 0.1 px about it); returns object ids."""
    scene = raster.Scene(camera=camera)
    for point in points_in_camera:
        z = point[2]
        angles = np.radians([90.0, 210.0, 330.0])
        # circumradius 0.2 px: the inradius is 0.1 px, in the image plane at the point's depth
        offsets = np.stack([0.2 * np.cos(angles) * z / fx, 0.2 * np.sin(angles) * z / fy, np.zeros(3)], axis=1)
        corners = point + offsets
        world = corners @ world_from_camera_cv[:3, :3].T + world_from_camera_cv[:3, 3]
        scene.add(raster.Mesh(world, [[0, 1, 2]]), raster.Material(shading="unlit", double_sided=True))
    return raster.render(scene, width, height).object_id


def pixel_targets(rng, width, height, count):
    cols = rng.integers(1, width - 1, count)
    rows = rng.integers(1, height - 1, count)
    depth = rng.uniform(1.0, 15.0, count)
    return cols, rows, depth


@pytest.mark.parametrize("convention", ["opencv", "opengl"])
def test_points_projected_by_the_intrinsics_land_on_the_pixels_the_render_draws(convention):
    width, height = 160, 120
    fx, fy, cx, cy = 150.0, 138.0, 71.3, 66.8  # an off-centre principal point: an off-axis frustum
    world_from_camera_cv = pose((0.3, 1.0, -0.2), 35.0, (0.5, -1.0, 2.0))
    given = world_from_camera_cv if convention == "opencv" else world_from_camera_cv @ OPENCV_FROM_OPENGL
    camera = Camera.from_intrinsics(fx, fy, cx, cy, width, height, near=0.5, far=20.0, world_from_camera=given,
                                    convention=convention)
    assert camera.projection == "frustum"
    cols, rows, depth = pixel_targets(np.random.default_rng(11), width, height, 40)
    points = np.stack([(cols - cx) * depth / fx, (rows - cy) * depth / fy, depth], axis=1)  # u = col, v = row
    ids = render_markers(camera, width, height, points, world_from_camera_cv, fx, fy)
    for k, (col, row) in enumerate(zip(cols, rows)):
        drawn = [tuple(p) for p in np.argwhere(ids == k)]
        assert drawn == [(row, col)], f"marker {k} meant for pixel (row {row}, col {col}) drawn at {drawn}"


def test_a_pose_camera_gives_back_intrinsics_that_predict_its_pixels():
    width, height = 97, 75
    world_from_camera = pose((1.0, 0.2, 0.0), -20.0, (0.0, 1.0, 6.0))  # OpenGL: looking down -z
    camera = Camera.from_pose(world_from_camera, fovy=50.0, near=0.5, far=30.0)
    k = camera.intrinsics(width, height)
    fx, fy, cx, cy = k[0, 0], k[1, 1], k[0, 2], k[1, 2]
    cols, rows, depth = pixel_targets(np.random.default_rng(5), width, height, 30)
    points = np.stack([(cols - cx) * depth / fx, (rows - cy) * depth / fy, depth], axis=1)
    ids = render_markers(camera, width, height, points, world_from_camera @ OPENCV_FROM_OPENGL, fx, fy)
    for n, (col, row) in enumerate(zip(cols, rows)):
        assert [tuple(p) for p in np.argwhere(ids == n)] == [(row, col)]


def test_perspective_intrinsics_by_hand():
    camera = Camera.perspective(fovy=60.0)
    k = camera.intrinsics(640, 480)
    f = 240.0 / math.tan(math.radians(30.0))  # half the height over tan(fovy / 2)
    assert np.allclose(k, [[f, 0, 319.5], [0, f, 239.5], [0, 0, 1]], rtol=1e-14)
    stretched = Camera.perspective(fovy=60.0, aspect=2.0).intrinsics(640, 480)
    assert stretched[0, 0] == pytest.approx(f * (640 / 480) / 2.0) and stretched[1, 1] == pytest.approx(f)


def test_intrinsics_and_pose_round_trip():
    world_from_camera = pose((0.2, -1.0, 0.7), 123.0, (1e3, -2e3, 5e2))
    camera = Camera.from_intrinsics(500.0, 520.0, 300.2, 210.7, 640, 480, world_from_camera=world_from_camera)
    assert np.allclose(camera.intrinsics(640, 480), [[500, 0, 300.2], [0, 520, 210.7], [0, 0, 1]], rtol=1e-12)
    # given in OpenCV axes, returned in OpenGL's
    assert np.allclose(camera.world_from_camera @ OPENCV_FROM_OPENGL, world_from_camera, atol=1e-12)
    assert np.allclose(camera.view_from_world @ camera.world_from_camera, np.eye(4), atol=1e-12)
    # rendered at twice the size, the same picture: every focal length and offset doubles (in pixel centres)
    assert np.allclose(camera.intrinsics(1280, 960), [[1000, 0, 600.9], [0, 1040, 421.9], [0, 0, 1]], rtol=1e-12)
    posed = Camera.from_pose(world_from_camera)
    assert np.allclose(posed.world_from_camera, world_from_camera, atol=1e-12)


def test_an_identity_pose_looks_down_minus_z_as_pyrender():
    camera = Camera.from_pose(np.eye(4), fovy=40.0, near=0.5, far=10.0)
    scene = raster.Scene(camera=camera)
    scene.add(raster.primitives.icosphere(subdivisions=1), transform=np.diag([0.2, 0.2, 0.2, 1.0]) + np.array(
        [[0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, -5.0], [0, 0, 0, 0]]))
    ids = raster.render(scene, 33, 33).object_id
    assert ids[16, 16] == 0 and ids[0, 0] == -1
    assert np.allclose(camera.eye, 0) and np.allclose(camera.target[:2], 0) and camera.target[2] < 0


def test_frustum_is_glfrustum():
    camera = Camera.frustum(-0.1, 0.3, -0.2, 0.1, 0.5, 10.0)
    expected = np.array([[2 * 0.5 / 0.4, 0, 0.2 / 0.4, 0], [0, 2 * 0.5 / 0.3, -0.1 / 0.3, 0],
                         [0, 0, -10.5 / 9.5, -2 * 10 * 0.5 / 9.5], [0, 0, -1, 0]])
    assert np.allclose(camera.clip_from_view(100, 50), expected, rtol=1e-14)
    assert camera.orbited(90.0).projection == "frustum"


def test_an_off_axis_camera_renders_as_the_reference(assert_matches_reference):
    camera = Camera.from_intrinsics(90.0, 95.0, 20.0, 60.0, 97, 75, near=0.5, far=20.0,
                                    world_from_camera=pose((1, 0, 0), 180.0, (0.3, 0.2, 4.0)))
    scene = raster.Scene(camera=camera, lights=[raster.Light(position=(1, 2, 3, 0))])
    scene.add(raster.primitives.tetra_sphere(subdivisions=3), raster.Material(shading="phong"))
    assert assert_matches_reference(raster.render(scene, 97, 75), reference.render(scene, 97, 75)) > 500


@pytest.mark.parametrize("matrix, pattern", [
    (np.diag([2.0, 1.0, 1.0, 1.0]), r"must be a rigid transform \(a rotation and a translation\): its 3x3 has "
                                    r"singular values \[2.0, 1.0, 1.0\] and determinant 2"),
    (np.diag([1.0, 1.0, -1.0, 1.0]), r"singular values \[1.0, 1.0, 1.0\] and determinant -1"),
    (np.array([[1, 0.2, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]]), r"must be a rigid transform"),
    (np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0.5, 1.0]]), r"last row \(0, 0, 0, 1\)"),
    (np.full((4, 4), np.nan), r"\[0\]\[0\] must be finite"),
])
def test_a_pose_that_is_not_rigid_is_refused(matrix, pattern):
    with pytest.raises(CameraError, match=r"Camera.from_pose world_from_camera.*" + pattern):
        Camera.from_pose(matrix)


def test_float32_poses_are_rigid_enough():
    world_from_camera = pose((0.3, 0.4, 0.5), 77.0, (1.0, 2.0, 3.0)).astype(np.float32)
    assert np.allclose(Camera.from_pose(world_from_camera).world_from_camera, world_from_camera, atol=1e-6)


@pytest.mark.parametrize("kwargs, error, pattern", [
    (dict(fx=0.0), CameraError, r"Camera.from_intrinsics fx must be > 0 \(pixels\); got 0.0"),
    (dict(fy=-5.0), CameraError, r"Camera.from_intrinsics fy must be > 0"),
    (dict(cx=float("nan")), CameraError, r"Camera.from_intrinsics cx must be finite"),
    (dict(width=0), CameraError, r"Camera.from_intrinsics width must be a positive integer; got 0"),
    (dict(height=2.5), RasterTypeError, r"Camera.from_intrinsics height must be a positive integer"),
    (dict(near=0.0), CameraError, r"Camera.from_intrinsics near must be > 0"),
    (dict(near=5.0, far=1.0), CameraError, r"near must be < far"),
    (dict(convention="blender"), CameraError, r"convention must be one of 'opencv', 'opengl'; got 'blender'"),
    (dict(world_from_camera=np.eye(3)), RasterTypeError, r"world_from_camera must be a 4x4 matrix"),
])
def test_bad_intrinsics(kwargs, error, pattern):
    arguments = dict(fx=100.0, fy=100.0, cx=50.0, cy=40.0, width=100, height=80) | kwargs
    with pytest.raises(error, match=pattern):
        Camera.from_intrinsics(**arguments)


def test_bad_frustums_and_orthographic_intrinsics():
    with pytest.raises(CameraError, match=r"Camera.frustum left must be < right"):
        Camera.frustum(left=0.1, right=-0.1)
    with pytest.raises(CameraError, match=r"Camera.frustum bottom must be < top"):
        Camera.frustum(bottom=0.1, top=0.1)
    with pytest.raises(CameraError, match=r"Camera.frustum near must be > 0"):
        Camera.frustum(near=-1.0)
    with pytest.raises(CameraError, match=r"an orthographic camera has no pinhole intrinsics"):
        Camera.orthographic().intrinsics(10, 10)
