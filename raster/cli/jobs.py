"""Batch rendering for the command line: inputs, job planning, and the worker processes that run the jobs.

- `expand_inputs(arguments)` -> ([Input], [failure message]): scene files, folders and globs of them, mesh
  files (and a folder holding no scene files: its mesh files); each input once, in order.
  `load_input(Input)` -> (Scene, width, height, Renderer options); a mesh file gets the scene of
  `mesh_scene`.
- `plan(inputs, args)` -> ([Job], images skipped because they exist): a Job is one input with the Shots
  (camera turn in degrees, output path) still to render. Output patterns are checked here, and two inputs
  writing one file are refused (UsageError) before anything renders.
- `run_job(job, on_image)` renders a job and writes its files through output.py; it returns a Result
  (images written, the error, a line per error, or None) and never raises for a bad input.
- `Pool(count, threads, jobs)` runs the jobs in `count` spawned worker processes of `threads` Numba threads each,
  reporting each image, each Result and a worker's compile notice to the parent as they happen.
"""

import contextlib
import copy
import ctypes
import glob
import multiprocessing
import os
import queue
import re
import signal
import string
import sys
import threading
import time
import traceback
from dataclasses import dataclass

import numpy as np

from .. import _numba_cache
from ..errors import RasterError
from ..io.output import (ALPHA_SUFFIXES, ANIMATION_SUFFIXES, EXIT_SIGNAL, IMAGE_SUFFIXES, Animation,
                         aov_file_exists, aov_paths, atomic_output, image_format, interrupts, listed,
                         remove_temporaries, write_aovs, write_image)

SCENE_SUFFIX = ".toml"
MESH_SIZE = 512
MESH_FOVY = 30.0
# Frames per input: an animation of 100,000 frames is over an hour at 24 fps; the planner lists them all.
MAX_FRAMES = 100_000
# The widest padding an -o field may ask for: no file name component is longer (NAME_MAX).
MAX_FORMAT_WIDTH = 255


class UsageError(Exception):
    """A command line that cannot be carried out; nothing is rendered."""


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
            # its scene files; a folder without any, its mesh files (a scene file's meshes are its business)
            found = sorted(glob.glob(os.path.join(glob.escape(argument), "*" + SCENE_SUFFIX)))
            if not found:
                from ..model.asset import is_mesh_file

                found = sorted(path for path in glob.glob(os.path.join(glob.escape(argument), "*"))
                               if os.path.isfile(path) and is_mesh_file(path))
            if not found:
                failures.append(f"{argument}: the folder holds no scene files (*{SCENE_SUFFIX}) and no mesh files")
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


def load_input(item, width=None, height=None, options=None, up="y"):
    """(scene, width, height, Renderer options) for an Input; width, height and `options` (samples,
    color_space, alpha) override the scene file's; `up` is a mesh file's up axis (mesh_scene)."""
    from ..model.asset import load_asset
    from ..io.scenefile import load_scene

    options = options or {}
    if item.kind == "scene":
        loaded = load_scene(item.path)
        settings = dict(samples=loaded.samples, color_space=loaded.color_space, alpha=loaded.alpha)
        return loaded.scene, width or loaded.width, height or loaded.height, settings | options
    width, height = width or MESH_SIZE, height or MESH_SIZE
    parts = load_asset(item.path)
    return mesh_scene(parts, width, height, up), width, height, {"color_space": mesh_color_space(parts)} | options


def mesh_color_space(parts):
    """A mesh file's output colour space: "srgb" when a part has a glTF (PBR) material, whose colours are
    meant for an sRGB display (as glTF's sample viewer shows them), else the lecture's "linear"."""
    from ..model.material import PBRMaterial

    return "srgb" if any(isinstance(part.material, PBRMaterial) for part in parts) else "linear"


