"""Dataset formats (raster/dataset/formats.py) read back the way their own tools read them.

COLMAP's text model is read by pycolmap (COLMAP's own bindings); nerfstudio's transforms.json by the
conventions of its nerfstudio dataparser (camera-to-world in OpenGL axes, fl_x, fl_y, cx, cy with pixel
centres at +0.5). Each projects the inputs' vertices where raster's K and pose do (raster's K puts pixel
centres at integers), to 1e-3 px; COLMAP's points lie on the surface the depth images saw.
"""

import json
import os

import imageio.v3 as iio
import numpy as np
import pytest
import trimesh

import raster
import raster.dataset as dataset
from raster.aovs import AOVS
from raster.dataset import formats

BOX = np.array([(x, y, z) for x in (-0.5, 0.5) for y in (-0.75, 0.75) for z in (-0.4, 0.4)])  # the box's corners


def project_raster(row, points):
    """Pixel positions (OpenCV: centres at integers) of world `points` in the index row's view."""
    camera_from_world = np.linalg.inv(np.asarray(row["world_from_camera"]) @ np.diag([1.0, -1.0, -1.0, 1.0]))
    camera = points @ camera_from_world[:3, :3].T + camera_from_world[:3, 3]
    image = camera @ np.asarray(row["K"]).T
    return image[:, :2] / image[:, 2:]


@pytest.fixture(scope="module")
def out(tmp_path_factory):
    folder = tmp_path_factory.mktemp("formats")
    trimesh.creation.box(extents=(1.0, 1.5, 0.8)).export(folder / "box.obj")
    ball = trimesh.creation.icosphere(subdivisions=2)
    ball.apply_translation((0.2, -0.1, 0.3))
    ball.export(folder / "ball.ply")
    (folder / "spec.toml").write_text('[dataset]\ninputs = ["box.obj", "ball.ply"]\nwidth = 96\nheight = 64\n'
                                      'formats = ["nerfstudio", "colmap", "nerf_synthetic"]\nunits_mm = 250.0\n'
                                      'aov = ["mask"]\n'
                                      '[views]\ncount = 5\nelevation = [10.0, 40.0]\n')
    dataset.render(folder / "spec.toml", folder / "out", client="single-process")
    return folder / "out"


def rows(out):
    return formats.read_rows(out)


def test_the_spec_adds_the_aovs_a_format_reads_and_each_row_has_its_files(out):
    spec = dataset.read_spec(out.parent / "spec.toml")
    assert spec.formats == ("nerfstudio", "colmap", "nerf_synthetic") and spec.units_mm == 250.0
    # COLMAP's points read depth, NeRF-synthetic's alpha ids; the masks asked for give nerfstudio its mask_path
    assert spec.recipe.aovs == ("depth", "object_id", "mask")
    assert len(rows(out)) == 20


def test_nerfstudio_cameras_project_the_vertices_where_raster_s_do(out):
    for name in ("box", "ball"):
        document = json.loads((out / name / "transforms.json").read_text())
        assert document["camera_model"] == "OPENCV" and (document["w"], document["h"]) == (96, 64)
        assert all(document[k] == 0.0 for k in ("k1", "k2", "p1", "p2"))
        mine = [row for row in rows(out) if row["name"] == name]
        assert [f["file_path"] for f in document["frames"]] == [os.path.basename(r["image"]) for r in mine]
        for frame, row in zip(document["frames"], mine):
            # nerfstudio: camera-to-world, OpenGL axes (x right, y up, looking down -z), centres at +0.5
            c2w = np.array(frame["transform_matrix"])
            camera = (BOX - c2w[:3, 3]) @ c2w[:3, :3]
            x = document["fl_x"] * camera[:, 0] / -camera[:, 2] + document["cx"]
            y = document["fl_y"] * -camera[:, 1] / -camera[:, 2] + document["cy"]
            np.testing.assert_allclose(np.stack([x, y], 1), project_raster(row, BOX) + 0.5, atol=1e-3)
            assert os.path.exists(out / name / frame["file_path"])


def test_nerfstudio_depth_images_are_uint16_millimetres_of_the_depth(out):
    for row in rows(out):
        document = json.loads((out / row["name"] / "transforms.json").read_text())
        frame = document["frames"][row["view"]]
        millimetres = iio.imread(out / row["name"] / frame["depth_file_path"])
        depth = np.load(out / row["depth"])
        assert millimetres.dtype == np.uint16 and millimetres.shape == depth.shape
        assert np.array_equal(millimetres, np.where(depth > 0, np.rint(depth.astype(np.float64) * 250.0), 0))
        assert (millimetres > 0).sum() > 500


