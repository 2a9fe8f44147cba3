"""The dataset's index: one row per image, in OUT/index.parquet and OUT/index.jsonl (the same rows).

`COLUMNS` is the schema, in order (paths relative to OUT, with /; an AOV not asked for is null):

  input              string       the input file, relative to the spec's folder
  name               string       its folder in OUT
  view               int32        the view's number (its file name)
  image              string       the colour image, NAME/VVVV.png
  depth              string       NAME/VVVV.depth.npy: float32 eye-space depth, 0 = background
  depth_preview      string       NAME/VVVV.depth.png: 16-bit, nearest brightest
  normal             string       NAME/VVVV.normal.png: eye-space normals as 0.5 n + 0.5
  id                 string       NAME/VVVV.id.npy: int32 object ids, -1 = background
  mask               string       NAME/VVVV.mask.{id}.png: the pattern of the objects' amodal masks, one
                                  8-bit PNG per object id (255 inside)
  width, height      int32        pixels
  K                  3x3 float64  intrinsics, OpenCV convention (u right, v down, pixel centres at integers)
  world_from_camera  4x4 float64  the camera's pose, OpenGL axes (x right, y up, looking down -z); the
                                  OpenCV pose is world_from_camera @ diag(1, -1, -1, 1)
  near, far          float64      the clip planes, eye-space distances along the view axis
  seed               int64        the dataset's seed, from which the view, lights and materials were drawn
  object_names       map int32 -> string   object id (as in the id image) -> the part's name
  objects            list of struct        per object, in id order (object_stats): id, name,
                                  world_from_object (4x4), bbox_visib and bbox_amodal ([x, y, w, h] pixels,
                                  [-1, -1, -1, -1] for none), px_count_visib and px_count_all (its pixels
                                  seen, and in its amodal mask), visib_fract (their ratio, 0 when it has
                                  none; the amodal ones null unless the "mask" AOV is made), bbox_3d (its object-space bounding box's 8 corners projected, pixels,
                                  OpenCV's convention; null for a corner not in front of the camera); null in
                                  a row written before the column was

`write_index(out, rows)` writes both files whole (index.parquet only where pyarrow is installed; index.jsonl
always), rows sorted as given; `load_index(out)` returns a pandas DataFrame of them, K and
world_from_camera as numpy arrays and object_names as dicts. `write_failures(out, failures)` writes
OUT/failures.jsonl, one line per input that failed: input, name, the views not rendered, the error (and
the traceback of an internal error).
"""

import io
import json
import os

import numpy as np

from ..aovs import FILE_COLUMNS
from ..io.output import write_bytes


INDEX = "index.parquet"
INDEX_LINES = "index.jsonl"
FAILURES = "failures.jsonl"
# the AOVs' files' columns are their rows' (raster/aovs.py)
COLUMNS = ("input", "name", "view", "image") + FILE_COLUMNS + ("width", "height", "K", "world_from_camera", "near",
                                                               "far", "seed", "object_names", "objects")
MATRICES = {"K": 3, "world_from_camera": 4}


def _schema():
    import pyarrow as pa

    box = pa.list_(pa.int64(), 4)
    objects = pa.list_(pa.struct([
        ("id", pa.int32()), ("name", pa.string()), ("world_from_object", pa.list_(pa.list_(pa.float64(), 4), 4)),
        ("bbox_visib", box), ("bbox_amodal", box), ("px_count_visib", pa.int64()), ("px_count_all", pa.int64()),
        ("visib_fract", pa.float64()), ("bbox_3d", pa.list_(pa.list_(pa.float64(), 2), 8))]))
    types = {"view": pa.int32(), "width": pa.int32(), "height": pa.int32(), "near": pa.float64(),
             "far": pa.float64(), "seed": pa.int64(), "object_names": pa.map_(pa.int32(), pa.string()),
             "objects": objects}
    types.update({name: pa.list_(pa.list_(pa.float64(), n), n) for name, n in MATRICES.items()})
    return pa.schema([(name, types.get(name, pa.string())) for name in COLUMNS])


def _lines(records):
    return "".join(json.dumps(record) + "\n" for record in records).encode("utf-8")


