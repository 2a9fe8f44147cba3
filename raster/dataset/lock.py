"""The lock of an output folder: one `raster dataset` run writes into OUT at a time.

`held(out)` is a context manager: it creates OUT/.raster-dataset.lock, a small JSON file naming its holder
(pid, host, the process's start time where the system tells it, when the run started, its command), and
removes it on the way out, however the run ends short of SIGKILL. A run that finds the lock held raises
LockError naming the file and the holder, before touching anything: two runs into one OUT would remove
each other's temporaries and overwrite each other's index.

A lock is stale when its holder ran on this host and is gone: its pid is not running, or is running
another process (a different start time: the pid was reused). A stale lock is broken, and `held` yields
the record of the holder it broke (None otherwise) for the caller to mention. A holder on another host
cannot be checked from here: the error says to remove the file once that run is gone; so does a lock
whose contents cannot be read.

Creating, checking and breaking the lock happen under an flock of OUT itself (where the filesystem has
flock), so that two runs breaking one stale lock cannot both win; the file is created with O_EXCL, which
alone keeps two runs out where flock is missing.
"""

import contextlib
import json
import os
import socket
import sys
import time

from ..io.output import _alive
from .errors import LockError

LOCK_FILE = ".raster-dataset.lock"
MAX_LOCK_BYTES = 64 * 1024  # a lock holds a few hundred bytes; more is not a lock raster wrote


def _start_time(pid):
    """The process's start time in clock ticks since boot (Linux's /proc/PID/stat field 22), or None."""
    try:
        with open(f"/proc/{pid}/stat", "rb") as file:
            text = file.read()
        return int(text[text.rindex(b")") + 2:].split()[19])
    except (OSError, ValueError, IndexError):
        return None


def _record():
    return {"pid": os.getpid(), "host": socket.gethostname(), "process_start": _start_time(os.getpid()),
            "started": time.strftime("%Y-%m-%d %H:%M:%S %z"), "command": " ".join(sys.argv)}


def _read(path):
    """The holder recorded in the lock at `path`: a dict, or None when it holds no readable record;
    FileNotFoundError when there is no lock."""
    with open(path, "rb") as file:
        data = file.read(MAX_LOCK_BYTES + 1)
    try:
        record = json.loads(data.decode("utf-8"))
    except (ValueError, RecursionError):
        return None
    if not (isinstance(record, dict) and isinstance(record.get("pid"), int) and not isinstance(record["pid"], bool)
            and 0 < record["pid"] < 2**31 and isinstance(record.get("host"), str)):
        return None
    return record


def _stale(record):
    """Whether the holder of `record` ran on this host and is gone."""
    if record["host"] != socket.gethostname():
        return False
    pid = record["pid"]
    if not _alive(pid):
        return True
    started, now = record.get("process_start"), _start_time(pid)
    return isinstance(started, int) and now is not None and now != started


def _is_mine(record):
    mine = _record()
    return record is not None and all(record.get(k) == mine[k] for k in ("pid", "host", "process_start"))


@contextlib.contextmanager
def _guard(out):
    """An exclusive flock of the folder `out` (nothing where flock is not supported)."""
    try:
        import fcntl

        handle = os.open(out, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    except (ImportError, OSError):
        yield
        return
    try:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX)
        except OSError:
            pass
        yield
    finally:
        os.close(handle)  # closing releases the flock


def _refused(path, record):
    if record is None:
        return LockError(f"{os.path.dirname(path)} is locked by another raster dataset run: {path} exists but "
                         f"names no holder that can be read; remove it if no run is writing there")
    holder = f"pid {record['pid']} on {record['host']}"
    since = f", started {record['started']}" if isinstance(record.get("started"), str) else ""
    command = f" ({record['command']})" if isinstance(record.get("command"), str) and record["command"] else ""
    if record["host"] == socket.gethostname():
        advice = "wait for it to finish or stop it (a rerun of the same command then resumes)"
    else:
        advice = f"wait for it to finish; if it is gone (a process of another host cannot be checked from here), " \
                 f"remove {path}"
    return LockError(f"{os.path.dirname(path)} is being written by another raster dataset run: {holder}{since}"
                     f"{command}, which holds {path}; {advice}")


def acquire(out):
    """Take the lock of `out`; returns the record of a stale holder it broke, or None. LockError if held."""
    path = os.path.join(out, LOCK_FILE)
    broken = None
    with _guard(out):
        while True:
            try:
                handle = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_CLOEXEC, 0o644)
            except FileExistsError:
                try:
                    record = _read(path)
                except FileNotFoundError:
                    continue  # released in between
                except OSError as exc:
                    raise LockError(f"cannot read the lock {path}: {exc.strerror or exc}") from None
                if record is None or not _stale(record):
                    raise _refused(path, record) from None
                os.remove(path)
                broken = record
                continue
            except OSError as exc:
                raise LockError(f"cannot create the lock {path}: {exc.strerror or exc}") from None
            try:
                data = json.dumps(_record()).encode("utf-8") + b"\n"
                view = memoryview(data)
                while view:
                    view = view[os.write(handle, view):]
                os.fsync(handle)
            except OSError as exc:
                os.close(handle)
                os.remove(path)
                raise LockError(f"cannot write the lock {path}: {exc.strerror or exc}") from None
            os.close(handle)
            return broken


def release(out):
    """Remove the lock of `out` if this process holds it."""
    path = os.path.join(out, LOCK_FILE)
    with _guard(out):
        try:
            if _is_mine(_read(path)):
                os.remove(path)
        except OSError:
            pass


@contextlib.contextmanager
def held(out):
    """Hold the lock of `out` for the block (see the module docstring); yields the stale holder broken, or None."""
    broken = acquire(out)
    try:
        yield broken
    finally:
        release(out)
