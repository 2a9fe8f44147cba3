"""Checks shared by the public constructors.

Each check takes the argument's name (as the user wrote it, e.g.
"Material.diffuse") and the error class to raise, and returns the value
converted to the type the renderer stores. Nothing compiled runs before these
checks have passed: a bad index reaching a Numba kernel would corrupt memory
rather than raise.
"""

import math
import numbers

import numpy as np

from .errors import RasterTypeError


def choice(name, value, valid, error):
    """A string that must be one of `valid`."""
    if not isinstance(value, str) or value not in valid:
        raise error(f"{name} must be one of {', '.join(repr(v) for v in valid)}; got {value!r}")
    return value


def real(name, value, error):
    """A finite real number, as a float."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise RasterTypeError(f"{name} must be a real number; got {value!r} ({type(value).__name__})")
    value = float(value)
    if not math.isfinite(value):
        raise error(f"{name} must be finite; got {value!r}")
    return value


def vector(name, value, length, error):
    """A sequence of `length` finite real numbers, as a float64 array."""
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise RasterTypeError(f"{name} must be {length} real numbers; got {value!r}") from None
    if array.shape != (length,):
        raise RasterTypeError(f"{name} must be {length} real numbers; got {value!r}")
    if not np.all(np.isfinite(array)):
        raise error(f"{name} must be {length} finite numbers; got {value!r}")
    return array


def rgb(name, value, error):
    """Three finite non-negative numbers, as a float64 array."""
    array = vector(name, value, 3, error)
    if np.any(array < 0):
        raise error(f"{name} must be three finite non-negative numbers; got {value!r}")
    return array


def positive_int(name, value, error):
    """A positive integer (bools and floats are refused)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise RasterTypeError(f"{name} must be a positive integer; got {value!r} ({type(value).__name__})")
    if value <= 0:
        raise error(f"{name} must be a positive integer; got {value!r}")
    return int(value)


def matrix4(name, value, error):
    """A finite 4x4 matrix, as a float64 array."""
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise RasterTypeError(f"{name} must be a 4x4 matrix of real numbers") from None
    if array.shape != (4, 4):
        raise RasterTypeError(f"{name} must be a 4x4 matrix; got shape {array.shape}")
    bad = np.argwhere(~np.isfinite(array))
    if len(bad):
        i, j = bad[0]
        raise error(f"{name}[{i}][{j}] must be finite; got {array[i, j]!r}")
    return array
