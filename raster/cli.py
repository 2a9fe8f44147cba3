"""Command line: `raster render`, `raster info` and `raster demo` (also `python -m raster ...`).

  raster render INPUT... [-o OUT] [--width W] [--height H] [--frames N] [--orbit DEGREES] [--fps F]
                [--aov depth,normal,id] [--overwrite] [--quiet] [--jobs N] [--debug]
  raster info INPUT... [--debug]
  raster demo [-o demo.png] [--size 512]

INPUT is a scene file (.toml), a folder of scene files, a glob of them, or a
mesh file trimesh reads (it gets a framing camera, a key and a fill light).
-o is a file or a pattern with {name} (the input's stem) and {frame} (e.g.
{frame:04d}), or a folder; the default is {name}.png, or {name}_{frame:04d}.png
for several frames. .png and .jpg write one image per frame; .gif and .mp4 collect every
frame of an input into one animation. --frames N turns the camera by --orbit
degrees (360 unless given) about its up axis over the N frames, numbered
from 0. --aov writes, beside each image IMAGE.png: IMAGE.depth.npy (float32,
0 = background) and IMAGE.depth.png (16-bit, nearest brightest), IMAGE.normal.png
(eye-space normals as 0.5 n + 0.5) and IMAGE.id.npy (int32 object ids, -1 =
background).

Every file is written to a temporary name and renamed, so an interrupted run
leaves no partial file; outputs that exist are skipped unless --overwrite, so
rerunning resumes. Exit status: 0 when every input rendered, 1 when one
failed (the others still render), 2 for a usage error (nothing is rendered),
130 / 143 when interrupted by SIGINT / SIGTERM. Errors are one line on stderr;
--debug adds the traceback.
"""

import argparse
import contextlib
import glob
import math
import multiprocessing
import os
import queue
import signal
import string
import sys
import tempfile
import time
import traceback
from dataclasses import dataclass

import numpy as np

from . import viewer
from .errors import RasterError

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg")
VIDEO_SUFFIXES = (".gif", ".mp4")
AOVS = ("depth", "normal", "id")
SCENE_SUFFIX = ".toml"
MESH_SIZE = 512
MESH_FOVY = 30.0
EXIT_OK, EXIT_FAILED, EXIT_USAGE = 0, 1, 2
EXIT_SIGNAL = {signal.SIGINT: 130, signal.SIGTERM: 143}


