"""raster view in a real browser: Debian's headless Chromium driven by Selenium (tests/chromium.py) against the
viewer's server started here on 127.0.0.1. What the canvas shows is read back and compared with raster.render
of the same state, built by the test with the public API. Skipped only where Chromium is not installed."""

import math
import os
import pathlib
import re
import signal
import subprocess
import sys
import time

import imageio.v3 as iio
import numpy as np
import pytest

import raster
from chromium import available, canvas_pixels, chromium, wait_for
from raster.viewer.inputs import open_input
from raster.viewer.server import ServerThread
from viewer_client import TIMEOUT

pytestmark = [pytest.mark.skipif(not available(), reason="Debian's chromium and chromium-driver are not installed "
                                                         "(apt-get install -y chromium chromium-driver)"),
              pytest.mark.slow]  # a Chromium process, driven by chromedriver (another)

ROOT = pathlib.Path(__file__).resolve().parent.parent
SPHERE1 = ROOT / "scenes" / "shaded_sphere1.toml"  # true normals, Gouraud


@pytest.fixture(scope="module")
def downloads(tmp_path_factory):
    return tmp_path_factory.mktemp("downloads")


@pytest.fixture(scope="module")
def browser(downloads):
    with chromium(downloads=downloads) as driver:
        yield driver


@pytest.fixture
def page(browser):
    """The viewer of shaded_sphere1.toml open in the browser, its first full-size frame on the canvas."""
    with ServerThread(open_input(str(SPHERE1)), refine_delay=0.05) as server:
        browser.get(server.url)
        wait_for(browser, "window.rasterView && window.rasterView.state", what="the state")
        still(browser)
        yield browser
        browser.get("about:blank")


def still(driver):
    """Wait until the view is settled: every input the page sent is handled by the server (the newest "state"
    echoes the page's last input number), and the canvas shows the full-size frame of that state's version
    (rasterView.settled()); returns that frame's header. A wait for the state checked, never for a time: a
    frame of an older view, however late the newer one comes on a busy machine, does not end it."""
    wait_for(driver, "window.rasterView.settled()", timeout=TIMEOUT,
             what="the full-size frame of the view after every input")
    header = driver.execute_script("return window.rasterView.lastHeader")
    assert header["input"] == driver.execute_script("return window.rasterView.inputs"), header
    return header


def state(driver):
    return driver.execute_script("return window.rasterView.state")


def expected(driver, shading="gouraud", eye=None, alpha=False):
    """raster.render of shaded_sphere1.toml as the page shows it: its size, its camera (RGBA with `alpha`)."""
    s = state(driver)
    width, height, camera = s["width"], s["height"], s["camera"]
    half = 3.0 * width / height
    scene = raster.Scene(camera=raster.Camera.orthographic(-half, half, -3, 3, -10, 10, eye=eye or camera["eye"],
                                                           target=(0, 0, 0), up=(0, 1, 0)),
                         lights=[raster.Light(position=(1, 1, 1, 0), ambient=(0.2, 0.2, 0.2), space="camera")],
                         background=(1, 1, 1))
    scene.add(raster.primitives.tetra_sphere(3, normals="true"),
              raster.Material(ambient=(1, 0, 1), diffuse=(1, 0.8, 0), specular=(1, 1, 1), shininess=20.0,
                              shading=shading))
    frame = raster.Renderer(width, height, alpha=alpha).render(scene)
    return frame.rgba if alpha else frame.color


