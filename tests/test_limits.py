"""Determinism and the memory a render needs.

Determinism: a frame is bit-identical across renders, renderers, thread counts
set at run time, and processes started with different NUMBA_NUM_THREADS.

Memory: tracemalloc sees every numpy allocation; the peak a render adds beyond
its inputs must stay under raster.pipeline.memory.render_bytes, the formula
docs/errors-and-limits.md states, and not far under it either (a stale formula fails both ways).
"""

import hashlib
import math
import os
import subprocess
import sys
import tracemalloc
from pathlib import Path

import numba
import numpy as np
import pytest

import reference
import raster
from raster import Camera, Light, Material, Mesh, Renderer, Scene, primitives
from raster.pipeline.clip import GUARD_PIXELS
from raster.pipeline.memory import render_bytes
from scenes import grid_mesh

HERE = Path(__file__).parent


def busy_scene():
    """Every shading kernel and both models, point and directional lights, near-plane clipping, depth ties."""
    camera = Camera.perspective(70.0, 0.3, 30.0, eye=(0.2, 0.5, 2.2), target=(0, 0, -1))
    lights = [Light((1, 2, 3, 0), ambient=(0.05, 0.05, 0.05)),
              Light((-1, 1, 1, 1), diffuse=(0.6, 0.5, 0.4), specular=(1, 1, 1), attenuation=(1, 0.2, 0.05)),
              Light((0, 0, 0, 1), diffuse=(0.2, 0.2, 0.3), space="camera")]
    scene = Scene(camera=camera, lights=lights, background=(0.1, 0.1, 0.2))
    kernels = [("phong", "blinn-phong"), ("phong", "phong"), ("gouraud", "blinn-phong"), ("flat", "phong"),
               ("unlit", "phong"), ("normals", "phong"), ("depth", "phong")]
    for k, (shading, model) in enumerate(kernels):
        transform = np.eye(4)
        transform[:3, 3] = (1.1 * (k % 4) - 1.6, 0.9 * (k // 4) - 0.4, -1.0 - 0.3 * k)
        scene.add(primitives.icosphere(2), Material(diffuse=(0.7, 0.4, 0.2), specular=(0.5, 0.5, 0.5),
                                                    shininess=20.0, shading=shading, model=model,
                                                    double_sided=k % 2 == 1), transform)
    # a floor through the eye (clipped by the near plane), and a coplanar twin to tie on depth
    floor = primitives.plane((40.0, 40.0), (8, 8))
    scene.add(floor, Material(shading="phong", diffuse=(0.3, 0.6, 0.3)))
    drop = np.eye(4)
    drop[1, 3] = -0.8
    scene.add(floor, Material(shading="flat", diffuse=(0.6, 0.3, 0.3)), drop)
    scene.add(floor, Material(shading="gouraud", diffuse=(0.2, 0.2, 0.6)), drop)
    return scene


def digest(frame):
    """sha256 of every output array's bytes."""
    h = hashlib.sha256()
    for array in (frame.color, frame.depth, frame.object_id, frame.normals):
        h.update(np.ascontiguousarray(array).tobytes())
    return h.hexdigest()


SIZE = (203, 141)  # not a multiple of the 64 px tile


def test_a_frame_is_identical_across_renders_and_renderers():
    scene = busy_scene()
    renderer = Renderer(*SIZE)
    first = renderer.render(scene, aovs=("normals",))
    assert (first.object_id >= 0).mean() > 0.5 and len(np.unique(first.object_id)) >= 9
    assert digest(renderer.render(scene, aovs=("normals",))) == digest(first)
    assert digest(Renderer(*SIZE).render(busy_scene(), aovs=("normals",))) == digest(first)
    # a renderer that drew a larger scene in between (scratch arrays grown, holding old data) too
    bigger = Scene(camera=scene.camera)
    bigger.add(primitives.icosphere(5))
    renderer.render(bigger)
    assert digest(renderer.render(scene, aovs=("normals",))) == digest(first)


def test_a_frame_is_identical_across_thread_counts():
    scene = busy_scene()
    previous = numba.get_num_threads()
    try:
        digests = set()
        for threads in range(1, numba.config.NUMBA_NUM_THREADS + 1):
            numba.set_num_threads(threads)
            digests.add(digest(Renderer(*SIZE).render(scene, aovs=("normals",))))
    finally:
        numba.set_num_threads(previous)
    assert len(digests) == 1


SUBPROCESS = """
import sys
sys.path.insert(0, {tests!r})
import numba
import test_limits
from raster import Renderer
frame = Renderer(*test_limits.SIZE).render(test_limits.busy_scene(), aovs=("normals",))
print(numba.config.NUMBA_NUM_THREADS, test_limits.digest(frame))
"""


@pytest.mark.slow  # two Python processes (NUMBA_NUM_THREADS is read at start)
def test_a_frame_is_identical_across_numba_num_threads():
    expected = digest(Renderer(*SIZE).render(busy_scene(), aovs=("normals",)))
    for threads in ("1", "3"):
        env = dict(os.environ, NUMBA_NUM_THREADS=threads)
        out = subprocess.run([sys.executable, "-c", SUBPROCESS.format(tests=str(HERE))], env=env, check=True,
                             capture_output=True, text=True, timeout=300).stdout.split()
        assert out == [threads, expected]


# ---- memory ----

def measured_peak(make_scene, width, height, aovs=()):
    """Bytes a fresh Renderer's first render of a fresh scene allocates at its peak, beyond the scene itself."""
    # the first call of each compiled stage in a process loads it, allocating tens of MB once: not render memory
    Renderer(64, 64).render(make_scene(), aovs=aovs)
    scene = make_scene()
    tracemalloc.start()
    try:
        before = tracemalloc.get_traced_memory()[0]
        Renderer(width, height).render(scene, aovs=aovs)
        return tracemalloc.get_traced_memory()[1] - before
    finally:
        tracemalloc.stop()


def bin_entries_bound(screen, faces, width, height):
    """An upper bound on the (triangle, tile) bin entries: tiles touched by each face's pixel extent, widened by 1.

    `screen` must be the projected vertices of faces that need no clipping.
    """
    corners = screen[faces]
    low = np.floor(corners.min(axis=1) - 1.5).astype(np.int64)
    high = np.ceil(corners.max(axis=1) + 0.5).astype(np.int64)
    size = np.array([width, height])
    visible = np.all((high >= 0) & (low <= size - 1), axis=1)
    low, high = np.clip(low, 0, size - 1), np.clip(high, 0, size - 1)
    tiles = high // 64 - low // 64 + 1
    return int(np.prod(tiles, axis=1)[visible].sum())


@pytest.mark.slow  # 1920 x 1080, a million triangles, its peak memory traced: 3-5 s
def test_peak_memory_of_a_large_render_stays_under_the_formula():
    """1920 x 1080, a mesh of a million triangles on half a million vertices (about 320 MB)."""
    width, height = 1920, 1080
    mesh = grid_mesh(707)
    camera = Camera.orthographic(-1.8, 1.8, -1.01, 1.01, 0.1, 10.0, eye=(0, 0, 3), target=(0, 0, 0))

    def make_scene():
        scene = Scene(camera=camera, lights=[Light((0, 0, 1, 0))])
        scene.add(mesh, Material(shading="phong"))
        return scene

    # the orthographic camera maps x in [-1.8, 1.8] and y in [-1.01, 1.01] onto the frame
    screen = np.column_stack([(mesh.positions[:, 0] + 1.8) / 3.6 * width,
                              (1.01 - mesh.positions[:, 1]) / 2.02 * height])
    entries = bin_entries_bound(screen, mesh.faces, width, height)
    assert len(mesh.faces) <= entries <= 1.2 * len(mesh.faces)
    bound = render_bytes(width, height, len(mesh.positions), len(mesh.faces), entries)
    peak = measured_peak(make_scene, width, height)
    assert 0.9 * bound <= peak <= bound, f"peak {peak:,} bytes against the formula's {bound:,}"


def test_peak_memory_of_a_clipped_render_with_normals_stays_under_the_formula():
    """A floor through the near plane and past the guard band: the clipping terms of the formula."""
    width, height = 640, 480
    mesh = grid_mesh(300)
    camera = Camera.perspective(60, 0.5, 10.0, eye=(0, -1.2, 0.3), target=(0, 0, 0), up=(0, 0, 1))

    def make_scene():
        scene = Scene(camera=camera, lights=[Light((0, 0, 1, 0))])
        scene.add(mesh, Material(shading="phong", double_sided=True))
        return scene

    clip = reference.vertex_stage(make_scene(), width, height)[0].clip
    x, y, z, w = clip.T
    guard_x, guard_y = 1 + 2 * GUARD_PIXELS / width, 1 + 2 * GUARD_PIXELS / height
    # faces with a corner beyond near, far or the guard band are clipped, unless all three corners are beyond
    # one plane of the view volume, which rejects them
    beyond_clip = [z < -w, z > w, x < -guard_x * w, x > guard_x * w, y < -guard_y * w, y > guard_y * w]
    beyond_view = [z < -w, z > w, x < -w, x > w, y < -w, y > w]
    needs_clipping = np.any([plane[mesh.faces].any(axis=1) for plane in beyond_clip], axis=0)
    rejected = np.any([plane[mesh.faces].all(axis=1) for plane in beyond_view], axis=0)
    clipped = int((needs_clipping & ~rejected).sum())
    assert clipped > 100
    # a triangle cut by the six clip planes has at most 9 corners: a fan of at most 7, each in every tile at worst
    in_front = w > 0
    screen = np.column_stack([(x / np.where(in_front, w, 1) * 0.5 + 0.5) * width,
                              (0.5 - y / np.where(in_front, w, 1) * 0.5) * height])
    tiles = math.ceil(width / 64) * math.ceil(height / 64)
    entries = bin_entries_bound(screen, mesh.faces[~needs_clipping & ~rejected], width, height) + 7 * clipped * tiles
    bound = render_bytes(width, height, len(mesh.positions), len(mesh.faces), entries, aovs=("normals",),
                         clipped=clipped, fan_triangles=7 * clipped)
    peak = measured_peak(make_scene, width, height, aovs=("normals",))
    assert 0.8 * bound <= peak <= bound, f"peak {peak:,} bytes against the formula's {bound:,}"


@pytest.mark.slow  # its peak memory traced over many objects and lights: 2-3 s
def test_many_objects_and_lights_stay_under_the_formula():
    width = height = 400
    camera = Camera.orthographic(0, width, 0, height, 0.5, 100.0, eye=(0, 0, 50), target=(0, 0, 0))
    triangle = Mesh([(0.3, 0.4, 0), (3.6, 0.6, 0), (1.5, 3.7, 0)], [[0, 1, 2]])

    def make_scene():
        scene = Scene(camera=camera, lights=[Light((0.2, 0.3, 1.0, 0.0))] * 8)
        for k in range(5000):
            transform = np.eye(4)
            transform[:3, 3] = (4 * (k % 100), 4 * (k // 100), 0)
            scene.add(triangle, Material(shading="flat"), transform)
        return scene

    # each triangle lies within one tile: 4 px cells never straddle a 64 px tile boundary
    bound = render_bytes(width, height, 3 * 5000, 5000, 5000, objects=5000, lights=8)
    peak = measured_peak(make_scene, width, height)
    assert 0.6 * bound <= peak <= bound, f"peak {peak:,} bytes against the formula's {bound:,}"


def test_peak_memory_with_amodal_masks_stays_under_the_formula():
    """Masks of 40 objects: a bool image each, the distances they are drawn into, their bins."""
    width, height = 640, 480
    camera = Camera.orthographic(0, width, 0, height, 0.5, 100.0, eye=(0, 0, 50), target=(0, 0, 0))
    square = Mesh([(0, 0, 0), (60, 0, 0), (60, 60, 0), (0, 60, 0)], [[0, 1, 2], [0, 2, 3]])

    def make_scene():
        scene = Scene(camera=camera, lights=[Light((0.2, 0.3, 1.0, 0.0))])
        for k in range(40):
            transform = np.eye(4)
            transform[:3, 3] = (15 * k, 10 * (k % 7), -0.01 * k)  # overlapping: each hides its neighbours
            scene.add(square, Material(shading="flat"), transform)
        return scene

    entries = 40 * 2 * 4  # each square's two triangles over at most 2 x 2 tiles
    bound = render_bytes(width, height, 4 * 40, 2 * 40, entries, objects=40, aovs=("mask",))
    peak = measured_peak(make_scene, width, height, aovs=("mask",))
    assert 40 * width * height <= peak <= bound, f"peak {peak:,} bytes against the formula's {bound:,}"


def test_peak_memory_with_the_geometry_aovs_stays_under_the_formula():
    """uv, face ids and object coordinates of a floor filling the view: their images, the face ids uv is
    made from even when not handed out, uv's own packed texture coordinates."""
    width, height = 640, 480
    camera = Camera.perspective(30.0, 0.1, 10.0, eye=(0, 1.5, 0.01), target=(0, 0, 0))
    floor = primitives.plane((20.0, 20.0), (30, 30))

    def make_scene():
        scene = Scene(camera=camera, lights=[Light()])
        scene.add(floor)
        return scene

    entries = 2 * 30 * 30 * 12 * 9  # at most the whole image's tiles for every face: far more than needed
    for aovs in (("uv",), ("uv", "face_id", "object_coordinates")):
        bound = render_bytes(width, height, len(floor.positions), len(floor.faces), entries,
                             aovs=aovs + ("face_id",))
        peak = measured_peak(make_scene, width, height, aovs=aovs)
        assert (8 + 4) * width * height <= peak <= bound, f"{aovs}: peak {peak:,} bytes against the formula's {bound:,}"


def test_a_scene_larger_than_memory_is_refused_before_it_is_packed(monkeypatch):
    # the frame is small (64 x 64: 80 kB), the scene's scratch arrays are not (a million faces: about 300 MB)
    renderer = Renderer(64, 64)
    scene = Scene(camera=Camera.orthographic(-1, 1, -1, 1, 0.1, 10, eye=(0, 0, 3), target=(0, 0, 0)))
    scene.add(grid_mesh(707))
    monkeypatch.setattr(raster.pipeline.memory, "available_memory", lambda: 50 * 2**20)
    with pytest.raises(raster.RenderError, match=r"needs [0-9,]+ bytes, but only 52,428,800 bytes"):
        renderer.render(scene)


def test_shadow_maps_stay_under_the_formula():
    """A point light's cube of six 1024 x 1024 maps and a directional light's 512 x 512 one (about 80 MB)."""
    width, height = 320, 240
    mesh = grid_mesh(100)
    camera = Camera.perspective(50, 0.1, 10.0, eye=(0, -2.0, 2.0), target=(0, 0, 0), up=(0, 0, 1))

    def make_scene():
        scene = Scene(camera=camera, lights=[Light((0.2, 0.3, 2.0, 1.0), shadows=True, shadow_resolution=1024),
                                             Light((0.3, 0.2, 1.0, 0.0), shadows=True, shadow_resolution=512)])
        scene.add(mesh, Material(shading="phong"))
        return scene

    entries = bin_entries_bound(np.column_stack([(mesh.positions[:, 0] + 1) * 512, (mesh.positions[:, 1] + 1) * 512]),
                                mesh.faces, 1024, 1024)
    bound = render_bytes(width, height, len(mesh.positions), len(mesh.faces), entries, lights=2,
                         shadow_maps=[(6, 1024), (1, 512)])
    peak = measured_peak(make_scene, width, height)
    assert 0.7 * bound <= peak <= bound, f"peak {peak:,} bytes against the formula's {bound:,}"
    # the lights changing under a renderer that holds their maps: the new array is allocated while the old
    # one (held already) gives up the maps still valid, the point light's six
    renderer, scene = Renderer(width, height), make_scene()
    scene.lights[1].shadow_resolution = 256
    renderer.render(scene)
    scene.lights[1].shadow_resolution = 512
    tracemalloc.start()
    try:
        before = tracemalloc.get_traced_memory()[0]
        renderer.render(scene)
        changed = tracemalloc.get_traced_memory()[1] - before
    finally:
        tracemalloc.stop()
    assert changed <= bound, f"a frame whose lights changed allocated {changed:,} bytes against {bound:,}"
