"""Tiles: each band of TILE x TILE tiles rasterized and shaded in one pass, while its buffers are in cache.

Inputs (layout.py): the Bins, a shading.Shaded (the Geometry, this frame's
Materials, Lights and Textures, the background), the Vertices, the Setup and
a BandScratch. Output: every pixel of layout.Outputs. A band (a row of tiles) is
a work item: its tiles are drawn by the tile rasterizer (rasterize.py) into
the thread's own band buffers, whose visible pixels the shading (shading.py)
then shades once each, row by row. A band belongs to one thread, so the image
does not depend on the number of threads.
"""

from typing import NamedTuple

import numpy as np

from ._jit import njit
from .kernels import IS_MODULATED, IS_PBR
from .lighting import new_batch
from .limits import TILE
from .parallel import next_item, run
from .rasterize import _raster_band
from .layout import BandBuffers
from .shading import BATCH, _shade_band, new_surface


class BandScratch(NamedTuple):
    """The band buffers of every thread (shading.BandBuffers, with a first axis of T threads), the sample
    positions of the layers, and the slot counter a thread takes its buffers by when it starts."""
    zbuf: np.ndarray
    vis: np.ndarray
    empty: np.ndarray
    column: np.ndarray
    weight: np.ndarray
    rgb: np.ndarray
    covered: np.ndarray
    share: np.ndarray
    segment: np.ndarray
    segment_weight: np.ndarray
    offsets: np.ndarray  # (L, 2) int64 rasterize.sample_offsets
    slot: np.ndarray     # (1,) int64, zeroed before each frame


def band_scratch(threads, width, offsets):
    """A BandScratch for `threads` threads rendering `width` pixels wide, a layer per row of `offsets`."""
    tiles_x = -(-width // TILE)
    layers = len(offsets)
    segments = width * (layers + 1)
    return BandScratch(np.empty((threads, layers, TILE, width), dtype=np.float32),
                       np.empty((threads, layers, TILE, width), dtype=np.int32),
                       np.empty((threads, tiles_x), dtype=np.bool_), np.empty((threads, BATCH), dtype=np.int64),
                       np.empty((threads, BATCH)), np.empty((threads, width, 3)),
                       np.empty((threads, width), dtype=np.int64), np.empty((threads, width)),
                       np.empty((threads, segments, 3), dtype=np.int64), np.empty((threads, segments)),
                       np.ascontiguousarray(offsets, dtype=np.int64), np.zeros(1, dtype=np.int64))


@njit(cache=True, nogil=True)
def _tile_stage(counter, bins, frame, vertices, setup, outputs, scratch, shadows, modulation, samples):
    """Every band, taken in turn from `counter` by each thread (parallel.run); frame is a shading.Shaded,
    shadows, modulation, samples its Features."""
    slot = next_item(scratch.slot)
    buffers = BandBuffers(scratch.zbuf[slot], scratch.vis[slot], scratch.empty[slot], scratch.column[slot],
                          scratch.weight[slot], scratch.rgb[slot], scratch.covered[slot], scratch.share[slot],
                          scratch.segment[slot], scratch.segment_weight[slot])
    shadow_lights = frame.shadows.first.shape[0]
    batch = new_batch(BATCH, shadow_lights)
    surface = new_surface(BATCH, shadow_lights)
    bands = (bins.start.shape[0] - 1) // scratch.empty.shape[1]
    while True:
        band = next_item(counter)
        if band >= bands:
            break
        _raster_band(band, bins, setup, buffers, scratch.offsets)
        _shade_band(band, buffers, batch, surface, frame, vertices, setup, outputs, shadows, modulation, samples)


@njit(cache=True, nogil=True)
def _depth_stage(counter, bins, setup, out, scratch, projection):
    """Every band rasterized, its centre layer's depth into out as the distance along the view axis (inf
    where nothing is drawn): a shadow map (shadows.py). projection = (perspective, near, far)."""
    perspective, near, far = projection
    slot = next_item(scratch.slot)
    zbuf, empty = scratch.zbuf[slot], scratch.empty[slot]
    buffers = BandBuffers(zbuf, scratch.vis[slot], empty, scratch.column[slot], scratch.weight[slot],
                          scratch.rgb[slot], scratch.covered[slot], scratch.share[slot], scratch.segment[slot],
                          scratch.segment_weight[slot])
    height, width = out.shape
    bands = (bins.start.shape[0] - 1) // empty.shape[0]
    while True:
        band = next_item(counter)
        if band >= bands:
            break
        _raster_band(band, bins, setup, buffers, scratch.offsets)
        tiles_x = empty.shape[0]
        for row in range(min(TILE, height - band * TILE)):
            y = band * TILE + row
            for tx in range(tiles_x):
                x0, x1 = tx * TILE, min(tx * TILE + TILE, width)
                if empty[tx]:
                    out[y, x0:x1] = np.inf
                    continue
                for x in range(x0, x1):
                    # window depth to distance, branch-free so that the loop vectorises; 1.0 is nothing
                    ndc = 2.0 * zbuf[0, row, x] - 1.0
                    distance = (2.0 * far * near / ((far + near) - ndc * (far - near)) if perspective
                                else 0.5 * (ndc + 1.0) * (far - near) + near)
                    out[y, x] = np.inf if ndc >= 1.0 else distance


class Features(NamedTuple):
    """What a frame's shading uses beyond the plain case, each True when it does, else None: a None one
    is typed NoneType, so Numba prunes the code it guards (`if shadows is not None`) and a frame without
    it does not compile that code. A first render compiles only what its frame needs."""
    shadows: object     # a shadow-casting light
    modulation: object  # an object of a modulated kernel (a texture or vertex colours) or of a PBRMaterial
    samples: object     # more than one sample a pixel


def features(frame, layers):
    """The Features of shading.Shaded `frame` drawn with `layers` band buffer layers."""
    kernels = np.unique(frame.materials.kernel)
    return Features(True if frame.shadows.first.shape[0] > 0 else None,
                    True if any(IS_MODULATED[k] or IS_PBR[k] for k in kernels) else None,
                    True if layers > 1 else None)


def draw(bins, frame, vertices, setup, outputs, scratch):
    """Every band of tiles rasterized and shaded into `outputs` (layout.Outputs): frame is a
    shading.Shaded, scratch a BandScratch (band_scratch) of at least as many threads as run."""
    scratch.slot[0] = 0
    run(_tile_stage, -(-outputs.depth.shape[0] // TILE), bins, frame, vertices, setup,
        outputs, scratch, *features(frame, scratch.vis.shape[1]))


def draw_depth(bins, setup, out, scratch, projection):
    """Every band rasterized, depth only, into out (H, W) float32: the distance along the view axis, inf
    where nothing is drawn (a shadow map). projection = (perspective, near, far)."""
    scratch.slot[0] = 0
    run(_depth_stage, -(-out.shape[0] // TILE), bins, setup, out, scratch, projection)
