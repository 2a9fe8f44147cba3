"""Dataset formats: what pose-estimation, NeRF and Gaussian-splatting trainers read, written from OUT's index rows.

`FORMATS` is the registry (a row per `[dataset] formats` name); run.export(out, format) writes one from
an existing OUT (its index.jsonl, through write_format), and `raster dataset` writes each format its spec names once the index is
written, from the same rows (a cluster's client, from what it gathered). Every file is written whole
(output.write_bytes) on each run, from every row OUT holds: deterministic, atomic, resumable (a per-view
image only where it is missing or older than the files it is made from).

Cameras: raster's K puts pixel centres at integers (OpenCV's convention); nerfstudio and COLMAP put them
at +0.5, so their cx, cy are K's plus 0.5 (and a COLMAP 2D point's x, y a pixel's column and row plus
0.5). Depth images they read are uint16 millimetres: eye-space depth (along the view axis) times
`units_mm` (millimetres per world unit, [dataset] units_mm: 1000 for metres), rounded; background and
depths beyond 65,535 mm are 0 (no depth).

  nerfstudio   OUT/NAME/transforms.json per input: camera_model "OPENCV" with zero distortion, fl_x, fl_y,
               cx, cy, w, h, and per frame file_path (relative to OUT/NAME), transform_matrix (camera to
               world, OpenGL axes: the index's world_from_camera) and, with the depth AOV,
               depth_file_path (VVVV.depth_mm.png beside the image; depth_units_mm records the scale),
               and with the mask AOV mask_path (VVVV.foreground.png: 255 where some object is seen)
  nerf_synthetic
               OUT/NAME/nerf_synthetic/ per input, the NeRF-synthetic (Blender) layout instant-ngp and
               nerfstudio's blender parser read: transforms_train.json, transforms_val.json and
               transforms_test.json (camera_angle_x, and per frame file_path "./SPLIT/VVVV" without its
               suffix and transform_matrix, camera to world in OpenGL axes) and SPLIT/VVVV.png, RGBA: the
               colour, alpha 255 where a face is seen (the object_id AOV, which the spec adds). Views
               split by split_of: every 8th from view 0 test, every 8th from view 4 val, the rest
               train. Its one camera_angle_x needs one K for every view, square pixels, the principal
               point at the centre (orbit and random views; poses views too)
  colmap       OUT/NAME/colmap/sparse/0/cameras.txt, images.txt, points3D.txt per input, COLMAP's text model:
               PINHOLE cameras (one per distinct intrinsics), each image's world-to-camera quaternion (QW,
               QX, QY, QZ) and translation in OpenCV axes and its file name (relative to OUT/NAME: COLMAP's
               image_path, or `-i ..` from the colmap folder), and POINTS_PER_INPUT points of the visible
               surface back-projected from the depth images, each with its pixel's colour and a track of
               the one image and 2D point it was seen at (needs the depth AOV, which the spec adds)
  bop          OUT/bop/ for the whole dataset (scope "dataset"): models/obj_NNNNNN.ply in millimetres, one per
               distinct mesh and scale (a scaled object's scale goes into its model, its pose stays rigid),
               models_info.json (the diameters kept in models/.diameters.json for reruns), and
               train_pbr/SSSSSS/ per input (SSSSSS its number in the spec):
               rgb/, depth/ (uint16, mm / depth_scale), mask/ and mask_visib/ IIIIII_GGGGGG.png (each
               object's amodal and visible masks), scene_camera.json, scene_gt.json, scene_gt_info.json,
               scene_gt_coco.json (the visible masks as COCO instances, categories the obj_ids);
               needs the spec (the inputs' meshes) and the depth, object_id and mask AOVs
  coco         OUT/coco/annotations.json for the whole dataset: COCO's instances, images (file_name relative
               to OUT), categories (one per distinct input and object name, its supercategory the input)
               and an annotation per object seen in an image: its visible mask as compressed RLE
               (pycocotools' encoding), area, bbox, iscrowd 0, and its amodal mask as amodal_segmentation
               (with amodal_area and amodal_bbox, as COCOA and KINS have them) and raster_object_id
"""

import hashlib
import json
import math
import os
from typing import Callable, NamedTuple

