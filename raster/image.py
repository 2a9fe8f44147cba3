"""Image: the finished frame handed to the user.

`Frame` holds the render's outputs as plain arrays, row 0 at the top, an attribute per row of
raster/aovs.py's AOV_TABLE (None for an AOV the render was not asked for); today:
  color     (H, W, 3) uint8    round(255 * clamp(colour, 0, 1)), no gamma (sRGB-encoded when the renderer's
                               color_space is "srgb"); the average of the pixel's samples' colours, each clamped
  alpha     (H, W)    uint8    the share of the pixel's samples some face covers, round(255 share)
  depth     (H, W)    float32  eye-space distance along the view axis, 0.0 where nothing was drawn
  object_id (H, W)    int32    index of the object seen (Scene.add's return), -1 for background
  normals   (H, W, 3) float32  eye-space unit normals (zero for background), or None unless asked for
  mask      (N, H, W) bool     each of the N objects' amodal mask (the pixel centres it covers as if
                               nothing hid it), or None unless asked for
  object_coordinates (H, W, 3) float32  the visible point in its object's own frame, NaN on background,
                               or None unless asked for (raster/surface.py)
  face_id   (H, W)    int32    the face seen, its row in its object's Mesh.faces, -1 for background
  uv        (H, W, 2) float32  texture coordinates of the point seen (Mesh.uv's), NaN where none
Depth, object and face ids, normals, uv and masks are those of the pixel centre, whatever the number of samples.
The arrays belong to the frame: a later render does not change them.
"""

import io
import os

import numpy as np

from .aovs import AOV_TABLE
from .errors import RasterTypeError, RasterValueError
from .io.output import ALPHA_SUFFIXES, IMAGE_SUFFIXES, encode_image, image_format, listed, write_bytes

# The formats Frame.save writes: the still images of output.IMAGE_FORMATS
SAVE_SUFFIXES = IMAGE_SUFFIXES