def test_nerfstudio_masks_are_the_pixels_some_object_is_seen_at_read_as_its_dataparser_reads_them(out):
    from PIL import Image

    for row in rows(out):
        frame = json.loads((out / row["name"] / "transforms.json").read_text())["frames"][row["view"]]
        with Image.open(out / row["name"] / frame["mask_path"]) as image:  # nerfstudio: nonzero is kept
            mask = np.array(image)
        keep = (mask[..., 0] if mask.ndim == 3 else mask).astype(bool)
        assert mask.dtype == np.uint8 and np.array_equal(keep, np.load(out / row["id"]) >= 0)
        assert 0 < keep.mean() < 1


def test_an_export_at_another_scale_writes_every_depth_image_again(out):
    row = rows(out)[0]
    depth = np.load(out / row["depth"]).astype(np.float64)
    frame = lambda: json.loads((out / row["name"] / "transforms.json").read_text())["frames"][0]  # noqa: E731
    try:
        dataset.export(out, "nerfstudio", units_mm=500.0)
        millimetres = iio.imread(out / row["name"] / frame()["depth_file_path"])
        assert np.array_equal(millimetres, np.where(depth > 0, np.rint(depth * 500.0), 0))
    finally:
        dataset.export(out, "nerfstudio", units_mm=250.0)
    assert np.array_equal(iio.imread(out / row["name"] / frame()["depth_file_path"]),
                          np.where(depth > 0, np.rint(depth * 250.0), 0))


def test_depth_beyond_a_uint16_is_no_depth():
    depth = np.array([[0.0, 1.0, 65.535, 65.5356, 1e9]], dtype=np.float32)
    assert formats.depth_millimetres(depth, 1000.0).tolist() == [[0, 1000, 65535, 0, 0]]


def test_pycolmap_reads_the_model_and_projects_the_vertices_where_raster_does(out):
    pycolmap = pytest.importorskip("pycolmap")
    for name in ("box", "ball"):
        model = pycolmap.Reconstruction(str(out / name / "colmap" / "sparse" / "0"))
        mine = [row for row in rows(out) if row["name"] == name]
        assert model.num_images() == len(mine) and model.num_cameras() == 1
        camera = model.cameras[1]
        assert camera.model_name == "PINHOLE" and (camera.width, camera.height) == (96, 64)
        for row in mine:
            image = model.find_image_with_name(os.path.basename(row["image"]))
            projected = np.array([image.project_point(p) for p in BOX])
            np.testing.assert_allclose(projected, project_raster(row, BOX) + 0.5, atol=1e-3)


def test_colmap_points_lie_where_the_depth_images_saw_them_in_their_pixels_colours(out):
    pycolmap = pytest.importorskip("pycolmap")
    for name in ("box", "ball"):
        model = pycolmap.Reconstruction(str(out / name / "colmap" / "sparse" / "0"))
        mine = {os.path.basename(row["image"]): row for row in rows(out) if row["name"] == name}
        assert model.num_points3D() > 3000
        assert model.compute_mean_reprojection_error() < 1e-6
        for point_id, point in list(model.points3D.items())[::97]:
            (element,) = point.track.elements
            image = model.images[element.image_id]
            row = mine[image.name]
            x, y = image.points2D[element.point2D_idx].xy
            column, line = int(x - 0.5), int(y - 0.5)  # the pixel it was seen at
            np.testing.assert_allclose(project_raster(row, point.xyz[None])[0], (column, line), atol=1e-3)
            camera_from_world = np.linalg.inv(np.asarray(row["world_from_camera"]))
            eye_depth = -(camera_from_world[:3, :3] @ point.xyz + camera_from_world[:3, 3])[2]
            assert eye_depth == pytest.approx(np.load(out / row["depth"])[line, column], rel=1e-6)
            assert tuple(point.color) == tuple(iio.imread(out / row["image"])[line, column, :3])
            if name == "box":  # on one of the box's faces
                assert np.abs(np.abs(point.xyz) - (0.5, 0.75, 0.4)).min() < 1e-5


