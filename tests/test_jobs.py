"""Worker processes end with their parent: `raster render --jobs 2` killed with SIGKILL leaves no worker
rendering the rest of the batch (PR_SET_PDEATHSIG, and the watchdog that backs it), and nothing half-written.
Real processes throughout; what is alive is read from /proc."""

import os
import signal
import subprocess
import sys
import textwrap

import pytest

from commands import descendants, running, wait_until
from compare import leftovers
from raster.cli import jobs
from scenes import scene_file

pytestmark = [pytest.mark.skipif(not os.path.isdir("/proc/self"), reason="reads processes from /proc (Linux)"),
              pytest.mark.slow]  # each test starts raster and its worker processes, and kills some


def test_killing_the_parent_of_a_jobs_run_ends_its_workers(tmp_path):
    scenes = [str(scene_file(tmp_path, name)) for name in "abcd"]
    out = tmp_path / "out"
    parent = subprocess.Popen([sys.executable, "-m", "raster", "render", *scenes, "--jobs", "2", "--frames",
                               "3000", "-o", str(out / "{name}_{frame:04d}.png")],
                              stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        # both workers started and rendering (a cold Numba cache compiles first)
        assert wait_until(lambda: len(list(out.glob("[!.]*.png"))) >= 4, 600)
        workers = descendants(parent.pid)
        assert len([pid for pid in workers if running(pid)]) >= 2
        parent.kill()
        parent.wait()
        assert wait_until(lambda: not any(running(pid) for pid in workers), 10), \
            [pid for pid in workers if running(pid)]
    finally:
        with_group = parent.pid
        parent.kill()
        parent.wait()
        try:
            os.killpg(with_group, signal.SIGKILL)  # whatever is left, should the test fail
        except ProcessLookupError:
            pass
    # the workers unwound through their cleanup: no temporary is left, and they stopped well short of the batch
    assert leftovers(out) == []
    assert len(list(out.glob("*.png"))) < 4 * 3000


WATCHED = textwrap.dedent("""
    import signal, sys, time
    from raster import jobs
    jobs.PR_SET_PDEATHSIG = 0  # an invalid option: prctl fails, and only the watchdog is left to notice
    if sys.argv[2] == "ignores-sigterm":
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
    jobs._exit_with_parent(int(sys.argv[1]))
    print("ready", flush=True)
    time.sleep(600)
""")

MIDDLE = textwrap.dedent("""
    import os, subprocess, sys, time
    child = subprocess.Popen([sys.executable, "-c", sys.argv[1], str(os.getpid()), sys.argv[2]],
                             stdout=subprocess.PIPE, text=True)
    assert child.stdout.readline() == "ready\\n"
    print(child.pid, flush=True)
    time.sleep(600)
""")


@pytest.mark.parametrize("behaviour", ["stops-on-sigterm", "ignores-sigterm"])
def test_the_watchdog_ends_a_worker_whose_parent_died_without_pdeathsig(behaviour):
    middle = subprocess.Popen([sys.executable, "-c", MIDDLE, WATCHED, behaviour], stdout=subprocess.PIPE, text=True)
    try:
        worker = int(middle.stdout.readline())
        assert running(worker)
        middle.kill()
        middle.wait()
        # SIGTERM at once; a worker that cannot unwind (in a compiled kernel, or ignoring it) exits anyway
        assert wait_until(lambda: not running(worker), jobs.PARENT_POLL + jobs.STOP_GRACE + 5)
    finally:
        middle.kill()
        middle.wait()



ABANDONED = textwrap.dedent("""
    from raster.cli.jobs import Pool
    jobs = [b"x" * (1 << 20)] * 2  # given to each worker as it starts: more than a pipe holds
    pool = Pool(1, 1, jobs)
    process, tasks, _ = pool.workers[0]
    process.kill()
    process.join()
    tasks.put(1)  # a job's index, as run sends it, that no worker reads
    pool.close(interrupted=True)
    print("closed", flush=True)
""")


STARTING = textwrap.dedent("""
    import os, signal, time
    from raster.cli.jobs import Pool
    pool = Pool(1, 1, [b"x" * (1 << 20)] * 2)
    process = pool.workers[0][0]
    for _ in range(50):  # Ctrl-C to the group while the worker is still starting: unpickling, importing
        os.kill(process.pid, signal.SIGINT)
        time.sleep(0.02)
    print("alive" if process.is_alive() else f"died {process.exitcode}", flush=True)
    pool.close(interrupted=True)
""")


def test_a_worker_ignores_ctrl_c_from_its_first_instruction():
    # Ctrl-C reaches the whole process group; a worker it met before _initialize_worker set SIGINT aside (as
    # Python started it: unpickling its jobs, importing Numba) printed "Process SpawnProcess-2:" and a
    # KeyboardInterrupt traceback under raster render's one line (once in CI, test_cli's ctrl-c-jobs).
    process = subprocess.run([sys.executable, "-c", STARTING], capture_output=True, text=True, timeout=60)
    assert process.returncode == 0 and process.stdout == "alive\n" and process.stderr == "", process.stderr


def test_a_worker_that_died_leaves_nothing_holding_the_parent_at_exit():
    # Interrupted while a worker was still reading its job (then sent whole through its task queue), raster
    # render printed that it had stopped and then never exited: the queue's feeder thread waited on a pipe no
    # process would read again; where it did not, it left its lock's semaphore to the resource tracker, which
    # said so on stderr. Workers are given the jobs as they start now, sent indices, and close() ends the
    # feeders.
    process = subprocess.run([sys.executable, "-c", ABANDONED], capture_output=True, text=True, timeout=60)
    assert process.returncode == 0 and process.stdout == "closed\n" and process.stderr == "", process.stderr
