"""Image: the finished frame handed to the user.

`Frame` holds the render's outputs as plain arrays, row 0 at the top:
  color     (H, W, 3) uint8    round(255 * clamp(colour, 0, 1)), no gamma (sRGB-encoded when the renderer's
                               color_space is "srgb"); the average of the pixel's samples' colours, each clamped
  alpha     (H, W)    uint8    the share of the pixel's samples some face covers, round(255 share)
  depth     (H, W)    float32  eye-space distance along the view axis, 0.0 where nothing was drawn
  object_id (H, W)    int32    index of the object seen (Scene.add's return), -1 for background
  normals   (H, W, 3) float32  eye-space unit normals (zero for background), or None unless asked for
Depth, object ids and normals are those of the pixel centre, whatever the number of samples.
The arrays belong to the frame: a later render does not change them.
"""

import io
import os

import numpy as np

from .errors import RasterTypeError, RasterValueError

# The formats Frame.save writes (encoded by Pillow through imageio).
SAVE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp")


class Frame:
    """The colour, depth and object-id images of one render."""

    def __init__(self, color, depth, object_id, normals=None, alpha=None):
        self.color = color
        self.depth = depth
        self.object_id = object_id
        self.normals = normals
        # without samples to count, a pixel is covered wholly or not at all
        self.alpha = alpha if alpha is not None else np.where(object_id >= 0, 255, 0).astype(np.uint8)

    @property
    def rgba(self):
        """(H, W, 4) uint8: the colour and alpha (straight colour if the renderer was made with alpha=True)."""
        return np.concatenate([self.color, self.alpha[:, :, None]], axis=2)

    @property
    def width(self):
        return self.color.shape[1]

    @property
    def height(self):
        return self.color.shape[0]

    def save(self, path, alpha=False):
        """Write the colour image, whole or not at all; the format follows the suffix (SAVE_SUFFIXES).

        alpha=True writes RGBA, to a .png (rgba: for straight colour, render with Renderer(..., alpha=True)).
        """
        from .io.output import encode_image, write_bytes

        if not isinstance(path, (str, os.PathLike)):
            raise RasterTypeError(f"Frame.save path must be a str or os.PathLike; got {type(path).__name__}")
        path = os.fspath(path)
        if not isinstance(path, str):
            raise RasterTypeError(f"Frame.save path must be a str or os.PathLike of str; got {path!r}")
        extension = os.path.splitext(path)[1].lower()
        if extension not in SAVE_SUFFIXES:
            raise RasterValueError(f"Frame.save: {path!r} has {f'the suffix {extension}' if extension else 'no suffix'}"
                                   f"; expected one of {', '.join(SAVE_SUFFIXES)}")
        if not isinstance(alpha, (bool, np.bool_)):
            raise RasterTypeError(f"Frame.save alpha must be True or False; got {alpha!r}")
        if alpha and extension != ".png":
            holder = "JPEG has" if extension in (".jpg", ".jpeg") else f"{extension} here has"
            raise RasterValueError(f"Frame.save: {path!r}: alpha=True needs a .png ({holder} no alpha channel)")
        if "\0" in path:
            raise RasterValueError(f"Frame.save: {path!r} holds a NUL byte, which no file name can")
        write_bytes(path, encode_image(self.rgba if alpha else self.color, extension))

    def _repr_png_(self):
        import imageio.v3 as iio

        buffer = io.BytesIO()
        iio.imwrite(buffer, self.color, extension=".png")
        return buffer.getvalue()

    def __repr__(self):
        drawn = int(np.count_nonzero(self.object_id >= 0))
        return f"<Frame {self.width}x{self.height}, {drawn} pixels drawn>"
