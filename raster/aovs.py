"""AOVs: the images a render makes of a frame, one row each of AOV_TABLE, the one list of them.

A row says, for one image of a Frame:
  name        its canonical name: Renderer.render(scene, aovs=...), `raster render --aov`, a dataset spec's
              `aov`, the viewer's "Show" menu
  aliases     other spellings accepted wherever a name is: the short names of the files, which `--aov` and
              dataset specs were written with ("normal", "id")
  attribute   the Frame's attribute, and the field of layout.Outputs the shading stage writes it into
  dtype       its element type; an image is (H, W) + `shape` of it, row 0 at the top
  shape       per pixel: () for one value, (3,) for a vector
  background  its value where no face is seen (None: the scene's background colour, encoded)
  always      made by every render; else only when asked for (a placeholder of no pixels otherwise)
  stem        the middle of its files' names, IMAGE.STEM.npy beside IMAGE.png (None: no file of its own)
  files       what `raster render --aov` and `raster dataset` write beside each image: an AovFile each,
              its suffix (replacing the image's), its column in the dataset's index, `content`, the
              function of the Frame giving the array written (a .npy as is, a .png through
              io/output.py's image formats: uint8, or uint16 for a 16-bit PNG), and for an image its
              bytes a pixel (the dataset's bound on a view's least size)
  display     the viewer's (H, W, 3) uint8 picture of it, a function of the Frame; None: not shown
  packed      its channels are bytes of the packed RGBA image the kernels write with one store a pixel
              (layout.Outputs.rgba): colour's three, alpha's one; both always made
  per_object  an image per object of the scene, (N, H, W) + shape, made by the renderer after the tiles
              (no field of layout.Outputs): its files' suffixes hold {id}, one file per object
  derived     made by the renderer after the tiles from the frame's depth and ids and the scene
              (raster/surface.py), not by the kernels: no field of layout.Outputs either
  views       made from two views, not by a render of one (raster.flow; `raster dataset` and `raster
              render --frames N` make it for each view from its neighbours): Renderer.render refuses it
  needs       the drawn rows a derived one is made from beyond those every frame has: the kernels write
              them whenever it is asked for (handed out only when asked for themselves)

Everything else reads this table: layout.Outputs has a field per row, the framebuffer allocates them
and counts their bytes, Frame holds them, output.py writes their files, the command line's --aov, the
dataset's spec and index, and the viewer list and show them. A new AOV is a row here (with its
file and display functions beside it) and the branch of the shading stage (pipeline/shading.py) that
writes its field: `outputs.NAME`, whose `size` is 0 when the frame was not asked for it.

Only plain NumPy here: the compiled kernels read no constant of this module (Numba would freeze it into
the cached machine code), only the fields of layout.Outputs, which are part of their types.
"""

from typing import Callable, NamedTuple

import numpy as np

from .errors import RasterTypeError
from .validate import show

# the viewer's depth picture: nearest surface white, farthest this grey
FARTHEST_GREY = 0.2


class AovFile(NamedTuple):
    suffix: str          # replaces IMAGE.png's .png: ".depth.npy" is written as IMAGE.depth.npy
    column: str          # the dataset index's column holding its path
    content: Callable    # (Frame) -> the array the file holds (.npy), or the image's pixels (.png)
    pixel_bytes: int = 0  # an image's bytes a pixel before compression (a .npy: its row's bytes_per_pixel)


class Aov(NamedTuple):
    name: str
    aliases: tuple
    attribute: str
    dtype: type
    shape: tuple
    background: object
    always: bool
    stem: str
    files: tuple
    display: Callable
    packed: bool = False
    per_object: bool = False
    derived: bool = False
    views: bool = False
    needs: tuple = ()

    @property
    def drawn(self):
        """Whether the kernels write it (a field of layout.Outputs), not the renderer after them."""
        return not (self.per_object or self.derived or self.views)

    @property
    def bytes_per_pixel(self):
        """Bytes a pixel of its image (of each object's, for a per-object AOV)."""
        return np.dtype(self.dtype).itemsize * int(np.prod(self.shape, dtype=np.int64))


