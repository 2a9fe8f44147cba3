"""Object coordinates and flow (raster/surface.py), exact from geometry: against the scene's own vertices.

Each pixel's object coordinates lie on its object's surface (the box's faces, the sphere's facets) and,
placed by the object's transform and projected by the camera, on the pixel's centre (to 2e-3 px: the
depth is float32); the flow to another view is where that point, placed by the other view's transform,
projects there, minus the pixel (to 0.02 px).
"""

import numpy as np
import pytest

import raster
from raster import primitives
from test_raster_reference import translate

WIDTH, HEIGHT = 120, 90


def scene_with(camera, moved=False):
    scene = raster.Scene(camera=camera, lights=[raster.Light()])
    turn = np.eye(4)
    turn[:3, :3] = np.array([[0.8, 0.0, 0.6], [0.0, 1.0, 0.0], [-0.6, 0.0, 0.8]])
    scene.add(primitives.box((1.0, 0.8, 1.2)), transform=translate(-0.6, 0.0, 0.0) @ turn @ np.diag([1, 1.5, 1, 1]))
    scene.add(primitives.uv_sphere(16, 32), transform=translate(0.8 + 0.3 * moved, 0.2, -0.5))
    return scene


CAMERAS = {
    "perspective": raster.Camera.perspective(45.0, 0.5, 20.0, eye=(0.5, 1.2, 4.0), target=(0, 0, 0)),
    "orthographic": raster.Camera.orthographic(-2.0, 2.0, -1.5, 1.5, 0.5, 20.0, eye=(0.5, 1.2, 4.0),
                                               target=(0, 0, 0)),
    "intrinsics": raster.Camera.from_intrinsics(110.0, 105.0, 61.3, 44.2, WIDTH, HEIGHT, near=0.5, far=20.0,
                                                world_from_camera=np.linalg.inv(raster.Camera.perspective(
                                                    45.0, 0.5, 20.0, eye=(-0.8, 0.9, 4.2),
                                                    target=(0, 0, 0)).view_from_world), convention="opengl"),
}


def pixels_of(camera, world):
    """OpenCV pixel positions (centres at integers) of world points, and whether each is in front."""
    clip = world @ (camera.clip_from_view(WIDTH, HEIGHT) @ camera.view_from_world)[:, :3].T \
        + (camera.clip_from_view(WIDTH, HEIGHT) @ camera.view_from_world)[:, 3]
    x = (clip[:, 0] / clip[:, 3] + 1) * 0.5 * WIDTH - 0.5
    y = (1 - clip[:, 1] / clip[:, 3]) * 0.5 * HEIGHT - 0.5
    return np.stack([x, y], axis=1), clip[:, 3] > 0


@pytest.mark.parametrize("kind", CAMERAS)
def test_object_coordinates_are_the_visible_point_in_its_object_s_frame(kind):
    scene = scene_with(CAMERAS[kind])
    frame = raster.Renderer(WIDTH, HEIGHT).render(scene, aovs=("object_coordinates",))
    coordinates = frame.object_coordinates
    assert coordinates.shape == (HEIGHT, WIDTH, 3) and coordinates.dtype == np.float32
    assert all((frame.object_id == k).sum() > 500 for k in range(2))  # both objects are in view
    assert np.isnan(coordinates[frame.object_id < 0]).all() and not np.isnan(coordinates[frame.object_id >= 0]).any()
    # every point lies on its object's mesh in object space: the box's on a face, the sphere's on the unit sphere
    box, ball = coordinates[frame.object_id == 0], coordinates[frame.object_id == 1]
    assert np.abs(np.abs(box) - (0.5, 0.4, 0.6)).min(axis=1).max() < 1e-4
    assert np.abs(np.linalg.norm(ball, axis=1) - 1.0).max() < 0.01  # the uv_sphere's chords: 16 x 32 faces
    # and on its pixel's ray: placed by its transform and projected, it lands on the pixel's centre
    rows, columns = np.mgrid[0:HEIGHT, 0:WIDTH]
    for k, placed in enumerate(scene.objects):
        seen = frame.object_id == k
        world = coordinates[seen].astype(np.float64) @ placed.transform[:3, :3].T + placed.transform[:3, 3]
        position, front = pixels_of(scene.camera, world)
        assert front.all()
        np.testing.assert_allclose(position, np.stack([columns[seen], rows[seen]], 1), atol=2e-3)


