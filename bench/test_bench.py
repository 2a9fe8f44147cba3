"""pytest-benchmark suite: whole frames of the standard scenes, and each pipeline stage on its own.

  pytest bench/ --benchmark-only   time every benchmark on the full-size scenes
  pytest bench/                    what CI runs (the repo's config adds --benchmark-disable): every
                                   benchmark once, on the scenes' small variants, so the suite cannot rot

The stages are those `Renderer.stages` names. Colour conversion has no stage of its own: the shading
pass writes the uint8 colour directly, so its cost is inside `shading`. Every installed peer's frames
(bench/peers.py) are benchmarked too, each checked against raster's image of the scene: the objects
seen agree but for pixels at edges, and the colours agree (llvmpipe, which shades as raster does) or
at least the lighting does (the others). No test asserts a time.
"""

import functools
import json

import numpy as np
import pytest

from raster import Renderer

from . import scenes
from .__main__ import main, plot
from .peers import PEERS, PeerCannotDraw, PeerUnavailable

STAGES = ("vertex", "clip_setup", "binning", "tiles")
# How far each peer's coverage may stray from raster's: the largest share of pixels whose object differs,
# and how many pixels (in x or y) from an edge between objects in raster's image such a pixel may lie.
# llvmpipe and pyrender sample pixel centres by OpenGL's rules, as raster does; pixerise snaps vertices
# to whole pixels, moving its silhouettes by up to about 1.5 pixels.
COVERAGE = {"llvmpipe": (0.001, 1), "pyrender": (0.001, 1), "pixerise": (0.06, 2)}
# A peer that does not shade as raster does still lights the same scene: the correlation of its colour
# channels with raster's, over the pixels both draw (0.81-0.95 on the standard scenes).
MIN_LIGHTING_CORRELATION = 0.75


@functools.lru_cache(maxsize=None)
def standard(name, small):
    return scenes.SCENES[name](small=small)


def _scene(benchmark, name):
    """The standard scene `name`, small when benchmarks are disabled; labels the benchmark."""
    scene, width, height = standard(name, benchmark.disabled)
    benchmark.extra_info.update(triangles=scene.triangle_count, resolution=f"{width}x{height}")
    return scene, width, height


@functools.lru_cache(maxsize=None)
def _start(name):
    try:
        return PEERS[name](), None
    except PeerUnavailable as exc:
        return None, str(exc)


def started(name):
    """The peer `name`, one per test session, or a skip saying why it is unavailable."""
    peer, reason = _start(name)
    if peer is None:
        pytest.skip(f"{name} unavailable: {reason}")
    return peer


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


def near_an_edge(ids, reach):
    """Pixels within `reach` pixels (in x and y) of a pixel showing another object, or of the border."""
    height, width = ids.shape
    padded = np.pad(ids, reach, constant_values=np.iinfo(ids.dtype).min)
    near = np.zeros(ids.shape, dtype=bool)
    for dy in range(2 * reach + 1):
        for dx in range(2 * reach + 1):
            near |= padded[dy:dy + height, dx:dx + width] != ids
    return near


def assert_coverage_agrees(peer_name, ids, ours):
    share, reach = COVERAGE[peer_name]
    differs = ids != ours
    assert differs.mean() <= share, f"{peer_name} sees another object on {differs.mean():.2%} of the pixels"
    stray = differs & ~near_an_edge(ours, reach)
    assert not stray.any(), f"{peer_name} differs {reach}+ pixels from any edge at (y, x) {np.argwhere(stray)[:5]}"


def assert_lit_alike(color, ids, ours, background):
    """Away from edges the background is the scene's; where both draw, the light falls alike."""
    clear = (ids < 0) & ~near_an_edge(ids, 1)
    assert (color[clear] == np.round(255 * np.asarray(background))).all()
    both = (ids >= 0) & (ours.object_id >= 0)
    correlation = np.corrcoef(color[both].ravel().astype(float), ours.color[both].ravel().astype(float))[0, 1]
    assert correlation >= MIN_LIGHTING_CORRELATION


