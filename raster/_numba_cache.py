"""Where Numba keeps raster's compiled kernels, and a notice on stderr while it compiles them.

Numba's `cache=True` writes each kernel's machine code beside its source file
(site-packages/raster/__pycache__/*.nbi, *.nbc): pip's uninstall does not know
those files and leaves the folder behind, and Numba reuses them until that one
file changes, though a kernel inlines helpers and constants from other files.
So, unless NUMBA_CACHE_DIR (or numba.config.CACHE_DIR) is set, raster caches
its kernels in a folder of its own,

    $XDG_CACHE_HOME/raster/VERSION-KEY    (~/.cache/raster/..., ~/Library/Caches/raster/... on macOS,
                                          %LOCALAPPDATA%\\raster\\... on Windows)

where KEY hashes the source files of the compiled engine (raster/pipeline/, the
only package that holds Numba code, and raster/aovs.py, whose table lays out the
engine's output images) and Numba's version: after an edit there,
or another version, the kernels compile afresh into a new folder and no stale
kernel can run, while an edit of the command line, the viewer or the model
reuses the kernels already compiled. A new folder prunes the least recently used ones
beyond KEEP. If that folder cannot be written, a per-user folder under the
temporary directory is used instead.

Numba reads numba.config.CACHE_DIR when a function is decorated, not when it
compiles (checked against numba/core/caching.py: the cache locator, and so
the folder, is fixed by `@njit(cache=True)`), so every kernel is decorated by
raster/pipeline/_jit.py's njit, inside `kernels()`, which sets it for the
decoration and restores it after: the caller's own cached functions stay where
Numba puts them. Nothing here imports Numba until a kernel is decorated:
`import raster` does not load the engine.

The first time a raster kernel compiles in a process (Numba's "numba:compile"
event, sent only on a cache miss), one notice says so on stderr, or wherever
`notices(write)` sends it.
"""

import contextlib
import hashlib
import os
import re
import shutil
import sys
import tempfile
import time

from ._version import __version__

PACKAGE = os.path.dirname(os.path.abspath(__file__))
# the engine: every module holding compiled code, and what their kernels read
ENGINE = os.path.join(PACKAGE, "pipeline")
# and the one module outside it that shapes the kernels' types: layout.Outputs has a field per row of its
# AOV_TABLE, and a kernel reads a field by its position, so a row moved must compile afresh
ENGINE_READS = (os.path.join(PACKAGE, "aovs.py"),)
KEEP = 8  # cache folders kept (about 1.5 MB each): one per raster version or source tree used lately
# The first render of a fresh install on the 2-core development machine, in CPU seconds (`python -m
# bench.startup`, docs/startup-results.json, which tests/test_numba_cache.py holds these to): a frame without
# textures, multisampling or shadows (scenes/shaded_sphere2.toml) compiles only its own code; one with all
# three compiles theirs too
COLD_COMPILE_SECONDS = 30
COLD_COMPILE_FULL_SECONDS = 50
_FOLDER_NAME = re.compile(r"^[0-9A-Za-z.+!_-]+-[0-9a-f]{16}$")


def source_key(package=ENGINE, reads=ENGINE_READS):
    """A hash of every .py file in the folder `package` (names and contents), of the files `reads` and of
    Numba's version."""
    import numba

    digest = hashlib.sha256(f"numba {numba.__version__}\n".encode())
    for path in reads:
        with open(path, "rb") as file:
            content = file.read()
        digest.update(f"{os.path.basename(path)}\n{len(content)}\n".encode())
        digest.update(content)
    for folder, subfolders, files in os.walk(package):
        subfolders[:] = sorted(name for name in subfolders if name != "__pycache__")
        for name in sorted(files):
            if name.endswith(".py"):
                path = os.path.join(folder, name)
                with open(path, "rb") as file:
                    content = file.read()
                relative = os.path.relpath(path, package).replace(os.sep, "/")
                digest.update(f"{relative}\n{len(content)}\n".encode())
                digest.update(content)
    return digest.hexdigest()[:16]


def cache_root():
    """The per-user folder holding raster's cache folders."""
    if sys.platform == "win32":
        base = os.environ.get("LOCALAPPDATA") or os.path.expanduser(r"~\AppData\Local")
    elif sys.platform == "darwin":
        base = os.path.expanduser("~/Library/Caches")
    else:
        base = os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache")
    return os.path.join(base, "raster")


def _writable(folder):
    try:
        os.makedirs(folder, exist_ok=True)
        tempfile.TemporaryFile(dir=folder).close()
        return True
    except OSError:
        return False


def _prune(root, keep):
    """Remove raster cache folders in `root` beyond the `keep` most recently used."""
    try:
        entries = [entry for entry in os.scandir(root)
                   if _FOLDER_NAME.match(entry.name) and entry.is_dir(follow_symlinks=False)]
        entries.sort(key=lambda entry: entry.stat(follow_symlinks=False).st_mtime, reverse=True)
    except OSError:
        return
    for entry in entries[keep:]:
        shutil.rmtree(entry.path, ignore_errors=True)  # another process may be using it: it recompiles


