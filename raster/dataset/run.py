"""The client side of a dataset run: plan the units of work, run them, keep the index.

`render(spec_or_path, out, client=None, ...)`:
  1. reads the spec (spec.py) and looks at OUT: a view whose files all exist and whose json holds its
     current recipe token is complete and skipped (its row read back), unless overwrite;
  2. cuts the rest into units (work.Unit): one input and up to `chunk` of its views;
  3. runs them: on Dask (`client` a distributed.Client, or None for a LocalCluster of worker processes
     started and stopped here, or a scheduler's address), each unit a task whose key derives from it
     (dask's tokenize), results consumed as they finish (distributed.as_completed); or, with
     client="single-process", one after another in this process, without Dask;
  4. writes what the workers gathered (when they do not write OUT themselves), then OUT/index.parquet,
     OUT/index.jsonl (index.py) and OUT/failures.jsonl, and removes what killed workers left of files
     being written.
A lost worker's tasks are rerun by Dask elsewhere; every file is written whole under its own name, and
rows are keyed by (input, view), so nothing is duplicated or lost. Returns a Summary.
"""

import contextlib
import os
import sys
import time
from dataclasses import dataclass

from ..cli.jobs import cores
from ..io.output import aov_file_exists, remove_temporaries, write_bytes
from ..pipeline.memory import available_memory
from . import lock, paths
from .defaults import DEFAULT_CHUNK, DEFAULT_TIMEOUT, SINGLE_PROCESS
from . import work
from .errors import DatasetError
from .index import FAILURES, INDEX, INDEX_LINES, write_failures, write_index
from .spec import Spec, read_spec

DASHBOARD = "127.0.0.1:8787"  # the embedded cluster's dashboard: this machine only (another port if taken)
INSTALL_HINT = 'pip install "raster[cluster]"'
# Pixels to render below which the default LocalCluster does not repay starting it: its worker processes
# each import raster and load (or compile) the kernels before their first image, seconds that one process
# spends rendering instead. On the 2-core development machine 24 images of 256 x 256 took 20 s on the
# default cluster and 3 s in one process (issue 21), and a cluster's throughput at that size was 0.90x one
# process's; 2**26 pixels (about 1,000 such images) is a few seconds of one process.
SMALL_JOB_PIXELS = 2 ** 26
# Memory the client needs per image for its index row: 3.6 KB held (measured with tracemalloc, 20,000 rows as
# read back from their json), 6.4 KB at the peak of writing the index, plus pyarrow's own buffers
ROW_BYTES = 8 * 1024


@dataclass
class Summary:
    """What a dataset run did, as `render` returns it.

    Attributes
    ----------
    rendered : int
        Images rendered by this run.
    skipped : int
        Images complete before it (and left as they were).
    failures : list of dict
        The records of OUT/failures.jsonl: per input that failed, its ``input``, ``name``, the
        ``views`` not rendered and the ``error`` (with ``details``, the traceback, for an internal
        error).
    elapsed : float
        Seconds.
    index : list of str
        The index files written (index.parquet where pyarrow is installed, and index.jsonl).
    workers : str or None
        The cluster's shape, e.g. "2 workers x 1 thread"; None in a single process.
    lost : str or None
        What was lost mid-run (the scheduler), or None.
    unrendered : list of dict or None
        With `lost`: the records of OUT/failures.jsonl of the views it left unrendered.
    failed : int
        Images not rendered, over every failure.
    not_rendered : int
        Images `lost` left unrendered.

    Examples
    --------
    >>> import os, tempfile, trimesh, raster.dataset
    >>> folder = tempfile.mkdtemp()
    >>> _ = trimesh.creation.box().export(os.path.join(folder, "box.obj"))
    >>> with open(os.path.join(folder, "spec.toml"), "w") as file:
    ...     _ = file.write('[dataset]\\ninputs = ["box.obj", "*.ply"]\\nwidth = 16\\nheight = 16\\n[views]\\ncount = 2\\n')
    >>> with open(os.path.join(folder, "broken.ply"), "w") as file:
    ...     _ = file.write("not a mesh")
    >>> summary = raster.dataset.render(os.path.join(folder, "spec.toml"), os.path.join(folder, "out"),
    ...                                 client="single-process")
    >>> summary.rendered, summary.failed, [failure["name"] for failure in summary.failures]
    (2, 2, ['broken'])
    """
    rendered: int  # images rendered by this run
    skipped: int  # images complete before it
    failures: list  # the records of failures.jsonl
    elapsed: float  # seconds
    index: list  # the index files written
    workers: str = None  # e.g. "2 workers x 1 thread", or None in a single process
    lost: str = None  # what was lost mid-run (the scheduler), or None
    unrendered: list = None  # with `lost`: the records of failures.jsonl of the views it left unrendered

    @property
    def failed(self):
        """Images not rendered, over every failure."""
        return sum(len(f["views"]) for f in self.failures)

    @property
    def not_rendered(self):
        """Images `lost` left unrendered."""
        return sum(len(f["views"]) for f in self.unrendered or [])