class UsageError(Exception):
    """A command line that cannot be carried out; nothing is rendered."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        # One line rather than argparse's usage block, like every other error here.
        raise UsageError(f"{self.prog}: {message} (see {self.prog} --help)")


def _positive_int(text):
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer; got {text!r}") from None
    if value <= 0:
        raise argparse.ArgumentTypeError(f"expected a positive integer; got {text!r}")
    return value


def _finite_float(text, positive=False):
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number; got {text!r}") from None
    if not math.isfinite(value) or (positive and not value > 0):
        raise argparse.ArgumentTypeError(f"expected a {'positive ' if positive else ''}finite number; got {text!r}")
    return value


def _aov_list(text):
    names = [name.strip() for name in text.split(",") if name.strip()]
    unknown = [name for name in names if name not in AOVS]
    if unknown or not names:
        raise argparse.ArgumentTypeError(f"expected a comma-separated list of {', '.join(AOVS)}; got {text!r}")
    return tuple(dict.fromkeys(names))


def build_parser():
    parser = _Parser(prog="raster", description="CPU rasterizer compiled with Numba")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    render = commands.add_parser("render", help="render scene files or mesh files to images",
                                 description="Render scene files (.toml), folders or globs of them, or mesh files.")
    render.add_argument("inputs", nargs="+", metavar="INPUT", help="scene file, folder, glob or mesh file")
    render.add_argument("-o", "--output", metavar="OUT",
                        help="file, folder, or pattern with {name} and {frame}, e.g. out/{name}_{frame:04d}.png "
                             "(default {name}.png); .gif or .mp4 write an animation")
    render.add_argument("--width", type=_positive_int, help="image width (default: the scene's, 512 for a mesh)")
    render.add_argument("--height", type=_positive_int, help="image height (default: the scene's, 512 for a mesh)")
    render.add_argument("--frames", type=_positive_int, default=1, help="frames per input (default 1)")
    render.add_argument("--orbit", type=_finite_float, metavar="DEGREES",
                        help="turn the camera this far about its up axis over the frames (default 360 when "
                             "--frames > 1)")
    render.add_argument("--fps", type=lambda text: _finite_float(text, positive=True), default=24.0,
                        help="frame rate of a .gif or .mp4 (default 24)")
    render.add_argument("--aov", type=_aov_list, default=(), metavar="LIST",
                        help="also write depth, normal and/or id images beside each image, e.g. depth,normal,id")
    render.add_argument("--overwrite", action="store_true", help="render outputs that already exist again")
    render.add_argument("--quiet", action="store_true", help="no progress bar and no summary")
    render.add_argument("--jobs", type=_positive_int, default=1, metavar="N",
                        help="render N inputs at a time in worker processes (default 1)")
    render.add_argument("--debug", action="store_true", help="show the traceback of an error")

    info = commands.add_parser("info", help="describe scene or mesh files without rendering",
                               description="Print the objects, triangle counts, bounds, materials and lights "
                                           "of scene or mesh files.")
    info.add_argument("inputs", nargs="+", metavar="INPUT", help="scene file, folder, glob or mesh file")
    info.add_argument("--debug", action="store_true", help="show the traceback of an error")

    demo = commands.add_parser("demo", help="render the lecture's four ShadedSphere variants side by side")
    demo.add_argument("-o", "--output", default="demo.png", help="image file to write (default demo.png)")
    demo.add_argument("--size", type=_positive_int, default=512, help="height of each panel in pixels (default 512)")
    demo.add_argument("--debug", action="store_true", help="show the traceback of an error")
    viewer.add_view_parser(commands)
    return parser


def main(argv=None):
    try:
        args = build_parser().parse_args(argv)
    except UsageError as exc:
        print(exc, file=sys.stderr)
        return EXIT_USAGE
    command = {"render": render_command, "info": info_command, "demo": demo_command, "view": viewer.run_view}[args.command]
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


# ---------------------------------------------------------------- inputs

@dataclass
class Input:
    path: str
    kind: str  # "scene" or "mesh"

    @property
    def name(self):
        return os.path.splitext(os.path.basename(self.path))[0]


def expand_inputs(arguments):
    """The inputs the arguments name, in order, each once; and one failure message per argument naming nothing."""
    inputs, failures, seen = [], [], set()

    def add(path):
        key = os.path.realpath(path)
        if key not in seen:
            seen.add(key)
            inputs.append(Input(path, "scene" if path.lower().endswith(SCENE_SUFFIX) else "mesh"))

    for argument in arguments:
        if os.path.isdir(argument):
            found = sorted(glob.glob(os.path.join(glob.escape(argument), "*" + SCENE_SUFFIX)))
            if not found:
                failures.append(f"{argument}: the folder holds no scene files (*{SCENE_SUFFIX})")
            for path in found:
                add(path)
        elif os.path.exists(argument):
            add(argument)
        elif glob.has_magic(argument):
            found = sorted(path for path in glob.glob(argument) if os.path.isfile(path))
            if not found:
                failures.append(f"{argument}: no file matches")
            for path in found:
                add(path)
        else:
            failures.append(f"{argument}: no such file or folder")
    return inputs, failures


def load_input(item, width=None, height=None):
    """(scene, width, height) for an Input; width and height override the scene file's size."""
    from .mesh import load_mesh
    from .scenefile import load_scene

    if item.kind == "scene":
        scene, scene_width, scene_height = load_scene(item.path)
        return scene, width or scene_width, height or scene_height
    width, height = width or MESH_SIZE, height or MESH_SIZE
    return mesh_scene(load_mesh(item.path), width, height), width, height