import numpy as np
from PIL import Image

from ..aovs import AOVS
from ..io.output import encode_image, write_bytes
from .errors import DatasetError
from .index import INDEX_LINES

DEPTH_MM_SUFFIX = ".depth_mm.png"
FOREGROUND_SUFFIX = ".foreground.png"  # nerfstudio's mask_path: 255 where some object is seen
POINTS_PER_INPUT = 8192  # COLMAP points sampled from each input's depth images, spread over its views
MAX_DEPTH_MM = 65535  # a uint16's largest value
# each BOP model's diameter by the sha256 of its float64 vertices (mm): the all-pairs search over a hull is
# O(n^2) (4 s for a 20,480-face sphere), paid once per model, not again by every rerun or export
DIAMETERS = "bop/models/.diameters.json"


class Format(NamedTuple):
    name: str
    needs: tuple  # the AOV rows (aovs.AOVS) whose files the writer reads (the spec adds them)
    write: Callable  # write(out, rows of one input, units_mm, seed) -> [paths written]; of a "dataset" scope:
    #                  write(out, every row, units_mm, spec, load)
    description: str
    scope: str = "input"  # "input": a writer call per input folder; "dataset": one for all (BOP's models)


def _grouped(rows):
    """The rows per input folder (name), each list in view order; folders in the order first seen."""
    groups = {}
    for row in rows:
        groups.setdefault(row["name"], []).append(row)
    return {name: sorted(group, key=lambda row: row["view"]) for name, group in groups.items()}


def _shifted_intrinsics(row):
    """(fx, fy, cx, cy) with pixel centres at +0.5 (nerfstudio's and COLMAP's convention)."""
    K = np.asarray(row["K"], dtype=np.float64)
    return float(K[0, 0]), float(K[1, 1]), float(K[0, 2]) + 0.5, float(K[1, 2]) + 0.5


def _depth(out, row):
    """The view's float32 eye-space depth image (0 = background)."""
    return np.load(_inside(out, row["depth"]))


def depth_millimetres(depth, units_mm):
    """uint16 millimetres of an eye-space depth image: 0 for background and for depths beyond 65,535 mm."""
    millimetres = np.rint(depth.astype(np.float64) * units_mm)
    valid = (depth > 0) & (millimetres <= MAX_DEPTH_MM)
    return np.where(valid, millimetres, 0).astype(np.uint16)


def _stale(path, *sources):
    """Whether `path` must be written (again): missing, or older than a file it is made from. A rerun
    rewrites the formats' small files whole, and their per-view images only where a view changed."""
    try:
        made = os.stat(path).st_mtime_ns
    except FileNotFoundError:
        return True
    return any(os.stat(source).st_mtime_ns > made for source in sources)


def _json(document):
    return (json.dumps(document, indent=2) + "\n").encode("utf-8")


def _inside(out, relative):
    """OUT/relative, refused (OutsideError) unless it resolves inside OUT: the index is read back from OUT."""
    from .paths import inside

    return inside(out, relative.replace(os.sep, "/"))


