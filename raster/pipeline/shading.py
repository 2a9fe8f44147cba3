"""Shading: every visible pixel of a band shaded once, by its object's kernel.

The kernels are the rows of kernels.KERNEL_TABLE, drawn by the id packed per
object (layout.Materials.kernel). A band is shaded row by row, a row segment by
segment (framebuffer.row_segments: each run of pixels whose centre shows one
face, then each other face a multisampled pixel's samples show). A face is
shaded once per pixel, at the pixel centre (its attributes extrapolated when the
centre is outside it, the normal renormalised), as OpenGL does without sample
shading; its colour counts for its share of the pixel's samples. A segment goes
one of two ways:
  batched    a kernel lit per face or per pixel, a modulated one, or a vertex-lit one
             under a shadow-casting light: the surface at its pixels is gathered into a
             batch of up to BATCH pixels of one object (_gather_plain, the branch-free
             common case, which vectorises; _gather for the rest), and the batch is
             coloured together (_batch_colour) and written;
  per pixel  the others (Gouraud without shadows, unlit, normals, depth): _pixel_colour.
The kernels' formulas are _batch_colour and _pixel_colour: a new kernel is its row
in kernels.py and its branch in one of them.

Inputs (layout.py): a band's BandBuffers from the tile rasterizer (rasterize.py),
a Shaded (the Geometry, this frame's Materials, Lights, Textures and Shadows, the
background), the Vertices from the vertex stage and the Setup's per-face data
(face_back, face_bary). Output: the band's pixels of layout.Outputs, written
through framebuffer.py.
"""

import math
from typing import NamedTuple

import numpy as np

from ._jit import njit
from .framebuffer import add_batch, clamp01, encoded, pack, put_aovs, put_normals, put_pixel, row_segments, write_row
from .kernels import GOURAUD_MOD, IS_FACE_LIT, IS_MODULATED, IS_PBR, IS_PIXEL_LIT, IS_VERTEX_LIT, NORMALS, UNLIT, UNLIT_MOD
from .layout import BandBuffers
from .lighting import ALL_LIGHTS, F32, Batch, light_batch, new_pbr_inputs, normalize, pbr_batch
from .limits import TILE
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
    view axis, clamped to the face's corners' depths, each clamped to the camera's [near, far] (so that a
    face wholly outside it, which a far plane 10^30 times the near one leaves unclipped in rounding, still
    writes a depth within it). Snapping can move coverage a fraction of a pixel past an edge (a clipped
    one too), and the planes of a face seen edge-on are rounding noise: the point seen there is then any
    of the face's, and so is its depth."""
    low = min(max(-max(p0[2], max(p1[2], p2[2])), near), far)
    high = min(max(-min(p0[2], min(p1[2], p2[2])), near), far)
    return min(max(-(weights[0] * p0[2] + weights[1] * p1[2] + weights[2] * p2[2]), low), high)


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
def _derivative(planes, axis, values, value, inverse):
    """d(value)/d(axis) of a perspective-correct attribute: (sum_k p_k a_k - value sum_k p_k) / sum_k r_k,
    p_k the barycentric planes' slopes along the axis (x: 0, y: 1) and a_k the corner values."""
    p0, p1, p2 = planes[0][axis], planes[1][axis], planes[2][axis]
    return (p0 * values[0] + p1 * values[1] + p2 * values[2] - value * (p0 + p1 + p2)) * inverse


class Shaded(NamedTuple):
    """What a frame is shaded with, and how its colour is written."""
    geometry: tuple
    materials: tuple
    lights: tuple
    textures: tuple
    shadows: tuple          # layout.Shadows
    background: np.ndarray  # (3,) float64 linear rgb
    decode: np.ndarray      # (256,) float64: a texel's 8-bit value as linear colour (value / 255, or sRGB decoded)
    pbr_decode: np.ndarray  # (2, 256) float64: a PBRMaterial's texels, whatever the output's colour space:
    #                         row 0 sRGB-decoded (base colour, emission), row 1 value / 255 (its other maps)
    srgb: bool              # encode the output with the sRGB transfer function (else linear, the lecture's)
    straight: bool          # alpha output: an edge pixel's colour is its covered samples' only
    near: float             # the camera's depth range: the depth output is clamped to it, since snapping can
    far: float              # move a clipped face's coverage a fraction of a pixel past its clipped edge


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
    pbr: tuple  # lighting.PBRInputs: a PBRMaterial's colour, metallic, roughness, occlusion, emission per pixel


