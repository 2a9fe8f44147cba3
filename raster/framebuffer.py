"""Framebuffer: the per-pixel buffers a Renderer owns and reuses every frame.

  zbuf (H, W) float32  window depth of the nearest fragment (cleared to 1.0 per tile)
  vis  (H, W) int32    visibility buffer: the face seen at each pixel, -1 for none
Each frame's outputs (color uint8 x 3, depth float32, object_id int32) are
allocated fresh so a returned Frame never changes. Together that is
BYTES_PER_PIXEL bytes per pixel, plus 12 for the optional normals image.

The sizes are checked against the memory the system has available before
anything is allocated: on Linux an allocation larger than that usually
succeeds and the process is killed later, when the pages are first written.
"""

import numpy as np

from .clip import MAX_SIZE
from .errors import RenderError
from .validate import positive_int

BUFFER_BYTES_PER_PIXEL = 4 + 4  # zbuf, vis
OUTPUT_BYTES_PER_PIXEL = 3 + 4 + 4  # color, depth, object_id
BYTES_PER_PIXEL = BUFFER_BYTES_PER_PIXEL + OUTPUT_BYTES_PER_PIXEL
NORMALS_BYTES_PER_PIXEL = 12


def available_memory():
    """Bytes the system can still hand out (Linux's MemAvailable), or None where that is unknown."""
    try:
        with open("/proc/meminfo") as meminfo:
            for line in meminfo:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    return None


def check_memory(needed, what):
    """Raise RenderError, naming `needed` bytes, when the system has less than that available."""
    available = available_memory()
    if available is not None and needed > available:
        raise RenderError(f"{what} needs {needed:,} bytes, but only {available:,} bytes of memory are available")


def check_size(width, height):
    """Validated (width, height): positive integers up to MAX_SIZE."""
    width = positive_int("width", width, RenderError)
    height = positive_int("height", height, RenderError)
    for name, value in (("width", width), ("height", height)):
        if value > MAX_SIZE:
            raise RenderError(f"{name} must be at most {MAX_SIZE} pixels (the fixed-point range of the "
                              f"rasterizer); got {value}")
    return width, height


class Framebuffer:
    """The depth and visibility buffers of a width x height render."""

    def __init__(self, width, height):
        self.width, self.height = check_size(width, height)
        pixels = self.width * self.height
        # the outputs of the first frame are counted too: a renderer that cannot produce one is of no use
        check_memory(pixels * BYTES_PER_PIXEL, f"a {self.width}x{self.height} render")
        try:
            self.zbuf = np.empty((self.height, self.width), dtype=np.float32)
            self.vis = np.empty((self.height, self.width), dtype=np.int32)
        except MemoryError:
            raise RenderError(f"a {self.width}x{self.height} render needs {pixels * BYTES_PER_PIXEL:,} bytes of "
                              f"buffers, which could not be allocated") from None

    def outputs(self, want_normals):
        """Fresh output arrays for one frame: color, depth, object_id, normals (or a 1x1 placeholder)."""
        shape = (self.height, self.width)
        needed = self.width * self.height * (OUTPUT_BYTES_PER_PIXEL + (NORMALS_BYTES_PER_PIXEL if want_normals else 0))
        what = f"a {self.width}x{self.height} frame's output images"
        check_memory(needed, what)
        try:
            color = np.empty(shape + (3,), dtype=np.uint8)
            depth = np.empty(shape, dtype=np.float32)
            object_id = np.empty(shape, dtype=np.int32)
            normals = np.empty(shape + (3,) if want_normals else (1, 1, 3), dtype=np.float32)
        except MemoryError:
            raise RenderError(f"{what} need {needed:,} bytes, which could not be allocated") from None
        return color, depth, object_id, normals
