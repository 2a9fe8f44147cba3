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

from ._jit import njit
from .memory import check_memory
from .layout import Bins
from .limits import BIN_CHUNKS, TILE, TILE_SHIFT
from .parallel import next_item, run


@njit(cache=True)
def _walk_chunk(c, setup, tiles_x, cursor, bin_tris, fill, lo, hi):
    """Visit chunk c's (triangle, tile) pairs in order, of the faces in [lo, hi): count them into cursor
    (per tile), or, when `fill`, write each triangle at its tile's cursor in bin_tris and advance it."""
    # the arrays are taken out of their tuple once (see clip._project_vertices)
    face_count, face_clipped, fan_start = setup.face_count, setup.face_clipped, setup.fan_start
    tri_bbox, tri_face = setup.tri_bbox, setup.tri_face
    faces = face_count.shape[0]
    per_chunk = (faces + BIN_CHUNKS - 1) // BIN_CHUNKS
    for f in range(max(lo, c * per_chunk), min(faces, hi, (c + 1) * per_chunk)):
        first = faces + fan_start[f] if face_clipped[f] else f
        for s in range(first, first + face_count[f]):
            if tri_face[s] < 0:
                continue
            for ty in range(tri_bbox[s, 1] >> TILE_SHIFT, (tri_bbox[s, 3] >> TILE_SHIFT) + 1):
                for tx in range(tri_bbox[s, 0] >> TILE_SHIFT, (tri_bbox[s, 2] >> TILE_SHIFT) + 1):
                    t = ty * tiles_x + tx
                    if fill:
                        bin_tris[cursor[t]] = s
                    cursor[t] += 1


@njit(cache=True, nogil=True)
def _bin_chunks(counter, setup, tiles_x, counts, bin_tris, fill, lo, hi):
    """Every chunk walked (_walk_chunk), taken in turn from `counter` by each thread; counts[c] is chunk c's."""
    while True:
        c = next_item(counter)
        if c >= BIN_CHUNKS:
            break
        if not fill:
            counts[c, :] = 0
        _walk_chunk(c, setup, tiles_x, counts[c], bin_tris, fill, lo, hi)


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


def bin_triangles(setup, width, height, counts, bins, faces=None):
    """Bin every drawn triangle of `setup` (of the faces in range(*faces) only, when given: one object's,
    for its amodal mask); returns the Bins, their tris grown when too small.

    counts (BIN_CHUNKS, tiles) int64 is scratch; `bins` the previous frame's, reused.
    """
    tiles_x = (width + TILE - 1) >> TILE_SHIFT
    lo, hi = (0, len(setup.face_count)) if faces is None else faces
    tris = bins.tris
    run(_bin_chunks, BIN_CHUNKS, setup, tiles_x, counts, tris, False, lo, hi)
    total = _bin_offsets(counts, bins.start)
    if len(tris) < total:
        check_memory(4 * total, f"binning {total:,} (triangle, tile) pairs")
        tris = np.empty(max(total, 2 * len(tris)), dtype=np.int32)
    run(_bin_chunks, BIN_CHUNKS, setup, tiles_x, counts, tris, True, lo, hi)
    return Bins(bins.start, tris)
