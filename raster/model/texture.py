"""Textures: images sampled by texture coordinates as OpenGL samples an 8-bit RGBA texture.

A `Texture` is built once from an image (an array, a PIL image or a file read with Pillow)
and holds every level of its mipmap packed for a kernel, read-only:

  texels        (T, 4) uint8   RGBA of all levels, level 0 first. Within a level, row-major with
                               row 0 the image's BOTTOM row (v = 0), as glTexImage2D stores it: the
                               texel in column i (from the left) and row j (from the bottom) of level k
                               is texels[level_offsets[k] + j * level_shape[k, 1] + i]
  level_offsets (L,)   int64   where each level starts in texels (level_offsets[0] = 0)
  level_shape   (L, 2) int64   (height, width) of each level
  filter_id, wrap_id   int     FILTERS[filter], WRAPS[wrap]

Colours are stored as 8-bit values and sampled as value / 255 (an RGBA8 texture),
or, when the Renderer's color_space is "srgb", decoded from sRGB to linear light
first, before filtering, as a GL_SRGB8_ALPHA8 texture is (renderer.DECODE: the
table the sampler reads). An RGB image gets alpha 255, a grey one R = G = B. Floats
in [0, 1] are stored as round(255 v), 16-bit values as round(255 v / 65535).
An image file or PIL image is taken by its Pillow mode: L, LA, RGB, RGBA as they
are; 1 as 0 or 255; P and PA through their palette, with the file's transparency
as alpha; CMYK, YCbCr, HSV and RGBX as Pillow converts them to RGB; RGBa and La
un-premultiplied; I;16 (either byte order) and I holding 0-65535 as 16-bit
values; F holding floats in [0, 1] as floats. Any other mode, or I or F values
outside those ranges, is a TextureError naming the mode.

Mipmap levels. Level k + 1 is max(1, floor(h_k / 2)) x max(1, floor(w_k / 2))
(OpenGL's level sizes), down to 1 x 1, and is the box filter of level k: each
of its texels is the average of the level-k texels under it, weighted by the
area they share, rounded half up to 8 bits. For an even size this is the
2 x 2 average that glGenerateMipmap computes; for an odd size (a non-power-of-
two texture, where OpenGL leaves the filter to the implementation) a texel
covers 2 + 1/m texels of the level above (m its level's size), so that every
texel of the level above counts by its area and none is skipped.

Sampling (OpenGL 4.6, section 8.14; the kernels and tests/reference.py follow it):
  texel coordinates  u' = u * width, v' = v * height of the level sampled; texel centres at
                     (i + 0.5) / size; v = 0 is the image's bottom row
  wrap (per index i) "repeat" GL_REPEAT: i mod size; "clamp" GL_CLAMP_TO_EDGE: clamp(i, 0, size - 1);
                     "mirror" GL_MIRRORED_REPEAT: (size - 1) - mirror((i mod 2 size) - size),
                     mirror(a) = a if a >= 0 else -(1 + a)
  "nearest"          GL_NEAREST (minification and magnification), level 0:
                     the texel (floor(u'), floor(v')), wrapped
  "bilinear"         GL_LINEAR, level 0, no mipmaps: i0 = floor(u' - 0.5), i1 = i0 + 1, a = frac(u' - 0.5),
                     likewise j0, j1, b; (1-a)(1-b) T[i0,j0] + a(1-b) T[i1,j0] + (1-a)b T[i0,j1] + ab T[i1,j1]
  "trilinear"        GL_LINEAR_MIPMAP_LINEAR minification, GL_LINEAR magnification. The level of
                     detail lambda = log2(rho), rho = max(|(du/dx W, dv/dx H)|, |(du/dy W, dv/dy H)|)
                     with x, y in window pixels and W x H the size of level 0. lambda <= 0: bilinear on
                     level 0; lambda >= L - 1: bilinear on the last level; else bilinear on levels
                     floor(lambda) and floor(lambda) + 1, mixed by frac(lambda).
"""

