"""A Renderer's settings and their checks: samples, color_space, alpha.

Plain Python (NumPy for its scalar types), so that a scene file's [render] table is checked as the
Renderer checks it without loading the compiled engine (`raster info` does not need it). The sample
counts are rasterize.SAMPLE_POSITIONS's rows (tests/test_pipeline.py holds them equal).
"""

import numpy as np

from .errors import RasterTypeError, RenderError
from .validate import choice, show

SAMPLE_COUNTS = (1, 2, 4, 8, 16)  # anti-aliasing samples per pixel: the standard positions' counts
COLOR_SPACES = ("linear", "srgb")


def check_samples(value):
    """`samples` as an int of SAMPLE_COUNTS, or RasterTypeError / RenderError naming it."""
    counts = ", ".join(map(str, SAMPLE_COUNTS))
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise RasterTypeError(f"Renderer samples must be an integer, one of {counts}; got {show(value)!r}")
    if int(value) not in SAMPLE_COUNTS:
        raise RenderError(f"Renderer samples must be one of {counts}; got {show(value)}")
    return int(value)


def check_color_space(value):
    return choice("Renderer color_space", value, COLOR_SPACES, RenderError)


def check_alpha(value):
    if not isinstance(value, (bool, np.bool_)):
        raise RasterTypeError(f"Renderer alpha must be True or False; got {value!r}")
    return bool(value)


CHECKS = {"samples": check_samples, "color_space": check_color_space, "alpha": check_alpha}