def _plan(spec, out, overwrite, chunk, bar):
    """({(input number, view): row} of complete views, [Unit] to run, images skipped); `bar` counts the
    views checked."""
    done, units = {}, []
    count = spec.recipe.views.count
    for number, source in enumerate(spec.inputs):
        todo = []
        if overwrite or not os.path.isdir(os.path.join(out, *source.name.split("/"))):
            todo = list(range(count))  # nothing of it is there: no file to look at
            bar.update(count)
        else:
            for view in range(count):
                files = work.view_files(spec.recipe, source.name, view)
                row = None
                if all(aov_file_exists(os.path.join(out, f)) for f in files.values()):
                    row = work.read_row(os.path.join(out, files["json"]),
                                        work.recipe_token(spec.recipe, source.key, view))
                if row is not None and not _per_object_files_exist(out, files, row):
                    row = None
                if row is None:
                    todo.append(view)
                else:
                    done[number, view] = row
                bar.update(1)
        for start in range(0, len(todo), chunk):
            units.append(work.Unit(source, tuple(todo[start:start + chunk]), spec.recipe, out))
    return done, units, len(done)


def _check_memory(spec):
    """Refuse a dataset whose index rows the client cannot hold: it keeps every row until the end."""
    images = len(spec.inputs) * spec.recipe.views.count
    available = available_memory()
    if available is not None and images * ROW_BYTES > available:
        raise DatasetError(f"{len(spec.inputs):,} input{'s' if len(spec.inputs) != 1 else ''} x "
                           f"{spec.recipe.views.count:,} views = {images:,} images: their index rows alone need "
                           f"about {images * ROW_BYTES:,} bytes of memory ({ROW_BYTES:,} an image), but "
                           f"{available:,} are available; split the spec into datasets of at most "
                           f"{available // ROW_BYTES:,} images")


def _check_disk(spec, out, images):
    """Refuse `images` more images that OUT's filesystem cannot hold: fewer bytes or files free than their
    smallest possible files take."""
    if not images:
        return
    try:
        disk = os.statvfs(out)
    except (OSError, AttributeError):  # no statvfs (Windows): the writes say it when the disk fills
        return
    files, least = work.least_view_bytes(spec.recipe)
    free = disk.f_bavail * disk.f_frsize
    if images * least > free:
        raise DatasetError(f"{images:,} images to render need at least {images * least:,} bytes ({least:,} an "
                           f"image: {files} files at {spec.recipe.width} x {spec.recipe.height}, the .npy "
                           f"arrays exactly, the PNGs at their best compression), but {out} has {free:,} bytes "
                           f"free")
    if disk.f_files and images * files > disk.f_favail:  # f_files 0: no fixed number of files
        raise DatasetError(f"{images:,} images to render are {images * files:,} files ({files} an image), but "
                           f"the filesystem of {out} has room for {disk.f_favail:,} more files (inodes)")


