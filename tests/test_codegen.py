"""The machine code of the hot loops: what a refactor can silently undo without changing any image.

The band shader (shading._shade_band) borrows every array it touches from its caller and allocates
none, so it is compiled without Numba's reference counting (``_nrt=False``): with it, each read of an
array out of a named tuple inside a pixel loop took and dropped a reference (about 3,700 calls in the
function), which made every frame 4-5x slower (0dbf7e3, found with bench/ and fixed here). The band
shader is compiled afresh (the cached copy has no assembly to inspect) for the types the tile stage
gives it, and its assembly is read. So is the lighting loop's (lighting.light_batch), which runs in
float32 on 8 lanes, and the PBR kernel's (lighting.pbr_batch): one float64 value in it would halve its lanes, an int64 to float conversion or a
helper it cannot inline make it scalar.
"""

import re

import numpy as np
import pytest
from numba import njit, typeof, types

import raster
from raster.pipeline import lighting, shading, tiles
from raster.pipeline.layout import BandBuffers
from scenes import shaded_sphere

pytestmark = pytest.mark.slow  # compiles the band shader afresh: about 20 s of CPU


@pytest.fixture(scope="module")
def band_shader_asm():
    raster.render(shaded_sphere(), 16, 16)
    stage = tiles._tile_stage.signatures[0]
    counter, bins, frame, vertices, setup, outputs, scratch, *features = stage
    # the band shader's own arguments, typed as the tile stage makes them (one thread's slot of the scratch)
    scratch_arrays = tiles.band_scratch(1, 64, np.zeros((1, 2)))
    buffers = BandBuffers(*(array[0] for array in scratch_arrays[:len(BandBuffers._fields)]))
    batch = lighting.new_batch(shading.BATCH, 0)
    surface = shading.new_surface(shading.BATCH, 0)
    signature = (typeof(np.int64(0)), typeof(buffers), typeof(batch), typeof(surface), frame, vertices, setup,
                 outputs, *features)
    fresh = njit(**dict(shading._shade_band.targetoptions, cache=False))(shading._shade_band.py_func)
    fresh.compile(signature)
    return fresh.inspect_asm(signature)


@pytest.fixture(scope="module")
def light_batch_asm():
    raster.render(shaded_sphere(), 16, 16)
    frame = dict(zip(shading.Shaded._fields, tiles._tile_stage.signatures[0][2].types))
    batch = lighting.new_batch(shading.BATCH, 0)
    signature = (types.int64, typeof(batch), types.int64, frame["materials"], frame["lights"], types.boolean,
                 types.int64)
    fresh = njit(**dict(lighting.light_batch.targetoptions, cache=False))(lighting.light_batch.py_func)
    fresh.compile(signature)
    return fresh.inspect_asm(signature)


def packed(asm, suffix):
    """The packed arithmetic of `asm` on 256- or 512-bit registers: suffix "ps", 8 or 16 float32 lanes, or
    "pd", 4 or 8 float64. LLVM picks the host's width: ymm on AVX2 (Zen 3), zmm where AVX-512 is (Zen 5)."""
    return re.findall(rf"^\s*v(?:add|sub|mul|div|fmadd\w*|fmsub\w*|max|min|sqrt){suffix}\s.*[yz]mm", asm, re.M)


def test_the_lighting_loop_runs_on_eight_float32_lanes(light_batch_asm):
    eight, four = packed(light_batch_asm, "ps"), packed(light_batch_asm, "pd")
    assert len(eight) > 100 and four == [], (
        f"light_batch: {len(eight)} packed float32 and {len(four)} packed float64 operations; its loops should "
        f"be float32 throughout (see this file's docstring)")


@pytest.fixture(scope="module")
def pbr_batch_asm():
    scene = shaded_sphere()
    scene.objects[0].material = raster.PBRMaterial(base_color=(0.8, 0.5, 0.3), metallic=0.5, roughness=0.4)
    raster.render(scene, 16, 16)
    frame = dict(zip(shading.Shaded._fields, tiles._tile_stage.signatures[-1][2].types))
    batch = lighting.new_batch(shading.BATCH, 0)
    signature = (types.int64, typeof(batch), typeof(lighting.new_pbr_inputs(shading.BATCH)), types.int64,
                 frame["materials"], frame["lights"])
    fresh = njit(**dict(lighting.pbr_batch.targetoptions, cache=False))(lighting.pbr_batch.py_func)
    fresh.compile(signature)
    return fresh.inspect_asm(signature)


def test_the_pbr_loop_runs_on_eight_float32_lanes(pbr_batch_asm):
    eight, four = packed(pbr_batch_asm, "ps"), packed(pbr_batch_asm, "pd")
    assert len(eight) > 100 and four == [], (
        f"pbr_batch: {len(eight)} packed float32 and {len(four)} packed float64 operations; its loops should "
        f"be float32 throughout (see this file's docstring)")


def test_band_shader_takes_no_references(band_shader_asm):
    # every reference-count call site: NRT_incref / NRT_decref, and the inline check before a decref
    counted = re.findall(r"NRT_(?:incref|decref|MemInfo_call_dtor)", band_shader_asm)
    assert counted == [], f"the band shader counts references ({len(counted)} sites): see this file's docstring"


def test_band_shader_is_vectorised(band_shader_asm):
    # the plain gather's float64 loop on 4 lanes (21 packed operations in a plain frame's shader, which
    # compiles no other gather: tiles.Features), and the lighting, which LLVM inlines into the band
    # shader, in float32 on 8 (133); a scalar gather has none
    four, eight = packed(band_shader_asm, "pd"), packed(band_shader_asm, "ps")
    assert len(four) >= 15 and len(eight) >= 100, (
        f"{len(four)} packed float64 and {len(eight)} float32 operations in the band shader: its loops stopped "
        f"vectorising")
