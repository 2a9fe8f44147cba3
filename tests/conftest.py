"""pytest fixtures of tests/ (fixtures only: shared scenes are in scenes.py, comparisons in compare.py), and
the hook that starts the subprocesses some fixtures need once the tests are chosen (background.py)."""

import pytest

import background
import raster
from compare import compare_to_reference
from scenes import every_kernel_scene, shaded_sphere


def pytest_collection_finish(session):
    background.start_needed(session.items)


def pytest_sessionfinish(session):
    background.stop_all()  # jobs started for tests that did not run (a failure with -x, an interrupt)


@pytest.fixture(scope="session", autouse=True)
def compiled_kernels():
    """Numba's kernels compiled, or loaded from raster's cache, once, before the first test.

    Every code path a test commonly takes (each kernel and reflection model, textures, both light kinds
    and their shadow maps, the AOVs, multisampling with alpha and sRGB, scenes of one object and of none)
    is drawn once in this process.
    With a cold cache that compiles each kernel once, here, and saves it, instead of in every process
    the first tests start (raster render --jobs, Dask workers), all at once; with a warm one it loads
    them here (about a second), so that the first test's duration is its own.
    """
    scene = every_kernel_scene()
    raster.render(scene, 32, 24, normals=True)
    raster.render(scene, 32, 24, samples=4, color_space="srgb", alpha=True)
    # the vertex stage compiles once per layout Scene.pack_frame gives its normal matrices: (O, 3, 3) with
    # O > 1 (above), O = 1 and O = 0
    raster.render(shaded_sphere(), 16, 16)
    raster.render(raster.Scene(camera=raster.Camera.perspective()), 16, 16)


@pytest.fixture
def assert_matches_reference():
    """compare_to_reference(frame, ref): the engine's Frame against reference.render's, pixel for pixel."""
    return compare_to_reference