def test_nerf_synthetic_cameras_splits_and_rgba_images(out):
    for name in ("box", "ball"):
        folder = out / name / "nerf_synthetic"
        mine = {int(row["view"]): row for row in rows(out) if row["name"] == name}
        seen = []
        for split in ("train", "val", "test"):
            document = json.loads((folder / f"transforms_{split}.json").read_text())
            for frame in document["frames"]:
                view = int(frame["file_path"].rsplit("/", 1)[1])
                seen.append(view)
                row = mine[view]
                assert frame["file_path"] == f"./{split}/{view:04d}" and split == formats.split_of(view)
                # the Blender loaders: focal from camera_angle_x, the principal point at the centre (pixel
                # centres at +0.5, as nerfstudio's blender parser counts them), camera to world in OpenGL axes
                width, height = row["width"], row["height"]
                focal = 0.5 * width / np.tan(0.5 * document["camera_angle_x"])
                c2w = np.array(frame["transform_matrix"])
                camera = (BOX - c2w[:3, 3]) @ c2w[:3, :3]
                x = focal * camera[:, 0] / -camera[:, 2] + width / 2
                y = focal * -camera[:, 1] / -camera[:, 2] + height / 2
                np.testing.assert_allclose(np.stack([x, y], 1), project_raster(row, BOX) + 0.5, atol=1e-3)
                rgba = iio.imread(folder / f"{frame['file_path']}.png")
                assert rgba.shape == (height, width, 4)
                assert np.array_equal(rgba[..., :3], iio.imread(out / row["image"])[..., :3])
                assert np.array_equal(rgba[..., 3], np.where(np.load(out / row["id"]) >= 0, 255, 0))
        assert sorted(seen) == sorted(mine) and {formats.split_of(v) for v in seen} == {"train", "val", "test"}


def test_nerf_synthetic_refuses_views_whose_cameras_differ(out, tmp_path):
    import shutil

    copy = tmp_path / "copy"
    shutil.copytree(out, copy)
    lines = [json.loads(line) for line in (copy / "index.jsonl").read_text().splitlines()]
    lines[1]["K"][0][0] *= 1.1  # one view zoomed
    (copy / "index.jsonl").write_text("".join(json.dumps(line) + "\n" for line in lines))
    with pytest.raises(dataset.DatasetError, match="nerf_synthetic holds one camera angle for every view"):
        dataset.export(copy, "nerf_synthetic")
    assert dataset.export(copy, "nerfstudio")  # which holds a camera per frame


def test_export_from_out_writes_the_bytes_the_run_wrote(out):
    for format in ("nerfstudio", "colmap", "nerf_synthetic"):
        paths = dataset.export(out, format, units_mm=250.0)
        assert len(paths) >= 2 * 3
        before = {path: open(path, "rb").read() for path in paths}
        assert dataset.export(out, format, units_mm=250.0) == paths
        assert all(open(path, "rb").read() == data for path, data in before.items())  # deterministic
    first = (out / "box" / "colmap" / "sparse" / "0" / "points3D.txt").read_bytes()
    dataset.render(out.parent / "spec.toml", out, client="single-process")  # a rerun: every view complete
    assert (out / "box" / "colmap" / "sparse" / "0" / "points3D.txt").read_bytes() == first


@pytest.mark.parametrize("arguments, pattern", [
    (("tiff",), "export format must be one of 'nerfstudio', 'colmap', 'nerf_synthetic', 'bop', 'coco'; got 'tiff'"),
    (("colmap", 0.0), "export units_mm must be a positive number"),
    (("colmap", float("nan")), "export units_mm must be a positive number"),
])
def test_bad_export_arguments_are_dataset_errors(out, arguments, pattern):
    with pytest.raises(dataset.DatasetError, match=pattern):
        dataset.export(out, *arguments)


def test_export_of_a_format_whose_aov_was_not_rendered_says_what_to_add(tmp_path):
    trimesh.creation.box().export(tmp_path / "box.obj")
    (tmp_path / "spec.toml").write_text('[dataset]\ninputs = "box.obj"\nwidth = 16\nheight = 16\n[views]\ncount = 1\n')
    dataset.render(tmp_path / "spec.toml", tmp_path / "out", client="single-process")
    with pytest.raises(dataset.DatasetError, match='colmap needs the depth AOV.*add "depth" to'):
        dataset.export(tmp_path / "out", "colmap")
    assert not (tmp_path / "out" / "box" / "colmap").exists()
    assert dataset.export(tmp_path / "out", "nerfstudio")  # needs no AOV: written without depth paths
    document = json.loads((tmp_path / "out" / "box" / "transforms.json").read_text())
    assert "depth_file_path" not in document["frames"][0]
    with pytest.raises(dataset.DatasetError, match="has no index.jsonl"):
        dataset.export(tmp_path, "nerfstudio")


