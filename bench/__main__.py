"""`python -m bench`: our frame time against the peers' (bench/peers.py) on the standard scenes, in one table.

For every scene raster and each peer that can draw it are warmed (compiled code cached, buffers
sized), then `--rounds` rounds each time one frame of ours (`Renderer.render(scene).color`) and one of
each peer's (a whole frame into a numpy image: clear + draw + read back), the order rotating from round
to round; the table gives the medians and each ratio peer_ms / our_ms. The peers' images double as a
check: the share of pixels where the object seen differs from raster's (coverage) and, for a peer that
shades as raster does (llvmpipe), the mean, 99.9th percentile and largest colour difference over the
pixels either image draws. A scene drawn with Renderer options (scenes.OPTIONS: samples, color_space) is
drawn with the same by each peer, or the peer says it cannot, and is timed beside its plain twin (the
same scene without the options, raster's and each peer's) in the same rounds: under the table, what the
options cost each, the median of the per-round ratios. A scene whose lights cast shadows (no peer draws
them) is timed likewise beside its twin without, and also with every shadow map drawn again each frame.
A peer that cannot draw a scene says why under the table, and so does one that
draws it differently. B/px is the peak memory a fresh Renderer allocates to draw the frame
(tracemalloc), per pixel. The JSON holds the table's rows and also every round's times, the median of
the per-round ratios (paired_ratio), the stage medians (--stages), the sweeps (--plot), the peers'
versions and the load average before and after: other work on the machine shows in every figure.

  python -m bench                              every standard scene against every installed peer
  python -m bench --scenes sphere,many --rounds 31 --json out.json
  python -m bench --peers llvmpipe,pixerise    only these peers (--no-peer: none)
  python -m bench --stages                     also the median ms of each pipeline stage
  python -m bench --plot plots/                also PNGs of time against triangles, resolution and threads
"""

import argparse
import itertools
import json
import os
import statistics
import sys
import time
import tracemalloc

import numpy as np

from raster import Renderer
from raster.pipeline.parallel import num_threads

from . import scenes
from .peers import PEERS, PeerCannotDraw, PeerUnavailable

WARMUP = 2
# back to back: frames rendered one after another with no pause, as a batch or a viewer renders them
BACK_TO_BACK_FRAMES = 10
# llvmpipe's threads spin for a moment after a frame; a short pause before every timed frame keeps them
# from competing with the frame that follows, ours or a peer's.
SETTLE = 0.005


def _timed(draw):
    time.sleep(SETTLE)
    start = time.perf_counter()
    draw()
    return (time.perf_counter() - start) * 1e3


def measure(ours, peers, rounds, stages=None):
    """Median ms of `ours` and of each of `peers` ({name: draw}) over rounds that rotate their order.

    `stages` (optional) runs one frame stage by stage and returns each stage's ms; it takes its turn
    in the same rotation, so the per-stage figures are measured under the same load as the frames.
    """
    for _ in range(WARMUP):
        ours()
        for draw in peers.values():
            draw()
    entries = [("ours", ours), *peers.items()]
    times = {name: [] for name, _ in entries}
    stage_times = []
    if stages:
        entries.append((None, stages))
    for r in range(rounds):
        shift = r % len(entries)
        for name, draw in entries[shift:] + entries[:shift]:
            if name is None:
                time.sleep(SETTLE)
                stage_times.append(draw())
            else:
                times[name].append(_timed(draw))
    result = {"ms": {name: statistics.median(t) for name, t in times.items()}, "samples": times,
              # each round's peer / ours: the frames of a round share the machine's load at that moment
              "paired_ratio": {name: statistics.median(p / o for p, o in zip(times[name], times["ours"]))
                               for name in peers}}
    if stages:
        result["stages"] = {name: statistics.median(t[name] for t in stage_times) for name in stage_times[0]}
    return result


def back_to_back(draws, rounds):
    """Median ms per frame of each of `draws` ({name: draw}) rendering BACK_TO_BACK_FRAMES frames in a row
    with no pause (worker threads stay awake, as in a batch), over rounds that rotate their order."""
    entries = list(draws.items())
    times = {name: [] for name, _ in entries}
    for r in range(rounds):
        shift = r % len(entries)
        for name, draw in entries[shift:] + entries[:shift]:
            time.sleep(SETTLE)
            start = time.perf_counter()
            for _ in range(BACK_TO_BACK_FRAMES):
                draw()
            times[name].append((time.perf_counter() - start) * 1e3 / BACK_TO_BACK_FRAMES)
    return {name: statistics.median(t) for name, t in times.items()}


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


