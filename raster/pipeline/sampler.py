"""Sampler: a batch of texture lookups, as OpenGL samples an 8-bit RGBA texture.

Input: layout.Textures, a texture index k, and per point its (u, v) and their
screen-space derivatives d(u, v)/dx, d(u, v)/dy (window pixels), in a
shading.Surface; the decoding of 8-bit values to linear colour. Output: the
texel colour (r, g, b) in [0, 1] per point, linear.
The sampling contract (texel centres, v = 0 at the bottom row, wrap modes,
the three filters, the level of detail) is texture.py's module docstring;
tests/reference.py implements it in float64 numpy and the tests compare.

Lookups go a batch at a time (one call per batch of one object's pixels):
the per-texel helpers take and return numbers only, since in a loop a helper
given arrays costs reference-count updates per call.
"""

import math

from ._jit import njit

# texture.FILTERS and texture.WRAPS
NEAREST, BILINEAR, TRILINEAR = 0, 1, 2
REPEAT, CLAMP, MIRROR = 0, 1, 2


@njit(cache=True, inline="always")
def _mirrored(m, size):
    """A MIRROR index from m = i mod 2 size, in [0, 2 size): the way out, then the way back."""
    return m if m < size else 2 * size - 1 - m


@njit(cache=True, inline="always")
def _wrap(i, size, wrap):
    """Texel index i (any integer) wrapped into [0, size) (OpenGL's table 8.20)."""
    if wrap == REPEAT:
        return i % size
    if wrap == CLAMP:
        return min(max(i, 0), size - 1)
    return _mirrored(i % (2 * size), size)  # MIRROR


@njit(cache=True, inline="always")
def _wrap_pair(i, size, wrap):
    """Texel indices i and i + 1 wrapped, as _wrap gives each, with one integer division for the two (a
    64-bit division costs about what the rest of a texel's lookup does)."""
    if wrap == REPEAT:
        a = i % size
        b = a + 1
        return a, (0 if b == size else b)
    if wrap == CLAMP:
        return min(max(i, 0), size - 1), min(max(i + 1, 0), size - 1)
    period = 2 * size  # MIRROR: i mod 2 size, then mirrored
    a = i % period
    b = a + 1
    return _mirrored(a, size), _mirrored(0 if b == period else b, size)


@njit(cache=True, inline="always")
def _index(level_offset, width, height, wrap, i, j):
    """Where texel (i, j) of a level (column i, row j from the bottom, wrapped) is in texels."""
    return level_offset + _wrap(j, height, wrap) * width + _wrap(i, width, wrap)


@njit(cache=True, inline="always")
def _corners(u, v, width, height):
    """GL_LINEAR's texels: the lower-left one (i0, j0) of the four around (u, v), and the weights a, b."""
    x = u * width - 0.5
    y = v * height - 0.5
    i0 = math.floor(x)
    j0 = math.floor(y)
    return int(i0), int(j0), x - i0, y - j0


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True, no_cfunc_wrapper=True)
def sample_batch(n, textures, k, surface, decode, out_r, out_g, out_b):
    """Texture k's colour at the first n points of `surface` into out_r, out_g, out_b.

    decode (256,): each 8-bit texel value as a linear colour (value / 255, or
    the sRGB decoding), applied to every texel before it is filtered, as
    OpenGL does for an sRGB texture.
    """
    texels = textures.texels
    first = textures.first_level[k]
    last = first + textures.levels[k] - 1
    filter_id = textures.filter[k]
    wrap = textures.wrap[k]
    height0 = textures.level_shape[first, 0]
    width0 = textures.level_shape[first, 1]
    u, v = surface.u, surface.v
    for j in range(n):
        if filter_id == NEAREST:
            at = _index(textures.level_offset[first], width0, height0, wrap, int(math.floor(u[j] * width0)),
                        int(math.floor(v[j] * height0)))
            out_r[j] = decode[texels[at, 0]]
            out_g[j] = decode[texels[at, 1]]
            out_b[j] = decode[texels[at, 2]]
            continue
        level = first
        mix = 0.0
        if filter_id == TRILINEAR:
            # lambda = log2 of the larger derivative length in level-0 texels
            rho = max(math.hypot(surface.du_dx[j] * width0, surface.dv_dx[j] * height0),
                      math.hypot(surface.du_dy[j] * width0, surface.dv_dy[j] * height0))
            lam = math.log2(rho) if rho > 0.0 else -1.0
            if lam >= last - first:
                level = last
            elif lam > 0.0:
                level = first + int(math.floor(lam))
                mix = lam - math.floor(lam)
        r = g = b = 0.0
        for step in range(2 if mix > 0.0 else 1):
            d = level + step
            width = textures.level_shape[d, 1]
            height = textures.level_shape[d, 0]
            offset = textures.level_offset[d]
            i0, j0, a, c = _corners(u[j], v[j], width, height)
            i_0, i_1 = _wrap_pair(i0, width, wrap)
            j_0, j_1 = _wrap_pair(j0, height, wrap)
            t00 = offset + j_0 * width + i_0
            t10 = offset + j_0 * width + i_1
            t01 = offset + j_1 * width + i_0
            t11 = offset + j_1 * width + i_1
            w00 = (1.0 - a) * (1.0 - c)
            w10 = a * (1.0 - c)
            w01 = (1.0 - a) * c
            w11 = a * c
            weight = (1.0 - mix) if step == 0 else mix
            r += weight * (w00 * decode[texels[t00, 0]] + w10 * decode[texels[t10, 0]]
                           + w01 * decode[texels[t01, 0]] + w11 * decode[texels[t11, 0]])
            g += weight * (w00 * decode[texels[t00, 1]] + w10 * decode[texels[t10, 1]]
                           + w01 * decode[texels[t01, 1]] + w11 * decode[texels[t11, 1]])
            b += weight * (w00 * decode[texels[t00, 2]] + w10 * decode[texels[t10, 2]]
                           + w01 * decode[texels[t01, 2]] + w11 * decode[texels[t11, 2]])
        out_r[j] = r
        out_g[j] = g
        out_b[j] = b