def mesh_scene(mesh, width, height):
    """A Scene showing `mesh`: its bounding sphere fills the view, a key light and a camera-space fill light.

    The mesh's own material (OBJ/MTL) is used if it has one, else a neutral grey; drawn
    double-sided, since meshes from files are often open or inconsistently wound.
    """
    from .camera import Camera
    from .light import Light
    from .material import Material
    from .scene import Scene

    centre = mesh.bounds.mean(axis=0)
    radius = float(np.max(np.linalg.norm(mesh.positions - centre, axis=1))) or 1.0
    half_height = math.radians(MESH_FOVY) / 2.0
    half_width = math.atan(math.tan(half_height) * width / height)
    distance = radius / math.sin(min(half_height, half_width))  # the sphere touches the narrower sides
    up = np.array([0.0, 1.0, 0.0])
    toward_eye = np.array([0.5, 0.35, 1.0]) / np.linalg.norm([0.5, 0.35, 1.0])  # a three-quarter view from above
    right = np.cross(up, toward_eye)
    camera = Camera.perspective(fovy=MESH_FOVY, near=(distance - radius) * 0.9, far=(distance + radius) * 1.1,
                                eye=centre + distance * toward_eye, target=centre, up=up)
    key = Light(position=(*(toward_eye + 0.9 * up - 0.6 * right), 0.0), ambient=(0.15, 0.15, 0.15),
                diffuse=(0.85, 0.85, 0.85), specular=(0.6, 0.6, 0.6), space="world")
    fill = Light(position=(0.5, -0.2, 1.0, 0.0), ambient=(0.0, 0.0, 0.0), diffuse=(0.35, 0.35, 0.35),
                 specular=(0.0, 0.0, 0.0), space="camera")
    source = mesh.material or Material(ambient=(0.2, 0.2, 0.2), diffuse=(0.75, 0.75, 0.75),
                                       specular=(0.25, 0.25, 0.25), shininess=32.0)
    material = Material(ambient=source.ambient, diffuse=source.diffuse, specular=source.specular,
                        shininess=source.shininess, shading=source.shading, model=source.model, double_sided=True)
    scene = Scene(camera=camera, lights=[key, fill], background=(1.0, 1.0, 1.0))
    scene.add(mesh, material)
    return scene


# ---------------------------------------------------------------- planning

@dataclass
class Shot:
    degrees: float  # the camera's turn about its up axis
    image: str  # the image file, or the animation's for a .gif / .mp4


@dataclass
class Job:
    """One input and the frames still to render for it."""
    item: Input
    shots: list
    video: str = None  # the .gif / .mp4 collecting every shot, or None for one image per shot
    width: int = None
    height: int = None
    aovs: tuple = ()
    fps: float = 24.0
    debug: bool = False


@dataclass
class Result:
    rendered: int = 0
    error: str = None
    details: str = None  # the traceback, with --debug


def orbit_angles(frames, degrees):
    """The camera's turn for each frame: a whole number of turns is cut into `frames` equal steps
    (a loop that does not repeat its first frame); any other arc runs from 0 to `degrees`."""
    if frames == 1:
        return [degrees]
    if degrees % 360.0 == 0.0:
        return [degrees * k / frames for k in range(frames)]
    return [degrees * k / (frames - 1) for k in range(frames)]


def aov_paths(image, aovs):
    base = os.path.splitext(image)[0]
    names = {"depth": (".depth.npy", ".depth.png"), "normal": (".normal.png",), "id": (".id.npy",)}
    return [base + suffix for aov in aovs for suffix in names[aov]]


