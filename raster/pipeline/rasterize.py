"""Tile rasterization: a band's tiles, each drawn from its bin into the band's depth and visibility buffers.

A band is a row of TILE x TILE tiles. Inputs (layout.py): the Bins and the
Setup's raster triangles (tri_xy in 1/SUBPIXEL px with positive signed area,
tri_z window depths, tri_bbox, tri_face).

Outputs, the band's own (L, TILE, W) buffers, a layer per sample position
(the pixel centre, then the multisample positions), row 0 at the band's top
(they stay in cache for the shading of the same band, tiles.py), written only
in tiles something was binned to; `empty` (tiles across,) says which were not:
  zbuf (float32) window depth in [0, 1] of the nearest fragment, 1.0 where none
  vis  (int32)   the face seen at each sample, -1 where none

Coverage: a sample (256 i + ox, 256 j + oy) is inside when each edge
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

from ._jit import njit
from .limits import SUBPIXEL, TILE

# The standard multisample positions (Direct3D's, which Vulkan's are), in 1/16 px from the pixel's top-left
# corner, x right and y down as the screen is: for 4, (0.375, 0.125), (0.875, 0.375), (0.125, 0.625),
# (0.625, 0.875) px. They are whole multiples of 1/16, so exact in the 1/SUBPIXEL fixed point.
SAMPLE_POSITIONS = {
    1: ((8, 8),),
    2: ((12, 12), (4, 4)),
    4: ((6, 2), (14, 6), (2, 10), (10, 14)),
    8: ((9, 5), (7, 11), (13, 9), (5, 3), (3, 13), (1, 7), (11, 15), (15, 1)),
    16: ((9, 9), (7, 5), (5, 10), (12, 7), (3, 6), (10, 13), (13, 11), (11, 3), (6, 14), (8, 1), (4, 2),
         (2, 12), (0, 8), (15, 4), (14, 15), (1, 0)),
}


def sample_offsets(samples):
    """(L, 2) int64 sample positions in 1/SUBPIXEL px, the layers of the tile raster: the pixel centre,
    then for samples > 1 the multisample positions."""
    scale = SUBPIXEL // 16
    positions = SAMPLE_POSITIONS[1] + (SAMPLE_POSITIONS[samples] if samples > 1 else ())
    return np.array(positions, dtype=np.int64) * scale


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
def _raster_band(band, bins, setup, buffers, offsets):
    """Clear and draw every tile of `band` that has triangles binned to it, each in bin order.

    buffers: the band's BandBuffers, with a layer of zbuf and vis per sample
    position of `offsets` (L, 2) int64, in 1/SUBPIXEL px from the pixel's
    top-left corner: layer 0 the pixel centre, then the multisample positions.
    """
    # the arrays are taken out of their tuple once: in a loop, a helper given arrays costs
    # reference-count updates per call (see clip._project_vertices)
    tri_xy, tri_z, tri_face = setup.tri_xy, setup.tri_z, setup.tri_face
    zbuf, vis, empty = buffers.zbuf, buffers.vis, buffers.empty
    layers, _, width = zbuf.shape
    tiles_x = empty.shape[0]
    y_lo = band * TILE
    for tx in range(tiles_x):
        t = band * tiles_x + tx
        empty[tx] = bins.start[t] == bins.start[t + 1]
        if empty[tx]:
            continue
        x_lo = tx * TILE
        x_hi = min(x_lo + TILE, width) - 1
        y_hi = y_lo + TILE - 1
        zbuf[:, :, x_lo:x_hi + 1] = 1.0
        vis[:, :, x_lo:x_hi + 1] = -1
        for e in range(bins.start[t], bins.start[t + 1]):
            s = bins.tris[e]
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
            for layer in range(layers):
                ox = offsets[layer, 0]
                oy = offsets[layer, 1]
                # the pixels whose sample at (ox, oy) lies within the triangle's extent, in the tile
                x0 = max(x_lo, -((ox - min(X0, X1, X2)) // SUBPIXEL))
                y0 = max(y_lo, -((oy - min(Y0, Y1, Y2)) // SUBPIXEL))
                x1 = min(x_hi, (max(X0, X1, X2) - ox) // SUBPIXEL)
                y1 = min(y_hi, (max(Y0, Y1, Y2) - oy) // SUBPIXEL)
                for y in range(y0, y1 + 1):
                    py = np.int64(y) * SUBPIXEL + oy
                    # edge functions at the sample of pixel x = 0 of this row, plus the bias
                    e0 = a0 * (ox - X1) + b0 * (py - Y1) + c0
                    e1 = a1 * (ox - X2) + b1 * (py - Y2) + c1
                    e2 = a2 * (ox - X0) + b2 * (py - Y0) + c2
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
                        if df < zbuf[layer, row, x]:
                            zbuf[layer, row, x] = df
                            vis[layer, row, x] = face