def depth_array(frame):
    return frame.depth.astype(np.float32)


def depth_preview(frame):
    """16-bit image of a depth map: the nearest surface 65535, the farthest 6553, background 0."""
    depth, drawn = frame.depth, frame.object_id >= 0  # not depth > 0: an orthographic camera sees behind its eye
    preview = np.zeros(depth.shape, dtype=np.uint16)
    if drawn.any():
        near, far = float(depth[drawn].min()), float(depth[drawn].max())
        scaled = (depth[drawn] - near) / (far - near) if far > near else np.zeros(int(drawn.sum()))
        preview[drawn] = np.round(65535.0 * (1.0 - 0.9 * scaled)).astype(np.uint16)
    return preview


def normal_image(frame):
    """8-bit image of eye-space normals as 0.5 n + 0.5; background black."""
    pixels = np.round((np.clip(frame.normals, -1.0, 1.0) * 0.5 + 0.5) * 255.0).astype(np.uint8)
    pixels[frame.object_id < 0] = 0
    return pixels


def object_id_array(frame):
    return frame.object_id.astype(np.int32)


def mask_images(frame):
    """8-bit images of each object's amodal mask, 255 inside (the object's id is its index)."""
    return [np.where(mask, 255, 0).astype(np.uint8) for mask in frame.mask]


def flow_forward(frame):
    return frame.flow[0].astype(np.float32)


def flow_backward(frame):
    return frame.flow[1].astype(np.float32)


def object_coordinates_array(frame):
    return frame.object_coordinates.astype(np.float32)


def face_id_array(frame):
    return frame.face_id.astype(np.int32)


def uv_array(frame):
    return frame.uv.astype(np.float32)


def show_color(frame):
    return frame.color


def show_depth(frame):
    """Nearest drawn pixel white, farthest FARTHEST_GREY, linear in eye-space depth; background black."""
    drawn = frame.object_id >= 0
    image = np.zeros(frame.depth.shape + (3,), dtype=np.uint8)
    depth = frame.depth[drawn]
    if depth.size:
        near, far = float(depth.min()), float(depth.max())
        scale = (1.0 - FARTHEST_GREY) / (far - near) if far > near else 0.0
        image[drawn] = np.round(255 * (1.0 - (depth - near) * scale)).astype(np.uint8)[:, None]
    return image


def show_normals(frame):
    """Eye-space normals as 0.5 n + 0.5; background black (normal_image, as a file holds it)."""
    return normal_image(frame)


def id_colours(count):
    """`count` distinct (count, 3) uint8 colours: hues a golden angle apart, saturation 0.65, value 0.95."""
    hue = (np.arange(count) * 0.61803398875) % 1.0
    sector = hue * 6.0
    channels = np.clip(np.abs((sector[:, None] + (0.0, 4.0, 2.0)) % 6.0 - 3.0) - 1.0, 0.0, 1.0)
    return np.round(255 * 0.95 * (1.0 - 0.65 + 0.65 * channels)).astype(np.uint8)


def show_object_id(frame):
    """One colour per object id (id_colours); background black."""
    drawn = frame.object_id >= 0
    image = np.zeros(frame.object_id.shape + (3,), dtype=np.uint8)
    ids = frame.object_id[drawn]
    if ids.size:
        image[drawn] = id_colours(int(ids.max()) + 1)[ids]
    return image


