"""The command line: `raster render | info | view | dataset | demo` (command.py), the worker processes that
render inputs side by side (jobs.py), the numeric options' parsers (options.py) and the lecture's demo
(demo.py)."""

from .command import main

__all__ = ["main"]
