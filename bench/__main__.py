"""`python -m bench`: our frame time against llvmpipe's on the standard scenes, in one table.

For every scene both renderers are warmed (compiled code cached, buffers sized), then `--rounds`
rounds each time one frame of ours (`Renderer.render(scene).color`) and one of the peer's (clear +
draw + glReadPixels into numpy, bench/peer.py), the order alternating from round to round; the
table gives the medians and the ratio peer_ms / our_ms. The peer's images double as a check: the
share of pixels where the object seen differs (coverage), and the largest and 99.9th percentile
colour difference over the pixels either image draws. B/px is the peak memory a fresh Renderer
allocates to draw the frame (tracemalloc), per pixel. The JSON holds the table's rows and also every
round's times, the median of the per-round ratios (paired_ratio), the stage medians (--stages), the
sweeps (--plot) and the load average before and after: other work on the machine shows in every figure.

  python -m bench                              every standard scene, table and bench-results.json
  python -m bench --scenes sphere,many --rounds 31 --json out.json
  python -m bench --stages                     also the median ms of each pipeline stage
  python -m bench --plot plots/                also PNGs of time against triangles and resolution
"""

import argparse
import json
import os
import statistics
import sys
import time
import tracemalloc

import numpy as np

from raster import Renderer
from raster.parallel import num_threads

from . import scenes
from .peer import Peer, PeerUnavailable

WARMUP = 2
# llvmpipe's threads spin for a moment after a frame; a short pause before every timed frame keeps them
# from competing with the frame that follows, ours or the peer's.
SETTLE = 0.005


def _timed(draw):
    time.sleep(SETTLE)
    start = time.perf_counter()
    draw()
    return (time.perf_counter() - start) * 1e3


def measure(ours, peer, rounds, stages=None):
    """Median ms of `ours` and `peer` (None: ours only) over rounds that rotate their order.

    `stages` (optional) runs one frame stage by stage and returns each stage's ms; it takes its turn
    in the same rotation, so the per-stage figures are measured under the same load as the frames.
    """
    for _ in range(WARMUP):
        ours()
        if peer:
            peer()
    entries = [("ours", ours)] + ([("peer", peer)] if peer else []) + ([("stages", stages)] if stages else [])
    times = {"ours": [], "peer": [], "stages": []}
    for r in range(rounds):
        shift = r % len(entries)
        for name, draw in entries[shift:] + entries[:shift]:
            if name == "stages":
                time.sleep(SETTLE)
                times[name].append(draw())
            else:
                times[name].append(_timed(draw))
    result = {name: statistics.median(times[name]) if times[name] else None for name in ("ours", "peer")}
    result["samples"] = {name: times[name] for name in ("ours", "peer") if times[name]}
    # each round's peer / ours: the two frames of a round share the machine's load at that moment
    result["paired_ratio"] = statistics.median(p / o for p, o in zip(times["peer"], times["ours"])) if peer else None
    if stages:
        result["stages"] = {name: statistics.median(t[name] for t in times["stages"]) for name in times["stages"][0]}
    return result


def staged_frame(renderer, scene):
    """A frame run stage by stage: returns each stage's ms ("prepare": the Renderer.stages call)."""
    def run():
        start = time.perf_counter()
        stages = renderer.stages(scene)
        times = {"prepare": (time.perf_counter() - start) * 1e3}
        for name, stage in stages:
            start = time.perf_counter()
            stage()
            times[name] = (time.perf_counter() - start) * 1e3
        return times
    return run


def compare_images(frame, peer_colour, peer_ids):
    """Coverage difference (share of pixels whose object differs) and colour differences in 1/255."""
    diff = np.abs(frame.color.astype(np.int16) - peer_colour.astype(np.int16)).max(axis=2)
    drawn = (frame.object_id >= 0) | (peer_ids >= 0)
    return {"coverage_diff": float(np.mean(frame.object_id != peer_ids)),
            "max_colour_diff": int(diff.max()),
            "p999_colour_diff": float(np.percentile(diff[drawn], 99.9)) if drawn.any() else 0.0}


def bytes_per_pixel(scene, width, height):
    """Peak bytes allocated while a fresh Renderer draws one frame, per pixel."""
    tracemalloc.start()
    try:
        Renderer(width, height).render(scene)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    return peak / (width * height)


def prepare_peer(peer, scene, width, height):
    """(PeerScene, None) or (None, why the peer cannot draw this scene)."""
    if peer is None:
        return None, None
    try:
        return peer.prepare(scene, width, height), None
    except peer.moderngl.Error as exc:
        return None, f"peer failed on this scene: {exc}"


