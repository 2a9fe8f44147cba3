"""The errors of a dataset run that cannot start or go on (a bad spec is a spec.SpecError).

  DatasetError   the run cannot start: Dask missing, a scheduler that does not answer, bad arguments, sizes
                 beyond what the index, the memory or the disk can hold
  LockError      another run holds OUT's lock (lock.py)
  OutsideError   a path that would be written outside OUT (paths.py)
"""

from ..errors import RasterValueError


class DatasetError(RasterValueError):
    """A dataset run that cannot start: Dask missing, a scheduler that does not answer, sizes beyond bounds.

    Also a bad argument of `render` (a chunk, workers or threads that are not positive integers) and an
    output folder that cannot be made.
    """


class LockError(DatasetError):
    """Another `raster dataset` run holds the lock of the output folder."""


class OutsideError(DatasetError):
    """A path that would be written outside the dataset's folder."""
