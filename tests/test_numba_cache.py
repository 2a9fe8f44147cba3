"""raster's Numba cache folder: keyed on every source file, used by every kernel, and the compile notice.

The real install and uninstall, and a cold first render, are in test_install.py.
"""

import os
import pathlib
import shutil
import sys
import tempfile
import types

import numba
import pytest

import raster
from raster import _numba_cache, cli

SCENES = pathlib.Path(__file__).resolve().parent.parent / "scenes"


def copy_of_the_package(tmp_path):
    package = tmp_path / "raster"
    shutil.copytree(os.path.dirname(raster.__file__), package, ignore=shutil.ignore_patterns("__pycache__"))
    return package


def test_the_key_changes_when_any_source_file_changes(tmp_path):
    package = copy_of_the_package(tmp_path)
    key = _numba_cache.source_key(package)
    assert key == _numba_cache.source_key(os.path.dirname(raster.__file__))  # contents, not where they are
    # A helper another file's kernel inlines, a module without kernels, a new file: each is a new key.
    keys = {key}
    for name in ("shading.py", "validate.py", "new_module.py"):
        with open(package / name, "a") as file:
            file.write("\n# edited\n")
        keys.add(_numba_cache.source_key(package))
    assert len(keys) == 4
    (package / "__pycache__").mkdir()
    (package / "__pycache__" / "x.py").write_text("not source")  # compiled files are not part of the key
    assert _numba_cache.source_key(package) in keys


def test_the_key_changes_when_the_aov_table_changes(tmp_path):
    # layout.Outputs has a field per AOV row and a kernel reads a field by position: a moved row is a new key
    table = tmp_path / "aovs.py"
    shutil.copy(_numba_cache.ENGINE_READS[0], table)
    assert _numba_cache.source_key(reads=(str(table),)) == _numba_cache.source_key()
    with open(table, "a") as file:
        file.write("\n# edited\n")
    assert _numba_cache.source_key(reads=(str(table),)) != _numba_cache.source_key()


def raster_kernels():
    """Every compiled function defined in raster's modules."""
    for name, module in sorted(sys.modules.items()):
        if name == "raster" or name.startswith("raster."):
            for value in vars(module).values():
                if isinstance(value, numba.core.registry.CPUDispatcher) and value.__module__ == name:
                    yield value


@pytest.mark.skipif(bool(os.environ.get("NUMBA_CACHE_DIR")), reason="NUMBA_CACHE_DIR chooses the folder")
def test_every_kernel_caches_in_rasters_folder_keyed_on_the_source():
    import pkgutil

    for module in pkgutil.iter_modules(raster.__path__):  # a module imported late would miss the folder
        __import__(f"raster.{module.name}")
    folder = _numba_cache.folder
    assert os.path.basename(folder) == f"{raster.__version__}-{_numba_cache.source_key()}"
    fallback = os.path.join(tempfile.gettempdir(), f"raster-cache-{_numba_cache._user()}")
    assert os.path.dirname(folder) in (_numba_cache.cache_root(), fallback)
    kernels = list(raster_kernels())
    assert len(kernels) > 10
    for kernel in kernels:
        assert kernel.stats.cache_path is not None, f"{kernel.__name__} is not cached"
        assert os.path.commonpath([kernel.stats.cache_path, folder]) == folder, kernel.__name__
    assert numba.config.CACHE_DIR == ""  # the caller's own functions cache where Numba puts them


def test_old_folders_are_pruned_beyond_the_most_recently_used(tmp_path):
    root = tmp_path / "raster"
    for age in range(12):
        folder = root / f"0.0.{age}-{age:016x}"
        folder.mkdir(parents=True)
        os.utime(folder, (1e9 - age, 1e9 - age))
    (root / "notes").mkdir()  # not a cache folder: left alone
    _numba_cache._prune(str(root), 8)
    assert sorted(p.name for p in root.iterdir()) == sorted([f"0.0.{age}-{age:016x}" for age in range(8)] + ["notes"])


