"""Shading: the shading-kernel table, and every visible pixel shaded once.

The kernel table: a material's `shading` names a row of KERNEL_TABLE; its
index is the kernel id packed per object (layout.Materials.kernel). Each row
says where the kernel's colour comes from:
  "vertex"  lit per vertex by the vertex stage (vertex.py), the colour interpolated: its branch in _direct_colour
  "pixel"   lit per pixel (lighting.py): its branch in _surface gives the point and normal to light
  "none"    not lit: its branch in _direct_colour gives the colour
A new kernel is a row in KERNEL_TABLE, its id named below the table, and its
branch.

Inputs (layout.py): the Bins, the tile rasterizer's zbuf and vis, the
Geometry, this frame's Materials and Lights, the Vertices from the vertex
stage and the Setup's per-face data (face_back, face_bary). Output:
layout.Outputs.
"""

import math
from typing import NamedTuple

import numpy as np
from numba import njit, prange

from .lighting import light_batch, new_batch, normalize
from .limits import TILE, TILE_SHIFT

# Rows shaded per parallel work item (a divisor of TILE); each item owns its scratch batch
ROW_BLOCK = 8


class Kernel(NamedTuple):
    name: str  # Material.shading
    lit: str   # "vertex", "pixel" or "none" (see the module docstring)


KERNEL_TABLE = (
    Kernel("flat", "pixel"),       # once per triangle in effect: its centroid and geometric normal
    Kernel("gouraud", "vertex"),   # lit at the vertices, the colour interpolated
    Kernel("phong", "pixel"),      # lit per pixel with the interpolated position and normal
    Kernel("unlit", "none"),       # the diffuse colour k_d
    Kernel("normals", "none"),     # the eye-space normal as 0.5 n + 0.5
    Kernel("depth", "none"),       # the window depth as grey
)
KERNELS = {kernel.name: i for i, kernel in enumerate(KERNEL_TABLE)}
FLAT, GOURAUD, PHONG, UNLIT, NORMALS, DEPTH = (KERNELS[name] for name in
                                               ("flat", "gouraud", "phong", "unlit", "normals", "depth"))
VERTEX_LIT = tuple(i for i, kernel in enumerate(KERNEL_TABLE) if kernel.lit == "vertex")
PIXEL_LIT = tuple(i for i, kernel in enumerate(KERNEL_TABLE) if kernel.lit == "pixel")


@njit(cache=True, inline="always", error_model="numpy")
def _interpolate(values, corners, weights):
    """The (V, 3) `values` of a face's corners (i0, i1, i2) weighted by barycentrics (l0, l1, l2)."""
    i0, i1, i2 = corners
    l0, l1, l2 = weights
    return (l0 * values[i0, 0] + l1 * values[i1, 0] + l2 * values[i2, 0],
            l0 * values[i0, 1] + l1 * values[i1, 1] + l2 * values[i2, 1],
            l0 * values[i0, 2] + l1 * values[i1, 2] + l2 * values[i2, 2])


@njit(cache=True, inline="always", error_model="numpy")
def _facing_normal(values, corners, weights, sign):
    """The interpolated, renormalised vertex normal, flipped for a back face."""
    nx, ny, nz = _interpolate(values, corners, weights)
    nx, ny, nz = normalize(nx, ny, nz)
    return sign * nx, sign * ny, sign * nz


@njit(cache=True, inline="always", error_model="numpy")
def _geometric_normal(eye_position, corners, sign):
    """The triangle's eye-space normal: toward the viewer on its front side, flipped for a back face."""
    i0, i1, i2 = corners
    p = eye_position
    ax = p[i1, 0] - p[i0, 0]
    ay = p[i1, 1] - p[i0, 1]
    az = p[i1, 2] - p[i0, 2]
    bx = p[i2, 0] - p[i0, 0]
    by = p[i2, 1] - p[i0, 1]
    bz = p[i2, 2] - p[i0, 2]
    nx, ny, nz = normalize(ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx)
    return sign * nx, sign * ny, sign * nz


@njit(cache=True, inline="always", error_model="numpy")
def _surface(kernel, vertices, corners, weights, sign):
    """The point and normal a per-pixel-lit kernel lights at this pixel."""
    if kernel == FLAT:
        third = 1.0 / 3.0
        px, py, pz = _interpolate(vertices.eye_position, corners, (third, third, third))
        nx, ny, nz = _geometric_normal(vertices.eye_position, corners, sign)
    else:  # PHONG
        px, py, pz = _interpolate(vertices.eye_position, corners, weights)
        nx, ny, nz = _facing_normal(vertices.eye_normal, corners, weights, sign)
    return px, py, pz, nx, ny, nz


@njit(cache=True, inline="always", error_model="numpy")
def _direct_colour(kernel, materials, o, vertices, corners, weights, back, window_depth):
    """The linear (r, g, b) of a pixel whose kernel is not lit per pixel."""
    if kernel == GOURAUD:
        i0, i1, i2 = corners
        l0, l1, l2 = weights
        lit = vertices.lit
        return (l0 * lit[i0, back, 0] + l1 * lit[i1, back, 0] + l2 * lit[i2, back, 0],
                l0 * lit[i0, back, 1] + l1 * lit[i1, back, 1] + l2 * lit[i2, back, 1],
                l0 * lit[i0, back, 2] + l1 * lit[i1, back, 2] + l2 * lit[i2, back, 2])
    if kernel == UNLIT:
        return materials.diffuse[o, 0], materials.diffuse[o, 1], materials.diffuse[o, 2]
    if kernel == NORMALS:
        nx, ny, nz = _facing_normal(vertices.eye_normal, corners, weights, -1.0 if back else 1.0)
        return 0.5 * nx + 0.5, 0.5 * ny + 0.5, 0.5 * nz + 0.5
    # DEPTH: no other id is ever packed (Scene.pack_frame takes ids from KERNELS)
    return window_depth, window_depth, window_depth


