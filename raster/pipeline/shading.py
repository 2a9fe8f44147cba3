"""Shading: the shading-kernel table, and every visible pixel of a band shaded once.

The kernels are the rows of kernels.KERNEL_TABLE, drawn by id (layout.Materials.kernel).
Pixel-lit and modulated kernels go through a batch (_flush); the others are
coloured pixel by pixel in the run loop of _shade_band.

Inputs (layout.py): a band's zbuf and vis from the tile rasterizer
(rasterize.py), a Shaded (the Geometry, this frame's Materials, Lights and
Textures, the background), the Vertices from the vertex stage and the Setup's
per-face data (face_back, face_bary). Output: the band's pixels of
layout.Outputs.
"""

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from .kernels import FLAT, FLAT_MOD, GOURAUD, GOURAUD_MOD, MODULATED, NORMALS, PIXEL_LIT, UNLIT, UNLIT_MOD
from .lighting import ALL_LIGHTS, light_batch, normalize, pow01
from .limits import TILE, TILE_SHIFT
from .sampler import sample_batch
from .shadows import shadow_batch

# Pixels lit together at most: a batch's arrays (about 30 x 8 bytes a pixel) stay in the L2 cache
BATCH = 512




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
def _blend_one(weights, a, b, c):
    return weights[0] * a + weights[1] * b + weights[2] * c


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
def _surface_at(cx, cy, planes, flat, face_normal, centroid, corners, corner_normals, sign):
    """A batched pixel's surface at (cx, cy): its barycentric planes' values r0, r1, r2, the weights, and
    the eye-space normal and point it is lit at (flat: once per triangle in effect, at its centroid;
    otherwise at the pixel). corners, corner_normals: the face's (p0, p1, p2) and (n0, n1, n2)."""
    (a0, a1, a2), (b0, b1, b2), (c0, c1, c2) = planes
    p0, p1, p2 = corners
    n0, n1, n2 = corner_normals
    r0 = a0 * cx + a1 * cy + a2
    r1 = b0 * cx + b1 * cy + b2
    r2 = c0 * cx + c1 * cy + c2
    weights = _weights(r0, r1, r2)
    normal = face_normal if flat else _smooth_normal(weights, n0, n1, n2, sign)
    point = centroid if flat else _blend(weights, p0, p1, p2)
    return r0, r1, r2, weights, normal, point


@njit(cache=True, inline="always", error_model="numpy")
def _depth(weights, p0, p1, p2, near, far):
    """The depth output at barycentrics `weights` of eye-space corners p0, p1, p2: the distance along the
    view axis, clamped to the camera's [near, far] (snapping can move a clipped face's coverage a fraction
    of a pixel past its clipped edge)."""
    return min(max(-(weights[0] * p0[2] + weights[1] * p1[2] + weights[2] * p2[2]), near), far)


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


class Shaded(NamedTuple):
    """What a frame is shaded with, and how its colour is written."""
    geometry: tuple
    materials: tuple
    lights: tuple
    textures: tuple
    shadows: tuple          # layout.Shadows
    background: np.ndarray  # (3,) float64 linear rgb
    decode: np.ndarray      # (256,) float64: a texel's 8-bit value as linear colour (value / 255, or sRGB decoded)
    srgb: bool              # encode the output with the sRGB transfer function (else linear, the lecture's)
    straight: bool          # alpha output: an edge pixel's colour is its covered samples' only
    near: float             # the camera's depth range: the depth output is clamped to it, since snapping can
    far: float              # move a clipped face's coverage a fraction of a pixel past its clipped edge


class BandBuffers(NamedTuple):
    """One thread's scratch for a band (a row of tiles): its depth and visibility buffers, a layer per
    sample position (layer 0 the pixel centre), which of its tiles are empty (rasterize._raster_band
    fills these three), and the shading's scratch."""
    zbuf: np.ndarray     # (L, TILE, W) float32
    vis: np.ndarray      # (L, TILE, W) int32
    empty: np.ndarray    # (tiles across,) bool: nothing was binned to the tile; zbuf and vis are stale there
    column: np.ndarray   # (BATCH,) int64    a batched pixel's column
    weight: np.ndarray   # (BATCH,) float64  and the share of the pixel's samples its colour counts for
    rgb: np.ndarray      # (W, 3) float64    the row's linear colour, summed over its faces' shares
    covered: np.ndarray  # (W,) int64        the row's pixels' samples covered by some face
    share: np.ndarray    # (W,) float64      the share of the pixel's samples the centre's face has
    segment: np.ndarray  # (W * (L + 1), 3) int64: a row's runs (start, end, face), then its pixels' other faces
    segment_weight: np.ndarray  # (W * (L + 1),) float64: an other face's share (-1: a run, per pixel `share`)


