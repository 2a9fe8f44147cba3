"""raster dataset: every input of a spec rendered from many views, with the exact camera of each image,
on one machine or a Dask cluster.

  spec.py     the spec file (TOML) -> Spec: the inputs, and the Recipe every image follows
  views.py    the camera, lights and materials of each view, drawn from the seed
  work.py     the unit of work (one input, a chunk of its views) and the task that renders it on a worker
  run.py      the client: plan (skip what is complete), run on Dask or in this process, write the index
  index.py    OUT/index.parquet and index.jsonl: a row per image; load_index
  command.py  `raster dataset` on the command line

`render(spec_or_path, out, client=None)` runs a spec (run.py says how); `load_index(out)` returns the index
as a pandas DataFrame. Dask (distributed), pandas and pyarrow are the extra `raster[cluster]`; importing
this package does not import them.
"""

from .command import add_dataset_parser, run_dataset
from .index import COLUMNS, load_index
from .run import DatasetError, Summary, render
from .spec import Spec, SpecError, read_spec

__all__ = ["render", "load_index", "read_spec", "Spec", "SpecError", "DatasetError", "Summary", "COLUMNS",
           "add_dataset_parser", "run_dataset"]
