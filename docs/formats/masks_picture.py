"""docs/formats/masks_boxes_flow.png: view 0 of a dataset of three objects, one behind another, with, left
to right, its colour image with each object's visible box (solid) and amodal box (dotted) from the index,
the objects' amodal masks (each in its own colour, added where they overlap) and the flow to view 1 (hue
its direction, brightness its length; black: background).

    python docs/formats/masks_picture.py docs/formats/masks_boxes_flow.png
"""

import sys

import imageio.v3 as iio
import numpy as np

import raster.dataset
from raster.aovs import id_colours

from parts import render_parts

picture = sys.argv[1]
out = render_parts('aov = ["mask", "id", "flow"]\n')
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
