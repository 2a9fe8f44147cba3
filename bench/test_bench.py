"""pytest-benchmark suite: whole frames of the standard scenes, and each pipeline stage on its own.

  pytest bench/ --benchmark-only   time every benchmark on the full-size scenes
  pytest bench/                    what CI runs (the repo's config adds --benchmark-disable): every
                                   benchmark once, on the scenes' small variants, so the suite cannot rot

The stages are those `Renderer.stages` names. Colour conversion has no stage of its own: the shading
pass writes the uint8 colour directly, so its cost is inside `shading`. Every installed peer's frames
(bench/peers.py) are benchmarked too, each checked against raster's image of the scene, drawn with the
scene's Renderer options (scenes.OPTIONS: 4x multisampling, sRGB): the objects seen agree but for
pixels at edges, and the colours agree (llvmpipe, which shades as raster does, within COLOUR's bounds
for the scene) or at least the lighting does (the others); llvmpipe's multisampled frames cover as many
samples of each pixel as raster's. No test asserts a time.
"""

import functools
import gc
import json
import pathlib
import sys

import numpy as np
import pytest

from raster import Renderer
from raster.pipeline.parallel import num_threads

from . import scenes
from .__main__ import BACK_TO_BACK_FRAMES, back_to_back, covered_samples, format_threads, main, plot, thread_sweep
from .peer import SAMPLING_DIFFERENCES
from .peers import PEERS, PeerCannotDraw, PeerUnavailable

STAGES = ("vertex", "clip_setup", "binning", "shadow_maps", "tiles")
# How far each peer's coverage may stray from raster's: the largest share of pixels whose object differs,
# and how many pixels (in x or y) from an edge between objects in raster's image such a pixel may lie.
# llvmpipe and pyrender sample pixel centres by OpenGL's rules, as raster does; pixerise snaps vertices
# to whole pixels, moving its silhouettes by up to about 1.5 pixels.
COVERAGE = {"llvmpipe": (0.001, 1), "pyrender": (0.001, 1), "pixerise": (0.06, 2)}
# A peer that does not shade as raster does still lights the same scene: the correlation of its colour
# channels with raster's, over the pixels both draw (0.81-0.95 on the standard scenes).
MIN_LIGHTING_CORRELATION = 0.75
# How far llvmpipe's colours may stray from raster's, per scene (small variants), over the pixels either
# draws (some sample of), a pixel's difference its largest over the channels in 1/255: (mean, 99.9th
# percentile, share of pixels more than 2 levels off). Lit, unlit and vertex-coloured pixels agree to a
# level but at a few silhouette pixels, 1x or 4x (measured: mean <= 0.11, p99.9 <= 1, share <= 0.09%).
# Textures minified through the mipmap differ more, since llvmpipe takes its level of detail per 2x2 quad
# from differences and an approximate log2 (peer.SAMPLING_DIFFERENCES), most toward checker's horizon
# (measured: 1.38, 10, 13.6%); nearest and bilinear textures agree within a level (TEXTURED_EXACT). sRGB
# adds llvmpipe's approximate sRGB conversions (a level off on 7% of encoded values: sphere_srgb 0.27, 1, 0)
# and more at the edges, where raster averages samples before clamping them
# (test_llvmpipe_multisample_clamps_each_sample). Measured: textured 0.20, 5.1, 0.80%; textured_srgb
# 0.64, 8, 1.17%. The bounds leave a margin of about 1.5x.
COLOUR = {"sphere_srgb": (0.5, 1.0, 0.01), "checker": (2.0, 15.0, 0.20), "textured": (0.4, 8.0, 0.015),
          "textured_srgb": (1.0, 12.0, 0.02)}
LIT_COLOUR = (0.25, 1.0, 0.01)
# Away from edges, the pixels of a textured scene's objects that no trilinear texture covers (nearest,
# bilinear, vertex colours alone): llvmpipe's within this many levels of raster's (measured: 1)
TEXTURED_EXACT = 1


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
    return Renderer(width, height, **scenes.options(name)).render(scene)


def assert_draws_the_scene(color, name, small):
    reference = expected(name, small)
    assert (reference.object_id >= 0).mean() > 0.05, f"{name} draws almost nothing: timing it proves little"
    assert np.array_equal(color, reference.color)


