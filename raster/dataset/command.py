"""`raster dataset SPEC.toml -o OUT/`: the command line of raster.dataset (raster/cli.py calls these two).

  raster dataset SPEC -o OUT [--workers N] [--threads-per-worker T] [--scheduler tcp://HOST:PORT]
                 [--ship-inputs] [--gather] [--single-process] [--chunk N] [--timeout S] [--overwrite]
                 [--no-dashboard] [--quiet] [--debug]

`add_dataset_parser(commands)` adds the subcommand to raster's argparse subparsers; `run_dataset(args)` runs
it and returns the exit status: 0 every image rendered (or complete already), 1 some input failed (see
OUT/failures.jsonl), 2 nothing could be rendered (a bad spec, Dask not installed, no scheduler at the
address, another run holding OUT's lock, more images than the memory or the disk can hold), 3 the
scheduler was lost mid-run (the views not rendered are in OUT/failures.jsonl; rerun the same command to
resume), 130 / 143 interrupted by SIGINT / SIGTERM (rerun the same command to resume). Importing this
module is cheap: Dask is imported when the command runs.
"""

import signal
import sys

EXIT_OK, EXIT_FAILED, EXIT_USAGE, EXIT_LOST = 0, 1, 2, 3


MAX_CHUNK = 100_000  # views per task: more only delays the first results
MAX_TIMEOUT = 86_400.0  # seconds: a day
MAX_THREADS = 1024  # render threads of a task (Numba launches no more than NUMBA_NUM_THREADS anyway)


def add_dataset_parser(commands):
    """Add `dataset` to the subparsers `commands` of raster's parser.

    Parameters
    ----------
    commands : argparse._SubParsersAction
        What ``parser.add_subparsers()`` returned.
    """
    from ..cli.jobs import cores
    from ..cli.options import MAX_PROCESSES_PER_CORE, integer, number
    from .defaults import DEFAULT_CHUNK, DEFAULT_TIMEOUT

    dataset = commands.add_parser(
        "dataset", help="render a dataset: every input of a spec from many views, with its cameras, on Dask",
        description="Render what a dataset spec (TOML) describes into OUT: a folder per input with an image per "
                    "view and its AOVs, OUT/index.parquet and OUT/index.jsonl (a row per image with its camera), "
                    "OUT/failures.jsonl. Runs on a Dask LocalCluster of this machine unless --scheduler; "
                    "rerunning resumes.")
    dataset.add_argument("spec", metavar="SPEC", help="the dataset spec (.toml)")
    dataset.add_argument("-o", "--output", metavar="OUT", required=True, help="the dataset's folder")
    dataset.add_argument("--workers", type=integer(1, MAX_PROCESSES_PER_CORE * cores()), metavar="N",
                         help="worker processes of the embedded cluster (default: cores / threads per worker; a "
                              "job too small to repay starting one renders in this process unless this is given)")
    dataset.add_argument("--threads-per-worker", type=integer(1, MAX_THREADS), metavar="T",
                         help="render threads of each task (default: cores / workers, 1 if neither is given; "
                              "with --scheduler, 1: a task per Dask worker thread)")
    dataset.add_argument("--scheduler", metavar="ADDRESS",
                         help="run on the Dask cluster of this scheduler (tcp://HOST:PORT) instead")
    dataset.add_argument("--ship-inputs", action="store_true",
                         help="send the input files with the tasks (for workers that cannot read them)")
    dataset.add_argument("--gather", action="store_true",
                         help="the workers send the files back and this process writes OUT (for workers "
                              "that cannot write it)")
    dataset.add_argument("--single-process", action="store_true", help="render in this process, without Dask")
    dataset.add_argument("--chunk", type=integer(1, MAX_CHUNK), default=DEFAULT_CHUNK, metavar="N",
                         help=f"views per task (default {DEFAULT_CHUNK})")
    dataset.add_argument("--timeout", type=number(0.0, MAX_TIMEOUT, above=True), default=DEFAULT_TIMEOUT,
                         metavar="SECONDS",
                         help=f"how long to try to reach --scheduler (default {DEFAULT_TIMEOUT:g})")
    dataset.add_argument("--overwrite", action="store_true", help="render images that are complete again")
    dataset.add_argument("--no-dashboard", action="store_true", help="no Dask dashboard for the embedded cluster")
    dataset.add_argument("--quiet", action="store_true", help="no progress bar and no summary")
    dataset.add_argument("--debug", action="store_true", help="show the traceback of an error")
    return dataset


