"""raster dataset: every input of a spec rendered from many views, with the exact camera of each image,
on one machine or a Dask cluster.

  spec.py     the spec file (TOML) -> Spec: the inputs, and the Recipe every image follows
  views.py    the camera, lights and materials of each view, drawn from the seed
  work.py     the unit of work (one input, a chunk of its views) and the task that renders it on a worker
  run.py      the client: plan (skip what is complete), run on Dask or in this process, write the index
  index.py    OUT/index.parquet and index.jsonl: a row per image; load_index
  formats.py  what trainers read, from the index: BOP, nerfstudio, COLMAP, NeRF-synthetic (run.export)
  command.py  `raster dataset` on the command line
  defaults.py the defaults the API and the command line share (plain Python: no NumPy, no Numba)

`render(spec_or_path, out, client=None)` runs a spec (run.py says how); `load_index(out)` returns the index
as a pandas DataFrame. Dask (distributed), pandas and pyarrow are the extra `raster[cluster]`; importing
this package does not import them.
"""

from typing import TYPE_CHECKING

from .command import add_dataset_parser, run_dataset

if TYPE_CHECKING:  # what the lazy names below are, for type checkers and the API reference
    from .formats import FORMATS
    from .index import COLUMNS, load_index
    from .run import DatasetError, Summary, export, render
    from .spec import Spec, SpecError, read_spec

# Loaded at first use: the runner and the spec import the renderer (Numba), which building raster's
# command line (`raster --help`, `raster info`) does not need.
_LAZY = {"FORMATS": "formats", "export": "run", "COLUMNS": "index", "load_index": "index", "DatasetError": "run", "Summary": "run", "render": "run",
         "Spec": "spec", "SpecError": "spec", "read_spec": "spec"}


def __getattr__(name):
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(f"{__name__}.{_LAZY[name]}"), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = ["render", "load_index", "export", "FORMATS", "read_spec", "Spec", "SpecError", "DatasetError", "Summary", "COLUMNS",
           "add_dataset_parser", "run_dataset"]
