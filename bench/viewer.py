"""`python -m bench.viewer`: what raster view costs at 800x600 on this machine, and the docs' screenshots.

  encode   the viewer's encodings of each scene's frame (raster.viewer.frames.encoded): raw RGBA8 (still
           frames), JPEG quality 90 (frames while the view moves), PNG zlib level 1 (saved images), and
           PNG level 6 (zlib's default) for comparison: median ms over --rounds and KiB.
  latency  a real headless Chromium (tests/chromium.py) drags the view of each scene for --seconds, with
           mouse events 60 times a second through the browser's own input path (CDP
           Input.dispatchMouseEvent, as a real mouse's arrive); each frame the page
           shows reports the time from the newest input it includes (the event's timeStamp) to the
           animation frame after it is drawn. Prints the median and 90th percentile of that latency, the
           frames shown per second while dragging, the pointer events the page saw per second, the size
           frames had while moving, and the full-size
           frame's render and encode time as the server measured them. The server renders at --width x
           --height (800x600), as `raster view --width 800 --height 600` does.
  --screenshots DIR  also writes DIR/viewer.png and DIR/viewer_knot.png (the page, as a user sees it).

  python -m bench.viewer                         both, for the lecture's sphere, shaded_sphere2 and the knot
  python -m bench.viewer --screenshots docs      and the screenshots
"""

import argparse
import io
import os
import pathlib
import statistics
import sys
import time

import numpy as np
from PIL import Image

from raster.viewer.frames import PNG_LEVEL, FrameRenderer, encoded, shown
from raster.viewer.inputs import open_input
from raster.viewer.server import ServerThread
from raster.viewer.state import ViewState

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))  # tests/chromium.py: how this repository drives Debian's Chromium
SCENES = {"sphere": "sphere", "shaded_sphere2": str(ROOT / "scenes" / "shaded_sphere2.toml"),
          "knot": str(ROOT / "scenes" / "models" / "knot.obj")}
def _png6(frame):
    buffer = io.BytesIO()
    Image.fromarray(shown(frame, "color")).save(buffer, "PNG", compress_level=6)
    return buffer.getvalue()


# the viewer's own choices (frames.encoded) and zlib's default level for comparison
ENCODINGS = {"raw": lambda frame: encoded(frame, "color", False, "raw"),
             "jpeg q90": lambda frame: encoded(frame, "color", False, "jpeg"),
             f"png level {PNG_LEVEL}": lambda frame: encoded(frame, "color", False, "png"), "png level 6": _png6}
EVENT_INTERVAL = 1 / 60


def encode_costs(name, width, height, rounds):
    state = ViewState(open_input(SCENES[name]), fixed_size=(width, height))
    frame = FrameRenderer().render(state.frame_spec())
    rows = []
    for label, encoding in ENCODINGS.items():
        times = []
        for _ in range(rounds):
            start = time.perf_counter()
            data = encoding(frame)
            times.append(time.perf_counter() - start)
        rows.append((label, statistics.median(times) * 1e3, len(data) / 1024))
    return rows