def cache_folder():
    """raster's own cache folder for this version and source, made if needed; marked as just used."""
    name = f"{__version__}-{source_key()}"
    for root in (cache_root(), os.path.join(tempfile.gettempdir(), f"raster-cache-{_user()}")):
        folder = os.path.join(root, name)
        fresh = not os.path.isdir(folder)
        if _writable(folder):
            with contextlib.suppress(OSError):
                os.utime(folder)  # its mtime says when it was last used, for _prune
            if fresh:
                _prune(root, KEEP)
            return folder
    return None


def _user():
    try:
        return str(os.getuid())
    except AttributeError:  # Windows
        return os.environ.get("USERNAME", "user")


# The folder this process's kernels are cached in, when raster chose it (None when the user did).
folder = None
_chosen = False  # whether folder has been chosen in this process


@contextlib.contextmanager
def kernels():
    """Inside the block, functions decorated with @njit(cache=True) are cached in raster's folder."""
    global folder, _chosen
    import numba

    _listen()
    if os.environ.get("NUMBA_CACHE_DIR") or (numba.config.CACHE_DIR and numba.config.CACHE_DIR != folder):
        yield  # the user's choice
        return
    if not _chosen:
        folder, _chosen = cache_folder(), True
    if folder is None:
        yield
        return
    numba.config.CACHE_DIR = folder
    try:
        yield
    finally:
        numba.config.CACHE_DIR = ""


# ---------------------------------------------------------------- the notice

def _stderr(text):
    print(text, file=sys.stderr, flush=True)


def _stderr_tick(seconds):
    """The default progress of a compile, on a terminal: one line, updated in place."""
    if seconds is None:
        print("", file=sys.stderr, flush=True)
    else:
        print(f"\rraster: compiling, {seconds:.0f} s so far", end="", file=sys.stderr, flush=True)


_write = _stderr
_tick = None
_noticed = False


@contextlib.contextmanager
def notices(write, tick=None):
    """Inside the block, the compile notice goes to write(text); write=None drops it. tick(seconds), if
    given, is called every second while the kernels compile, from PROGRESS_AFTER seconds on, and
    tick(None) when they are done (a progress bar's caller shows it there; on a terminal the notice's
    own default prints a line)."""
    global _write, _tick
    previous, _write = (_write, _tick), write
    _tick = tick
    try:
        yield
    finally:
        _write, _tick = previous


def _has_index(path):
    try:
        return any(name.endswith(".nbi") for name in os.listdir(path))
    except OSError:
        return False


def notice(cold):
    """What the notice says: a cold cache compiles everything, a warm one only what is new."""
    where = f" (kept in {folder})" if folder else ""
    if cold:
        return (f"raster: compiling the kernels this frame needs for this machine, once per install: about "
                f"{COLD_COMPILE_SECONDS} s of CPU on 2 cores, up to {COLD_COMPILE_FULL_SECONDS} s with textures, "
                f"multisampling and shadows; `raster warmup` compiles them all ahead{where}")
    return f"raster: compiling kernels this render needs for the first time, once per install{where}"


def _first_compile(ev):
    """The notice, when a raster kernel first compiles in this process (Numba's "numba:compile" event)."""
    global _noticed
    dispatcher = ev.data["dispatcher"]
    function = getattr(dispatcher, "py_func", None)
    if _noticed or not getattr(function, "__module__", "").startswith("raster."):
        return
    _noticed = True
    if _write is None:
        return
    try:
        path = dispatcher.stats.cache_path  # None for a kernel without cache=True
        _write(notice(cold=not (path and _has_index(path))))
        tick = _tick or (_stderr_tick if _write is _stderr and sys.stderr.isatty() else None)
        if tick is not None:
            _progress.start(tick)
    except Exception:  # a closed or broken stderr: the notice must not stop the compile
        pass


PROGRESS_AFTER = 3.0  # seconds of compiling before the progress shows


class _Progress:
    """The seconds counted while kernels compile, told to a tick every second from PROGRESS_AFTER on,
    and ended when no kernel has compiled for a second."""

    def __init__(self):
        self.depth = 0  # compiles under way (Numba's compile events nest: a kernel compiles its callees)
        self.last = time.monotonic()

    def start(self, tick):
        import threading

        threading.Thread(target=self._run, args=(time.monotonic(), tick), name="raster-compile-progress",
                         daemon=True).start()

    def _run(self, start, tick):
        shown = False
        try:
            while True:
                time.sleep(1.0)
                now = time.monotonic()
                if self.depth == 0 and now - self.last >= 1.0:
                    break
                if now - start >= PROGRESS_AFTER:
                    tick(now - start)
                    shown = True
            if shown:
                tick(None)
        except Exception:  # a closed stderr: the progress must not stop the compile
            pass


_progress = _Progress()


_listening = False


def _listen():
    """Register the notice's listener with Numba, once."""
    global _listening
    if _listening:
        return
    from numba.core import event

    class FirstCompile(event.Listener):
        def on_start(self, ev):
            _progress.depth += 1
            _first_compile(ev)

        def on_end(self, ev):
            _progress.depth -= 1
            _progress.last = time.monotonic()

    event.register("numba:compile", FirstCompile())
    _listening = True