@pytest.mark.parametrize("name", scenes.SCENES)
def test_frame(benchmark, name):
    scene, width, height = _scene(benchmark, name)
    renderer = Renderer(width, height, **scenes.options(name))
    renderer.render(scene)  # warm: compiled code loaded, buffers sized
    benchmark.group = "frame"
    color = benchmark(lambda: renderer.render(scene).color)
    assert_draws_the_scene(color, name, benchmark.disabled)


@pytest.mark.parametrize("stage", STAGES)
@pytest.mark.parametrize("name", scenes.SCENES)
def test_stage(benchmark, name, stage):
    scene, width, height = _scene(benchmark, name)
    renderer = Renderer(width, height, **scenes.options(name))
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
    options = scenes.options(name)
    try:
        peer_scene = peer.prepare(scene, width, height, **options)
    except PeerCannotDraw as exc:
        pytest.skip(f"{peer_name} cannot draw {name}: {exc}")
    try:
        peer_scene.render()  # warm: shaders compiled, kernels loaded, buffers uploaded
        benchmark.group = f"{peer_name} frame"
        color = benchmark(peer_scene.render).copy()
        alpha = peer_scene.alpha().copy() if hasattr(peer_scene, "alpha") else None
        ids = peer_scene.object_ids()
    finally:
        peer_scene.release()
    ours = expected(name, benchmark.disabled)
    assert color.shape == ours.color.shape and color.dtype == np.uint8
    assert (ours.object_id >= 0).mean() > 0.05
    assert_coverage_agrees(peer_name, ids, ours.object_id)
    if alpha is not None:
        # as many samples of every pixel covered (1x: the pixel centre), the sample positions being raster's
        samples = options.get("samples", 1)
        assert np.array_equal(covered_samples(alpha, samples), covered_samples(ours.alpha, samples))
    if peer.compares_colour:
        assert_colours_agree(color, ours, ids, COLOUR.get(name, LIT_COLOUR))
        if name == "textured":
            assert_untextured_and_unmipmapped_agree(color, ours, scene)
    else:
        assert_lit_alike(color, ids, ours, scene.background)


def assert_colours_agree(color, ours, ids, bounds):
    """Colour differences within (mean, p99.9, share more than 2 levels off) over the pixels either draws."""
    mean, p999, share = bounds
    drawn = (ids >= 0) | (ours.object_id >= 0) | (ours.alpha > 0)  # some sample of the pixel is drawn
    diff = np.abs(color.astype(int) - ours.color.astype(int)).max(axis=2)[drawn]
    measured = diff.mean(), np.percentile(diff, 99.9), np.mean(diff > 2)
    assert measured[0] <= mean and measured[1] <= p999 and measured[2] <= share, (
        f"colour differences: mean {measured[0]:.3f} (bound {mean}), p99.9 {measured[1]:.1f} (bound {p999}), "
        f"share more than 2 levels off {measured[2]:.2%} (bound {share:.0%})")


def assert_untextured_and_unmipmapped_agree(color, ours, scene):
    """Away from edges, objects with nearest or bilinear textures or vertex colours alone: within TEXTURED_EXACT."""
    mipmapped = np.array([o.material.diffuse_texture is not None and o.material.diffuse_texture.filter == "trilinear"
                          for o in scene.objects] + [True])  # [-1]: background, not looked at
    inside = ~near_an_edge(ours.object_id, 1) & ~mipmapped[ours.object_id]
    assert inside.mean() > 0.05
    diff = np.abs(color.astype(int) - ours.color.astype(int)).max(axis=2)
    assert diff[inside].max() <= TEXTURED_EXACT, f"{np.argwhere(inside & (diff > TEXTURED_EXACT))[:5]}"


