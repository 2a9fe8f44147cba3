"""Command line: `raster render`, `raster info`, `raster demo` and `raster --version` (also `python -m raster`).

  raster render INPUT... [-o OUT] [--width W] [--height H] [--frames N] [--orbit DEGREES] [--fps F]
                [--aov depth,normals,object_id] [--up AXIS] [--overwrite] [--quiet] [--jobs N] [--debug]
  raster info INPUT... [--up AXIS] [--debug]
  raster demo [-o demo.png] [--size 512]

INPUT is a scene file (.toml), a folder of scene files (a folder holding none: its
mesh files), a glob of them, or a mesh file trimesh reads (it gets a framing camera,
a key and a fill light).
-o is a file or a pattern with {name} (the input's stem) and {frame} (e.g.
{frame:04d}), or a folder; the default is {name}.png, or {name}_{frame:04d}.png
for several frames. .png, .jpg and .bmp write one image per frame; .gif and .mp4 collect
every frame of an input into one animation (output.IMAGE_FORMATS). --frames N turns
the camera by --orbit degrees (360 unless given) about its up axis over the N frames,
numbered from 0. --aov writes, beside each image IMAGE.png, the files of each AOV
named (raster/aovs.py; "normal" and "id" are other names of normals and object_id):
IMAGE.depth.npy (float32, 0 = background) and IMAGE.depth.png (16-bit, nearest
brightest), IMAGE.normal.png (eye-space normals as 0.5 n + 0.5) and IMAGE.id.npy
(int32 object ids, -1 = background).

Every file is written to a temporary name and renamed, so an interrupted run
leaves no partial file; outputs that exist are skipped unless --overwrite, so
rerunning resumes. Exit status: 0 when every input rendered, 1 when one
failed (the others still render), 2 for a usage error (nothing is rendered),
130 / 143 when interrupted by SIGINT / SIGTERM. Errors are one line on stderr;
--debug adds the traceback.

This module parses the command line and runs the commands; jobs.py turns
inputs into jobs and runs them (in worker processes with --jobs), output.py
writes the files.
"""

import argparse
import os
import platform
import signal
import sys
import time
import traceback

import numpy as np

from .. import _numba_cache, dataset, viewer
from ..pipeline.limits import MAX_SIZE
from .options import MAX_PROCESSES_PER_CORE, integer, number
from .._version import __version__
from ..errors import RasterError
from .jobs import MAX_FRAMES, Pool, UsageError, cores, error_message, expand_inputs, load_input, plan, run_job
from ..aovs import FILE_AOVS, canonical, spellings
from ..io.output import EXIT_SIGNAL, IMAGE_FORMATS, IMAGE_SUFFIXES, interrupts, listed, write_image
from ..pipeline.light_kinds import KINDS
from ..model.framing import UP_AXES

EXIT_OK, EXIT_FAILED, EXIT_USAGE = 0, 1, 2
EXIT_BROKEN_PIPE = 128 + 13  # what a shell shows for a process ended by SIGPIPE (13 on every Unix)
MAX_ORBIT = 360_000.0  # degrees: a thousand turns either way


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        # One line rather than argparse's usage block, like every other error here.
        raise UsageError(f"{self.prog}: {message} (see {self.prog} --help)")

    def _print_message(self, message, file=None):
        # argparse drops an error writing --help or --version; main reports it
        file = file or sys.stderr
        if message and file is sys.stdout:
            _write_out(message, end="")
        elif message:
            file.write(message)


def _aov_list(text):
    """The AOVs of --aov's comma-separated names (canonical or aliases) as canonical names, in the table's order."""
    names = [name.strip() for name in text.split(",") if name.strip()]
    try:
        if names:
            return canonical(names, "--aov", ValueError, among=FILE_AOVS)
    except ValueError:
        pass
    raise argparse.ArgumentTypeError(f"expected a comma-separated list of {spellings(FILE_AOVS)}; got {text!r}")


def _version_line():
    import numba
    import numpy

    return (f"raster {__version__} (Python {platform.python_version()}, Numba {numba.__version__}, "
            f"NumPy {numpy.__version__})")