def _import_distributed():
    try:
        import distributed
    except ImportError:
        raise DatasetError(f"raster dataset runs on Dask distributed, which is not installed here: "
                           f"{INSTALL_HINT} (or run it in this process alone with --single-process)") from None
    return distributed


@contextlib.contextmanager
def _connected(client, workers, threads, dashboard, timeout):
    """(distributed.Client, a description of its workers); an embedded cluster of `workers` processes is
    started and stopped here."""
    distributed = _import_distributed()
    if isinstance(client, distributed.Client):
        yield client, None
        return
    if client is None:
        # One task at a time per worker process, rendering on `threads` of raster's threads.
        # Everything on this machine's loopback; without a dashboard, the scheduler's HTTP endpoints
        # (health, metrics) take any free port rather than 8787.
        cluster = distributed.LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
            dashboard_address=DASHBOARD if dashboard else None, worker_dashboard_address=None,
            scheduler_kwargs={} if dashboard else {"dashboard": False, "dashboard_address": "127.0.0.1:0"})
        try:
            with distributed.Client(cluster) as connected:
                yield connected, (f"{workers} worker{'s' if workers != 1 else ''} x {threads} "
                                  f"thread{'s' if threads != 1 else ''}")
        finally:
            cluster.close()
        return
    try:
        _probe(client, timeout)
        connected = distributed.Client(client, timeout=timeout)
    except Exception as exc:  # OSError, TimeoutError, ValueError for an address that is not one
        reason = str(exc) or type(exc).__name__
        raise DatasetError(f"cannot reach the Dask scheduler at {client} within {timeout:g} s: {reason} "
                           f"(is it running, and is the address tcp://HOST:PORT?)") from None
    with connected:
        info = connected.scheduler_info()
        count = len(info.get("workers", {}))
        yield connected, f"{count} worker{'s' if count != 1 else ''} of {client}"


def _probe(address, timeout):
    """Connect to `address` and wait for its handshake, within `timeout` seconds: distributed's own connect
    waits for a handshake without end, so a server that accepts and never answers would hang the Client."""
    import asyncio
    import threading

    from distributed.comm import connect

    async def handshake():
        comm = await asyncio.wait_for(connect(address, timeout=timeout), timeout)
        await comm.close()

    failure = []

    def run():  # in a thread of its own, with its own event loop (the caller may be inside one: Jupyter)
        try:
            asyncio.run(handshake())
        except BaseException as exc:
            failure.append(exc)
    thread = threading.Thread(target=run, name="raster-dataset-probe", daemon=True)
    thread.start()
    thread.join(timeout + 5.0)
    if thread.is_alive():
        raise TimeoutError(f"no answer after {timeout:g} s")
    if failure:
        exc = failure[0]
        raise TimeoutError(f"no answer after {timeout:g} s") if isinstance(exc, asyncio.TimeoutError) else exc


def _dashboard(client):
    try:
        return client.dashboard_link
    except (KeyError, AttributeError):
        return None


class _SchedulerLost(Exception):
    """The connection to the scheduler is gone: what was not consumed yet will not come."""


def _is_lost(client, exc):
    """Whether an exception of a task (or of the client) means the scheduler is gone, not that the task failed."""
    from concurrent.futures import CancelledError

    if getattr(exc, "reason", None) == "scheduler-connection-lost":
        return True
    return isinstance(exc, (CancelledError, OSError, TimeoutError)) and client.status != "running"


def _reason(exc):
    return (str(exc).strip().splitlines() or [type(exc).__name__])[0]