@pytest.mark.slow  # three scenes with their stages, by raster and every installed peer: 5-8 s
def test_compare_command(tmp_path, capsys):
    path = tmp_path / "results.json"
    assert main(["--small", "--scenes", "sphere,many,textured_srgb", "--rounds", "1", "--stages",
                 "--json", str(path)]) == 0
    result = json.loads(path.read_text())
    rows, machine = result["scenes"], result["machine"]
    assert [row["scene"] for row in rows] == ["sphere", "many", "textured_srgb"]
    assert [(row["samples"], row["color_space"]) for row in rows] == [(1, "linear")] * 2 + [(4, "srgb")]
    # the options' cost: textured_srgb timed beside its plain twin, by raster and each peer that draws it
    assert "plain" not in rows[0] and set(rows[2]["plain"]) == {"ours", *(n for n, e in rows[2]["peers"].items()
                                                                          if "ms" in e)}
    assert all(p["ms"] > 0 and p["cost"] > 0 and len(p["samples_ms"]) == 1 for p in rows[2]["plain"].values())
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
                assert ("mean_colour_diff" in entry) == PEERS[name].compares_colour
    if "llvmpipe" in machine["peers"]:
        # the textured, multisampled sRGB scene is drawn alike, every pixel covering as many samples
        entry = rows[2]["peers"]["llvmpipe"]
        assert entry["sample_coverage_diff"] == 0.0 and entry["p999_colour_diff"] <= COLOUR["textured_srgb"][1]
        assert "llvmpipe on textured_srgb: the count of covered samples differs on 0.0000% of the pixels" in out
        assert "textured_srgb: samples=4, color_space='srgb' costs raster " in out
        assert any(SAMPLING_DIFFERENCES in note for note in entry["notes"])
    for name, reason in (("pixerise", "anti-aliasing"), ("pyrender", "textured")):
        if name in machine["peers"]:
            assert reason in rows[2]["peers"][name]["cannot_draw"]
    if "pixerise" in machine["peers"]:
        assert "point lights" in rows[1]["peers"]["pixerise"]["cannot_draw"]
        assert f"pixerise cannot draw many: {rows[1]['peers']['pixerise']['cannot_draw']}" in out


def test_llvmpipe_multisamples_at_raster_sample_positions():
    """The peer compares 4x frames only because llvmpipe's 4 sample positions are raster's; it has no other count."""
    peer = started("llvmpipe")
    assert peer.check_samples(4) is None
    scene, width, height = standard("sphere", True)
    with pytest.raises(PeerCannotDraw, match="samples=2"):
        peer.prepare(scene, width, height, samples=2)


def _overbright_edge():
    """An unlit quad of colour (2, 0.5, 0.5) over black, its right edge slanting across 8 x 8 pixels."""
    from raster import Camera, Material, Mesh, Scene

    positions = np.array([[-1, -1, 0], [0.1, -1, 0], [-0.3, 1, 0], [-1, 1, 0]], dtype=float)
    scene = Scene(camera=Camera.orthographic(-1, 1, -1, 1, 0.1, 10, eye=(0, 0, 1), target=(0, 0, 0)),
                  background=(0, 0, 0))
    scene.add(Mesh(positions, [[0, 1, 2], [0, 2, 3]]), Material(diffuse=(2.0, 0.5, 0.5), shading="unlit"))
    return scene