@njit(cache=True)
def new_surface(size, shadow_lights):
    return Surface(np.empty(size), np.empty(size), np.empty(size), np.empty(size), np.empty(size), np.empty(size),
                   np.empty(size), np.empty(size), np.empty(size), np.empty(size), np.empty(size), np.empty(size),
                   np.empty(size), np.empty(size), np.empty(size), np.empty(size), np.empty(size), np.empty(size),
                   np.empty(size), np.empty(size), np.empty(size), np.empty((shadow_lights, size, 3)),
                   np.empty((shadow_lights, size, 3)), new_pbr_inputs(size))


class Face(NamedTuple):
    """A face as a segment's pixels read it: numbers and tuples of numbers, taken out of the arrays once."""
    f: int              # its index
    o: int              # its object
    kernel: int         # the object's kernel id
    back: int           # 1 when seen from its back (Vertices.lit's side), else 0
    sign: float         # -1.0 for a back face (its normals flip), else 1.0
    corners: tuple      # (i0, i1, i2) its vertices
    planes: tuple       # ((a0, a1, a2), (b0, b1, b2), (c0, c1, c2)): Setup.face_bary
    points: tuple       # (p0, p1, p2) eye-space corners
    normals: tuple      # (n0, n1, n2) eye-space corner normals
    flat: bool          # lit once per face (kernels "face"): at its centroid with its geometric normal
    face_normal: tuple  # the geometric normal and the centroid, for a flat kernel (else zeros)
    centroid: tuple


class Segment(NamedTuple):
    """Pixels start .. end - 1 of row y (row ty of the band) drawn by one face: segment k of the row."""
    start: int
    end: int
    k: int
    centre: bool  # a run of the pixels' centre face: it writes the AOVs and counts for each pixel's `share`
    y: int
    ty: int
    cy: float     # the row's pixel centres' y


class Work(NamedTuple):
    """What one thread shades a band with and into: its band buffers, batch scratch and the outputs."""
    buffers: BandBuffers
    batch: Batch
    surface: tuple  # Surface
    outputs: tuple  # layout.Outputs


@njit(cache=True, inline="always", error_model="numpy")
def _face(f, frame, vertices, setup):
    """Face f's record (Face) for the segments it draws."""
    plane = setup.face_bary
    faces, eye_position, eye_normal = frame.geometry.faces, vertices.eye_position, vertices.eye_normal
    planes = ((plane[f, 0, 0], plane[f, 0, 1], plane[f, 0, 2]),
              (plane[f, 1, 0], plane[f, 1, 1], plane[f, 1, 2]),
              (plane[f, 2, 0], plane[f, 2, 1], plane[f, 2, 2]))
    i0 = faces[f, 0]
    i1 = faces[f, 1]
    i2 = faces[f, 2]
    p0 = _row(eye_position, i0)
    p1 = _row(eye_position, i1)
    p2 = _row(eye_position, i2)
    n0 = _row(eye_normal, i0)
    n1 = _row(eye_normal, i1)
    n2 = _row(eye_normal, i2)
    # int64, as the batch's object and kernel are: an int32 would compile _flush's callees a second time
    o = np.int64(frame.geometry.face_object[f])
    kernel = np.int64(frame.materials.kernel[o])
    back = np.int64(setup.face_back[f])
    sign = -1.0 if back else 1.0
    flat = IS_FACE_LIT[kernel]
    face_normal = centroid = (0.0, 0.0, 0.0)
    if flat:
        face_normal = _face_normal(p0, p1, p2, sign)
        third = 1.0 / 3.0
        centroid = _blend((third, third, third), p0, p1, p2)
    return Face(f, o, kernel, back, sign, (i0, i1, i2), planes, (p0, p1, p2), (n0, n1, n2), flat, face_normal,
                centroid)


@njit(cache=True, inline="always", error_model="numpy")
def _weight(seg, buffers, x):
    """The share of pixel x's samples the segment's face counts for."""
    return buffers.share[x] if seg.centre else buffers.segment_weight[seg.k]