def drag(driver, element, dx, dy, steps=6):
    from selenium.webdriver.common.action_chains import ActionChains

    chain = ActionChains(driver).move_to_element(element).click_and_hold()
    for _ in range(steps):
        chain.move_by_offset(dx // steps, dy // steps)
    chain.release().perform()


def test_the_page_loads_and_its_canvas_shows_raster_render_of_the_scene(page):
    header = still(page)
    pixels = canvas_pixels(page)
    s = state(page)
    assert pixels.shape == (s["height"], s["width"], 3) and s["width"] >= 400 and s["height"] >= 400
    np.testing.assert_array_equal(pixels, expected(page))
    overlay = page.find_element("id", "overlay").text
    assert "256 triangles" in overlay and "fps" in overlay and f"{header['width']}×{header['height']}" in overlay


def test_a_scene_rendered_with_alpha_shows_its_alpha_on_the_canvas(browser, tmp_path):
    # Still frames are the pixels themselves (RGBA8, drawn with putImageData): the canvas holds raster's
    # alpha, not the page's background. Where alpha is 0 a canvas keeps no colour (it stores
    # premultiplied), so colour is compared where the sphere covers the pixel.
    text = SPHERE1.read_text()
    assert "\n[render]\n" in text
    scene = tmp_path / "alpha.toml"
    scene.write_text(text.replace("\n[render]\n", "\n[render]\nalpha = true\n", 1))
    with ServerThread(open_input(str(scene)), refine_delay=0.05) as server:
        browser.get(server.url)
        wait_for(browser, "window.rasterView && window.rasterView.state", what="the state")
        header = still(browser)
        pixels = canvas_pixels(browser, alpha=True)
        want = expected(browser, alpha=True)
        browser.get("about:blank")
    assert header["format"] == "raw" and header["alpha"]
    assert pixels.shape == want.shape and 0 < (want[..., 3] == 255).mean() < 1
    np.testing.assert_array_equal(pixels[..., 3], want[..., 3])
    covered = want[..., 3] == 255
    np.testing.assert_array_equal(pixels[covered], want[covered])


def test_a_drag_turns_the_view(page):
    from selenium.webdriver.common.by import By

    before = canvas_pixels(page)
    drag(page, page.find_element(By.ID, "view"), 60, 0)
    still(page)
    eye = np.array(state(page)["camera"]["eye"])
    after = canvas_pixels(page)
    assert not np.array_equal(before, after)
    # 60 px to the right at 0.4 degrees a pixel: the eye turns 24 degrees to the left about the up axis
    assert math.degrees(math.atan2(-eye[0], eye[2])) == pytest.approx(24.0, abs=1e-6)
    assert np.linalg.norm(eye) == pytest.approx(1.5)
    np.testing.assert_array_equal(after, expected(page, eye=eye.tolist()))
    assert page.execute_script("return window.rasterView.latencies.length") > 0


def test_switching_gouraud_to_phong_changes_the_highlight(page):
    from selenium.webdriver.common.by import By

    gouraud = canvas_pixels(page)
    page.find_element(By.CSS_SELECTOR, "[data-object='0'] [data-control=shading] [data-value=phong]").click()
    still(page)
    phong = canvas_pixels(page)
    assert state(page)["objects"][0]["material"]["shading"] == "phong"
    np.testing.assert_array_equal(gouraud, expected(page, "gouraud"))
    np.testing.assert_array_equal(phong, expected(page, "phong"))
    # The highlight: per-pixel lighting gives a round, sharper peak than colours interpolated across 256 faces.
    background = (gouraud == 255).all(axis=2) & (phong == 255).all(axis=2)
    highlight = ((gouraud.min(axis=2) > 200) | (phong.min(axis=2) > 200)) & ~background
    assert highlight.sum() > 50
    changed = np.abs(gouraud.astype(int) - phong.astype(int)).max(axis=2)[highlight]
    assert np.mean(changed > 2) > 0.5


def test_a_gltf_part_s_card_edits_its_pbr_material_and_its_shading_swaps_the_controls(browser, tmp_path):
    from selenium.webdriver.common.by import By

    from assets import write_three_meshes_glb

    write_three_meshes_glb(tmp_path / "three.glb")
    with ServerThread(open_input(str(tmp_path / "three.glb")), refine_delay=0.05) as server:
        browser.get(server.url)
        wait_for(browser, "window.rasterView && window.rasterView.state", what="the state")
        still(browser)
        k = [o["name"] for o in state(browser)["objects"]].index("tile")  # metallic 0, roughness 0.5
        card = browser.find_element(By.CSS_SELECTOR, f"[data-object='{k}']")
        pbr, lecture = (card.find_element(By.CSS_SELECTOR, f"[data-group={g}]") for g in ("pbr", "lecture"))
        assert pbr.is_displayed() and not lecture.is_displayed()
        metallic = card.find_element(By.CSS_SELECTOR, "[data-control=metallic]")
        assert metallic.get_attribute("value") == "0"
        before = canvas_pixels(browser)
        browser.execute_script("arguments[0].value = '600'; arguments[0].dispatchEvent(new Event('change'))",
                               metallic)
        still(browser)
        edited = state(browser)["objects"][k]["material"]
        assert edited["shading"] == "pbr" and edited["metallic"] == 0.6 and edited["roughness"] == 0.5
        assert not np.array_equal(canvas_pixels(browser), before)
        card.find_element(By.CSS_SELECTOR, "[data-control=shading] [data-value=phong]").click()
        still(browser)
        assert state(browser)["objects"][k]["material"]["shading"] == "phong"
        assert lecture.is_displayed() and not pbr.is_displayed()
        card.find_element(By.CSS_SELECTOR, "[data-control=shading] [data-value=pbr]").click()
        still(browser)
        assert state(browser)["objects"][k]["material"]["metallic"] == 0.6  # as it was last edited
        browser.get("about:blank")


def test_the_panel_changes_subdivisions_light_and_what_is_shown(page):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import Select

    page.find_element(By.CSS_SELECTOR, "[data-control=increase-subdivisions]").click()
    still(page)
    assert state(page)["objects"][0]["subdivisions"] == 4 and state(page)["triangles"] == 1024
    before = canvas_pixels(page)
    drag(page, page.find_element(By.CSS_SELECTOR, "[data-light='0'] [data-control=pad]"), -30, 20)
    still(page)
    x, y, z, w = state(page)["lights"][0]["position"]
    assert w == 0 and x < 0 and math.isclose(x * x + y * y + z * z, 1.0, rel_tol=1e-4)
    assert not np.array_equal(before, canvas_pixels(page))
    # the light's shadows checkbox (a lone sphere casts on nothing: only the state shows it)
    checkbox = page.find_element(By.CSS_SELECTOR, "[data-light='0'] [data-control=shadows]")
    assert not checkbox.is_selected()
    checkbox.click()
    still(page)
    assert state(page)["lights"][0]["shadows"] is True and checkbox.is_selected()
    Select(page.find_element(By.ID, "aov")).select_by_value("depth")
    header = still(page)
    depth = canvas_pixels(page)
    assert header["aov"] == "depth" and depth.max() == 255 and (depth[..., 0] == depth[..., 2]).all()


def test_save_scene_round_trips_through_raster_render_and_save_image_matches(page, downloads, tmp_path):
    from selenium.webdriver.common.by import By

    drag(page, page.find_element(By.ID, "view"), -40, 30)
    page.find_element(By.CSS_SELECTOR, "[data-object='0'] [data-control=shading] [data-value=flat]").click()
    still(page)
    shown = canvas_pixels(page)
    for button, name in (("save-scene", "shaded_sphere1-view.toml"), ("save-image", "shaded_sphere1.png")):
        (downloads / name).unlink(missing_ok=True)
        page.find_element(By.ID, button).click()
        deadline = time.monotonic() + 30
        while not (downloads / name).exists() and time.monotonic() < deadline:
            time.sleep(0.05)
        assert (downloads / name).exists(), f"{button} downloaded nothing: {list(downloads.iterdir())}"
    out = tmp_path / "rendered.png"
    result = subprocess.run([sys.executable, "-m", "raster", "render", str(downloads / "shaded_sphere1-view.toml"),
                             "-o", str(out), "--quiet"], capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    np.testing.assert_array_equal(iio.imread(out)[..., :3], shown)
    np.testing.assert_array_equal(iio.imread(downloads / "shaded_sphere1.png")[..., :3], shown)


def test_a_stalled_server_does_not_end_the_wait_on_an_older_view(browser):
    # A busy machine, made certain: the server stopped (SIGSTOP) between a drag and a click. The canvas then
    # holds the drag's full-size frame, of the newest state the page has heard of: a wait for "a full-size
    # frame newer than before" (as this file once had) ends there, on a view without the click (the 4.48%
    # of pixels of issue 22). The page knows its input is not handled yet; still() waits until it is.
    from selenium.webdriver.common.by import By

    process = subprocess.Popen([sys.executable, "-m", "raster", "view", str(SPHERE1), "--no-browser", "--port", "0"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        url = re.search(r"http://127\.0\.0\.1:\d+/\?token=[\w-]+", process.stdout.readline())
        assert url, "raster view printed no URL"
        browser.get(url[0])
        wait_for(browser, "window.rasterView && window.rasterView.state", what="the state")
        before = still(browser)["version"]
        drag(browser, browser.find_element(By.ID, "view"), -40, 30)
        still(browser)
        dragged = canvas_pixels(browser)
        os.kill(process.pid, signal.SIGSTOP)
        try:
            browser.find_element(By.CSS_SELECTOR, "[data-object='0'] [data-control=shading] [data-value=flat]").click()
            older_view_ends_a_time_based_wait = browser.execute_script(
                "const h = rasterView.lastHeader; return h.format === 'raw' && h.version > arguments[0] && "
                "h.version >= rasterView.state.version", before)
            settled_while_stopped = browser.execute_script("return rasterView.settled()")
        finally:
            os.kill(process.pid, signal.SIGCONT)
        assert older_view_ends_a_time_based_wait and not settled_while_stopped
        still(browser)
        shown = canvas_pixels(browser)
        assert state(browser)["objects"][0]["material"]["shading"] == "flat"
        np.testing.assert_array_equal(shown, expected(browser, "flat"))
        assert not np.array_equal(shown, dragged)
        browser.get("about:blank")
        process.send_signal(signal.SIGINT)
        _, err = process.communicate(timeout=60)
    finally:
        process.kill() if process.poll() is None else None
    assert process.returncode == 0 and "Traceback" not in err, err