def _run_dask(client, units, ship_inputs, threads):
    """(unit, UnitResult) for every unit, as they finish; _SchedulerLost when the scheduler is gone."""
    from dask.base import tokenize
    from distributed import as_completed

    shipped, futures = {}, {}
    try:
        try:
            for unit in units:
                payload = None
                if ship_inputs:
                    if unit.source.path not in shipped:
                        shipped[unit.source.path] = client.scatter(work.ship(unit.source.path), hash=True)
                    payload = shipped[unit.source.path]
                # the key is the unit's: where and on how many threads it runs does not change its files
                key = f"raster-dataset-{tokenize(unit, payload.key if payload is not None else None)}"
                futures[client.submit(work.render_unit, unit, payload, threads, key=key)] = unit
        except Exception as exc:
            if _is_lost(client, exc):
                raise _SchedulerLost(_reason(exc)) from None
            raise
        for future, result in as_completed(futures, with_results=True, raise_errors=False):
            unit = futures[future]
            if not isinstance(result, work.UnitResult):  # the task itself failed: e.g. its workers kept dying
                if _is_lost(client, result):
                    raise _SchedulerLost("the connection was lost")
                result = work.UnitResult(rows=[], files={}, error=f"{unit.source.key}: {type(result).__name__}: "
                                                                  f"{_reason(result)}")
            future.release()
            yield unit, result
    finally:  # interrupted: the tasks still to run are dropped (a running one finishes on its worker)
        if client.status == "running":
            client.cancel([future for future in futures if not future.done()])


class _LostNoise:
    """A logging filter that drops what Dask and tornado log about a connection to the scheduler that is gone
    (tracebacks of gathers and reconnections cut short), from the moment the client is not connected or
    `lost` is set: raster says it once instead."""

    NAMES = ("distributed", "distributed.client", "tornado.application", "asyncio")

    def __init__(self):
        self.client, self.lost = None, False  # the client, once connected

    def filter(self, record):
        if self.lost or getattr(self.client, "status", "running") != "running":
            return False
        error = record.exc_info[1] if record.exc_info else None
        while error is not None:  # a closed comm, anywhere in the chain: the scheduler went away
            if type(error).__name__ in ("CommClosedError", "StreamClosedError"):
                return False
            error = error.__cause__ or error.__context__
        return True


@contextlib.contextmanager
def _filtered(noise):
    """`noise` installed on the loggers it names and on their handlers, for the block."""
    import logging

    targets = []
    for name in noise.NAMES:
        logger = logging.getLogger(name)
        targets += [logger] + list(logger.handlers)
    for target in targets:
        target.addFilter(noise)
    try:
        yield noise
    finally:
        for target in targets:
            target.removeFilter(noise)


def _run_here(units):
    for unit in units:
        yield unit, work.render_unit(unit)


def _per_object_files_exist(out, files, row):
    """Whether a view's per-object files ({id} patterns) exist for every object its row names."""
    return all(os.path.exists(os.path.join(out, pattern.format(id=k))) for pattern in files.values()
               if "{id}" in pattern for k in row["object_names"])


def _remove_leftovers(out, spec, stale_only):
    """Files that killed workers left half-written (atomic_output's temporaries): before a run, those of
    processes gone; after it, all (one run per OUT at a time, and a cluster's workers run elsewhere)."""
    for folder in {os.path.join(out, source.name) for source in spec.inputs} | {out}:
        remove_temporaries(folder, stale_only=stale_only)


