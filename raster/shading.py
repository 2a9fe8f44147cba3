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
name to an integer id and `_shade_pixel` dispatches on it. A new material is a
new kernel function, one entry in `KERNELS` and one branch in `_shade_pixel`.
Kernels that light vertices rather than pixels (gouraud) say so in
`VERTEX_LIT`, and the vertex stage evaluates the model for them.

Arrays read here (layouts in scene.py): materials (O, 10), lights (L, 16), ambient (O, 3),
products (O, L, 6),
eye-space positions and normals (V, 3), per-vertex colours (V, 6): front rgb, back rgb.
"""

import math

import numpy as np
from numba import njit, prange

# Reflection models
BLINN_PHONG, PHONG_MODEL = 0, 1
MODELS = {"blinn-phong": BLINN_PHONG, "phong": PHONG_MODEL}

# The shading-kernel table: name -> id
FLAT, GOURAUD, PHONG, UNLIT, NORMALS, DEPTH = range(6)
KERNELS = {"flat": FLAT, "gouraud": GOURAUD, "phong": PHONG, "unlit": UNLIT, "normals": NORMALS, "depth": DEPTH}
# Kernels whose lighting is evaluated per vertex in the vertex stage
VERTEX_LIT = (GOURAUD,)


def kernel_id(shading):
    return KERNELS[shading]


def model_id(model):
    return MODELS[model]


@njit(cache=True, inline="always")
def _normalize(x, y, z):
    length = math.sqrt(x * x + y * y + z * z)
    if length > 0.0:
        inverse = 1.0 / length
        return x * inverse, y * inverse, z * inverse
    return 0.0, 0.0, 0.0


@njit(cache=True, inline="always")
def _light(px, py, pz, nx, ny, nz, o, model, shininess, lights, ambient, products):
    """The lighting contract at eye-space point P with unit normal n, for object o.

    `ambient` (O, 3) holds k_a * sum of I_a, `products` (O, L, 6) k_d I_d and
    k_s I_s per light (scene.py); directional lights arrive with a unit
    direction. Returns linear (r, g, b).
    """
    vx, vy, vz = _normalize(-px, -py, -pz)
    r = ambient[o, 0]
    g = ambient[o, 1]
    b = ambient[o, 2]
    for i in range(lights.shape[0]):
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
        if ln < 0.0:
            # no diffuse term, and the contract sets s = 0 where l.n < 0
            continue
        if model == BLINN_PHONG:
            hx = lx + vx
            hy = ly + vy
            hz = lz + vz
            length = math.sqrt(hx * hx + hy * hy + hz * hz)
            base = (nx * hx + ny * hy + nz * hz) / length if length > 0.0 else 0.0
        else:
            base = (2.0 * ln * nx - lx) * vx + (2.0 * ln * ny - ly) * vy + (2.0 * ln * nz - lz) * vz
        s = math.exp(shininess * math.log(base)) if base > 0.0 else 0.0
        fd = f * ln
        fs = f * s
        r += products[o, i, 0] * fd + products[o, i, 3] * fs
        g += products[o, i, 1] * fd + products[o, i, 4] * fs
        b += products[o, i, 2] * fd + products[o, i, 5] * fs
    return r, g, b


@njit(cache=True, inline="always")
def _interpolate(values, i0, i1, i2, l0, l1, l2):
    return (l0 * values[i0, 0] + l1 * values[i1, 0] + l2 * values[i2, 0],
            l0 * values[i0, 1] + l1 * values[i1, 1] + l2 * values[i2, 1],
            l0 * values[i0, 2] + l1 * values[i1, 2] + l2 * values[i2, 2])


@njit(cache=True, inline="always")
def _facing_normal(values, i0, i1, i2, l0, l1, l2, sign):
    """The interpolated, renormalised vertex normal, flipped for a back face."""
    nx, ny, nz = _interpolate(values, i0, i1, i2, l0, l1, l2)
    nx, ny, nz = _normalize(nx, ny, nz)
    return sign * nx, sign * ny, sign * nz


@njit(cache=True, inline="always")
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


@njit(cache=True, inline="always")
def _shade_flat(eye_pos, i0, i1, i2, sign, o, model, shininess, lights, ambient, products):
    third = 1.0 / 3.0
    cx, cy, cz = _interpolate(eye_pos, i0, i1, i2, third, third, third)
    nx, ny, nz = _geometric_normal(eye_pos, i0, i1, i2, sign)
    return _light(cx, cy, cz, nx, ny, nz, o, model, shininess, lights, ambient, products)


@njit(cache=True, inline="always")
def _shade_phong(eye_pos, eye_nrm, i0, i1, i2, l0, l1, l2, sign, o, model, shininess, lights, ambient, products):
    px, py, pz = _interpolate(eye_pos, i0, i1, i2, l0, l1, l2)
    nx, ny, nz = _facing_normal(eye_nrm, i0, i1, i2, l0, l1, l2, sign)
    return _light(px, py, pz, nx, ny, nz, o, model, shininess, lights, ambient, products)


@njit(cache=True, inline="always")
def _shade_normals(eye_pos, eye_nrm, i0, i1, i2, l0, l1, l2, sign, smooth):
    if smooth:
        nx, ny, nz = _facing_normal(eye_nrm, i0, i1, i2, l0, l1, l2, sign)
    else:
        nx, ny, nz = _geometric_normal(eye_pos, i0, i1, i2, sign)
    return 0.5 * nx + 0.5, 0.5 * ny + 0.5, 0.5 * nz + 0.5


@njit(cache=True, inline="always")
def _shade_pixel(kernel, model, materials, o, lights, ambient, products, eye_pos, eye_nrm, vertex_rgb,
                 i0, i1, i2, l0, l1, l2, back, window_depth):
    """Dispatch one visible pixel to its material's kernel; returns linear (r, g, b).

    i0..i2 index the face's vertices; l0..l2 are the pixel's perspective-correct
    barycentrics; back = 1 for a back face (double-sided materials only), whose
    normals are flipped and whose vertex colours are the back-side ones.
    """
    sign = -1.0 if back else 1.0
    if kernel == PHONG:
        return _shade_phong(eye_pos, eye_nrm, i0, i1, i2, l0, l1, l2, sign, o, model, materials[o, 9], lights,
                            ambient, products)
    if kernel == GOURAUD:
        side = 3 * back
        return (l0 * vertex_rgb[i0, side] + l1 * vertex_rgb[i1, side] + l2 * vertex_rgb[i2, side],
                l0 * vertex_rgb[i0, side + 1] + l1 * vertex_rgb[i1, side + 1] + l2 * vertex_rgb[i2, side + 1],
                l0 * vertex_rgb[i0, side + 2] + l1 * vertex_rgb[i1, side + 2] + l2 * vertex_rgb[i2, side + 2])
    if kernel == FLAT:
        return _shade_flat(eye_pos, i0, i1, i2, sign, o, model, materials[o, 9], lights, ambient, products)
    if kernel == UNLIT:
        return materials[o, 3], materials[o, 4], materials[o, 5]
    if kernel == NORMALS:
        return _shade_normals(eye_pos, eye_nrm, i0, i1, i2, l0, l1, l2, sign, True)
    return window_depth, window_depth, window_depth


@njit(cache=True, inline="always")
def _unorm8(value):
    """round(255 * clamp(value, 0, 1)) as an integer."""
    if value <= 0.0:
        return 0
    if value >= 1.0:
        return 255
    return int(value * 255.0 + 0.5)


@njit(cache=True, parallel=True)
def _shade_pass(vis, zbuf, faces, face_object, face_back, face_bary, object_modes, materials, lights, ambient,
                products,
                eye_pos, eye_nrm, vertex_rgb, background, color, depth, object_id, normals, want_normals):
    """Shade every pixel once from the visibility buffer.

    vis (H, W) int32 face ids (-1: background) and zbuf (H, W) float32 from the
    tile rasterizer; face_bary (F, 9) from clip.py. Writes color (H, W, 3) uint8
    (round(255 clamp(c, 0, 1))), depth (H, W) float32 (eye-space distance along
    the view axis, 0 for background), object_id (H, W) int32 (-1 for
    background) and, when want_normals, normals (H, W, 3) float32 (eye-space,
    zero for background).
    """
    height, width = vis.shape
    bg0 = _unorm8(background[0])
    bg1 = _unorm8(background[1])
    bg2 = _unorm8(background[2])
    for y in prange(height):
        cy = y + 0.5
        for x in range(width):
            f = vis[y, x]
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
            total = r0 + r1 + r2
            l0 = r0 / total
            l1 = r1 / total
            l2 = r2 / total
            i0 = faces[f, 0]
            i1 = faces[f, 1]
            i2 = faces[f, 2]
            o = face_object[f]
            back = np.int64(face_back[f])
            r, g, b = _shade_pixel(object_modes[o, 0], object_modes[o, 1], materials, o, lights, ambient, products, eye_pos, eye_nrm,
                                   vertex_rgb, i0, i1, i2, l0, l1, l2, back, zbuf[y, x])
            color[y, x, 0] = _unorm8(r)
            color[y, x, 1] = _unorm8(g)
            color[y, x, 2] = _unorm8(b)
            depth[y, x] = -(l0 * eye_pos[i0, 2] + l1 * eye_pos[i1, 2] + l2 * eye_pos[i2, 2])
            object_id[y, x] = o
            if want_normals:
                if object_modes[o, 0] == FLAT:
                    nx, ny, nz = _geometric_normal(eye_pos, i0, i1, i2, -1.0 if back else 1.0)
                else:
                    nx, ny, nz = _facing_normal(eye_nrm, i0, i1, i2, l0, l1, l2, -1.0 if back else 1.0)
                normals[y, x, 0] = nx
                normals[y, x, 1] = ny
                normals[y, x, 2] = nz