class _Version(argparse.Action):
    """argparse's "version" action, with the line made only when asked for (it imports Numba)."""

    def __init__(self, option_strings, dest=argparse.SUPPRESS, default=argparse.SUPPRESS, help=None):
        super().__init__(option_strings, dest=dest, default=default, nargs=0, help=help)

    def __call__(self, parser, namespace, values, option_string=None):
        parser._print_message(_version_line() + "\n", sys.stdout)
        parser.exit()


def build_parser():
    parser = _Parser(prog="raster", description="CPU rasterizer compiled with Numba")
    parser.add_argument("--version", action=_Version,
                        help="print raster's version (and Python's, Numba's, NumPy's) and exit")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    render = commands.add_parser("render", help="render scene files or mesh files to images",
                                 description="Render scene files (.toml), folders or globs of them, or mesh files.")
    render.add_argument("inputs", nargs="+", metavar="INPUT", help="scene file, folder, glob or mesh file")
    render.add_argument("-o", "--output", metavar="OUT",
                        help="file, folder, or pattern with {name} and {frame}, e.g. out/{name}_{frame:04d}.png "
                             "(default {name}.png); .gif or .mp4 write an animation")
    size = integer(1, MAX_SIZE)
    render.add_argument("--width", type=size, help="image width (default: the scene's, 512 for a mesh)")
    render.add_argument("--height", type=size, help="image height (default: the scene's, 512 for a mesh)")
    render.add_argument("--frames", type=integer(1, MAX_FRAMES), default=1,
                        help=f"frames per input, at most {MAX_FRAMES:,} (default 1)")
    render.add_argument("--orbit", type=number(-MAX_ORBIT, MAX_ORBIT), metavar="DEGREES",
                        help="turn the camera this far about its up axis over the frames (default 360 when "
                             "--frames > 1)")
    render.add_argument("--fps", type=number(0.0, max(f.fps[1] for f in IMAGE_FORMATS if f.fps), above=True),
                        default=24.0, help="frame rate of a .gif (at most 100) or .mp4 (0.001 to 1000; default 24)")
    render.add_argument("--aov", type=_aov_list, default=(), metavar="LIST",
                        help=f"also write the files of these AOVs beside each image: any of {spellings(FILE_AOVS)}, "
                             f"e.g. depth,normals,object_id")
    render.add_argument("--samples", type=int, choices=(1, 2, 4, 8, 16), metavar="N",
                        help="anti-aliasing samples per pixel: 1, 2, 4, 8 or 16 (default: the scene's, 1)")
    render.add_argument("--alpha", action="store_true", default=None,
                        help="write RGBA PNGs: coverage as alpha, edge colours of the covered samples only")
    render.add_argument("--color-space", choices=("linear", "srgb"),
                        help="write linear colour (the lecture's, the default) or sRGB-encoded (the default for "
                             "a mesh file with glTF materials)")
    render.add_argument("--overwrite", action="store_true", help="render outputs that already exist again")
    render.add_argument("--quiet", action="store_true", help="no progress bar and no summary")
    render.add_argument("--jobs", type=integer(1, MAX_PROCESSES_PER_CORE * cores()), default=1, metavar="N",
                        help="render N inputs at a time in worker processes (default 1)")
    render.add_argument("--up", choices=UP_AXES, default="y",
                        help="a mesh file's up axis: y (glTF's, most OBJ) or z (STL, CAD: the front is then -y); "
                             "default y")
    render.add_argument("--debug", action="store_true", help="show the traceback of an error")

    info = commands.add_parser("info", help="describe scene or mesh files without rendering",
                               description="Print the objects, triangle counts, bounds, materials and lights "
                                           "of scene or mesh files.")
    info.add_argument("inputs", nargs="+", metavar="INPUT", help="scene file, folder, glob or mesh file")
    info.add_argument("--up", choices=UP_AXES, default="y", help="a mesh file's up axis, as raster render's --up")
    info.add_argument("--debug", action="store_true", help="show the traceback of an error")

    demo = commands.add_parser("demo", help="render the lecture's four ShadedSphere variants side by side")
    demo.add_argument("-o", "--output", default="demo.png", help="image file to write (default demo.png)")
    demo.add_argument("--size", type=size, default=512, help="height of each panel in pixels (default 512)")
    demo.add_argument("--debug", action="store_true", help="show the traceback of an error")
    warmup = commands.add_parser("warmup", help="compile every kernel now, so that no later render waits for it",
                                 description="Compile (or load) every kernel raster has into its kernel cache: "
                                             "for a Docker layer, a machine image or a Dask worker's set-up.")
    warmup.add_argument("--quiet", action="store_true", help="no progress line")
    warmup.add_argument("--debug", action="store_true", help="show the traceback of an error")
    viewer.add_view_parser(commands)
    dataset.add_dataset_parser(commands)
    return parser


