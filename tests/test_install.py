"""pip install, uninstall and reinstall of raster in a fresh virtual environment, as a new user does them.

The environment gets raster alone, without dependencies; numba, numpy and the rest are this environment's,
seen through a folder of links (not --system-site-packages, whose own raster, if any, could shadow the one
installed). The Numba cache of the installed copy goes to a temporary XDG_CACHE_HOME, so its first render
compiles cold, as on a fresh machine.
"""

import os
import shutil
import site
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

import raster
from raster import _numba_cache

pytestmark = pytest.mark.slow

REPOSITORY = Path(__file__).resolve().parent.parent
SCENE = "[render]\nwidth = 16\nheight = 16\n[[objects]]\nmesh = { primitive = 'box' }\n"
# What the folder of links leaves out: raster itself, and the build tools pip's isolated builds bring fresh.
NOT_SHARED = ("raster", "__editable__", "setuptools", "pkg_resources", "_distutils_hack", "wheel")


class Environment:
    def __init__(self, root):
        self.root = root
        self.cache = root / "cache"
        self.source = root / "source"  # a copy: building in the repository would leave build/ there
        self.source.mkdir()
        for name in ("pyproject.toml", "README.md", "LICENSE"):
            shutil.copy(REPOSITORY / name, self.source / name)
        shutil.copytree(REPOSITORY / "raster", self.source / "raster", ignore=shutil.ignore_patterns("__pycache__"))
        venv = root / "venv"
        subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
        self.python = str(venv / "bin" / "python")
        self.purelib = Path(self.run("-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])").stdout.strip())
        shared = root / "shared"
        shared.mkdir()
        for folder in dict.fromkeys(site.getsitepackages() + [sysconfig.get_paths()["purelib"]]):
            for entry in os.scandir(folder):
                if not entry.name.lower().startswith(NOT_SHARED) and not entry.name.endswith(".pth"):
                    if not (shared / entry.name).exists():
                        (shared / entry.name).symlink_to(entry.path)
        (self.purelib / "shared-packages.pth").write_text(f"{shared}\n")
        self.run("-m", "pip", "wheel", "--no-deps", "-q", "-w", str(root / "dist"), str(self.source))
        self.wheel = str(next((root / "dist").glob("raster-*.whl")))
        (root / "scene.toml").write_text(SCENE)

    def run(self, *argv, check=True):
        environment = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "PYTHONPATH")}
        environment["XDG_CACHE_HOME"] = str(self.cache)
        result = subprocess.run([self.python, *argv], capture_output=True, text=True, cwd=self.root,
                                env=environment, timeout=600)
        if check:
            assert result.returncode == 0, result.stdout + result.stderr
        return result

    def pip(self, *argv):
        return self.run("-m", "pip", *argv, "-q", "--disable-pip-version-check")

    def render(self):
        return self.run("-m", "raster", "render", "scene.toml", "-o", "out.png", "--overwrite").stderr

    def installed(self):
        """What raster left in site-packages."""
        return sorted(p.name for p in self.purelib.iterdir() if "raster" in p.name.lower())

    def imported_from(self):
        """Where `import raster` finds it, run from another folder than the source's."""
        program = "import raster; raster.Mesh; print(raster.__file__)"
        return Path(self.run("-c", program).stdout.strip())


@pytest.fixture(scope="module")
def environment(tmp_path_factory):
    return Environment(tmp_path_factory.mktemp("install"))


def test_an_installed_raster_caches_outside_site_packages_and_uninstalls_whole(environment):
    environment.pip("install", "--no-deps", environment.wheel)
    assert environment.imported_from() == environment.purelib / "raster" / "__init__.py"
    first = environment.render()
    assert first.count("raster: compiling the kernels this frame needs for this machine") == 1, first
    assert (environment.root / "out.png").stat().st_size > 0
    package = environment.purelib / "raster"
    assert not [p.name for p in package.rglob("*") if p.suffix in (".nbi", ".nbc")]
    key = f"{raster.__version__}-{_numba_cache.source_key()}"  # this copy's source is this checkout's
    assert list((environment.cache / "raster" / key).glob("*/*.nbi"))
    second = environment.render()
    assert "compiling" not in second, second
    environment.pip("uninstall", "-y", "raster")
    assert environment.installed() == []


def test_install_then_editable_and_editable_then_install_both_work(environment):
    environment.pip("install", "--no-deps", environment.wheel)
    environment.render()  # what left site-packages/raster/__pycache__ behind before
    environment.pip("install", "--no-deps", "-e", str(environment.source))
    assert environment.imported_from() == environment.source / "raster" / "__init__.py"
    environment.pip("install", "--no-deps", environment.wheel)
    assert environment.imported_from() == environment.purelib / "raster" / "__init__.py"
    version = subprocess.run([str(Path(environment.python).parent / "raster"), "--version"], capture_output=True,
                             text=True, timeout=120)
    assert version.stdout.startswith(f"raster {raster.__version__} "), version.stderr
    metadata = environment.run("-c", "from importlib.metadata import metadata; m = metadata('raster'); "
                                     "print(m['License-Expression'], m['Version'])").stdout.split()
    assert metadata == ["MIT", raster.__version__]
    environment.pip("uninstall", "-y", "raster")
    assert environment.installed() == []