@njit(cache=True, inline="always", error_model="numpy")
def _gather_plain(n, x, stop, face, seg, work, frame):
    """Pixels x .. stop - 1 into the batch from entry n on: point, normal, column, weight; and the depth
    and id AOVs of a centre run. The common case (lit per face or pixel, one material colour, no shadow
    lookups): apart and free of other branches, so that it vectorises."""
    batch, buffers, outputs = work.batch, work.buffers, work.outputs
    p0, p1, p2 = face.points
    for j in range(stop - x):
        _, _, _, weights, normal, point = _surface_at(x + j + 0.5, seg.cy, face.planes, face.flat, face.face_normal,
                                                      face.centroid, face.points, face.normals, face.sign)
        batch.px[n + j], batch.py[n + j], batch.pz[n + j] = point
        batch.nx[n + j], batch.ny[n + j], batch.nz[n + j] = normal
        buffers.column[n + j] = x + j
        buffers.weight[n + j] = _weight(seg, buffers, x + j)
        if seg.centre:
            put_aovs(outputs, seg.y, x + j, _depth(weights, p0, p1, p2, frame.near, frame.far), face.o, face.f)


@njit(cache=True, inline="always", error_model="numpy")
def _corner_values(face, frame, vertices):
    """The corner values a general gather interpolates: (u, v) when textured; the vertex colours, or a
    vertex-lit kernel's lit k_a, k_d part (a modulated one's times the colours) and its k_s part; a
    flat kernel's the centroid's, the mean of the three. Returns (textured, u_k, v_k, c_r, c_g, c_b, s_r,
    s_g, s_b), each a 3-tuple over the corners."""
    i0, i1, i2 = face.corners
    o, back, kernel = face.o, face.back, face.kernel
    uv, colors, lit, lit_specular = frame.geometry.uv, frame.geometry.colors, vertices.lit, vertices.lit_specular
    modulated, vertex_lit = IS_MODULATED[kernel], IS_VERTEX_LIT[kernel]
    textured = (modulated or IS_PBR[kernel]) and frame.materials.sampled[o]
    u_k = v_k = c_r = c_g = c_b = s_r = s_g = s_b = (0.0, 0.0, 0.0)
    if textured:
        u_k = (uv[i0, 0], uv[i1, 0], uv[i2, 0])
        v_k = (uv[i0, 1], uv[i1, 1], uv[i2, 1])
    if vertex_lit:
        c_r = (lit[i0, back, 0], lit[i1, back, 0], lit[i2, back, 0])
        c_g = (lit[i0, back, 1], lit[i1, back, 1], lit[i2, back, 1])
        c_b = (lit[i0, back, 2], lit[i1, back, 2], lit[i2, back, 2])
        if modulated:
            s_r = (lit_specular[i0, back, 0], lit_specular[i1, back, 0], lit_specular[i2, back, 0])
            s_g = (lit_specular[i0, back, 1], lit_specular[i1, back, 1], lit_specular[i2, back, 1])
            s_b = (lit_specular[i0, back, 2], lit_specular[i1, back, 2], lit_specular[i2, back, 2])
    elif colors.shape[0] > 0:
        c_r = (colors[i0, 0], colors[i1, 0], colors[i2, 0])
        c_g = (colors[i0, 1], colors[i1, 1], colors[i2, 1])
        c_b = (colors[i0, 2], colors[i1, 2], colors[i2, 2])
    else:
        c_r = c_g = c_b = (1.0, 1.0, 1.0)
    if face.flat and modulated:
        third = 1.0 / 3.0
        mean_r = third * (c_r[0] + c_r[1] + c_r[2])
        mean_g = third * (c_g[0] + c_g[1] + c_g[2])
        mean_b = third * (c_b[0] + c_b[1] + c_b[2])
        c_r, c_g, c_b = (mean_r, mean_r, mean_r), (mean_g, mean_g, mean_g), (mean_b, mean_b, mean_b)
    return textured, u_k, v_k, c_r, c_g, c_b, s_r, s_g, s_b


