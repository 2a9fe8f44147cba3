"""raster view without a browser: the server started on 127.0.0.1 by each test module and stopped after it,
driven through its WebSocket as the page drives it (tests/viewer_client.py). Every frame is compared with
raster.render of a scene the test builds itself with the public API; the camera moves are checked against
their geometric meaning. A few tests run `raster view` as a real process (URL, token, Ctrl-C)."""

import asyncio
import math
import pathlib
import re
import signal
import subprocess
import sys
import tomllib

import aiohttp
import imageio.v3 as iio
import numpy as np
import pytest

import raster
from raster.viewer.inputs import open_input
from raster.viewer.protocol import MAX_MESSAGE
from raster.viewer.server import ServerThread
from viewer_client import Tab, run, ws_url

ROOT = pathlib.Path(__file__).resolve().parent.parent
SPHERE2 = ROOT / "scenes" / "shaded_sphere2.toml"
KNOT = ROOT / "scenes" / "models" / "knot.obj"
WIDTH, HEIGHT = 160, 120


@pytest.fixture(scope="module")
def server():
    with ServerThread(open_input(str(SPHERE2)), refine_delay=0.03) as running:
        yield running


def expected_scene(width=WIDTH, height=HEIGHT, shading="phong", model="blinn-phong", light=None, eye=(0, 0, 1.5),
                   mesh=None, **material):
    """shaded_sphere2.toml built with the API, its orthographic extents widened to width / height."""
    half = 3.0 * width / height
    camera = raster.Camera.orthographic(-half, half, -3, 3, -10, 10, eye=eye, target=(0, 0, 0), up=(0, 1, 0))
    lights = [light] if light is not None else [raster.Light(position=(1, 1, 1, 0), ambient=(0.2, 0.2, 0.2),
                                                             space="camera")]
    scene = raster.Scene(camera=camera, lights=[x for x in lights if x], background=(1, 1, 1))
    fields = dict(ambient=(1, 0, 1), diffuse=(1, 0.8, 0), specular=(1, 1, 1), shininess=20.0) | material
    scene.add(mesh or raster.primitives.tetra_sphere(3, normals="true"),
              raster.Material(shading=shading, model=model, **fields))
    return scene


async def opened(url, width=WIDTH, height=HEIGHT, **options):
    tab = await Tab(url, **options).__aenter__()
    await tab.change(type="resize", width=width, height=height)
    return tab


# ---------------------------------------------------------------- access

def test_the_page_and_the_websocket_need_the_token(server):
    base = server.url.split("/?")[0]

    async def scenario():
        async with aiohttp.ClientSession() as http:
            page = await http.get(server.url)
            assert page.status == 200 and 'src="viewer.js"' in await page.text()
            assert "connect-src 'self'" in page.headers["Content-Security-Policy"]
            for url in (base + "/", base + "/?token=wrong", base + "/?token=" + server.server.token[:-1]):
                assert (await http.get(url)).status == 403, url
            for name in ("viewer.js", "viewer.css"):
                assert (await http.get(f"{base}/{name}")).status == 200
            for path in ("/index.html", "/static/viewer.js", "/../protocol.py", "/%2e%2e/server.py", "/favicon.ico"):
                assert (await http.get(base + path)).status == 404, path
            with pytest.raises(aiohttp.WSServerHandshakeError) as refused:
                await http.ws_connect(ws_url(server.url, token=False))
            assert refused.value.status == 403
            with pytest.raises(aiohttp.WSServerHandshakeError) as refused:
                await http.ws_connect(ws_url(server.url) + "x")
            assert refused.value.status == 403
            # another web page's script cannot use the token-bearing URL either
            with pytest.raises(aiohttp.WSServerHandshakeError) as refused:
                await http.ws_connect(ws_url(server.url), origin="http://evil.example")
            assert refused.value.status == 403
            # a DNS-rebound name for 127.0.0.1 is not this server's name
            rebound = await http.get(server.url, headers={"Host": "attacker.example"})
            assert rebound.status == 403
    run(scenario())