def test_an_index_naming_a_folder_outside_out_writes_nothing_there(out, tmp_path):
    import shutil

    copy = tmp_path / "copy"
    shutil.copytree(out, copy)
    lines = (copy / "index.jsonl").read_text().splitlines()
    forged = [json.dumps(dict(json.loads(line), name="../escaped")) for line in lines]
    (copy / "index.jsonl").write_text("\n".join(forged) + "\n")
    with pytest.raises(dataset.DatasetError, match="outside"):
        dataset.export(copy, "nerfstudio")
    assert not (tmp_path / "escaped").exists()


@pytest.mark.parametrize("text, error", [
    ('formats = ["bop2"]', "dataset.formats: must be a list of any of 'nerfstudio', 'colmap', 'nerf_synthetic', "
                           "'bop', 'coco'; got"),
    ('formats = "colmap"', "dataset.formats: must be a list of any of"),
    ("units_mm = 0", "dataset.units_mm: must be a positive number"),
    ("units_mm = -5.0", "dataset.units_mm: must be a positive number"),
])
def test_bad_format_settings_are_spec_errors(tmp_path, text, error):
    trimesh.creation.box().export(tmp_path / "box.obj")
    (tmp_path / "spec.toml").write_text(f'[dataset]\ninputs = "box.obj"\n{text}\n')
    with pytest.raises(dataset.SpecError) as caught:
        dataset.read_spec(tmp_path / "spec.toml")
    assert any(error in line for line in caught.value.errors), caught.value.errors


def test_the_format_table_is_complete():
    assert tuple(formats.FORMATS) == tuple(f.name for f in formats.FORMAT_TABLE) == ("nerfstudio", "colmap",
                                                                                     "nerf_synthetic", "bop", "coco")
    assert {f.scope for f in formats.FORMAT_TABLE} == {"input", "dataset"}
    for row in formats.FORMAT_TABLE:
        assert callable(row.write) and row.description and all(aov is AOVS[aov.name] for aov in row.needs)


# ---- BOP: read back by bop_toolkit's conventions ----

@pytest.fixture(scope="module")
def bop(tmp_path_factory):
    folder = tmp_path_factory.mktemp("bop")
    pair = trimesh.Scene()
    pair.add_geometry(trimesh.creation.box(extents=(2.0, 0.3, 2.0)), node_name="base", geom_name="base",
                      transform=trimesh.transformations.translation_matrix((0.0, -0.6, 0.0)))
    scaled = trimesh.transformations.translation_matrix((0.3, 0.0, -0.5)) @ np.diag([1.5, 1.5, 1.5, 1.0])
    pair.add_geometry(trimesh.creation.icosphere(2, radius=0.5), node_name="ball", geom_name="ball",
                      transform=scaled)  # a scaled node: its scale goes into its model, its pose stays rigid
    pair.export(folder / "pair.glb")
    trimesh.creation.box(extents=(0.5, 0.5, 0.5)).export(folder / "cube.obj")
    (folder / "spec.toml").write_text('[dataset]\ninputs = ["pair.glb", "cube.obj"]\nwidth = 96\nheight = 72\n'
                                      'formats = ["bop"]\nunits_mm = 1000.0\n[views]\ncount = 3\n'
                                      'elevation = [20.0]\n')
    dataset.render(folder / "spec.toml", folder / "out", client="single-process")
    return folder


def _json_file(path):
    return json.loads(path.read_text())


def test_bop_models_are_the_meshes_in_millimetres_with_their_info(bop):
    models = bop / "out" / "bop" / "models"
    info = _json_file(models / "models_info.json")
    assert sorted(info) == ["1", "2", "3"]  # the ball, the base, the cube: one model per distinct mesh
    for obj_id, entry in info.items():
        model = trimesh.load(models / f"obj_{int(obj_id):06d}.ply", process=False)
        low, high = model.vertices.min(axis=0), model.vertices.max(axis=0)
        np.testing.assert_allclose([entry["min_x"], entry["min_y"], entry["min_z"]], low, atol=1e-3)
        np.testing.assert_allclose([entry["size_x"], entry["size_y"], entry["size_z"]], high - low, atol=1e-3)
        pairwise = np.sqrt(((model.vertices[:, None] - model.vertices[None]) ** 2).sum(-1)).max()
        assert entry["diameter"] == pytest.approx(pairwise, rel=1e-6)
    sizes = sorted(tuple(np.round([e["size_x"], e["size_y"], e["size_z"]])) for e in info.values())
    assert sizes == [(500.0, 500.0, 500.0), (1500.0, 1500.0, 1500.0), (2000.0, 300.0, 2000.0)]


