"""Renders from forked processes and from several Python threads at once.

Dataset builders fork (multiprocessing pools, data-loader workers) after the
parent has rendered, and services render from threads. Each case runs in a
fresh interpreter, so that its worker threads start with it.
"""

import subprocess
import sys
import textwrap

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
