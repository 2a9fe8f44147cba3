"""docs/formats/masks_boxes_flow.png: view 0 of a dataset of three objects, one behind another, with, left
to right, its colour image with each object's visible box (solid) and amodal box (dotted) from the index,
the objects' amodal masks (each in its own colour, added where they overlap) and the flow to view 1 (hue
its direction, brightness its length; black: background).

    python docs/formats/masks_picture.py docs/formats/masks_boxes_flow.png
"""

import pathlib
import sys
import tempfile

import imageio.v3 as iio
import numpy as np
import trimesh

import raster.dataset
from raster.aovs import id_colours

picture = sys.argv[1]
folder = pathlib.Path(tempfile.mkdtemp())
parts = trimesh.Scene()
parts.add_geometry(trimesh.creation.box(extents=(1.2, 1.2, 1.2)), node_name="box", geom_name="box")
parts.add_geometry(trimesh.creation.torus(0.8, 0.25), node_name="ring", geom_name="ring",
                   transform=trimesh.transformations.translation_matrix((0.9, 0.3, -1.0)))
parts.add_geometry(trimesh.creation.icosphere(3, radius=0.6), node_name="ball", geom_name="ball",
                   transform=trimesh.transformations.translation_matrix((-0.9, -0.2, -0.9)))
parts.export(folder / "parts.glb")
(folder / "spec.toml").write_text('[dataset]\ninputs = "parts.glb"\nwidth = 320\nheight = 240\n'
                                  'aov = ["mask", "id", "flow"]\n[views]\ncount = 16\nelevation = [20.0]\n')
out = folder / "out"
raster.dataset.render(folder / "spec.toml", out, client="single-process")
row = raster.dataset.load_index(out).iloc[0]
colour = iio.imread(f"{out}/{row.image}")[..., :3].copy()
colours = id_colours(len(row.objects))


def frame_box(image, box, rgb, dotted):
    x, y, w, h = box
    if w <= 0:
        return
    for k in range(w):
        if not dotted or k % 4 < 2:
            image[y, x + k] = image[y + h - 1, x + k] = rgb
    for k in range(h):
        if not dotted or k % 4 < 2:
            image[y + k, x] = image[y + k, x + w - 1] = rgb


masks = np.zeros(colour.shape, dtype=np.float64)
for o in row.objects:
    frame_box(colour, o["bbox_visib"], colours[o["id"]], dotted=False)
    frame_box(colour, o["bbox_amodal"], colours[o["id"]], dotted=True)
    mask = iio.imread(f"{out}/{row['mask'].format(id=o['id'])}") == 255
    masks[mask] += 0.6 * colours[o["id"]]
masks = np.clip(masks, 0, 255).astype(np.uint8)
flow = np.load(f"{out}/{row.flow}")
seen = ~np.isnan(flow[..., 0])
angle = (np.arctan2(flow[..., 1], flow[..., 0]) / (2 * np.pi)) % 1.0
length = np.hypot(flow[..., 0], flow[..., 1])
value = np.where(seen, np.clip(length / np.nanmax(length), 0.2, 1.0), 0.0)
sector = angle[..., None] * 6.0
wheel = np.clip(np.abs((sector + np.array([0.0, 4.0, 2.0])) % 6.0 - 3.0) - 1.0, 0.0, 1.0)
shown = np.nan_to_num(255 * value[..., None] * wheel).astype(np.uint8)
gap = np.full((colour.shape[0], 6, 3), 255, np.uint8)
iio.imwrite(picture, np.concatenate([colour, gap, masks, gap, shown], axis=1))
