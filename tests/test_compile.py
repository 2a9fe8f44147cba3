"""What a first render compiles: only the code its frame needs, each kernel once.

A frame's shading is compiled for its tiles.Features: a frame without shadows, modulated kernels
(textures, vertex colours) or multisampling passes None for each, and Numba prunes the code they
guard, so it compiles none of the shadow lookups, the texture sampler or the multisample resolve
(issue 21: these paths were three quarters of a first render's minute). Checked in a fresh process
with an empty kernel cache, by the kernels Numba reports compiling (its "numba:compile" event), not
by a clock; then a frame that has all three compiles them, which shows the names checked are the
real ones.
"""

import json
import os
import sys
import tempfile

import numpy as np
import pytest

import background

pytestmark = pytest.mark.slow  # two first renders in a fresh process: about 60 s of CPU

FEATURE_KERNELS = {"shadows": "raster.pipeline.shadows.shadow_batch",
                   "textures": "raster.pipeline.sampler.sample_batch",
                   "samples": "raster.pipeline.framebuffer.write_row",
                   "shadow maps": "raster.pipeline.tiles._depth_stage"}

CHILD = r"""
import collections, json, sys, time
import numpy as np
from numba.core import event

compiled = collections.Counter()


class Count(event.Listener):
    def on_start(self, ev):
        function = ev.data["dispatcher"].py_func
        if function.__module__.startswith("raster."):
            compiled[f"{function.__module__}.{function.__qualname__}"] += 1

    def on_end(self, ev):
        pass


event.register("numba:compile", Count())
import raster
from scenes import every_kernel_scene, shaded_sphere

from raster import _numba_cache
said, ticks = [], []
with _numba_cache.notices(said.append, ticks.append):
    raster.render(shaded_sphere(), 32, 32)
    time.sleep(3.0)  # the progress ends one to two seconds after the last compile
plain = dict(compiled)
compiled.clear()
raster.render(every_kernel_scene(), 48, 32, samples=4)  # textured, vertex-coloured, shadowed, 4x
json.dump({"plain": plain, "full": dict(compiled), "said": said, "ticks": ticks}, sys.stdout)
"""


def _start():
    """The child, in a fresh process with an empty cache of its own (started early: tests/background.py)."""
    folder = tempfile.mkdtemp(prefix="raster-test-compile-")
    env = dict(os.environ, XDG_CACHE_HOME=os.path.join(folder, "empty-cache"), PYTHONPATH=os.pathsep.join(
        [os.path.dirname(__file__), os.path.dirname(os.path.dirname(os.path.abspath(__file__)))]))
    env.pop("NUMBA_CACHE_DIR", None)
    return background.Job([sys.executable, "-c", CHILD], folder, env=env)


background.register("compiled", _start)


@pytest.fixture(scope="module")
def compiled():
    with background.waited("compiled", _start, timeout=900) as (_, returncode, out, err):
        assert returncode == 0, err
        return json.loads(out)


def test_a_plain_first_render_compiles_no_shadow_texture_or_multisample_code(compiled):
    plain = compiled["plain"]
    assert "raster.pipeline.shading._shade_band" in plain, sorted(plain)  # it did compile, afresh
    needless = {feature: name for feature, name in FEATURE_KERNELS.items() if name in plain}
    assert needless == {}, f"a plain frame compiled {needless}"


def test_a_first_render_compiles_each_kernel_once(compiled):
    # not twice for int32 and int64 arguments, or for two layouts of one array
    for which in ("plain", "full"):
        twice = {name: count for name, count in compiled[which].items() if count > 1}
        assert twice == {}, f"the {which} frame compiled these more than once: {twice}"


def test_a_frame_with_every_feature_compiles_each_features_code(compiled):
    full = compiled["full"]
    missing = {feature: name for feature, name in FEATURE_KERNELS.items() if name not in full}
    assert missing == {}, f"a textured, shadowed, 4x frame did not compile {missing}: renamed?"
    # and the band shader again, for its own Features
    assert "raster.pipeline.shading._shade_band" in full


def test_a_compile_says_so_once_and_then_how_long_it_has_taken(compiled):
    # the notice once, then (the compile takes tens of seconds) a tick a second from PROGRESS_AFTER on,
    # counting up, and None when the kernels are done
    said, ticks = compiled["said"], compiled["ticks"]
    assert len(said) == 1 and said[0].startswith("raster: compiling the kernels this frame needs")
    counted = ticks[:-1]
    assert ticks[-1] is None and len(counted) >= 3, ticks
    assert counted == sorted(counted) and counted[0] >= 3.0, ticks


def test_warmup_draws_every_kernel_of_the_table():
    """raster warmup's frames hold an object of every row of KERNEL_TABLE (a new kernel is compiled by it
    too), and every combination of the three features."""
    from raster import _warmup
    from raster.pipeline.kernels import KERNEL_TABLE

    drawn = {(item.material.shading, getattr(item.material, "diffuse_texture", None) is not None)
             for item in _warmup.scene(True, True).objects}
    assert drawn == {(kernel.name, kernel.modulated) for kernel in KERNEL_TABLE}
    assert sorted(_warmup.variants()) == sorted({(s, m, n) for s in (False, True) for m in (False, True)
                                                 for n in (1, 4)})


def test_a_warmup_frame_makes_every_aov_of_the_table():
    """Each of its frames asks for every AOV one render makes and is given the flow after (a two-view AOV
    that a render refuses): so every compiled loop behind them is in the cache too."""
    from raster import _warmup
    from raster.aovs import AOV_TABLE

    frame = _warmup.frame_of(False, False, 1)
    assert all(getattr(frame, aov.attribute) is not None for aov in AOV_TABLE), \
        [aov.name for aov in AOV_TABLE if getattr(frame, aov.attribute) is None]
    assert np.nanmax(np.abs(frame.flow)) < 1e-3 and (frame.object_id >= 0).any()