class Frame:
    """The images of one render, as plain numpy arrays, row 0 at the top.

    Made by `Renderer.render`; the arrays are the frame's own (a later render does not change them).
    A Frame shows itself in a notebook (as a PNG).

    Parameters
    ----------
    color : numpy.ndarray
        (H, W, 3) uint8.
    depth : numpy.ndarray
        (H, W) float32.
    object_id : numpy.ndarray
        (H, W) int32.
    normals : numpy.ndarray, optional
        (H, W, 3) float32, or None.
    alpha : numpy.ndarray, optional
        (H, W) uint8; None: 255 where `object_id` >= 0, else 0.
    aovs : numpy.ndarray, optional
        Keyword arguments: any other row of ``raster.aovs.AOV_TABLE``, by its attribute (None when not
        made).

    Attributes
    ----------
    color : numpy.ndarray
        (H, W, 3) uint8: round(255 clamp(colour, 0, 1)), no gamma (sRGB-encoded when the renderer's
        color_space is "srgb"); the average of the pixel's samples' colours, each clamped. A Renderer's
        frame: a view of `rgba` (not C-contiguous: ``numpy.ascontiguousarray`` where a library needs it).
    alpha : numpy.ndarray
        (H, W) uint8: the share of the pixel's samples some face covers, round(255 share); a view of
        `rgba` too.
    depth : numpy.ndarray
        (H, W) float32: eye-space distance along the view axis, 0.0 where nothing was drawn.
    object_id : numpy.ndarray
        (H, W) int32: the index of the object seen (`Scene.add`'s return), -1 for background.
    normals : numpy.ndarray or None
        (H, W, 3) float32 eye-space unit normals (zero for background), or None unless asked for.
    mask : numpy.ndarray or None
        (objects, H, W) bool: each object's amodal mask, the pixel centres it covers as if nothing hid it
        (so with one sample a pixel it holds every pixel `object_id` shows it at), or None unless asked for
        (``aovs=("mask",)``).
    object_coordinates : numpy.ndarray or None
        (H, W, 3) float32: the point seen at each pixel in its object's own frame (before its
        world_from_object), NaN on background, or None unless asked for.
    face_id : numpy.ndarray or None
        (H, W) int32: the face seen, its row in its object's `Mesh.faces`, -1 for background, or None
        unless asked for.
    uv : numpy.ndarray or None
        (H, W, 2) float32: the texture coordinates of the point seen (its mesh's uv, v = 0 at the image's
        bottom, perspective-correct at the pixel centre), NaN on background and on a mesh without uv, or
        None unless asked for.
    rgba : numpy.ndarray
        (H, W, 4) uint8: `color` and `alpha` together, the one image a Renderer writes (no copy).
    width, height : int
        The image size in pixels.

    Examples
    --------
    >>> import raster
    >>> scene = raster.Scene(lights=[raster.Light()])
    >>> scene.add(raster.primitives.icosphere(2))
    0
    >>> camera = scene.frame()
    >>> frame = raster.render(scene, 40, 30)
    >>> frame.width, frame.height, frame.rgba.shape
    (40, 30, (30, 40, 4))
    >>> int(frame.alpha[0, 0]), int(frame.alpha[15, 20])      # background, and the sphere's centre
    (0, 255)
    >>> bool(frame.depth[15, 20] > 0), float(frame.depth[0, 0])
    (True, 0.0)
    """

    def __init__(self, color, depth, object_id, normals=None, alpha=None, **aovs):
        # an AOV of the table beyond these is given by its attribute's name
        attributes = {aov.attribute for aov in AOV_TABLE}
        unknown = sorted(set(aovs) - attributes)
        if unknown:
            raise RasterTypeError(f"Frame got {unknown[0]!r}, which is no AOV's attribute; expected any of "
                                  f"{', '.join(sorted(attributes))}")
        aovs.update(color=color, depth=depth, object_id=object_id, normals=normals, alpha=alpha)
        for aov in AOV_TABLE:
            setattr(self, aov.attribute, aovs.get(aov.attribute))
        if self.alpha is None:
            # without samples to count, a pixel is covered wholly or not at all
            self.alpha = np.where(object_id >= 0, 255, 0).astype(np.uint8)

    @property
    def rgba(self):
        """(H, W, 4) uint8: the colour and alpha (straight colour if the renderer was made with alpha=True).

        Returns
        -------
        numpy.ndarray
            `color` with `alpha` as its fourth channel: the image both are views of when they are (as a
            Renderer's frames are: no copy, writing to it writes to them), else a new array.
        """
        base = self.color.base
        if (isinstance(base, np.ndarray) and base is self.alpha.base and base.ndim == 3 and base.shape[2] == 4
                and base[..., :3].__array_interface__ == self.color.__array_interface__
                and base[..., 3].__array_interface__ == self.alpha.__array_interface__):
            return base
        return np.concatenate([self.color, self.alpha[:, :, None]], axis=2)

    @property
    def width(self):
        """The image width in pixels."""
        return self.color.shape[1]

    @property
    def height(self):
        """The image height in pixels."""
        return self.color.shape[0]

    def save(self, path, alpha=False):
        """Write the colour image, whole or not at all; the format follows the suffix.

        The image is encoded in memory and written under a temporary name, fsynced and renamed, so
        that a failure (a full disk) leaves nothing under `path`.

        Parameters
        ----------
        path : str or os.PathLike
            The file to write: a still format of ``raster.io.output.IMAGE_FORMATS`` (``SAVE_SUFFIXES``:
            .png, .jpg, .jpeg, .bmp), the ones ``raster render -o`` writes too.
        alpha : bool
            Write RGBA (`rgba`), to a .png only. For straight colour, render with
            ``Renderer(..., alpha=True)``.

        Raises
        ------
        RasterValueError
            Another suffix (the supported ones are listed), `alpha` with a suffix other than .png, a NUL
            byte in `path`.
        RasterTypeError
            `path` is not a str or os.PathLike of str, or `alpha` not a bool.
        OSError
            The file could not be written (naming `path`); nothing is left under that name.

        Examples
        --------
        >>> import os, tempfile, raster
        >>> frame = raster.render(raster.Scene(), 8, 8)
        >>> folder = tempfile.mkdtemp()
        >>> frame.save(os.path.join(folder, "out.png"), alpha=True)
        >>> sorted(os.listdir(folder))
        ['out.png']
        """
        if not isinstance(path, (str, os.PathLike)):
            raise RasterTypeError(f"Frame.save path must be a str or os.PathLike; got {type(path).__name__}")
        path = os.fspath(path)
        if not isinstance(path, str):
            raise RasterTypeError(f"Frame.save path must be a str or os.PathLike of str; got {path!r}")
        extension = os.path.splitext(path)[1].lower()
        if extension not in SAVE_SUFFIXES:
            animation = image_format(path) is not None
            raise RasterValueError(f"Frame.save: {path!r} has {f'the suffix {extension}' if extension else 'no suffix'}"
                                   f"{', an animation of many frames' if animation else ''}; expected one of "
                                   f"{', '.join(SAVE_SUFFIXES)}")
        if not isinstance(alpha, (bool, np.bool_)):
            raise RasterTypeError(f"Frame.save alpha must be True or False; got {alpha!r}")
        if alpha and extension not in ALPHA_SUFFIXES:
            raise RasterValueError(f"Frame.save: {path!r}: alpha=True needs a {listed(ALPHA_SUFFIXES)} "
                                   f"({image_format(path).name} has no alpha channel)")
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
