"""Camera.framing and Scene.frame: the view holds the bounding sphere, which touches its narrower sides.

Checked with the camera's own matrices: every point lies inside the view volume (clip-space |x|, |y|, |z|
<= w), and the angle between the view axis and the sphere's tangent cone equals the narrower half angle.
"""

import math

import numpy as np
import pytest

import raster
from raster import Camera, CameraError, cli, primitives


def clip_coordinates(camera, points, width, height):
    homogeneous = np.column_stack([points, np.ones(len(points))])
    return homogeneous @ (camera.clip_from_view(width, height) @ camera.view_from_world).T


def assert_inside_view(camera, points, width, height):
    clip = clip_coordinates(camera, points, width, height)
    w = clip[:, 3]
    assert np.all(w > 0), "a point is behind the eye"
    assert np.all(np.abs(clip[:, :3]) <= w[:, None] * (1 + 1e-12)), "a point is outside the view"


def sphere_of(points):
    centre = (points.min(axis=0) + points.max(axis=0)) / 2
    return centre, np.linalg.norm(points - centre, axis=1).max()


@pytest.mark.parametrize("fovy", [10.0, 30.0, 60.0, 120.0])
@pytest.mark.parametrize("direction", [(0.5, 0.35, 1.0), (0, 0, 1), (-1, -2, 0.5)])
@pytest.mark.parametrize("width, height", [(64, 64), (640, 480), (300, 700)])
def test_the_sphere_touches_the_narrower_sides_of_the_view(fovy, direction, width, height):
    mesh = primitives.torus()
    points = mesh.positions * [3.0, 1.0, 0.5] + [100.0, -7.0, 2.0]
    camera = Camera.framing(points, fovy=fovy, direction=direction, aspect=width / height)
    assert_inside_view(camera, points, width, height)
    centre, radius = sphere_of(points)
    assert np.allclose(camera.target, centre)
    offset = camera.eye - centre
    distance = np.linalg.norm(offset)
    assert np.allclose(offset / distance, np.array(direction) / np.linalg.norm(direction))
    half_height = math.radians(fovy) / 2
    half_width = math.atan(math.tan(half_height) * width / height)
    assert math.asin(radius / distance) == pytest.approx(min(half_height, half_width), rel=1e-12)
    assert camera.near < distance - radius and camera.far > distance + radius  # near and far enclose it
    assert camera.far / camera.near < 1e5  # depth precision stays usable (docs/errors-and-limits.md, Ranges)


def test_a_mesh_its_bounds_and_its_points_are_all_accepted():
    mesh = primitives.box((1.0, 2.0, 3.0))
    from_mesh, from_points = Camera.framing(mesh), Camera.framing(mesh.positions)
    assert np.array_equal(from_mesh.eye, from_points.eye)
    from_bounds = Camera.framing(mesh.bounds)  # the box's corners are its vertices: the same sphere
    assert np.allclose(from_bounds.eye, from_mesh.eye)
    assert_inside_view(from_mesh, mesh.positions, 100, 100)


def test_without_an_aspect_the_camera_keeps_the_renders_and_fits_a_square_view():
    camera = Camera.framing(primitives.icosphere(2), fovy=40.0)
    assert camera.aspect is None
    assert_inside_view(camera, primitives.icosphere(2).positions, 64, 64)
    assert_inside_view(camera, primitives.icosphere(2).positions, 128, 64)


def test_a_single_point_is_framed_from_a_distance_it_can_be_seen_at():
    camera = Camera.framing([[5e29, 5e29, 5e29]])
    assert np.all(camera.eye != camera.target)
    camera = Camera.framing([[0.0, 0.0, 0.0]])
    assert np.linalg.norm(camera.eye) > 1.0


def test_near_the_coordinate_limit_the_eye_stays_inside_it_and_the_view_widens():
    points = np.array([[-5e29, -5e29, -5e29], [5e29, 5e29, 5e29]])
    camera = Camera.framing(points, fovy=30.0)
    assert np.all(np.abs(camera.eye) <= raster.validate.MAX_VALUE)
    assert 30.0 < camera.params["fovy"] < 180.0
    assert_inside_view(camera, points, 64, 64)
    with pytest.raises(CameraError, match="cannot be seen whole from a camera within"):
        Camera.framing([[-1e30, -1e30, -1e30], [1e30, 1e30, 1e30]])


def test_a_mesh_at_the_coordinate_limit_renders_through_the_command_line(tmp_path, capsys):
    # Issue 9: the framing camera must stay within the limits the camera itself enforces.
    (tmp_path / "far.obj").write_text("v -5e29 -5e29 -5e29\nv 5e29 -5e29 5e29\nv 0 5e29 0\nf 1 2 3\n")
    status = cli.main(["render", str(tmp_path / "far.obj"), "--width", "32", "--height", "32",
                       "--aov", "id", "-o", str(tmp_path / "far.png")])
    assert status == 0, capsys.readouterr().err
    assert (np.load(tmp_path / "far.id.npy") == 0).any()  # drawn


@pytest.mark.parametrize("argument, error, message", [
    (dict(bounds_or_mesh=raster.Mesh(np.zeros((0, 3)), np.zeros((0, 3), int))), CameraError, "no vertices"),
    (dict(bounds_or_mesh=np.zeros((0, 3))), raster.RasterTypeError, "N >= 1"),
    (dict(bounds_or_mesh=np.zeros((4, 2))), raster.RasterTypeError, r"got shape \(4, 2\)"),
    (dict(bounds_or_mesh="bunny.obj"), raster.RasterTypeError, "bounds_or_mesh"),
    (dict(bounds_or_mesh=[[0, 0, np.nan]]), CameraError, "must be finite"),
    (dict(bounds_or_mesh=[[0, 0, 2e30]]), CameraError, "at most 1e"),
    (dict(direction=(0, 0, 0)), CameraError, "direction must be a non-zero vector"),
    (dict(direction=(0, 2, 0)), CameraError, "parallel to the view direction"),
    (dict(fovy=180), CameraError, r"fovy must be in \(0, 180\)"),
    (dict(aspect=0), CameraError, "aspect must be > 0"),
])
def test_bad_arguments_are_named(argument, error, message):
    arguments = dict(bounds_or_mesh=primitives.box()) | argument
    with pytest.raises(error, match=message):
        Camera.framing(**arguments)


def test_scene_frame_holds_every_object_where_its_transform_puts_it():
    scene = raster.Scene()
    sphere = primitives.icosphere(2)
    scene.add(sphere, transform=np.diag([1.0, 5.0, 1.0, 1.0]))
    moved = np.eye(4)
    moved[:3, 3] = (20.0, 0.0, -3.0)
    scene.add(primitives.box(), transform=moved)
    camera = scene.frame(fovy=45.0, direction=(0, 0, 1))
    assert scene.camera is camera
    world = np.concatenate([sphere.positions * [1.0, 5.0, 1.0], primitives.box().positions + moved[:3, 3]])
    assert_inside_view(camera, world, 64, 64)
    assert np.allclose(camera.target, sphere_of(world)[0])
    frame = raster.render(scene, 64, 64)
    assert set(np.unique(frame.object_id)) == {-1, 0, 1}  # both drawn


def test_scene_frame_needs_something_to_frame():
    with pytest.raises(CameraError, match="no vertices to frame"):
        raster.Scene().frame()