def mesh_scene(parts, width, height, up="y"):
    """A Scene showing a mesh file's parts (load_asset), each its own object: the bounding sphere of all of
    them fills the view, lit by a key light and a camera-space fill light. `up` (framing.UP_AXES) is the
    file's up axis: "y" (glTF's, OBJ's usually), "z" for Z-up files (STL, CAD), whose front is then -y.

    Each part keeps its own material (OBJ/MTL, glTF), texture and colours; a part without one is a neutral
    grey. All are drawn double-sided, since meshes from files are often open or inconsistently wound.
    """
    from ..model.light import Light
    from ..model.material import Material, PBRMaterial
    from ..model.scene import Scene

    from ..model.framing import world_from_y_up

    world_from_view = world_from_y_up(up)  # the view below is of a +y-up model; turned to the file's up
    toward_eye = world_from_view @ (np.array([0.5, 0.35, 1.0]) / np.linalg.norm([0.5, 0.35, 1.0]))  # three-quarter
    up = world_from_view @ np.array([0.0, 1.0, 0.0])
    right = np.cross(up, toward_eye)
    key = Light(position=(*(toward_eye + 0.9 * up - 0.6 * right), 0.0), ambient=(0.15, 0.15, 0.15),
                diffuse=(0.85, 0.85, 0.85), specular=(0.6, 0.6, 0.6), space="world")
    fill = Light(position=(0.5, -0.2, 1.0, 0.0), ambient=(0.0, 0.0, 0.0), diffuse=(0.35, 0.35, 0.35),
                 specular=(0.0, 0.0, 0.0), space="camera")
    grey = Material(ambient=(0.2, 0.2, 0.2), diffuse=(0.75, 0.75, 0.75), specular=(0.25, 0.25, 0.25), shininess=32.0)
    scene = Scene(lights=[key, fill], background=(1.0, 1.0, 1.0))
    for part in parts:
        source = part.material or grey
        if isinstance(source, PBRMaterial):
            material = copy.copy(source)
            material.double_sided = True
        else:
            material = Material(ambient=source.ambient, diffuse=source.diffuse, specular=source.specular,
                                shininess=source.shininess, shading=source.shading, model=source.model,
                                double_sided=True, diffuse_texture=source.diffuse_texture)
        scene.add(part.mesh, material, part.world_from_object, part.name)
    scene.frame(fovy=MESH_FOVY, direction=toward_eye, aspect=width / height, up=up)
    return scene


# ---------------------------------------------------------------- planning

@dataclass
class Shot:
    degrees: float  # the camera's turn about its up axis
    image: str  # the image file, or the animation's for a .gif / .mp4
    frame: int = 0  # its number among the input's frames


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
    options: dict = None  # Renderer's samples, color_space, alpha given on the command line
    up: str = "y"  # a mesh file's up axis (--up)
    angles: tuple = ()  # every frame's turn, in order (a two-view AOV's next and previous frames)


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


def _check_pattern(pattern, frames, aovs):
    """The output suffix of a valid -o pattern; UsageError for one that cannot work."""
    try:
        parsed = list(string.Formatter().parse(pattern))
    except ValueError as exc:
        raise UsageError(f"-o {pattern!r}: {exc} (write {{{{ and }}}} for literal braces)") from None
    fields = {name for _, name, _, _ in parsed if name is not None}
    unknown = sorted(fields - {"name", "frame"})
    if unknown:
        raise UsageError(f"-o {pattern!r}: unknown field {{{unknown[0]}}}; the fields are {{name}} and {{frame}}")
    for _, name, spec, _ in parsed:
        if name is not None and spec:
            # A width is padding the formatting allocates: {frame:099999999999} would ask for 100 GB
            if "{" in spec:
                raise UsageError(f"-o {pattern!r}: a field inside a format spec ({{{name}:{spec}}}) is not "
                                 f"supported")
            widest = max((int(digits) for digits in re.findall(r"\d+", spec)), default=0)
            if widest > MAX_FORMAT_WIDTH:
                raise UsageError(f"-o {pattern!r}: {{{name}:{spec}}} pads to {widest} characters; expected a "
                                 f"width of at most {MAX_FORMAT_WIDTH} (a file name's length)")
    try:
        sample = pattern.format(name="scene", frame=0)
    except (ValueError, IndexError) as exc:
        raise UsageError(f"-o {pattern!r}: {exc}") from None
    suffix = os.path.splitext(sample)[1].lower()
    format = image_format(sample)
    if format is None:
        raise UsageError(f"-o {pattern!r}: cannot write {suffix or 'a file without a suffix'}; "
                         f"use {listed(IMAGE_SUFFIXES)}, or {listed(ANIMATION_SUFFIXES)} for an animation")
    if format.animation:
        if "frame" in fields:
            raise UsageError(f"-o {pattern!r}: a {suffix} holds every frame, so {{frame}} has no value to take")
        if aovs:
            raise UsageError(f"--aov writes images beside each frame, which a {suffix} does not have; "
                             f"write numbered frames, e.g. -o {{name}}_{{frame:04d}}.png")
    elif frames > 1 and "frame" not in fields:
        raise UsageError(f"-o {pattern!r}: --frames {frames} would write every frame to one file; put {{frame}} "
                         f"in the pattern (e.g. {{name}}_{{frame:04d}}.png) or write {listed(ANIMATION_SUFFIXES)}")
    return format


