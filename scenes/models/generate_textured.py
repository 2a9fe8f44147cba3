"""Writes the gallery's textured models: python scenes/models/generate_textured.py (numpy and imageio; the
output is committed).

die.obj + die.mtl + die.png: a cube whose six sides carry the pips 1 to 6 (opposite sides add up to 7)
  from one 384 x 256 texture atlas (a 3 x 2 grid of 128-pixel cells); each side has its own four
  vertices and texture coordinates, counter-clockwise seen from outside, so that loading it
  exercises map_Kd, uv and (with normals = "auto") a box's sharp edges.
ground.obj + ground.mtl + checker.png: a 40 x 205 ground quad (x in [-40, 0], z in [-200, 5]) whose
  uv is its position over 2, so that the 16 x 16 checker texture (two 8-texel squares each way)
  repeats once per 2 units, up to u, v of about 100: the aliasing and moire of a texture minified
  toward the horizon. Placed twice, side by side, it tiles seamlessly (20 whole repeats across).
"""

import os

import imageio.v3 as iio
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
CELL = 128
# pip centres of each face value, in cell units (0..1), x right, y down as the image is stored
PIPS = {1: [(0.5, 0.5)], 2: [(0.28, 0.28), (0.72, 0.72)], 3: [(0.25, 0.25), (0.5, 0.5), (0.75, 0.75)],
        4: [(0.28, 0.28), (0.72, 0.28), (0.28, 0.72), (0.72, 0.72)],
        5: [(0.25, 0.25), (0.75, 0.25), (0.5, 0.5), (0.25, 0.75), (0.75, 0.75)],
        6: [(0.28, 0.22), (0.72, 0.22), (0.28, 0.5), (0.72, 0.5), (0.28, 0.78), (0.72, 0.78)]}
# side value -> (outward axis, right axis, up axis) seen from outside; right x up = outward
SIDES = {1: ((0, 0, 1), (1, 0, 0), (0, 1, 0)), 6: ((0, 0, -1), (-1, 0, 0), (0, 1, 0)),
         2: ((1, 0, 0), (0, 0, -1), (0, 1, 0)), 5: ((-1, 0, 0), (0, 0, 1), (0, 1, 0)),
         3: ((0, 1, 0), (1, 0, 0), (0, 0, -1)), 4: ((0, -1, 0), (1, 0, 0), (0, 0, 1))}


def atlas_cell(value):
    """(column, row) of a value's cell in the atlas, row 0 at the image's top."""
    return (value - 1) % 3, (value - 1) // 3


def die_atlas():
    """The (256, 384, 3) uint8 atlas: ivory cells with a grey rim, dark pips (the one red), anti-aliased."""
    image = np.zeros((2 * CELL, 3 * CELL, 3))
    y, x = np.mgrid[0:CELL, 0:CELL]
    centre = (np.stack([x, y], axis=-1) + 0.5) / CELL
    rim = np.minimum(np.minimum(centre[..., 0], 1 - centre[..., 0]), np.minimum(centre[..., 1], 1 - centre[..., 1]))
    for value, pips in PIPS.items():
        cell = np.ones((CELL, CELL, 3)) * (0.96, 0.93, 0.84)
        cell *= np.clip(rim * 40.0, 0.75, 1.0)[..., None]
        for px, py in pips:
            distance = np.linalg.norm(centre - (px, py), axis=-1)
            radius = 0.13 if value == 1 else 0.09
            cover = np.clip((radius - distance) * CELL + 0.5, 0.0, 1.0)[..., None]
            ink = (0.75, 0.05, 0.05) if value == 1 else (0.08, 0.08, 0.1)
            cell = cell * (1 - cover) + np.array(ink) * cover
        column, row = atlas_cell(value)
        image[row * CELL:(row + 1) * CELL, column * CELL:(column + 1) * CELL] = cell
    return np.round(image * 255).astype(np.uint8)


def die_mesh():
    """(positions (24, 3), uv (24, 2), faces (12, 3)) of the die, side length 2."""
    positions, uv, faces = [], [], []
    for value, (outward, right, up) in SIDES.items():
        outward, right, up = (np.array(a, dtype=float) for a in (outward, right, up))
        column, row = atlas_cell(value)
        # the cell's uv rectangle: OBJ's v = 0 is the image's bottom row
        u0, v0 = column / 3, 1 - (row + 1) / 2
        start = len(positions)
        for du, dv in ((0, 0), (1, 0), (1, 1), (0, 1)):
            positions.append(outward + (2 * du - 1) * right + (2 * dv - 1) * up)
            uv.append((u0 + du / 3, v0 + dv / 2))
        faces += [(start, start + 1, start + 2), (start, start + 2, start + 3)]
    return np.array(positions), np.array(uv), np.array(faces)


def checker():
    """16 x 16 texels: 8 x 8 squares, light and dark."""
    squares = (np.add.outer(np.arange(16) // 8, np.arange(16) // 8) % 2).astype(bool)
    return np.where(squares[..., None], (40, 45, 55), (235, 232, 220)).astype(np.uint8)


def write_obj(name, positions, uv, faces, material, texture):
    with open(os.path.join(HERE, f"{name}.mtl"), "w") as mtl:
        mtl.write(f"newmtl {name}\n")
        for key in ("Ka", "Kd", "Ks"):
            mtl.write(f"{key} {' '.join(f'{c:g}' for c in material[key])}\n")
        mtl.write(f"Ns {material['Ns']:g}\nmap_Kd {texture}\n")
    with open(os.path.join(HERE, f"{name}.obj"), "w") as obj:
        obj.write(f"# written by scenes/models/generate_textured.py\nmtllib {name}.mtl\nusemtl {name}\n")
        obj.writelines(f"v {x:g} {y:g} {z:g}\n" for x, y, z in positions)
        obj.writelines(f"vt {u:.6g} {v:.6g}\n" for u, v in uv)
        obj.writelines(f"f {a + 1}/{a + 1} {b + 1}/{b + 1} {c + 1}/{c + 1}\n" for a, b, c in faces)


if __name__ == "__main__":
    iio.imwrite(os.path.join(HERE, "die.png"), die_atlas())
    write_obj("die", *die_mesh(), {"Ka": (0.25, 0.25, 0.25), "Kd": (1, 1, 1), "Ks": (0.35, 0.35, 0.35), "Ns": 60},
              "die.png")
    iio.imwrite(os.path.join(HERE, "checker.png"), checker())
    ground = np.array([(-40.0, 0.0, 5.0), (0.0, 0.0, 5.0), (0.0, 0.0, -200.0), (-40.0, 0.0, -200.0)])
    write_obj("ground", ground, ground[:, [0, 2]] * (0.5, -0.5), np.array([(0, 1, 2), (0, 2, 3)]),
              {"Ka": (0.3, 0.3, 0.3), "Kd": (1, 1, 1), "Ks": (0, 0, 0), "Ns": 1}, "checker.png")
