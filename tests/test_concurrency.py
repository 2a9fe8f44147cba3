"""Renders from forked processes and from several Python threads at once.

Dataset builders fork (multiprocessing pools, data-loader workers) after the
parent has rendered, and services render from threads, with a renderer each or
one shared (its renders then run one at a time). Each case runs in a fresh
interpreter, so that its worker threads start with it (and a crash fails the
test rather than the test run).
"""

import subprocess
import sys
import textwrap

import pytest

pytestmark = pytest.mark.slow  # each case in a Python process of its own (see above)

SCENE = """
import numpy as np, raster

def scene(k):
    s = raster.Scene(camera=raster.Camera.perspective(45, 0.1, 10, eye=(0, 0, 3 + 0.1 * k)),
                     lights=[raster.Light((1, 1, 1, 0))])
    s.add(raster.primitives.icosphere(3), raster.Material(specular=(1, 1, 1), shading="phong"))
    return s

def image(k):
    return raster.render(scene(k), 96, 64).color
"""


def run(body):
    script = textwrap.dedent(SCENE) + textwrap.dedent(body)
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr[-2000:]
    return result.stdout


def test_a_process_forked_after_a_render_renders_too():
    out = run("""
        import multiprocessing
        expected = [image(k) for k in range(4)]
        with multiprocessing.get_context("fork").Pool(2) as pool:
            got = pool.map_async(image, range(4)).get(timeout=120)
        print(all(np.array_equal(a, b) for a, b in zip(expected, got)))
    """)
    assert out.strip() == "True"


def test_renders_from_several_threads_at_once_match_one_at_a_time():
    out = run("""
        import threading
        expected = [image(k) for k in range(3)]
        got = {}
        def work(k):
            got[k] = [image(k) for _ in range(5)]
        threads = [threading.Thread(target=work, args=(k,)) for k in range(3)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        print(all(np.array_equal(expected[k], g) for k in range(3) for g in got[k]))
    """)
    assert out.strip() == "True"


def test_one_renderer_drawing_scenes_in_turn_draws_each_as_a_fresh_one():
    # a frame without shadow-casting lights left scratch rows for none; the next frame's kernels indexed past them
    out = run("""
        def lit(shadows, subdivisions):
            s = raster.Scene(camera=raster.Camera.perspective(45, 0.1, 10, eye=(0.5, 0.5, 3)),
                             lights=[raster.Light((1, 1, 1, 0), shadows=shadows, shadow_resolution=64),
                                     raster.Light((-1, 1, 1, 1), shadows=shadows, shadow_resolution=32)])
            s.add(raster.primitives.icosphere(subdivisions), raster.Material(shading="gouraud"))
            s.add(raster.primitives.plane((6, 6)), transform=np.array([[1, 0, 0, 0], [0, 1, 0, -1], [0, 0, 1, 0], [0, 0, 0, 1.0]]))
            return s
        scenes = [lit(False, 3), lit(True, 2), lit(False, 1), lit(True, 3), lit(True, 1)]
        renderer = raster.Renderer(64, 48)
        print(all(np.array_equal(renderer.render(s).color, raster.render(s, 64, 48).color)
                  for s in scenes + scenes[::-1]))
    """)
    assert out.strip() == "True"


def test_one_renderer_shared_by_threads_draws_each_frame_as_alone():
    # the example: different cameras gave wrong frames, scenes of different sizes SIGSEGV
    out = run("""
        import threading
        def sized(k):
            s = raster.Scene(camera=raster.Camera.perspective(45, 0.1, 10, eye=(0.3 * k, 0, 3 + 0.2 * k)),
                             lights=[raster.Light((1, 1, 1, 0), shadows=k % 2 == 1, shadow_resolution=64)])
            s.add(raster.primitives.icosphere(1 + k % 4), raster.Material(shading=("phong", "gouraud")[k % 2]))
            if k % 3 == 0:
                s.add(raster.primitives.plane((40, 40), divisions=(30 + 20 * k, 3)), transform=np.array(
                    [[1, 0, 0, 0], [0, 1, 0, -1], [0, 0, 1, 0], [0, 0, 0, 1]], dtype=float))
            return s
        scenes = [sized(k) for k in range(6)]
        shared = raster.Renderer(80, 60, samples=4)
        expected = [raster.Renderer(80, 60, samples=4).render(s, aovs=("normals",)) for s in scenes]
        wrong = []
        def work(k):
            for i in range(8):
                j = (k + i) % len(scenes)
                try:
                    frame = shared.render(scenes[j], aovs=("normals",) if k % 2 == 0 else ())
                except Exception as error:  # a thread's exception would not reach the test otherwise
                    wrong.append((k, i, repr(error)))
                    continue
                for name in ("color", "depth", "object_id", "alpha") + (("normals",) if k % 2 == 0 else ()):
                    if not np.array_equal(getattr(frame, name), getattr(expected[j], name)):
                        wrong.append((k, i, name))
        threads = [threading.Thread(target=work, args=(k,)) for k in range(4)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        print(len(wrong), wrong[:5])
    """)
    assert out.strip() == "0 []"


def test_stages_of_a_shared_renderer_refuse_buffers_another_render_overwrote():
    out = run("""
        first, second = scene(0), scene(1)
        renderer = raster.Renderer(48, 32)
        stages = dict(renderer.stages(first))
        stages["vertex"]()
        renderer.render(second)  # writes the renderer's buffers between
        try:
            stages["clip_setup"]()
        except raster.RenderError as error:
            print(type(error).__name__, "run this render's stages again" in str(error))
        frame = [run() for _, run in renderer.stages(first)][-1]
        print(np.array_equal(frame.color, raster.render(first, 48, 32).color))
        # a full pass, another render's stages, then this render's first stage again: its later ones are stale
        ours, theirs = dict(renderer.stages(first)), dict(renderer.stages(second))
        for name in ("vertex", "clip_setup", "binning", "shadow_maps", "tiles"):
            ours[name]()
        theirs["vertex"](), theirs["clip_setup"]()
        ours["vertex"]()
        try:
            ours["tiles"]()
        except raster.RenderError as error:
            print(type(error).__name__)
        # a light's shadows switched off after stages() packed it as casting one
        lit = raster.Scene(lights=[raster.Light(shadows=True, shadow_resolution=32)])
        lit.add(raster.primitives.icosphere(2))
        stages = renderer.stages(lit)
        lit.lights[0].shadows = False
        try:
            [run() for _, run in stages]
        except raster.RenderError as error:
            print(type(error).__name__, "shadow-casting lights changed" in str(error))
    """)
    assert out.split() == ["RenderError", "True", "True", "RenderError", "RenderError", "True"]