class Surface(NamedTuple):
    """A batch's inputs to a modulated kernel, besides lighting.Batch's: (u, v) and their derivatives in
    window pixels, the vertex colour (or a modulated Gouraud's interpolated k_a, k_d part), a modulated
    Gouraud's interpolated k_s part, and the texel colour sampled."""
    u: np.ndarray
    v: np.ndarray
    du_dx: np.ndarray
    dv_dx: np.ndarray
    du_dy: np.ndarray
    dv_dy: np.ndarray
    cr: np.ndarray
    cg: np.ndarray
    cb: np.ndarray
    sr: np.ndarray
    sg: np.ndarray
    sb: np.ndarray
    tr: np.ndarray
    tg: np.ndarray
    tb: np.ndarray
    qx: np.ndarray  # where the pixel's surface is (eye space; a flat kernel lights its centroid instead)
    qy: np.ndarray
    qz: np.ndarray
    qnx: np.ndarray  # and which way it faces: what its shadow lookups take
    qny: np.ndarray
    qnz: np.ndarray
    shadowed: np.ndarray  # (S, size, 3): a vertex-lit kernel's interpolated terms of each shadow-casting light
    shadowed_specular: np.ndarray  # (S, size, 3): a modulated one's k_s part of them


@njit(cache=True)
def new_surface(size, shadow_lights):
    return Surface(np.empty(size), np.empty(size), np.empty(size), np.empty(size), np.empty(size), np.empty(size),
                   np.empty(size), np.empty(size), np.empty(size), np.empty(size), np.empty(size), np.empty(size),
                   np.empty(size), np.empty(size), np.empty(size), np.empty(size), np.empty(size), np.empty(size),
                   np.empty(size), np.empty(size), np.empty(size), np.empty((shadow_lights, size, 3)),
                   np.empty((shadow_lights, size, 3)))


@njit(cache=True, error_model="numpy")
def _flush(n, batch, surface, kernel, o, frame):
    """Colour the batch's n pixels of object o, drawn by `kernel`: into batch.r, g, b (linear)."""
    materials = frame.materials
    modulated = False
    for k in MODULATED:
        modulated = modulated or kernel == k
    pixel_lit = False
    for k in PIXEL_LIT:
        pixel_lit = pixel_lit or kernel == k
    shadow_lights = frame.shadows.first.shape[0]
    if shadow_lights > 0 and n > 0:
        shadow_batch(n, (surface.qx, surface.qy, surface.qz), (surface.qnx, surface.qny, surface.qnz),
                     frame.shadows, batch.visibility)
    if pixel_lit:
        light_batch(n, batch, o, materials, frame.lights, modulated, ALL_LIGHTS)
    if kernel == GOURAUD or kernel == GOURAUD_MOD:
        # the vertex stage's terms: the unshadowed ones' and each shadow-casting light's times its visibility
        for j in range(n):
            for s in range(shadow_lights):
                seen = batch.visibility[s, j]
                surface.cr[j] += seen * surface.shadowed[s, j, 0]
                surface.cg[j] += seen * surface.shadowed[s, j, 1]
                surface.cb[j] += seen * surface.shadowed[s, j, 2]
                surface.sr[j] += seen * surface.shadowed_specular[s, j, 0]
                surface.sg[j] += seen * surface.shadowed_specular[s, j, 1]
                surface.sb[j] += seen * surface.shadowed_specular[s, j, 2]
    if kernel == GOURAUD:
        for j in range(n):
            batch.r[j] = surface.cr[j]
            batch.g[j] = surface.cg[j]
            batch.b[j] = surface.cb[j]
    if not modulated:
        return
    r, g, b, t_r, t_g, t_b = batch.r, batch.g, batch.b, surface.tr, surface.tg, surface.tb
    texture = materials.texture[o]
    if texture >= 0:
        sample_batch(n, frame.textures, texture, surface, frame.decode, t_r, t_g, t_b)
    else:
        # vertex colours alone: no texel to multiply by
        for j in range(n):
            t_r[j] = t_g[j] = t_b[j] = 1.0
    c_r, c_g, c_b, s_r, s_g, s_b = surface.cr, surface.cg, surface.cb, surface.sr, surface.sg, surface.sb
    if kernel == GOURAUD_MOD:
        for j in range(n):
            r[j] = t_r[j] * c_r[j] + s_r[j]
            g[j] = t_g[j] * c_g[j] + s_g[j]
            b[j] = t_b[j] * c_b[j] + s_b[j]
    elif kernel == UNLIT_MOD:
        k_r, k_g, k_b = materials.diffuse[o, 0], materials.diffuse[o, 1], materials.diffuse[o, 2]
        for j in range(n):
            r[j] = k_r * c_r[j] * t_r[j]
            g[j] = k_g * c_g[j] * t_g[j]
            b[j] = k_b * c_b[j] * t_b[j]
    else:  # FLAT_MOD, PHONG_MOD: light_batch left the k_a, k_d part in r, g, b and the k_s part in batch.sr...
        p_r, p_g, p_b = batch.sr, batch.sg, batch.sb
        for j in range(n):
            r[j] = t_r[j] * c_r[j] * r[j] + p_r[j]
            g[j] = t_g[j] * c_g[j] * g[j] + p_g[j]
            b[j] = t_b[j] * c_b[j] * b[j] + p_b[j]


