"""Framebuffer: the per-pixel buffers a Renderer owns and reuses every frame.

  zbuf (H, W) float32  window depth of the nearest fragment (cleared to 1.0 per tile)
  vis  (H, W) int32    visibility buffer: the face seen at each pixel, -1 for none
Each frame's outputs (color uint8 x 3, depth float32, object_id int32) are
allocated fresh so a returned Frame never changes. Together that is
BYTES_PER_PIXEL bytes per pixel, plus 12 for the optional normals image.
"""

import numpy as np

from .clip import MAX_SIZE
from .errors import RenderError
from .validate import positive_int

BYTES_PER_PIXEL = 4 + 4 + 3 + 4 + 4
NORMALS_BYTES_PER_PIXEL = 12


def check_size(width, height):
    """Validated (width, height): positive integers up to MAX_SIZE."""
    width = positive_int("width", width, RenderError)
    height = positive_int("height", height, RenderError)
    for name, value in (("width", width), ("height", height)):
        if value > MAX_SIZE:
            raise RenderError(f"{name} must be at most {MAX_SIZE} pixels; got {value} "
                              f"(a {width}x{height} frame would need {width * height * BYTES_PER_PIXEL:,} bytes "
                              f"of buffers)")
    return width, height


class Framebuffer:
    """The depth and visibility buffers of a width x height render."""

    def __init__(self, width, height):
        self.width, self.height = check_size(width, height)
        needed = self.width * self.height * BYTES_PER_PIXEL
        try:
            self.zbuf = np.empty((self.height, self.width), dtype=np.float32)
            self.vis = np.empty((self.height, self.width), dtype=np.int32)
        except MemoryError:
            raise RenderError(f"a {self.width}x{self.height} render needs {needed:,} bytes of buffers, "
                              f"which could not be allocated") from None

    def outputs(self, want_normals):
        """Fresh output arrays for one frame: color, depth, object_id, normals (or a 1x1 placeholder)."""
        shape = (self.height, self.width)
        try:
            color = np.empty(shape + (3,), dtype=np.uint8)
            depth = np.empty(shape, dtype=np.float32)
            object_id = np.empty(shape, dtype=np.int32)
            normals = np.empty(shape + (3,) if want_normals else (1, 1, 3), dtype=np.float32)
        except MemoryError:
            raise RenderError(f"a {self.width}x{self.height} frame needs {self.width * self.height * 11:,} bytes "
                              f"of output images, which could not be allocated") from None
        return color, depth, object_id, normals