def _check_pattern(pattern, frames, aovs):
    """The output suffix of a valid -o pattern; UsageError for one that cannot work."""
    fields = set()
    try:
        for _, name, _, _ in string.Formatter().parse(pattern):
            if name is not None:
                fields.add(name)
    except ValueError as exc:
        raise UsageError(f"-o {pattern!r}: {exc} (write {{{{ and }}}} for literal braces)") from None
    unknown = sorted(fields - {"name", "frame"})
    if unknown:
        raise UsageError(f"-o {pattern!r}: unknown field {{{unknown[0]}}}; the fields are {{name}} and {{frame}}")
    try:
        sample = pattern.format(name="scene", frame=0)
    except (ValueError, IndexError) as exc:
        raise UsageError(f"-o {pattern!r}: {exc}") from None
    suffix = os.path.splitext(sample)[1].lower()
    if suffix not in IMAGE_SUFFIXES + VIDEO_SUFFIXES:
        raise UsageError(f"-o {pattern!r}: cannot write {suffix or 'a file without a suffix'}; "
                         f"use .png or .jpg, or .gif or .mp4 for an animation")
    if suffix in VIDEO_SUFFIXES:
        if "frame" in fields:
            raise UsageError(f"-o {pattern!r}: a {suffix} holds every frame, so {{frame}} has no value to take")
        if aovs:
            raise UsageError(f"--aov writes images beside each frame, which a {suffix} does not have; "
                             f"write numbered frames, e.g. -o {{name}}_{{frame:04d}}.png")
    elif frames > 1 and "frame" not in fields:
        raise UsageError(f"-o {pattern!r}: --frames {frames} would write every frame to one file; put {{frame}} "
                         f"in the pattern (e.g. {{name}}_{{frame:04d}}.png) or write a .gif or .mp4")
    return suffix


def plan(inputs, args):
    """(jobs, images skipped because they exist); UsageError when two outputs would be the same file."""
    frames = args.frames
    default = "{name}.png" if frames == 1 else "{name}_{frame:04d}.png"
    pattern = args.output or default
    if pattern.endswith(("/", os.sep)) or os.path.isdir(pattern):  # -o renders/: the default names in there
        pattern = os.path.join(pattern, default)
    suffix = _check_pattern(pattern, frames, args.aov)
    angles = orbit_angles(frames, args.orbit if args.orbit is not None else 360.0 if frames > 1 else 0.0)
    writers = {}  # every output file -> the input writing it
    jobs, skipped = [], 0
    for item in inputs:
        if suffix in VIDEO_SUFFIXES:
            video = pattern.format(name=item.name)
            outputs = [[video]]
            shots = [Shot(angle, video) for angle in angles]
        else:
            video = None
            shots = [Shot(angle, pattern.format(name=item.name, frame=k)) for k, angle in enumerate(angles)]
            outputs = [[shot.image] + aov_paths(shot.image, args.aov) for shot in shots]
        for path in (path for group in outputs for path in group):
            key = os.path.normcase(os.path.abspath(path))
            if key in writers:
                other = writers[key]
                clash = (f"{other} and {item.path} would both write {path}; put {{name}} in the pattern"
                         if other != item.path else f"{item.path} would write {path} twice")
                raise UsageError(f"-o {pattern!r}: {clash}")
            writers[key] = item.path
        # An animation is written whole or not at all; numbered images one by one, so a rerun resumes.
        todo = [shot for shot, group in zip(shots, outputs)
                if args.overwrite or not all(os.path.exists(path) for path in group)]
        if video is not None and todo:
            todo = shots
        skipped += len(shots) - len(todo)
        if todo:
            jobs.append(Job(item, todo, video, args.width, args.height, args.aov, args.fps, args.debug))
    return jobs, skipped


# ---------------------------------------------------------------- writing

class _Interrupts:
    """SIGINT / SIGTERM as an exception, held back while a file is written so that no write is cut halfway
    (an exception inside an image writer also leaves it to complain from its finaliser)."""

    def __init__(self):
        self.depth = 0
        self.pending = None
        self.exception = KeyboardInterrupt  # called with the signal number; a worker raises SystemExit

    def handler(self, signum, _frame):
        if self.depth:
            self.pending = signum
        else:
            raise self.exception(signum)

    @contextlib.contextmanager
    def held(self):
        self.depth += 1
        try:
            yield
        finally:
            self.depth -= 1
            if self.depth == 0 and self.pending is not None:
                signum, self.pending = self.pending, None
                raise self.exception(signum)


_interrupts = _Interrupts()