def write_nerfstudio(out, name, rows, units_mm, seed):
    folder = os.path.join(out, name)
    first = rows[0]
    fx, fy, cx, cy = _shifted_intrinsics(first)
    document = {"camera_model": "OPENCV", "fl_x": fx, "fl_y": fy, "cx": cx, "cy": cy, "w": int(first["width"]),
                "h": int(first["height"]), "k1": 0.0, "k2": 0.0, "p1": 0.0, "p2": 0.0,
                "depth_units_mm": units_mm, "frames": []}  # nerfstudio reads the keys it knows
    path = _inside(out, f"{name}/transforms.json")
    try:  # the depth images of an earlier run at another scale are all stale
        with open(path, encoding="utf-8") as file:
            same_scale = json.load(file).get("depth_units_mm") == units_mm
    except (OSError, ValueError, AttributeError):
        same_scale = False
    written = []
    for row in rows:
        frame = {"file_path": os.path.relpath(os.path.join(out, row["image"]), folder).replace(os.sep, "/"),
                 "transform_matrix": np.asarray(row["world_from_camera"], dtype=np.float64).tolist()}
        if _shifted_intrinsics(row) != (fx, fy, cx, cy) or (row["width"], row["height"]) != (first["width"],
                                                                                                first["height"]):
            frame.update(zip(("fl_x", "fl_y", "cx", "cy"), _shifted_intrinsics(row)), w=int(row["width"]),
                         h=int(row["height"]))  # nerfstudio's per-frame intrinsics
        if row.get("depth"):
            depth_path = _inside(out, row["image"][:-len(".png")] + DEPTH_MM_SUFFIX)
            if not same_scale or _stale(depth_path, _inside(out, row["depth"])):
                write_bytes(depth_path, encode_image(depth_millimetres(_depth(out, row), units_mm), ".png"))
            written.append(depth_path)
            frame["depth_file_path"] = os.path.relpath(depth_path, folder).replace(os.sep, "/")
        if row.get("mask"):  # asked for masks: the pixels to train on, nerfstudio's mask (nonzero: keep)
            mask_path = _inside(out, row["image"][:-len(".png")] + FOREGROUND_SUFFIX)
            sources = [_inside(out, row["mask"].format(id=k)) for k in range(len(row["objects"]))]
            if _stale(mask_path, *sources):
                write_bytes(mask_path, encode_image(np.where(_union(sources), 255, 0).astype(np.uint8), ".png"))
            written.append(mask_path)
            frame["mask_path"] = os.path.relpath(mask_path, folder).replace(os.sep, "/")
        document["frames"].append(frame)
    write_bytes(path, _json(document))
    return written + [path]


def _union(paths):
    """The pixels some of the 8-bit mask images `paths` holds (nonzero)."""
    union = None
    for path in paths:
        with Image.open(path) as image:
            inside = np.asarray(image) > 0
        union = inside if union is None else union | inside
    return union


def _quaternion(R):
    """(w, x, y, z), w >= 0, of the rotation matrix R (Shepperd's method: stable for every rotation)."""
    trace = np.trace(R)
    candidates = [trace, R[0, 0], R[1, 1], R[2, 2]]
    k = int(np.argmax(candidates))
    if k == 0:
        w = math.sqrt(1.0 + trace) / 2.0
        q = [w, (R[2, 1] - R[1, 2]) / (4 * w), (R[0, 2] - R[2, 0]) / (4 * w), (R[1, 0] - R[0, 1]) / (4 * w)]
    else:
        i, j, l = k - 1, k % 3, (k + 1) % 3
        s = math.sqrt(max(0.0, 1.0 + R[i, i] - R[j, j] - R[l, l])) * 2.0
        q = [0.0] * 4
        q[0] = (R[l, j] - R[j, l]) / s
        q[1 + i] = s / 4.0
        q[1 + j] = (R[j, i] + R[i, j]) / s
        q[1 + l] = (R[l, i] + R[i, l]) / s
    q = np.array(q)
    return q if q[0] >= 0 else -q


def camera_from_world_opencv(row):
    """(R, t) of the view's world-to-camera transform in OpenCV axes (x right, y down, looking down +z)."""
    world_from_camera = np.asarray(row["world_from_camera"], dtype=np.float64) @ np.diag([1.0, -1.0, -1.0, 1.0])
    R = world_from_camera[:3, :3].T
    return R, -R @ world_from_camera[:3, 3]


def _number(value):
    return repr(float(value))