# In the order of their files: IMAGE.depth.*, IMAGE.normal.png, IMAGE.id.npy (the dataset index's columns
# and the digest that tells a rerun its views are current keep that order)
AOV_TABLE = (
    Aov("color", (), "color", np.uint8, (3,), None, True, None, (), show_color, packed=True),
    # the share of the pixel's samples some face covers, round(255 share)
    Aov("alpha", (), "alpha", np.uint8, (), 0, True, None, (), None, packed=True),
    # eye-space distance along the view axis
    Aov("depth", (), "depth", np.float32, (), 0.0, True, "depth",
        (AovFile(".depth.npy", "depth", depth_array), AovFile(".depth.png", "depth_preview", depth_preview, 2)),
        show_depth),
    # eye-space unit normals at the pixel centre
    Aov("normals", ("normal",), "normals", np.float32, (3,), 0.0, False, "normal",
        (AovFile(".normal.png", "normal", normal_image, 3),), show_normals),
    # the index of the object seen (Scene.add's return)
    Aov("object_id", ("id",), "object_id", np.int32, (), -1, True, "id",
        (AovFile(".id.npy", "id", object_id_array),), show_object_id),
    # each object's amodal mask: the pixel centres it covers as if nothing hid it (IMAGE.mask.ID.png)
    Aov("mask", (), "mask", np.bool_, (), False, False, "mask",
        (AovFile(".mask.{id}.png", "mask", mask_images, 1),), None, per_object=True),
    # the visible point in its object's own frame (before world_from_object): NOCS's input, Kubric's
    Aov("object_coordinates", (), "object_coordinates", np.float32, (3,), np.nan, False, "object_coordinates",
        (AovFile(".object_coordinates.npy", "object_coordinates", object_coordinates_array),), None,
        derived=True),
    # (2, H, W, 2): where each pixel's point projects in the next view and in the previous one, minus the pixel
    Aov("flow", (), "flow", np.float32, (2,), np.nan, False, "flow",
        (AovFile(".flow.npy", "flow", flow_forward), AovFile(".flow_backward.npy", "flow_backward", flow_backward)),
        None, views=True),
    # the face seen: its row in its object's Mesh.faces, -1 for background
    Aov("face_id", ("face",), "face_id", np.int32, (), -1, False, "face",
        (AovFile(".face.npy", "face", face_id_array),), None),
    # the texture coordinates of the point seen, as its mesh holds them (v = 0 at the image's bottom), NaN
    # on background and on a mesh without uv
    Aov("uv", (), "uv", np.float32, (2,), np.nan, False, "uv", (AovFile(".uv.npy", "uv", uv_array),), None,
        derived=True, needs=("face_id",)),
)

# every accepted spelling -> its row
AOVS = {spelling: aov for aov in AOV_TABLE for spelling in (aov.name,) + aov.aliases}
NAMES = tuple(aov.name for aov in AOV_TABLE)
# those written to files beside an image (--aov, a dataset's aov), and those the viewer shows
FILE_AOVS = tuple(aov.name for aov in AOV_TABLE if aov.files)
SHOWN = tuple(aov.name for aov in AOV_TABLE if aov.display is not None)
# the dataset index's columns of AOV files, in order
FILE_COLUMNS = tuple(file.column for aov in AOV_TABLE for file in aov.files)


def drawn_for(names):
    """The canonical names `names`, with the drawn rows their derived ones are made from (`needs`)."""
    return tuple(name for name in NAMES if name in names or any(name in AOVS[n].needs for n in names))


def spellings(names=NAMES):
    """The names in `names` and their aliases, for messages: "depth, normals (or normal), ..."."""
    return ", ".join(name + (f" (or {', '.join(AOVS[name].aliases)})" if AOVS[name].aliases else "")
                     for name in names)


def canonical(values, where, error, among=NAMES):
    """The AOVs `values` names (canonical names or aliases, each a row of `among`), as canonical names in
    the table's order, each once. A bare string is refused (it would be read letter by letter)."""
    if isinstance(values, str) or not hasattr(values, "__iter__"):
        raise RasterTypeError(f"{where} must be a sequence of AOV names, e.g. ('depth', 'normals'); "
                              f"got {show(values)!r}")
    names = set()
    for value in values:
        aov = AOVS.get(value) if isinstance(value, str) else None
        if aov is None or aov.name not in among:
            raise error(f"{where}: {show(value)!r} is not an AOV; expected any of {spellings(among)}")
        names.add(aov.name)
    return tuple(name for name in NAMES if name in names)
