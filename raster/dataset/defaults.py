"""The defaults a dataset run shares between its API (run.render) and its command line (command.py).

Plain Python, so that building raster's argument parser imports neither NumPy nor Numba.
"""

DEFAULT_CHUNK = 8  # views per unit: a mesh is loaded once per unit, and progress is reported per unit
DEFAULT_TIMEOUT = 30.0  # seconds to reach a scheduler
SINGLE_PROCESS = "single-process"  # the client that renders in this process, without Dask