def test_bop_poses_project_the_models_into_their_visible_masks_where_the_depth_sees_them(bop):
    root = bop / "out" / "bop"
    info = _json_file(root / "models" / "models_info.json")
    rng = np.random.default_rng(0)
    models = {}
    for k in info:  # points all over each model's surface (a box's 8 vertices all lie on silhouette edges)
        model = trimesh.load(root / "models" / f"obj_{int(k):06d}.ply", process=False)
        weights = rng.dirichlet(np.ones(3), 3000)
        models[int(k)] = np.einsum("nk,nkd->nd", weights, model.vertices[model.faces[rng.integers(0, len(model.faces),
                                                                                                  3000)]])
    checked = 0
    for scene in sorted((root / "train_pbr").iterdir()):
        cameras, truths = _json_file(scene / "scene_camera.json"), _json_file(scene / "scene_gt.json")
        infos = _json_file(scene / "scene_gt_info.json")
        assert sorted(cameras) == sorted(truths) == sorted(infos) == ["0", "1", "2"]
        for image_id, camera in cameras.items():
            K = np.array(camera["cam_K"]).reshape(3, 3)
            depth = iio.imread(scene / "depth" / f"{int(image_id):06d}.png").astype(np.float64) * camera["depth_scale"]
            for k, (truth, counts) in enumerate(zip(truths[image_id], infos[image_id])):
                visib = iio.imread(scene / "mask_visib" / f"{int(image_id):06d}_{k:06d}.png") == 255
                amodal = iio.imread(scene / "mask" / f"{int(image_id):06d}_{k:06d}.png") == 255
                R, t = np.array(truth["cam_R_m2c"]).reshape(3, 3), np.array(truth["cam_t_m2c"])
                assert np.allclose(R @ R.T, np.eye(3), atol=1e-9) and np.linalg.det(R) == pytest.approx(1.0)
                camera_points = models[truth["obj_id"]] @ R.T + t  # bop_toolkit's misc.project_pts
                pixels = camera_points @ K.T
                u, v = pixels[:, 0] / pixels[:, 2], pixels[:, 1] / pixels[:, 2]
                column, row = np.rint(u).astype(int), np.rint(v).astype(int)
                inside = (column >= 0) & (column < 96) & (row >= 0) & (row < 72)
                seen = np.zeros(len(u), dtype=bool)
                seen[inside] = np.abs(depth[row[inside], column[inside]] - camera_points[inside, 2]) < 5.0  # mm
                if seen.sum() > 10:
                    assert visib[row[seen], column[seen]].mean() > 0.9, (scene.name, image_id, k)
                    checked += 1
                # the counts are the masks', and the visible mask lies in the whole one
                assert counts["px_count_all"] == amodal.sum() and counts["px_count_visib"] == visib.sum()
                assert not (visib & ~amodal).any()
                assert counts["px_count_valid"] == (amodal & (depth > 0)).sum()
                if amodal.any():
                    assert counts["visib_fract"] == pytest.approx(visib.sum() / amodal.sum())
    assert checked >= 6


def test_bop_depth_is_the_depth_aov_in_millimetres_and_the_camera_the_index_s(bop):
    out = bop / "out"
    for row in rows(out):
        number = 0 if row["name"] == "pair" else 1
        scene = out / "bop" / "train_pbr" / f"{number:06d}"
        camera = _json_file(scene / "scene_camera.json")[str(row["view"])]
        stored = iio.imread(scene / "depth" / f"{row['view']:06d}.png").astype(np.float64) * camera["depth_scale"]
        expected = np.load(out / row["depth"]).astype(np.float64) * 1000.0
        assert np.abs(stored - expected).max() <= camera["depth_scale"] / 2 + 1e-6
        R_cw, t_cw = formats.camera_from_world_opencv(row)
        np.testing.assert_allclose(np.array(camera["cam_R_w2c"]).reshape(3, 3), R_cw, atol=1e-12)
        np.testing.assert_allclose(camera["cam_t_w2c"], t_cw * 1000.0, atol=1e-9)
        assert (scene / "rgb" / f"{row['view']:06d}.png").read_bytes() == (out / row["image"]).read_bytes()


