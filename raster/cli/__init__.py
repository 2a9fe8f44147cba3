"""The command line: `raster render | info | view | dataset | demo` (command.py), the worker processes that
render inputs side by side (jobs.py), the numeric options' parsers (options.py) and the lecture's demo
(demo.py)."""

import os

# Before NumPy is imported (raster's package import does not import it): the command line multiplies no
# large matrices, and one BLAS thread spares the process, and each worker process it starts, the 0.16 s of
# CPU that OpenBLAS's idle threads spend spinning after they start (measured on the 2-core development
# machine: `python -c "import numpy"` 0.35 s of CPU, 0.19 s with one thread). A value the user set is kept.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from .command import main  # noqa: E402

__all__ = ["main"]