def _file_mode():
    """The permissions a new file gets here (mkstemp's are 0600; an image should get the umask's)."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


@contextlib.contextmanager
def atomic_output(path):
    """Yield a temporary path beside `path`; rename it to `path` when the block succeeds, else remove it."""
    folder = os.path.dirname(path) or "."
    os.makedirs(folder, exist_ok=True)
    stem, suffix = os.path.splitext(os.path.basename(path))
    temporary = None
    try:
        # Held, so that an interrupt cannot fall between creating the file and knowing its name.
        with _interrupts.held():
            # The real suffix stays last, so writers choose the format from it; the dot hides the file.
            handle, temporary = tempfile.mkstemp(prefix=f".{stem}.", suffix=f".tmp{suffix}", dir=folder)
            os.close(handle)
            os.chmod(temporary, _file_mode())
        yield temporary
        with _interrupts.held():
            os.replace(temporary, path)
    except BaseException:
        if temporary is not None:
            with _interrupts.held(), contextlib.suppress(FileNotFoundError):
                os.remove(temporary)
        raise


def write_image(path, pixels):
    import imageio.v3 as iio

    with atomic_output(path) as temporary, _interrupts.held():
        extension = os.path.splitext(path)[1].lower()
        options = {"quality": 95} if extension in (".jpg", ".jpeg") else {}
        iio.imwrite(temporary, pixels, extension=extension, **options)


def write_array(path, array):
    with atomic_output(path) as temporary, _interrupts.held():
        np.save(temporary, array)


def depth_preview(depth, object_id):
    """16-bit image of a depth map: the nearest surface 65535, the farthest 6553, background 0."""
    drawn = object_id >= 0  # not depth > 0: an orthographic camera may see surfaces behind its eye
    preview = np.zeros(depth.shape, dtype=np.uint16)
    if drawn.any():
        near, far = float(depth[drawn].min()), float(depth[drawn].max())
        scaled = (depth[drawn] - near) / (far - near) if far > near else np.zeros(int(drawn.sum()))
        preview[drawn] = np.round(65535.0 * (1.0 - 0.9 * scaled)).astype(np.uint16)
    return preview


def normal_image(normals, object_id):
    """8-bit image of eye-space normals as 0.5 n + 0.5; background black."""
    pixels = np.round((np.clip(normals, -1.0, 1.0) * 0.5 + 0.5) * 255.0).astype(np.uint8)
    pixels[object_id < 0] = 0
    return pixels


def write_aovs(image, frame, aovs):
    base = os.path.splitext(image)[0]
    if "depth" in aovs:
        write_array(base + ".depth.npy", frame.depth.astype(np.float32))
        write_image(base + ".depth.png", depth_preview(frame.depth, frame.object_id))
    if "normal" in aovs:
        write_image(base + ".normal.png", normal_image(frame.normals, frame.object_id))
    if "id" in aovs:
        write_array(base + ".id.npy", frame.object_id.astype(np.int32))


class _Animation:
    """Frames collected into a .gif (written at the end) or streamed into an .mp4, at a temporary path."""

    def __init__(self, path, fps, width, height):
        self.path, self.fps = path, fps
        self.frames = []
        self.encoder = None
        if path.lower().endswith(".mp4"):
            import imageio_ffmpeg

            # yuv420p (what players expect) needs even sizes: pad by one row or column if needed.
            self.encoder = imageio_ffmpeg.write_frames(
                path, (width, height), fps=fps, codec="libx264", pix_fmt_out="yuv420p", macro_block_size=1,
                output_params=["-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2"], ffmpeg_log_level="error")
            self.encoder.send(None)

    def add(self, pixels):
        if self.encoder is not None:
            with _interrupts.held():
                self.encoder.send(np.ascontiguousarray(pixels))
        else:
            self.frames.append(pixels)

    def close(self):
        with _interrupts.held():
            self._finish()

    def _finish(self):
        if self.encoder is not None:
            self.encoder.close()
            # imageio-ffmpeg does not raise when ffmpeg fails; an empty file is how that shows.
            if os.path.getsize(self.path) == 0:
                raise RasterError(f"ffmpeg could not encode {self.path}")
        else:
            import imageio.v3 as iio

            iio.imwrite(self.path, np.stack(self.frames), extension=".gif", duration=1000.0 / self.fps, loop=0)

    def abandon(self):
        if self.encoder is not None:
            self.encoder.close()


# ---------------------------------------------------------------- rendering

def run_job(job, on_image):
    """Render every shot of `job`, calling on_image() after each; returns a Result (errors are caught)."""
    from .renderer import Renderer

    result = Result()
    writing = None
    try:
        scene, width, height = load_input(job.item, job.width, job.height)
        renderer = Renderer(width, height)
        camera = scene.camera
        animation = None
        with contextlib.ExitStack() as stack:
            if job.video is not None:
                writing = job.video
                temporary = stack.enter_context(atomic_output(job.video))
                animation = _Animation(temporary, job.fps, width, height)
                stack.callback(animation.abandon)  # stop ffmpeg before the temporary file is removed
            for shot in job.shots:
                # Unturned frames keep the scene's own camera: orbited(0) could round the eye.
                scene.camera = camera.orbited(shot.degrees) if shot.degrees else camera
                frame = renderer.render(scene, normals="normal" in job.aovs)
                if animation is not None:
                    animation.add(frame.color)
                else:
                    writing = shot.image
                    write_aovs(shot.image, frame, job.aovs)
                    write_image(shot.image, frame.color)
                    result.rendered += 1
                on_image()
            if animation is not None:
                animation.close()
                result.rendered = len(job.shots)
    except OSError as exc:
        target = exc.filename if exc.filename else writing
        result.error = f"{job.item.path}: cannot write {target}: {exc.strerror or exc}"
        result.details = traceback.format_exc() if job.debug else None
    except Exception as exc:
        result.error = error_message(exc, job.item.path, job.debug)
        result.details = traceback.format_exc() if job.debug else None
    return result


def error_message(exc, path, debug):
    """One line about `exc`, starting with the file it is about."""
    if not isinstance(exc, RasterError):  # a bug, not the user's input: say so
        return (f"{path}: internal error: {type(exc).__name__}: {exc}"
                + ("" if debug else " (rerun with --debug for the traceback)"))
    message = str(exc).removeprefix("load_mesh: ")
    return message if message.startswith(path) else f"{path}: {message}"


def _worker_main(worker, tasks, events):
    """A worker process: render the jobs the parent sends until it sends None."""
    import numba

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C reaches the whole group; the parent decides

    def stop(signum):
        events.cancel_join_thread()  # exit at once, even if the parent no longer reads
        return SystemExit(EXIT_SIGNAL[signum])  # unwinds through atomic_output's cleanup, quietly

    _interrupts.exception = stop
    signal.signal(signal.SIGTERM, _interrupts.handler)
    events.put(("ready", worker, numba.config.NUMBA_NUM_THREADS))
    while (task := tasks.get()) is not None:
        index, job = task
        result = run_job(job, lambda: events.put(("image", worker, index)))
        events.put(("done", worker, index, result))


class _Pool:
    """`count` spawned worker processes, each with NUMBA_NUM_THREADS=threads; jobs handed out one at a time."""

    def __init__(self, count, threads):
        self.context = multiprocessing.get_context("spawn")  # fork would copy Numba's running thread pool
        self.events = self.context.Queue()
        self.threads = threads
        self.workers = {}  # worker number -> [process, task queue, job index or None]
        self.numba_threads = {}
        self.started = 0
        for _ in range(count):
            self.spawn()

    def spawn(self):
        number, self.started = self.started, self.started + 1
        tasks = self.context.Queue()
        process = self.context.Process(target=_worker_main, args=(number, tasks, self.events), daemon=True)
        # A spawned process takes the environment as it is at start(); the parent's own Numba is unaffected.
        saved = os.environ.get("NUMBA_NUM_THREADS")
        os.environ["NUMBA_NUM_THREADS"] = str(self.threads)
        try:
            process.start()
        finally:
            if saved is None:
                del os.environ["NUMBA_NUM_THREADS"]
            else:
                os.environ["NUMBA_NUM_THREADS"] = saved
        self.workers[number] = [process, tasks, None]

    def run(self, jobs, on_image, on_result):
        pending = list(range(len(jobs)))[::-1]
        idle, done = [], 0
        failed_starts = 0
        while done < len(jobs):
            while idle and pending:
                number = idle.pop()
                index = pending.pop()
                self.workers[number][2] = index
                self.workers[number][1].put((index, jobs[index]))
            try:
                event = self.events.get(timeout=0.2)
            except queue.Empty:
                for number, (process, _, index) in list(self.workers.items()):
                    if process.is_alive():
                        continue
                    del self.workers[number]
                    if number in idle:
                        idle.remove(number)
                    if index is not None:
                        done += 1
                        on_result(index, Result(error=f"{jobs[index].item.path}: the worker process rendering it "
                                                      f"died (exit code {process.exitcode})"))
                    else:
                        failed_starts += 1
                    if failed_starts > len(jobs):
                        raise RasterError(f"worker processes exit as they start (exit code {process.exitcode})")
                    if done < len(jobs):
                        self.spawn()
                continue
            kind, number = event[0], event[1]
            if kind == "ready":
                self.numba_threads[number] = event[2]
                idle.append(number)
            elif kind == "image":
                on_image()
            elif kind == "done":
                done += 1
                self.workers[number][2] = None
                idle.append(number)
                on_result(event[2], event[3])

    def close(self, interrupted):
        for process, tasks, _ in self.workers.values():
            if interrupted:
                process.terminate()
            else:
                tasks.put(None)
        for process, _, _ in self.workers.values():
            process.join(timeout=10)
            if process.is_alive():
                process.kill()
                process.join()


def _cores():
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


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
        bar.write(f"raster render: {message}", file=sys.stderr)

    for message in failures:
        report(message)

    def on_result(_index, result):
        nonlocal rendered
        rendered += result.rendered
        if result.error:
            failures.append(result.error)
            report(result.error, result.details)

    workers = min(args.jobs, len(jobs))
    pool = None
    threads = set()  # NUMBA_NUM_THREADS as the workers report it
    # SIGTERM unwinds like Ctrl-C, through the cleanup of temporary files.
    previous = {signum: signal.signal(signum, _interrupts.handler) for signum in (signal.SIGINT, signal.SIGTERM)}
    try:
        if workers > 1:
            pool = _Pool(workers, max(1, _cores() // workers))
            pool.run(jobs, lambda: bar.update(1), on_result)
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
        where = (f"directional from {_vector(light.position[:3])}" if light.directional
                 else f"point at {_vector(light.position[:3])}, attenuation {_vector(light.attenuation)}")
        lines.append(f"    [{i}] {where}, {light.space} space; ambient {_vector(light.ambient)}, "
                     f"diffuse {_vector(light.diffuse)}, specular {_vector(light.specular)}")
    vertices = sum(len(o.mesh.positions) for o in scene.objects)
    lines.append(f"  objects: {len(scene.objects)}, {scene.triangle_count} triangles, {vertices} vertices")
    low, high = np.full(3, np.inf), np.full(3, -np.inf)
    for i, o in enumerate(scene.objects):
        lo, hi = _world_bounds(o.mesh, o.transform)
        low, high = np.minimum(low, lo), np.maximum(high, hi)
        lines.append(f"    [{i}] {o.mesh.name or 'mesh'}: {len(o.mesh.faces)} triangles, {len(o.mesh.positions)} "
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
            scene, width, height = load_input(item)
        except Exception as exc:
            if args.debug:
                traceback.print_exc()
            failures.append(item.path)
            print(f"raster info: {error_message(exc, item.path, args.debug)}", file=sys.stderr)
            continue
        print("\n".join(describe(item, scene, width, height)))
    return EXIT_FAILED if failures else EXIT_OK


# ---------------------------------------------------------------- demo

def demo_command(args):
    from .__main__ import shaded_spheres

    extension = os.path.splitext(args.output)[1].lower()
    if extension not in IMAGE_SUFFIXES:
        raise UsageError(f"-o {args.output!r}: cannot write {extension or 'a file without a suffix'}; use .png or .jpg")
    try:
        write_image(args.output, shaded_spheres(args.size))
    except OSError as exc:
        raise RasterError(f"cannot write {args.output}: {exc.strerror or exc}") from None
    print(f"wrote {args.output}", file=sys.stderr)
    return EXIT_OK
