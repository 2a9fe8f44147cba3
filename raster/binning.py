"""Binning: sort the set-up triangles into TILE x TILE pixel tiles, in draw order.

Input: the Setup (layout.py: tri_bbox, tri_face and the per-face fan
bookkeeping). Triangles are visited in face order, a clipped face's fan in
place of the face, so every bin lists its triangles in the order the objects
and faces were added.

Output: layout.Bins; tiles are numbered row-major, ceil(width / TILE) per row.

Faces are split into BIN_CHUNKS contiguous chunks binned in parallel, each with
its own counts; chunk c's entries land after chunk c - 1's in every bin, so the
result does not depend on the number of threads.
"""

import numpy as np
from numba import njit, prange

from .framebuffer import check_memory
from .layout import Bins
from .limits import BIN_CHUNKS, TILE, TILE_SHIFT


@njit(cache=True, inline="always")
def _face_triangles(f, setup):
    """The first raster-triangle slot of face f and how many follow."""
    if setup.face_clipped[f]:
        return setup.face_count.shape[0] + setup.fan_start[f], setup.face_count[f]
    return f, setup.face_count[f]


@njit(cache=True)
def _count_chunk(c, setup, tiles_x, tiles, counts):
    """Count chunk c's (triangle, tile) pairs per tile into counts[c]."""
    faces = setup.face_count.shape[0]
    tri_bbox = setup.tri_bbox
    per_chunk = (faces + BIN_CHUNKS - 1) // BIN_CHUNKS
    row = counts[c]
    for t in range(tiles):
        row[t] = 0
    for f in range(c * per_chunk, min(faces, (c + 1) * per_chunk)):
        first, n = _face_triangles(f, setup)
        for s in range(first, first + n):
            if setup.tri_face[s] < 0:
                continue
            for ty in range(tri_bbox[s, 1] >> TILE_SHIFT, (tri_bbox[s, 3] >> TILE_SHIFT) + 1):
                for tx in range(tri_bbox[s, 0] >> TILE_SHIFT, (tri_bbox[s, 2] >> TILE_SHIFT) + 1):
                    row[ty * tiles_x + tx] += 1


@njit(cache=True, parallel=True)
def _bin_count(setup, tiles_x, tiles, counts):
    for c in prange(BIN_CHUNKS):
        _count_chunk(c, setup, tiles_x, tiles, counts)


@njit(cache=True)
def _bin_offsets(counts, bin_start):
    """Turn per-chunk counts into each chunk's write position; returns the number of entries."""
    total = 0
    for t in range(counts.shape[1]):
        bin_start[t] = total
        for c in range(BIN_CHUNKS):
            n = counts[c, t]
            counts[c, t] = total
            total += n
    bin_start[counts.shape[1]] = total
    return total


@njit(cache=True)
def _fill_chunk(c, setup, tiles_x, counts, bin_tris):
    """Write chunk c's triangles into their bins at the write positions counts[c]."""
    faces = setup.face_count.shape[0]
    tri_bbox = setup.tri_bbox
    per_chunk = (faces + BIN_CHUNKS - 1) // BIN_CHUNKS
    cursor = counts[c]
    for f in range(c * per_chunk, min(faces, (c + 1) * per_chunk)):
        first, n = _face_triangles(f, setup)
        for s in range(first, first + n):
            if setup.tri_face[s] < 0:
                continue
            for ty in range(tri_bbox[s, 1] >> TILE_SHIFT, (tri_bbox[s, 3] >> TILE_SHIFT) + 1):
                for tx in range(tri_bbox[s, 0] >> TILE_SHIFT, (tri_bbox[s, 2] >> TILE_SHIFT) + 1):
                    t = ty * tiles_x + tx
                    bin_tris[cursor[t]] = s
                    cursor[t] += 1


@njit(cache=True, parallel=True)
def _bin_fill(setup, tiles_x, counts, bin_tris):
    for c in prange(BIN_CHUNKS):
        _fill_chunk(c, setup, tiles_x, counts, bin_tris)


def bin_triangles(setup, width, height, counts, bins):
    """Bin every drawn triangle of `setup`; returns the Bins, their tris grown when too small.

    counts (BIN_CHUNKS, tiles) int64 is scratch; `bins` the previous frame's, reused.
    """
    tiles_x = (width + TILE - 1) >> TILE_SHIFT
    tiles = tiles_x * ((height + TILE - 1) >> TILE_SHIFT)
    _bin_count(setup, tiles_x, tiles, counts)
    total = _bin_offsets(counts, bins.start)
    tris = bins.tris
    if len(tris) < total:
        check_memory(4 * total, f"binning {total:,} (triangle, tile) pairs")
        tris = np.empty(max(total, 2 * len(tris)), dtype=np.int32)
    _bin_fill(setup, tiles_x, counts, tris)
    return Bins(bins.start, tris)
