"""Shading: the shading-kernel table, and every visible pixel of a band shaded once.

The kernel table: a material's `shading` names a row of KERNEL_TABLE; its
index is the kernel id packed per object (layout.Materials.kernel). Each row
says where the kernel's colour comes from:
  "vertex"  lit per vertex by the vertex stage (vertex.py), the colour interpolated: its branch in _direct_colour
  "pixel"   lit per pixel (lighting.py): its branch in _surface gives the point and normal to light
  "none"    not lit: its branch in _direct_colour gives the colour
A new kernel is a row in KERNEL_TABLE, its id named below the table, and its
branch.

Inputs (layout.py): a tile's zbuf and vis from the tile rasterizer
(rasterize.py), the Geometry, this frame's Materials and Lights, the Vertices
from the vertex stage and the Setup's per-face data (face_back, face_bary).
Output: the tile's pixels of layout.Outputs.
"""

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from .lighting import light_batch, new_batch, normalize
from .limits import TILE, TILE_SHIFT

# Pixels lit together at most: a batch's arrays (9 x 8 bytes a pixel) stay in the L1/L2 cache
BATCH = 512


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


# Per-pixel helpers take and return floats only: in the pixel loop, a helper given arrays costs
# reference-count updates per call. The loop reads the face's corners and hands them over.

@njit(cache=True, inline="always", error_model="numpy")
def _blend(weights, a, b, c):
    """Corner values a, b, c (3-tuples) weighted by barycentrics (l0, l1, l2)."""
    l0, l1, l2 = weights
    return (l0 * a[0] + l1 * b[0] + l2 * c[0],
            l0 * a[1] + l1 * b[1] + l2 * c[1],
            l0 * a[2] + l1 * b[2] + l2 * c[2])


@njit(cache=True, inline="always", error_model="numpy")
def _smooth_normal(weights, a, b, c, sign):
    """The interpolated, renormalised vertex normal, flipped for a back face."""
    nx, ny, nz = _blend(weights, a, b, c)
    nx, ny, nz = normalize(nx, ny, nz)
    return sign * nx, sign * ny, sign * nz


@njit(cache=True, inline="always", error_model="numpy")
def _face_normal(p0, p1, p2, sign):
    """The triangle's eye-space normal: toward the viewer on its front side, flipped for a back face."""
    ax = p1[0] - p0[0]
    ay = p1[1] - p0[1]
    az = p1[2] - p0[2]
    bx = p2[0] - p0[0]
    by = p2[1] - p0[1]
    bz = p2[2] - p0[2]
    nx, ny, nz = normalize(ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx)
    return sign * nx, sign * ny, sign * nz


@njit(cache=True, inline="always", error_model="numpy")
def _weights(r0, r1, r2):
    """Barycentrics from the three planes' values at a pixel (their sum is proportional to 1/w)."""
    inverse = 1.0 / (r0 + r1 + r2)
    if abs(inverse) < math.inf:
        return r0 * inverse, r1 * inverse, r2 * inverse
    # a face degenerate in 3-D (collinear corners) that snapping still gave a pixel has
    # no barycentrics: it is shaded at its centroid
    third = 1.0 / 3.0
    return third, third, third


@njit(cache=True, inline="always")
def _row(values, i):
    return values[i, 0], values[i, 1], values[i, 2]


@njit(cache=True, inline="always", error_model="numpy")
def _unorm8(value):
    """round(255 * clamp(value, 0, 1)) as an integer."""
    if value <= 0.0:
        return 0
    if value >= 1.0:
        return 255
    return int(value * 255.0 + 0.5)


class BandBuffers(NamedTuple):
    """One thread's scratch for a band (a row of tiles): its depth and visibility buffers, which of its
    tiles are empty (rasterize._raster_band fills all three), and a batch's pixel columns."""
    zbuf: np.ndarray    # (TILE, W) float32
    vis: np.ndarray     # (TILE, W) int32
    empty: np.ndarray   # (tiles across,) bool: nothing was binned to the tile; zbuf and vis are stale there
    column: np.ndarray  # (BATCH,) int64


@njit(cache=True, inline="always", error_model="numpy")
def _flush(n, batch, column, y, o, materials, lights, color):
    """Light the batch's n pixels of object o, at `column` of row y, and write their colours."""
    if n == 0:
        return
    light_batch(n, batch, o, materials, lights)
    for j in range(n):
        x = column[j]
        color[y, x, 0] = _unorm8(batch.r[j])
        color[y, x, 1] = _unorm8(batch.g[j])
        color[y, x, 2] = _unorm8(batch.b[j])