@pytest.mark.parametrize("name", scenes.SCENES)
@pytest.mark.parametrize("peer_name", PEERS)
def test_peer_frame(benchmark, peer_name, name):
    peer = started(peer_name)
    scene, width, height = _scene(benchmark, name)
    try:
        peer_scene = peer.prepare(scene, width, height)
    except PeerCannotDraw as exc:
        pytest.skip(f"{peer_name} cannot draw {name}: {exc}")
    try:
        peer_scene.render()  # warm: shaders compiled, kernels loaded, buffers uploaded
        benchmark.group = f"{peer_name} frame"
        color = benchmark(peer_scene.render).copy()
        ids = peer_scene.object_ids()
    finally:
        peer_scene.release()
    ours = expected(name, benchmark.disabled)
    assert color.shape == ours.color.shape and color.dtype == np.uint8
    assert (ours.object_id >= 0).mean() > 0.05
    assert_coverage_agrees(peer_name, ids, ours.object_id)
    if peer.compares_colour:
        # the same picture: colours within a few levels on all but silhouette pixels
        assert np.mean(np.abs(color.astype(int) - ours.color.astype(int)).max(axis=2) > 2) < 0.01
    else:
        assert_lit_alike(color, ids, ours, scene.background)


def test_compare_command(tmp_path, capsys):
    path = tmp_path / "results.json"
    assert main(["--small", "--scenes", "sphere,many", "--rounds", "1", "--stages", "--json", str(path)]) == 0
    result = json.loads(path.read_text())
    rows, machine = result["scenes"], result["machine"]
    assert [row["scene"] for row in rows] == ["sphere", "many"]
    assert list(rows[0]["stages_ms"]) == ["prepare", *STAGES]
    # every peer either ran, with a figure or a reason for each scene, or said why it could not start
    assert sorted([*machine["peers"], *machine["peers_unavailable"]]) == sorted(PEERS)
    out = capsys.readouterr().out
    for name in machine["peers"]:
        assert f"{name}/ours" in out
        for row in rows:
            entry = row["peers"][name]
            assert ("cannot_draw" in entry) != ("ms" in entry), entry
            if "ms" in entry:
                assert entry["ms"] > 0 and len(entry["samples_ms"]) == 1
                assert entry["coverage_diff"] <= COVERAGE[name][0]
                assert ("p999_colour_diff" in entry) == PEERS[name].compares_colour
    if "pixerise" in machine["peers"]:
        assert "point lights" in rows[1]["peers"]["pixerise"]["cannot_draw"]
        assert f"pixerise cannot draw many: {rows[1]['peers']['pixerise']['cannot_draw']}" in out


def test_compare_command_peer_selection(tmp_path):
    path = tmp_path / "results.json"
    assert main(["--small", "--scenes", "sphere", "--rounds", "1", "--peers", "pixerise", "--json", str(path)]) == 0
    result = json.loads(path.read_text())
    assert [*result["machine"]["peers"], *result["machine"]["peers_unavailable"]] == ["pixerise"]
    assert list(result["scenes"][0]["peers"]) == list(result["machine"]["peers"])


def test_compare_command_refuses_an_unknown_peer(capsys):
    with pytest.raises(SystemExit):
        main(["--peers", "llvmpipe,swiftshader"])
    assert "--peers: unknown swiftshader; choose from llvmpipe, pixerise, pyrender" in capsys.readouterr().err


def test_compare_command_without_peer(tmp_path):
    path = tmp_path / "results.json"
    assert main(["--small", "--scenes", "overdraw", "--rounds", "1", "--no-peer", "--json", str(path)]) == 0
    (row,) = json.loads(path.read_text())["scenes"]
    assert row["peers"] == {} and row["ours_ms"] > 0


def test_plot(tmp_path):
    pytest.importorskip("matplotlib")
    points = [{"triangles": n, "width": 64 * n, "height": 64, "ours_ms": 1.0 * n,
               "peers_ms": {"llvmpipe": 2.0 * n, "pixerise": None}} for n in (1, 2)]
    paths = plot({"triangles": points, "resolution": points}, str(tmp_path))
    assert all((tmp_path / name).stat().st_size > 0 for name in ("time_vs_triangles.png", "time_vs_resolution.png"))
    assert len(paths) == 2
