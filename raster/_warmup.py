"""Warm-up: every kernel compiled ahead of time, so that no later render waits for Numba.

A first render compiles only what its frame needs (tiles.Features: shadows, modulated kernels,
multisampling), once per install and machine, into raster's kernel cache (_numba_cache). `warmup()`
renders one tiny frame for each combination of those features, every shading kernel in each model
under a directional and a point light, so that all of them are in the cache: for a Docker layer or a
machine image built once, a Dask worker's set-up, or a benchmark that should not time a compile.

The frames are drawn one after another in this process, not in parallel processes: Numba keeps one
index file per function, and two processes compiling variants of a function at once can each write
it without the other's entry, which only moves the other's compile to a later render.
"""

import itertools
import time

import numpy as np

from .aovs import AOV_TABLE
from .model import primitives
from .model.camera import Camera
from .model.light import Light
from .model.material import Material, PBRMaterial
from .model.mesh import Mesh
from .model.scene import Scene
from .model.texture import Texture
from .pipeline.kernels import MODELS, MODULATED_KERNELS, SHADINGS
from .renderer import render
from .surface import flow

# every AOV one render makes (flow, made from two views, follows each frame)
EVERY_AOV = tuple(aov.name for aov in AOV_TABLE if not aov.always and not aov.views)
SIZE = 24  # pixels a side: a frame costs next to nothing beside loading (or compiling) its kernels


def variants():
    """The (shadows, modulation, samples) of each frame warmup() renders: every combination."""
    return list(itertools.product((False, True), (False, True), (1, 4)))


def scene(shadows, modulation):
    """Every plain shading kernel in each reflection model on small spheres, and with `modulation` the
    modulated ones and a PBRMaterial's on a textured, vertex-coloured quad, under a directional and a point light that cast
    shadows when asked (small maps)."""
    lights = [Light(position=(1, 2, 3, 0), ambient=(0.2, 0.2, 0.2), specular=(0.5, 0.5, 0.5), shadows=shadows,
                    shadow_resolution=32),
              Light(position=(-2, 1, 2, 1), attenuation=(1, 0.1, 0.0), shadows=shadows, shadow_resolution=32)]
    result = Scene(camera=Camera.perspective(40.0, 0.5, 20.0, eye=(0, 0, 6), target=(0, 0, 0)), lights=lights)
    sphere = primitives.icosphere(0)
    for i, shading in enumerate(SHADINGS):
        for j, model in enumerate(MODELS):
            transform = np.diag([0.4, 0.4, 0.4, 1.0])
            transform[:3, 3] = (i - 2.5, j - 0.5, 0.0)
            result.add(sphere, Material(shading=shading, model=model), transform)
    if modulation:
        quad = Mesh([[-3, -2, -1], [3, -2, -1], [3, 2, -1], [-3, 2, -1]], [[0, 1, 2], [0, 2, 3]],
                    uv=[[0, 0], [1, 0], [1, 1], [0, 1]], colors=np.full((4, 3), 0.8))
        texture = Texture(np.full((4, 4, 3), 200, np.uint8), filter="trilinear")
        for shading in MODULATED_KERNELS:
            result.add(quad, Material(shading=shading, diffuse_texture=texture))
        # glTF's kernel, every map it samples (which a frame with one has `modulation` for)
        result.add(quad, PBRMaterial(metallic=0.5, roughness=0.5, emissive=(0.1, 0.1, 0.1), base_color_texture=texture,
                                     metallic_roughness_texture=texture, occlusion_texture=texture,
                                     emissive_texture=texture))
    return result


def frame_of(shadows, modulation, samples):
    """One of warmup's frames, every AOV made (the flow to its own view too)."""
    drawn = scene(shadows, modulation)
    frame = render(drawn, SIZE, SIZE, samples=samples, aovs=EVERY_AOV)
    frame.flow = np.stack([flow(frame, drawn, drawn)] * 2)
    return frame


def warmup(progress=None):
    """Compile (or load) every kernel raster has, into raster's kernel cache.

    Use it where a first render must not wait: a Docker layer or machine image built once
    (``RUN raster warmup``), a Dask worker's set-up, a benchmark. It renders one tiny frame per
    combination of shadows, modulated kernels and multisampling, so it takes what all of their first
    renders would (from an empty cache, about four minutes of CPU on 2 cores), and 2.5 s once they are
    cached.

    Parameters
    ----------
    progress : callable, optional
        Called as ``progress(done, total, seconds)`` after each frame.

    Returns
    -------
    float
        The seconds it took.

    Examples
    --------
    >>> import raster
    >>> seconds = raster.warmup()  # doctest: +SKIP

    (not run by the tests, for its minute). In a Dockerfile: ``RUN pip install raster && raster warmup``.
    """
    start = time.perf_counter()
    todo = variants()
    for done, variant in enumerate(todo, 1):
        frame_of(*variant)
        if progress is not None:
            progress(done, len(todo), time.perf_counter() - start)
    return time.perf_counter() - start