import io
import math
import os

import numpy as np

from ..errors import RasterTypeError, TextureError
from ..io.inputs import InputError, file_limit, read_input
from ..validate import choice, frozen

FILTERS = {"nearest": 0, "bilinear": 1, "trilinear": 2}
WRAPS = {"repeat": 0, "clamp": 1, "mirror": 2}
# OpenGL's usual GL_MAX_TEXTURE_SIZE (llvmpipe's too): a 16384^2 texture is 1 GiB of level 0 already
MAX_TEXTURE_SIZE = 16384
# Output rows of a mipmap level filtered at a time, so the int64 scratch stays about 100 MB at 16384 wide
_ROW_BLOCK = 256


def _taps(n):
    """The box filter from n texels to m = max(1, n // 2): first source texel, (m, 3) integer weights, their sum.

    Output texel i covers source [i n / m, (i + 1) n / m), which spans at most three
    texels (n / m <= 3); the weights are the shared lengths in units of 1 / m,
    divided by their common factor, so that for even n they are (1, 1, 0) of 2.
    """
    m = max(1, n // 2)
    i = np.arange(m, dtype=np.int64)
    first = (i * n) // m
    weights = np.zeros((m, 3), dtype=np.int64)
    for t in range(3):
        j = first + t
        weights[:, t] = np.clip(np.minimum((i + 1) * n, (j + 1) * m) - np.maximum(i * n, j * m), 0, None)
    common = math.gcd(n, m)
    return first, weights // common, n // common


def _halve(level):
    """The next mipmap level of an (h, w, 4) uint8 level (see the module docstring)."""
    h, w = level.shape[:2]
    if h % 2 == 0 and w % 2 == 0:  # the usual case, 2 x 2 blocks: the same result, several times faster
        s = level.reshape(h // 2, 2, w // 2, 2, 4).sum(axis=(1, 3), dtype=np.uint16)
        return ((s + 2) // 4).astype(np.uint8)
    fx, wx, nx = _taps(w)
    fy, wy, ny = _taps(h)
    columns = [np.minimum(fx + t, w - 1) for t in range(3)]
    total = nx * ny
    out = np.empty((len(fy), len(fx), 4), dtype=np.uint8)
    for start in range(0, len(fy), _ROW_BLOCK):
        rows = slice(start, start + _ROW_BLOCK)
        s = 0
        for ty in range(3):
            source = level[np.minimum(fy[rows] + ty, h - 1)].astype(np.int64)
            across = sum(wx[None, :, t, None] * source[:, columns[t]] for t in range(3))
            s = s + wy[rows, ty, None, None] * across
        out[rows] = (2 * s + total) // (2 * total)  # round half up, exactly
    return out


def _as_rgba8(name, image):
    """An (H, W, 4) uint8 array of an image array: checked, its channels and values converted."""
    try:
        array = np.asarray(image)
    except (TypeError, ValueError):
        raise RasterTypeError(f"{name} must be an (H, W, 3 or 4) image array or a file path; "
                              f"got {type(image).__name__}") from None
    if array.dtype == object or array.dtype.kind not in "uif":
        raise RasterTypeError(f"{name} must be an image array of uint8, uint16 or floats in [0, 1]; "
                              f"got dtype {array.dtype}")
    given_ndim = array.ndim
    if array.ndim == 2:
        array = array[:, :, None]
    if array.ndim != 3 or array.shape[2] not in (1, 2, 3, 4):
        raise RasterTypeError(f"{name} must have shape (H, W), (H, W, 3) or (H, W, 4) (grey, RGB, RGBA; "
                              f"also (H, W, 1) grey and (H, W, 2) grey + alpha); got {array.shape}")
    height, width = array.shape[:2]
    _check_size(name, height, width)
    if array.dtype == np.uint8:
        values = array
    elif array.dtype == np.uint16:
        values = ((array.astype(np.int64) * 510 + 65535) // 131070).astype(np.uint8)
    elif array.dtype.kind == "f":
        bad = ~((array >= 0.0) & (array <= 1.0))
        if bad.any():
            index = tuple(int(i) for i in np.argwhere(bad)[0])
            where = "".join(f"[{i}]" for i in index[:given_ndim])
            raise TextureError(f"{name}{where} = {float(array[index])!r} is out of range: float images must "
                               f"be finite and in [0, 1] (or give uint8 values 0-255)")
        values = np.floor(array.astype(np.float64) * 255.0 + 0.5).astype(np.uint8)
    else:
        raise RasterTypeError(f"{name} must be uint8 (0-255), uint16 or floats in [0, 1]; "
                              f"got dtype {array.dtype}")
    channels = values.shape[2]
    rgba = np.empty((height, width, 4), dtype=np.uint8)
    if channels <= 2:
        rgba[:, :, :3] = values[:, :, :1]
    else:
        rgba[:, :, :3] = values[:, :, :3]
    rgba[:, :, 3] = values[:, :, channels - 1] if channels in (2, 4) else 255
    return rgba


def _read(name, path):
    """The image array of the file at `path` (its first frame), or a TextureError naming the file."""
    import imageio.v3 as iio
    import PIL.Image

    try:
        data = read_input(path, "an image file", file_limit())
    except InputError as exc:
        raise TextureError(f"{name}: {exc}") from None
    # Pillow first, so that an image is taken by its mode (a CMYK JPEG's channels are not RGBA, a 1-bit PNG's
    # values not booleans); imageio for what Pillow does not know, with the name's suffix to pick its plugin
    try:
        image = PIL.Image.open(io.BytesIO(data))
    except PIL.Image.UnidentifiedImageError:
        image = None
    except Exception as exc:  # Pillow's plugins raise many kinds for a malformed header
        reason = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise TextureError(f"{name}: cannot read {path} as an image: {reason}") from None
    if image is not None:
        return _from_pil(f"{name} {path}", image)
    suffix = os.path.splitext(path)[1]
    try:
        return iio.imread(data, index=0, extension=suffix or None)
    except Exception as exc:  # imageio's plugins raise many kinds for unreadable files
        reason = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise TextureError(f"{name}: cannot read {path} as an image: {reason}") from None


def unreadable(data):
    """Why Pillow cannot open `data` as an image (what trimesh needs to keep a mesh file's texture), or None."""
    import PIL.Image

    try:
        with PIL.Image.open(io.BytesIO(data)):
            return None
    except PIL.Image.UnidentifiedImageError:  # its message names only the BytesIO
        return f"not an image (its {len(data):,} bytes are in no format Pillow reads)"
    except Exception as exc:  # Pillow's plugins raise many kinds for a malformed header
        return f"not an image Pillow can read ({(str(exc).strip().splitlines() or [type(exc).__name__])[0]})"


def _check_size(name, height, width):
    if not (1 <= height <= MAX_TEXTURE_SIZE and 1 <= width <= MAX_TEXTURE_SIZE):
        raise TextureError(f"{name} must be 1 to {MAX_TEXTURE_SIZE} texels high and wide; "
                           f"got {height} x {width}")


# Pillow modes and the mode each is converted to first (the module docstring's rules); None: as it is
_CONVERTED = {"L": None, "LA": None, "RGB": None, "RGBA": None, "1": "L", "P": "RGBA", "PA": "RGBA", "La": "LA",
          "RGBa": "RGBA", "CMYK": "RGB", "YCbCr": "RGB", "HSV": "RGB", "RGBX": "RGB"}


def _from_pil(name, image):
    """A PIL image (a file's, or a mesh file's texture as trimesh opened it) as an array _as_rgba8 takes:
    converted by its mode (see the module docstring), its size checked before its pixels are decoded."""
    width, height = image.size
    _check_size(name, height, width)
    mode = image.mode
    try:
        if mode in _CONVERTED:
            return np.asarray(image if _CONVERTED[mode] is None else image.convert(_CONVERTED[mode]))
        if mode in ("I", "F") or mode.startswith("I;16"):
            values = np.asarray(image)
        else:
            values = None
    except (OSError, ValueError, SyntaxError, EOFError) as exc:  # Pillow decodes only now: truncated, corrupt
        reason = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise TextureError(f"{name}: its pixels cannot be decoded ({reason})") from None
    if values is None:
        raise TextureError(f"{name} is an image of Pillow mode {mode!r}, which has no conversion to RGBA8 "
                           f"texels here (modes taken: {', '.join(sorted(_CONVERTED))}, I;16, I, F); convert it "
                           f"to RGB or RGBA first")
    if mode == "F":
        bad = ~((values >= 0.0) & (values <= 1.0))
        if bad.any():
            row, column = (int(i) for i in np.argwhere(bad)[0])
            raise TextureError(f"{name} is a float image (Pillow mode 'F') whose texel [{row}][{column}] is "
                               f"{float(values[row, column])!r}; its values must be in [0, 1]")
        return values
    low, high = int(values.min()), int(values.max())
    if low < 0 or high > 65535:
        raise TextureError(f"{name} is an integer image (Pillow mode {mode!r}) with values {low} to {high}; "
                           f"its values must be 0 to 65535, 16-bit")
    return values.astype(np.uint16)


def _restored_texture(image, filter, wrap, source):
    texture = Texture(image, filter, wrap)
    texture.source = source
    return texture


class Texture:
    """An image, its mipmap and how it is sampled (see the module docstring); read-only once built.

    Stored as 8-bit RGBA, as an OpenGL ``GL_RGBA8`` texture, and sampled as OpenGL samples it (texel
    centres at (i + 0.5) / size, v = 0 at the image's bottom row); the mipmap is built once, each level
    the box filter of the one before.

    Parameters
    ----------
    image : array_like, str, os.PathLike, PIL.Image.Image or Texture
        An (H, W, 3 | 4) array (also (H, W) grey and (H, W, 2) grey + alpha) of uint8, uint16 or
        floats in [0, 1], row 0 at the top as images are stored; a file path read with Pillow
        (PNG, JPEG, ...; imageio for formats Pillow does not read); a PIL image (either taken by
        its mode, see the module docstring); or another Texture, whose packed levels are shared.
    filter : {"trilinear", "bilinear", "nearest"}
        ``"nearest"`` is GL_NEAREST and ``"bilinear"`` GL_LINEAR, both on the full-size image;
        ``"trilinear"`` is GL_LINEAR_MIPMAP_LINEAR.
    wrap : {"repeat", "clamp", "mirror"}
        GL_REPEAT, GL_CLAMP_TO_EDGE, GL_MIRRORED_REPEAT, for u and v alike.

    Attributes
    ----------
    image : numpy.ndarray
        Level 0, (H, W, 4) uint8, row 0 at the top.
    width, height, level_count : int
        Level 0's size, and the number of mipmap levels (down to 1 x 1).
    filter, wrap : str
        How it is sampled.
    source : str or None
        The file it was read from.
    texels, level_offsets, level_shape : numpy.ndarray
        The packed levels a kernel reads (the module docstring gives the layout).

    Raises
    ------
    TextureError
        A missing or unreadable file (not an image, or pixels that cannot be decoded), a path that is
        not a regular file, a Pillow mode it does not convert (named), a float image outside [0, 1] or
        NaN (the texel named), a 32-bit integer image outside 0-65535, a size of 0 or above 16,384, an
        unknown `filter` or `wrap`.
    RasterTypeError
        An array of the wrong shape or dtype.

    Examples
    --------
    >>> import numpy as np, raster
    >>> checker = np.kron([[1, 0] * 4, [0, 1] * 4] * 4, np.ones((8, 8))).astype(np.float32)
    >>> texture = raster.Texture(checker, filter="nearest", wrap="clamp")
    >>> texture.width, texture.height, texture.level_count     # 64 x 64: levels 64, 32, ..., 1
    (64, 64, 7)
    >>> texture.image[0, 0].tolist(), texture.image[0, 8].tolist()   # grey becomes RGBA
    ([255, 255, 255, 255], [0, 0, 0, 255])
    """

    def __init__(self, image, filter="trilinear", wrap="repeat"):
        self._filter = choice("Texture filter", filter, tuple(FILTERS), TextureError)
        self._wrap = choice("Texture wrap", wrap, tuple(WRAPS), TextureError)
        if isinstance(image, Texture):
            self._texels, self._offsets, self._shape = image._texels, image._offsets, image._shape
            self.source = image.source
            return
        self.source = None
        if isinstance(image, (str, os.PathLike)):
            self.source = os.fspath(image)
            image = _read("Texture", self.source)
            name = f"Texture {self.source}"
        elif hasattr(image, "mode") and hasattr(image, "convert"):
            name = "Texture image"
            image = _from_pil(name, image)
        else:
            name = "Texture image"
        level = _as_rgba8(name, image)[::-1]  # bottom row first, as OpenGL stores it
        levels = [np.ascontiguousarray(level)]
        while levels[-1].shape[:2] != (1, 1):
            levels.append(_halve(levels[-1]))
        shape = np.array([lv.shape[:2] for lv in levels], dtype=np.int64)
        sizes = shape[:, 0] * shape[:, 1]
        self._offsets = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int64)
        # frozen: the kernels index texels by the offsets and shapes, which nothing may change after this
        self._texels = frozen(np.concatenate([lv.reshape(-1, 4) for lv in levels]))
        self._offsets, self._shape = frozen(self._offsets), frozen(shape)

    def __reduce__(self):
        # built again from level 0, so that a copy's levels are made (and checked) as the original's were
        return _restored_texture, (np.array(self.image), self._filter, self._wrap, self.source)

    texels = property(lambda self: self._texels, doc="(T, 4) uint8 RGBA of every level (layout: module docstring)")
    level_offsets = property(lambda self: self._offsets, doc="(L,) int64 start of each level in texels")
    level_shape = property(lambda self: self._shape, doc="(L, 2) int64 (height, width) of each level")
    filter = property(lambda self: self._filter, doc="'nearest', 'bilinear' or 'trilinear'")
    wrap = property(lambda self: self._wrap, doc="'repeat', 'clamp' or 'mirror'")
    filter_id = property(lambda self: FILTERS[self._filter], doc="the kernels' filter id (FILTERS)")
    wrap_id = property(lambda self: WRAPS[self._wrap], doc="the kernels' wrap id (WRAPS)")

    @property
    def level_count(self):
        """The number of mipmap levels, down to 1 x 1."""
        return len(self._shape)

    @property
    def height(self):
        """Level 0's height in texels."""
        return int(self._shape[0, 0])

    @property
    def width(self):
        """Level 0's width in texels."""
        return int(self._shape[0, 1])

    def level(self, k):
        """Mipmap level k as an image.

        Parameters
        ----------
        k : int
            0 (the image as given) to ``level_count - 1`` (1 x 1).

        Returns
        -------
        numpy.ndarray
            (h, w, 4) uint8, row 0 at the top: a read-only view of `texels`.
        """
        height, width = (int(n) for n in self._shape[k])
        start = int(self._offsets[k])
        return self._texels[start:start + height * width].reshape(height, width, 4)[::-1]

    @property
    def image(self):
        """Level 0: the (H, W, 4) uint8 image as given, row 0 at the top."""
        return self.level(0)

    def __repr__(self):
        what = repr(self.source) if self.source else f"{self.height} x {self.width} image"
        return f"Texture({what}, filter={self._filter!r}, wrap={self._wrap!r})"