def plan(inputs, args):
    """(jobs, images skipped because they exist); UsageError when two outputs would be the same file."""
    from ..aovs import AOVS

    two_views = [aov for aov in args.aov if AOVS[aov].views]
    if two_views and args.frames < 2:
        raise UsageError(f"--aov {two_views[0]}: it goes from each frame to the next and the previous one, so it "
                         f"needs --frames 2 or more (raster.flow(frame, scene_a, scene_b) between any two views)")
    if args.up != "y" and inputs and all(item.kind == "scene" for item in inputs):
        raise UsageError(f"--up {args.up} frames mesh files, and every input is a scene file: a scene file's "
                         f"camera gives its own up ([camera] up)")
    frames = args.frames
    default = "{name}.png" if frames == 1 else "{name}_{frame:04d}.png"
    pattern = args.output or default
    if pattern.endswith(("/", os.sep)) or os.path.isdir(pattern):  # -o renders/: the default names in there
        pattern = os.path.join(pattern, default)
    format = _check_pattern(pattern, frames, args.aov)
    suffix = os.path.splitext(pattern.format(name="scene", frame=0))[1].lower()
    if args.alpha and not format.alpha:
        raise UsageError(f"--alpha writes the coverage as an alpha channel, which {suffix} does not have; "
                         f"write {listed(ALPHA_SUFFIXES)} images")
    if format.fps:
        low, high = format.fps
        if not low <= args.fps <= high:
            raise UsageError(f"--fps {args.fps:g}: a {suffix} holds frame rates from {low:.4g} to {high:g} per second")
    angles = orbit_angles(frames, args.orbit if args.orbit is not None else 360.0 if frames > 1 else 0.0)
    writers = {}  # every output file -> the input writing it
    jobs, skipped = [], 0
    for item in inputs:
        if format.animation:
            video = pattern.format(name=item.name)
            outputs = [[video]]
            shots = [Shot(angle, video) for angle in angles]
        else:
            video = None
            shots = [Shot(angle, pattern.format(name=item.name, frame=k), k) for k, angle in enumerate(angles)]
            outputs = [[shot.image] + aov_paths(shot.image, args.aov) for shot in shots]
        for path in (path for group in outputs for path in group):
            _check_path(pattern, path)
            key = os.path.normcase(os.path.abspath(path))
            if key in writers:
                other = writers[key]
                clash = (f"{other} and {item.path} would both write {path}; put {{name}} in the pattern"
                         if other != item.path else f"{item.path} would write {path} twice")
                raise UsageError(f"-o {pattern!r}: {clash}")
            writers[key] = item.path
        # An animation is written whole or not at all; numbered images one by one, so a rerun resumes.
        todo = [shot for shot, group in zip(shots, outputs)
                if args.overwrite or not all(aov_file_exists(path) for path in group)]
        if video is not None and todo:
            todo = shots
        skipped += len(shots) - len(todo)
        if todo:
            jobs.append(Job(item, todo, video, args.width, args.height, args.aov, args.fps, args.debug,
                            render_options(args), args.up, tuple(angles)))
    # What a killed run left half-written where this one writes (its process gone: never a live run's)
    for folder in {os.path.dirname(os.path.abspath(path)) for path in writers}:
        remove_temporaries(folder)
    return jobs, skipped


def _name_max(path):
    """The longest file name (bytes) the file system holding `path`, or its nearest existing folder, allows."""
    folder = os.path.dirname(os.path.abspath(path))
    while not os.path.isdir(folder) and os.path.dirname(folder) != folder:
        folder = os.path.dirname(folder)
    try:
        return os.pathconf(folder, "PC_NAME_MAX")
    except (OSError, ValueError, AttributeError):
        return 255


