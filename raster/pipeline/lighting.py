"""Lighting: the lighting contract, its light kinds and reflection models, compiled.

The contract (all vectors unit length, in eye space, the eye at the origin):
for a point P with normal n, v = normalize(-P), and each light
  directional: l = its direction (packed unit length), f = 1
  point:       l = normalize(position - P), d = |position - P|, f = min(1, 1 / (a + b d + c d^2))
  blinn-phong: s = max(n.h, 0)^shininess with h = normalize(l + v)
  phong:       s = max(r.v, 0)^shininess with r = 2 (l.n) n - l
  s = 0 where l.n < 0
  colour = sum over lights of k_a I_a + f (k_d I_d max(l.n, 0) + k_s I_s s), per RGB channel.

Inputs are the per-frame data of layout.py: the Lights, and the Materials with
their per-object products lit_ambient, lit_diffuse and lit_specular. The vertex
stage lights vertices and the shading stage pixels with the same `light_batch`.

A light kind is an id in its table below and a reflection model a row of
kernels.REFLECTION_MODELS; each is a branch in `light_terms`.
"""

import math
from typing import NamedTuple

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic

from .kernels import BLINN_PHONG_MODEL

# Light kinds: name -> id
DIRECTIONAL, POINT = range(2)
LIGHT_KINDS = {"directional": DIRECTIONAL, "point": POINT}


SQRT2 = math.sqrt(2.0)
LN2 = math.log(2.0)


@njit(cache=True, inline="always", error_model="numpy")
def normalize(x, y, z):
    """(x, y, z) scaled to unit length; the zero vector stays zero."""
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
def pow01(base, exponent):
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
def light_terms(point, normal, view, kind, light, attenuation, model, shininess):
    """One light's (f max(l.n, 0), f s) at an eye-space point with a unit normal and view vector.

    All 3-tuples of floats: a light of `kind` at `light` (a point light's
    position, a directional light's unit direction) with (a, b, c) attenuation.
    """
    px, py, pz = point
    nx, ny, nz = normal
    vx, vy, vz = view
    f = 1.0
    if kind == DIRECTIONAL:
        lx, ly, lz = light
    else:  # POINT
        dx = light[0] - px
        dy = light[1] - py
        dz = light[2] - pz
        d = math.sqrt(dx * dx + dy * dy + dz * dz)
        lx, ly, lz = normalize(dx, dy, dz)
        a, b, c = attenuation
        f = min(1.0, 1.0 / (a + b * d + c * d * d))
    ln = lx * nx + ly * ny + lz * nz
    if model == BLINN_PHONG_MODEL:
        hx = lx + vx
        hy = ly + vy
        hz = lz + vz
        length = math.sqrt(hx * hx + hy * hy + hz * hz)
        base = (nx * hx + ny * hy + nz * hz) / length if length > 0.0 else 0.0
    else:  # PHONG_MODEL
        base = (2.0 * ln * nx - lx) * vx + (2.0 * ln * ny - ly) * vy + (2.0 * ln * nz - lz) * vz
    s = pow01(base, shininess) if base > 0.0 else 0.0
    if ln < 0.0:
        # no diffuse term, and the contract sets s = 0 where l.n < 0
        return 0.0, 0.0
    return f * ln, f * s


# light_batch's `only`, besides a light's index
ALL_LIGHTS, UNSHADOWED = -2, -1


class Batch(NamedTuple):
    """Points lit together (one object's): eye-space positions and unit normals in, linear colours out
    (the k_s part apart in sr, sg, sb when light_batch is asked to split), and each shadow-casting
    light's visibility of the points (S + 1, size: the last row, ones, for the lights casting none)."""
    px: np.ndarray
    py: np.ndarray
    pz: np.ndarray
    nx: np.ndarray
    ny: np.ndarray
    nz: np.ndarray
    r: np.ndarray
    g: np.ndarray
    b: np.ndarray
    sr: np.ndarray
    sg: np.ndarray
    sb: np.ndarray
    visibility: np.ndarray


