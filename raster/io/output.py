"""Output files: whole files or none, and interrupts held back while one is written.

- `atomic_output(path)` yields a temporary path beside `path` (`.STEM.PID-XXXXXXXX.raster-tmp.SUFFIX`, short
  whatever the final name's length) and, when the block succeeds, fsyncs it and renames it to `path`; on
  any exception, including an interrupt, it removes the temporary and raises an OSError naming `path`.
  A reader never sees a partial file under the final name. `remove_temporaries(folder)` removes those a
  killed process left.
- `write_bytes(path, data)`: bytes through atomic_output with unbuffered writes, so that every error (a
  full disk) is raised, none left to a close or a finaliser. Every writer encodes in memory and writes
  through it: `write_image(path, pixels)` ((H, W, 3 | 4) or (H, W) uint8 / uint16 pixels, the format of
  its suffix), `write_array(path, array)` (.npy).
- `IMAGE_FORMATS`, the one table of the formats images and animations are written in: a row each (its
  suffixes, encoder and options, whether it holds alpha, whether it is an animation and at what frame
  rates). Frame.save, the command line's -o, its jobs and the dataset read it; a new format is a row (and,
  for a new encoder, its branch in `encode_image` or `Animation`).
- `write_aovs(image, frame, aovs)` writes the AOV files beside IMAGE.png, each AOV's `files` of its row in
  raster/aovs.py: IMAGE.depth.npy (float32 eye-space depth, 0 = background) and IMAGE.depth.png (16-bit,
  nearest brightest), IMAGE.normal.png (eye-space normals as 0.5 n + 0.5), IMAGE.id.npy (int32 object ids,
  -1 = background).
- `Animation` collects (H, W, 3) uint8 frames into a .gif (written at `close`) or streams them to ffmpeg
  for an .mp4, whose exit status is checked.
- `interrupts` turns SIGINT / SIGTERM into an exception (KeyboardInterrupt(signum) unless changed), held
  back while a file is being written; `EXIT_SIGNAL` is the exit status for each signal.
"""

import contextlib
import errno
import io
import os
import re
import signal
import subprocess
import tempfile

from typing import NamedTuple

import numpy as np

from ..aovs import AOVS

EXIT_SIGNAL = {signal.SIGINT: 130, signal.SIGTERM: 143}


class ImageFormat(NamedTuple):
    name: str         # for messages
    suffixes: tuple   # the file suffixes (lower case) that choose it
    encoder: str      # "pillow": Pillow's Image.save; "imageio": Pillow through imageio.v3.imwrite (an
                      # animation's frames); "ffmpeg": an H.264 stream (_Ffmpeg)
    options: tuple    # the encoder's keyword arguments, (name, value) pairs
    alpha: bool       # holds an alpha channel: RGBA pixels
    animation: bool   # holds every frame of a render (--frames) in one file, not one image
    fps: tuple        # an animation's frame rates, (lowest, highest) per second; () for an image


IMAGE_FORMATS = (
    ImageFormat("PNG", (".png",), "pillow", (), True, False, ()),
    ImageFormat("JPEG", (".jpg", ".jpeg"), "pillow", (("quality", 95),), False, False, ()),
    # Pillow can write a 32-bit BMP, but few readers take its alpha: raster writes BMP in RGB only
    ImageFormat("BMP", (".bmp",), "pillow", (), False, False, ()),
    # A GIF's frame delay is a 16-bit count of 1/100 s (0.01 to 655.35 s)
    ImageFormat("GIF", (".gif",), "imageio", (), False, True, (100.0 / 65535.0, 100.0)),
    # An MP4's rate is a fraction of the stream's time base: ffmpeg refuses rates below about 1.1e-5, and
    # frames closer than a millisecond are more than any player shows
    ImageFormat("MP4", (".mp4",), "ffmpeg", (), False, True, (0.001, 1000.0)),
)
FORMATS = {suffix: format for format in IMAGE_FORMATS for suffix in format.suffixes}
IMAGE_SUFFIXES = tuple(suffix for format in IMAGE_FORMATS if not format.animation for suffix in format.suffixes)
ANIMATION_SUFFIXES = tuple(suffix for format in IMAGE_FORMATS if format.animation for suffix in format.suffixes)
ALPHA_SUFFIXES = tuple(suffix for format in IMAGE_FORMATS if format.alpha for suffix in format.suffixes)


def image_format(path):
    """The ImageFormat of `path`'s suffix (any case), or None for a suffix no row has."""
    return FORMATS.get(os.path.splitext(path)[1].lower())


def listed(suffixes):
    """Suffixes for a message: ".png, .jpg or .bmp"."""
    return ", ".join(suffixes[:-1]) + " or " + suffixes[-1] if len(suffixes) > 1 else suffixes[0]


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


interrupts = _Interrupts()


