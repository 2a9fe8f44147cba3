"""`python -m bench.startup`: what starting raster costs, in CPU time and wall time.

Each figure is a fresh process, as a user meets it:
  cold plain   `raster render scenes/shaded_sphere2.toml` with an empty kernel cache: the first render
               of a fresh install (the figure README.md and the compile notice state)
  cold full    the same for a frame that has textures, 4x multisampling and shadows (the textured die
               under two shadow-casting lights), also from an empty cache
  second       `raster render scenes/shaded_sphere2.toml` again, its kernels cached
  help         `raster --help`: the command line's parser, without NumPy or Numba
  import       `python -c "import raster"` (the model and the engine load at first use)
  import model `python -c "import raster; raster.Scene"`: NumPy and raster's model, what a script pays
               before its first render
  python       `python -c pass`: the interpreter alone, the floor under every figure above (this
               environment's site-packages make it 0.05-0.1 s)
CPU time is the child's user + system time (os.wait4), which a busy machine inflates far less than
wall time. Medians over --runs runs, each cold run with a cache of its own; --json writes them all.
"""

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

from .scenes import GALLERY

def full_scene():
    """scenes/textured_die.toml with 4x multisampling, both its lights casting shadows and a floor to cast
    them on: a frame with textures, multisampling and shadows."""
    text = (GALLERY / "textured_die.toml").read_text()
    edits = (("[render]\n", "[render]\nsamples = 4\n"),
             ('mesh = "models/die.obj"', f"mesh = {json.dumps(str(GALLERY / 'models' / 'die.obj'))}"))
    for anchor, replacement in edits:
        assert text.count(anchor) == 1, anchor
        text = text.replace(anchor, replacement)
    text = re.sub(r"^(\[\[lights\]\].*)$", r"\1\nshadows = true", text, flags=re.M)
    return text + ('\n[[objects]]\nmesh = { primitive = "plane", size = [8.0, 8.0] }\n'
                   "translate = [0.0, -1.0, 0.0]\n")


def timed(command, env):
    """(CPU seconds, wall seconds) of running `command` to its end."""
    start = time.perf_counter()
    child = subprocess.Popen(command, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(child.pid, 0)
    wall = time.perf_counter() - start
    error = child.stderr.read().decode()
    child.stderr.close()
    child.returncode = os.waitstatus_to_exitcode(status)
    if child.returncode != 0:
        raise RuntimeError(f"{' '.join(command)} failed: {error}")
    return usage.ru_utime + usage.ru_stime, wall


def measure(runs):
    results = {"cold plain": [], "cold full": [], "second": [], "help": [], "import": [], "import model": [],
               "python": []}
    with tempfile.TemporaryDirectory() as work:
        full = os.path.join(work, "full.toml")
        with open(full, "w") as file:
            file.write(full_scene())
        render = [sys.executable, "-m", "raster", "render", "--overwrite", "--quiet", "-o"]
        for run in range(runs):
            for name, scene in (("cold plain", str(GALLERY / "shaded_sphere2.toml")), ("cold full", full)):
                env = dict(os.environ, XDG_CACHE_HOME=os.path.join(work, f"cache-{name[5:]}-{run}"))
                env.pop("NUMBA_CACHE_DIR", None)
                results[name].append(timed(render + [os.path.join(work, "out.png"), scene], env))
                if name == "cold plain":
                    results["second"].append(timed(render + [os.path.join(work, "out.png"), scene], env))
                    results["help"].append(timed([sys.executable, "-m", "raster", "--help"], env))
                    results["import"].append(timed([sys.executable, "-c", "import raster"], env))
                    results["import model"].append(timed([sys.executable, "-c", "import raster; raster.Scene"], env))
                    results["python"].append(timed([sys.executable, "-c", "pass"], env))
    return results


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m bench.startup", description=__doc__.split("\n")[0])
    parser.add_argument("--runs", type=int, default=3, help="runs of each (default 3)")
    parser.add_argument("--json", metavar="PATH", help="also write every run's figures as JSON")
    args = parser.parse_args(argv)
    results = measure(args.runs)
    print(f"{'':12s} {'CPU s':>8s} {'wall s':>8s}   (median of {args.runs}; every run's CPU s)")
    for name, figures in results.items():
        cpu = statistics.median(c for c, _ in figures)
        wall = statistics.median(w for _, w in figures)
        print(f"{name:12s} {cpu:8.2f} {wall:8.2f}   {', '.join(f'{c:.2f}' for c, _ in figures)}")
    if args.json:
        with open(args.json, "w") as file:
            json.dump({name: [{"cpu": c, "wall": w} for c, w in figures] for name, figures in results.items()},
                      file, indent=1)


if __name__ == "__main__":
    main()