def write_index(out, rows):
    """Write index.jsonl and, with pyarrow, index.parquet; returns the paths written."""
    records = [{name: (row[name] if name != "object_names" else {str(k): v for k, v in row[name].items()})
                for name in COLUMNS} for row in rows]
    written = [os.path.join(out, INDEX_LINES)]
    write_bytes(written[0], _lines(records))
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        return written
    columns = {name: [row[name] for row in rows] for name in COLUMNS}
    columns["object_names"] = [sorted(row["object_names"].items()) for row in rows]
    table = pa.table(columns, schema=_schema())
    buffer = io.BytesIO()
    pq.write_table(table, buffer, compression="zstd")
    written.insert(0, os.path.join(out, INDEX))
    write_bytes(written[0], buffer.getvalue())
    return written


def write_failures(out, failures):
    write_bytes(os.path.join(out, FAILURES), _lines(failures))


def load_index(out):
    """OUT's index as a pandas DataFrame, a row per image (see COLUMNS).

    Read from index.parquet, or from index.jsonl where pyarrow is not installed.

    Parameters
    ----------
    out : str or os.PathLike
        A folder `raster dataset` wrote.

    Returns
    -------
    pandas.DataFrame
        The columns of ``COLUMNS`` in order: input, name, view, the files (image, depth,
        depth_preview, normal, id, mask: a pattern holding {id}; relative to OUT, missing for an AOV not asked
        for), width, height, K
        (3x3 numpy array, OpenCV convention), world_from_camera (4x4 numpy array, OpenGL axes), near,
        far, seed and object_names (a dict: object id -> the part's name).

    Raises
    ------
    FileNotFoundError
        OUT has no index (not a dataset's folder, or the run has not finished).

    Examples
    --------
    >>> import os, tempfile, trimesh, raster.dataset
    >>> folder = tempfile.mkdtemp()
    >>> _ = trimesh.creation.icosphere().export(os.path.join(folder, "ball.obj"))
    >>> with open(os.path.join(folder, "spec.toml"), "w") as file:
    ...     _ = file.write('[dataset]\\ninputs = ["ball.obj"]\\nwidth = 32\\nheight = 24\\n[views]\\ncount = 2\\n')
    >>> _ = raster.dataset.render(os.path.join(folder, "spec.toml"), os.path.join(folder, "out"),
    ...                           client="single-process")
    >>> index = raster.dataset.load_index(os.path.join(folder, "out"))
    >>> list(index.view), index.image[1], index.K[0].shape, index.world_from_camera[0].shape
    ([0, 1], 'ball/0001.png', (3, 3), (4, 4))
    >>> bool(index.depth.isna().all())      # no AOV asked for: missing
    True
    """
    import pandas as pd

    out = os.fspath(out)
    parquet, lines = os.path.join(out, INDEX), os.path.join(out, INDEX_LINES)
    try:
        import pyarrow  # noqa: F401 (read_parquet's engine)
        has_arrow = os.path.exists(parquet)
    except ImportError:
        has_arrow = False
    if has_arrow:
        import pyarrow.parquet as pq

        table = pq.read_table(parquet)
        frame = table.to_pandas()
        frame["object_names"] = [dict(pairs) for pairs in frame["object_names"]]
        if "objects" in table.column_names:  # as plain lists and dicts, as index.jsonl holds them
            frame["objects"] = table.column("objects").to_pylist()
    elif os.path.exists(lines):
        with open(lines, encoding="utf-8") as file:
            records = [json.loads(line) for line in file]
        frame = pd.DataFrame.from_records(records, columns=list(COLUMNS))
        frame["object_names"] = [{int(k): v for k, v in names.items()} for names in frame["object_names"]]
    else:
        raise FileNotFoundError(f"load_index: {out} has no {INDEX} or {INDEX_LINES} (is it a raster dataset's "
                                f"folder, and has `raster dataset` finished there?)")
    for name, n in MATRICES.items():
        frame[name] = [np.array([list(r) for r in matrix], dtype=np.float64).reshape(n, n) for matrix in frame[name]]
    return frame