def _file_mode():
    """The permissions a new file gets here (mkstemp's are 0600; an image should get the umask's)."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


# A temporary is `.STEM.PID-XXXXXXXX.raster-tmp.SUFFIX`: hidden, short whatever the final name's length (the
# stem is cut), and naming the process writing it, so that a later run can tell a killed run's leftovers
# from a live run's files.
TEMPORARY_MARK = ".raster-tmp"
_STEM_KEPT = 40
_TEMPORARY = re.compile(r"^\..*\.(\d+)-[a-z0-9_]{8}" + re.escape(TEMPORARY_MARK) + r"(\.[^.]*)?$")


def _temporary_pid(name):
    """The pid in a temporary's name, or None for a file that is not one of raster's temporaries."""
    match = _TEMPORARY.match(name)
    return int(match.group(1)) if match else None


def _alive(pid):
    if os.name != "posix":  # no cheap, safe probe (os.kill(pid, 0) sends CTRL_C_EVENT on Windows)
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's process
        return True
    return True


def remove_temporaries(folder, stale_only=True):
    """Remove raster's temporaries in `folder` (a killed run's), those of processes still running only if
    not `stale_only`; returns the paths removed. A folder that does not exist holds none."""
    removed = []
    try:
        names = os.listdir(folder)
    except OSError:
        return removed
    for name in names:
        pid = _temporary_pid(name)
        if pid is None or (stale_only and (pid == os.getpid() or _alive(pid))):
            continue
        path = os.path.join(folder, name)
        with contextlib.suppress(FileNotFoundError):
            os.remove(path)
            removed.append(path)
    return removed


def _sync(path):
    """fsync a file written by a writer that did not (an encoder process): a full disk can show only here."""
    handle = os.open(path, os.O_RDONLY)
    try:
        os.fsync(handle)
    finally:
        os.close(handle)


@contextlib.contextmanager
def atomic_output(path):
    """Yield a temporary path beside `path`; fsync it and rename it to `path` when the block succeeds, else
    remove it. An OSError about the temporary (or about no file) is raised again naming `path`."""
    folder = os.path.dirname(path) or "."
    os.makedirs(folder, exist_ok=True)
    stem, suffix = os.path.splitext(os.path.basename(path))
    temporary = None
    try:
        # Held, so that an interrupt cannot fall between creating the file and knowing its name.
        with interrupts.held():
            handle, temporary = tempfile.mkstemp(prefix=f".{stem[:_STEM_KEPT]}.{os.getpid()}-",
                                                 suffix=TEMPORARY_MARK + (suffix if len(suffix) <= 16 else ""),
                                                 dir=folder)
            os.close(handle)
            os.chmod(temporary, _file_mode())
        yield temporary
        with interrupts.held():
            _sync(temporary)
            os.replace(temporary, path)
    except BaseException as exc:
        if temporary is not None:
            with interrupts.held(), contextlib.suppress(FileNotFoundError):
                os.remove(temporary)
        if isinstance(exc, OSError) and exc.filename in (None, temporary) and exc.errno is not None:
            raise type(exc)(exc.errno, exc.strerror or str(exc), path) from None
        raise


def _write_all(path, data):
    """Write bytes to an existing file with unbuffered writes: every error is raised here, none deferred to
    a close or a finaliser."""
    handle = os.open(path, os.O_WRONLY | os.O_TRUNC)
    try:
        view = memoryview(data)
        while view:
            view = view[os.write(handle, view):]
    finally:
        os.close(handle)


def write_bytes(path, data):
    """Write bytes to `path` whole or not at all."""
    with atomic_output(path) as temporary, interrupts.held():
        _write_all(temporary, data)


def encode_image(pixels, extension):
    """The bytes of an image file of `pixels` in the format of `extension`, an image's suffix of IMAGE_FORMATS."""
    # Pillow itself rather than through imageio: imageio's plugin discovery costs a first image 0.2 s of CPU
    from PIL import Image

    format = FORMATS[extension.lower()]
    if format.animation or format.encoder != "pillow":
        raise ValueError(f"encode_image: {extension} is not a still image format")  # a caller's bug
    buffer = io.BytesIO()
    with interrupts.held():
        Image.fromarray(np.ascontiguousarray(pixels)).save(buffer, format=format.name, **dict(format.options))
    return buffer.getvalue()


def write_image(path, pixels):
    write_bytes(path, encode_image(pixels, os.path.splitext(path)[1].lower()))


def write_array(path, array):
    buffer = io.BytesIO()
    np.save(buffer, array)
    write_bytes(path, buffer.getvalue())


def aov_paths(image, aovs):
    """The files `write_aovs(image, frame, aovs)` writes (aovs: names of raster/aovs.py's rows); a per-object
    AOV's as a pattern holding {id} (aov_file_exists)."""
    base = os.path.splitext(image)[0]
    return [base + file.suffix for aov in aovs for file in AOVS[aov].files]