@njit(cache=True, inline="always", error_model="numpy")
def _unorm8(value):
    """round(255 * clamp(value, 0, 1)) as an integer."""
    if value <= 0.0:
        return 0
    if value >= 1.0:
        return 255
    return int(value * 255.0 + 0.5)


@njit(cache=True, error_model="numpy")
def _flush(n, batch, columns, y, o, materials, lights, color):
    """Light the batch's n pixels of object o, at `columns` of row y, and write their colours."""
    if n == 0:
        return
    light_batch(n, batch, o, materials, lights)
    for j in range(n):
        x = columns[j]
        color[y, x, 0] = _unorm8(batch.r[j])
        color[y, x, 1] = _unorm8(batch.g[j])
        color[y, x, 2] = _unorm8(batch.b[j])


@njit(cache=True, error_model="numpy")
def _shade_rows(block, bins, background, zbuf, vis, geometry, materials, vertices, setup, outputs, lights):
    """Shade rows block * ROW_BLOCK onwards: one parallel work item of _shade_pass."""
    height, width = vis.shape
    tiles_x = (width + TILE - 1) >> TILE_SHIFT
    color, depth, object_id, normals = outputs
    want_normals = normals.size > 0
    faces = geometry.faces
    eye_position = vertices.eye_position
    plane = setup.face_bary
    bg0 = _unorm8(background[0])
    bg1 = _unorm8(background[1])
    bg2 = _unorm8(background[2])
    batch = new_batch(width)
    columns = np.empty(width, dtype=np.int64)
    for y in range(block * ROW_BLOCK, min(height, (block + 1) * ROW_BLOCK)):
        cy = y + 0.5
        n = 0
        batch_object = -1
        tile_row = (y >> TILE_SHIFT) * tiles_x
        for x in range(width):
            t = tile_row + (x >> TILE_SHIFT)
            f = -1 if bins.start[t] == bins.start[t + 1] else vis[y, x]
            if f < 0:
                color[y, x, 0] = bg0
                color[y, x, 1] = bg1
                color[y, x, 2] = bg2
                depth[y, x] = 0.0
                object_id[y, x] = -1
                if want_normals:
                    normals[y, x, 0] = 0.0
                    normals[y, x, 1] = 0.0
                    normals[y, x, 2] = 0.0
                continue
            cx = x + 0.5
            r0 = plane[f, 0, 0] * cx + plane[f, 0, 1] * cy + plane[f, 0, 2]
            r1 = plane[f, 1, 0] * cx + plane[f, 1, 1] * cy + plane[f, 1, 2]
            r2 = plane[f, 2, 0] * cx + plane[f, 2, 1] * cy + plane[f, 2, 2]
            inverse = 1.0 / (r0 + r1 + r2)
            if abs(inverse) < math.inf:
                l0 = r0 * inverse
                l1 = r1 * inverse
                l2 = r2 * inverse
            else:
                # a face degenerate in 3-D (collinear corners) that snapping still gave a
                # pixel has no barycentrics: it is shaded at its centroid
                l0 = l1 = l2 = 1.0 / 3.0
            corners = (faces[f, 0], faces[f, 1], faces[f, 2])
            weights = (l0, l1, l2)
            i0, i1, i2 = corners
            o = geometry.face_object[f]
            kernel = materials.kernel[o]
            back = np.int64(setup.face_back[f])
            sign = -1.0 if back else 1.0
            depth[y, x] = -(l0 * eye_position[i0, 2] + l1 * eye_position[i1, 2] + l2 * eye_position[i2, 2])
            object_id[y, x] = o
            if want_normals:
                if kernel == FLAT:
                    nx, ny, nz = _geometric_normal(eye_position, corners, sign)
                else:
                    nx, ny, nz = _facing_normal(vertices.eye_normal, corners, weights, sign)
                normals[y, x, 0] = nx
                normals[y, x, 1] = ny
                normals[y, x, 2] = nz
            pixel_lit = False
            for k in PIXEL_LIT:
                pixel_lit = pixel_lit or kernel == k
            if not pixel_lit:
                r, g, b = _direct_colour(kernel, materials, o, vertices, corners, weights, back, zbuf[y, x])
                color[y, x, 0] = _unorm8(r)
                color[y, x, 1] = _unorm8(g)
                color[y, x, 2] = _unorm8(b)
                continue
            if o != batch_object:
                _flush(n, batch, columns, y, batch_object, materials, lights, color)
                n = 0
                batch_object = o
            px, py, pz, nx, ny, nz = _surface(kernel, vertices, corners, weights, sign)
            batch.px[n] = px
            batch.py[n] = py
            batch.pz[n] = pz
            batch.nx[n] = nx
            batch.ny[n] = ny
            batch.nz[n] = nz
            columns[n] = x
            n += 1
        _flush(n, batch, columns, y, batch_object, materials, lights, color)


@njit(cache=True, parallel=True)
def _shade_pass(bins, background, zbuf, vis, geometry, materials, vertices, setup, outputs, lights):
    """Shade every pixel once from the visibility buffer into `outputs` (normals too unless it is empty).

    Work goes by blocks of ROW_BLOCK rows. A row's span in a tile no triangle was binned to is background throughout:
    the rasterizer did not even clear it. Elsewhere each pixel is resolved in
    turn; consecutive pixels of one object whose kernel is lit per pixel are
    gathered into a batch and lit together.
    """
    for block in prange((vis.shape[0] + ROW_BLOCK - 1) // ROW_BLOCK):
        _shade_rows(block, bins, background, zbuf, vis, geometry, materials, vertices, setup, outputs, lights)