def _usage(args):
    """The reason the options cannot go together, or None."""
    if args.single_process:
        clash = [name for name, on in (("--scheduler", args.scheduler), ("--workers", args.workers),
                                       ("--threads-per-worker", args.threads_per_worker),
                                       ("--ship-inputs", args.ship_inputs), ("--gather", args.gather)) if on]
        if clash:
            return f"--single-process renders here, without workers: drop {', '.join(clash)}"
    if args.scheduler and args.workers:
        return ("--workers sizes the embedded cluster; a --scheduler's workers are started where they run "
                "(dask worker --nthreads 1)")
    return None


def run_dataset(args):
    """Run `raster dataset` with parsed `args`.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.

    Returns
    -------
    int
        The exit status: 0 every image rendered, 1 some input failed, 2 nothing could start, 130 / 143
        interrupted.
    """
    from ..io.output import EXIT_SIGNAL, interrupts
    from .defaults import SINGLE_PROCESS
    from .run import DatasetError, render
    from .spec import SpecError

    def say(line):
        print(f"raster dataset: {line}", file=sys.stderr)

    problem = _usage(args)
    if problem:
        say(problem)
        return EXIT_USAGE
    client = SINGLE_PROCESS if args.single_process else args.scheduler
    previous = {signum: signal.signal(signum, interrupts.handler) for signum in (signal.SIGINT, signal.SIGTERM)}
    try:
        summary = render(args.spec, args.output, client, workers=args.workers,
                         threads_per_worker=args.threads_per_worker, overwrite=args.overwrite, gather=args.gather,
                         ship_inputs=args.ship_inputs, chunk=args.chunk, timeout=args.timeout,
                         dashboard=not args.no_dashboard, progress=not args.quiet)
    except (SpecError, DatasetError) as exc:
        if args.debug:
            import traceback

            traceback.print_exc()
        for line in str(exc).splitlines():
            say(line)
        return EXIT_USAGE
    except OSError as exc:  # the index or failures.jsonl (a unit's files fail that unit alone)
        say(f"cannot write {exc.filename or args.output}: {exc.strerror or exc}")
        return EXIT_FAILED
    except KeyboardInterrupt as exc:
        signum = exc.args[0] if exc.args else signal.SIGINT
        say("interrupted; every file written is whole and no partial file is left: rerun the same command to "
            "resume")
        return EXIT_SIGNAL.get(signum, EXIT_SIGNAL[signal.SIGINT])
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
    if not args.quiet:
        parts = [f"rendered {summary.rendered} image{'s' if summary.rendered != 1 else ''} in "
                 f"{summary.elapsed:.1f} s" + (f" ({summary.rendered / summary.elapsed:.1f} images/s)"
                                               if summary.rendered and summary.elapsed > 0 else "")]
        if summary.workers:
            parts.append(summary.workers)
        if summary.skipped:
            parts.append(f"skipped {summary.skipped} complete (--overwrite renders them again)")
        if summary.failures:
            parts.append(f"{len(summary.failures)} input{'s' if len(summary.failures) != 1 else ''} failed "
                         f"({summary.failed} image{'s' if summary.failed != 1 else ''}; see {args.output.rstrip('/')}/failures.jsonl)")
        if summary.lost:
            parts.append(f"{summary.not_rendered} image{'s' if summary.not_rendered != 1 else ''} not rendered "
                         f"(the scheduler was lost: rerun to resume)")
        parts.append(f"index: {', '.join(summary.index)}")
        say("; ".join(parts))
    if summary.lost:
        return EXIT_LOST
    return EXIT_FAILED if summary.failures else EXIT_OK
