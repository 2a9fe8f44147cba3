"""Output files for the command line: whole files or none, and interrupts held back while one is written.

- `atomic_output(path)` yields a temporary path beside `path` (a dot file with the real suffix last, so a
  writer picks the format from it) and renames it to `path` when the block succeeds; on any exception,
  including an interrupt, it removes the temporary file. A reader never sees a partial file.
- `write_image(path, pixels)`: (H, W, 3) or (H, W) uint8 / uint16 pixels, format from the suffix
  (.png, .jpg with quality 95). `write_array(path, array)`: a .npy file.
- `write_aovs(image, frame, aovs)` writes the AOV files beside IMAGE.png: IMAGE.depth.npy (float32 eye-space
  depth, 0 = background) and IMAGE.depth.png (`depth_preview`), IMAGE.normal.png (`normal_image`),
  IMAGE.id.npy (int32 object ids, -1 = background).
- `Animation` collects (H, W, 3) uint8 frames into a .gif (written at `close`) or streams them to ffmpeg
  for an .mp4.
- `interrupts` turns SIGINT / SIGTERM into an exception (KeyboardInterrupt(signum) unless changed), held
  back while a file is being written; `EXIT_SIGNAL` is the exit status for each signal.
"""

import contextlib
import os
import signal
import tempfile

import numpy as np

from .errors import RasterError

EXIT_SIGNAL = {signal.SIGINT: 130, signal.SIGTERM: 143}
# The files each AOV writes beside IMAGE.png, as suffixes replacing .png
AOV_FILES = {"depth": (".depth.npy", ".depth.png"), "normal": (".normal.png",), "id": (".id.npy",)}
AOVS = tuple(AOV_FILES)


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


@contextlib.contextmanager
def atomic_output(path):
    """Yield a temporary path beside `path`; rename it to `path` when the block succeeds, else remove it."""
    folder = os.path.dirname(path) or "."
    os.makedirs(folder, exist_ok=True)
    stem, suffix = os.path.splitext(os.path.basename(path))
    temporary = None
    try:
        # Held, so that an interrupt cannot fall between creating the file and knowing its name.
        with interrupts.held():
            # The real suffix stays last, so writers choose the format from it; the dot hides the file.
            handle, temporary = tempfile.mkstemp(prefix=f".{stem}.", suffix=f".tmp{suffix}", dir=folder)
            os.close(handle)
            os.chmod(temporary, _file_mode())
        yield temporary
        with interrupts.held():
            os.replace(temporary, path)
    except BaseException:
        if temporary is not None:
            with interrupts.held(), contextlib.suppress(FileNotFoundError):
                os.remove(temporary)
        raise


def write_image(path, pixels):
    import imageio.v3 as iio

    with atomic_output(path) as temporary, interrupts.held():
        extension = os.path.splitext(path)[1].lower()
        options = {"quality": 95} if extension in (".jpg", ".jpeg") else {}
        iio.imwrite(temporary, pixels, extension=extension, **options)


def write_array(path, array):
    with atomic_output(path) as temporary, interrupts.held():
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


def aov_paths(image, aovs):
    """The files `write_aovs(image, frame, aovs)` writes."""
    base = os.path.splitext(image)[0]
    return [base + suffix for aov in aovs for suffix in AOV_FILES[aov]]


def write_aovs(image, frame, aovs):
    base = os.path.splitext(image)[0]
    if "depth" in aovs:
        write_array(base + ".depth.npy", frame.depth.astype(np.float32))
        write_image(base + ".depth.png", depth_preview(frame.depth, frame.object_id))
    if "normal" in aovs:
        write_image(base + ".normal.png", normal_image(frame.normals, frame.object_id))
    if "id" in aovs:
        write_array(base + ".id.npy", frame.object_id.astype(np.int32))


class Animation:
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
            with interrupts.held():
                self.encoder.send(np.ascontiguousarray(pixels))
        else:
            self.frames.append(pixels)

    def close(self):
        with interrupts.held():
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
