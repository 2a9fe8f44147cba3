"""Shading: the lighting contract and the shading-kernel table.

The lighting contract (all vectors unit length, in eye space, the eye at the
origin): for a point P with normal n, v = normalize(-P), and each light
  directional (w = 0): l = normalize(xyz), f = 1
  point (w = 1):       l = normalize(xyz - P), d = |xyz - P|, f = min(1, 1 / (a + b d + c d^2))
  blinn-phong: s = max(n.h, 0)^shininess with h = normalize(l + v)
  phong:       s = max(r.v, 0)^shininess with r = 2 (l.n) n - l
  s = 0 where l.n < 0
  colour = sum over lights of k_a I_a + f (k_d I_d max(l.n, 0) + k_s I_s s), per RGB channel.

The kernel table: a material's `shading` names a kernel; `KERNELS` maps the
name to an integer id. A kernel is one of three kinds:
  VERTEX_LIT  the vertex stage lights each vertex (gouraud); _shade_pixel interpolates
  PIXEL_LIT   _surface gives the point and normal each pixel is lit at (flat, phong)
  otherwise   _shade_pixel returns the colour directly (unlit, normals, depth)
A new material is a kernel id in `KERNELS`, its kind, and its branch in
_surface or _shade_pixel.

Arrays read here (layouts in scene.py): materials (O, 10), lights (L, 16),
ambient (O, 3), products (O, L, 6); eye-space positions and normals (V, 3) and
per-vertex colours (V, 6: front rgb, back rgb) from the vertex stage.
"""

import math

import numpy as np
from llvmlite import ir
from numba import njit, prange, types
from numba.extending import intrinsic

from .binning import TILE, TILE_SHIFT

SQRT2 = math.sqrt(2.0)
LN2 = math.log(2.0)
# Rows shaded per parallel work item (a divisor of TILE); each item owns its scratch batch
ROW_BLOCK = 8

# Reflection models
BLINN_PHONG, PHONG_MODEL = 0, 1
MODELS = {"blinn-phong": BLINN_PHONG, "phong": PHONG_MODEL}

# The shading-kernel table: name -> id
FLAT, GOURAUD, PHONG, UNLIT, NORMALS, DEPTH = range(6)
KERNELS = {"flat": FLAT, "gouraud": GOURAUD, "phong": PHONG, "unlit": UNLIT, "normals": NORMALS, "depth": DEPTH}
# Kernels whose lighting is evaluated per vertex in the vertex stage
VERTEX_LIT = (GOURAUD,)
# Kernels whose lighting is evaluated per pixel: _surface gives the point and normal to light
PIXEL_LIT = (FLAT, PHONG)


def kernel_id(shading):
    return KERNELS[shading]


def model_id(model):
    return MODELS[model]


@njit(cache=True, inline="always", error_model="numpy")
def _normalize(x, y, z):
    length = math.sqrt(x * x + y * y + z * z)
    if length > 0.0:
        inverse = 1.0 / length
        return x * inverse, y * inverse, z * inverse
    return 0.0, 0.0, 0.0


@intrinsic
def _bits(typingctx, x):
    """The IEEE-754 bits of a float64, as an int64 (a bitcast, which vectorises)."""
    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.IntType(64))
    return types.int64(types.float64), codegen


@intrinsic
def _from_bits(typingctx, x):
    """The float64 whose IEEE-754 bits are the int64 x."""
    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.DoubleType())
    return types.float64(types.int64), codegen


@njit(cache=True, inline="always", error_model="numpy")
def _pow01(base, exponent):
    """base ** exponent for 0 < base <= 1 and exponent > 0, as exp2(exponent * log2(base)).

    Branch-free so that the pixel loops vectorise (libm's pow does not); the
    relative error is below 1e-7, far under the 1/255 of an 8-bit colour.
    """
    x = max(base, 1e-300)
    bits = _bits(x)
    e = ((bits >> 52) & 0x7FF) - 1023
    m = _from_bits((bits & 0x000FFFFFFFFFFFFF) | 0x3FF0000000000000)
    # log of the mantissa, taken on [sqrt(1/2), sqrt(2)) where the atanh series converges fast
    big = m > SQRT2
    m = m * 0.5 if big else m
    e = e + 1 if big else e
    t = (m - 1.0) / (m + 1.0)
    t2 = t * t
    ln_m = 2.0 * t * (1.0 + t2 * (1.0 / 3.0 + t2 * (1.0 / 5.0 + t2 * (1.0 / 7.0 + t2 * (1.0 / 9.0 + t2 / 11.0)))))
    y = max(exponent * (e + ln_m / LN2), -1020.0)
    k = math.floor(y + 0.5)
    z = (y - k) * LN2
    p = 1.0 + z * (1.0 + z * (1.0 / 2.0 + z * (1.0 / 6.0 + z * (1.0 / 24.0 + z * (1.0 / 120.0 + z * (
        1.0 / 720.0 + z * (1.0 / 5040.0 + z * (1.0 / 40320.0 + z / 362880.0))))))))
    return p * _from_bits((np.int64(k) + 1023) << 52)