def compare_images(frame, peer_colour, peer_ids, compare_colour, peer_alpha=None, samples=1):
    """Coverage difference (share of pixels whose object differs) and, if `compare_colour`, colour
    differences in 1/255 (a pixel's: its largest over the channels) over the pixels either image draws
    (some sample of);
    for a multisampled frame with the peer's alpha, the share of pixels whose count of covered samples
    differs."""
    result = {"coverage_diff": float(np.mean(frame.object_id != peer_ids))}
    if samples > 1 and peer_alpha is not None:
        result["sample_coverage_diff"] = float(np.mean(covered_samples(frame.alpha, samples)
                                                       != covered_samples(peer_alpha, samples)))
    if compare_colour:
        diff = np.abs(frame.color.astype(np.int16) - peer_colour.astype(np.int16)).max(axis=2)
        # a multisampled pixel is drawn when some sample is, whatever its centre shows
        drawn = diff[(frame.object_id >= 0) | (peer_ids >= 0) | (frame.alpha > 0)]
        result.update(max_colour_diff=int(diff.max()),
                      mean_colour_diff=float(drawn.mean()) if drawn.size else 0.0,
                      p999_colour_diff=float(np.percentile(drawn, 99.9)) if drawn.size else 0.0)
    return result


def covered_samples(alpha, samples):
    """How many of each pixel's `samples` samples are covered, from an (H, W) uint8 alpha of round(255 share)."""
    return np.rint(alpha.astype(np.float64) * samples / 255.0).astype(np.int32)


def bytes_per_pixel(scene, width, height, options):
    """Peak bytes allocated while a fresh Renderer (of Renderer `options`) draws one frame, per pixel."""
    tracemalloc.start()
    try:
        Renderer(width, height, **options).render(scene)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    return peak / (width * height)


def prepare_peers(peers, scene, width, height, label, options=None):
    """({name: prepared scene}, {name: why that peer cannot draw the scene}) for `peers` ({name: peer}), each
    drawing with Renderer `options` (samples, color_space)."""
    prepared, cannot = {}, {}
    for name, peer in peers.items():
        try:
            prepared[name] = peer.prepare(scene, width, height, **(options or {}))
        except PeerCannotDraw as exc:
            cannot[name] = str(exc)
            print(f"{label}: {name} cannot draw it: {exc}", file=sys.stderr)
    return prepared, cannot