@njit(cache=True, inline="always", error_model="numpy")
def _gather(n, x, stop, face, values, seg, work, frame, vertices, shadows):
    """As _gather_plain, with what the other batched kernels need besides: the shadow lookups' point and
    normal (and a vertex-lit kernel's terms of each shadow-casting light), the interpolated corner
    `values` (_corner_values) and the texture coordinates with their screen-space derivatives."""
    batch, surface, buffers, outputs = work.batch, work.surface, work.buffers, work.outputs
    textured, u_k, v_k, c_r, c_g, c_b, s_r, s_g, s_b = values
    i0, i1, i2 = face.corners
    p0, p1, p2 = face.points
    back = face.back
    vertex_lit, modulated = IS_VERTEX_LIT[face.kernel], IS_MODULATED[face.kernel]
    lit_shadow, lit_shadow_specular = vertices.lit_shadow, vertices.lit_shadow_specular
    shadow_lights = frame.shadows.first.shape[0]
    for j in range(stop - x):
        r0, r1, r2, weights, normal, point = _surface_at(x + j + 0.5, seg.cy, face.planes, face.flat,
                                                         face.face_normal, face.centroid, face.points,
                                                         face.normals, face.sign)
        batch.px[n + j], batch.py[n + j], batch.pz[n + j] = point
        batch.nx[n + j], batch.ny[n + j], batch.nz[n + j] = normal
        buffers.column[n + j] = x + j
        buffers.weight[n + j] = _weight(seg, buffers, x + j)
        if shadows is not None and shadow_lights > 0:
            # the shadow lookups at the pixel's own surface point, whatever it is lit at
            surface.qx[n + j], surface.qy[n + j], surface.qz[n + j] = _blend(weights, p0, p1, p2) if face.flat \
                else point
            surface.qnx[n + j], surface.qny[n + j], surface.qnz[n + j] = normal
            if vertex_lit:
                for sh in range(shadow_lights):
                    for channel in range(3):
                        surface.shadowed[sh, n + j, channel] = _blend_one(
                            weights, lit_shadow[i0, back, sh, channel], lit_shadow[i1, back, sh, channel],
                            lit_shadow[i2, back, sh, channel])
                        surface.shadowed_specular[sh, n + j, channel] = _blend_one(
                            weights, lit_shadow_specular[i0, back, sh, channel],
                            lit_shadow_specular[i1, back, sh, channel],
                            lit_shadow_specular[i2, back, sh, channel]) if modulated else 0.0
        if modulated or vertex_lit or IS_PBR[face.kernel]:
            surface.cr[n + j], surface.cg[n + j], surface.cb[n + j] = _blend(
                weights, (c_r[0], c_g[0], c_b[0]), (c_r[1], c_g[1], c_b[1]), (c_r[2], c_g[2], c_b[2]))
            surface.sr[n + j], surface.sg[n + j], surface.sb[n + j] = _blend(
                weights, (s_r[0], s_g[0], s_b[0]), (s_r[1], s_g[1], s_b[1]), (s_r[2], s_g[2], s_b[2]))
        if textured:
            inverse = 1.0 / (r0 + r1 + r2)
            inverse = inverse if abs(inverse) < math.inf else 0.0
            u = weights[0] * u_k[0] + weights[1] * u_k[1] + weights[2] * u_k[2]
            v = weights[0] * v_k[0] + weights[1] * v_k[1] + weights[2] * v_k[2]
            surface.u[n + j] = u
            surface.v[n + j] = v
            surface.du_dx[n + j] = _derivative(face.planes, 0, u_k, u, inverse)
            surface.dv_dx[n + j] = _derivative(face.planes, 0, v_k, v, inverse)
            surface.du_dy[n + j] = _derivative(face.planes, 1, u_k, u, inverse)
            surface.dv_dy[n + j] = _derivative(face.planes, 1, v_k, v, inverse)
        if seg.centre:
            put_aovs(outputs, seg.y, x + j, _depth(weights, p0, p1, p2, frame.near, frame.far), face.o, face.f)


@njit(cache=True, error_model="numpy", _nrt=False, no_cpython_wrapper=True, no_cfunc_wrapper=True)
def _flush(n, kernel, o, work, frame, y, shadows, modulation, samples):
    """Colour the batch's n pixels (object o's, drawn by `kernel`) and write them into row y; returns 0,
    the batch's new length."""
    if n > 0:  # (kernel and o are -1 before a row's first batch)
        buffers = work.buffers
        _batch_colour(n, work.batch, work.surface, kernel, o, frame, shadows, modulation)
        add_batch(n, work.batch, buffers.column, buffers.weight, buffers.rgb,
                  samples is None or buffers.vis.shape[0] == 1, work.outputs, y, frame.srgb)
    return np.int64(0)