@njit(cache=True, inline="always")
def _add(n, batch, column, weight, rgb, single, outputs, y, srgb):
    """Add each batched pixel's colour, clamped, times its share of the pixel, to the row's colour; with
    one sample (`single`), write it to row y of the outputs at once (_put)."""
    if single:
        color, alpha = outputs.color, outputs.alpha
        for j in range(n):
            _put(color, alpha, y, column[j], batch.r[j], batch.g[j], batch.b[j], srgb)
        return
    for j in range(n):
        x = column[j]
        rgb[x, 0] += weight[j] * _clamp01(batch.r[j])
        rgb[x, 1] += weight[j] * _clamp01(batch.g[j])
        rgb[x, 2] += weight[j] * _clamp01(batch.b[j])


@njit(cache=True, inline="always")
def _put_normals(normals, y, x, count, batch, n):
    """The normals AOV of `count` pixels from x on in row y: the batch's normals from entry n on."""
    for j in range(count):
        normals[y, x + j, 0] = batch.nx[n + j]
        normals[y, x + j, 1] = batch.ny[n + j]
        normals[y, x + j, 2] = batch.nz[n + j]


@njit(cache=True, inline="always", error_model="numpy")
def _put(color, alpha, y, x, r, g, b, srgb):
    """A pixel covered by one face at its one sample, as _write_row would write it (the sum of its one
    share, 1 x the clamped colour, is that colour): the row's colour buffer is skipped."""
    color[y, x, 0] = _encoded(_clamp01(r), srgb)
    color[y, x, 1] = _encoded(_clamp01(g), srgb)
    color[y, x, 2] = _encoded(_clamp01(b), srgb)
    alpha[y, x] = 255


@njit(cache=True, inline="always", error_model="numpy")
def _clamp01(value):
    """A colour as a sample holds it: OpenGL clamps each sample's colour to [0, 1] before the samples are
    averaged (with one sample, the clamp the output applies anyway)."""
    return min(max(value, 0.0), 1.0)


@njit(cache=True, inline="always", error_model="numpy")
def _encoded(value, srgb):
    """A linear colour channel as written: round(255 clamp(c)), after the sRGB transfer function when asked."""
    if srgb and value > 0.0:
        value = min(value, 1.0)
        # IEC 61966-2-1
        value = 12.92 * value if value <= 0.0031308 else 1.055 * pow01(value, 1.0 / 2.4) - 0.055
    return _unorm8(value)


@njit(cache=True, inline="always", error_model="numpy")
def _derivative(planes, axis, values, value, inverse):
    """d(value)/d(axis) of a perspective-correct attribute: (sum_k p_k a_k - value sum_k p_k) / sum_k r_k,
    p_k the barycentric planes' slopes along the axis (x: 0, y: 1) and a_k the corner values."""
    p0, p1, p2 = planes[0][axis], planes[1][axis], planes[2][axis]
    return (p0 * values[0] + p1 * values[1] + p2 * values[2] - value * (p0 + p1 + p2)) * inverse


