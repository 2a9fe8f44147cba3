"""Checks shared by the public constructors.

Each check takes the argument's name (as the user wrote it, e.g.
"Material.diffuse") and the error class to raise, and returns the value
converted to the type the renderer stores. Nothing compiled runs before these
checks have passed: a bad index reaching a Numba kernel would corrupt memory
rather than raise.

Magnitudes are bounded as well as finite (limits.MAX_VALUE), so that no
product the pipeline forms can overflow to inf. Python's integers have no
bound: one too large for a float is refused with the argument's error, and
shown in messages by its size (a 4,300-digit one cannot even be printed).

Arrays a validated object keeps are `frozen`: their memory is an immutable
bytes object, so numpy refuses `flags.writeable = True` and nothing can change
them after their check. Copies and pickles go through the checks again
(`Checked`), since unpickled arrays are writable and a pickle may come from
anywhere.
"""

import math
import numbers

import numpy as np

from .errors import RasterTypeError, RasterValueError
from .pipeline.limits import MAX_ELEMENTS, MAX_VALUE

# Integers beyond this are shown by their size in messages, not digit by digit
SHOWN_DIGITS = 30


class _BigInteger:
    """A Python integer too long to print in a message, shown as its approximate value and digit count."""

    def __init__(self, value):
        self.log10 = math.log10(abs(value))  # exact enough for any size, unlike str()
        self.sign = "-" if value < 0 else ""

    def __repr__(self):
        exponent = math.floor(self.log10)
        return f"{self.sign}{10.0 ** (self.log10 - exponent):.3f}e+{exponent} (an integer of {exponent + 1} digits)"

    __str__ = __repr__


def show(value):
    """A value for a message: numpy scalars and arrays as plain Python numbers and lists, huge integers by size."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, (list, tuple)):
        shown = [show(v) for v in value]
        return shown if isinstance(value, list) else tuple(shown)
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) >= 10**SHOWN_DIGITS:
        return _BigInteger(value)
    return value


def frozen(array):
    """`array` copied into immutable memory: read-only, and numpy refuses to make it writable again."""
    array = np.ascontiguousarray(array)
    return np.frombuffer(array.tobytes(), dtype=array.dtype).reshape(array.shape)


def checked(attribute, check, doc=None):
    """A property that stores `check(value)` on every assignment, so no later change bypasses validation.

    Arrays are stored frozen, so they cannot be changed in place either.
    """
    private = "_" + attribute

    def set_value(self, value):
        value = check(value)
        if isinstance(value, np.ndarray):
            value = frozen(value)
        setattr(self, private, value)
    set_value.checks = True  # how Checked finds an object's checked attributes
    return property(lambda self: getattr(self, private), set_value, doc=doc)


def _restore(cls, values):
    instance = cls.__new__(cls)
    for name, value in values.items():
        setattr(instance, name, value)
    return instance


class Checked:
    """Base of classes whose state is their `checked` attributes: a copy or an unpickled object is built
    by assigning each again, so it is checked as the original was and its arrays are frozen again."""

    def __reduce__(self):
        names = [name for klass in reversed(type(self).__mro__) for name, value in vars(klass).items()
                 if isinstance(value, property) and getattr(value.fset, "checks", False)]
        return _restore, (type(self), {name: getattr(self, name) for name in names})


def choice(name, value, valid, error):
    """A string that must be one of `valid`."""
    if not isinstance(value, str) or value not in valid:
        raise error(f"{name} must be one of {', '.join(repr(v) for v in valid)}; got {show(value)!r}")
    return value


def _float(name, value, error):
    """float(value) of a real number, or `error` when it is an integer beyond the float range."""
    try:
        return float(value)
    except OverflowError:
        raise error(f"{name} must be finite; got {show(value)!r}, beyond the range of a float") from None


def real(name, value, error):
    """A finite real number, as a float."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise RasterTypeError(f"{name} must be a real number; got {show(value)!r} ({type(value).__name__})")
    value = _float(name, value, error)
    if not math.isfinite(value):
        raise error(f"{name} must be finite; got {value!r}")
    return value


def _is_real(value):
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))


def real_array(name, value, expected, error=RasterValueError):
    """`value` as an array when it holds real numbers (ints or floats; not bools, strings, complex).

    The array is not converted yet (it may be a view of the caller's data), so
    that sizes can be checked before a copy of a huge input is made. Python
    numbers numpy keeps as objects (integers beyond 64 bits, mixed kinds) are
    converted here: to float64, or `error` naming an integer beyond its range.
    """
    try:
        array = np.asarray(value)
    except OverflowError:  # an integer too large for the floats beside it
        array = np.asarray(value, dtype=object)
    except (TypeError, ValueError):  # ragged nested sequences
        raise RasterTypeError(f"{name} must be {expected}; got {show(value)!r}") from None
    if array.size == 0 and array.dtype.kind not in "iuf":
        array = array.astype(np.float64)  # [] has no dtype to speak of
    if array.dtype == object and all(_is_real(v) for v in array.flat):
        converted = np.empty(array.shape, dtype=np.float64)
        for index, v in np.ndenumerate(array):
            converted[index] = _float(name + "".join(f"[{i}]" for i in index), v, error)
        array = converted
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
    array = real_array(name, value, f"{length} real numbers", error)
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


def positive_int(name, value, error, maximum=MAX_ELEMENTS, reason=""):
    """A positive integer at most `maximum` (bools and floats are refused); `reason` says why that bound."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise RasterTypeError(f"{name} must be a positive integer; got {show(value)!r} ({type(value).__name__})")
    if value <= 0:
        raise error(f"{name} must be a positive integer; got {show(value)!r}")
    if value > maximum:
        raise error(f"{name} must be at most {maximum}{reason}; got {show(value)!r}")
    return int(value)


def matrix4(name, value, error):
    """A finite 4x4 matrix (entries at most MAX_VALUE in size), as a float64 array."""
    array = real_array(name, value, "a 4x4 matrix of real numbers", error)
    if array.shape != (4, 4):
        raise RasterTypeError(f"{name} must be a 4x4 matrix; got shape {array.shape}")
    array = np.array(array, dtype=np.float64)
    bounded(name, array, error)
    return array
