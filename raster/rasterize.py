"""Tile rasterization: binned triangles into the depth and visibility buffers.

Inputs (layout.py): the Bins and the Setup's raster triangles (tri_xy in
1/SUBPIXEL px with positive signed area, tri_z window depths, tri_bbox, tri_face).

Outputs, written in place, (H, W) row-major, row 0 at the top:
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
first-drawn triangle stays. Each tile is cleared and drawn by one thread; a
tile no triangle was binned to is left as it is (the shading pass knows it is
empty from the bins).
"""

import numpy as np
from numba import njit, prange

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
def _raster_triangle(s, setup, x_lo, y_lo, x_hi, y_hi, zbuf, vis):
    """Draw raster triangle s inside the pixel rectangle [x_lo, x_hi] x [y_lo, y_hi]."""
    tri_xy, tri_z, tri_bbox = setup.tri_xy, setup.tri_z, setup.tri_bbox
    x0 = max(x_lo, tri_bbox[s, 0])
    y0 = max(y_lo, tri_bbox[s, 1])
    x1 = min(x_hi, tri_bbox[s, 2])
    y1 = min(y_hi, tri_bbox[s, 3])
    if x0 > x1 or y0 > y1:
        return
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
    face = setup.tri_face[s]
    half = SUBPIXEL // 2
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
        for x in range(lo, hi + 1):
            d = z + zx * (x - lo)
            d = min(max(d, 0.0), 1.0)
            df = np.float32(d)
            if df < zbuf[y, x]:
                zbuf[y, x] = df
                vis[y, x] = face


@njit(cache=True)
def _raster_tile(t, bins, setup, zbuf, vis):
    """Clear tile t and draw its binned triangles in order (one work item of _raster_tiles)."""
    if bins.start[t] == bins.start[t + 1]:
        # nothing to draw; the shading pass fills empty tiles with background unread
        return
    height, width = zbuf.shape
    tiles_x = (width + TILE - 1) >> TILE_SHIFT
    x_lo = (t % tiles_x) * TILE
    y_lo = (t // tiles_x) * TILE
    x_hi = min(x_lo + TILE, width) - 1
    y_hi = min(y_lo + TILE, height) - 1
    for y in range(y_lo, y_hi + 1):
        for x in range(x_lo, x_hi + 1):
            zbuf[y, x] = 1.0
            vis[y, x] = -1
    for e in range(bins.start[t], bins.start[t + 1]):
        _raster_triangle(bins.tris[e], setup, x_lo, y_lo, x_hi, y_hi, zbuf, vis)


@njit(cache=True, parallel=True)
def _raster_tiles(bins, setup, zbuf, vis):
    for t in prange(bins.start.shape[0] - 1):
        _raster_tile(t, bins, setup, zbuf, vis)