class _StandardOutputError(Exception):
    """Standard output cannot be written (a full disk, /dev/full): the OSError is args[0]."""


def _write_out(text, end="\n"):
    """Print to stdout; a failure to write it (other than a closed pipe) is a _StandardOutputError."""
    try:
        print(text, end=end)
    except BrokenPipeError:
        raise
    except OSError as exc:
        raise _StandardOutputError(exc) from None


def _discard(stream):
    """Point `stream`'s descriptor at /dev/null, so that the interpreter's flush at exit cannot fail again."""
    try:
        handle = os.open(os.devnull, os.O_WRONLY)
        os.dup2(handle, stream.fileno())
        os.close(handle)
    except (OSError, ValueError, AttributeError):  # not a file descriptor (captured, replaced)
        pass


def main(argv=None):
    """Run the command line; returns the exit status. A reader that closes the pipe (`raster info ... |
    head -1`) ends the command quietly with status 141, as SIGPIPE ends other tools; standard output that
    cannot be written (> /dev/full) is one line on stderr and status 1."""
    try:
        try:
            status = _main(argv)
        except SystemExit as exc:  # argparse's --help and --version print, then exit
            status = exc.code
        try:
            sys.stdout.flush()
        except BrokenPipeError:
            raise
        except OSError as exc:
            raise _StandardOutputError(exc) from None
        return status
    except BrokenPipeError:
        _discard(sys.stdout)
        return EXIT_BROKEN_PIPE
    except _StandardOutputError as exc:
        _discard(sys.stdout)
        reason = exc.args[0].strerror or exc.args[0]
        print(f"raster: cannot write to standard output: {reason}", file=sys.stderr)
        return EXIT_FAILED