def run_scene(name, scene, width, height, peer, rounds, with_stages):
    renderer = Renderer(width, height)
    peer_scene, peer_error = prepare_peer(peer, scene, width, height)
    try:
        medians = measure(lambda: renderer.render(scene).color, peer_scene.render if peer_scene else None, rounds,
                          staged_frame(renderer, scene) if with_stages else None)
        row = {"scene": name, "triangles": scene.triangle_count, "width": width, "height": height,
               "ours_ms": medians["ours"], "ours_fps": 1e3 / medians["ours"], "peer_ms": medians["peer"],
               "ratio": medians["peer"] / medians["ours"] if peer_scene else None,
               "paired_ratio": medians["paired_ratio"],
               "bytes_per_pixel": bytes_per_pixel(scene, width, height), "samples_ms": medians["samples"]}
        if peer_error:
            row["peer_error"] = peer_error
            print(f"{name}: {peer_error}", file=sys.stderr)
        if peer_scene:
            row.update(compare_images(renderer.render(scene), peer_scene.render().copy(), peer_scene.object_ids()))
    finally:
        if peer_scene:
            peer_scene.release()
    if with_stages:
        row["stages_ms"] = medians["stages"]
    return row


def _cell(value, spec):
    return "-" if value is None else format(value, spec)


def format_table(rows):
    header = ("scene", "triangles", "resolution", "ours ms", "ours fps", "peer ms", "peer/ours", "coverage diff",
              "max diff", "p99.9 diff", "B/px")
    lines = [header]
    for row in rows:
        coverage = row.get("coverage_diff")
        lines.append((row["scene"], f"{row['triangles']:,}", f"{row['width']}x{row['height']}",
                      _cell(row["ours_ms"], ".2f"), _cell(row["ours_fps"], ".1f"), _cell(row["peer_ms"], ".2f"),
                      _cell(row["ratio"], ".2f"), "-" if coverage is None else f"{100 * coverage:.4f}%",
                      _cell(row.get("max_colour_diff"), "d"), _cell(row.get("p999_colour_diff"), ".1f"),
                      _cell(row["bytes_per_pixel"], ".1f")))
    return _columns(lines)


def format_stages(rows):
    names = list(rows[0]["stages_ms"])
    lines = [("scene",) + tuple(names) + ("sum", "frame")]
    for row in rows:
        stages = row["stages_ms"]
        lines.append((row["scene"],) + tuple(f"{stages[n]:.2f}" for n in names)
                     + (f"{sum(stages.values()):.2f}", f"{row['ours_ms']:.2f}"))
    return "median ms per stage\n" + _columns(lines)


def _columns(lines):
    widths = [max(len(line[i]) for line in lines) for i in range(len(lines[0]))]
    return "\n".join("  ".join(cell.ljust(w) if i == 0 else cell.rjust(w) for i, (cell, w) in
                               enumerate(zip(line, widths))) for line in lines)


def sweep(builds, peer, rounds):
    """Our and the peer's median ms for each (label, build) in `builds`."""
    points = []
    for label, build in builds:
        scene, width, height = build()
        print(f"  sweep {label}", file=sys.stderr)
        renderer = Renderer(width, height)
        peer_scene, _ = prepare_peer(peer, scene, width, height)
        try:
            medians = measure(lambda: renderer.render(scene).color, peer_scene.render if peer_scene else None,
                              rounds)
        finally:
            if peer_scene:
                peer_scene.release()
        points.append({"triangles": scene.triangle_count, "width": width, "height": height,
                       "ours_ms": medians["ours"], "peer_ms": medians["peer"]})
    return points


def plot(sweeps, directory):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import FuncFormatter

    os.makedirs(directory, exist_ok=True)
    paths = []
    for key, x_of, label in (("triangles", lambda p: p["triangles"], "triangles (sphere scene, 1280x720)"),
                             ("resolution", lambda p: p["width"] * p["height"] / 1e6,
                              "megapixels (sphere scene, 20,480 triangles)")):
        points = sweeps[key]
        figure, axes = plt.subplots(figsize=(7, 4.5))
        for who, style in (("ours", "o-"), ("peer", "s--")):
            xy = [(x_of(p), p[f"{who}_ms"]) for p in points if p[f"{who}_ms"] is not None]
            if xy:
                axes.plot(*zip(*xy), style, label="raster" if who == "ours" else "llvmpipe")
        axes.set_xscale("log")
        axes.set_yscale("log")
        plain = FuncFormatter(lambda value, _: f"{value:g}")
        for axis in (axes.xaxis, axes.yaxis):
            axis.set_major_formatter(plain)
        axes.yaxis.set_minor_formatter(plain)
        axes.set_xlabel(label)
        axes.set_ylabel("ms per frame (median)")
        axes.grid(True, which="both", alpha=0.3)
        axes.legend()
        path = os.path.join(directory, f"time_vs_{key}.png")
        figure.tight_layout()
        figure.savefig(path, dpi=120)
        plt.close(figure)
        paths.append(path)
    return paths