@njit(cache=True, inline="always", error_model="numpy")
def _light_terms(px, py, pz, nx, ny, nz, vx, vy, vz, lights, i, model, shininess):
    """Light i's (f max(l.n, 0), f s) at eye-space point P with unit normal n and view vector v.

    Lights come packed as in scene.py: a directional light's xyz already unit length.
    """
    f = 1.0
    if lights[i, 3] == 0.0:
        lx = lights[i, 0]
        ly = lights[i, 1]
        lz = lights[i, 2]
    else:
        dx = lights[i, 0] - px
        dy = lights[i, 1] - py
        dz = lights[i, 2] - pz
        d = math.sqrt(dx * dx + dy * dy + dz * dz)
        lx, ly, lz = _normalize(dx, dy, dz)
        f = min(1.0, 1.0 / (lights[i, 13] + lights[i, 14] * d + lights[i, 15] * d * d))
    ln = lx * nx + ly * ny + lz * nz
    if model == BLINN_PHONG:
        hx = lx + vx
        hy = ly + vy
        hz = lz + vz
        length = math.sqrt(hx * hx + hy * hy + hz * hz)
        base = (nx * hx + ny * hy + nz * hz) / length if length > 0.0 else 0.0
    else:
        base = (2.0 * ln * nx - lx) * vx + (2.0 * ln * ny - ly) * vy + (2.0 * ln * nz - lz) * vz
    s = _pow01(base, shininess) if base > 0.0 else 0.0
    if ln < 0.0:
        # no diffuse term, and the contract sets s = 0 where l.n < 0
        return 0.0, 0.0
    return f * ln, f * s


@njit(cache=True, error_model="numpy")
def _light_batch(n, px, py, pz, nx, ny, nz, o, model, shininess, lights, ambient, products, out_r, out_g, out_b):
    """The lighting contract for n pixels of object o at once: out_* receive linear r, g, b.

    px..nz (W,) hold eye-space points and unit normals. Light by light over
    contiguous 1-D arrays with one material, so that the pixel loop vectorises.
    """
    for j in range(n):
        out_r[j] = ambient[o, 0]
        out_g[j] = ambient[o, 1]
        out_b[j] = ambient[o, 2]
    for i in range(lights.shape[0]):
        kd_r = products[o, i, 0]
        kd_g = products[o, i, 1]
        kd_b = products[o, i, 2]
        ks_r = products[o, i, 3]
        ks_g = products[o, i, 4]
        ks_b = products[o, i, 5]
        for j in range(n):
            vx, vy, vz = _normalize(-px[j], -py[j], -pz[j])
            fd, fs = _light_terms(px[j], py[j], pz[j], nx[j], ny[j], nz[j], vx, vy, vz, lights, i, model, shininess)
            out_r[j] += kd_r * fd + ks_r * fs
            out_g[j] += kd_g * fd + ks_g * fs
            out_b[j] += kd_b * fd + ks_b * fs


@njit(cache=True, inline="always", error_model="numpy")
def _interpolate(values, i0, i1, i2, l0, l1, l2):
    return (l0 * values[i0, 0] + l1 * values[i1, 0] + l2 * values[i2, 0],
            l0 * values[i0, 1] + l1 * values[i1, 1] + l2 * values[i2, 1],
            l0 * values[i0, 2] + l1 * values[i1, 2] + l2 * values[i2, 2])


@njit(cache=True, inline="always", error_model="numpy")
def _facing_normal(values, i0, i1, i2, l0, l1, l2, sign):
    """The interpolated, renormalised vertex normal, flipped for a back face."""
    nx, ny, nz = _interpolate(values, i0, i1, i2, l0, l1, l2)
    nx, ny, nz = _normalize(nx, ny, nz)
    return sign * nx, sign * ny, sign * nz


