"""The machine code of the hot loops: what a refactor can silently undo without changing any image.

The band shader (shading._shade_band) borrows every array it touches from its caller and allocates
none, so it is compiled without Numba's reference counting (``_nrt=False``): with it, each read of an
array out of a named tuple inside a pixel loop took and dropped a reference (about 3,700 calls in the
function), which made every frame 4-5x slower (0dbf7e3, found with bench/ and fixed here). The band
shader is compiled afresh (the cached copy has no assembly to inspect) for the types the tile stage
gives it, and its assembly is read.
"""

import re

import numpy as np
import pytest
from numba import njit, typeof

import raster
from raster.pipeline import lighting, shading, tiles
from raster.pipeline.layout import BandBuffers
from scenes import shaded_sphere

pytestmark = pytest.mark.slow  # compiles the band shader afresh: about 30 s


@pytest.fixture(scope="module")
def band_shader_asm():
    raster.render(shaded_sphere(), 16, 16)
    stage = tiles._tile_stage.signatures[0]
    counter, bins, frame, vertices, setup, outputs, scratch = stage
    # the band shader's own arguments, typed as the tile stage makes them (one thread's slot of the scratch)
    scratch_arrays = tiles.band_scratch(1, 64, np.zeros((1, 2)))
    buffers = BandBuffers(*(array[0] for array in scratch_arrays[:len(BandBuffers._fields)]))
    batch = lighting.new_batch(shading.BATCH, 0)
    surface = shading.new_surface(shading.BATCH, 0)
    signature = (typeof(np.int64(0)), typeof(buffers), typeof(batch), typeof(surface), frame, vertices, setup,
                 outputs)
    fresh = njit(**dict(shading._shade_band.targetoptions, cache=False))(shading._shade_band.py_func)
    fresh.compile(signature)
    return fresh.inspect_asm(signature)


def test_band_shader_takes_no_references(band_shader_asm):
    # every reference-count call site: NRT_incref / NRT_decref, and the inline check before a decref
    counted = re.findall(r"NRT_(?:incref|decref|MemInfo_call_dtor)", band_shader_asm)
    assert counted == [], f"the band shader counts references ({len(counted)} sites): see this file's docstring"


def test_band_shader_is_vectorised(band_shader_asm):
    # packed double-precision ymm arithmetic: the batched gather's and the writers' loops (about 1,400)
    packed = re.findall(r"^\s*v(?:add|sub|mul|div|fmadd\w*|max|min|sqrt)pd\s.*ymm", band_shader_asm, re.M)
    assert len(packed) > 200, f"{len(packed)} packed ymm operations in the band shader: its loops stopped vectorising"
