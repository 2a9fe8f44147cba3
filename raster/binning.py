"""Binning: sort the set-up triangles into TILE x TILE pixel tiles, in draw order.

Inputs (clip.py layouts): tri_bbox (T, 4), tri_face (T,), face_count and
face_clipped (F,), fan_start (F,), and the fan base slot F. Triangles are
visited in face order, a clipped face's fan in place of the face, so every bin
lists its triangles in the order the objects and faces were added.

Outputs: bin_start (tiles + 1,) int64 and bin_tris (entries,) int32, tile t
holding bin_tris[bin_start[t]:bin_start[t + 1]]; tiles are numbered row-major,
tiles_x = ceil(width / TILE) per row.

Faces are split into CHUNKS contiguous chunks binned in parallel, each with
its own counts; chunk c's entries land after chunk c - 1's in every bin, so the
result does not depend on the number of threads.
"""

import numpy as np
from numba import njit, prange

TILE_SHIFT = 6
TILE = 1 << TILE_SHIFT  # 64 x 64 pixels, as llvmpipe
CHUNKS = 64


@njit(cache=True, inline="always")
def _face_triangles(f, face_count, face_clipped, fan_start, base):
    """The first raster-triangle slot of face f and how many follow."""
    if face_clipped[f]:
        return base + fan_start[f], face_count[f]
    return f, face_count[f]


@njit(cache=True, parallel=True)
def _bin_count(tri_bbox, tri_face, face_count, face_clipped, fan_start, base, tiles_x, tiles, counts):
    faces = face_count.shape[0]
    per_chunk = (faces + CHUNKS - 1) // CHUNKS
    for c in prange(CHUNKS):
        row = counts[c]
        for t in range(tiles):
            row[t] = 0
        for f in range(c * per_chunk, min(faces, (c + 1) * per_chunk)):
            first, n = _face_triangles(f, face_count, face_clipped, fan_start, base)
            for s in range(first, first + n):
                if tri_face[s] < 0:
                    continue
                for ty in range(tri_bbox[s, 1] >> TILE_SHIFT, (tri_bbox[s, 3] >> TILE_SHIFT) + 1):
                    for tx in range(tri_bbox[s, 0] >> TILE_SHIFT, (tri_bbox[s, 2] >> TILE_SHIFT) + 1):
                        row[ty * tiles_x + tx] += 1


@njit(cache=True)
def _bin_offsets(counts, bin_start):
    """Turn per-chunk counts into each chunk's write position; returns the number of entries."""
    total = 0
    for t in range(counts.shape[1]):
        bin_start[t] = total
        for c in range(CHUNKS):
            n = counts[c, t]
            counts[c, t] = total
            total += n
    bin_start[counts.shape[1]] = total
    return total


@njit(cache=True, parallel=True)
def _bin_fill(tri_bbox, tri_face, face_count, face_clipped, fan_start, base, tiles_x, counts, bin_tris):
    faces = face_count.shape[0]
    per_chunk = (faces + CHUNKS - 1) // CHUNKS
    for c in prange(CHUNKS):
        cursor = counts[c]
        for f in range(c * per_chunk, min(faces, (c + 1) * per_chunk)):
            first, n = _face_triangles(f, face_count, face_clipped, fan_start, base)
            for s in range(first, first + n):
                if tri_face[s] < 0:
                    continue
                for ty in range(tri_bbox[s, 1] >> TILE_SHIFT, (tri_bbox[s, 3] >> TILE_SHIFT) + 1):
                    for tx in range(tri_bbox[s, 0] >> TILE_SHIFT, (tri_bbox[s, 2] >> TILE_SHIFT) + 1):
                        t = ty * tiles_x + tx
                        bin_tris[cursor[t]] = s
                        cursor[t] += 1


def bin_triangles(tri_bbox, tri_face, face_count, face_clipped, fan_start, base, width, height, counts, bin_start,
                  bin_tris):
    """Bin every drawn triangle; returns (bin_start, bin_tris), bin_tris grown when too small."""
    tiles_x = (width + TILE - 1) >> TILE_SHIFT
    tiles = tiles_x * ((height + TILE - 1) >> TILE_SHIFT)
    _bin_count(tri_bbox, tri_face, face_count, face_clipped, fan_start, base, tiles_x, tiles, counts)
    total = _bin_offsets(counts, bin_start)
    if len(bin_tris) < total:
        from .framebuffer import check_memory  # framebuffer.py imports this module's tile constants

        check_memory(4 * total, f"binning {total:,} (triangle, tile) pairs")
        bin_tris = np.empty(max(total, 2 * len(bin_tris)), dtype=np.int32)
    _bin_fill(tri_bbox, tri_face, face_count, face_clipped, fan_start, base, tiles_x, counts, bin_tris)
    return bin_start, bin_tris