@njit(cache=True, error_model="numpy")
def _row_segments(ty, buffers, background, straight, outputs, y, fill):
    """A row's bookkeeping before it is shaded; returns how many segments buffers.segment holds.

    The pixel centre's face (layer 0) decides the pixel's depth, object id and
    normal, written here for background; its share of the pixel's samples
    is counted (1 with one sample: layer 0 is then the only one), and each
    other face among the samples gets a segment of its own with its share. A
    row's runs of one centre face (or background) come first. Background's
    share goes into the row's colour here (none when `straight`). With one
    sample a pixel is its centre's face or background, written at once:
    background pixels get `fill`, the encoded background (or 0), and alpha 0.
    """
    depth, object_id, normals = outputs.depth, outputs.object_id, outputs.normals
    vis, empty, rgb, covered, share = buffers.vis, buffers.empty, buffers.rgb, buffers.covered, buffers.share
    segment, segment_weight = buffers.segment, buffers.segment_weight
    layers, _, width = vis.shape
    samples = layers - 1 if layers > 1 else 1
    want_normals = normals.size > 0
    count = 0
    start = 0
    while start < width:
        f = -1 if empty[start >> TILE_SHIFT] else vis[0, ty, start]
        end = start + 1
        while end < width and (-1 if empty[end >> TILE_SHIFT] else vis[0, ty, end]) == f:
            end += 1
        if f < 0:
            for x in range(start, end):
                depth[y, x] = 0.0
                object_id[y, x] = -1
            if layers == 1:
                for x in range(start, end):
                    outputs.color[y, x, 0], outputs.color[y, x, 1], outputs.color[y, x, 2] = fill
                    outputs.alpha[y, x] = 0
            if want_normals:
                for x in range(start, end):
                    normals[y, x, 0] = 0.0
                    normals[y, x, 1] = 0.0
                    normals[y, x, 2] = 0.0
        else:
            segment[count, 0] = start
            segment[count, 1] = end
            segment[count, 2] = f
            segment_weight[count] = -1.0
            count += 1
        start = end
    if layers == 1:
        return count
    inverse = 1.0 / samples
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
            background_share = (samples - covered[x]) * inverse
            if background_share > 0.0:
                rgb[x, 0] += background_share * background[0]
                rgb[x, 1] += background_share * background[1]
                rgb[x, 2] += background_share * background[2]
    return count