@pytest.mark.parametrize("kind", CAMERAS)
def test_flow_is_where_the_point_projects_in_the_other_view(kind):
    a = scene_with(CAMERAS[kind])
    camera_b = raster.Camera.perspective(45.0, 0.5, 20.0, eye=(-0.6, 1.0, 4.3), target=(0.1, 0, 0))
    b = scene_with(camera_b, moved=True)  # the camera moves, and so does the sphere
    frame = raster.Renderer(WIDTH, HEIGHT).render(a, aovs=("object_coordinates",))
    motion = raster.flow(frame, a, b)
    assert motion.shape == (HEIGHT, WIDTH, 2) and motion.dtype == np.float32
    assert np.isnan(motion[frame.object_id < 0]).all() and not np.isnan(motion[frame.object_id >= 0]).any()
    # each pixel's point, placed by b's transforms and projected by b's camera: from object coordinates
    rows, columns = np.mgrid[0:HEIGHT, 0:WIDTH]
    for k, placed in enumerate(b.objects):
        seen = frame.object_id == k
        world = frame.object_coordinates[seen].astype(np.float64) @ placed.transform[:3, :3].T + placed.transform[:3, 3]
        target, _ = pixels_of(camera_b, world)
        np.testing.assert_allclose(motion[seen], target - np.stack([columns[seen], rows[seen]], 1), atol=0.02)
    assert np.nanmax(np.abs(motion)) > 3  # the views differ: the flow is not zero


def test_flow_to_the_same_view_is_zero_and_bad_arguments_are_refused():
    scene = scene_with(CAMERAS["perspective"])
    frame = raster.render(scene, WIDTH, HEIGHT)
    assert np.nanmax(np.abs(raster.flow(frame, scene, scene))) < 1e-3
    fewer = raster.Scene(camera=scene.camera)
    fewer.add(primitives.box())
    with pytest.raises(raster.RasterValueError, match="scene_a has 2 objects and scene_b 1"):
        raster.flow(frame, scene, fewer)
    with pytest.raises(raster.RasterTypeError, match="flow scene_b must be a raster.Scene"):
        raster.flow(frame, scene, "view")
    with pytest.raises(raster.RasterTypeError, match="flow frame must be a raster.Frame"):
        raster.flow(np.zeros((2, 2)), scene, scene)
    # a frame of another scene: its ids name objects scene_a does not have (the loops would index past them)
    one = raster.Scene(camera=scene.camera)
    one.add(primitives.box())
    with pytest.raises(raster.RasterValueError, match="object ids go up to 1, but scene_a has 1 object:"):
        raster.flow(frame, one, one)
    cut = raster.Frame(frame.color, frame.depth[:, :-1], frame.object_id)
    with pytest.raises(raster.RasterValueError, match=r"must be \(H, W\) images of one shape"):
        raster.flow(cut, scene, scene)


