"""The compiled engine: the stages a frame passes through, in order, one module each.

    scene (packed by raster.model.scene)
      -> vertex.py      object space to clip and eye space; per-vertex lighting
      -> clip.py        clipping against the frustum, set-up of the raster triangles
      -> binning.py     triangles sorted into 64 x 64 screen tiles
      -> shadows.py     shadow maps of the shadow-casting lights (drawn with the stages above)
      -> tiles.py       per band of tiles: rasterize.py (coverage, depth) then shading.py (kernels)
      -> framebuffer.py the output images

layout.py names every array that flows between the stages, with its shape and dtype; limits.py holds
the constants each stage is bounded by, each with its reason. lighting.py and sampler.py are the
shading's lighting contract and texture lookups; parallel.py runs each stage's work items on every core.

Only this package holds Numba code, and raster's kernel cache is keyed on its source alone
(raster/_numba_cache.py).
"""
