"""docs/formats/colmap_points.png: view 0 of a dataset (left), and the COLMAP points3D of all its views projected
into view 0 by pycolmap (right), each drawn in its own colour where view 0 sees its surface.

    python docs/formats/colmap_picture.py OUT docs/formats/colmap_points.png   (OUT: docs/formats/die.toml's)
"""

import sys

import imageio.v3 as iio
import numpy as np
import pycolmap

out = sys.argv[1]
model = pycolmap.Reconstruction(f"{out}/die/colmap/sparse/0")
image = model.find_image_with_name("0000.png")
photo = iio.imread(f"{out}/die/0000.png")[..., :3]
canvas = np.full_like(photo, 255)
xyz = np.array([p.xyz for p in model.points3D.values()])
colours = np.array([p.color for p in model.points3D.values()])
depth = np.load(f"{out}/die/0000.depth.npy")
cam = image.cam_from_world()
for k in range(len(xyz)):
    x, y = image.project_point(xyz[k])
    c, r = int(x), int(y)
    z = (cam * xyz[k])[2]  # the point's depth in view 0: drawn where view 0 sees that surface
    if 0 <= r < canvas.shape[0] and 0 <= c < canvas.shape[1] and abs(depth[r, c] - z) < 0.02 * z:
        canvas[max(r - 1, 0):r + 1, max(c - 1, 0):c + 1] = colours[k]
print(len(xyz), "points")
iio.imwrite(sys.argv[2], np.concatenate([photo, np.full((photo.shape[0], 8, 3), 255, np.uint8), canvas], 1))