def _check_path(pattern, path):
    """UsageError for an output path no file system takes: a NUL byte, a name longer than NAME_MAX."""
    if "\0" in path:
        raise UsageError(f"-o {pattern!r}: gives {path!r}, which holds a NUL byte; no file name can")
    try:
        longest = max(os.path.normpath(path).split(os.sep), key=lambda part: len(os.fsencode(part)))
    except UnicodeEncodeError:
        raise UsageError(f"-o {pattern!r}: gives {path!r}, which this system cannot encode as a file name") from None
    limit = _name_max(path)
    if len(os.fsencode(longest)) > limit:
        raise UsageError(f"-o {pattern!r}: gives the file name {longest[:40]!r}... of {len(os.fsencode(longest))} "
                         f"bytes; expected at most {limit}")


def render_options(args):
    """The Renderer options the command line gives (the others are the scene file's)."""
    options = {name: getattr(args, name) for name in ("samples", "alpha", "color_space")}
    return {name: value for name, value in options.items() if value is not None}


# ---------------------------------------------------------------- rendering

def run_job(job, on_image):
    """Render every shot of `job`, calling on_image() after each; returns a Result (errors are caught)."""
    from ..aovs import AOVS
    from ..pipeline.memory import check_memory
    from ..renderer import Renderer
    from ..surface import neighbour_flows

    result = Result()
    writing = None
    try:
        scene, width, height, options = load_input(job.item, job.width, job.height, job.options, job.up)
        renderer = Renderer(width, height, **options)
        if job.video is not None and image_format(job.video).encoder != "ffmpeg":
            # A GIF is encoded at the end from every frame, held and then stacked: twice the frames' bytes
            check_memory(2 * 3 * width * height * len(job.shots),
                         f"{job.video}: a .gif of {len(job.shots)} frames of {width}x{height}, held until written,")
        camera = scene.camera
        animation = None
        with contextlib.ExitStack() as stack:
            if job.video is not None:
                writing = job.video
                temporary = stack.enter_context(atomic_output(job.video))
                animation = Animation(temporary, job.fps, width, height, os.path.splitext(job.video)[1])
                stack.callback(animation.abandon)  # stop ffmpeg before the temporary file is removed
            def turned(degrees):  # unturned frames keep the scene's own camera: orbited(0) could round the eye
                return camera.orbited(degrees) if degrees else camera

            drawn = tuple(aov for aov in job.aovs if not AOVS[aov].views)
            for shot in job.shots:
                scene.camera = turned(shot.degrees)
                frame = renderer.render(scene, aovs=drawn)
                if len(drawn) < len(job.aovs):  # flow: to the next frame and the previous one (the last's: to 0)
                    frame.flow = neighbour_flows(frame, scene, *(
                        turned(job.angles[(shot.frame + step) % len(job.angles)]) for step in (1, -1)))
                if animation is not None:
                    animation.add(frame.color)
                else:
                    writing = shot.image
                    write_aovs(shot.image, frame, job.aovs)
                    # alpha goes where there is a channel for it (a .png); elsewhere the straight colour alone
                    with_alpha = renderer.alpha and image_format(shot.image).alpha
                    write_image(shot.image, frame.rgba if with_alpha else frame.color)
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
    message = str(exc).removeprefix("load_asset: ").removeprefix("load_mesh: ")
    return message if message.startswith(path) else f"{path}: {message}"


PR_SET_PDEATHSIG = 1  # linux/prctl.h
PARENT_POLL = 0.5  # seconds between the watchdog's looks at the parent
STOP_GRACE = 5.0  # seconds a worker whose parent died has to unwind before it exits regardless


def _exit_with_parent(parent):
    """End this worker when the process `parent` dies, even by SIGKILL: the kernel sends SIGTERM then
    (PR_SET_PDEATHSIG, Linux), which unwinds through atomic_output's cleanup; and a watchdog thread, for
    other systems and a parent gone before prctl, sends it too on seeing the parent's pid change, then
    exits after STOP_GRACE whatever is running (a compiled kernel does not see signals until it returns)."""
    if sys.platform.startswith("linux"):
        with contextlib.suppress(OSError, AttributeError):
            ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, int(signal.SIGTERM), 0, 0, 0)

    def watch():
        while os.getppid() == parent:
            time.sleep(PARENT_POLL)
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(STOP_GRACE)
        os._exit(EXIT_SIGNAL[signal.SIGTERM])

    threading.Thread(target=watch, name="raster-parent-watchdog", daemon=True).start()