def render(spec_or_path, out, client=None, *, workers=None, threads_per_worker=None, overwrite=False,
           gather=False, ship_inputs=False, chunk=DEFAULT_CHUNK, timeout=DEFAULT_TIMEOUT, dashboard=True,
           progress=False):
    """Render the dataset a spec describes into the folder `out`; returns a Summary.

    A view whose files all exist and whose json holds its current recipe token is skipped (its index
    row read back) unless `overwrite`; the rest is cut into units of `chunk` views of one input and run.
    Every file is written whole under its own name; OUT/index.parquet, OUT/index.jsonl and
    OUT/failures.jsonl are written at the end. The same spec and seed give byte-identical files
    however they ran. One run at a time writes into `out`: it holds OUT/.raster-dataset.lock (lock.py)
    while it runs. When the scheduler is lost mid-run, the views it did not render are listed in
    failures.jsonl and in ``Summary.unrendered``, and ``Summary.lost`` says what was lost; a rerun
    resumes.

    Parameters
    ----------
    spec_or_path : str, os.PathLike or Spec
        A spec file's path, or a Spec from `read_spec`.
    out : str or os.PathLike
        The output folder, made if missing.
    client : distributed.Client, str or None
        A ``distributed.Client``; None starts a LocalCluster of `workers` processes of
        `threads_per_worker` render threads (workers x threads = this machine's cores unless given),
        stopped at the end (unless the job is too small to repay it, fewer than SMALL_JOB_PIXELS pixels
        to render with neither `workers`, `gather` nor `ship_inputs` given: it then renders here, and says
        so with `progress`); ``"tcp://HOST:PORT"`` connects to a running scheduler within `timeout`
        seconds; ``"single-process"`` renders here, without Dask.
    workers : int, optional
        The LocalCluster's worker processes.
    threads_per_worker : int, optional
        Render threads per task. On a cluster not started here the default is 1 (Dask runs a task per
        worker thread, a thread per core).
    overwrite : bool
        Render every view again.
    gather : bool
        The workers send the files back and this process writes them (OUT need not be shared).
    ship_inputs : bool
        The input files' bytes go to the workers with the tasks (the inputs need not be shared).
    chunk : int
        Views per task.
    timeout : float
        Seconds to reach a scheduler.
    dashboard : bool
        Serve the LocalCluster's dashboard (on 127.0.0.1).
    progress : bool
        Progress bars (on a terminal: of checking OUT when that takes a while, then of the images) and
        notes on stderr.

    Returns
    -------
    Summary
        What was rendered, skipped and failed.

    Raises
    ------
    SpecError
        A bad spec: every error in it, one line each.
    DatasetError
        The run cannot start: Dask not installed, a scheduler that does not answer, a bad argument, an
        output folder that cannot be made, too many images for the memory or the disk; its LockError
        when another run holds OUT, its OutsideError when an input's folder in OUT resolves outside it.

    Examples
    --------
    >>> import os, tempfile, trimesh, raster.dataset
    >>> folder = tempfile.mkdtemp()
    >>> _ = trimesh.creation.box().export(os.path.join(folder, "box.obj"))
    >>> with open(os.path.join(folder, "spec.toml"), "w") as file:
    ...     _ = file.write('[dataset]\\ninputs = ["*.obj"]\\nwidth = 32\\nheight = 32\\naov = ["depth", "id"]\\n'
    ...                    '[views]\\nkind = "orbit"\\ncount = 4\\n')
    >>> summary = raster.dataset.render(os.path.join(folder, "spec.toml"), os.path.join(folder, "out"),
    ...                                 client="single-process")
    >>> summary.rendered, summary.skipped, summary.failures
    (4, 0, [])
    >>> raster.dataset.render(os.path.join(folder, "spec.toml"), os.path.join(folder, "out"),
    ...                       client="single-process").skipped          # run again: all complete
    4
    """
    spec = spec_or_path if isinstance(spec_or_path, Spec) else read_spec(spec_or_path)
    for name, value in (("chunk", chunk), ("workers", workers), ("threads_per_worker", threads_per_worker)):
        if value is not None and (isinstance(value, bool) or not isinstance(value, int) or value <= 0):
            raise DatasetError(f"{name} must be a positive integer; got {value!r}")
    _check_memory(spec)
    out = os.path.abspath(os.fspath(out))
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as exc:
        raise DatasetError(f"cannot make the output folder {out}: {exc.strerror or exc}") from None
    with lock.held(out) as broken:
        return _render_locked(spec, out, client, broken, workers=workers, threads_per_worker=threads_per_worker,
                              overwrite=overwrite, gather=gather, ship_inputs=ship_inputs, chunk=chunk,
                              timeout=timeout, dashboard=dashboard, progress=progress)