def parse_args(argv):
    parser = argparse.ArgumentParser(prog="python -m bench", description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", default=",".join(scenes.SCENES),
                        help=f"comma-separated scenes (default all: {','.join(scenes.SCENES)})")
    parser.add_argument("--rounds", type=int, default=21, help="timed rounds per scene (default 21)")
    parser.add_argument("--json", default="bench-results.json", metavar="PATH",
                        help="where to write the results as JSON (default bench-results.json)")
    parser.add_argument("--plot", metavar="DIR", help="also sweep triangles and resolution and write PNG plots to DIR")
    parser.add_argument("--sweep-rounds", type=int, default=5, help="timed rounds per sweep point (default 5)")
    parser.add_argument("--stages", action="store_true", help="also time each pipeline stage")
    parser.add_argument("--no-peer", action="store_true", help="time our renderer only")
    parser.add_argument("--small", action="store_true", help="the scenes' small variants (a quick smoke run)")
    args = parser.parse_args(argv)
    args.scenes = [s for s in args.scenes.split(",") if s]
    unknown = [s for s in args.scenes if s not in scenes.SCENES]
    if unknown or not args.scenes:
        parser.error(f"--scenes: unknown {', '.join(unknown) or 'empty list'}; choose from {', '.join(scenes.SCENES)}")
    if args.rounds < 1 or args.sweep_rounds < 1:
        parser.error("--rounds and --sweep-rounds must be at least 1")
    if args.plot:
        try:
            import matplotlib  # noqa: F401
        except ImportError:
            parser.error("--plot needs matplotlib: pip install -e '.[plot]'")
    return args


def main(argv=None):
    args = parse_args(argv)
    peer, peer_reason = None, "--no-peer"
    if not args.no_peer:
        try:
            peer = Peer()
            peer_reason = None
        except PeerUnavailable as exc:
            peer_reason = str(exc)
            print(f"peer unavailable: {peer_reason}; reporting our own figures only", file=sys.stderr)
    load_before = os.getloadavg()
    rows = []
    for name in args.scenes:
        print(f"{name}: building", file=sys.stderr)
        scene, width, height = scenes.SCENES[name](small=args.small)
        print(f"{name}: {scene.triangle_count:,} triangles at {width}x{height}, timing", file=sys.stderr)
        rows.append(run_scene(name, scene, width, height, peer, args.rounds, args.stages))
    result = {
        "command": " ".join(["python -m bench"] + (sys.argv[1:] if argv is None else list(argv))),
        "rounds": args.rounds,
        "machine": {"cpus": os.cpu_count(), "raster_threads": num_threads(),
                    "peer": peer.renderer if peer else None, "peer_unavailable": peer_reason,
                    "peer_threads": os.environ.get("LP_NUM_THREADS") if peer else None,
                    # other work on the machine makes every figure noisier: 1-minute load average
                    "load_average_before": load_before[0], "load_average_after": os.getloadavg()[0]},
        "scenes": rows,
    }
    peer_label = f"{peer.renderer}, LP_NUM_THREADS={os.environ['LP_NUM_THREADS']}" if peer else f"none ({peer_reason})"
    print(f"ours: raster, {num_threads()} threads; peer: {peer_label}; "
          f"medians of {args.rounds} alternating rounds")
    print(format_table(rows))
    if args.stages:
        print()
        print(format_stages(rows))
    if args.plot:
        sweep_scenes = scenes.TRIANGLE_COUNTS, scenes.RESOLUTIONS
        result["sweeps"] = {
            "triangles": sweep([(f"{n:,} triangles", lambda n=n: scenes.triangle_sweep(n)) for n in sweep_scenes[0]],
                               peer, args.sweep_rounds),
            "resolution": sweep([(f"{w}x{h}", lambda w=w, h=h: scenes.resolution_sweep(w, h))
                                 for w, h in sweep_scenes[1]], peer, args.sweep_rounds)}
        for path in plot(result["sweeps"], args.plot):
            print(f"wrote {path}", file=sys.stderr)
    with open(args.json, "w") as out:
        json.dump(result, out, indent=2)
    print(f"wrote {args.json}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