def _initialize_worker(threads, events, parent):
    """Set up a worker process before its first job: signals, the parent's death, its share of the cores."""
    import numba
    from numba.core.registry import cpu_target

    # Numba imports most of itself at its first compile or cache load (0.4 s): done before the SIGTERM
    # handler is set, so that a job's SystemExit never unwinds through an import (which Python reports as
    # "Exception ignored in ... _get_module_lock")
    cpu_target.target_context.refresh()

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C reaches the whole group; the parent decides

    def stop(signum):
        events.cancel_join_thread()  # exit at once, even if the parent no longer reads
        return SystemExit(EXIT_SIGNAL[signum])  # unwinds through atomic_output's cleanup, quietly

    interrupts.exception = stop
    signal.signal(signal.SIGTERM, interrupts.handler)
    _exit_with_parent(parent)
    # At most NUMBA_NUM_THREADS, the threads Numba launches: a user's cap in the environment holds.
    numba.set_num_threads(max(1, min(threads, numba.config.NUMBA_NUM_THREADS)))
    return numba.get_num_threads()


def _worker_main(worker, threads, jobs, tasks, events, parent):
    """A worker process: render the jobs whose indices the parent sends until it sends None (or the parent
    dies)."""
    events.put(("ready", worker, _initialize_worker(threads, events, parent)))
    with _numba_cache.notices(lambda text: events.put(("notice", worker, text))):
        while (index := tasks.get()) is not None:
            result = run_job(jobs[index], lambda: events.put(("image", worker, index)))
            events.put(("done", worker, index, result))


@contextlib.contextmanager
def _sigint_ignored_by_children():
    """Processes started in the block ignore SIGINT from their first instruction: Ctrl-C reaches the whole
    process group, and a worker it met while Python was still starting it (unpickling its jobs, importing
    Numba: before _initialize_worker runs) printed a KeyboardInterrupt traceback. An ignored signal stays
    ignored across exec, and Python then installs no KeyboardInterrupt handler. The parent blocks SIGINT
    meanwhile, so that a Ctrl-C in the block is delivered after it, not lost."""
    if threading.current_thread() is not threading.main_thread():
        yield  # (signal.signal works in the main thread alone; workers are spawned there)
        return
    signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


class Pool:
    """`count` spawned worker processes of `threads` Numba threads each; jobs handed out one at a time.

    Not concurrent.futures.ProcessPoolExecutor: when one of its workers dies (killed, out of memory, a
    crash in compiled code) it breaks the whole pool and fails every pending job. Here the job that
    worker held fails alone, with its exit code, a new worker takes its place and the others go on.
    """

    def __init__(self, count, threads, jobs):
        self.context = multiprocessing.get_context("spawn")  # fork would copy Numba's running thread pool
        self.events = self.context.Queue()
        self.threads = threads
        # each worker is given every job as it starts, and then sent their indices: a job of thousands of
        # frames is more than a pipe holds, and a task queue's feeder thread blocked on a worker that died
        # reading it held the process at exit
        self.jobs = jobs
        self.workers = {}  # worker number -> [process, task queue, job index or None]
        self.numba_threads = {}  # worker number -> numba.get_num_threads() as it reported
        self.started = 0
        for _ in range(count):
            self.spawn()

    def spawn(self):
        number, self.started = self.started, self.started + 1
        tasks = self.context.Queue()
        process = self.context.Process(target=_worker_main, daemon=True,
                                       args=(number, self.threads, self.jobs, tasks, self.events, os.getpid()))
        with _sigint_ignored_by_children():
            process.start()
        self.workers[number] = [process, tasks, None]

    def run(self, on_image, on_result, on_notice):
        """Run every job: on_image() after each image, on_result(index, Result) after each job and
        on_notice(text) for a worker's compile notice."""
        jobs = self.jobs
        pending = list(range(len(jobs)))[::-1]
        idle, done = [], 0
        failed_starts = 0
        while done < len(jobs):
            while idle and pending:
                number = idle.pop()
                index = pending.pop()
                self.workers[number][2] = index
                self.workers[number][1].put(index)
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
            elif kind == "notice":
                on_notice(event[2])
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
        for process, tasks, _ in self.workers.values():
            process.join(timeout=10)
            if process.is_alive():
                process.kill()
                process.join()
            # the queue's feeder thread done now, not at exit, where it held the process (on a pipe nobody
            # reads: a task is a few bytes now) or left its lock's semaphore to the resource tracker
            tasks.close()
            tasks.join_thread()


def cores():
    """The cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1
