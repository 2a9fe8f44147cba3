"""Amodal masks (aovs=("mask",)): each object's whole silhouette as if nothing hid it, from the frame's own
set-up triangles.

The judges: the same object drawn alone (by the engine, and by the float64 reference, which draws it by
its own rasterizer), and the visible object ids, which every mask must contain.
"""

import numpy as np
import pytest

import raster
import reference
from compare import dilate
from raster import primitives
from raster.pipeline.memory import render_bytes
from test_raster_reference import random_material, random_soup, translate

WIDTH, HEIGHT = 80, 60


def crowd(seed, count=4):
    """Overlapping soups and shapes, one in front of another, some cut by the near plane, some one-sided."""
    rng = np.random.default_rng(seed)
    scene = raster.Scene(camera=raster.Camera.perspective(50.0, 0.6, 30.0, eye=(0.3, 0.4, 4.0), target=(0, 0, 0)),
                         lights=[raster.Light()])
    shapes = [random_soup(rng, 12), primitives.uv_sphere(10, 20), primitives.box((1.2, 0.8, 1.0)),
              primitives.torus(0.7, 0.25, 24, 12)]
    for k in range(count):
        at = rng.uniform(-0.8, 0.8, 3) * (1.0, 1.0, 2.5)
        if k == count - 1:
            at[2] = 3.2  # across the near plane (the eye at z = 4, near 0.6): clipped
        scene.add(shapes[k % len(shapes)], random_material(rng), translate(*at))
    return scene


def alone(scene, o):
    single = raster.Scene(camera=scene.camera, lights=scene.lights, background=scene.background)
    single.add(scene.objects[o].mesh, scene.objects[o].material, scene.objects[o].transform)
    return single


@pytest.mark.parametrize("seed", range(4))
def test_each_mask_is_the_object_drawn_alone_and_holds_every_pixel_it_is_seen_at(seed):
    scene = crowd(seed)
    frame = raster.Renderer(WIDTH, HEIGHT).render(scene, aovs=("mask",))
    assert frame.mask.shape == (len(scene.objects), HEIGHT, WIDTH) and frame.mask.dtype == np.bool_
    hidden = 0
    for o in range(len(scene.objects)):
        single = raster.Renderer(WIDTH, HEIGHT).render(alone(scene, o))
        np.testing.assert_array_equal(frame.mask[o], single.object_id == 0, err_msg=f"object {o}")
        visible = frame.object_id == o
        assert not (visible & ~frame.mask[o]).any()
        hidden += int((frame.mask[o] & ~visible).sum())
    assert hidden > 50  # the crowd hides some of itself: the masks are not the visible ids


@pytest.mark.parametrize("seed", range(3))
def test_each_mask_is_the_reference_s_coverage_of_the_object_alone(seed):
    scene = crowd(seed + 10)
    frame = raster.Renderer(WIDTH, HEIGHT).render(scene, aovs=("mask",))
    for o in range(len(scene.objects)):
        ref = reference.render(alone(scene, o), WIDTH, HEIGHT)
        covered = ref.object_id == 0
        # where the reference cannot decide (a depth tie) or a clipped face's edge is: either answer holds
        loose = ref.ambiguous | dilate(ref.clipped)
        wrong = (frame.mask[o] != covered) & ~loose
        assert not wrong.any(), f"object {o}: {wrong.sum()} pixels differ"
        assert covered.sum() > 20


def test_with_samples_a_mask_is_the_coverage_of_the_pixel_centres():
    scene = crowd(3)
    frame = raster.Renderer(WIDTH, HEIGHT, samples=4).render(scene, aovs=("mask",))
    for o in range(len(scene.objects)):
        single = raster.Renderer(WIDTH, HEIGHT).render(alone(scene, o))  # one sample: the centre
        np.testing.assert_array_equal(frame.mask[o], single.object_id == 0)


def test_an_object_out_of_view_and_an_empty_scene_have_empty_masks():
    scene = crowd(1, count=2)
    scene.add(primitives.box(), transform=translate(50.0, 0.0, 0.0))
    frame = raster.Renderer(WIDTH, HEIGHT).render(scene, aovs=("mask",))
    assert frame.mask.shape[0] == 3 and not frame.mask[2].any() and frame.mask[:2].any()
    empty = raster.Renderer(WIDTH, HEIGHT).render(raster.Scene(), aovs=("mask",))
    assert empty.mask.shape == (0, HEIGHT, WIDTH)
    assert raster.Renderer(WIDTH, HEIGHT).render(scene).mask is None  # only when asked for