def _render_locked(spec, out, client, broken, *, workers, threads_per_worker, overwrite, gather, ship_inputs, chunk,
                   timeout, dashboard, progress):
    """render() once OUT is locked."""
    from tqdm import tqdm

    start = time.perf_counter()
    for source in spec.inputs:  # a link in OUT to elsewhere would take the writes with it
        paths.inside(out, source.name + "/view")
    bars = dict(file=sys.stderr, dynamic_ncols=True, disable=None if progress else True)
    if progress and broken is not None:
        tqdm.write(f"raster dataset: broke the lock of pid {broken['pid']}, which is no longer running",
                   file=sys.stderr)
    _remove_leftovers(out, spec, stale_only=True)
    total = len(spec.inputs) * spec.recipe.views.count
    with tqdm(total=total, unit="view", desc="raster dataset: checking OUT", delay=1.0, **bars) as checking:
        rows, units, skipped = _plan(spec, out, overwrite, chunk, checking)
    todo = sum(len(unit.views) for unit in units)
    _check_disk(spec, out, todo)
    order = {source.key: number for number, source in enumerate(spec.inputs)}
    failed = {}  # input number -> failure record
    consumed = set()  # ids of the units whose results came
    bar = tqdm(total=todo, unit="img", desc="raster dataset", **bars)

    def say(text):
        if progress:
            bar.write(text, file=sys.stderr)

    def consume(results):
        for unit, result in results:
            consumed.add(id(unit))
            number = order[unit.source.key]
            for relative, data in result.files.items():  # gathered: image and AOVs before the json
                write_bytes(paths.inside(out, relative), data)
            for row in result.rows:
                rows[number, row["view"]] = row
            if result.error:
                record = failed.setdefault(number, {"input": unit.source.key, "name": unit.source.name,
                                                    "views": [], "error": result.error})
                record["views"] = sorted(record["views"] + list(unit.views[len(result.rows):]))
                if result.details:
                    record["details"] = result.details
                say(f"raster dataset: {result.error}")
            bar.update(len(unit.views))

    description = lost = None
    try:
        if skipped:
            say(f"raster dataset: {skipped} image{'s' if skipped != 1 else ''} already complete in {out} "
                f"(overwrite renders them again)")
        pixels = todo * spec.recipe.width * spec.recipe.height
        if units and client is None and workers is None and not (gather or ship_inputs) and pixels < SMALL_JOB_PIXELS:
            say(f"raster dataset: {todo:,} image{'s' if todo != 1 else ''} of {spec.recipe.width} x "
                f"{spec.recipe.height} is too small a job to repay starting a cluster: rendering in this process "
                f"(--workers N starts one anyway)")
            client = SINGLE_PROCESS
        if client == SINGLE_PROCESS:
            consume(_run_here(units))
        elif units:
            if gather:
                units = [work.Unit(u.source, u.views, u.recipe, None) for u in units]
            if client is None:  # workers x threads = cores unless given, and no more workers than units
                threads = threads_per_worker or (max(1, cores() // workers) if workers else 1)
                workers = min(workers or max(1, cores() // threads), len(units))
            else:  # as Dask counts: a task per worker thread, each thread a core
                threads = threads_per_worker or 1
            # the filter outlives the client: closing a client whose scheduler is gone logs its retries
            with _filtered(_LostNoise()) as noise, \
                    _connected(client, workers, threads, dashboard, timeout) as (connected, description):
                noise.client = connected
                link = _dashboard(connected) if dashboard or client is not None else None
                if link:
                    say(f"raster dataset: Dask dashboard at {link}")
                try:
                    consume(_run_dask(connected, units, ship_inputs, threads))
                except _SchedulerLost as exc:
                    noise.lost = True
                    lost = f"lost the Dask scheduler{_address(connected, client)}: {exc}"
    finally:
        bar.close()
    failures = [failed[n] for n in sorted(failed)]
    unrendered = []
    if lost is not None:
        unrendered = _unrendered(spec, out, [u for u in units if id(u) not in consumed], order, rows, lost)
        count = sum(len(record["views"]) for record in unrendered)
        say(f"raster dataset: {lost}; {count:,} image{'s' if count != 1 else ''} of {len(unrendered)} "
            f"input{'s' if len(unrendered) != 1 else ''} not rendered (listed in {FAILURES}): rerun the same "
            f"command to resume")
    index = write_index(out, [rows[key] for key in sorted(rows)])
    if spec.formats:
        from .formats import write_formats

        write_formats(out, [rows[key] for key in sorted(rows)], spec.formats, spec.units_mm, spec,
                      _objects_loader(spec))
    write_failures(out, failures + unrendered)
    if lost is None:  # a lost scheduler's workers may still be writing: their temporaries are theirs
        _remove_leftovers(out, spec, stale_only=False)
    return Summary(rendered=len(rows) - skipped, skipped=skipped, failures=failures,
                   elapsed=time.perf_counter() - start, index=index, workers=description, lost=lost,
                   unrendered=unrendered)


def _objects_loader(spec):
    """A SourceFile -> its Scene's objects, loaded as a worker loads the input (the BOP format's models)."""
    return lambda source: work._Loaded(source, spec.recipe, source.path).scene.objects


def export(out, format, units_mm=1000.0, spec=None):
    """Write one dataset format from an existing OUT (what ``[dataset] formats`` writes at the end of a run).

    Parameters
    ----------
    out : str or os.PathLike
        A folder `raster dataset` wrote (its index.jsonl is read).
    format : str
        A name of ``FORMATS``: ``"nerfstudio"``, ``"colmap"``, ``"nerf_synthetic"`` or ``"bop"``
        (raster/dataset/formats.py has the files).
    units_mm : float
        Millimetres per world unit, for the depth images, COLMAP's points and BOP's models and poses (1000:
        the scene is in metres).
    spec : str, os.PathLike or Spec, optional
        The spec OUT was rendered from: BOP reads its inputs' meshes for its models.

    Returns
    -------
    list of str
        The paths written.

    Raises
    ------
    DatasetError
        An unknown format, a units_mm that is not positive, an OUT without an index, a format that needs an
        AOV the dataset was rendered without (COLMAP's points need depth, NeRF-synthetic's alpha the object
        ids, BOP depth, object ids and masks), NeRF-synthetic of views whose cameras differ, BOP without
        the spec.
    SpecError
        A spec file that does not read.
    """
    from .formats import write_format

    if spec is not None and not isinstance(spec, Spec):
        spec = read_spec(spec)
    return write_format(out, format, units_mm, spec, _objects_loader(spec) if spec is not None else None)


def _address(connected, client):
    address = client if isinstance(client, str) else getattr(connected, "scheduler_address", None) or getattr(
        getattr(connected, "scheduler", None), "address", None)
    return f" at {address}" if address else ""


def _unrendered(spec, out, units, order, rows, lost):
    """Failure records of the views of `units`, whose results a lost scheduler never sent: a view a worker
    wrote whole before the loss is complete (its row joins `rows`), the rest are listed."""
    views = {}
    for unit in units:
        number = order[unit.source.key]
        for view in unit.views:
            row = None
            if unit.out is not None:
                files = work.view_files(spec.recipe, unit.source.name, view)
                if all(aov_file_exists(os.path.join(out, f)) for f in files.values()):
                    row = work.read_row(os.path.join(out, files["json"]),
                                        work.recipe_token(spec.recipe, unit.source.key, view))
            if row is not None:
                rows[number, view] = row
            else:
                views.setdefault(number, []).append(view)
    return [{"input": spec.inputs[n].key, "name": spec.inputs[n].name, "views": sorted(views[n]),
             "error": f"not rendered: {lost}"} for n in sorted(views)]


__all__ = ["render", "export", "Summary", "DatasetError", "INDEX", "INDEX_LINES", "FAILURES", "SINGLE_PROCESS"]