def write_colmap(out, name, rows, units_mm, seed):
    folder = f"{name}/colmap/sparse/0"
    cameras, camera_ids = [], {}
    image_lines, point_lines = [], []
    # view i's share of the points: POINTS_PER_INPUT in all, the views' shares differing by one at most
    shares = np.diff(np.arange(len(rows) + 1) * POINTS_PER_INPUT // len(rows))
    digest = hashlib.sha256(name.encode("utf-8")).digest()  # the input's own stream of the dataset's seed
    rng = np.random.Generator(np.random.PCG64([seed, int.from_bytes(digest[:8], "little")]))
    point_id = 0
    for image_id, row in enumerate(rows, start=1):
        intrinsics = (int(row["width"]), int(row["height"])) + _shifted_intrinsics(row)
        if intrinsics not in camera_ids:
            camera_ids[intrinsics] = len(camera_ids) + 1
            cameras.append(f"{camera_ids[intrinsics]} PINHOLE {intrinsics[0]} {intrinsics[1]} "
                           + " ".join(_number(v) for v in intrinsics[2:]))
        R, t = camera_from_world_opencv(row)
        q = _quaternion(R)
        image_name = os.path.relpath(os.path.join(out, row["image"]), os.path.join(out, name)).replace(os.sep, "/")
        image_lines.append(f"{image_id} {' '.join(_number(v) for v in q)} {' '.join(_number(v) for v in t)} "
                           f"{camera_ids[intrinsics]} {image_name}")
        # points of the visible surface: pixels with depth, a sample of them, back-projected (OpenCV axes)
        depth = _depth(out, row)
        rows_, cols = np.nonzero(depth > 0)
        chosen = (np.sort(rng.permutation(len(rows_))[:shares[image_id - 1]]) if len(rows_)
                  else np.zeros(0, np.int64))
        v, u = rows_[chosen], cols[chosen]
        z = depth[v, u].astype(np.float64)
        K = np.asarray(row["K"], dtype=np.float64)
        camera_points = np.stack([(u - K[0, 2]) / K[0, 0] * z, (v - K[1, 2]) / K[1, 1] * z, z], axis=1)
        world = (camera_points - t) @ R  # R^T (p - t)
        with Image.open(_inside(out, row["image"])) as image:
            colours = np.asarray(image.convert("RGB"))[v, u]
        points2d = []
        for k in range(len(chosen)):
            point_id += 1
            points2d.append(f"{_number(u[k] + 0.5)} {_number(v[k] + 0.5)} {point_id}")
            point_lines.append(f"{point_id} {' '.join(_number(c) for c in world[k])} "
                               f"{' '.join(str(int(c)) for c in colours[k])} 0.0 {image_id} {k}")
        image_lines.append(" ".join(points2d))
    header = "# written by raster dataset (formats.py): COLMAP's text model\n"
    documents = {
        "cameras.txt": header + f"# Number of cameras: {len(cameras)}\n" + "".join(line + "\n" for line in cameras),
        "images.txt": header + f"# Number of images: {len(rows)}\n" + "".join(line + "\n" for line in image_lines),
        "points3D.txt": header + f"# Number of points: {point_id}\n" + "".join(line + "\n" for line in point_lines),
    }
    written = []
    for file_name, text in documents.items():
        path = _inside(out, f"{folder}/{file_name}")
        write_bytes(path, text.encode("utf-8"))
        written.append(path)
    return written


def split_of(view):
    """The NeRF-synthetic split of a view: every 8th (from 0) is test, every 8th from 4 val, the rest train."""
    return "test" if view % 8 == 0 else "val" if view % 8 == 4 else "train"


def write_nerf_synthetic(out, name, rows, units_mm, seed):
    first = rows[0]
    K = np.asarray(first["K"], dtype=np.float64)
    width, height = int(first["width"]), int(first["height"])
    for row in rows:
        k = np.asarray(row["K"], dtype=np.float64)
        centred = np.allclose(k[:2, 2], ((width - 1) / 2.0, (height - 1) / 2.0), rtol=0, atol=1e-9)
        if not (np.array_equal(k, K) and centred and np.isclose(k[0, 0], k[1, 1], rtol=1e-12, atol=0)
                and (row["width"], row["height"]) == (width, height)):
            raise DatasetError(f"nerf_synthetic holds one camera angle for every view, its principal point at the "
                               f"image's centre and square pixels; view {row['view']} of {name} has K "
                               f"{k.tolist()} ({row['width']} x {row['height']}): use nerfstudio instead")
    angle = 2.0 * math.atan(width / (2.0 * K[0, 0]))
    splits, written = {"train": [], "val": [], "test": []}, []
    for row in rows:
        split = split_of(int(row["view"]))
        stem = os.path.basename(row["image"])[:-len(".png")]
        path = _inside(out, f"{name}/nerf_synthetic/{split}/{stem}.png")
        image_path, id_path = _inside(out, row["image"]), _inside(out, row["id"])
        if _stale(path, image_path, id_path):
            with Image.open(image_path) as image:
                colour = np.asarray(image.convert("RGB"))
            covered = np.load(id_path) >= 0  # one sample a pixel: coverage is the alpha
            write_bytes(path, encode_image(np.dstack([colour, np.where(covered, 255, 0).astype(np.uint8)]), ".png"))
        written.append(path)
        splits[split].append({"file_path": f"./{split}/{stem}", "rotation": 0.0,
                              "transform_matrix": np.asarray(row["world_from_camera"], dtype=np.float64).tolist()})
    for split, frames in splits.items():
        path = _inside(out, f"{name}/nerf_synthetic/transforms_{split}.json")
        write_bytes(path, _json({"camera_angle_x": angle, "frames": frames}))
        written.append(path)
    return written


def _polar(linear):
    """(R, P) with linear = R @ P: R a rotation, P symmetric (positive, or with one negative eigenvalue for
    a mirroring transform). BOP's poses are rigid: an object's scale (and mirror) goes into its model."""
    U, _, Vt = np.linalg.svd(linear)
    flip = np.diag([1.0, 1.0, np.sign(np.linalg.det(U @ Vt))])
    R = U @ flip @ Vt
    return R, R.T @ linear


def _bop_model(mesh, P, units_mm):
    """(vertices in mm, faces, normals) of a mesh as BOP's model of it, its scale P applied."""
    vertices = mesh.positions @ P.T * units_mm
    normals = mesh.normals @ np.linalg.inv(P)  # the inverse transpose, as rows
    normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-300)
    faces = mesh.faces if np.linalg.det(P) > 0 else mesh.faces[:, ::-1]
    return vertices, faces, normals