@njit(cache=True, inline="always", error_model="numpy")
def _geometric_normal(eye_pos, i0, i1, i2, sign):
    """The triangle's eye-space normal: toward the viewer on its front side, flipped for a back face."""
    ax = eye_pos[i1, 0] - eye_pos[i0, 0]
    ay = eye_pos[i1, 1] - eye_pos[i0, 1]
    az = eye_pos[i1, 2] - eye_pos[i0, 2]
    bx = eye_pos[i2, 0] - eye_pos[i0, 0]
    by = eye_pos[i2, 1] - eye_pos[i0, 1]
    bz = eye_pos[i2, 2] - eye_pos[i0, 2]
    nx, ny, nz = _normalize(ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx)
    return sign * nx, sign * ny, sign * nz


@njit(cache=True, inline="always", error_model="numpy")
def _surface(kernel, eye_pos, eye_nrm, i0, i1, i2, l0, l1, l2, sign):
    """The point and normal a per-pixel-lit kernel (PIXEL_LIT) lights at this pixel."""
    if kernel == FLAT:
        # once per triangle in effect: the centroid and the geometric normal
        third = 1.0 / 3.0
        px, py, pz = _interpolate(eye_pos, i0, i1, i2, third, third, third)
        nx, ny, nz = _geometric_normal(eye_pos, i0, i1, i2, sign)
    else:
        px, py, pz = _interpolate(eye_pos, i0, i1, i2, l0, l1, l2)
        nx, ny, nz = _facing_normal(eye_nrm, i0, i1, i2, l0, l1, l2, sign)
    return px, py, pz, nx, ny, nz


@njit(cache=True, inline="always", error_model="numpy")
def _shade_pixel(kernel, materials, o, eye_pos, eye_nrm, vertex_rgb, i0, i1, i2, l0, l1, l2, back, window_depth):
    """The colour of a pixel whose kernel is not lit per pixel; returns linear (r, g, b)."""
    if kernel == GOURAUD:
        side = 3 * back
        return (l0 * vertex_rgb[i0, side] + l1 * vertex_rgb[i1, side] + l2 * vertex_rgb[i2, side],
                l0 * vertex_rgb[i0, side + 1] + l1 * vertex_rgb[i1, side + 1] + l2 * vertex_rgb[i2, side + 1],
                l0 * vertex_rgb[i0, side + 2] + l1 * vertex_rgb[i1, side + 2] + l2 * vertex_rgb[i2, side + 2])
    if kernel == UNLIT:
        return materials[o, 3], materials[o, 4], materials[o, 5]
    if kernel == NORMALS:
        nx, ny, nz = _facing_normal(eye_nrm, i0, i1, i2, l0, l1, l2, -1.0 if back else 1.0)
        return 0.5 * nx + 0.5, 0.5 * ny + 0.5, 0.5 * nz + 0.5
    return window_depth, window_depth, window_depth


@njit(cache=True, inline="always", error_model="numpy")
def _unorm8(value):
    """round(255 * clamp(value, 0, 1)) as an integer."""
    if value <= 0.0:
        return 0
    if value >= 1.0:
        return 255
    return int(value * 255.0 + 0.5)


@njit(cache=True, error_model="numpy")
def _flush(n, columns, y, px, py, pz, nx, ny, nz, o, object_modes, materials, lights, ambient, products,
           out_r, out_g, out_b, color):
    """Light a batch of n pixels of object o in row y and write their colours."""
    if n == 0:
        return
    _light_batch(n, px, py, pz, nx, ny, nz, o, object_modes[o, 1], materials[o, 9], lights, ambient, products,
                 out_r, out_g, out_b)
    for j in range(n):
        x = columns[j]
        color[y, x, 0] = _unorm8(out_r[j])
        color[y, x, 1] = _unorm8(out_g[j])
        color[y, x, 2] = _unorm8(out_b[j])


