"""pytest-benchmark suite: whole frames of the standard scenes, and each pipeline stage on its own.

  pytest bench/ --benchmark-only   time every benchmark on the full-size scenes
  pytest bench/                    what CI runs (the repo's config adds --benchmark-disable): every
                                   benchmark once, on the scenes' small variants, so the suite cannot rot

The stages are those `Renderer.stages` names. Colour conversion has no stage of its own: the shading
pass writes the uint8 colour directly, so its cost is inside `shading`. The peer's frames are
benchmarked too where moderngl and EGL are available. No test asserts a time.
"""

import functools
import json

import numpy as np
import pytest

from raster import Renderer

from . import scenes
from .__main__ import main, plot
from .peer import Peer, PeerUnavailable

STAGES = ("vertex", "clip_setup", "binning", "tiles")


@functools.lru_cache(maxsize=None)
def standard(name, small):
    return scenes.SCENES[name](small=small)


def _scene(benchmark, name):
    """The standard scene `name`, small when benchmarks are disabled; labels the benchmark."""
    scene, width, height = standard(name, benchmark.disabled)
    benchmark.extra_info.update(triangles=scene.triangle_count, resolution=f"{width}x{height}")
    return scene, width, height


@pytest.fixture(scope="module")
def peer():
    try:
        return Peer()
    except PeerUnavailable as exc:
        pytest.skip(f"peer unavailable: {exc}")


@functools.lru_cache(maxsize=None)
def expected(name, small):
    """The scene's frame from a fresh renderer: what every timed frame must reproduce."""
    scene, width, height = standard(name, small)
    return Renderer(width, height).render(scene)


def assert_draws_the_scene(color, name, small):
    reference = expected(name, small)
    assert (reference.object_id >= 0).mean() > 0.05, f"{name} draws almost nothing: timing it proves little"
    assert np.array_equal(color, reference.color)


@pytest.mark.parametrize("name", scenes.SCENES)
def test_frame(benchmark, name):
    scene, width, height = _scene(benchmark, name)
    renderer = Renderer(width, height)
    renderer.render(scene)  # warm: compiled code loaded, buffers sized
    benchmark.group = "frame"
    color = benchmark(lambda: renderer.render(scene).color)
    assert_draws_the_scene(color, name, benchmark.disabled)


@pytest.mark.parametrize("stage", STAGES)
@pytest.mark.parametrize("name", scenes.SCENES)
def test_stage(benchmark, name, stage):
    scene, width, height = _scene(benchmark, name)
    renderer = Renderer(width, height)
    stages = renderer.stages(scene)
    for _, run in stages:  # the earlier stages' outputs are what the timed one reads
        run()
    benchmark.group = f"stages of {name}"
    benchmark(dict(stages)[stage])
    # a stage run again on its own leaves what the later stages need: the frame is still right
    frame = None
    for _, run in stages[[n for n, _ in stages].index(stage):]:
        frame = run()
    assert_draws_the_scene(frame.color, name, benchmark.disabled)


@pytest.mark.parametrize("name", scenes.SCENES)
def test_peer_frame(benchmark, peer, name):
    scene, width, height = _scene(benchmark, name)
    peer_scene = peer.prepare(scene, width, height)
    try:
        peer_scene.render()  # warm: llvmpipe compiles its shaders on the first draw
        benchmark.group = "peer frame"
        color = benchmark(peer_scene.render)
        ours = expected(name, benchmark.disabled).color
        assert color.shape == ours.shape
        # the same picture: colours within a few levels on all but silhouette pixels
        assert np.mean(np.abs(color.astype(int) - ours.astype(int)).max(axis=2) > 2) < 0.01
    finally:
        peer_scene.release()


def test_compare_command(tmp_path, capsys):
    path = tmp_path / "results.json"
    assert main(["--small", "--scenes", "sphere,many", "--rounds", "1", "--stages", "--json", str(path)]) == 0
    rows = json.loads(path.read_text())["scenes"]
    assert [row["scene"] for row in rows] == ["sphere", "many"]
    assert list(rows[0]["stages_ms"]) == ["prepare", *STAGES]
    assert "peer/ours" in capsys.readouterr().out


def test_compare_command_without_peer(tmp_path):
    path = tmp_path / "results.json"
    assert main(["--small", "--scenes", "overdraw", "--rounds", "1", "--no-peer", "--json", str(path)]) == 0
    (row,) = json.loads(path.read_text())["scenes"]
    assert row["peer_ms"] is None and row["ours_ms"] > 0


def test_plot(tmp_path):
    pytest.importorskip("matplotlib")
    points = [{"triangles": n, "width": 64 * n, "height": 64, "ours_ms": 1.0 * n, "peer_ms": 2.0 * n} for n in (1, 2)]
    paths = plot({"triangles": points, "resolution": points}, str(tmp_path))
    assert all((tmp_path / name).stat().st_size > 0 for name in ("time_vs_triangles.png", "time_vs_resolution.png"))
    assert len(paths) == 2
