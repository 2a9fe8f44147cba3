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

from ..errors import RasterError
from ..cli.jobs import cores
from ..io.output import remove_temporaries, write_bytes
from . import work
from .index import FAILURES, INDEX, INDEX_LINES, write_failures, write_index
from .spec import Spec, read_spec

DEFAULT_CHUNK = 8  # views per unit: a mesh is loaded once per unit, and progress is reported per unit
DEFAULT_TIMEOUT = 30.0  # seconds to reach a scheduler
DASHBOARD = "127.0.0.1:8787"  # the embedded cluster's dashboard: this machine only (another port if taken)
INSTALL_HINT = 'pip install "raster[cluster]"'
SINGLE_PROCESS = "single-process"


class DatasetError(RasterError):
    """A dataset run that cannot start: Dask missing, a scheduler that does not answer.

    Also a bad argument of `render` (a chunk, workers or threads that are not positive integers) and an
    output folder that cannot be made.
    """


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
    failed : int
        Images not rendered, over every failure.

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

    @property
    def failed(self):
        """Images not rendered, over every failure."""
        return sum(len(f["views"]) for f in self.failures)


def _plan(spec, out, overwrite, chunk):
    """({(input number, view): row} of complete views, [Unit] to run, images skipped)."""
    done, units = {}, []
    for number, source in enumerate(spec.inputs):
        todo = []
        for view in range(spec.recipe.views.count):
            files = work.view_files(spec.recipe, source.name, view)
            row = None
            if not overwrite and all(os.path.exists(os.path.join(out, f)) for f in files.values()):
                row = work.read_row(os.path.join(out, files["json"]),
                                    work.recipe_token(spec.recipe, source.key, view))
            if row is None:
                todo.append(view)
            else:
                done[number, view] = row
        for start in range(0, len(todo), chunk):
            units.append(work.Unit(source, tuple(todo[start:start + chunk]), spec.recipe, out))
    return done, units, len(done)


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


def _run_dask(client, units, ship_inputs, threads):
    """(unit, UnitResult) for every unit, as they finish."""
    from dask.base import tokenize
    from distributed import as_completed

    shipped, futures = {}, {}
    for unit in units:
        payload = None
        if ship_inputs:
            if unit.source.path not in shipped:
                shipped[unit.source.path] = client.scatter(work.ship(unit.source.path), hash=True)
            payload = shipped[unit.source.path]
        # the key is the unit's: where and on how many threads it runs does not change its files
        key = f"raster-dataset-{tokenize(unit, payload.key if payload is not None else None)}"
        futures[client.submit(work.render_unit, unit, payload, threads, key=key)] = unit
    try:
        for future, result in as_completed(futures, with_results=True, raise_errors=False):
            unit = futures[future]
            if not isinstance(result, work.UnitResult):  # the task itself failed: e.g. its workers kept dying
                reason = str(result) or type(result).__name__
                result = work.UnitResult(rows=[], files={}, error=f"{unit.source.key}: {type(result).__name__}: "
                                                                  f"{reason}")
            future.release()
            yield unit, result
    finally:  # interrupted: the tasks still to run are dropped (a running one finishes on its worker)
        client.cancel([future for future in futures if not future.done()])


def _run_here(units):
    for unit in units:
        yield unit, work.render_unit(unit)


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
    however they ran.

    Parameters
    ----------
    spec_or_path : str, os.PathLike or Spec
        A spec file's path, or a Spec from `read_spec`.
    out : str or os.PathLike
        The output folder, made if missing.
    client : distributed.Client, str or None
        A ``distributed.Client``; None starts a LocalCluster of `workers` processes of
        `threads_per_worker` render threads (workers x threads = this machine's cores unless given),
        stopped at the end; ``"tcp://HOST:PORT"`` connects to a running scheduler within `timeout`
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
        A progress bar (on a terminal) and notes on stderr.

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
        output folder that cannot be made.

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
    from tqdm import tqdm

    spec = spec_or_path if isinstance(spec_or_path, Spec) else read_spec(spec_or_path)
    for name, value in (("chunk", chunk), ("workers", workers), ("threads_per_worker", threads_per_worker)):
        if value is not None and (isinstance(value, bool) or not isinstance(value, int) or value <= 0):
            raise DatasetError(f"{name} must be a positive integer; got {value!r}")
    out = os.path.abspath(os.fspath(out))
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as exc:
        raise DatasetError(f"cannot make the output folder {out}: {exc.strerror or exc}") from None
    start = time.perf_counter()
    _remove_leftovers(out, spec, stale_only=True)
    rows, units, skipped = _plan(spec, out, overwrite, chunk)
    todo = sum(len(unit.views) for unit in units)
    order = {source.key: number for number, source in enumerate(spec.inputs)}
    failed = {}  # input number -> failure record
    bar = tqdm(total=todo, unit="img", desc="raster dataset", file=sys.stderr, dynamic_ncols=True,
               disable=None if progress else True)

    def say(text):
        if progress:
            bar.write(text, file=sys.stderr)

    def consume(results):
        for unit, result in results:
            number = order[unit.source.key]
            for relative, data in result.files.items():  # gathered: image and AOVs before the json
                write_bytes(os.path.join(out, relative), data)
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

    description = None
    try:
        if skipped:
            say(f"raster dataset: {skipped} image{'s' if skipped != 1 else ''} already complete in {out} "
                f"(overwrite renders them again)")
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
            with _connected(client, workers, threads, dashboard, timeout) as (connected, description):
                link = _dashboard(connected) if dashboard or client is not None else None
                if link:
                    say(f"raster dataset: Dask dashboard at {link}")
                consume(_run_dask(connected, units, ship_inputs, threads))
    finally:
        bar.close()
    failures = [failed[n] for n in sorted(failed)]
    index = write_index(out, [rows[key] for key in sorted(rows)])
    write_failures(out, failures)
    _remove_leftovers(out, spec, stale_only=False)
    return Summary(rendered=len(rows) - skipped, skipped=skipped, failures=failures,
                   elapsed=time.perf_counter() - start, index=index, workers=description)


__all__ = ["render", "Summary", "DatasetError", "INDEX", "INDEX_LINES", "FAILURES", "SINGLE_PROCESS"]
