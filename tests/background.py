"""Subprocesses a module's fixture needs, started as soon as pytest has chosen the tests.

A first render in a fresh process with an empty kernel cache compiles for a minute or more on one core.
Run by its fixture, that minute comes after the tests before it, with the other core idle; started when
the tests are chosen (conftest.py's pytest_collection_finish, only if a chosen test uses the fixture),
it runs beside them. `register(fixture, start)` at a module's import: `start()` launches the process and
returns a Job; the fixture enters `waited(fixture, start, timeout)`, which takes the started Job (or
starts it then, as when the module is run alone), gives (job, returncode, stdout, stderr) once it has
ended, and removes its folder on leaving.
"""

import contextlib
import shutil
import subprocess
import tempfile

_STARTS = {}
_JOBS = {}


class Job:
    """A subprocess whose output goes to files (a pipe nobody reads for minutes could fill and stall it)."""

    def __init__(self, command, folder=None, **options):
        self.folder = folder or tempfile.mkdtemp(prefix="raster-test-job-")
        self._out = open(f"{self.folder}/stdout", "w+")
        self._err = open(f"{self.folder}/stderr", "w+")
        self.process = subprocess.Popen(command, stdout=self._out, stderr=self._err, text=True, **options)

    def wait(self, timeout):
        """(returncode, stdout, stderr), the process waited for up to `timeout` seconds (then killed)."""
        try:
            self.process.wait(timeout)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
        outputs = []
        for file in (self._out, self._err):
            file.seek(0)
            outputs.append(file.read())
            file.close()
        return self.process.returncode, outputs[0], outputs[1]

    def remove(self):
        if self.process.poll() is None:
            self.process.kill()
            self.process.wait()
        shutil.rmtree(self.folder, ignore_errors=True)


def register(fixture, start):
    _STARTS[fixture] = start


def start_needed(items):
    """Start the job of every registered fixture a chosen test uses."""
    for fixture, start in _STARTS.items():
        if fixture not in _JOBS and any(fixture in getattr(item, "fixturenames", ()) for item in items):
            _JOBS[fixture] = start()


@contextlib.contextmanager
def waited(fixture, start, timeout):
    started = _JOBS.pop(fixture, None)
    job = started if started is not None else start()
    try:
        yield (job,) + job.wait(timeout)
    finally:
        job.remove()


def stop_all():
    for started in _JOBS.values():
        started.remove()
    _JOBS.clear()