@njit(cache=True, parallel=True, error_model="numpy")
def _shade_pass(bin_start, vis, zbuf, faces, face_object, face_back, face_bary, object_modes, materials, lights,
                ambient, products, eye_pos, eye_nrm, vertex_rgb, background, color, depth, object_id, normals,
                want_normals):
    """Shade every pixel once from the visibility buffer.

    vis (H, W) int32 face ids (-1: background) and zbuf (H, W) float32 from the
    tile rasterizer; face_bary (F, 9) from clip.py. Writes color (H, W, 3) uint8
    (round(255 clamp(c, 0, 1))), depth (H, W) float32 (eye-space distance along
    the view axis, 0 for background), object_id (H, W) int32 (-1 for
    background) and, when want_normals, normals (H, W, 3) float32 (eye-space,
    zero for background).

    Work goes by blocks of ROW_BLOCK rows. A row's span in a tile no triangle
    was binned to (binning.py) is background throughout: the rasterizer did not
    even clear it. Elsewhere each pixel is resolved in turn; consecutive pixels
    of one object whose kernel is lit per pixel are gathered into a batch and
    lit together.
    """
    height, width = vis.shape
    tiles_x = (width + TILE - 1) >> TILE_SHIFT
    bg0 = _unorm8(background[0])
    bg1 = _unorm8(background[1])
    bg2 = _unorm8(background[2])
    for block in prange((height + ROW_BLOCK - 1) // ROW_BLOCK):
        px = np.empty(width)
        py = np.empty(width)
        pz = np.empty(width)
        nxs = np.empty(width)
        nys = np.empty(width)
        nzs = np.empty(width)
        out_r = np.empty(width)
        out_g = np.empty(width)
        out_b = np.empty(width)
        columns = np.empty(width, dtype=np.int64)
        for y in range(block * ROW_BLOCK, min(height, (block + 1) * ROW_BLOCK)):
            cy = y + 0.5
            n = 0
            batch_object = -1
            tile_row = (y >> TILE_SHIFT) * tiles_x
            for x in range(width):
                t = tile_row + (x >> TILE_SHIFT)
                f = -1 if bin_start[t] == bin_start[t + 1] else vis[y, x]
                if f < 0:
                    color[y, x, 0] = bg0
                    color[y, x, 1] = bg1
                    color[y, x, 2] = bg2
                    depth[y, x] = 0.0
                    object_id[y, x] = -1
                    if want_normals:
                        normals[y, x, 0] = 0.0
                        normals[y, x, 1] = 0.0
                        normals[y, x, 2] = 0.0
                    continue
                cx = x + 0.5
                r0 = face_bary[f, 0] * cx + face_bary[f, 1] * cy + face_bary[f, 2]
                r1 = face_bary[f, 3] * cx + face_bary[f, 4] * cy + face_bary[f, 5]
                r2 = face_bary[f, 6] * cx + face_bary[f, 7] * cy + face_bary[f, 8]
                inverse = 1.0 / (r0 + r1 + r2)
                if abs(inverse) < math.inf:
                    l0 = r0 * inverse
                    l1 = r1 * inverse
                    l2 = r2 * inverse
                else:
                    # a face degenerate in 3-D (collinear corners) that snapping still gave a
                    # pixel has no barycentrics: it is shaded at its centroid
                    l0 = l1 = l2 = 1.0 / 3.0
                i0 = faces[f, 0]
                i1 = faces[f, 1]
                i2 = faces[f, 2]
                o = face_object[f]
                kernel = object_modes[o, 0]
                back = np.int64(face_back[f])
                sign = -1.0 if back else 1.0
                depth[y, x] = -(l0 * eye_pos[i0, 2] + l1 * eye_pos[i1, 2] + l2 * eye_pos[i2, 2])
                object_id[y, x] = o
                if want_normals:
                    if kernel == FLAT:
                        nx, ny, nz = _geometric_normal(eye_pos, i0, i1, i2, sign)
                    else:
                        nx, ny, nz = _facing_normal(eye_nrm, i0, i1, i2, l0, l1, l2, sign)
                    normals[y, x, 0] = nx
                    normals[y, x, 1] = ny
                    normals[y, x, 2] = nz
                pixel_lit = False
                for k in PIXEL_LIT:
                    pixel_lit = pixel_lit or kernel == k
                if not pixel_lit:
                    r, g, b = _shade_pixel(kernel, materials, o, eye_pos, eye_nrm, vertex_rgb, i0, i1, i2,
                                           l0, l1, l2, back, zbuf[y, x])
                    color[y, x, 0] = _unorm8(r)
                    color[y, x, 1] = _unorm8(g)
                    color[y, x, 2] = _unorm8(b)
                    continue
                if o != batch_object:
                    _flush(n, columns, y, px, py, pz, nxs, nys, nzs, batch_object, object_modes, materials, lights,
                           ambient, products, out_r, out_g, out_b, color)
                    n = 0
                    batch_object = o
                px[n], py[n], pz[n], nxs[n], nys[n], nzs[n] = _surface(kernel, eye_pos, eye_nrm, i0, i1, i2,
                                                                      l0, l1, l2, sign)
                columns[n] = x
                n += 1
            _flush(n, columns, y, px, py, pz, nxs, nys, nzs, batch_object, object_modes, materials, lights,
                   ambient, products, out_r, out_g, out_b, color)
