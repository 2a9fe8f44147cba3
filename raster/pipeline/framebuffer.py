"""Framebuffer: the per-pixel output images a Renderer owns and reuses frame after frame, and how pixels
are written into them.

Each frame's outputs (layout.Outputs: an image per row of raster/aovs.py's
AOV_TABLE) come from a small pool: a set is reused only once no Frame or view
refers to it, so a returned Frame never changes. That is BYTES_PER_PIXEL bytes
per pixel for the AOVs every frame has (color, alpha, depth, object_id), plus
those of each AOV asked for (12 for normals). Depth and visibility
buffers are a band's of tiles (tiles.py), one per thread.

Writing (compiled, called by the shading of each band, shading.py): a row's
runs of one face and its multisampled pixels' other faces found (row_segments,
which writes background pixels), each shaded colour clamped, encoded (linear or
sRGB) and stored (put_pixel with one sample; add_batch into the row's colour,
then write_row, with several), the other AOVs (put_aovs, put_background, put_normals).

The sizes are checked against the memory the system has available before
anything is allocated (memory.py).
"""

import sys

import numpy as np

from ._jit import njit
from ..errors import RenderError
from ..aovs import AOV_TABLE
from .layout import Outputs
from .lighting import pow01
from .limits import TILE, TILE_SHIFT
from .memory import BYTES_PER_PIXEL, check_memory, check_size

PACKED_ROWS = sum(aov.packed for aov in AOV_TABLE)
# the rows whose images the framebuffer holds (a per-object or derived AOV is the renderer's, after the tiles)
PIXEL_ROWS = tuple(aov for aov in AOV_TABLE if aov.drawn)
# Output sets kept for reuse: two serve `frame = renderer.render(scene)` in a loop,
# where the previous frame is still alive while the next one renders.
POOL_SIZE = 2


def _unreferenced(arrays):
    """True when the pool's list entry is the only holder of every array in `arrays` (layout.Outputs)."""
    # getrefcount sees the tuple's reference, the argument's, and nothing else for a free array. The
    # packed image's views (rgba and each packed row's) share one base, the RGBA image: a view a user made
    # of any of them (and Frame.rgba) refers to that base, which when it is free only those views, this
    # local and the argument hold
    base = arrays.rgba.base
    return (all(sys.getrefcount(arrays[k]) <= 2 for k in range(len(arrays)))
            and sys.getrefcount(base) <= 2 + 1 + PACKED_ROWS)


class Framebuffer:
    """The output images of a width x height render, pooled."""

    def __init__(self, width, height):
        self.width, self.height = check_size(width, height)
        self._pool = []
        # a renderer that cannot hold one frame's outputs is of no use: refuse it now
        check_memory(self.width * self.height * BYTES_PER_PIXEL, f"a {self.width}x{self.height} render")

    def outputs(self, aovs=()):
        """layout.Outputs for one frame: the AOVs every frame has, and those named in `aovs` (canonical
        names, aovs.py); each other a placeholder of no pixels.

        A set of arrays an earlier Frame handed out is reused once nothing but this
        pool refers to any of them (the Frame and every view of its arrays are
        gone), so a returned Frame never changes and a render loop allocates and
        page-faults nothing. Otherwise a fresh set is made.
        """
        made = tuple(aov.always or aov.name in aovs for aov in PIXEL_ROWS)
        for outputs in self._pool:
            # the AOVs' images only: Outputs' first field, the packed RGBA image, is no row of the table
            if tuple(getattr(outputs, aov.attribute).size > 0 for aov in PIXEL_ROWS) == made \
                    and _unreferenced(outputs):
                return outputs
        outputs = self._allocate(made)
        self._pool = self._pool[-(POOL_SIZE - 1):] + [outputs]
        return outputs

    def _allocate(self, made):
        shape = (self.height, self.width)
        needed = self.width * self.height * sum(aov.bytes_per_pixel for aov, wanted in zip(PIXEL_ROWS, made)
                                                if wanted)
        what = f"a {self.width}x{self.height} frame's output images"
        check_memory(needed, what)
        try:
            # colour and alpha are one RGBA image, each pixel's four bytes written with one store
            rgba = np.empty(shape + (4,), dtype=np.uint8)
            words = rgba.view(np.uint32)[:, :, 0]
            images = {aov.attribute: np.empty((shape if wanted else (0, 0)) + aov.shape, dtype=aov.dtype)
                      for aov, wanted in zip(PIXEL_ROWS, made) if not aov.packed}
        except MemoryError:
            raise RenderError(f"{what} need {needed:,} bytes, which could not be allocated") from None
        channel = 0
        for aov in PIXEL_ROWS:  # the packed rows' channels, in the table's order: colour's three, alpha's
            if aov.packed:
                width = int(np.prod(aov.shape, dtype=np.int64))
                images[aov.attribute] = rgba[:, :, channel:channel + width].reshape(shape + aov.shape)
                channel += width
        return Outputs(words, **images)