@njit(cache=True, error_model="numpy")
def _write_row(buffers, frame, outputs, y):
    """The row's colour and alpha as written: encoded, and with straight alpha divided by the coverage."""
    color, alpha = outputs.color, outputs.alpha
    rgb, covered = buffers.rgb, buffers.covered
    layers = buffers.vis.shape[0]
    samples = layers - 1 if layers > 1 else 1
    srgb, straight = frame.srgb, frame.straight
    # a pixel of background alone is the background's colour, encoded once a row
    background_r = _encoded(frame.background[0], srgb)
    background_g = _encoded(frame.background[1], srgb)
    background_b = _encoded(frame.background[2], srgb)
    for x in range(rgb.shape[0]):
        c = covered[x]
        if c == 0 and not straight:
            color[y, x, 0], color[y, x, 1], color[y, x, 2] = background_r, background_g, background_b
            alpha[y, x] = 0
            continue
        scale = samples / c if straight and c > 0 else 1.0
        color[y, x, 0] = _encoded(scale * rgb[x, 0], srgb)
        color[y, x, 1] = _encoded(scale * rgb[x, 1], srgb)
        color[y, x, 2] = _encoded(scale * rgb[x, 2], srgb)
        alpha[y, x] = (255 * c + samples // 2) // samples


@njit(cache=True, error_model="numpy")
def _shade_band(band, buffers, batch, surface, frame, vertices, setup, outputs):
    """Shade band `band` from its rasterized buffers into `outputs`, row by row.

    Rows are written left to right across the image, as memory is laid out
    (tile by tile, the same writes took three times as long here). A row is
    shaded segment by segment (_row_segments): each run of pixels whose centre
    shows one face, then each other face a pixel's samples show. A face is
    shaded once per pixel, at the pixel centre (its attributes extrapolated
    when the centre is outside it, the normal renormalised), as OpenGL does
    without sample shading; its colour counts for its share of the pixel's
    samples. The face's data is read and branched on once a segment. Pixels
    of one object whose kernel is lit per pixel or modulated are gathered
    into `batch` (up to BATCH at a time, within a row) and coloured together
    (_flush).
    """
    depth, object_id, normals = outputs.depth, outputs.object_id, outputs.normals
    height, width = depth.shape
    want_normals = normals.size > 0
    y0 = band * TILE
    # the arrays are taken out of their tuples once (see the per-pixel helpers)
    geometry, materials = frame.geometry, frame.materials
    faces, face_object, uv, colors = geometry.faces, geometry.face_object, geometry.uv, geometry.colors
    eye_position, eye_normal, lit, lit_specular = (vertices.eye_position, vertices.eye_normal, vertices.lit,
                                                   vertices.lit_specular)
    plane, face_back = setup.face_bary, setup.face_back
    kernels, diffuse, textures = materials.kernel, materials.diffuse, materials.texture
    zbuf, vis, column, weight = buffers.zbuf, buffers.vis, buffers.column, buffers.weight
    rgb, share = buffers.rgb, buffers.share
    segment, segment_weight = buffers.segment, buffers.segment_weight
    px, py, pz, bnx, bny, bnz = batch.px, batch.py, batch.pz, batch.nx, batch.ny, batch.nz
    su, sv, du_dx, dv_dx, du_dy, dv_dy = surface.u, surface.v, surface.du_dx, surface.dv_dx, surface.du_dy, \
        surface.dv_dy
    cr, cg, cb, sr, sg, sb = surface.cr, surface.cg, surface.cb, surface.sr, surface.sg, surface.sb
    qx, qy, qz, qnx, qny, qnz = surface.qx, surface.qy, surface.qz, surface.qnx, surface.qny, surface.qnz
    shadowed, shadowed_specular = surface.shadowed, surface.shadowed_specular
    lit_shadow, lit_shadow_specular = vertices.lit_shadow, vertices.lit_shadow_specular
    shadow_lights = frame.shadows.first.shape[0]
    has_colors = colors.shape[0] > 0
    near, far = frame.near, frame.far
    third = 1.0 / 3.0
    color, alpha, srgb = outputs.color, outputs.alpha, frame.srgb
    # one sample: each pixel is written as it is shaded, not gathered in the row's colour first
    single = vis.shape[0] == 1
    fill = (np.uint8(0), np.uint8(0), np.uint8(0)) if frame.straight else (
        _encoded(frame.background[0], srgb), _encoded(frame.background[1], srgb), _encoded(frame.background[2], srgb))
    for ty in range(min(TILE, height - y0)):
        y = y0 + ty
        cy = y + 0.5
        segments = _row_segments(ty, buffers, frame.background, frame.straight, outputs, y, fill)
        # not plain 0 and -1: a literal reaching light_batch would compile it a second time for that constant
        n = np.int64(0)
        batch_object = np.int64(-1)
        batch_kernel = np.int64(-1)
        for k in range(segments):
            start, end, f = segment[k, 0], segment[k, 1], segment[k, 2]
            # a run of the centre's face writes the AOVs and counts for each pixel's `share`
            centre = segment_weight[k] < 0.0
            planes = ((plane[f, 0, 0], plane[f, 0, 1], plane[f, 0, 2]),
                      (plane[f, 1, 0], plane[f, 1, 1], plane[f, 1, 2]),
                      (plane[f, 2, 0], plane[f, 2, 1], plane[f, 2, 2]))
            (a0, a1, a2), (b0, b1, b2), (c0, c1, c2) = planes
            i0 = faces[f, 0]
            i1 = faces[f, 1]
            i2 = faces[f, 2]
            p0 = _row(eye_position, i0)
            p1 = _row(eye_position, i1)
            p2 = _row(eye_position, i2)
            n0 = _row(eye_normal, i0)
            n1 = _row(eye_normal, i1)
            n2 = _row(eye_normal, i2)
            corners, corner_normals = (p0, p1, p2), (n0, n1, n2)
            o = face_object[f]
            kernel = kernels[o]
            back = np.int64(face_back[f])
            sign = -1.0 if back else 1.0
            flat = kernel == FLAT or kernel == FLAT_MOD
            face_normal = centroid = (0.0, 0.0, 0.0)
            if flat:
                face_normal = _face_normal(p0, p1, p2, sign)
                centroid = _blend((third, third, third), p0, p1, p2)
            pixel_lit = False
            for kk in PIXEL_LIT:
                pixel_lit = pixel_lit or kernel == kk
            modulated = False
            for kk in MODULATED:
                modulated = modulated or kernel == kk
            vertex_lit = kernel == GOURAUD or kernel == GOURAUD_MOD
            plain = pixel_lit and not modulated and shadow_lights == 0
            # a Gouraud object under a shadow-casting light is batched too: its visibility is looked up there
            if pixel_lit or modulated or (vertex_lit and shadow_lights > 0):
                if o != batch_object:
                    _flush(n, batch, surface, batch_kernel, batch_object, frame)
                    _add(n, batch, column, weight, rgb, single, outputs, y, srgb)
                    n = 0
                    batch_object = o
                    batch_kernel = kernel
                if plain:
                    # the common case (phong or flat, one material colour, no shadow lookups), apart and
                    # free of other branches so that it vectorises
                    x = start
                    while x < end:
                        if n == BATCH:
                            _flush(n, batch, surface, batch_kernel, batch_object, frame)
                            _add(n, batch, column, weight, rgb, single, outputs, y, srgb)
                            n = 0
                        stop = min(end, x + BATCH - n)
                        for j in range(stop - x):
                            _, _, _, weights, normal, point = _surface_at(x + j + 0.5, cy, planes, flat, face_normal,
                                                                          centroid, corners, corner_normals, sign)
                            px[n + j], py[n + j], pz[n + j] = point
                            bnx[n + j], bny[n + j], bnz[n + j] = normal
                            column[n + j] = x + j
                            weight[n + j] = share[x + j] if centre else segment_weight[k]
                            if centre:
                                depth[y, x + j] = _depth(weights, p0, p1, p2, near, far)
                                object_id[y, x + j] = o
                        if centre and want_normals:
                            _put_normals(normals, y, x, stop - x, batch, n)
                        n += stop - x
                        x = stop
                    continue
                textured = modulated and textures[o] >= 0
                # corner values of the modulated kernels: uv, and the vertex colours (a modulated
                # Gouraud's are its lit k_a, k_d part, times the colours; and its k_s part)
                u_k = v_k = c_r = c_g = c_b = s_r = s_g = s_b = (0.0, 0.0, 0.0)
                if textured:
                    u_k = (uv[i0, 0], uv[i1, 0], uv[i2, 0])
                    v_k = (uv[i0, 1], uv[i1, 1], uv[i2, 1])
                if vertex_lit:
                    c_r = (lit[i0, back, 0], lit[i1, back, 0], lit[i2, back, 0])
                    c_g = (lit[i0, back, 1], lit[i1, back, 1], lit[i2, back, 1])
                    c_b = (lit[i0, back, 2], lit[i1, back, 2], lit[i2, back, 2])
                    if kernel == GOURAUD_MOD:
                        s_r = (lit_specular[i0, back, 0], lit_specular[i1, back, 0], lit_specular[i2, back, 0])
                        s_g = (lit_specular[i0, back, 1], lit_specular[i1, back, 1], lit_specular[i2, back, 1])
                        s_b = (lit_specular[i0, back, 2], lit_specular[i1, back, 2], lit_specular[i2, back, 2])
                elif has_colors:
                    c_r = (colors[i0, 0], colors[i1, 0], colors[i2, 0])
                    c_g = (colors[i0, 1], colors[i1, 1], colors[i2, 1])
                    c_b = (colors[i0, 2], colors[i1, 2], colors[i2, 2])
                else:
                    c_r = c_g = c_b = (1.0, 1.0, 1.0)
                if kernel == FLAT_MOD:
                    # flat: the centroid's colour, the mean of the three
                    mean_r = third * (c_r[0] + c_r[1] + c_r[2])
                    mean_g = third * (c_g[0] + c_g[1] + c_g[2])
                    mean_b = third * (c_b[0] + c_b[1] + c_b[2])
                    c_r, c_g, c_b = (mean_r, mean_r, mean_r), (mean_g, mean_g, mean_g), (mean_b, mean_b, mean_b)
                x = start
                while x < end:
                    if n == BATCH:
                        _flush(n, batch, surface, batch_kernel, batch_object, frame)
                        _add(n, batch, column, weight, rgb, single, outputs, y, srgb)
                        n = 0
                    stop = min(end, x + BATCH - n)
                    for j in range(stop - x):
                        r0, r1, r2, weights, normal, point = _surface_at(x + j + 0.5, cy, planes, flat, face_normal,
                                                                         centroid, corners, corner_normals, sign)
                        px[n + j], py[n + j], pz[n + j] = point
                        bnx[n + j], bny[n + j], bnz[n + j] = normal
                        column[n + j] = x + j
                        weight[n + j] = share[x + j] if centre else segment_weight[k]
                        if shadow_lights > 0:
                            # the shadow lookups at the pixel's own surface point, whatever it is lit at
                            qx[n + j], qy[n + j], qz[n + j] = _blend(weights, p0, p1, p2) if flat else point
                            qnx[n + j], qny[n + j], qnz[n + j] = normal
                            if vertex_lit:
                                modulated_specular = kernel == GOURAUD_MOD
                                for sh in range(shadow_lights):
                                    for channel in range(3):
                                        shadowed[sh, n + j, channel] = _blend_one(
                                            weights, lit_shadow[i0, back, sh, channel],
                                            lit_shadow[i1, back, sh, channel], lit_shadow[i2, back, sh, channel])
                                        shadowed_specular[sh, n + j, channel] = _blend_one(
                                            weights, lit_shadow_specular[i0, back, sh, channel],
                                            lit_shadow_specular[i1, back, sh, channel],
                                            lit_shadow_specular[i2, back, sh, channel]) if modulated_specular \
                                            else 0.0
                        if modulated or vertex_lit:
                            cr[n + j], cg[n + j], cb[n + j] = _blend(weights, (c_r[0], c_g[0], c_b[0]),
                                                                     (c_r[1], c_g[1], c_b[1]),
                                                                     (c_r[2], c_g[2], c_b[2]))
                            sr[n + j], sg[n + j], sb[n + j] = _blend(weights, (s_r[0], s_g[0], s_b[0]),
                                                                     (s_r[1], s_g[1], s_b[1]),
                                                                     (s_r[2], s_g[2], s_b[2]))
                        if textured:
                            inverse = 1.0 / (r0 + r1 + r2)
                            inverse = inverse if abs(inverse) < math.inf else 0.0
                            u = weights[0] * u_k[0] + weights[1] * u_k[1] + weights[2] * u_k[2]
                            v = weights[0] * v_k[0] + weights[1] * v_k[1] + weights[2] * v_k[2]
                            su[n + j] = u
                            sv[n + j] = v
                            du_dx[n + j] = _derivative(planes, 0, u_k, u, inverse)
                            dv_dx[n + j] = _derivative(planes, 0, v_k, v, inverse)
                            du_dy[n + j] = _derivative(planes, 1, u_k, u, inverse)
                            dv_dy[n + j] = _derivative(planes, 1, v_k, v, inverse)
                        if centre:
                            depth[y, x + j] = _depth(weights, p0, p1, p2, near, far)
                            object_id[y, x + j] = o
                    if centre and want_normals:
                        _put_normals(normals, y, x, stop - x, batch, n)
                    n += stop - x
                    x = stop
                continue
            smooth = kernel == NORMALS or want_normals
            for x in range(start, end):
                cx = x + 0.5
                weights = _weights(a0 * cx + a1 * cy + a2, b0 * cx + b1 * cy + b2, c0 * cx + c1 * cy + c2)
                normal = _smooth_normal(weights, n0, n1, n2, sign) if smooth else face_normal
                if centre:
                    depth[y, x] = _depth(weights, p0, p1, p2, near, far)
                    object_id[y, x] = o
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
                else:  # DEPTH: no other id is ever packed (Scene.pack_frame takes ids from the tables)
                    # the window depth where the face was drawn: at the centre, or at its first sample
                    layer = 0
                    while vis[layer, ty, x] != f:
                        layer += 1
                    r = g = b = zbuf[layer, ty, x]
                if single:
                    _put(color, alpha, y, x, r, g, b, srgb)
                    continue
                w = share[x] if centre else segment_weight[k]
                rgb[x, 0] += w * _clamp01(r)
                rgb[x, 1] += w * _clamp01(g)
                rgb[x, 2] += w * _clamp01(b)
        _flush(n, batch, surface, batch_kernel, batch_object, frame)
        _add(n, batch, column, weight, rgb, single, outputs, y, srgb)
        if not single:
            _write_row(buffers, frame, outputs, y)