def test_an_unwritable_cache_root_falls_back_to_the_temporary_folder(tmp_path, monkeypatch):
    blocked = tmp_path / "file"
    blocked.write_text("a file where the folder should be")
    monkeypatch.setattr(_numba_cache, "cache_root", lambda: str(blocked / "raster"))
    monkeypatch.setattr(_numba_cache.tempfile, "tempdir", str(tmp_path))
    folder = _numba_cache.cache_folder()
    assert os.path.dirname(os.path.dirname(folder)) == str(tmp_path) and os.path.isdir(folder)


def compile_a_raster_function(module="raster._test_kernel"):
    """Compile a new function as if it were one of raster's kernels; returns its result."""
    namespace = {}
    exec("def twice(x):\n    return 2 * x\n", namespace)
    function = types.FunctionType(namespace["twice"].__code__, {"__name__": module}, "twice")
    return numba.njit(function)(21)


def test_the_first_compile_of_a_raster_kernel_is_announced_once(monkeypatch):
    monkeypatch.setattr(_numba_cache, "_noticed", False)
    said = []
    with _numba_cache.notices(said.append):
        assert compile_a_raster_function("not_raster.module") == 42  # somebody else's function: silent
        assert said == []
        compile_a_raster_function()
        compile_a_raster_function()
    assert len(said) == 1
    assert said[0].startswith("raster: compiling") and "once per install" in said[0]


def test_the_notice_says_how_long_a_cold_compile_takes():
    cold, warm = _numba_cache.notice(cold=True), _numba_cache.notice(cold=False)
    assert f"about {_numba_cache.COLD_COMPILE_SECONDS} s" in cold and " s " not in warm
    assert f"up to {_numba_cache.COLD_COMPILE_FULL_SECONDS} s" in cold


def test_the_command_line_shows_the_notice_once_unless_quiet(tmp_path, capsys, monkeypatch):
    scene = tmp_path / "ball.toml"
    scene.write_text("[render]\nwidth = 16\nheight = 16\n[[objects]]\nmesh = { primitive = 'box' }\n")
    real_render = raster.Renderer.render

    def compiling_render(self, *args, **kwargs):
        compile_a_raster_function()
        return real_render(self, *args, **kwargs)

    monkeypatch.setattr(raster.Renderer, "render", compiling_render)
    for quiet in (False, True):
        monkeypatch.setattr(_numba_cache, "_noticed", False)
        status = cli.main(["render", str(scene), "--frames", "2", "-o", str(tmp_path / "f{frame}.png"),
                           "--overwrite"] + (["--quiet"] if quiet else []))
        _, err = capsys.readouterr()
        assert status == 0
        assert err.count("raster: compiling") == (0 if quiet else 1), err


@pytest.mark.slow  # two worker processes
@pytest.mark.skipif(bool(os.environ.get("NUMBA_CACHE_DIR")), reason="NUMBA_CACHE_DIR chooses the folder")
def test_worker_processes_that_compile_show_the_notice_once(tmp_path, capsys, monkeypatch):
    # The workers find this process's cache less one small kernel, so each compiles it; the parent says it once.
    scenes = []
    for name in ("a", "b"):
        scenes.append(tmp_path / f"{name}.toml")
        scenes[-1].write_text("[render]\nwidth = 16\nheight = 16\n[[objects]]\nmesh = { primitive = 'box' }\n")
    raster.render(raster.load_scene(scenes[0]).scene, 16, 16)  # what the workers need is in this cache now
    cache = tmp_path / "cache" / "raster" / os.path.basename(_numba_cache.folder)
    shutil.copytree(_numba_cache.folder, cache)
    # one index per source tree that shares this key (a clone of the same commit shares it)
    missing = list(cache.glob("*/binning._bin_offsets-*.nbi"))
    assert missing
    for index in missing:
        index.unlink()
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))  # what the spawned workers will read
    status = cli.main(["render", *map(str, scenes), "--jobs", "2", "-o", str(tmp_path / "{name}.png")])
    _, err = capsys.readouterr()
    assert status == 0, err
    assert err.count("raster: compiling kernels this render needs for the first time") == 1, err
    assert any(index.exists() for index in missing)  # compiled and saved again


