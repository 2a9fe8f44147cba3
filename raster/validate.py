"""Checks shared by the public constructors.

Each check takes the argument's name (as the user wrote it, e.g.
"Material.diffuse") and the error class to raise, and returns the value
converted to the type the renderer stores. Nothing compiled runs before these
checks have passed: a bad index reaching a Numba kernel would corrupt memory
rather than raise.

Magnitudes are bounded as well as finite (limits.MAX_VALUE), so that no
product the pipeline forms can overflow to inf.
"""

import math
import numbers

import numpy as np

from .errors import RasterTypeError
from .limits import MAX_VALUE


def show(value):
    """A value for a message: numpy scalars and arrays as plain Python numbers and lists."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    return value


def checked(attribute, check):
    """A property that stores `check(value)` on every assignment, so no later change bypasses validation.

    Arrays are stored read-only, so they cannot be changed in place either.
    """
    private = "_" + attribute

    def set_value(self, value):
        value = check(value)
        if isinstance(value, np.ndarray):
            value.flags.writeable = False
        setattr(self, private, value)
    return property(lambda self: getattr(self, private), set_value)


def choice(name, value, valid, error):
    """A string that must be one of `valid`."""
    if not isinstance(value, str) or value not in valid:
        raise error(f"{name} must be one of {', '.join(repr(v) for v in valid)}; got {show(value)!r}")
    return value


def real(name, value, error):
    """A finite real number, as a float."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise RasterTypeError(f"{name} must be a real number; got {show(value)!r} ({type(value).__name__})")
    value = float(value)
    if not math.isfinite(value):
        raise error(f"{name} must be finite; got {value!r}")
    return value


def real_array(name, value, expected):
    """`value` as an array when it holds real numbers (ints or floats; not bools, strings, complex).

    The array is not converted yet (it may be a view of the caller's data), so
    that sizes can be checked before a copy of a huge input is made.
    """
    try:
        array = np.asarray(value)
    except (TypeError, ValueError):  # ragged nested sequences
        raise RasterTypeError(f"{name} must be {expected}; got {value!r}") from None
    if array.size == 0 and array.dtype.kind not in "iuf":
        array = array.astype(np.float64)  # [] has no dtype to speak of
    if array.dtype.kind not in "iuf":
        raise RasterTypeError(f"{name} must be {expected}; got dtype {array.dtype}")
    return array


def bounded(name, array, error, limit=MAX_VALUE):
    """Check every element of `array` is finite and at most `limit` in absolute value; name the first that is not."""
    bad = ~(np.abs(array) <= limit)
    if bad.any():
        index = tuple(int(i) for i in np.argwhere(bad)[0])
        where = "".join(f"[{i}]" for i in index)
        value = float(array[index])
        what = "finite" if not math.isfinite(value) else f"at most {limit:g} in absolute value"
        raise error(f"{name}{where} must be {what}; got {value!r}")


def vector(name, value, length, error):
    """A sequence of `length` finite real numbers, each at most MAX_VALUE in size, as a float64 array."""
    array = real_array(name, value, f"{length} real numbers")
    if array.shape != (length,):
        raise RasterTypeError(f"{name} must be {length} real numbers; got {show(value)!r}")
    array = np.array(array, dtype=np.float64)
    bounded(name, array, error)
    return array


def rgb(name, value, error):
    """Three finite non-negative numbers (at most MAX_VALUE), as a float64 array."""
    array = vector(name, value, 3, error)
    negative = np.flatnonzero(array < 0)
    if len(negative):
        i = negative[0]
        raise error(f"{name} must be three non-negative numbers; got {array.tolist()} ({name}[{i}] = {float(array[i])!r})")
    return array


def positive_int(name, value, error):
    """A positive integer (bools and floats are refused)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise RasterTypeError(f"{name} must be a positive integer; got {show(value)!r} ({type(value).__name__})")
    if value <= 0:
        raise error(f"{name} must be a positive integer; got {show(value)!r}")
    return int(value)


def matrix4(name, value, error):
    """A finite 4x4 matrix (entries at most MAX_VALUE in size), as a float64 array."""
    array = real_array(name, value, "a 4x4 matrix of real numbers")
    if array.shape != (4, 4):
        raise RasterTypeError(f"{name} must be a 4x4 matrix; got shape {array.shape}")
    array = np.array(array, dtype=np.float64)
    bounded(name, array, error)
    return array
