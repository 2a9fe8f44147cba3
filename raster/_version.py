"""raster's version, in one place: pyproject.toml reads it from here and raster.__version__ is it."""

__version__ = "0.1.0"
