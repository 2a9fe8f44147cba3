"""Numba's njit for the engine's kernels: each one cached in raster's own folder (raster/_numba_cache.py).

Numba fixes a function's cache folder when it is decorated, from numba.config.CACHE_DIR. Every
kernel of this package is decorated by this njit, which sets that folder for the decoration alone,
so the kernels cache in raster's folder whichever module imports them first (raster imports the
engine only when a render needs it), and the caller's own cached functions stay where Numba puts them.
"""

import numba

from .. import _numba_cache


def njit(*args, **options):
    """numba.njit, with the function cached (cache=True) in raster's folder."""
    if args and callable(args[0]):  # @njit without options
        return njit(**options)(args[0])

    def decorate(function):
        with _numba_cache.kernels():
            return numba.njit(*args, **options)(function)
    return decorate