def run_scene(name, scene, width, height, peers, rounds, with_stages, options=None):
    options = options or {}
    renderer = Renderer(width, height, **options)
    prepared, cannot = prepare_peers(peers, scene, width, height, name, options)
    draws = {n: p.render for n, p in prepared.items()}
    # a scene drawn with options is timed beside its plain twin (Renderer(width, height)), and one whose
    # lights cast shadows beside the same scene without, by raster and by each peer, in the same rounds:
    # what the options or the shadows cost, under one load
    plain = {}
    shadowed = any(light.shadows for light in scene.lights)
    if options or shadowed:
        plain_scene, plain_options = (scenes.copy(scene, shadows=False), options) if shadowed else (scene, {})
        plain_renderer = Renderer(width, height, **plain_options)
        plain["ours"] = lambda: plain_renderer.render(plain_scene).color
        plain.update(prepare_peers({n: peers[n] for n in prepared}, plain_scene, width, height, f"{name} plain",
                                   plain_options)[0])
        draws.update({f"{n} plain": (draw if n == "ours" else draw.render) for n, draw in plain.items()})
    if shadowed:
        # and with every map drawn again each frame, as when a light or an object moves: each frame nudges
        # the lights by a part in 10^9
        moving, moving_renderer = scenes.copy(scene), Renderer(width, height, **options)
        places = [(light, np.array(light.position)) for light in moving.lights]
        frames = itertools.count()

        def redrawn():
            scale = np.array([1.0, 1.0, 1.0 + 1e-9 * (next(frames) % 2), 1.0])
            for light, position in places:
                light.position = position * scale
            return moving_renderer.render(moving).color
        draws["ours redrawn"] = redrawn
    try:
        medians = measure(lambda: renderer.render(scene).color, draws, rounds,
                          staged_frame(renderer, scene) if with_stages else None)
        ours_ms = medians["ms"]["ours"]
        in_a_row = back_to_back({"ours": lambda: renderer.render(scene).color,
                                 **{n: p.render for n, p in prepared.items()}}, max(3, rounds // 3))
        row = {"scene": name, "triangles": scene.triangle_count, "width": width, "height": height,
               "samples": renderer.samples, "color_space": renderer.color_space, "options": options,
               "ours_ms": ours_ms, "ours_fps": 1e3 / ours_ms, "ours_back_to_back_ms": in_a_row["ours"],
               "bytes_per_pixel": bytes_per_pixel(scene, width, height, options),
               "samples_ms": medians["samples"]["ours"], "peers": {}}
        if shadowed:
            row["redrawn"] = {"ms": medians["ms"]["ours redrawn"], "samples_ms": medians["samples"]["ours redrawn"],
                              "cost": statistics.median(a / b for a, b in zip(medians["samples"]["ours redrawn"],
                                                                              medians["samples"]["ours plain"]))}
        if plain:
            row["plain"] = {n: {"ms": medians["ms"][f"{n} plain"], "samples_ms": medians["samples"][f"{n} plain"],
                                # each round's frame with the options over the one without
                                "cost": statistics.median(a / b for a, b in zip(medians["samples"][n],
                                                                                 medians["samples"][f"{n} plain"]))}
                            for n in plain}
        frame = renderer.render(scene)
        for peer_name in peers:
            if peer_name in cannot:
                row["peers"][peer_name] = {"cannot_draw": cannot[peer_name]}
                continue
            peer_scene = prepared[peer_name]
            ms = medians["ms"][peer_name]
            colour = peer_scene.render().copy()
            # a peer that gives its frame's alpha (llvmpipe) has its multisample coverage checked too
            alpha = peer_scene.alpha().copy() if hasattr(peer_scene, "alpha") else None
            row["peers"][peer_name] = {
                "ms": ms, "ratio": ms / ours_ms, "paired_ratio": medians["paired_ratio"][peer_name],
                "back_to_back_ms": in_a_row[peer_name],
                **compare_images(frame, colour, peer_scene.object_ids(), peers[peer_name].compares_colour,
                                 alpha, renderer.samples),
                "notes": list(peer_scene.notes), "samples_ms": medians["samples"][peer_name]}
    finally:
        for peer_scene in [*prepared.values(), *(p for n, p in plain.items() if n != "ours")]:
            peer_scene.release()
    if with_stages:
        row["stages_ms"] = medians["stages"]
    return row


def _cell(value, spec):
    return "-" if value is None else format(value, spec)


def format_table(rows, peers):
    """The table of `rows` with columns for each of `peers` ({name: peer}), then what each could not
    draw or drew differently."""
    header = ["scene", "triangles", "resolution", "ours ms", "ours fps", "ours fps in a row"]
    for name, peer in peers.items():
        header += [f"{name} ms", f"{name}/ours", f"{name} coverage"]
        if peer.compares_colour:
            header += [f"{name} mean diff", f"{name} p99.9 diff", f"{name} max diff"]
    lines = [tuple(header + ["B/px"])]
    remarks = []
    for row in rows:
        cells = [row["scene"], f"{row['triangles']:,}", f"{row['width']}x{row['height']}",
                 _cell(row["ours_ms"], ".2f"), _cell(row["ours_fps"], ".1f"),
                 _cell(1e3 / row["ours_back_to_back_ms"], ".1f")]
        for name, peer in peers.items():
            result = row["peers"][name]
            coverage = result.get("coverage_diff")
            cells += [_cell(result.get("ms"), ".2f"), _cell(result.get("ratio"), ".2f"),
                      "-" if coverage is None else f"{100 * coverage:.4f}%"]
            if peer.compares_colour:
                cells += [_cell(result.get("mean_colour_diff"), ".2f"), _cell(result.get("p999_colour_diff"), ".1f"),
                          _cell(result.get("max_colour_diff"), "d")]
            if "cannot_draw" in result:
                remarks.append(f"{name} cannot draw {row['scene']}: {result['cannot_draw']}")
            remarks += [f"{name} on {row['scene']}: {note}" for note in result.get("notes", ())]
            if "sample_coverage_diff" in result:
                remarks.append(f"{name} on {row['scene']}: the count of covered samples differs on "
                               f"{100 * result['sample_coverage_diff']:.4f}% of the pixels")
        lines.append(tuple(cells + [_cell(row["bytes_per_pixel"], ".1f")]))
        in_a_row = [f"{name} {result['back_to_back_ms']:.2f} ms ({result['back_to_back_ms'] / row['ours_back_to_back_ms']:.2f}x)"
                    for name, result in row["peers"].items() if "back_to_back_ms" in result]
        remarks.append(f"{row['scene']} in a row: raster {row['ours_back_to_back_ms']:.2f} ms a frame"
                       + (f", {', '.join(in_a_row)}" if in_a_row else ""))
        if "plain" in row:
            what = ", ".join(f"{key}={value!r}" for key, value in row["options"].items())
            if "redrawn" in row:
                what = "shadows, their maps kept from frame to frame,"
            costs = [f"{'raster' if n == 'ours' else n} {p['cost']:.2f}x ({p['ms']:.2f} -> "
                     f"{row['ours_ms'] if n == 'ours' else row['peers'][n]['ms']:.2f} ms)"
                     for n, p in row["plain"].items()]
            remarks.append(f"{row['scene']}: {what} costs {', '.join(costs)}, against the frame without, "
                           f"in the same rounds")
        if "redrawn" in row:
            remarks.append(f"{row['scene']}: shadows, their maps drawn again every frame (a moving light), cost raster "
                           f"{row['redrawn']['cost']:.2f}x ({row['plain']['ours']['ms']:.2f} -> "
                           f"{row['redrawn']['ms']:.2f} ms)")
    return "\n".join([_columns(lines)] + remarks)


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


def sweep(builds, peers, rounds):
    """Our and each peer's median ms (None where it cannot draw) for each (label, build) in `builds`."""
    points = []
    for label, build in builds:
        scene, width, height = build()
        print(f"  sweep {label}", file=sys.stderr)
        renderer = Renderer(width, height)
        prepared, _ = prepare_peers(peers, scene, width, height, label)
        try:
            medians = measure(lambda: renderer.render(scene).color, {n: p.render for n, p in prepared.items()},
                              rounds)
        finally:
            for peer_scene in prepared.values():
                peer_scene.release()
        points.append({"triangles": scene.triangle_count, "width": width, "height": height,
                       "ours_ms": medians["ms"]["ours"],
                       "peers_ms": {name: medians["ms"].get(name) for name in peers}})
    return points


def thread_sweep(names, rounds, small=False):
    """Our median ms on each of the scenes `names` (their small variants if `small`) with 1, 2, ... up to
    num_threads() threads (numba.set_num_threads), the thread counts rotating from round to round."""
    import numba
    counts = list(range(1, num_threads() + 1))
    points = []
    try:
        for name in names:
            print(f"  sweep threads {name}", file=sys.stderr)
            scene, width, height = scenes.SCENES[name](small=small)
            renderer = Renderer(width, height, **scenes.options(name))
            draws = {}
            for n in counts:
                def draw(n=n):
                    numba.set_num_threads(n)
                    return renderer.render(scene).color
                draws[n] = draw
            medians = measure(draws[counts[0]], {n: draws[n] for n in counts[1:]}, rounds)["ms"]
            ms = {counts[0]: medians["ours"], **{n: medians[n] for n in counts[1:]}}
            points.append({"scene": name, "ms": ms, "speedup": {n: ms[counts[0]] / ms[n] for n in counts}})
    finally:
        numba.set_num_threads(counts[-1])
    return points


def format_threads(points):
    counts = list(points[0]["ms"])
    lines = [("scene",) + tuple(f"{n} threads ms" for n in counts) + tuple(f"{n} threads speedup" for n in counts[1:])]
    for p in points:
        lines.append((p["scene"],) + tuple(f"{p['ms'][n]:.2f}" for n in counts)
                     + tuple(f"{p['speedup'][n]:.2f}x" for n in counts[1:]))
    return "raster's median ms by thread count\n" + _columns(lines)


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
        series = [("raster", "o-", lambda p: p["ours_ms"])]
        series += [(name, style, lambda p, name=name: p["peers_ms"][name])
                   for name, style in zip(points[0]["peers_ms"] if points else (), ("s--", "^:", "v-."))]
        for name, style, ms_of in series:
            xy = [(x_of(p), ms_of(p)) for p in points if ms_of(p) is not None]
            if xy:
                axes.plot(*zip(*xy), style, label=name)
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
    points = sweeps["threads"]
    figure, axes = plt.subplots(figsize=(7, 4.5))
    for p in points:
        axes.plot(list(p["speedup"]), list(p["speedup"].values()), "o-", label=p["scene"])
    counts = list(points[0]["speedup"])
    axes.plot(counts, counts, "k:", label="linear")
    axes.set_xticks(counts)
    axes.set_xlabel("threads (numba.set_num_threads)")
    axes.set_ylabel("speedup over one thread (median ms)")
    axes.grid(True, alpha=0.3)
    axes.legend()
    path = os.path.join(directory, "time_vs_threads.png")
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
    parser.add_argument("--plot", metavar="DIR",
                        help="also sweep triangles, resolution and threads and write PNG plots to DIR")
    parser.add_argument("--sweep-rounds", type=int, default=5, help="timed rounds per sweep point (default 5)")
    parser.add_argument("--stages", action="store_true", help="also time each pipeline stage")
    parser.add_argument("--peers", default=",".join(PEERS),
                        help=f"comma-separated peers to time against (default all: {','.join(PEERS)}); "
                             f"one not installed is skipped, saying why")
    parser.add_argument("--no-peer", action="store_true", help="time our renderer only (--peers '')")
    parser.add_argument("--small", action="store_true", help="the scenes' small variants (a quick smoke run)")
    args = parser.parse_args(argv)
    args.scenes = [s for s in args.scenes.split(",") if s]
    unknown = [s for s in args.scenes if s not in scenes.SCENES]
    if unknown or not args.scenes:
        parser.error(f"--scenes: unknown {', '.join(unknown) or 'empty list'}; choose from {', '.join(scenes.SCENES)}")
    args.peers = [] if args.no_peer else list(dict.fromkeys(p for p in args.peers.split(",") if p))
    unknown = [p for p in args.peers if p not in PEERS]
    if unknown:
        parser.error(f"--peers: unknown {', '.join(unknown)}; choose from {', '.join(PEERS)}")
    if args.rounds < 1 or args.sweep_rounds < 1:
        parser.error("--rounds and --sweep-rounds must be at least 1")
    if args.plot:
        try:
            import matplotlib  # noqa: F401
        except ImportError:
            parser.error("--plot needs matplotlib: pip install -e '.[plot]'")
    return args


def start_peers(names):
    """({name: peer} for those of `names` that start here, {name: why not} for the others)."""
    peers, unavailable = {}, {}
    for name in names:
        try:
            peers[name] = PEERS[name]()
        except PeerUnavailable as exc:
            unavailable[name] = str(exc)
            print(f"{name} unavailable: {exc}; skipped", file=sys.stderr)
    return peers, unavailable


def main(argv=None):
    args = parse_args(argv)
    peers, unavailable = start_peers(args.peers)
    load_before = os.getloadavg()
    rows = []
    for name in args.scenes:
        print(f"{name}: building", file=sys.stderr)
        scene, width, height = scenes.SCENES[name](small=args.small)
        options = scenes.options(name)
        drawn = "".join(f", {key}={value}" for key, value in options.items())
        print(f"{name}: {scene.triangle_count:,} triangles at {width}x{height}{drawn}, timing", file=sys.stderr)
        rows.append(run_scene(name, scene, width, height, peers, args.rounds, args.stages, options))
    result = {
        "command": " ".join(["python -m bench"] + (sys.argv[1:] if argv is None else list(argv))),
        "rounds": args.rounds,
        "machine": {"cpus": os.cpu_count(), "raster_threads": num_threads(),
                    "peers": {name: {"version": peer.version, "threads": peer.threads}
                              for name, peer in peers.items()},
                    "peers_unavailable": unavailable,
                    # other work on the machine makes every figure noisier: 1-minute load average
                    "load_average_before": load_before[0], "load_average_after": os.getloadavg()[0]},
        "scenes": rows,
    }
    print(f"ours: raster, {num_threads()} threads; medians of {args.rounds} rotating rounds")
    for name, peer in peers.items():
        print(f"{name}: {peer.version}; {peer.threads}")
    for name, reason in unavailable.items():
        print(f"{name}: unavailable ({reason})")
    print(format_table(rows, peers))
    if args.stages:
        print()
        print(format_stages(rows))
    if args.plot:
        sweep_scenes = scenes.TRIANGLE_COUNTS, scenes.RESOLUTIONS
        result["sweeps"] = {
            "triangles": sweep([(f"{n:,} triangles", lambda n=n: scenes.triangle_sweep(n)) for n in sweep_scenes[0]],
                               peers, args.sweep_rounds),
            "resolution": sweep([(f"{w}x{h}", lambda w=w, h=h: scenes.resolution_sweep(w, h))
                                 for w, h in sweep_scenes[1]], peers, args.sweep_rounds),
            "threads": thread_sweep(scenes.STANDARD, args.sweep_rounds, args.small)}
        print()
        print(format_threads(result["sweeps"]["threads"]))
        for path in plot(result["sweeps"], args.plot):
            print(f"wrote {path}", file=sys.stderr)
    with open(args.json, "w") as out:
        json.dump(result, out, indent=2)
    print(f"wrote {args.json}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