def test_a_notice_that_cannot_be_written_does_not_stop_the_compile(monkeypatch):
    monkeypatch.setattr(_numba_cache, "_noticed", False)

    def broken(text):
        raise BrokenPipeError(32, "Broken pipe")

    with _numba_cache.notices(broken):
        assert compile_a_raster_function() == 42


def test_the_notices_figures_are_the_measured_ones():
    """COLD_COMPILE_SECONDS and COLD_COMPILE_FULL_SECONDS are the medians of the last `python -m bench.startup
    --json docs/startup-results.json` run (CPU seconds of a first render from an empty cache), rounded up to
    5 s: a change that moves the compile time re-measures it, and the figures follow."""
    import json
    import math
    import pathlib
    import statistics

    path = pathlib.Path(__file__).resolve().parent.parent / "docs" / "startup-results.json"
    measured = json.loads(path.read_text())
    for name, stated in (("cold plain", _numba_cache.COLD_COMPILE_SECONDS),
                         ("cold full", _numba_cache.COLD_COMPILE_FULL_SECONDS)):
        median = statistics.median(run["cpu"] for run in measured[name])
        assert stated == 5 * math.ceil(median / 5), (name, median, stated)


def test_importing_raster_loads_neither_numba_nor_the_dataset_tool():
    """`import raster` and the model (scenes, meshes, materials) load without the compiled engine: Numba is
    half a second of start-up, paid at the first render (raster.Renderer, raster.render), not before."""
    import subprocess
    import sys

    probe = ("import sys, raster\n"
             "scene = raster.Scene()\n"
             "scene.add(raster.primitives.box(), raster.Material())\n"
             "print(sorted(m for m in ('numba', 'raster.renderer', 'raster.dataset', 'raster.viewer') if m in sys.modules))\n"
             "raster.Renderer\n"
             "print('numba' in sys.modules)\n")
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split("\n")[:2] == ["[]", "True"], done.stdout


def test_a_bare_import_loads_no_numpy_and_the_command_lines_parser_no_numba():
    """`import raster` loads neither NumPy nor the model (they load at first use), and building the command
    line's parser (`raster --help`) loads NumPy with one BLAS thread but not Numba: the command line sets
    OPENBLAS_NUM_THREADS before NumPy loads, unless the user set it. Nor does loading a scene file, its
    [render] table checked as the Renderer checks it (`raster info`)."""
    import os
    import subprocess
    import sys

    watched = "('numpy', 'numba', 'raster.model', 'raster.renderer', 'raster.dataset.run')"
    probe = ("import sys, raster\n"
             f"print(sorted(m for m in {watched} if m in sys.modules))\n"
             "import raster.cli, os\n"
             "raster.cli.command.build_parser()\n"
             f"print(sorted(m for m in {watched} if m in sys.modules))\n"
             "print(os.environ['OPENBLAS_NUM_THREADS'])\n"
             "print(raster.Mesh.__module__, raster.image.Frame is raster.Frame, 'Mesh' in dir(raster))\n"
             f"loaded = raster.load_scene({str(SCENES / 'anti_aliasing.toml')!r})\n"
             "print(loaded.samples, 'numba' in sys.modules, 'raster.renderer' in sys.modules)\n")
    for given, threads in ((None, "1"), ("3", "3")):
        env = {key: value for key, value in os.environ.items() if key != "OPENBLAS_NUM_THREADS"}
        if given is not None:
            env["OPENBLAS_NUM_THREADS"] = given
        done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=300, env=env)
        assert done.returncode == 0, done.stderr
        assert done.stdout.split("\n")[:5] == ["[]", "['numpy', 'raster.model']", threads,
                                                "raster.model.mesh True True", "8 False False"], done.stdout