def test_llvmpipe_stores_each_sample_clamped():
    """What the next test expects is OpenGL's: llvmpipe's edge pixels of a colour beyond 1 are k / 4 of it clamped."""
    peer = started("llvmpipe")
    prepared = peer.prepare(_overbright_edge(), 8, 8, samples=4)
    try:
        red = prepared.render()[:, :, 0].astype(int)
        covered = covered_samples(prepared.alpha(), 4)
    finally:
        prepared.release()
    assert set(np.unique(covered)) == {0, 1, 2, 3, 4}
    assert np.array_equal(red, (255 * covered + 2) // 4)


def test_llvmpipe_multisample_clamps_each_sample():
    """A pixel with k of its 4 samples on a colour beyond 1 over black: OpenGL stores each sample clamped to
    [0, 1] and averages what is stored, k / 4 (llvmpipe: red 64, 128, 191 at one, two, three samples)."""
    scene = _overbright_edge()
    ours = Renderer(8, 8, samples=4).render(scene)
    covered = covered_samples(ours.alpha, 4)
    assert set(np.unique(covered)) == {0, 1, 2, 3, 4}
    # what OpenGL's clamped samples average to, independent of any peer
    assert np.array_equal(ours.color[:, :, 0], (255 * covered + 2) // 4)


@functools.lru_cache(maxsize=None)
def reference():
    """tests/reference.py, raster's float64 twin (its folder put on the path, as pytest does for its own tests)."""
    folder = str(pathlib.Path(__file__).resolve().parent.parent / "tests")
    if folder not in sys.path:
        sys.path.insert(0, folder)
    import reference as module
    return module


def ground_uv(scene, width, height, x, y):
    """(u, v) of checker's ground plane (y = 0) seen through window points (x, y), exactly: a ray from the eye."""
    window_from_world = scene.camera.clip_from_view(width, height) @ scene.camera.view_from_world
    ndc = np.stack([2.0 * x / width - 1.0, 1.0 - 2.0 * y / height, np.zeros_like(x), np.ones_like(x)])
    ends = []
    for z in (-1.0, 1.0):
        ndc[2] = z
        point = np.einsum("ij,j...->i...", np.linalg.inv(window_from_world), ndc)
        ends.append(point[:3] / point[3])
    near, far = ends
    hit = near + near[1] / (near[1] - far[1]) * (far - near)
    return hit[0] * scenes.GROUND_UV[0], hit[2] * scenes.GROUND_UV[1]


def llvmpipe_level_of_detail(scene, width, height, texture):
    """lambda at each pixel as llvmpipe takes it: one per 2x2 quad, from the differences of (u, v) between the
    quad's first pixel and the next across and down, lambda = log2(rho^2) / 2 by its piecewise-linear log2,
    floor(log2 x) - 1 + x / 2^floor(log2 x) (exact at powers of two)."""
    y, x = np.mgrid[0:height, 0:width].astype(float)
    qx, qy = x - x % 2 + 0.5, y - y % 2 + 0.5
    u0, v0 = ground_uv(scene, width, height, qx, qy)
    rho2 = 0.0
    for dx, dy in ((1.0, 0.0), (0.0, 1.0)):
        u1, v1 = ground_uv(scene, width, height, qx + dx, qy + dy)
        rho2 = np.maximum(rho2, ((u1 - u0) * texture.width) ** 2 + ((v1 - v0) * texture.height) ** 2)
    with np.errstate(divide="ignore", invalid="ignore"):
        exponent = np.floor(np.log2(rho2))
        return 0.5 * (exponent - 1.0 + rho2 / 2.0 ** exponent)


def test_llvmpipe_trilinear_is_raster_sampling_at_llvmpipe_level_of_detail():
    """checker's ground unlit (its colour the texel): llvmpipe's image is the reference sampler's with
    llvmpipe's level of detail, to its 8-bit filter weights (with GALLIVM_PERF=no_aos_sampling, which makes
    llvmpipe filter in float: a level apart on 0.04% of the pixels, equal elsewhere), so the texture, its levels,
    filter and wrap are raster's, and the level of detail explains the rest: raster's image, at its exact
    per-pixel lambda, differs from llvmpipe's three times as much."""
    peer = started("llvmpipe")
    scene, width, height = scenes.checker(small=True)
    scene.objects[0].material.shading = "unlit"
    texture = scene.objects[0].material.diffuse_texture
    prepared = peer.prepare(scene, width, height)
    try:
        theirs = prepared.render().astype(int)
    finally:
        prepared.release()
    ours = Renderer(width, height).render(scene)
    ground = (ours.object_id == 0) & ~near_an_edge(ours.object_id, 1)
    assert ground.mean() > 0.3
    y, x = np.nonzero(ground)
    u, v = ground_uv(scene, width, height, x + 0.5, y + 0.5)
    # derivatives that give the reference sampler llvmpipe's lambda
    scale = 2.0 ** llvmpipe_level_of_detail(scene, width, height, texture)[ground] / texture.width
    texel = reference().sample_texture(texture, u, v, scale, 0.0 * scale, 0.0 * scale, 0.0 * scale)[:, :3]
    emulated = np.floor(255.0 * texel + 0.5).astype(int)
    to_emulated = np.abs(theirs[ground] - emulated).max(axis=1)
    to_ours = np.abs(theirs[ground] - ours.color[ground].astype(int)).max(axis=1)
    # measured: within 2 levels, more than 1 on 0.01% of the pixels, mean 0.46 (raster's: max 11, mean 1.33)
    assert to_emulated.max() <= 2 and np.mean(to_emulated > 1) <= 0.001 and to_emulated.mean() <= 0.7
    assert to_ours.mean() > 2 * to_emulated.mean()


def test_llvmpipe_draws_alike_after_a_pyrender_peer_is_dropped():
    """A pyrender renderer deleted terminates the EGL display the llvmpipe peer's context lives on, which
    then draws garbage without an error: every PyrenderPeer shares one renderer, kept for the process."""
    peer = started("llvmpipe")
    if _start("pyrender")[0] is None:
        pytest.skip("pyrender unavailable")
    scene, width, height = standard("sphere", True)

    def frame():
        prepared = peer.prepare(scene, width, height)
        try:
            return prepared.render().copy()
        finally:
            prepared.release()

    before = frame()
    PEERS["pyrender"]()  # made and dropped at once
    gc.collect()
    assert np.array_equal(frame(), before)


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


@pytest.mark.slow  # matplotlib's import and three figures: 2-3 s
def test_plot(tmp_path):
    pytest.importorskip("matplotlib")
    points = [{"triangles": n, "width": 64 * n, "height": 64, "ours_ms": 1.0 * n,
               "peers_ms": {"llvmpipe": 2.0 * n, "pixerise": None}} for n in (1, 2)]
    threads = [{"scene": "sphere", "ms": {1: 2.0, 2: 1.1}, "speedup": {1: 1.0, 2: 2.0 / 1.1}}]
    paths = plot({"triangles": points, "resolution": points, "threads": threads}, str(tmp_path))
    names = ("time_vs_triangles.png", "time_vs_resolution.png", "time_vs_threads.png")
    assert all((tmp_path / name).stat().st_size > 0 for name in names)
    assert len(paths) == 3


def test_thread_sweep_times_each_thread_count_and_restores_the_setting():
    import numba
    before = num_threads()
    (point,) = thread_sweep(["sphere"], 1, small=True)
    assert list(point["ms"]) == list(range(1, before + 1)) and all(ms > 0 for ms in point["ms"].values())
    assert point["speedup"][1] == 1.0 and num_threads() == before == numba.get_num_threads()
    assert "sphere" in format_threads([point])


def test_back_to_back_draws_each_its_frames_in_a_row_every_round():
    calls = []
    ms = back_to_back({"a": lambda: calls.append("a"), "b": lambda: calls.append("b")}, 2)
    assert set(ms) == {"a", "b"} and all(value >= 0 for value in ms.values())
    # rounds rotate the order; within a round each draw's frames come one after another
    frames = BACK_TO_BACK_FRAMES
    assert calls == ["a"] * frames + ["b"] * frames + ["b"] * frames + ["a"] * frames


@pytest.mark.slow  # two rounds of the shadows scene and its twin, by every peer: 2-3 s
def test_compare_command_times_shadows_beside_the_scene_without(tmp_path, capsys):
    path = tmp_path / "results.json"
    assert main(["--small", "--scenes", "shadows", "--rounds", "2", "--json", str(path)]) == 0
    row = json.loads(path.read_text())["scenes"][0]
    # no peer draws shadow maps: each says so; raster's cost is against its own frame without, and redrawing
    assert all("shadow" in entry["cannot_draw"] for entry in row["peers"].values())
    assert set(row["plain"]) == {"ours"} and row["plain"]["ours"]["cost"] > 0 and row["redrawn"]["cost"] > 0
    assert len(row["redrawn"]["samples_ms"]) == 2
    out = capsys.readouterr().out
    assert "shadows: shadows, their maps kept from frame to frame, costs raster " in out
    assert "shadows: shadows, their maps drawn again every frame (a moving light), cost raster " in out


def test_the_shadows_scene_differs_from_its_twin_without():
    scene, width, height = scenes.shadows(small=True)
    assert all(light.shadows for light in scene.lights)
    assert not any(light.shadows for light in scenes.copy(scene, shadows=False).lights)
    plain = Renderer(width, height).render(scenes.copy(scene, shadows=False)).color
    assert not np.array_equal(Renderer(width, height).render(scene).color, plain)  # the shadows show