def test_a_bop_export_again_reuses_each_model_s_diameter_and_writes_the_same_bytes(bop, monkeypatch):
    models = bop / "out" / "bop" / "models"
    before = {path.name: path.read_bytes() for path in models.iterdir()}
    assert ".diameters.json" in before and len(_json_file(models / ".diameters.json")) == 3

    def searched(vertices):
        raise AssertionError("a known model's diameter was searched for again")

    monkeypatch.setattr(formats, "_diameter", searched)
    dataset.export(bop / "out", "bop", spec=bop / "spec.toml")
    assert {path.name: path.read_bytes() for path in models.iterdir()} == before
    # a diameter file that is not raster's (or is damaged) is only a cache: the diameters are found again
    monkeypatch.undo()
    (models / ".diameters.json").write_text("[not raster's]")
    dataset.export(bop / "out", "bop", spec=bop / "spec.toml")
    assert {path.name: path.read_bytes() for path in models.iterdir()} == before


def test_bop_needs_the_spec_for_its_models(bop):
    with pytest.raises(dataset.DatasetError, match="bop needs the dataset's spec"):
        dataset.export(bop / "out", "bop")
    written = dataset.export(bop / "out", "bop", spec=bop / "spec.toml")
    assert any(path.endswith("models_info.json") for path in written)


# ---- COCO: read back by pycocotools ----

def test_the_rle_is_pycocotools_encoding_of_the_mask():
    mask_utils = pytest.importorskip("pycocotools.mask")
    rng = np.random.default_rng(0)
    for trial in range(200):
        height, width = rng.integers(1, 40, 2)
        mask = rng.random((height, width)) < rng.random()
        if trial % 4 == 0:  # long runs: counts past 31 take several characters, differences go negative
            mask = np.zeros((height, width), dtype=bool)
            mask[rng.integers(0, height):, rng.integers(0, width):] = True
        expected = mask_utils.encode(np.asfortranarray(mask.astype(np.uint8)))
        assert formats.rle(mask) == {"size": [int(height), int(width)], "counts": expected["counts"].decode()}


@pytest.mark.filterwarnings("ignore::DeprecationWarning")  # pycocotools' own use of NumPy 2's __array__
def test_pycocotools_loads_the_instances_with_their_visible_and_amodal_masks(bop, tmp_path):
    coco_module = pytest.importorskip("pycocotools.coco")
    mask_utils = pytest.importorskip("pycocotools.mask")
    out = bop / "out"
    (path,) = dataset.export(out, "coco", spec=bop / "spec.toml")
    coco = coco_module.COCO(path)
    assert len(coco.getImgIds()) == 6 and {c["name"] for c in coco.loadCats(coco.getCatIds())} >= {"base", "ball"}
    by_image = {image["file_name"]: image["id"] for image in coco.loadImgs(coco.getImgIds())}
    checked = 0
    for row in rows(out):
        ids = np.load(out / row["id"])
        annotations = coco.loadAnns(coco.getAnnIds(imgIds=[by_image[row["image"]]]))
        seen = {k for k in np.unique(ids) if k >= 0}
        assert {a["raster_object_id"] for a in annotations} == seen  # an annotation for every object seen
        for annotation in annotations:
            k = annotation["raster_object_id"]
            visible = coco.annToMask(annotation).astype(bool)
            np.testing.assert_array_equal(visible, ids == k)
            amodal = mask_utils.decode(annotation["amodal_segmentation"]).astype(bool)
            np.testing.assert_array_equal(amodal, iio.imread(out / row["mask"].format(id=k)) == 255)
            assert annotation["area"] == mask_utils.area(annotation["segmentation"]) == visible.sum()
            np.testing.assert_allclose(annotation["bbox"], mask_utils.toBbox(annotation["segmentation"]))
            np.testing.assert_allclose(annotation["amodal_bbox"], mask_utils.toBbox(annotation["amodal_segmentation"]))
            assert annotation["iscrowd"] == 0 and not (visible & ~amodal).any()
            category = coco.loadCats(annotation["category_id"])[0]
            assert category["name"] == row["object_names"][str(k)] and category["supercategory"] == row["input"]
            checked += 1
    assert checked >= 6


