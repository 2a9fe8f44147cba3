"""Debian's headless Chromium (/usr/bin/chromium) driven by Selenium through Debian's chromedriver.

Never a browser or driver that a tool downloads: both paths are given, so Selenium Manager has nothing to
find, and SE_OFFLINE keeps it from trying. The flags are those this machine needs as root with no network
beyond the loopback. `available()` tells whether both programs are installed (CI installs them: .ci/run).
"""

import base64
import contextlib
import io
import os
import shutil
import tempfile
import time

import imageio.v3 as iio

FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--disable-dev-shm-usage", "--force-device-scale-factor=1")


def programs():
    return shutil.which("chromium"), shutil.which("chromedriver")


def available():
    return all(programs())


@contextlib.contextmanager
def chromium(width=900, height=640, downloads=None):
    """A Selenium WebDriver of a fresh headless Chromium; files the page downloads go to `downloads`."""
    os.environ.setdefault("SE_OFFLINE", "true")
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    browser, driver_path = programs()
    profile = tempfile.mkdtemp(prefix="raster-chromium-")
    options = webdriver.ChromeOptions()
    options.binary_location = browser
    for flag in FLAGS + (f"--user-data-dir={profile}", f"--window-size={width},{height}"):
        options.add_argument(flag)
    driver = webdriver.Chrome(options=options, service=Service(driver_path))
    try:
        if downloads is not None:
            driver.execute_cdp_cmd("Browser.setDownloadBehavior", {"behavior": "allow",
                                                                  "downloadPath": str(downloads)})
        yield driver
    finally:
        driver.quit()
        shutil.rmtree(profile, ignore_errors=True)


def wait_for(driver, script, timeout=60.0, what=None):
    """Poll the JavaScript expression `script` until it is truthy; returns its value."""
    deadline = time.monotonic() + timeout
    while True:
        value = driver.execute_script(f"return ({script});")
        if value:
            return value
        if time.monotonic() > deadline:
            errors = driver.execute_script("return window.rasterView && window.rasterView.errors")
            raise TimeoutError(f"{what or script} not true after {timeout} s (page errors: {errors})")
        time.sleep(0.05)


def canvas_pixels(driver, selector="#view", alpha=False):
    """The canvas's pixels as an (H, W, 3) uint8 array, (H, W, 4) with `alpha`, read back as a PNG."""
    url = driver.execute_script(f"return document.querySelector({selector!r}).toDataURL('image/png');")
    pixels = iio.imread(io.BytesIO(base64.b64decode(url.split(",", 1)[1])), extension=".png")
    return pixels if alpha else pixels[..., :3]