def drag_latency(driver, name, width, height, seconds):
    from selenium.webdriver.common.by import By

    from chromium import wait_for

    with ServerThread(open_input(SCENES[name]), size=(width, height)) as server:
        driver.get(server.url)
        wait_for(driver, "window.rasterView.lastHeader && window.rasterView.lastHeader.format === 'raw'")
        box = driver.find_element(By.ID, "view").rect
        x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2

        def mouse(kind, x, **options):
            driver.execute_cdp_cmd("Input.dispatchMouseEvent", dict(type=kind, x=x, y=y, button="left", **options))

        mouse("mousePressed", x, clickCount=1, buttons=1)
        driver.execute_script("const v = window.rasterView; v.latencies = []; v.dragStart = performance.now();"
                              "v.dragFrames = v.framesShown; v.moves = 0;"
                              "document.getElementById('view').addEventListener('pointermove', () => v.moves++);")
        start, step = time.perf_counter(), 0
        while time.perf_counter() - start < seconds:  # back and forth, 4 px an event, 60 events a second
            step += 1
            x += 4 if (step // 60) % 2 == 0 else -4
            mouse("mouseMoved", x, buttons=1)
            time.sleep(max(0.0, start + step * EVENT_INTERVAL - time.perf_counter()))
        measured = driver.execute_script(
            "const v = window.rasterView; return {latencies: v.latencies, frames: v.framesShown - v.dragFrames,"
            " elapsed: performance.now() - v.dragStart, moves: v.moves};")
        mouse("mouseReleased", x, clickCount=1, buttons=0)
        wait_for(driver, "window.rasterView.lastHeader.format === 'raw'")
        still = driver.execute_script("return window.rasterView.lastHeader")
    moving = [m for m in measured["latencies"] if m["preview"]]
    latencies = [m["latency"] for m in moving]
    elapsed = measured["elapsed"] / 1000
    return dict(median=statistics.median(latencies), p90=float(np.percentile(latencies, 90)),
                fps=measured["frames"] / elapsed, input_rate=measured["moves"] / elapsed,
                moving_width=statistics.mode(m["width"] for m in moving),
                render_ms=still["render_ms"], encode_ms=still["encode_ms"])


def screenshots(folder):
    from chromium import chromium

    folder.mkdir(parents=True, exist_ok=True)
    with chromium(width=1200, height=860) as driver:
        _screenshots(driver, folder)


def _screenshots(driver, folder):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import Select

    from chromium import wait_for

    with ServerThread(open_input(SCENES["shaded_sphere2"])) as server:
        driver.get(server.url)
        wait_for(driver, "window.rasterView.lastHeader && window.rasterView.lastHeader.format === 'raw'")
        _turn(driver)
        driver.save_screenshot(str(folder / "viewer.png"))
    with ServerThread(open_input(SCENES["knot"])) as server:
        driver.get(server.url)
        wait_for(driver, "window.rasterView.lastHeader && window.rasterView.lastHeader.format === 'raw'")
        Select(driver.find_element(By.ID, "aov")).select_by_value("normals")
        _turn(driver)
        driver.save_screenshot(str(folder / "viewer_knot.png"))


def _turn(driver):
    """Turn the view a little, as a user would, so that the overlay shows a warm renderer; wait for the still."""
    from chromium import wait_for

    for _ in range(20):
        driver.execute_script("window.rasterView.send({type: 'orbit', yaw: -1, pitch: 0.5, preview: true,"
                              " t: performance.now()})")
        time.sleep(1 / 60)
    time.sleep(0.5)
    wait_for(driver, "window.rasterView.lastHeader.format === 'raw'")


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m bench.viewer", description=__doc__.split("\n")[0])
    parser.add_argument("--scenes", default=",".join(SCENES), help=f"comma-separated, of {', '.join(SCENES)}")
    parser.add_argument("--width", type=int, default=800)
    parser.add_argument("--height", type=int, default=600)
    parser.add_argument("--rounds", type=int, default=21, help="encodings timed per format (default 21)")
    parser.add_argument("--seconds", type=float, default=4.0, help="length of each drag (default 4)")
    parser.add_argument("--screenshots", type=pathlib.Path, metavar="DIR", help="write the docs' screenshots")
    args = parser.parse_args(argv)
    names = args.scenes.split(",")
    print(f"load average before: {os.getloadavg()[0]:.2f}")
    print(f"\nencoding one {args.width}x{args.height} frame (median of {args.rounds})")
    print(f"{'scene':16s} {'format':12s} {'ms':>7s} {'KiB':>7s}")
    for name in names:
        for label, ms, kib in encode_costs(name, args.width, args.height, args.rounds):
            print(f"{name:16s} {label:12s} {ms:7.2f} {kib:7.1f}")

    from chromium import available, chromium

    if not available():
        print("\nno Chromium (apt-get install -y chromium chromium-driver): no latency measurement")
        return 0
    with chromium(width=args.width + 400, height=args.height + 100) as driver:
        print(f"\ndragging the view at {args.width}x{args.height}, {args.seconds:g} s per scene, input at 60 Hz")
        print(f"{'scene':16s} {'latency median':>14s} {'p90':>6s} {'fps':>5s} {'input/s':>7s} {'moving at':>13s}"
              f" {'still: render':>13s} {'raw':>5s}")
        for name in names:
            r = drag_latency(driver, name, args.width, args.height, args.seconds)
            print(f"{name:16s} {r['median']:11.1f} ms {r['p90']:6.1f} {r['fps']:5.1f} {r['input_rate']:7.1f} "
                  f"{r['moving_width']:>4d} px wide {r['render_ms']:10.1f} ms {r['encode_ms']:5.1f}")
    if args.screenshots:
        screenshots(args.screenshots)
        print(f"\nwrote {args.screenshots / 'viewer.png'} and {args.screenshots / 'viewer_knot.png'}")
    print(f"load average after: {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
