"""Memory: what a render allocates, bounded before it starts, and what the system has.

render_bytes is an upper bound on one render's allocations (each stage's arrays, layout.py);
check_memory compares a need with the memory the system has available before anything is
allocated: on Linux an allocation larger than that usually succeeds and the process is killed
later, when the pages are first written. Plain Python, no Numba: the model and the file readers
check their sizes with it without loading the compiled engine.
"""

from ..aovs import AOV_TABLE
from ..errors import RenderError
from .limits import BIN_CHUNKS, MAX_SIZE, TILE
from ..validate import positive_int

BYTES_PER_PIXEL = sum(aov.bytes_per_pixel for aov in AOV_TABLE if aov.always)  # 12: color, alpha, depth, object_id
# a thread's scratch: zbuf and vis of a band, TILE rows (per pixel of its width), and a batch of 512 pixels.
# A batched pixel has 13 float32 (lighting.Batch: 12 and its visibility's last row of ones), 21 float64
# (shading.Surface), the band's column (int64) and weight (float64): 236 bytes, and 52 more per
# shadow-casting light (a float32 visibility row, Surface.shadowed and shadowed_specular, 3 float64 each).
# BATCH_BYTES still counts 224 (27 float64 and one column, from before float32 lighting, uv, colours and
# shadows): 6 KiB a thread short, and 26 KiB a thread per shadow-casting light.
BAND_BYTES_PER_COLUMN = TILE * (4 + 4)
BATCH_BYTES = 512 * (27 * 8 + 8)


def render_bytes(width, height, vertices, faces, bin_entries, objects=1, lights=1, aovs=(), clipped=0,
                 fan_triangles=0, attributes=0, texels=0, samples=1, shadow_maps=()):
    """An upper bound on the bytes one render allocates: a fresh Renderer's first frame of a scene not yet packed.

    Derived from the arrays the stages allocate (renderer.py, scene.py):
      per pixel     12 (color 3, depth 4, object_id 4, alpha 1), + each AOV of `aovs` asked for (its
                    bytes per pixel, aovs.py: 12 for normals; a per-object one's per object: 1 each for
                    the amodal masks, which add 4 a pixel for the distance they are drawn into, a
                    one-layer band buffer per thread, their own bins and bin starts; uv's 8 with the
                    4 of the face ids it is made from)
      per thread    512 W L + 72 W + 48 W (L + 1) + 114,688 + T / 64, L = 1 + samples (1 for one
                    sample): a band's depth and visibility buffers (64 W float32 and int32 a layer,
                    a layer per sample and the centre), its row's colour, coverage and shares and
                    segments, a batch of 512 pixels (BATCH_BYTES, which undercounts the batch: see
                    its comment), a flag per tile across
      per tile      520: per-chunk bin counts 64 x int64, bin start int64
      per vertex    256: packed positions, normals 2 x 24, object 4; clip 32, eye position 24,
                    eye normal 24, lit colours 48 and their k_s parts 48, outcode 4, snapped xy 16,
                    window z 8; + `attributes` bytes more (16 for packed uv, 24 for colours), + 16 for
                    the uv AOV's own packed uv
      textures      `texels` bytes: the materials' textures' levels, packed together
      per face      171: packed indices 12, object 4, on a line 1; count 4, clipped 1, back 1, barycentric
                    planes 72, fan start 8, raster triangle xy 24, z 24, bbox 16, face 4
      per bin entry 4: one int32 per (raster triangle, 64 x 64 tile its bounding box overlaps)
      per object    1,000 (matrices, material, modes), + 100 per light
      clipping      when `clipped` faces are cut into `fan_triangles` triangles, the raster
                    triangle arrays (68 bytes a row) grow to max(2F, F + fans) rows, one old
                    array (24F) still alive while it is copied; 12 per clipped face for its index
      shadows       `shadow_maps`, a (maps, R) pair per shadow-casting light (1 map for a directional
                    light, 6 for a point light, R x R each): 4 Rmax^2 a map in the one array that holds
                    them (when the lights change, the old array is held already, until the maps still
                    valid are moved out of it), 4 R^2 for the buffer a map smaller than the largest is
                    drawn into (one at a time), and for each resolution R a depth-only renderer of R x R
                    (this bound without its per-pixel images: the maps are drawn straight into the array)
    plus 1 MiB for everything of fixed size. The meshes themselves (48 V + 12 F) are the
    caller's and not counted.
    """
    from .parallel import num_threads  # Numba's thread count: a render has loaded Numba already

    tiles = -(-width // TILE) * -(-height // TILE)
    per_pixel = BYTES_PER_PIXEL + _asked_bytes(aovs, objects)
    if any(aov.per_object for aov in AOV_TABLE if aov.name in aovs):
        per_pixel += 4
        bin_extra = 8 * tiles + 4 * max(bin_entries, 2048) + _thread_bytes(width, 1) * num_threads()
    else:
        bin_extra = 0
    total = (per_pixel * width * height + (8 * BIN_CHUNKS + 8) * tiles + bin_extra
             + (256 + attributes + 16 * ("uv" in aovs)) * vertices + 171 * faces + 4 * max(bin_entries, 2048) + 1000 * objects
             + 100 * objects * lights + texels
             + _thread_bytes(width, samples) * num_threads() + 2**20)
    if fan_triangles:
        total += 68 * max(faces, fan_triangles) + 24 * faces + 12 * clipped
    if shadow_maps:
        largest = max(resolution for _, resolution in shadow_maps)
        total += sum(4 * maps * largest ** 2 for maps, _ in shadow_maps)
        total += 4 * max((resolution ** 2 for _, resolution in shadow_maps if resolution < largest), default=0)
        for resolution in {resolution for _, resolution in shadow_maps}:
            total += render_bytes(resolution, resolution, vertices, faces, bin_entries, objects, 0, clipped=clipped,
                                  fan_triangles=fan_triangles) - BYTES_PER_PIXEL * resolution ** 2
    return total


def _asked_bytes(aovs, objects=1):
    """Bytes per pixel of the AOVs named in `aovs` that not every frame has (a per-object one's, `objects` times)."""
    return sum(aov.bytes_per_pixel * (objects if aov.per_object else 1) for aov in AOV_TABLE
               if aov.name in aovs and not aov.always)


def _thread_bytes(width, samples):
    layers = 1 + (samples if samples > 1 else 0)
    return (BAND_BYTES_PER_COLUMN * layers + 72 + 48 * (layers + 1)) * width + BATCH_BYTES + -(-width // TILE)


def available_memory():
    """Bytes the system can still hand out (Linux's MemAvailable), or None where that is unknown."""
    try:
        with open("/proc/meminfo") as meminfo:
            for line in meminfo:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    return None


def check_memory(needed, what):
    """Raise RenderError, naming `needed` bytes, when the system has less than that available."""
    available = available_memory()
    if available is not None and needed > available:
        raise RenderError(f"{what} needs {needed:,} bytes, but only {available:,} bytes of memory are available")


def check_size(width, height):
    """Validated (width, height): positive integers up to MAX_SIZE."""
    reason = " pixels (the fixed-point range of the rasterizer)"
    return (positive_int("width", width, RenderError, MAX_SIZE, reason),
            positive_int("height", height, RenderError, MAX_SIZE, reason))