# ---------------------------------------------------------------- writing pixels

@njit(cache=True, inline="always", error_model="numpy")
def unorm8(value):
    """round(255 * clamp(value, 0, 1)) as an integer (branch-free, so that the writers' loops vectorise)."""
    return np.uint32(min(max(value, 0.0), 1.0) * 255.0 + 0.5)


# a pixel's bytes R, G, B, A in memory order, as one uint32 of layout.Outputs.rgba
SHIFTS = (0, 8, 16, 24) if sys.byteorder == "little" else (24, 16, 8, 0)


@njit(cache=True, inline="always", error_model="numpy")
def pack(r, g, b, a):
    """Four 8-bit values (uint32 each, below 256) as the uint32 whose bytes they are, R first in memory."""
    return (r << np.uint32(SHIFTS[0])) | (g << np.uint32(SHIFTS[1])) | (b << np.uint32(SHIFTS[2])) \
        | (a << np.uint32(SHIFTS[3]))


@njit(cache=True, inline="always")
def add_batch(n, batch, column, weight, rgb, single, outputs, y, srgb):
    """Add each batched pixel's colour, clamped, times its share of the pixel, to the row's colour; with
    one sample (`single`), write it to row y of the outputs at once (put_pixel)."""
    if single:
        rgba = outputs.rgba
        for j in range(n):
            put_pixel(rgba, y, column[j], batch.r[j], batch.g[j], batch.b[j], srgb)
        return
    for j in range(n):
        x = column[j]
        rgb[x, 0] += weight[j] * clamp01(batch.r[j])
        rgb[x, 1] += weight[j] * clamp01(batch.g[j])
        rgb[x, 2] += weight[j] * clamp01(batch.b[j])


@njit(cache=True, inline="always")
def put_normals(normals, y, x, count, batch, n):
    """The normals AOV of `count` pixels from x on in row y: the batch's normals from entry n on."""
    for j in range(count):
        normals[y, x + j, 0] = batch.nx[n + j]
        normals[y, x + j, 1] = batch.ny[n + j]
        normals[y, x + j, 2] = batch.nz[n + j]


# The AOVs beside colour and alpha (raster/aovs.py's rows) are written by these two, and the normals by
# put_normals (a batch's) and shading._pixel_run: a new AOV of the face seen is a line in each of the two,
# guarded by its image's size when it is not `always` made (a placeholder of no pixels otherwise).

@njit(cache=True, inline="always", error_model="numpy")
def put_aovs(outputs, y, x, depth, o, f):
    """The AOVs of pixel x of row y, whose centre shows face f of object o at eye-space `depth`."""
    outputs.depth[y, x] = depth
    outputs.object_id[y, x] = o
    if outputs.face_id.size > 0:
        outputs.face_id[y, x] = f  # the packed face: the renderer makes it the object's own row


@njit(cache=True, inline="always", error_model="numpy")
def put_background(outputs, y, start, end):
    """The AOVs of pixels start .. end - 1 of row y, where no face is seen: each row's `background`."""
    for x in range(start, end):
        outputs.depth[y, x] = 0.0
        outputs.object_id[y, x] = -1
    if outputs.face_id.size > 0:
        for x in range(start, end):
            outputs.face_id[y, x] = -1
    if outputs.normals.size > 0:
        for x in range(start, end):
            outputs.normals[y, x, 0] = 0.0
            outputs.normals[y, x, 1] = 0.0
            outputs.normals[y, x, 2] = 0.0


@njit(cache=True, inline="always", error_model="numpy")
def put_pixel(rgba, y, x, r, g, b, srgb):
    """A pixel covered by one face at its one sample, as write_row would write it (the sum of its one
    share, 1 x the clamped colour, is that colour): the row's colour buffer is skipped."""
    rgba[y, x] = pack(encoded(clamp01(r), srgb), encoded(clamp01(g), srgb), encoded(clamp01(b), srgb),
                      np.uint32(255))


@njit(cache=True, inline="always", error_model="numpy")
def clamp01(value):
    """A colour as a sample holds it: OpenGL clamps each sample's colour to [0, 1] before the samples are
    averaged (with one sample, the clamp the output applies anyway)."""
    return min(max(value, 0.0), 1.0)


