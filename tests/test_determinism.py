"""Images are bit-identical for any NUMBA_NUM_THREADS.

Each thread count runs in its own process (Numba fixes the pool size at
start-up) and renders the same scene: many small overlapping triangles at
equal depth across objects, so that the result depends on the draw order
being kept across the parallel binning chunks, plus clipped geometry and
every shading kernel.
"""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import raster

THREAD_COUNTS = (1, 2)

SCRIPT = r"""
import sys
import numba
import numpy as np
import raster
from raster import primitives

threads = int(sys.argv[2])
assert numba.get_num_threads() == threads, numba.get_num_threads()
rng = np.random.default_rng(5)
camera = raster.Camera.perspective(60.0, 0.2, 30.0, eye=(0, 1.2, 3), target=(0, 0, 0), up=(0, 1, 0))
lights = [raster.Light((2, 3, 2, 1), ambient=(0.1, 0.1, 0.1), attenuation=(1, 0.1, 0.01)),
          raster.Light((-1, 1, 1, 0), diffuse=(0.3, 0.3, 0.5), space="camera")]
scene = raster.Scene(camera=camera, lights=lights, background=(0.1, 0.2, 0.3))
ground = np.eye(4)
ground[1, 3] = -1.0  # a ground plane running behind the camera: clipped
scene.add(primitives.plane((40, 40), (8, 8)), raster.Material(shading="phong", specular=(1, 1, 1)), ground)
for k, shading in enumerate(("flat", "gouraud", "phong", "unlit", "normals", "depth")):
    # coplanar squares at the same depth, overlapping each other and across objects
    corners = rng.uniform(-1.5, 1.5, (400, 1, 2)) + np.array([[0, 0], [0.3, 0], [0.3, 0.3], [0, 0.3]])
    positions = np.concatenate([corners, np.full((400, 4, 1), 0.1 * (k % 2))], axis=2).reshape(-1, 3)
    faces = (np.arange(400)[:, None, None] * 4 + np.array([[0, 1, 2], [0, 2, 3]])).reshape(-1, 3)
    normals = rng.normal(0, 0.3, positions.shape) + (0, 0, 1)
    material = raster.Material(shading=shading, model=("phong", "blinn-phong")[k % 2], specular=(0.5, 0.5, 0.5),
                               double_sided=bool(k % 2), diffuse=rng.uniform(0, 1, 3))
    scene.add(raster.Mesh(positions, faces, normals), material)
scene.add(primitives.icosphere(3), raster.Material(shading="gouraud"), np.diag([0.5, 0.5, 0.5, 1.0]))
frame = raster.Renderer(203, 141).render(scene, aovs=("normals",))
np.savez(sys.argv[1], color=frame.color, depth=frame.depth, object_id=frame.object_id, normals=frame.normals)
"""


@pytest.mark.slow  # two Python processes (NUMBA_NUM_THREADS is read at start)
def test_images_identical_for_one_and_two_threads(tmp_path):
    package_parent = str(Path(raster.__file__).resolve().parent.parent)
    results = {}
    for threads in THREAD_COUNTS:
        env = dict(os.environ, NUMBA_NUM_THREADS=str(threads),
                   PYTHONPATH=os.pathsep.join([package_parent, os.environ.get("PYTHONPATH", "")]))
        out = tmp_path / f"threads{threads}.npz"
        run = subprocess.run([sys.executable, "-c", SCRIPT, str(out), str(threads)], env=env, cwd=tmp_path,
                             capture_output=True, text=True, timeout=300)
        assert run.returncode == 0, run.stderr
        results[threads] = np.load(out)
    one, two = (results[t] for t in THREAD_COUNTS)
    assert (one["object_id"] >= 0).mean() > 0.5
    assert len(np.unique(one["object_id"])) == 9, "every object should be visible"
    for name in ("color", "depth", "object_id", "normals"):
        assert one[name].tobytes() == two[name].tobytes(), f"{name} differs between 1 and 2 threads"