@njit(cache=True)
def new_batch(size, shadow_lights):
    return Batch(np.empty(size), np.empty(size), np.empty(size), np.empty(size), np.empty(size), np.empty(size),
                 np.empty(size), np.empty(size), np.empty(size), np.empty(size), np.empty(size), np.empty(size),
                 np.ones((shadow_lights + 1, size)))


@njit(cache=True, error_model="numpy")
def light_batch(n, batch, o, materials, lights, split, only):
    """The lighting contract for the batch's first n points, all of object o: fills its r, g, b.

    split: r, g, b get only the k_a, k_d part and sr, sg, sb the k_s part (what
    a texture or vertex colour modulates and what it does not). only: ALL_LIGHTS,
    each shadow-casting light's terms times its batch.visibility; UNSHADOWED,
    the ambient and the lights that cast no shadows; or a light's index, its
    terms alone. Light by light over contiguous 1-D arrays with one material,
    so that the loop over points vectorises.
    """
    px, py, pz, nx, ny, nz, out_r, out_g, out_b, spec_r, spec_g, spec_b, visibility = batch
    model = materials.model[o]
    shininess = materials.shininess[o]
    ambient = 0.0 if only >= 0 else 1.0
    for j in range(n):
        out_r[j] = ambient * materials.lit_ambient[o, 0]
        out_g[j] = ambient * materials.lit_ambient[o, 1]
        out_b[j] = ambient * materials.lit_ambient[o, 2]
        spec_r[j] = spec_g[j] = spec_b[j] = 0.0
    for i in range(lights.kind.shape[0]):
        shadow = lights.shadow[i]
        if (only >= 0 and i != only) or (only == UNSHADOWED and shadow >= 0):
            continue
        # a shadow-casting light's terms times its visibility, when all are asked for (a loop-invariant test:
        # the loop is compiled twice, a light casting none costs what it did before shadows)
        shadowed = only == ALL_LIGHTS and shadow >= 0
        # the last row of visibility is ones; the loop below stays free of branches so that it vectorises
        seen = visibility[shadow if shadowed else visibility.shape[0] - 1]
        # the light's values as scalars: a helper given arrays costs reference-count updates per point
        kind = lights.kind[i]
        light = (lights.position[i, 0], lights.position[i, 1], lights.position[i, 2])
        attenuation = (lights.attenuation[i, 0], lights.attenuation[i, 1], lights.attenuation[i, 2])
        kd_r = materials.lit_diffuse[o, i, 0]
        kd_g = materials.lit_diffuse[o, i, 1]
        kd_b = materials.lit_diffuse[o, i, 2]
        # split: the k_s part goes to spec_*, else to out_* (a product by 0 adds exactly nothing)
        ks_r = materials.lit_specular[o, i, 0]
        ks_g = materials.lit_specular[o, i, 1]
        ks_b = materials.lit_specular[o, i, 2]
        apart = 1.0 if split else 0.0
        kept = 1.0 - apart
        ks_kept_r, ks_kept_g, ks_kept_b = kept * ks_r, kept * ks_g, kept * ks_b
        ks_apart_r, ks_apart_g, ks_apart_b = apart * ks_r, apart * ks_g, apart * ks_b
        for j in range(n):
            view = normalize(-px[j], -py[j], -pz[j])
            fd, fs = light_terms((px[j], py[j], pz[j]), (nx[j], ny[j], nz[j]), view, kind, light, attenuation, model,
                                 shininess)
            fd *= seen[j]
            fs *= seen[j]
            out_r[j] += kd_r * fd + ks_kept_r * fs
            out_g[j] += kd_g * fd + ks_kept_g * fs
            out_b[j] += kd_b * fd + ks_kept_b * fs
            spec_r[j] += ks_apart_r * fs
            spec_g[j] += ks_apart_g * fs
            spec_b[j] += ks_apart_b * fs