# ---------------------------------------------------------------- frames against raster.render

def test_the_first_still_frame_is_raster_render_of_the_scene_file(server):
    async def scenario():
        tab = await opened(server.url)
        header, pixels = await tab.still()
        await tab.__aexit__()
        return header, pixels

    header, pixels = run(scenario())
    assert (header["width"], header["height"], header["format"]) == (WIDTH, HEIGHT, "png")
    assert header["triangles"] == 256
    np.testing.assert_array_equal(pixels, raster.render(expected_scene(), WIDTH, HEIGHT).color)


SPHERE1 = raster.primitives.tetra_sphere(1, normals="true")
FACETED = raster.primitives.tetra_sphere(3, normals="face")
CONTROLS = {
    "gouraud": (dict(type="material", object=0, shading="gouraud"), dict(shading="gouraud")),
    "flat": (dict(type="material", object=0, shading="flat"), dict(shading="flat")),
    "phong model": (dict(type="material", object=0, model="phong"), dict(model="phong")),
    "shininess": (dict(type="material", object=0, shininess=4.5), dict(shininess=4.5)),
    "colours": (dict(type="material", object=0, ambient=[0.1, 0.2, 0.3], diffuse=[0.2, 0.6, 1.0],
                     specular=[0.5, 0.5, 0.0]),
                dict(ambient=(0.1, 0.2, 0.3), diffuse=(0.2, 0.6, 1.0), specular=(0.5, 0.5, 0.0))),
    "subdivisions": (dict(type="mesh", object=0, subdivisions=1), dict(mesh=SPHERE1)),
    "face normals": (dict(type="mesh", object=0, normals="face"), dict(mesh=FACETED)),
    "light direction": (dict(type="light", light=0, position=[-1.0, 0.5, 1.0, 0.0]),
                        dict(light=raster.Light(position=(-1, 0.5, 1, 0), ambient=(0.2, 0.2, 0.2), space="camera"))),
    "point light": (dict(type="light", light=0, position=[0.0, 2.0, 2.0, 1.0], attenuation=[1.0, 0.2, 0.05]),
                    dict(light=raster.Light(position=(0, 2, 2, 1), ambient=(0.2, 0.2, 0.2), space="camera",
                                            attenuation=(1.0, 0.2, 0.05)))),
    "light colour": (dict(type="light", light=0, diffuse=[1.0, 0.0, 0.0]),
                     dict(light=raster.Light(position=(1, 1, 1, 0), ambient=(0.2, 0.2, 0.2), space="camera",
                                             diffuse=(1, 0, 0)))),
    "light off": (dict(type="light", light=0, enabled=False), dict(light=False)),
    "orbit": (dict(type="orbit", yaw=30.0), dict(eye=tuple(raster.Camera.perspective(
        eye=(0, 0, 1.5), target=(0, 0, 0), up=(0, 1, 0)).orbited(30.0).eye))),
}


@pytest.mark.parametrize("control", CONTROLS)
def test_each_control_draws_what_raster_render_draws_for_it(server, control):
    message, expected = CONTROLS[control]

    async def scenario():
        async with Tab(server.url) as tab:
            await tab.change(type="resize", width=WIDTH, height=HEIGHT)
            _, before = await tab.still()
            _, after = await tab.still(await tab.change(**message))
            return before, after

    before, after = run(scenario())
    reference = raster.render(expected_scene(**expected), WIDTH, HEIGHT).color
    np.testing.assert_array_equal(after, reference)
    assert not np.array_equal(before, after), "the control changed nothing"