@njit(cache=True, inline="always", error_model="numpy")
def _batched_run(n, face, seg, work, frame, vertices, plain, shadows, modulation, samples):
    """The segment's pixels gathered into the batch, which is coloured and written whenever it fills;
    returns the batch's length after them. plain: the common case's branch-free gather, the only one a
    frame without shadows or modulated kernels compiles."""
    values = (False, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0),
              (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    if (shadows is not None or modulation is not None) and not plain:
        values = _corner_values(face, frame, vertices)
    want_normals = work.outputs.normals.size > 0
    x = seg.start
    while x < seg.end:
        if n == BATCH:
            n = _flush(n, face.kernel, face.o, work, frame, seg.y, shadows, modulation, samples)
        stop = min(seg.end, x + BATCH - n)
        if (shadows is not None or modulation is not None) and not plain:
            _gather(n, x, stop, face, values, seg, work, frame, vertices, shadows)
        else:
            _gather_plain(n, x, stop, face, seg, work, frame)
        if seg.centre and want_normals:
            put_normals(work.outputs.normals, seg.y, x, stop - x, work.batch, n)
        n += stop - x
        x = stop
    return n


@njit(cache=True, error_model="numpy", _nrt=False, no_cpython_wrapper=True, no_cfunc_wrapper=True)
def _pixel_run(face, seg, work, frame, vertices, samples):
    """The segment's pixels coloured one by one (_pixel_colour) and written."""
    buffers, outputs = work.buffers, work.outputs
    (a0, a1, a2), (b0, b1, b2), (c0, c1, c2) = face.planes
    n0, n1, n2 = face.normals
    p0, p1, p2 = face.points
    want_normals = outputs.normals.size > 0
    smooth = want_normals or _uses_normal(face.kernel)
    single = buffers.vis.shape[0] == 1
    y, cy = seg.y, seg.cy
    for x in range(seg.start, seg.end):
        cx = x + 0.5
        weights = _weights(a0 * cx + a1 * cy + a2, b0 * cx + b1 * cy + b2, c0 * cx + c1 * cy + c2)
        normal = _smooth_normal(weights, n0, n1, n2, face.sign) if smooth else face.face_normal
        if seg.centre:
            put_aovs(outputs, y, x, _depth(weights, p0, p1, p2, frame.near, frame.far), face.o, face.f)
            if want_normals:
                outputs.normals[y, x, 0] = normal[0]
                outputs.normals[y, x, 1] = normal[1]
                outputs.normals[y, x, 2] = normal[2]
        r, g, b = _pixel_colour(face, weights, normal, x, seg.ty, frame, vertices, buffers)
        if samples is None or single:
            put_pixel(outputs.rgba, y, x, r, g, b, frame.srgb)
            continue
        w = _weight(seg, buffers, x)
        buffers.rgb[x, 0] += w * clamp01(r)
        buffers.rgb[x, 1] += w * clamp01(g)
        buffers.rgb[x, 2] += w * clamp01(b)


# ---------------------------------------------------------------- the kernels' formulas

@njit(cache=True, inline="always", error_model="numpy")
def _uses_normal(kernel):
    """Whether a kernel coloured pixel by pixel reads the interpolated normal."""
    return kernel == NORMALS


@njit(cache=True, inline="always", error_model="numpy")
def _pixel_colour(face, weights, normal, x, ty, frame, vertices, buffers):
    """The linear colour of a kernel coloured pixel by pixel at pixel x of row ty of the band."""
    kernel, o = face.kernel, face.o
    if IS_VERTEX_LIT[kernel]:  # gouraud: the vertex stage's colours, interpolated
        lit, back = vertices.lit, face.back
        i0, i1, i2 = face.corners
        return _blend(weights, (lit[i0, back, 0], lit[i0, back, 1], lit[i0, back, 2]),
                      (lit[i1, back, 0], lit[i1, back, 1], lit[i1, back, 2]),
                      (lit[i2, back, 0], lit[i2, back, 1], lit[i2, back, 2]))
    if kernel == UNLIT:
        diffuse = frame.materials.diffuse
        return diffuse[o, 0], diffuse[o, 1], diffuse[o, 2]
    if kernel == NORMALS:
        return 0.5 * normal[0] + 0.5, 0.5 * normal[1] + 0.5, 0.5 * normal[2] + 0.5
    # DEPTH: no other id is ever packed (Scene.pack_frame takes ids from the table). The window depth
    # where the face was drawn: at the centre, or at its first sample
    layer = 0
    while buffers.vis[layer, ty, x] != face.f:
        layer += 1
    depth = buffers.zbuf[layer, ty, x]
    return depth, depth, depth


@njit(cache=True, error_model="numpy", _nrt=False, no_cpython_wrapper=True, no_cfunc_wrapper=True)
def _batch_colour(n, batch, surface, kernel, o, frame, shadows, modulation):
    """Colour the batch's n pixels of object o, drawn by `kernel`: into batch.r, g, b (linear)."""
    materials = frame.materials
    modulated, pixel_lit, vertex_lit = IS_MODULATED[kernel], IS_PIXEL_LIT[kernel], IS_VERTEX_LIT[kernel]
    shadow_lights = frame.shadows.first.shape[0]
    if shadows is not None and shadow_lights > 0 and n > 0:
        shadow_batch(n, (surface.qx, surface.qy, surface.qz), (surface.qnx, surface.qny, surface.qnz),
                     frame.shadows, batch.visibility)
    if modulation is not None and IS_PBR[kernel]:  # (a frame with one has `modulation`)
        _pbr_colour(n, batch, surface, o, frame)
        return
    if pixel_lit:
        light_batch(n, batch, o, materials, frame.lights, modulated, ALL_LIGHTS)
    # a vertex-lit kernel is batched only under a shadow-casting light or when modulated
    if (shadows is not None or modulation is not None) and vertex_lit:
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
        if not modulated:  # gouraud
            for j in range(n):
                batch.r[j] = surface.cr[j]
                batch.g[j] = surface.cg[j]
                batch.b[j] = surface.cb[j]
    if modulation is None or not modulated:  # flat, phong: light_batch's colour as it is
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


@njit(cache=True, inline="always", error_model="numpy")
def _fill(n, values, value):
    for j in range(n):
        values[j] = value


@njit(cache=True, inline="always", error_model="numpy")
def _sample_or_ones(n, textures, texture, surface, decode, t_r, t_g, t_b):
    """The batch's texels of `texture` (decoded by `decode`) into t_r, t_g, t_b, or ones for none (-1)."""
    if texture >= 0:
        sample_batch(n, textures, texture, surface, decode, t_r, t_g, t_b)
    else:
        _fill(n, t_r, 1.0)
        _fill(n, t_g, 1.0)
        _fill(n, t_b, 1.0)


@njit(cache=True, error_model="numpy", _nrt=False, no_cpython_wrapper=True, no_cfunc_wrapper=True)
def _pbr_colour(n, batch, surface, o, frame):
    """A PBRMaterial's batch: its factors times its maps (and the base colour times the vertex colour)
    at each pixel into surface.pbr, then lit by lighting.pbr_batch into batch.r, g, b (linear)."""
    materials, textures, pbr = frame.materials, frame.textures, surface.pbr
    t_r, t_g, t_b = surface.tr, surface.tg, surface.tb
    srgb, unorm = frame.pbr_decode[0], frame.pbr_decode[1]
    _sample_or_ones(n, textures, materials.texture[o], surface, srgb, t_r, t_g, t_b)
    k_r, k_g, k_b = materials.base_color[o, 0], materials.base_color[o, 1], materials.base_color[o, 2]
    for j in range(n):
        pbr.base_r[j] = F32(k_r * surface.cr[j] * t_r[j])
        pbr.base_g[j] = F32(k_g * surface.cg[j] * t_g[j])
        pbr.base_b[j] = F32(k_b * surface.cb[j] * t_b[j])
    metallic, roughness = materials.metallic[o], materials.roughness[o]
    texture = materials.metallic_roughness_texture[o]
    if texture >= 0:  # roughness in G, metallic in B
        sample_batch(n, textures, texture, surface, unorm, t_r, t_g, t_b)
        for j in range(n):
            pbr.roughness[j] = F32(roughness * t_g[j])
            pbr.metallic[j] = F32(metallic * t_b[j])
    else:
        _fill(n, pbr.roughness, F32(roughness))
        _fill(n, pbr.metallic, F32(metallic))
    texture = materials.occlusion_texture[o]
    if texture >= 0:  # in R: 1 + strength (texel - 1)
        strength = materials.occlusion_strength[o]
        sample_batch(n, textures, texture, surface, unorm, t_r, t_g, t_b)
        for j in range(n):
            pbr.occlusion[j] = F32(1.0 + strength * (t_r[j] - 1.0))
    else:
        _fill(n, pbr.occlusion, F32(1.0))
    e_r, e_g, e_b = materials.emissive[o, 0], materials.emissive[o, 1], materials.emissive[o, 2]
    _sample_or_ones(n, textures, materials.emissive_texture[o], surface, srgb, t_r, t_g, t_b)
    for j in range(n):
        pbr.emit_r[j] = F32(e_r * t_r[j])
        pbr.emit_g[j] = F32(e_g * t_g[j])
        pbr.emit_b[j] = F32(e_b * t_b[j])
    pbr_batch(n, batch, pbr, o, materials, frame.lights)


# ---------------------------------------------------------------- a band

# _nrt=False: the band shader borrows every array from its caller and allocates none, so it needs no
# reference counting; with it, each array read out of a named tuple in a pixel loop took and dropped a
# reference, 4-5x the frame's time (tests/test_codegen.py keeps them out). Numba's own kernels do the same.
@njit(cache=True, error_model="numpy", _nrt=False, no_cpython_wrapper=True, no_cfunc_wrapper=True)
def _shade_band(band, buffers, batch, surface, frame, vertices, setup, outputs, shadows, modulation, samples):
    """Shade band `band` from its rasterized buffers into `outputs`, row by row.

    shadows, modulation, samples: a Features, each True when the frame
    has it, else None; Numba prunes the code of a None one, which a frame
    without it then does not compile.

    Rows are written left to right across the image, as memory is laid out
    (tile by tile, the same writes took three times as long here). The face's
    data is read once a segment (_face); pixels of one object that are
    batched are coloured together, up to BATCH at a time within a row.
    """
    work = Work(buffers, batch, surface, outputs)
    height = outputs.depth.shape[0]
    y0 = band * TILE
    srgb = frame.srgb
    shadow_lights = frame.shadows.first.shape[0]
    fill = np.uint32(0) if frame.straight else pack(encoded(frame.background[0], srgb),
                                                    encoded(frame.background[1], srgb),
                                                    encoded(frame.background[2], srgb), np.uint32(0))
    for ty in range(min(TILE, height - y0)):
        y = y0 + ty
        segments = row_segments(ty, buffers, frame.background, frame.straight, outputs, y, fill, samples)
        # not plain 0 and -1: a literal reaching light_batch would compile it a second time for that constant
        n = np.int64(0)
        batch_object = np.int64(-1)
        batch_kernel = np.int64(-1)
        for k in range(segments):
            start, end, f = buffers.segment[k, 0], buffers.segment[k, 1], buffers.segment[k, 2]
            seg = Segment(start, end, k, buffers.segment_weight[k] < 0.0, y, ty, y + 0.5)
            face = _face(f, frame, vertices, setup)
            kernel = face.kernel
            pixel_lit, modulated = IS_PIXEL_LIT[kernel], IS_MODULATED[kernel]
            # a Gouraud object under a shadow-casting light is batched too: its visibility is looked up there
            if pixel_lit or (modulation is not None and modulated) or (
                    shadows is not None and IS_VERTEX_LIT[kernel] and shadow_lights > 0):
                if face.o != batch_object:
                    n = _flush(n, batch_kernel, batch_object, work, frame, y, shadows, modulation, samples)
                    batch_object = face.o
                    batch_kernel = kernel
                plain = pixel_lit and not modulated and not IS_PBR[kernel] and shadow_lights == 0
                n = _batched_run(n, face, seg, work, frame, vertices, plain, shadows, modulation, samples)
            else:
                _pixel_run(face, seg, work, frame, vertices, samples)
        _flush(n, batch_kernel, batch_object, work, frame, y, shadows, modulation, samples)
        if samples is not None and buffers.vis.shape[0] > 1:
            write_row(buffers, frame, outputs, y)
