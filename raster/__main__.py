"""`python -m raster ...`: the same command as the `raster` console script (raster/cli/command.py)."""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