def test_masks_leave_the_frame_and_a_rerun_of_its_tiles_unchanged():
    scene = crowd(2)
    renderer = raster.Renderer(WIDTH, HEIGHT)
    plain = renderer.render(scene)
    stages = renderer.stages(scene, aovs=("mask",))
    for _, run in stages:
        masked = run()
    again = stages[-1][1]()  # the tiles stage alone, on the bins the masks did not overwrite
    for frame in (masked, again):
        np.testing.assert_array_equal(frame.color, plain.color)
        np.testing.assert_array_equal(frame.object_id, plain.object_id)
    np.testing.assert_array_equal(masked.mask, again.mask)


def test_the_memory_bound_counts_a_mask_per_object():
    one = render_bytes(640, 480, 100, 100, 100, objects=1, aovs=("mask",))
    ten = render_bytes(640, 480, 100, 100, 100, objects=10, aovs=("mask",))
    assert ten - one >= 9 * 640 * 480
    assert one > render_bytes(640, 480, 100, 100, 100, objects=1) + 5 * 640 * 480  # the mask, its distances


def test_raster_render_writes_a_mask_file_per_object(tmp_path, capsys):
    from commands import run
    from scenes import scene_file

    import imageio.v3 as iio

    path = scene_file(tmp_path)
    status, _, err = run(capsys, "render", path, "--aov", "mask,id", "-o", tmp_path / "out.png")
    assert status == 0, err
    scene = raster.load_scene(path)
    frame = scene.renderer().render(scene.scene, aovs=("mask",))
    files = sorted(p.name for p in tmp_path.glob("out.mask.*.png"))
    assert files == [f"out.mask.{k}.png" for k in range(len(scene.scene.objects))]
    for k in range(len(files)):
        image = iio.imread(tmp_path / f"out.mask.{k}.png")
        assert image.dtype == np.uint8 and set(np.unique(image)) <= {0, 255}
        np.testing.assert_array_equal(image == 255, frame.mask[k])
    status, _, err = run(capsys, "render", path, "--aov", "mask,id", "-o", tmp_path / "out.png")
    assert status == 0 and "skipped 1 existing" in err, err  # every file there: nothing to render


def test_a_dataset_writes_each_view_s_masks_and_a_rerun_finds_them_complete(tmp_path):
    import raster.dataset as dataset
    from scenes import write_box_obj

    import imageio.v3 as iio

    write_box_obj(tmp_path / "box.obj")
    (tmp_path / "spec.toml").write_text('[dataset]\ninputs = "box.obj"\nwidth = 32\nheight = 24\n'
                                        'aov = ["mask", "id"]\n[views]\ncount = 2\n')
    summary = dataset.render(tmp_path / "spec.toml", tmp_path / "out", client="single-process")
    assert summary.rendered == 2
    rows = dataset.load_index(tmp_path / "out")
    for row in rows.itertuples():
        assert row.mask == row.image[:-len(".png")] + ".mask.{id}.png"
        ids = np.load(tmp_path / "out" / row.id)
        mask = iio.imread(tmp_path / "out" / row.mask.format(id=0))
        assert (mask == 255).sum() > 0 and not ((ids == 0) & (mask != 255)).any()
    again = dataset.render(tmp_path / "spec.toml", tmp_path / "out", client="single-process")
    assert again.skipped == 2 and again.rendered == 0
    (tmp_path / "out" / rows["mask"][1].format(id=0)).unlink()  # a view missing a mask is rendered again
    third = dataset.render(tmp_path / "spec.toml", tmp_path / "out", client="single-process")
    assert third.rendered == 1 and (tmp_path / "out" / rows["mask"][1].format(id=0)).exists()