def _ply(vertices, faces, normals):
    """A binary little-endian PLY of vertices (x, y, z, nx, ny, nz float32) and triangles, as BOP's models are."""
    header = ("ply\nformat binary_little_endian 1.0\ncomment written by raster dataset (formats.py)\n"
              f"element vertex {len(vertices)}\nproperty float x\nproperty float y\nproperty float z\n"
              "property float nx\nproperty float ny\nproperty float nz\n"
              f"element face {len(faces)}\nproperty list uchar int vertex_indices\nend_header\n").encode("ascii")
    rows = np.hstack([vertices, normals]).astype("<f4")
    triangles = np.zeros(len(faces), dtype=[("n", "u1"), ("v", "<i4", 3)])
    triangles["n"], triangles["v"] = 3, faces
    return header + rows.tobytes() + triangles.tobytes()


def _diameter(vertices):
    """The largest distance between two of the vertices (BOP's model diameter), over their convex hull's."""
    try:
        from scipy.spatial import ConvexHull

        vertices = vertices[ConvexHull(vertices).vertices]
    except Exception:  # a flat or degenerate model (Qhull refuses it): a sample of the vertices
        vertices = vertices[:: max(1, len(vertices) // 2000)]
    best = 0.0
    for start in range(0, len(vertices), 512):
        block = vertices[start:start + 512]
        best = max(best, float(np.sqrt(((block[:, None] - vertices[None]) ** 2).sum(-1).max())))
    return best


def _depth_scale(millimetres):
    """BOP's depth_scale for a depth image: the finest of 0.1, 1, 10, ... mm a unit that holds its deepest."""
    scale = 0.1
    while millimetres.max(initial=0.0) / scale > MAX_DEPTH_MM:
        scale *= 10.0
    return scale


def _flat(matrix):
    return [float(v) for v in np.asarray(matrix, dtype=np.float64).reshape(-1)]


def write_bop(out, rows, units_mm, spec, load):
    """OUT/bop: models (mm) of every distinct mesh and scale, and a train_pbr scene per input; `load` gives a
    SourceFile's Scene objects."""
    if spec is None or load is None:
        raise DatasetError("bop needs the dataset's spec to read its inputs' meshes (its models): pass "
                           "spec= to export, or write it from a run")
    sources = {source.name: (number, source) for number, source in enumerate(spec.inputs)}
    models, model_of, written = [], {}, []  # models: (vertices, faces, normals); key -> obj_id
    for name, group in _grouped(rows).items():
        number, source = sources[name]
        objects = load(source)
        placements = []  # per object: (obj_id, R, t) of world_from_object = [R P | t]
        for placed in objects:
            R, P = _polar(placed.transform[:3, :3])
            mesh = placed.mesh
            key = (hashlib.sha256(mesh.positions.tobytes() + mesh.faces.tobytes()).hexdigest(),
                   tuple(np.round(P, 9).reshape(-1)))
            if key not in model_of:
                models.append(_bop_model(mesh, P, units_mm))
                model_of[key] = len(models)
            placements.append((model_of[key], R, placed.transform[:3, 3]))
        scene = f"bop/train_pbr/{number:06d}"
        cameras, truths, infos = {}, {}, {}
        coco = {"images": [], "annotations": [], "categories": []}  # scene_gt_coco.json: the visible masks
        try:  # the last run's cameras: a depth image of another units_mm or depth_scale is stale
            with open(_inside(out, f"{scene}/scene_camera.json"), encoding="utf-8") as file:
                before = json.load(file)
        except (OSError, ValueError):
            before = {}
        for row in group:
            view = int(row["view"])
            R_cw, t_cw = camera_from_world_opencv(row)
            depth = _depth(out, row)
            millimetres = np.where(depth > 0, depth.astype(np.float64) * units_mm, 0.0)
            scale = _depth_scale(millimetres)
            cameras[str(view)] = {"cam_K": _flat(row["K"]), "depth_scale": scale, "cam_R_w2c": _flat(R_cw),
                                  "cam_t_w2c": _flat(t_cw * units_mm)}
            id_path = _inside(out, row["id"])
            ids = np.load(id_path)
            stats = {o["id"]: o for o in row["objects"] or []}
            truths[str(view)], infos[str(view)] = [], []
            for k, (obj_id, R, t) in enumerate(placements):
                truths[str(view)].append({"obj_id": obj_id, "cam_R_m2c": _flat(R_cw @ R),
                                          "cam_t_m2c": _flat((R_cw @ t + t_cw) * units_mm)})
                with Image.open(_inside(out, row["mask"].format(id=k))) as image:
                    amodal = np.asarray(image) > 127
                visible = ids == k
                whole, seen = int(amodal.sum()), int(visible.sum())
                if seen:
                    coco["annotations"].append({"id": len(coco["annotations"]), "image_id": view,
                                                "category_id": obj_id, "iscrowd": 0, "area": seen,
                                                "bbox": _box_float(visible), "segmentation": rle(visible)})
                infos[str(view)].append({
                    "bbox_obj": stats.get(k, {}).get("bbox_amodal") or [-1, -1, -1, -1],
                    "bbox_visib": stats.get(k, {}).get("bbox_visib") or [-1, -1, -1, -1],
                    "px_count_all": whole, "px_count_valid": int((amodal & (depth > 0)).sum()),
                    "px_count_visib": seen, "visib_fract": seen / whole if whole else 0.0})
                for folder, pixels in (("mask", amodal), ("mask_visib", visible)):
                    path = _inside(out, f"{scene}/{folder}/{view:06d}_{k:06d}.png")
                    if _stale(path, id_path):
                        write_bytes(path, encode_image(np.where(pixels, 255, 0).astype(np.uint8), ".png"))
                    written.append(path)
            rgb = _inside(out, f"{scene}/rgb/{view:06d}.png")
            if _stale(rgb, _inside(out, row["image"])):
                with open(_inside(out, row["image"]), "rb") as file:
                    write_bytes(rgb, file.read())
            depth_path = _inside(out, f"{scene}/depth/{view:06d}.png")
            if _stale(depth_path, _inside(out, row["depth"])) or before.get(str(view)) != cameras[str(view)]:
                write_bytes(depth_path, encode_image(np.rint(millimetres / scale).astype(np.uint16), ".png"))
            written += [rgb, depth_path]
            coco["images"].append({"id": view, "file_name": f"rgb/{view:06d}.png", "width": int(row["width"]),
                                   "height": int(row["height"])})
        coco["categories"] = [{"id": obj_id, "name": str(obj_id), "supercategory": "raster"}
                              for obj_id in sorted({obj_id for obj_id, _, _ in placements})]
        for file_name, document in (("scene_camera.json", cameras), ("scene_gt.json", truths),
                                    ("scene_gt_info.json", infos), ("scene_gt_coco.json", coco)):
            path = _inside(out, f"{scene}/{file_name}")
            write_bytes(path, _json(document))
            written.append(path)
    info, known, diameters = {}, _known_diameters(out), {}
    for obj_id, (vertices, faces, normals) in enumerate(models, start=1):
        path = _inside(out, f"bop/models/obj_{obj_id:06d}.ply")
        write_bytes(path, _ply(vertices, faces, normals))
        written.append(path)
        low, high = vertices.min(axis=0), vertices.max(axis=0)
        key = hashlib.sha256(np.ascontiguousarray(vertices, dtype=np.float64).tobytes()).hexdigest()
        diameters[key] = known[key] if isinstance(known.get(key), float) else _diameter(vertices)
        info[str(obj_id)] = {"diameter": diameters[key], "min_x": float(low[0]), "min_y": float(low[1]),
                             "min_z": float(low[2]), "size_x": float(high[0] - low[0]),
                             "size_y": float(high[1] - low[1]), "size_z": float(high[2] - low[2])}
    path = _inside(out, "bop/models/models_info.json")
    write_bytes(path, _json(info))
    write_bytes(_inside(out, DIAMETERS), _json(diameters))
    return written + [path, _inside(out, DIAMETERS)]


def _known_diameters(out):
    """The diameters an earlier run found ({} when there are none, or the file is not one of raster's)."""
    try:
        with open(_inside(out, DIAMETERS), encoding="utf-8") as file:
            known = json.load(file)
    except (OSError, ValueError):
        return {}
    return known if isinstance(known, dict) else {}


def rle(mask):
    """COCO's compressed run-length encoding of a 2-D bool mask, as pycocotools' encode writes it: runs in
    column-major order starting with a run of zeros, each as maskApi.c's rleToString packs it (5 bits a
    character, offset by 48, a run given as the difference from the one two before once past the second)."""
    height, width = mask.shape
    flat = np.asarray(mask, dtype=np.uint8).reshape(-1, order="F")
    change = np.flatnonzero(np.diff(flat)) + 1
    bounds = np.concatenate([[0], change, [flat.size]])
    counts = np.diff(bounds).tolist()
    if flat.size and flat[0] == 1:
        counts = [0] + counts  # the first run counts zeros
    text = []
    for i, count in enumerate(counts):
        value = count - counts[i - 2] if i > 2 else count
        more = True
        while more:
            chunk = value & 0x1F
            value >>= 5
            more = not (value == 0 and not chunk & 0x10) and not (value == -1 and chunk & 0x10)
            if more:
                chunk |= 0x20
            text.append(chr(chunk + 48))
    return {"size": [int(height), int(width)], "counts": "".join(text)}


def write_coco(out, rows, units_mm, spec, load):
    """OUT/coco/annotations.json: COCO instances, visible masks as RLE, amodal ones as amodal_segmentation."""
    images, annotations, categories, category_of = [], [], [], {}
    for image_id, row in enumerate(sorted(rows, key=lambda r: (r["name"], r["view"])), start=1):
        images.append({"id": image_id, "file_name": row["image"], "width": int(row["width"]),
                       "height": int(row["height"])})
        ids = np.load(_inside(out, row["id"]))
        for k, name in sorted(row["object_names"].items(), key=lambda item: int(item[0])):
            k = int(k)
            visible = ids == k
            if not visible.any():  # COCO has no annotation of an object it cannot see
                continue
            key = (row["input"], name)
            if key not in category_of:
                category_of[key] = len(categories) + 1
                categories.append({"id": category_of[key], "name": name, "supercategory": row["input"]})
            with Image.open(_inside(out, row["mask"].format(id=k))) as image:
                amodal = np.asarray(image) > 127
            box, amodal_box = _box_float(visible), _box_float(amodal)
            annotations.append({
                "id": len(annotations) + 1, "image_id": image_id, "category_id": category_of[key],
                "segmentation": rle(visible), "area": int(visible.sum()), "bbox": box, "iscrowd": 0,
                "amodal_segmentation": rle(amodal), "amodal_area": int(amodal.sum()), "amodal_bbox": amodal_box,
                "raster_object_id": k})
    document = {"info": {"description": "written by raster dataset (formats.py)"}, "images": images,
                "annotations": annotations, "categories": categories}
    path = _inside(out, "coco/annotations.json")
    write_bytes(path, _json(document))
    return [path]


def mask_box(mask):
    """[x, y, w, h] in pixels of a mask's pixels ([-1, -1, -1, -1] for none), as bop_toolkit's calc_gt_info."""
    rows, columns = np.flatnonzero(mask.any(axis=1)), np.flatnonzero(mask.any(axis=0))
    if not len(rows):
        return [-1, -1, -1, -1]
    return [int(columns[0]), int(rows[0]), int(columns[-1] - columns[0] + 1), int(rows[-1] - rows[0] + 1)]


def _box_float(mask):
    """COCO's bbox of a mask, as pycocotools' toBbox gives it: mask_box in floats, [0, 0, 0, 0] for none."""
    box = mask_box(mask)
    return [float(v) for v in box] if box[2] > 0 else [0.0, 0.0, 0.0, 0.0]


FORMAT_TABLE = (
    Format("nerfstudio", (), write_nerfstudio, "OUT/NAME/transforms.json: nerfstudio's OPENCV cameras"),
    Format("colmap", (AOVS["depth"],), write_colmap, "OUT/NAME/colmap/sparse/0: COLMAP's text model with points"),
    Format("nerf_synthetic", (AOVS["object_id"],), write_nerf_synthetic,
           "OUT/NAME/nerf_synthetic: the NeRF-synthetic (Blender) layout, RGBA images, train/val/test"),
    Format("bop", (AOVS["depth"], AOVS["object_id"], AOVS["mask"]), write_bop,
           "OUT/bop: BOP's models (mm) and a train_pbr scene per input, with masks and ground truth", "dataset"),
    Format("coco", (AOVS["object_id"], AOVS["mask"]), write_coco,
           "OUT/coco/annotations.json: COCO instances, visible and amodal masks as RLE", "dataset"),
)
FORMATS = {f.name: f for f in FORMAT_TABLE}


def read_rows(out):
    """OUT's index rows (from index.jsonl), as dicts."""
    with open(os.path.join(out, INDEX_LINES), encoding="utf-8") as file:
        return [json.loads(line) for line in file]


def write_formats(out, rows, formats, units_mm, spec=None, load=None):
    """Write each of `formats` (names of FORMATS) for every input of `rows` (a "dataset" one once, from
    `spec`'s inputs, each's objects given by `load`); returns the paths written."""
    written = []
    for format in formats:
        if FORMATS[format].scope == "dataset":
            written += FORMATS[format].write(out, rows, units_mm, spec, load)
            continue
        for name, group in _grouped(rows).items():
            written += FORMATS[format].write(out, name, group, units_mm, int(group[0]["seed"]))
    return written


def write_format(out, format, units_mm, spec=None, load=None):
    """run.export's work (its docstring says what it checks and raises): one format from OUT's index rows.
    `spec` (a Spec) and `load` (a SourceFile -> its Scene's objects, as a worker loads them) are BOP's."""
    out = os.fspath(out)
    if format not in FORMATS:
        raise DatasetError(f"export format must be one of {', '.join(repr(f) for f in FORMATS)}; got {format!r}")
    if isinstance(units_mm, bool) or not isinstance(units_mm, (int, float)) or not (0 < units_mm < math.inf):
        raise DatasetError(f"export units_mm must be a positive number (millimetres per world unit); got {units_mm!r}")
    try:
        rows = read_rows(out)
    except FileNotFoundError:
        raise DatasetError(f"{out} has no {INDEX_LINES}: not a folder raster dataset finished writing") from None
    for aov in FORMATS[format].needs:
        column = aov.files[0].column  # object_id's files are the "id" column's
        if any(not row.get(column) for row in rows):
            raise DatasetError(f"{format} needs the {aov.name} AOV, and {out} was rendered without it: add "
                               f"\"{aov.name}\" to [dataset] aov (or formats = [\"{format}\"], which adds it) "
                               f"and run it again")
    return write_formats(out, rows, [format], float(units_mm), spec, load)
