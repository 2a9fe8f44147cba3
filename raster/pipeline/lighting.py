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
stage lights vertices and the shading stage pixels with the same `light_batch`,
in float32 on 8 lanes (a Batch's arrays are float32): its specular term is
formed so that it keeps float32's relative precision at any shininess
(light_terms, pow_gap32), within 1/255 of tests/reference.py's float64.

A light kind is a row of light_kinds.LIGHT_KIND_TABLE and a reflection model a
row of kernels.REFLECTION_MODELS; each is a branch in `light_terms`.
"""

import math
from typing import NamedTuple

import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic

from . import limits
from ._jit import njit
from .kernels import BLINN_PHONG_MODEL
from .light_kinds import DIRECTIONAL, LIGHT_KINDS, POINT  # noqa: F401 (LIGHT_KINDS: read here by its old readers)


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


def _bitcast(name, source, target, llvm_target, doc):
    """An intrinsic `name` reinterpreting a `source` value's IEEE-754 bits as a `target` (a bitcast, which
    vectorises)."""
    def cast(typingctx, x):
        def codegen(context, builder, signature, args):
            return builder.bitcast(args[0], llvm_target)
        return target(source), codegen
    cast.__name__ = cast.__qualname__ = name
    cast.__doc__ = doc
    return intrinsic(cast)


_bits = _bitcast("_bits", types.float64, types.int64, ir.IntType(64), "The bits of a float64, as an int64.")
_from_bits = _bitcast("_from_bits", types.int64, types.float64, ir.DoubleType(),
                      "The float64 whose bits are the int64 x.")
_bits32 = _bitcast("_bits32", types.float32, types.int32, ir.IntType(32), "The bits of a float32, as an int32.")
_from_bits32 = _bitcast("_from_bits32", types.int32, types.float32, ir.FloatType(),
                        "The float32 whose bits are the int32 x.")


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


F32 = np.float32
SQRT_HALF32 = F32(math.sqrt(0.5))
SQRT2_32 = F32(SQRT2)
INV_LN2_32 = F32(1.0 / LN2)
LN2_32 = F32(LN2)


@njit(cache=True, inline="always", error_model="numpy")
def pow_gap32(base, gap, exponent):
    """base ** exponent in float32 for 0 < base <= 1 and exponent > 0, with gap = 1 - base given apart.

    A highlight's base is within 1e-6 of 1 at a shininess of 1e6, where float32's absolute error of
    6e-8 in base would be 0.06 in the exponent: gap, formed as half a squared distance between unit
    vectors (light_terms), keeps its relative precision, and log2(1 - gap) is taken from it. Branch-free,
    float32 throughout, so that the loop runs on 8 lanes; relative error below 1e-6.
    """
    x = max(base, F32(1e-37))
    bits = _bits32(x)
    e = ((bits >> np.int32(23)) & np.int32(0xFF)) - np.int32(127)
    m = _from_bits32((bits & np.int32(0x007FFFFF)) | np.int32(0x3F800000))
    big = m > SQRT2_32
    m = m * F32(0.5) if big else m
    e = e + np.int32(1) if big else e
    # near 1 (base >= sqrt(1/2): m = base, e = 0), t = (m - 1) / (m + 1) from the gap, without cancellation
    near = base >= SQRT_HALF32
    t = -gap / (F32(2.0) - gap) if near else (m - F32(1.0)) / (m + F32(1.0))
    ef = F32(0.0) if near else F32(e)
    t2 = t * t
    ln_m = F32(2.0) * t * (F32(1.0) + t2 * (F32(1.0 / 3.0) + t2 * (F32(1.0 / 5.0) + t2 * (F32(1.0 / 7.0)
                                                                                         + t2 * F32(1.0 / 9.0)))))
    y = max(exponent * (ef + ln_m * INV_LN2_32), F32(-126.0))
    k = np.floor(y + F32(0.5))  # not math.floor: an int64, which would make the rest float64
    z = (y - k) * LN2_32
    p = F32(1.0) + z * (F32(1.0) + z * (F32(1.0 / 2.0) + z * (F32(1.0 / 6.0) + z * (F32(1.0 / 24.0) + z * (
        F32(1.0 / 120.0) + z * (F32(1.0 / 720.0) + z * F32(1.0 / 5040.0)))))))
    return p * _from_bits32((np.int32(k) + np.int32(127)) << np.int32(23))


@njit(cache=True, inline="always", error_model="numpy")
def normalize32(x, y, z):
    """normalize in float32."""
    length = math.sqrt(x * x + y * y + z * z)
    inverse = F32(1.0) / length if length > F32(0.0) else F32(0.0)
    return x * inverse, y * inverse, z * inverse


@njit(cache=True, inline="always", error_model="numpy")
def toward_light(point, kind, light, attenuation):
    """(l, f) of a light of `kind` at an eye-space point, in float32: the unit vector to it and its
    attenuation (1 for a directional light)."""
    px, py, pz = point
    f = F32(1.0)
    if kind == DIRECTIONAL:
        lx, ly, lz = light
    else:  # POINT
        dx = light[0] - px
        dy = light[1] - py
        dz = light[2] - pz
        d = math.sqrt(dx * dx + dy * dy + dz * dz)
        lx, ly, lz = normalize32(dx, dy, dz)
        a, b, c = attenuation
        f = min(F32(1.0), F32(1.0) / (a + b * d + c * d * d))
    return (lx, ly, lz), f


@njit(cache=True, inline="always", error_model="numpy")
def _light_scalars(lights, materials, o, i):
    """Light i's (kind, eye-space position, attenuation, object o's k_d I_d) as float32 scalars, read once per
    light before a batch's loop: a helper given arrays costs reference-count updates per point, and one
    float64 value in the loop would halve its lanes."""
    light = (F32(lights.position[i, 0]), F32(lights.position[i, 1]), F32(lights.position[i, 2]))
    attenuation = (F32(lights.attenuation[i, 0]), F32(lights.attenuation[i, 1]), F32(lights.attenuation[i, 2]))
    diffuse = (F32(materials.lit_diffuse[o, i, 0]), F32(materials.lit_diffuse[o, i, 1]),
               F32(materials.lit_diffuse[o, i, 2]))
    return lights.kind[i], light, attenuation, diffuse


@njit(cache=True, inline="always", error_model="numpy")
def light_terms(point, normal, view, kind, light, attenuation, model, shininess):
    """One light's (f max(l.n, 0), f s) at an eye-space point with a unit normal and view vector, in float32.

    All 3-tuples of float32: a light of `kind` at `light` (a point light's
    position, a directional light's unit direction) with (a, b, c) attenuation.

    The specular base near 1 is formed as 1 - gap, gap = |a - b|^2 / 2 for the two unit vectors whose
    dot product it is (n and normalize(l + v), or r and v), which equals 1 - a.b for unit vectors and
    keeps its precision as it goes to 0 (pow_gap32). Far from 1 (a.b <= 1/2, and for a zero normal) the
    dot product itself.
    """
    nx, ny, nz = normal
    vx, vy, vz = view
    (lx, ly, lz), f = toward_light(point, kind, light, attenuation)
    ln = lx * nx + ly * ny + lz * nz
    if model == BLINN_PHONG_MODEL:
        ax, ay, az = nx, ny, nz
        bx, by, bz = normalize32(lx + vx, ly + vy, lz + vz)
    else:  # PHONG_MODEL: r = 2 (l.n) n - l against v
        ax, ay, az = F32(2.0) * ln * nx - lx, F32(2.0) * ln * ny - ly, F32(2.0) * ln * nz - lz
        bx, by, bz = vx, vy, vz
    dot = ax * bx + ay * by + az * bz
    gx, gy, gz = ax - bx, ay - by, az - bz
    gap = F32(0.5) * (gx * gx + gy * gy + gz * gz)
    close = dot > F32(0.5)
    base = F32(1.0) - gap if close else dot
    s = pow_gap32(base, gap if close else F32(1.0) - dot, shininess) if base > F32(0.0) else F32(0.0)
    lit = ln >= F32(0.0)
    # no diffuse term, and the contract sets s = 0 where l.n < 0
    return (f * ln if lit else F32(0.0)), (f * s if lit else F32(0.0))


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
    """A Batch of `size` points, float32: light_batch runs on 8 lanes."""
    f = np.float32
    return Batch(np.empty(size, f), np.empty(size, f), np.empty(size, f), np.empty(size, f), np.empty(size, f),
                 np.empty(size, f), np.empty(size, f), np.empty(size, f), np.empty(size, f), np.empty(size, f),
                 np.empty(size, f), np.empty(size, f), np.ones((shadow_lights + 1, size), f))


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True, no_cfunc_wrapper=True)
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
    shininess = F32(materials.shininess[o])
    ambient = 0.0 if only >= 0 else 1.0
    ka_r = F32(ambient * materials.lit_ambient[o, 0])
    ka_g = F32(ambient * materials.lit_ambient[o, 1])
    ka_b = F32(ambient * materials.lit_ambient[o, 2])
    zero = F32(0.0)
    for j in range(n):
        out_r[j] = ka_r
        out_g[j] = ka_g
        out_b[j] = ka_b
        spec_r[j] = spec_g[j] = spec_b[j] = zero
    for i in range(lights.kind.shape[0]):
        shadow = lights.shadow[i]
        if (only >= 0 and i != only) or (only == UNSHADOWED and shadow >= 0):
            continue
        # a shadow-casting light's terms times its visibility, when all are asked for (a loop-invariant test:
        # the loop is compiled twice, a light casting none costs what it did before shadows)
        shadowed = only == ALL_LIGHTS and shadow >= 0
        # the last row of visibility is ones; the loop below stays free of branches so that it vectorises
        seen = visibility[shadow if shadowed else visibility.shape[0] - 1]
        kind, light, attenuation, (kd_r, kd_g, kd_b) = _light_scalars(lights, materials, o, i)
        # split: the k_s part goes to spec_*, else to out_* (a product by 0 adds exactly nothing)
        ks_r = materials.lit_specular[o, i, 0]
        ks_g = materials.lit_specular[o, i, 1]
        ks_b = materials.lit_specular[o, i, 2]
        apart = 1.0 if split else 0.0
        kept = 1.0 - apart
        ks_kept_r, ks_kept_g, ks_kept_b = F32(kept * ks_r), F32(kept * ks_g), F32(kept * ks_b)
        ks_apart_r, ks_apart_g, ks_apart_b = F32(apart * ks_r), F32(apart * ks_g), F32(apart * ks_b)
        for j in range(n):
            view = normalize32(-px[j], -py[j], -pz[j])
            fd, fs = light_terms((px[j], py[j], pz[j]), (nx[j], ny[j], nz[j]), view, kind, light, attenuation,
                                 model, shininess)
            fd *= seen[j]
            fs *= seen[j]
            out_r[j] += kd_r * fd + ks_kept_r * fs
            out_g[j] += kd_g * fd + ks_kept_g * fs
            out_b[j] += kd_b * fd + ks_kept_b * fs
            spec_r[j] += ks_apart_r * fs
            spec_g[j] += ks_apart_g * fs
            spec_b[j] += ks_apart_b * fs


# ---------------------------------------------------------------- glTF's metallic-roughness BRDF

class PBRInputs(NamedTuple):
    """A batch's PBRMaterial at each point, float32: linear base colour, metallic, roughness, occlusion
    (1 + strength (texel - 1)) and emission (the shading forms each from factors, maps and vertex colours)."""
    base_r: np.ndarray
    base_g: np.ndarray
    base_b: np.ndarray
    metallic: np.ndarray
    roughness: np.ndarray
    occlusion: np.ndarray
    emit_r: np.ndarray
    emit_g: np.ndarray
    emit_b: np.ndarray


@njit(cache=True)
def new_pbr_inputs(size):
    f = np.float32
    return PBRInputs(np.empty(size, f), np.empty(size, f), np.empty(size, f), np.empty(size, f),
                     np.empty(size, f), np.empty(size, f), np.empty(size, f), np.empty(size, f), np.empty(size, f))


PI32 = F32(math.pi)
MIN_ALPHA2 = F32(limits.MIN_ALPHA2)  # alpha^2 at least this (limits.py says why)
DIELECTRIC_F0 = F32(0.04)


@njit(cache=True, inline="always", error_model="numpy")
def _pbr_channel(base, metallic, fresnel_weight, specular):
    """pi f for one colour channel: (1 - F) c_diff + F pi D V, with F = f0 + (1 - f0) (1 - |v.h|)^5."""
    f0 = DIELECTRIC_F0 * (F32(1.0) - metallic) + base * metallic
    fresnel = f0 + (F32(1.0) - f0) * fresnel_weight
    return (F32(1.0) - fresnel) * base * (F32(1.0) - metallic) + fresnel * specular


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True, no_cfunc_wrapper=True)
def pbr_batch(n, batch, pbr, o, materials, lights):
    """The PBR lighting contract (docs/lighting.md) for the batch's first n points, object o's: fills
    batch.r, g, b from the PBRInputs `pbr`.

    Each light adds f_brdf pi I_d att max(n.l, 0) times its visibility (batch.visibility, as light_batch
    reads it), f_brdf glTF 2.0's Appendix B; the lights' ambient I_a base occlusion and the emission are
    added once. Float32 on 8 lanes: 1 - (n.h)^2 near the highlight is formed from gap = |n - h|^2 / 2
    as gap (2 - gap), which keeps its relative precision as n.h goes to 1 (D divides by its square).
    """
    px, py, pz, nx, ny, nz, out_r, out_g, out_b, _, _, _, visibility = batch
    ia_r = F32(materials.lit_ambient[o, 0])
    ia_g = F32(materials.lit_ambient[o, 1])
    ia_b = F32(materials.lit_ambient[o, 2])
    for j in range(n):
        occlusion = pbr.occlusion[j]
        out_r[j] = ia_r * pbr.base_r[j] * occlusion + pbr.emit_r[j]
        out_g[j] = ia_g * pbr.base_g[j] * occlusion + pbr.emit_g[j]
        out_b[j] = ia_b * pbr.base_b[j] * occlusion + pbr.emit_b[j]
    one, zero = F32(1.0), F32(0.0)
    for i in range(lights.kind.shape[0]):
        shadow = lights.shadow[i]
        seen = visibility[shadow if shadow >= 0 else visibility.shape[0] - 1]
        kind, light, attenuation, (id_r, id_g, id_b) = _light_scalars(lights, materials, o, i)
        for j in range(n):
            x, y, z = nx[j], ny[j], nz[j]
            vx, vy, vz = normalize32(-px[j], -py[j], -pz[j])
            (lx, ly, lz), f = toward_light((px[j], py[j], pz[j]), kind, light, attenuation)
            hx, hy, hz = normalize32(lx + vx, ly + vy, lz + vz)
            nl = x * lx + y * ly + z * lz
            nv = x * vx + y * vy + z * vz
            nh = x * hx + y * hy + z * hz
            vh = vx * hx + vy * hy + vz * hz
            gx, gy, gz = x - hx, y - hy, z - hz
            gap = F32(0.5) * (gx * gx + gy * gy + gz * gz)
            sine2 = gap * (F32(2.0) - gap) if nh > F32(0.5) else one - nh * nh  # 1 - (n.h)^2
            rough = pbr.roughness[j]
            alpha = rough * rough
            alpha2 = max(alpha * alpha, MIN_ALPHA2)
            denominator = sine2 + alpha2 * nh * nh  # (n.h)^2 (alpha^2 - 1) + 1
            d = alpha2 / (PI32 * denominator * denominator) if nh > zero else zero
            v = one / ((abs(nl) + math.sqrt(alpha2 + (one - alpha2) * nl * nl))
                       * (abs(nv) + math.sqrt(alpha2 + (one - alpha2) * nv * nv)))
            w = one - abs(vh)
            w2 = w * w
            fresnel_weight = w2 * w2 * w
            specular = PI32 * d * v
            metallic = pbr.metallic[j]
            weight = f * max(nl, zero) * seen[j]
            out_r[j] += id_r * weight * _pbr_channel(pbr.base_r[j], metallic, fresnel_weight, specular)
            out_g[j] += id_g * weight * _pbr_channel(pbr.base_g[j], metallic, fresnel_weight, specular)
            out_b[j] += id_b * weight * _pbr_channel(pbr.base_b[j], metallic, fresnel_weight, specular)
