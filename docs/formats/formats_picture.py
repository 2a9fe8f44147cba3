"""The format pages' pictures: one view of a dataset of three parts, one behind another, as each format's
own files hold it, each read back the way its tools read it.

  bop_view.png             rgb/, depth/ (shown nearest white) and mask_visib/ of train_pbr scene 0, image
                           3; on the colour image, about 300 of each model's vertices (models/*.ply,
                           millimetres) projected with scene_camera.json's cam_K and scene_gt.json's
                           cam_R_m2c, cam_t_m2c, hidden ones too
  coco_view.png            the image with each annotation decoded by pycocotools: its segmentation (the
                           visible mask) filled, its amodal_segmentation outlined, its bbox
  nerfstudio_view.png      transforms.json's file_path, depth_file_path (16-bit millimetres, shown nearest
                           white) and mask_path of frame 3
  nerf_synthetic_view.png  train/0003.png, RGBA, over a grey checkerboard

    python docs/formats/formats_picture.py docs/formats
"""

import json
import pathlib
import sys

import imageio.v3 as iio
import numpy as np
import trimesh
from pycocotools import mask as coco_mask

from raster.aovs import id_colours

from parts import render_parts

pictures = pathlib.Path(sys.argv[1])
out = render_parts('formats = ["bop", "coco", "nerfstudio", "nerf_synthetic"]\nunits_mm = 100.0\n')
VIEW = 3
colours = id_colours(3)
gap = np.full((240, 6, 3), 255, np.uint8)


def rgb(path):
    return iio.imread(path)[..., :3].copy()


def nearest_white(depth):
    """A depth image as grey: its nearest pixel white, its farthest 0.2, background black."""
    seen = depth > 0
    grey = np.zeros(depth.shape)
    near, far = depth[seen].min(), depth[seen].max()
    grey[seen] = 1.0 - 0.8 * (depth[seen] - near) / (far - near)
    return np.repeat(np.round(255 * grey).astype(np.uint8)[..., None], 3, axis=2)


def save(name, *panels):
    iio.imwrite(pictures / name, np.concatenate([p for panel in panels for p in (panel, gap)][:-1], axis=1))


# BOP: the models' vertices land on their objects
scene = out / "bop" / "train_pbr" / "000000"
camera = json.loads((scene / "scene_camera.json").read_text())[str(VIEW)]
truth = json.loads((scene / "scene_gt.json").read_text())[str(VIEW)]
colour = rgb(scene / "rgb" / f"{VIEW:06d}.png")
visible = np.zeros_like(colour, dtype=np.float64)
K = np.array(camera["cam_K"]).reshape(3, 3)
for k, instance in enumerate(truth):
    model = trimesh.load(out / "bop" / "models" / f"obj_{instance['obj_id']:06d}.ply")
    R, t = np.array(instance["cam_R_m2c"]).reshape(3, 3), np.array(instance["cam_t_m2c"])
    image = (model.vertices[::max(1, len(model.vertices) // 300)] @ R.T + t) @ K.T
    x, y = np.round(image[:, :2] / image[:, 2:]).astype(int).T
    for dx in (-1, 0, 1):  # a 3 x 3 dot a vertex
        for dy in (-1, 0, 1):
            inside = (x + dx >= 0) & (x + dx < 320) & (y + dy >= 0) & (y + dy < 240)
            colour[y[inside] + dy, x[inside] + dx] = colours[k]
    visible[iio.imread(scene / "mask_visib" / f"{VIEW:06d}_{k:06d}.png") > 0] = colours[k]
depth = iio.imread(scene / "depth" / f"{VIEW:06d}.png").astype(np.float64) * camera["depth_scale"]
save("bop_view.png", colour, nearest_white(depth), visible.astype(np.uint8))

# COCO: pycocotools decodes each annotation's masks
document = json.loads((out / "coco" / "annotations.json").read_text())
image = next(i for i in document["images"] if i["file_name"].endswith(f"{VIEW:04d}.png"))
colour = rgb(out / image["file_name"]).astype(np.float64)
for annotation in (a for a in document["annotations"] if a["image_id"] == image["id"]):
    tint = colours[annotation["raster_object_id"]]
    seen = coco_mask.decode(annotation["segmentation"]).astype(bool)
    colour[seen] = 0.45 * colour[seen] + 0.55 * tint
    whole = coco_mask.decode(annotation["amodal_segmentation"]).astype(bool)
    edge = whole & ~(np.roll(whole, 1, 0) & np.roll(whole, -1, 0) & np.roll(whole, 1, 1) & np.roll(whole, -1, 1))
    colour[edge] = tint
    x, y, w, h = np.round(annotation["bbox"]).astype(int)
    colour[y, x:x + w] = colour[y + h - 1, x:x + w] = colour[y:y + h, x] = colour[y:y + h, x + w - 1] = tint
save("coco_view.png", colour.astype(np.uint8))

# nerfstudio: the frame's image, depth and mask, by transforms.json's paths
base = out / "parts"
frame = json.loads((base / "transforms.json").read_text())["frames"][VIEW]
mask = iio.imread(base / frame["mask_path"])
save("nerfstudio_view.png", rgb(base / frame["file_path"]), nearest_white(iio.imread(base / frame["depth_file_path"])
                                                                          .astype(np.float64)),
     np.repeat(mask[..., None], 3, axis=2))

# NeRF-synthetic: the RGBA image over a checkerboard
rgba = iio.imread(base / "nerf_synthetic" / "train" / f"{VIEW:04d}.png").astype(np.float64)
rows, columns = np.mgrid[0:240, 0:320]
board = np.where(((rows // 16 + columns // 16) % 2)[..., None] == 0, 150.0, 200.0)
alpha = rgba[..., 3:] / 255.0
save("nerf_synthetic_view.png", np.round(alpha * rgba[..., :3] + (1 - alpha) * board).astype(np.uint8))
