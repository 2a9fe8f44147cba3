"""Tile rasterization: a band's tiles, each drawn from its bin into the band's depth and visibility buffers.

A band is a row of TILE x TILE tiles. Inputs (layout.py): the Bins and the
Setup's raster triangles (tri_xy in 1/SUBPIXEL px with positive signed area,
tri_z window depths, tri_bbox, tri_face).

Outputs, the band's own (TILE, W) buffers, row 0 at the band's top (which stay
in cache for the shading of the same band, tiles.py), written only in tiles
something was binned to; `empty` (tiles across,) says which were not:
  zbuf (float32) window depth in [0, 1] of the nearest fragment, 1.0 where none
  vis  (int32)   the face seen at each pixel, -1 where none

Coverage: the pixel centre (256 i + 128, 256 j + 128) is inside when each edge
function E = (bx - ax)(py - ay) - (by - ay)(px - ax), evaluated exactly in int64,
is > 0, or = 0 on a top or left edge (top-left fill rule: of two triangles
sharing an edge, exactly one covers a centre on it). In the y-down screen an
edge a -> b of a positive-area triangle is left when by < ay and top when
by == ay and bx > ax. Each row's covered span is solved from the three edge
functions directly, so pixels outside the triangle are never visited.

Depth: window depth interpolated linearly in screen space from the snapped
vertices, clamped to [0, 1]; the test is GL_LESS, so on equal depth the
first-drawn triangle stays.
"""

import numpy as np
from numba import njit

from .limits import SUBPIXEL, TILE, TILE_SHIFT


@njit(cache=True, inline="always")
def _edge(ax, ay, bx, by):
    """(A, B, bias) of edge a -> b: E(p) = A (px - ax) + B (py - ay); covered when E + bias >= 0."""
    dx = bx - ax
    dy = by - ay
    top_left = dy < 0 or (dy == 0 and dx > 0)
    return -dy, dx, 0 if top_left else -1


@njit(cache=True, inline="always")
def _span_limit(value, step, lo, hi):
    """Narrow [lo, hi] to the x with value + step * x >= 0."""
    if step > 0:
        first = -(value // step)  # ceil(-value / step)
        if first > lo:
            lo = first
    elif step < 0:
        last = value // (-step)
        if last < hi:
            hi = last
    elif value < 0:
        hi = lo - 1
    return lo, hi


@njit(cache=True)
def _raster_band(band, bins, setup, zbuf, vis, empty):
    """Clear and draw every tile of `band` that has triangles binned to it, each in bin order."""
    # the arrays are taken out of their tuple once: in a loop, a helper given arrays costs
    # reference-count updates per call (see clip._project_vertices)
    tri_xy, tri_z, tri_bbox, tri_face = setup.tri_xy, setup.tri_z, setup.tri_bbox, setup.tri_face
    width = zbuf.shape[1]
    tiles_x = empty.shape[0]
    y_lo = band * TILE
    half = SUBPIXEL // 2
    for tx in range(tiles_x):
        t = band * tiles_x + tx
        empty[tx] = bins.start[t] == bins.start[t + 1]
        if empty[tx]:
            continue
        x_lo = tx * TILE
        x_hi = min(x_lo + TILE, width) - 1
        y_hi = y_lo + TILE - 1
        zbuf[:, x_lo:x_hi + 1] = 1.0
        vis[:, x_lo:x_hi + 1] = -1
        for e in range(bins.start[t], bins.start[t + 1]):
            s = bins.tris[e]
            # the triangle within the tile: its pixel rectangle [x0, x1] x [y0, y1]
            x0 = max(x_lo, tri_bbox[s, 0])
            y0 = max(y_lo, tri_bbox[s, 1])
            x1 = min(x_hi, tri_bbox[s, 2])
            y1 = min(y_hi, tri_bbox[s, 3])
            if x0 > x1 or y0 > y1:
                continue
            X0 = np.int64(tri_xy[s, 0])
            Y0 = np.int64(tri_xy[s, 1])
            X1 = np.int64(tri_xy[s, 2])
            Y1 = np.int64(tri_xy[s, 3])
            X2 = np.int64(tri_xy[s, 4])
            Y2 = np.int64(tri_xy[s, 5])
            a0, b0, c0 = _edge(X1, Y1, X2, Y2)  # opposite vertex 0
            a1, b1, c1 = _edge(X2, Y2, X0, Y0)  # opposite vertex 1
            a2, b2, c2 = _edge(X0, Y0, X1, Y1)  # opposite vertex 2
            area = float((X1 - X0) * (Y2 - Y0) - (Y1 - Y0) * (X2 - X0))
            z0 = tri_z[s, 0]
            dz1 = tri_z[s, 1] - z0
            dz2 = tri_z[s, 2] - z0
            # depth per pixel step in x, from the barycentric weights of vertices 1 and 2
            zx = (dz1 * a1 + dz2 * a2) * SUBPIXEL / area
            face = tri_face[s]
            for y in range(y0, y1 + 1):
                py = np.int64(y) * SUBPIXEL + half
                # edge functions at the centre of pixel x = 0 of this row, plus the bias
                e0 = a0 * (half - X1) + b0 * (py - Y1) + c0
                e1 = a1 * (half - X2) + b1 * (py - Y2) + c1
                e2 = a2 * (half - X0) + b2 * (py - Y0) + c2
                lo, hi = _span_limit(e0, a0 * SUBPIXEL, x0, x1)
                lo, hi = _span_limit(e1, a1 * SUBPIXEL, lo, hi)
                lo, hi = _span_limit(e2, a2 * SUBPIXEL, lo, hi)
                if lo > hi:
                    continue
                # depth at pixel lo from the exact edge functions, then stepped along the span
                w1 = float(e1 - c1 + a1 * SUBPIXEL * lo)
                w2 = float(e2 - c2 + a2 * SUBPIXEL * lo)
                z = z0 + (dz1 * w1 + dz2 * w2) / area
                row = y - y_lo
                for x in range(lo, hi + 1):
                    d = z + zx * (x - lo)
                    d = min(max(d, 0.0), 1.0)
                    df = np.float32(d)
                    if df < zbuf[row, x]:
                        zbuf[row, x] = df
                        vis[row, x] = face