def test_a_dataset_s_flow_lands_each_point_where_the_next_and_previous_views_see_it(tmp_path):
    import raster.dataset as dataset
    import trimesh

    trimesh.creation.box(extents=(1.0, 1.5, 0.8)).export(tmp_path / "box.obj")
    (tmp_path / "spec.toml").write_text('[dataset]\ninputs = "box.obj"\nwidth = 48\nheight = 32\n'
                                        'aov = ["flow", "object_coordinates"]\n[views]\ncount = 4\n'
                                        'elevation = [10.0, 50.0]\n')
    dataset.render(tmp_path / "spec.toml", tmp_path / "out", client="single-process")
    rows = dataset.load_index(tmp_path / "out")
    count = len(rows)
    assert count == 8
    grid_rows, grid_columns = np.mgrid[0:32, 0:48]
    for n, row in rows.iterrows():
        points = np.load(tmp_path / "out" / row.object_coordinates).astype(np.float64)
        seen = ~np.isnan(points[..., 0])
        world_from_object = np.asarray(row.objects[0]["world_from_object"])
        world = points[seen] @ world_from_object[:3, :3].T + world_from_object[:3, 3]
        for suffix, other in (("flow", (n + 1) % count), ("flow_backward", (n - 1) % count)):
            motion = np.load(tmp_path / "out" / row[suffix])
            assert motion.shape == (32, 48, 2) and np.isnan(motion[~seen]).all()
            target = rows.iloc[other]
            camera = np.linalg.inv(target.world_from_camera @ np.diag([1.0, -1.0, -1.0, 1.0]))
            pixels = (world @ camera[:3, :3].T + camera[:3, 3]) @ target.K.T
            expected = pixels[:, :2] / pixels[:, 2:] - np.stack([grid_columns[seen], grid_rows[seen]], 1)
            np.testing.assert_allclose(motion[seen], expected, atol=0.02)


def test_flow_from_one_render_or_the_command_line_is_refused_saying_where_it_is_made(tmp_path, capsys):
    from commands import run
    from scenes import scene_file

    with pytest.raises(raster.RenderError, match="the flow AOV is made from two views"):
        raster.Renderer(8, 8).render(scene_with(CAMERAS["perspective"]), aovs=("flow",))
    status, _, err = run(capsys, "render", scene_file(tmp_path), "--aov", "flow", "-o", tmp_path / "a.png")
    assert status == 2 and "--aov flow: it goes from each frame to the next" in err
    assert not (tmp_path / "a.png").exists()


def test_raster_render_writes_each_frame_s_flow_to_the_next_and_previous_frames(tmp_path, capsys):
    from commands import run
    from scenes import scene_file

    path = scene_file(tmp_path)
    status, _, err = run(capsys, "render", path, "--frames", "4", "--aov", "flow", "--width", "40", "--height",
                         "30", "-o", tmp_path / "t_{frame}.png")
    assert status == 0, err
    loaded = raster.load_scene(path)
    scene, camera = loaded.scene, loaded.scene.camera
    cameras = [camera.orbited(90.0 * k) if k else camera for k in range(4)]  # a whole turn in four frames
    for k in range(4):
        scene.camera = cameras[k]
        frame = raster.Renderer(40, 30).render(scene)
        for suffix, other in (("flow", (k + 1) % 4), ("flow_backward", (k - 1) % 4)):
            after = raster.Scene(camera=cameras[other])
            for placed in scene.objects:
                after.add(placed.mesh, placed.material, placed.transform)
            np.testing.assert_allclose(np.load(tmp_path / f"t_{k}.{suffix}.npy"), raster.flow(frame, scene, after),
                                       atol=1e-6, equal_nan=True)