@njit(cache=True, inline="always", error_model="numpy")
def encoded(value, srgb):
    """A linear colour channel as written: round(255 clamp(c)), after the sRGB transfer function when asked."""
    if srgb and value > 0.0:
        value = min(value, 1.0)
        # IEC 61966-2-1
        value = 12.92 * value if value <= 0.0031308 else 1.055 * pow01(value, 1.0 / 2.4) - 0.055
    return unorm8(value)


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True, no_cfunc_wrapper=True)
def row_segments(ty, buffers, background, straight, outputs, y, fill, samples):
    """A row's bookkeeping before it is shaded; returns how many segments buffers.segment holds.

    The pixel centre's face (layer 0) decides the pixel's depth, object id and
    normal, written here for background; its share of the pixel's samples
    is counted (1 with one sample: layer 0 is then the only one), and each
    other face among the samples gets a segment of its own with its share. A
    row's runs of one centre face (or background) come first. Background's
    share goes into the row's colour here (none when `straight`). With one
    sample a pixel is its centre's face or background, written at once:
    background pixels get `fill`, the packed encoded background (or 0) with alpha 0. samples: None when
    the frame has one sample (the code for more is then not compiled), else True.
    """
    vis, empty, rgb, covered, share = buffers.vis, buffers.empty, buffers.rgb, buffers.covered, buffers.share
    segment, segment_weight = buffers.segment, buffers.segment_weight
    layers, _, width = vis.shape
    count = 0
    start = 0
    while start < width:
        f = -1 if empty[start >> TILE_SHIFT] else vis[0, ty, start]
        end = start + 1
        while end < width and (-1 if empty[end >> TILE_SHIFT] else vis[0, ty, end]) == f:
            end += 1
        if f < 0:
            put_background(outputs, y, start, end)
            if layers == 1:
                rgba = outputs.rgba
                for x in range(start, end):
                    rgba[y, x] = fill
        else:
            segment[count, 0] = start
            segment[count, 1] = end
            segment[count, 2] = f
            segment_weight[count] = -1.0
            count += 1
        start = end
    if samples is None or layers == 1:
        return count
    inverse = 1.0 / (layers - 1)
    for x in range(width):
        rgb[x, 0] = rgb[x, 1] = rgb[x, 2] = 0.0
        tile_empty = empty[x >> TILE_SHIFT]
        centre = -1 if tile_empty else vis[0, ty, x]
        if layers == 1:
            covered[x] = 1 if centre >= 0 else 0
            share[x] = 1.0
        else:
            own = 0
            hit = 0
            first = count
            for layer in range(1, layers):
                g = -1 if tile_empty else vis[layer, ty, x]
                if g < 0:
                    continue
                hit += 1
                if g == centre:
                    own += 1
                    continue
                # another face: one segment per face of the pixel, counting its samples
                seen = False
                for k in range(first, count):
                    if segment[k, 2] == g:
                        segment_weight[k] += inverse
                        seen = True
                if not seen:
                    segment[count, 0] = x
                    segment[count, 1] = x + 1
                    segment[count, 2] = g
                    segment_weight[count] = inverse
                    count += 1
            covered[x] = hit
            share[x] = own * inverse
        if not straight:
            background_share = (layers - 1 - covered[x]) * inverse
            if background_share > 0.0:
                rgb[x, 0] += background_share * background[0]
                rgb[x, 1] += background_share * background[1]
                rgb[x, 2] += background_share * background[2]
    return count


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True, no_cfunc_wrapper=True)
def write_row(buffers, frame, outputs, y):
    """The row's colour and alpha as written: encoded, and with straight alpha divided by the coverage."""
    rgba = outputs.rgba
    rgb, covered = buffers.rgb, buffers.covered
    layers = buffers.vis.shape[0]
    samples = layers - 1 if layers > 1 else 1
    srgb, straight = frame.srgb, frame.straight
    # a pixel of background alone is the background's colour, encoded once a row
    background = pack(encoded(frame.background[0], srgb), encoded(frame.background[1], srgb),
                      encoded(frame.background[2], srgb), np.uint32(0))
    for x in range(rgb.shape[0]):
        c = covered[x]
        if c == 0 and not straight:
            rgba[y, x] = background
            continue
        scale = samples / c if straight and c > 0 else 1.0
        rgba[y, x] = pack(encoded(scale * rgb[x, 0], srgb), encoded(scale * rgb[x, 1], srgb),
                          encoded(scale * rgb[x, 2], srgb), np.uint32((255 * c + samples // 2) // samples))