def per_object_files(pattern):
    """The existing files of a per-object AOV's path pattern (its {id} any object's number), sorted."""
    import glob

    return sorted(glob.glob(glob.escape(pattern).replace("{id}", "[0-9]*")))


def aov_file_exists(path):
    """Whether an aov_paths path exists: for a per-object pattern, some object's file (a scene's objects are
    not known before it is loaded)."""
    return bool(per_object_files(path)) if "{id}" in path else os.path.exists(path)


def write_aovs(image, frame, aovs):
    """Write each AOV's files of its row (raster/aovs.py) beside `image`, in order; a per-object AOV's one
    file per object, {id} its index."""
    base = os.path.splitext(image)[0]
    for aov in aovs:
        for file in AOVS[aov].files:
            content = file.content(frame)
            for k, array in enumerate(content) if AOVS[aov].per_object else [(None, content)]:
                path = base + file.suffix.format(id=k) if k is not None else base + file.suffix
                if file.suffix.endswith(".npy"):
                    write_array(path, array)
                else:
                    write_image(path, array)


_ERRNOS = (errno.ENOSPC, errno.EDQUOT, errno.EFBIG, errno.EROFS, errno.EACCES, errno.EIO)


class Animation:
    """Frames collected into a .gif (written at `close`) or streamed into an .mp4, at a temporary path: an
    animation of IMAGE_FORMATS, given by `suffix` (the final path's: a temporary's may be cut)."""

    def __init__(self, path, fps, width, height, suffix=None):
        self.path, self.fps = path, fps
        self.format = FORMATS[(suffix or os.path.splitext(path)[1]).lower()]
        self.frames = []
        self.encoder = _Ffmpeg(path, fps, width, height) if self.format.encoder == "ffmpeg" else None

    def add(self, pixels):
        if self.encoder is not None:
            with interrupts.held():
                self.encoder.send(pixels)
        else:
            self.frames.append(pixels)

    def close(self):
        with interrupts.held():
            if self.encoder is not None:
                self.encoder.finish()
            else:
                import imageio.v3 as iio

                # Pillow truncates the delay to 1/100 s: give it whole hundredths, the nearest.
                delay = 10.0 * round(100.0 / self.fps)
                _write_all(self.path, iio.imwrite("<bytes>", np.stack(self.frames), extension=self.format.suffixes[0],
                                                  duration=delay, loop=0, **dict(self.format.options)))

    def abandon(self):
        if self.encoder is not None:
            self.encoder.kill()


class _Ffmpeg:
    """ffmpeg (imageio-ffmpeg's binary) encoding raw RGB frames from a pipe into an H.264 .mp4 at `path`.

    Its messages go to a file, never the terminal; `finish` checks its exit status and raises OSError with
    its first error line (and the errno it names, e.g. ENOSPC) when it failed."""

    def __init__(self, path, fps, width, height):
        import fractions

        import imageio_ffmpeg

        self.path = path
        rate = fractions.Fraction(fps).limit_denominator(1_000_000)
        command = [imageio_ffmpeg.get_ffmpeg_exe(), "-hide_banner", "-nostats", "-loglevel", "error", "-y",
                   "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", f"{width}x{height}", "-framerate", str(rate),
                   "-i", "-", "-an", "-c:v", "libx264", "-pix_fmt", "yuv420p",
                   # yuv420p (what players expect) needs even sizes: pad by one row or column if needed
                   "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-f", "mp4", path]
        self.log = tempfile.TemporaryFile()
        # Its own session: Ctrl-C reaches raster, which decides; ffmpeg ends when its input closes.
        self.process = subprocess.Popen(command, stdin=subprocess.PIPE, stdout=subprocess.DEVNULL,
                                        stderr=self.log, start_new_session=True)

    def send(self, pixels):
        try:
            self.process.stdin.write(np.ascontiguousarray(pixels).data)
        except (BrokenPipeError, ValueError):  # ffmpeg has exited: say why
            self.finish()
            raise OSError(errno.EIO, "ffmpeg stopped reading frames", self.path) from None

    def finish(self):
        with contextlib.suppress(BrokenPipeError):
            self.process.stdin.close()
        status = self.process.wait()
        self.log.seek(0)
        lines = [re.sub(r"^(\[[^]]*\] *)+", "", line).strip()
                 for line in self.log.read().decode("utf-8", "replace").splitlines()]
        self.log.close()
        lines = [line.replace(self.path, "the file") for line in lines if line]
        if status != 0:
            reason = lines[0] if lines else "no message"
            code = next((e for e in _ERRNOS if os.strerror(e) in reason), errno.EIO)
            raise OSError(code, f"ffmpeg failed (exit status {status}): {reason}", self.path)

    def kill(self):
        if self.process.poll() is None:
            self.process.kill()
        with contextlib.suppress(BrokenPipeError):
            self.process.stdin.close()
        self.process.wait()
        if not self.log.closed:
            self.log.close()