def test_a_light_switched_to_world_space_stays_put_then_stays_behind_as_the_camera_turns(server):
    async def scenario():
        async with Tab(server.url) as tab:
            await tab.change(type="resize", width=WIDTH, height=HEIGHT)
            _, camera_space = await tab.still()
            _, world_space = await tab.still(await tab.change(type="light", light=0, space="world"))
            light = tab.state["lights"][0]
            _, turned = await tab.still(await tab.change(type="orbit", yaw=90.0))
            return camera_space, world_space, light, turned

    camera_space, world_space, light, turned = run(scenario())
    np.testing.assert_array_equal(world_space, camera_space)
    # the eye at (0, 0, 1.5) looking down -z: view space is world space shifted, directions are the same
    assert light["space"] == "world" and np.allclose(light["position"], [1, 1, 1, 0])
    eye = raster.Camera.perspective(eye=(0, 0, 1.5), target=(0, 0, 0), up=(0, 1, 0)).orbited(90.0).eye
    world_light = raster.Light(position=light["position"], ambient=(0.2, 0.2, 0.2), space="world")
    np.testing.assert_array_equal(turned, raster.render(expected_scene(eye=eye, light=world_light), WIDTH,
                                                        HEIGHT).color)


def test_the_aovs_show_depth_normals_and_ids_of_the_frame(server):
    async def scenario():
        async with Tab(server.url) as tab:
            await tab.change(type="resize", width=WIDTH, height=HEIGHT)
            shown = {}
            for aov in ("depth", "normals", "ids"):
                _, shown[aov] = await tab.still(await tab.change(type="display", aov=aov))
            return shown

    shown = run(scenario())
    frame = raster.render(expected_scene(), WIDTH, HEIGHT, normals=True)
    drawn = frame.object_id >= 0
    for aov, image in shown.items():
        assert not image[~drawn].any(), f"{aov}: the background is black"
    # depth: nearest white, farther darker (the sphere's centre is nearest)
    depth = shown["depth"][..., 0]
    nearest = np.unravel_index(np.argmin(np.where(drawn, frame.depth, np.inf)), depth.shape)
    assert depth[nearest] == 255 and depth[drawn].min() == 51
    assert np.all(np.diff(depth[HEIGHT // 2, WIDTH // 2:WIDTH // 2 + 20].astype(int)) <= 0)
    expected_normals = np.round(255 * (0.5 * frame.normals + 0.5))
    np.testing.assert_allclose(shown["normals"][drawn], expected_normals[drawn], atol=1)
    assert len(np.unique(shown["ids"][drawn], axis=0)) == 1 and shown["ids"][drawn].max() > 0


# ---------------------------------------------------------------- camera moves

def test_zoom_pan_pitch_and_reset_move_the_camera_as_their_names_say():
    with ServerThread(open_input("sphere"), refine_delay=0.03) as sphere:
        async def scenario():
            async with Tab(sphere.url) as tab:
                home = tab.state["camera"]
                seen = {}
                for name, message in (("zoom", dict(type="zoom", factor=0.5)), ("pan", dict(type="pan", x=0.25)),
                                      ("pitch", dict(type="orbit", pitch=30.0)), ("pole", dict(type="orbit", pitch=170.0))):
                    await tab.change(**message)
                    await tab.change(type="display", aov="color")  # answered with the state, camera included
                    seen[name] = tab.state["camera"]
                await tab.change(type="reset")
                return home, seen, tab.state["camera"]

        home, seen, reset = run(scenario())
    eye, target = np.array(home["eye"]), np.array(home["target"])
    distance = np.linalg.norm(eye - target)
    zoomed = seen["zoom"]
    assert np.isclose(np.linalg.norm(np.subtract(zoomed["eye"], zoomed["target"])), distance / 2)
    assert np.isclose(zoomed["near"], home["near"] / 2) and np.isclose(zoomed["far"], home["far"] / 2)
    # pan by a quarter of the view's height: eye and target move together, to the left (the scene follows right)
    panned = seen["pan"]
    view_height = 2 * (distance / 2) * math.tan(math.radians(home["fovy"]) / 2)
    shift = np.subtract(panned["target"], zoomed["target"])
    assert np.allclose(shift, [-0.25 * view_height, 0, 0])
    assert np.allclose(np.subtract(panned["eye"], panned["target"]), np.subtract(zoomed["eye"], zoomed["target"]))
    # pitch: the eye rises 30 degrees above the target, at the same distance
    offset = np.subtract(seen["pitch"]["eye"], seen["pitch"]["target"])
    assert np.isclose(math.degrees(math.asin(offset[1] / np.linalg.norm(offset))), 30.0)
    assert np.isclose(np.linalg.norm(offset), distance / 2)
    # past the pole it stops 1 degree short of straight above
    offset = np.subtract(seen["pole"]["eye"], seen["pole"]["target"])
    assert np.isclose(math.degrees(math.asin(offset[1] / np.linalg.norm(offset))), 89.0)
    assert reset == home


# ---------------------------------------------------------------- bad input, several tabs, motion

BAD_MESSAGES = {
    "not JSON": "{type: zoom",
    "not an object": "[1, 2]",
    "no type": '{"factor": 2}',
    "unknown type": '{"type": "explode"}',
    "missing field": '{"type": "zoom"}',
    "unknown field": '{"type": "zoom", "factor": 2, "speed": 3}',
    "a string for a number": '{"type": "zoom", "factor": "2"}',
    "a boolean for a number": '{"type": "zoom", "factor": true}',
    "NaN": '{"type": "zoom", "factor": NaN}',
    "infinity": '{"type": "orbit", "yaw": 1e999}',
    "zoom out of range": '{"type": "zoom", "factor": 0}',
    "size out of range": '{"type": "resize", "width": 100000, "height": 100}',
    "a float size": '{"type": "resize", "width": 100.5, "height": 100}',
    "no such object": '{"type": "material", "object": 3, "shading": "flat"}',
    "negative object": '{"type": "material", "object": -1, "shading": "flat"}',
    "unknown shading": '{"type": "material", "object": 0, "shading": "toon"}',
    "negative shininess": '{"type": "material", "object": 0, "shininess": -1}',
    "a colour of two": '{"type": "material", "object": 0, "diffuse": [1, 0]}',
    "a negative colour": '{"type": "material", "object": 0, "diffuse": [1, -0.5, 0]}',
    "nothing to change": '{"type": "material", "object": 0}',
    "too many subdivisions": '{"type": "mesh", "object": 0, "subdivisions": 12}',
    "vertex normals on a sphere": '{"type": "mesh", "object": 0, "normals": "vertex"}',
    "no such light": '{"type": "light", "light": 1, "enabled": false}',
    "w of 0.5": '{"type": "light", "light": 0, "position": [1, 1, 1, 0.5]}',
    "zero attenuation": '{"type": "light", "light": 0, "attenuation": [0, 0, 0]}',
    "unknown space": '{"type": "light", "light": 0, "space": "tangent"}',
    "unknown aov": '{"type": "display", "aov": "albedo"}',
    "samples not offered": '{"type": "display", "samples": 3}',
    "too long": '{"type": "reset", "t": 1' + " " * MAX_MESSAGE + "}",
    "too deep": "[" * 30000 + "]" * 30000,
}


def test_bad_messages_get_an_error_and_change_nothing(server):
    async def scenario():
        async with Tab(server.url) as tab:
            await tab.change(type="resize", width=WIDTH, height=HEIGHT)
            _, before = await tab.still()
            state = tab.state
            replies = {}
            for name, text in BAD_MESSAGES.items():
                await tab.send_text(text)
                replies[name] = (await tab.next("error", timeout=10))["message"]
            await tab.ws.send_bytes(b"\x00\x01")
            replies["binary"] = (await tab.next("error", timeout=10))["message"]
            await tab.send(type="display", aov="color")  # the tab still works, with its state as it was
            after_state = await tab.next("state")
            _, after = await tab.still()
            return replies, before, after, state, after_state

    replies, before, after, state, after_state = run(scenario())
    for name, reply in replies.items():
        assert reply and "internal error" not in reply, (name, reply)
    assert "unknown field 'speed'" in replies["unknown field"] or "speed" in replies["unknown field"]
    assert "(0 to 0)" in replies["no such object"]
    assert "shininess" in replies["negative shininess"]
    assert "attenuation" in replies["zero attenuation"]
    assert "not valid JSON" in replies["not JSON"]
    np.testing.assert_array_equal(after, before)
    for key in ("objects", "lights", "camera", "width", "height"):
        assert after_state[key] == state[key], key


def test_two_tabs_have_their_own_views(server):
    async def scenario():
        first, second = await opened(server.url), await opened(server.url, width=96, height=72)
        try:
            _, flat = await first.still(await first.change(type="material", object=0, shading="flat"))
            _, untouched = await second.still()
            # the first tab's change did not reach the second, which still draws
            _, turned = await second.still(await second.change(type="orbit", yaw=45.0))
            return flat, untouched, turned, second.state["objects"][0]["material"]["shading"]
        finally:
            await first.__aexit__()
            await second.__aexit__()

    flat, untouched, turned, second_shading = run(scenario())
    np.testing.assert_array_equal(flat, raster.render(expected_scene(shading="flat"), WIDTH, HEIGHT).color)
    np.testing.assert_array_equal(untouched, raster.render(expected_scene(96, 72), 96, 72).color)
    assert second_shading == "phong" and not np.array_equal(turned, untouched)


def test_dragging_gives_coarse_jpeg_frames_then_a_full_size_png_without_asking():
    # A budget of 0 s cannot be met at any size: while moving, frames come at the smallest scale.
    with ServerThread(open_input(str(SPHERE2)), preview_budget=0.0, refine_delay=0.05) as slow:
        async def scenario():
            async with Tab(slow.url) as tab:
                await tab.change(type="resize", width=WIDTH, height=HEIGHT)
                await tab.still()
                version = await tab.change(type="orbit", yaw=10.0, preview=True, t=1234.5)
                moving, _ = await tab.next("frame")
                still, _ = await tab.still(version)
                return moving, still

        moving, still = run(scenario())
    assert moving["preview"] and moving["format"] == "jpeg" and moving["input_t"] == 1234.5
    assert (moving["width"], moving["height"]) == (WIDTH // 4, HEIGHT // 4)
    assert (moving["full_width"], moving["full_height"]) == (WIDTH, HEIGHT)
    assert not still["preview"] and (still["width"], still["height"]) == (WIDTH, HEIGHT)


def test_a_page_that_falls_behind_gets_only_the_newest_frame(server):
    async def scenario():
        async with Tab(server.url, ack=False) as tab:
            await tab.change(type="resize", width=WIDTH, height=HEIGHT)
            first, _ = await tab.next("frame")
            for _ in range(30):  # the page is busy: none of these frames is acknowledged yet
                version = await tab.change(type="orbit", yaw=1.0)
            await asyncio.sleep(0.5)
            await tab.send(type="ack", seq=first["seq"])
            newest, _ = await tab.next("frame")
            return first, newest, version, len(tab.frames)

    first, newest, version, received = run(scenario())
    assert newest["seq"] == first["seq"] + 1 and newest["version"] == version
    assert received == 2


# ---------------------------------------------------------------- saving

@pytest.mark.slow  # raster render in a process of its own
def test_save_scene_is_a_scene_file_raster_render_draws_to_the_same_pixels(server, tmp_path):
    async def scenario():
        async with Tab(server.url) as tab:
            for message in (dict(type="resize", width=WIDTH + 3, height=HEIGHT - 1), dict(type="orbit", yaw=21.0),
                            dict(type="orbit", pitch=-17.0), dict(type="zoom", factor=0.8), dict(type="pan", x=0.05),
                            dict(type="material", object=0, shading="gouraud", shininess=7.25),
                            dict(type="mesh", object=0, subdivisions=2, normals="face"),
                            dict(type="light", light=0, position=[0.3, 1.7, 2.0, 1.0], attenuation=[1.0, 0.1, 0.02]),
                            dict(type="light", light=0, space="world")):
                await tab.change(**message)
            _, shown = await tab.still()
            await tab.send(type="save_scene")
            saved = await tab.next("file")
            await tab.send(type="save_image")
            header, image = await tab.next("image")
            return shown, saved, header, image

    shown, saved, header, image = run(scenario())
    assert saved["filename"] == "shaded_sphere2-view.toml"
    path = tmp_path / saved["filename"]
    path.write_text(saved["text"])
    assert tomllib.loads(saved["text"])["render"] == dict(width=WIDTH + 3, height=HEIGHT - 1, background=[1.0] * 3)
    out = tmp_path / "rendered.png"
    result = subprocess.run([sys.executable, "-m", "raster", "render", str(path), "-o", str(out), "--quiet"],
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    np.testing.assert_array_equal(iio.imread(out)[..., :3], shown)
    assert header["filename"] == "shaded_sphere2.png"
    np.testing.assert_array_equal(iio.imread(image, extension=".png")[..., :3], shown)


def test_a_mesh_file_opens_framed_and_can_switch_to_face_normals(tmp_path):
    with ServerThread(open_input(str(KNOT)), refine_delay=0.03) as knot:
        async def scenario():
            async with Tab(knot.url) as tab:
                await tab.change(type="resize", width=WIDTH, height=HEIGHT)
                _, smooth = await tab.still()
                _, faceted = await tab.still(await tab.change(type="mesh", object=0, normals="face"))
                await tab.send(type="save_scene")
                return smooth, faceted, (await tab.next("file"))["text"], tab.state

        smooth, faceted, text, state = run(scenario())
    assert state["objects"][0]["normal_modes"] == ["vertex", "face"]
    mesh = tomllib.loads(text)["objects"][0]["mesh"]
    assert mesh == {"path": str(KNOT), "normals": "face"}
    path = tmp_path / "knot.toml"
    path.write_text(text)
    scene, width, height = raster.load_scene(path)
    np.testing.assert_array_equal(raster.render(scene, width, height).color, faceted)
    assert not np.array_equal(smooth, faceted)
    drawn = (faceted != 255).any(axis=2)
    rows, columns = np.flatnonzero(drawn.any(axis=1)), np.flatnonzero(drawn.any(axis=0))
    # framed: the whole knot in view, well away from the edges, filling much of the height
    assert rows[0] > 0 and rows[-1] < HEIGHT - 1 and columns[0] > 0 and columns[-1] < WIDTH - 1
    assert rows[-1] - rows[0] > HEIGHT / 3


@pytest.mark.slow  # a server drawing shadow maps frame after frame: 2-3 s
def test_a_lights_shadows_switch_off_and_on_and_are_saved(tmp_path):
    shadows_scene = ROOT / "scenes" / "shadows.toml"
    with ServerThread(open_input(str(shadows_scene)), refine_delay=0.03) as running:
        async def scenario():
            async with Tab(running.url) as tab:
                await tab.change(type="resize", width=WIDTH, height=HEIGHT)
                _, with_shadows = await tab.still()
                _, without = await tab.still(await tab.change(type="light", light=0, shadows=False))
                # another change to the light keeps its shadow settings (the lamp's softness 2)
                await tab.change(type="light", light=1, diffuse=[0.6, 0.5, 0.3])
                await tab.send(type="save_scene")
                return with_shadows, without, (await tab.next("file"))["text"], tab.state

        with_shadows, without, text, state = run(scenario())
    assert [light["shadows"] for light in state["lights"]] == [False, True]
    scene, _, _ = raster.load_scene(shadows_scene)
    np.testing.assert_array_equal(raster.render(scene, WIDTH, HEIGHT).color, with_shadows)
    scene.lights[0].shadows = False
    np.testing.assert_array_equal(raster.render(scene, WIDTH, HEIGHT).color, without)
    assert not np.array_equal(with_shadows, without)
    saved = tomllib.loads(text)["lights"]
    assert [(light["shadows"], light["shadow_softness"]) for light in saved] == [(False, 1.0), (True, 2.0)]


# ---------------------------------------------------------------- the command

def _start(*arguments):
    process = subprocess.Popen([sys.executable, "-m", "raster", "view", *arguments], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
    return process


@pytest.mark.slow  # raster view in a process of its own
def test_raster_view_prints_a_loopback_url_with_a_token_and_stops_on_ctrl_c():
    process = _start("sphere", "--no-browser", "--port", "0")
    try:
        line = process.stdout.readline()
        match = re.search(r"(http://127\.0\.0\.1:(\d+)/\?token=([\w-]{20,}))", line)
        assert match, line
        url = match[1]

        async def scenario():
            async with aiohttp.ClientSession() as http:
                assert (await http.get(url)).status == 200
                assert (await http.get(url.split("?")[0])).status == 403
            async with Tab(url) as tab:
                return tab.state["name"], tab.state["objects"][0]["subdivisions"]

        assert run(scenario()) == ("sphere", 3)
        process.send_signal(signal.SIGINT)
        out, err = process.communicate(timeout=60)
    finally:
        process.kill() if process.poll() is None else None
    assert process.returncode == 0, err
    assert "stopping" in out and "Traceback" not in err


@pytest.mark.slow  # raster view in processes of their own
def test_raster_view_warns_before_listening_beyond_loopback_and_reports_bad_input():
    # 192.0.2.1 (TEST-NET-1) is no address of this machine: the warning comes, then binding fails, no traffic.
    result = subprocess.run([sys.executable, "-m", "raster", "view", "sphere", "--no-browser", "--host", "192.0.2.1"],
                            capture_output=True, text=True, timeout=120)
    assert "warning: listening on 192.0.2.1" in result.stderr
    assert result.returncode == 1 and "cannot listen on 192.0.2.1:0" in result.stderr
    for arguments, status, message in ((["no_such_thing"], 1, "not a primitive"),
                                       (["sphere", "--width", "100"], 2, "--width and --height together"),
                                       (["sphere", "--port", "70000"], 2, "port number"),
                                       ([str(ROOT / "scenes")], 1, "is a folder")):
        result = subprocess.run([sys.executable, "-m", "raster", "view", *arguments, "--no-browser"],
                                capture_output=True, text=True, timeout=120)
        assert result.returncode == status and message in result.stderr, (arguments, result.stderr)


def test_the_static_files_are_package_data():
    # A non-editable install ships what pyproject's package-data names: every file the server reads.
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    patterns = config["package-data"]["raster.viewer"]
    static = ROOT / "raster" / "viewer" / "static"
    files = sorted(p.name for p in static.iterdir())
    assert files == ["index.html", "viewer.css", "viewer.js"]
    assert all(any(pathlib.PurePath("static", name).match(pattern) for pattern in patterns) for name in files)
    assert "raster.viewer" in config["packages"]


def test_a_scene_built_in_python_can_be_viewed_but_not_saved_as_a_scene_file():
    from raster.viewer.inputs import template_from_scene

    scene = expected_scene(WIDTH, HEIGHT)
    with ServerThread(template_from_scene(scene, WIDTH, HEIGHT), refine_delay=0.03) as python_scene:
        async def scenario():
            async with Tab(python_scene.url) as tab:
                _, pixels = await tab.still(await tab.change(type="display", aov="color"))
                await tab.send(type="save_scene")
                error = await tab.next("error")
                refused = await tab.next("state")
                await tab.send(type="mesh", object=0, subdivisions=1)
                return pixels, error["message"], (await tab.next("error"))["message"], refused

        pixels, save_error, mesh_error, state = run(scenario())
    np.testing.assert_array_equal(pixels, raster.render(scene, WIDTH, HEIGHT).color)
    assert not state["savable"] and "built in Python" in save_error
    assert "no subdivision level" in mesh_error