@njit(cache=True, error_model="numpy")
def _shade_band(band, buffers, batch, background, geometry, materials, lights, vertices, setup, outputs):
    """Shade band `band` from its rasterized buffers into `outputs`, row by row: each pixel once.

    Rows are written left to right across the image, as memory is laid out
    (tile by tile, the same writes took three times as long here). Pixels of
    one object whose kernel is lit per pixel are gathered into `batch` (up to
    BATCH at a time, within a row) and lit together.
    """
    color, depth, object_id, normals = outputs
    height, width = depth.shape
    want_normals = normals.size > 0
    y0 = band * TILE
    # the arrays are taken out of their tuples once (see the per-pixel helpers)
    faces, face_object = geometry.faces, geometry.face_object
    eye_position, eye_normal, lit = vertices.eye_position, vertices.eye_normal, vertices.lit
    plane, face_back = setup.face_bary, setup.face_back
    kernels, diffuse = materials.kernel, materials.diffuse
    zbuf, vis, empty, column = buffers.zbuf, buffers.vis, buffers.empty, buffers.column
    px, py, pz, bnx, bny, bnz = batch.px, batch.py, batch.pz, batch.nx, batch.ny, batch.nz
    bg0 = _unorm8(background[0])
    bg1 = _unorm8(background[1])
    bg2 = _unorm8(background[2])
    third = 1.0 / 3.0
    for ty in range(min(TILE, height - y0)):
        y = y0 + ty
        cy = y + 0.5
        # not plain 0 and -1: a literal reaching light_batch would compile it a second time for that constant
        n = np.int64(0)
        batch_object = np.int64(-1)
        # The row goes by runs of pixels showing one face (or background): what is the face's is
        # read and branched on once a run, and the loop over the run's pixels vectorises.
        start = 0
        while start < width:
            f = -1 if empty[start >> TILE_SHIFT] else vis[ty, start]
            end = start + 1
            while end < width and (-1 if empty[end >> TILE_SHIFT] else vis[ty, end]) == f:
                end += 1
            if f < 0:
                for x in range(start, end):
                    color[y, x, 0] = bg0
                    color[y, x, 1] = bg1
                    color[y, x, 2] = bg2
                    depth[y, x] = 0.0
                    object_id[y, x] = -1
                if want_normals:
                    for x in range(start, end):
                        normals[y, x, 0] = 0.0
                        normals[y, x, 1] = 0.0
                        normals[y, x, 2] = 0.0
                start = end
                continue
            a0, a1, a2 = plane[f, 0, 0], plane[f, 0, 1], plane[f, 0, 2]
            b0, b1, b2 = plane[f, 1, 0], plane[f, 1, 1], plane[f, 1, 2]
            c0, c1, c2 = plane[f, 2, 0], plane[f, 2, 1], plane[f, 2, 2]
            i0 = faces[f, 0]
            i1 = faces[f, 1]
            i2 = faces[f, 2]
            p0 = _row(eye_position, i0)
            p1 = _row(eye_position, i1)
            p2 = _row(eye_position, i2)
            n0 = _row(eye_normal, i0)
            n1 = _row(eye_normal, i1)
            n2 = _row(eye_normal, i2)
            o = face_object[f]
            kernel = kernels[o]
            back = np.int64(face_back[f])
            sign = -1.0 if back else 1.0
            flat = kernel == FLAT
            face_normal = _face_normal(p0, p1, p2, sign)
            centroid = _blend((third, third, third), p0, p1, p2)
            pixel_lit = False
            for k in PIXEL_LIT:
                pixel_lit = pixel_lit or kernel == k
            smooth = kernel != FLAT and (kernel == NORMALS or want_normals)
            if pixel_lit and o != batch_object:
                _flush(n, batch, column, y, batch_object, materials, lights, color)
                n = 0
                batch_object = o
            if pixel_lit:
                # the common case, kept free of branches so that it vectorises: phong and flat
                x = start
                while x < end:
                    if n == BATCH:
                        _flush(n, batch, column, y, batch_object, materials, lights, color)
                        n = 0
                    stop = min(end, x + BATCH - n)
                    for j in range(stop - x):
                        cx = x + j + 0.5
                        weights = _weights(a0 * cx + a1 * cy + a2, b0 * cx + b1 * cy + b2, c0 * cx + c1 * cy + c2)
                        depth[y, x + j] = -(weights[0] * p0[2] + weights[1] * p1[2] + weights[2] * p2[2])
                        object_id[y, x + j] = o
                        # flat: once per triangle in effect, at its centroid; phong: at the pixel
                        normal = face_normal if flat else _smooth_normal(weights, n0, n1, n2, sign)
                        point = centroid if flat else _blend(weights, p0, p1, p2)
                        px[n + j], py[n + j], pz[n + j] = point
                        bnx[n + j], bny[n + j], bnz[n + j] = normal
                        column[n + j] = x + j
                    if want_normals:
                        for j in range(stop - x):
                            normals[y, x + j, 0] = bnx[n + j]
                            normals[y, x + j, 1] = bny[n + j]
                            normals[y, x + j, 2] = bnz[n + j]
                    n += stop - x
                    x = stop
                start = end
                continue
            for x in range(start, end):
                cx = x + 0.5
                weights = _weights(a0 * cx + a1 * cy + a2, b0 * cx + b1 * cy + b2, c0 * cx + c1 * cy + c2)
                depth[y, x] = -(weights[0] * p0[2] + weights[1] * p1[2] + weights[2] * p2[2])
                object_id[y, x] = o
                normal = _smooth_normal(weights, n0, n1, n2, sign) if smooth else face_normal
                if want_normals:
                    normals[y, x, 0] = normal[0]
                    normals[y, x, 1] = normal[1]
                    normals[y, x, 2] = normal[2]
                if kernel == GOURAUD:
                    r, g, b = _blend(weights, (lit[i0, back, 0], lit[i0, back, 1], lit[i0, back, 2]),
                                     (lit[i1, back, 0], lit[i1, back, 1], lit[i1, back, 2]),
                                     (lit[i2, back, 0], lit[i2, back, 1], lit[i2, back, 2]))
                elif kernel == UNLIT:
                    r, g, b = diffuse[o, 0], diffuse[o, 1], diffuse[o, 2]
                elif kernel == NORMALS:
                    r, g, b = 0.5 * normal[0] + 0.5, 0.5 * normal[1] + 0.5, 0.5 * normal[2] + 0.5
                else:  # DEPTH: no other id is ever packed (Scene.pack_frame takes ids from KERNELS)
                    r = g = b = zbuf[ty, x]
                color[y, x, 0] = _unorm8(r)
                color[y, x, 1] = _unorm8(g)
                color[y, x, 2] = _unorm8(b)
            start = end
        _flush(n, batch, column, y, batch_object, materials, lights, color)
