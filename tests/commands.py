"""Running raster's commands in a test, and watching the processes they start.

  run(capsys, *argv)          raster.cli.main in this process: (exit status, stdout, stderr)
  children()                  {pid: parent pid} of every process, read from /proc (Linux)
  descendants(pid)            every process below `pid`
  running(pid)                alive and not a zombie
  wait_until(condition, s)    poll `condition` for up to `s` seconds; its last value
"""

import os
import time

from raster.cli import main


def run(capsys, *argv):
    """main(argv) -> (exit status, stdout, stderr)."""
    status = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return status, out, err


def children():
    """{pid: parent pid} of every process."""
    parents = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as file:
                    fields = file.read().rsplit(")", 1)[1].split()
            except OSError:  # gone meanwhile
                continue
            parents[int(entry)] = int(fields[1])
    return parents


def descendants(pid):
    parents = children()
    found, frontier = set(), {pid}
    while frontier:
        frontier = {child for child, parent in parents.items() if parent in frontier} - found
        found |= frontier
    return found


def running(pid):
    """Alive and not a zombie (a zombie has exited; only its parent has not collected its status yet)."""
    try:
        with open(f"/proc/{pid}/stat") as file:
            return file.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def wait_until(condition, seconds):
    deadline = time.monotonic() + seconds
    while not condition() and time.monotonic() < deadline:
        time.sleep(0.05)
    return condition()