def _main(argv):
    try:
        args = build_parser().parse_args(argv)
    except UsageError as exc:
        print(exc, file=sys.stderr)
        return EXIT_USAGE
    command = {"render": render_command, "info": info_command, "demo": demo_command, "warmup": warmup_command,
               "view": viewer.run_view, "dataset": dataset.run_dataset}[args.command]
    try:
        return command(args)
    except UsageError as exc:
        print(f"raster {args.command}: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except RasterError as exc:
        if args.debug:
            traceback.print_exc()
        print(f"raster {args.command}: {exc}", file=sys.stderr)
        return EXIT_FAILED


# ---------------------------------------------------------------- render

def render_command(args):
    from tqdm import tqdm

    inputs, failures = expand_inputs(args.inputs)
    given = len(inputs) + len(failures)  # inputs found plus arguments that named none
    jobs, skipped = plan(inputs, args)
    total = sum(len(job.shots) for job in jobs)
    rendered = 0
    start = time.perf_counter()
    bar = tqdm(total=total, unit="img", desc="raster render", file=sys.stderr, dynamic_ncols=True,
               disable=True if args.quiet else None)  # None: shown on a terminal only

    def report(message, details=None):
        if details:
            bar.write(details.rstrip(), file=sys.stderr)
        for line in message.splitlines():  # a scene file reports each of its errors on a line
            bar.write(f"raster render: {line}", file=sys.stderr)

    for message in failures:
        report(message)

    def on_result(_index, result):
        nonlocal rendered
        rendered += result.rendered
        if result.error:
            failures.append(result.error)
            report(result.error, result.details)

    def on_notice(text):  # raster's first compile says so, once, past the progress bar
        nonlocal noticed
        if not (args.quiet or noticed):
            noticed = True
            bar.write(text, file=sys.stderr)

    def on_tick(seconds):  # and how long it has been compiling, in the bar
        bar.set_description_str("raster render" if seconds is None else f"raster render (compiling, {seconds:.0f} s)")

    noticed = False
    workers = min(args.jobs, len(jobs))
    pool = None
    threads = set()  # numba.get_num_threads() as the workers report it
    # SIGTERM unwinds like Ctrl-C, through the cleanup of temporary files.
    previous = {signum: signal.signal(signum, interrupts.handler) for signum in (signal.SIGINT, signal.SIGTERM)}
    try:
        with _numba_cache.notices(on_notice, None if args.quiet else on_tick):
            if workers > 1:
                pool = Pool(workers, max(1, cores() // workers), jobs)
                pool.run(lambda: bar.update(1), on_result, on_notice)
            else:
                for index, job in enumerate(jobs):
                    on_result(index, run_job(job, lambda: bar.update(1)))
    except KeyboardInterrupt as exc:
        if pool is not None:
            pool.close(interrupted=True)
            pool = None
        bar.close()
        signum = exc.args[0] if exc.args else signal.SIGINT
        print("raster render: interrupted; every file written is whole and no partial file is left: "
              "rerun the same command to resume", file=sys.stderr)
        return EXIT_SIGNAL.get(signum, EXIT_SIGNAL[signal.SIGINT])
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
        if pool is not None:
            threads.update(pool.numba_threads.values())
            pool.close(interrupted=False)
    bar.close()
    # A run of one input that failed has said all there is in its error line.
    if not args.quiet and (rendered or skipped or given > 1):
        elapsed = time.perf_counter() - start
        parts = [f"rendered {rendered} image{'s' if rendered != 1 else ''} in {elapsed:.1f} s"
                 + (f" ({rendered / elapsed:.1f} images/s)" if rendered and elapsed > 0 else "")]
        if threads:
            counts = "/".join(map(str, sorted(threads)))
            parts.append(f"{workers} workers x {counts} thread{'' if threads == {1} else 's'}")
        if skipped:
            parts.append(f"skipped {skipped} existing (--overwrite renders them again)")
        if failures:
            parts.append(f"{len(failures)} input{'s' if len(failures) != 1 else ''} failed")
        print("raster render: " + "; ".join(parts), file=sys.stderr)
    return EXIT_FAILED if failures else EXIT_OK


# ---------------------------------------------------------------- info

def _number(value):
    return f"{float(value):.6g}"


def _vector(values):
    return "(" + ", ".join(_number(v) for v in values) + ")"


def _material(m):
    if m.shading == "pbr":  # a PBRMaterial
        maps = [slot.removesuffix("_texture").replace("_", "-") for slot in m.MAPS if getattr(m, slot) is not None]
        return (f"pbr shading, base colour {_vector(m.base_color)}, metallic {_number(m.metallic)}, roughness "
                f"{_number(m.roughness)}, emissive {_vector(m.emissive * m.emissive_strength)}"
                + (f", maps: {', '.join(maps)}" if maps else "") + (", double-sided" if m.double_sided else ""))
    return (f"{m.shading} shading, {m.model}, ambient {_vector(m.ambient)}, diffuse {_vector(m.diffuse)}, "
            f"specular {_vector(m.specular)}, shininess {_number(m.shininess)}"
            + (", double-sided" if m.double_sided else ""))


def _world_bounds(mesh, transform):
    lo, hi = mesh.bounds
    corners = np.array([[x, y, z, 1.0] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    placed = corners @ transform.T
    return placed[:, :3].min(axis=0), placed[:, :3].max(axis=0)


def describe(item, scene, width, height):
    """The lines `raster info` prints for one loaded input."""
    camera = scene.camera
    lines = [f"{item.path}: {'scene file' if item.kind == 'scene' else 'mesh file, with the camera and lights raster render gives it'}"
             f", {width}x{height}, background {_vector(scene.background)}",
             f"  camera: {camera.projection} "
             + " ".join(f"{k}={_number(v)}" for k, v in camera.params.items())
             + (f" aspect={_number(camera.aspect)}" if camera.aspect is not None else "")
             + f", eye {_vector(camera.eye)}, target {_vector(camera.target)}, up {_vector(camera.up)}",
             f"  lights: {len(scene.lights)}"]
    for i, light in enumerate(scene.lights):
        kind = KINDS[light.kind]
        # w = 0: a direction toward the light, which attenuation does not touch
        where = (f"{light.kind} from {_vector(light.position[:3])}" if kind.w == 0.0
                 else f"{light.kind} at {_vector(light.position[:3])}, attenuation {_vector(light.attenuation)}")
        maps = "map" if kind.shadow_maps == 1 else "cube map" if kind.shadow_maps == 6 else f"{kind.shadow_maps} maps"
        shadows = (f"; shadows: {light.shadow_resolution}x{light.shadow_resolution} {maps}, "
                   f"softness {_number(light.shadow_softness)}" if light.shadows else "; no shadows")
        lines.append(f"    [{i}] {where}, {light.space} space; ambient {_vector(light.ambient)}, "
                     f"diffuse {_vector(light.diffuse)}, specular {_vector(light.specular)}{shadows}")
    vertices = sum(len(o.mesh.positions) for o in scene.objects)
    lines.append(f"  objects: {len(scene.objects)}, {scene.triangle_count} triangles, {vertices} vertices")
    low, high = np.full(3, np.inf), np.full(3, -np.inf)
    for i, o in enumerate(scene.objects):
        lo, hi = _world_bounds(o.mesh, o.transform)
        low, high = np.minimum(low, lo), np.maximum(high, hi)
        lines.append(f"    [{i}] {o.name or 'mesh'}: {len(o.mesh.faces)} triangles, {len(o.mesh.positions)} "
                     f"vertices, world bounds {_vector(lo)} .. {_vector(hi)}")
        lines.append(f"        material: {_material(o.material)}")
    if scene.objects:
        lines.append(f"  world bounds: {_vector(low)} .. {_vector(high)}")
    return lines


def info_command(args):
    inputs, failures = expand_inputs(args.inputs)
    for message in failures:
        print(f"raster info: {message}", file=sys.stderr)
    for item in inputs:
        try:
            scene, width, height, _ = load_input(item, up=args.up)
        except Exception as exc:
            if args.debug:
                traceback.print_exc()
            failures.append(item.path)
            for line in error_message(exc, item.path, args.debug).splitlines():
                print(f"raster info: {line}", file=sys.stderr)
            continue
        _write_out("\n".join(describe(item, scene, width, height)))
    return EXIT_FAILED if failures else EXIT_OK


# ---------------------------------------------------------------- demo

def warmup_command(args):
    from .. import _numba_cache
    from .._warmup import warmup

    def progress(done, total, seconds):
        if not args.quiet:
            print(f"\rraster warmup: {done}/{total} frames, {seconds:.0f} s", end="", file=sys.stderr, flush=True)

    # the notice replaces the progress line it interrupts, which goes on below it
    with _numba_cache.notices(None if args.quiet else lambda text: _numba_cache._stderr("\r" + text)):
        seconds = warmup(progress)
    if not args.quiet:
        where = _numba_cache.folder or "Numba's cache folder"
        print(f"\rraster warmup: every kernel is compiled, kept in {where} ({seconds:.1f} s)", file=sys.stderr)
    return EXIT_OK


def demo_command(args):
    from .demo import shaded_spheres

    extension = os.path.splitext(args.output)[1].lower()
    if extension not in IMAGE_SUFFIXES:
        raise UsageError(f"-o {args.output!r}: cannot write {extension or 'a file without a suffix'}; use "
                         f"{listed(IMAGE_SUFFIXES)}")
    try:
        write_image(args.output, shaded_spheres(args.size))
    except OSError as exc:
        raise RasterError(f"cannot write {args.output}: {exc.strerror or exc}") from None
    print(f"wrote {args.output}", file=sys.stderr)
    return EXIT_OK