@pytest.mark.filterwarnings("ignore::DeprecationWarning")  # pycocotools' own use of NumPy 2's __array__
def test_bop_scene_gt_coco_holds_each_seen_instance_s_visible_mask(bop):
    coco_module = pytest.importorskip("pycocotools.coco")
    for scene in sorted((bop / "out" / "bop" / "train_pbr").iterdir()):
        coco = coco_module.COCO(str(scene / "scene_gt_coco.json"))
        truths = _json_file(scene / "scene_gt.json")
        for image_id, instances in truths.items():
            annotations = coco.loadAnns(coco.getAnnIds(imgIds=[int(image_id)]))
            seen = [k for k in range(len(instances))
                    if (iio.imread(scene / "mask_visib" / f"{int(image_id):06d}_{k:06d}.png") == 255).any()]
            assert len(annotations) == len(seen)
            for annotation, k in zip(annotations, seen):
                visib = iio.imread(scene / "mask_visib" / f"{int(image_id):06d}_{k:06d}.png") == 255
                np.testing.assert_array_equal(coco.annToMask(annotation).astype(bool), visib)
                assert annotation["category_id"] == instances[k]["obj_id"]


# ---- raster.bop.Renderer: bop_toolkit's renderer interface ----

def test_the_bop_renderer_redraws_each_instance_s_amodal_mask_and_depth_from_the_ground_truth(bop):
    import raster.bop

    root = bop / "out" / "bop"
    scene = root / "train_pbr" / "000000"
    cameras, truths = _json_file(scene / "scene_camera.json"), _json_file(scene / "scene_gt.json")
    renderer = raster.bop.Renderer(96, 72)
    for obj_id in _json_file(root / "models" / "models_info.json"):
        renderer.add_object(int(obj_id), root / "models" / f"obj_{int(obj_id):06d}.ply")
    compared = 0
    for image_id, camera in cameras.items():
        K = np.array(camera["cam_K"]).reshape(3, 3)
        depth = iio.imread(scene / "depth" / f"{int(image_id):06d}.png").astype(np.float64) * camera["depth_scale"]
        for k, truth in enumerate(truths[image_id]):
            out = renderer.render_object(truth["obj_id"], np.array(truth["cam_R_m2c"]).reshape(3, 3),
                                         truth["cam_t_m2c"], K[0, 0], K[1, 1], K[0, 2], K[1, 2])
            assert out["rgb"].shape == (72, 96, 3) and out["depth"].dtype == np.float32
            drawn = out["depth"] > 0
            amodal = iio.imread(scene / "mask" / f"{int(image_id):06d}_{k:06d}.png") == 255
            visib = iio.imread(scene / "mask_visib" / f"{int(image_id):06d}_{k:06d}.png") == 255
            # the object alone, from its model and pose: its amodal mask, but for rounding on edge pixels
            assert (drawn != amodal).sum() <= max(3, 0.02 * amodal.sum()), (image_id, k)
            # where it is seen in the scene, its own depth is the scene's (bop_toolkit's visibility test)
            both = visib & drawn
            assert np.abs(out["depth"][both] - depth[both]).max() < 1.0  # mm
            compared += int(both.sum())
    assert compared > 1000


def test_the_bop_renderer_refuses_an_unknown_object_and_bad_poses(tmp_path):
    import raster.bop

    trimesh.creation.box(extents=(40, 40, 40)).export(tmp_path / "obj_000001.ply")
    renderer = raster.bop.Renderer(32, 24, mode="depth")
    renderer.add_object(1, tmp_path / "obj_000001.ply")
    out = renderer.render_object(1, np.eye(3), [0, 0, 300], 40.0, 40.0, 15.5, 11.5)
    assert set(out) == {"depth"} and out["depth"][12, 16] == pytest.approx(280.0, abs=1e-3)
    with pytest.raises(raster.RasterValueError, match="object 2 was not added"):
        renderer.render_object(2, np.eye(3), [0, 0, 300], 40.0, 40.0, 15.5, 11.5)
    with pytest.raises(raster.RasterTypeError, match="R must be 3x3 and t 3 numbers"):
        renderer.render_object(1, np.eye(4), [0, 0, 300], 40.0, 40.0, 15.5, 11.5)
    with pytest.raises(raster.RasterValueError, match="mode must be one of"):
        raster.bop.Renderer(32, 24, mode="normals")