@pytest.mark.parametrize("kind", CAMERAS)
def test_uv_of_a_floor_is_where_the_pixel_s_ray_meets_it(kind):
    """The plane's uv is linear in position (u = x / 3 + 0.5, v = 0.5 - z / 2): the ray through each pixel
    centre met with y = -0.4 in float64, mapped so, is the uv the frame holds."""
    camera = CAMERAS[kind]
    scene = raster.Scene(camera=camera, lights=[raster.Light()])
    scene.add(primitives.plane((3.0, 2.0), (3, 2)), transform=translate(0.0, -0.4, 0.0))
    scene.add(primitives.box((0.4, 0.4, 0.4)))  # has uv too, seen in front of the floor
    bare = primitives.icosphere(1)  # no uv: NaN where it is seen
    scene.add(bare, transform=translate(0.9, 0.0, 0.3) @ np.diag([0.3, 0.3, 0.3, 1.0]))
    assert bare.uv is None
    frame = raster.Renderer(WIDTH, HEIGHT).render(scene, aovs=("uv",))
    assert frame.uv.shape == (HEIGHT, WIDTH, 2) and frame.uv.dtype == np.float32 and frame.face_id is None
    floor = frame.object_id == 0
    assert floor.sum() > 1000 and (frame.object_id == 2).sum() > 50
    assert np.isnan(frame.uv[(frame.object_id < 0) | (frame.object_id == 2)]).all()
    assert not np.isnan(frame.uv[(frame.object_id == 0) | (frame.object_id == 1)]).any()
    # the pixel centres' rays, from the inverse projection in float64
    rows, columns = np.mgrid[0:HEIGHT, 0:WIDTH]
    ndc = np.stack([(columns[floor] + 0.5) / WIDTH * 2 - 1, 1 - (rows[floor] + 0.5) / HEIGHT * 2], axis=1)
    world_from_clip = np.linalg.inv(camera.clip_from_view(WIDTH, HEIGHT) @ camera.view_from_world)
    ends = [np.concatenate([ndc, np.full((len(ndc), 1), z), np.ones((len(ndc), 1))], axis=1) @ world_from_clip.T
            for z in (-1.0, 1.0)]
    near, far = (end[:, :3] / end[:, 3:] for end in ends)
    t = (-0.4 - near[:, 1]) / (far[:, 1] - near[:, 1])
    point = near + t[:, None] * (far - near)
    expected = np.stack([point[:, 0] / 3.0 + 0.5, 0.5 - point[:, 2] / 2.0], axis=1)
    np.testing.assert_allclose(frame.uv[floor], expected, atol=2e-6)


@pytest.mark.parametrize("kind", CAMERAS)
def test_face_id_names_the_face_the_pixel_s_point_lies_on(kind):
    import reference

    scene = scene_with(CAMERAS[kind])
    frame = raster.Renderer(WIDTH, HEIGHT, samples=4).render(scene, aovs=("face_id", "object_coordinates", "uv"))
    assert frame.face_id.dtype == np.int32 and (frame.face_id[frame.object_id < 0] == -1).all()
    # the float64 reference's faces, wherever its pixel centre is not on an edge
    ref = reference.render(scene, WIDTH, HEIGHT)
    sure = ~ref.ambiguous
    assert sure.mean() > 0.9 and np.array_equal(frame.face_id[sure], ref.face_id[sure])
    for k, placed in enumerate(scene.objects):
        seen = frame.object_id == k
        faces = frame.face_id[seen]
        assert faces.min() >= 0 and faces.max() < len(placed.mesh.faces) and len(np.unique(faces)) > 5
        # the point (object space) is on that face: in its plane, inside its corners (up to edge snapping)
        p0, p1, p2 = (placed.mesh.positions[placed.mesh.faces[faces, i]] for i in range(3))
        q = frame.object_coordinates[seen].astype(np.float64)
        normal = np.cross(p1 - p0, p2 - p0)
        area = np.linalg.norm(normal, axis=1)
        assert np.abs(np.einsum("ij,ij->i", q - p0, normal) / area).max() < 1e-4
        weights = np.stack([np.einsum("ij,ij->i", np.cross(b - q, c - q), normal) / area ** 2
                            for b, c in ((p1, p2), (p2, p0), (p0, p1))], axis=1)
        assert weights.min() > -0.02 and np.allclose(weights.sum(axis=1), 1.0)
        # and uv is those corners' uv so weighted
        uv = placed.mesh.uv[placed.mesh.faces[faces]]
        np.testing.assert_allclose(frame.uv[seen], np.einsum("ij,ijk->ik", weights, uv), atol=1e-4)