def test_the_index_objects_hold_each_object_s_counts_boxes_and_projected_box(tmp_path):
    import raster.dataset as dataset
    import trimesh

    import imageio.v3 as iio

    pair = trimesh.Scene()
    pair.add_geometry(trimesh.creation.box(extents=(2.0, 0.3, 2.0)), node_name="base", geom_name="base",
                      transform=trimesh.transformations.translation_matrix((0.0, -0.6, 0.0)))
    pair.add_geometry(trimesh.creation.icosphere(2, radius=0.5), node_name="ball", geom_name="ball",
                      transform=trimesh.transformations.translation_matrix((0.3, 0.0, -0.8)))
    pair.export(tmp_path / "pair.glb")
    (tmp_path / "spec.toml").write_text('[dataset]\ninputs = "pair.glb"\nwidth = 64\nheight = 48\n'
                                        'aov = ["mask", "id"]\n[views]\ncount = 3\nelevation = [5.0]\n')
    dataset.render(tmp_path / "spec.toml", tmp_path / "out", client="single-process")
    index = dataset.load_index(tmp_path / "out")
    hidden = 0
    for row in index.itertuples():
        ids = np.load(tmp_path / "out" / row.id)
        assert [o["id"] for o in row.objects] == [0, 1] and {o["name"] for o in row.objects} == {"base", "ball"}
        for o in row.objects:
            mask = iio.imread(tmp_path / "out" / row.mask.format(id=o["id"])) == 255
            visible = ids == o["id"]
            assert o["px_count_visib"] == visible.sum() and o["px_count_all"] == mask.sum() > 0
            assert o["visib_fract"] == pytest.approx(visible.sum() / mask.sum())
            for box, pixels in (("bbox_visib", visible), ("bbox_amodal", mask)):
                rows, columns = np.nonzero(pixels)
                assert o[box] == [columns.min(), rows.min(), np.ptp(columns) + 1, np.ptp(rows) + 1]
            # the object-space box's corners, placed by world_from_object and projected by the row's K and pose
            bounds = {"base": ((-1.0, -0.15, -1.0), (1.0, 0.15, 1.0)), "ball": None}[o["name"]]
            if bounds is not None:
                corners = np.array([(x, y, z, 1.0) for x in (bounds[0][0], bounds[1][0])
                                    for y in (bounds[0][1], bounds[1][1]) for z in (bounds[0][2], bounds[1][2])])
                world = corners @ np.asarray(o["world_from_object"]).T
                camera = world @ np.linalg.inv(row.world_from_camera @ np.diag([1.0, -1.0, -1.0, 1.0])).T
                pixels = camera[:, :3] @ row.K.T
                np.testing.assert_allclose(np.array(o["bbox_3d"]), pixels[:, :2] / pixels[:, 2:], atol=1e-6)
            hidden += o["px_count_all"] - o["px_count_visib"]
    assert hidden > 0  # the ball sits behind the base's edge in some view: amodal is more than visible


def test_a_row_written_before_the_objects_column_is_still_a_complete_view(tmp_path):
    import json

    import raster.dataset as dataset
    from scenes import write_box_obj

    write_box_obj(tmp_path / "box.obj")
    (tmp_path / "spec.toml").write_text('[dataset]\ninputs = "box.obj"\nwidth = 16\nheight = 16\n[views]\ncount = 1\n')
    dataset.render(tmp_path / "spec.toml", tmp_path / "out", client="single-process")
    path = tmp_path / "out" / "box" / "0000.json"
    row = json.loads(path.read_text())
    del row["objects"], row["mask"]  # as an earlier raster wrote it
    path.write_text(json.dumps(row) + "\n")
    again = dataset.render(tmp_path / "spec.toml", tmp_path / "out", client="single-process")
    assert again.skipped == 1 and dataset.load_index(tmp_path / "out")["objects"][0] is None


def test_without_masks_the_objects_hold_their_visible_counts_and_no_amodal_ones(tmp_path):
    import raster.dataset as dataset
    from scenes import write_box_obj

    write_box_obj(tmp_path / "box.obj")
    (tmp_path / "spec.toml").write_text('[dataset]\ninputs = "box.obj"\nwidth = 24\nheight = 16\naov = ["id"]\n'
                                        '[views]\ncount = 1\n')
    dataset.render(tmp_path / "spec.toml", tmp_path / "out", client="single-process")
    row = dataset.load_index(tmp_path / "out").iloc[0]
    (o,) = row.objects
    assert o["px_count_visib"] == (np.load(tmp_path / "out" / row.id) == 0).sum() > 0
    assert o["px_count_all"] is None and o["bbox_amodal"] is None and o["visib_fract"] is None
