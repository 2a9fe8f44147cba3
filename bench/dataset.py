"""`python -m bench.dataset`: raster dataset's throughput on this machine, one process against a LocalCluster.

Writes a spec of generated meshes (a 20,480-triangle sphere, a torus, a box and a two-part GLB) x --views
orbit views at --size (256x256) with depth and ids, and renders it with overwrite in alternating rounds:
in this process (client="single-process", on all the cores' threads) and on a LocalCluster of each shape
in --shapes (workers x render threads), one cluster at a time, started before its rounds so that its
start-up is timed apart. Prints images/s (median over --rounds; each round renders every image again and writes every
file), each shape against one process, the CPU time an image costs (this process's and the workers',
which a busy machine changes less than the time), and what starting and stopping the cluster cost.

  python -m bench.dataset                         4 meshes x 48 views, shapes 2x1 and 1x2, 3 rounds
  python -m bench.dataset --views 24 --rounds 5
"""

import argparse
import pathlib
import statistics
import tempfile
import time

import trimesh

from raster import dataset
from raster.cli.jobs import cores


def write_spec(folder, size, views):
    meshes = folder / "meshes"
    meshes.mkdir(parents=True)
    trimesh.creation.icosphere(subdivisions=5).export(meshes / "sphere.ply")
    trimesh.creation.torus(1.0, 0.35, major_sections=64, minor_sections=32).export(meshes / "torus.obj")
    trimesh.creation.box(extents=(1.0, 1.5, 0.8)).export(meshes / "box.stl")
    pair = trimesh.Scene()
    pair.add_geometry(trimesh.creation.box(extents=(2.0, 0.3, 2.0)), node_name="base", geom_name="base",
                      transform=trimesh.transformations.translation_matrix((0.0, -0.6, 0.0)))
    pair.add_geometry(trimesh.creation.capsule(height=1.0, radius=0.3), node_name="capsule", geom_name="capsule")
    pair.export(meshes / "pair.glb")
    spec = folder / "spec.toml"
    spec.write_text(f'[dataset]\ninputs = ["meshes/*"]\nwidth = {size}\nheight = {size}\naov = ["depth", "id"]\n'
                    f'[views]\nkind = "orbit"\ncount = {views // 2}\nelevation = [15.0, 40.0]\n')
    return spec


def main():
    parser = argparse.ArgumentParser(prog="python -m bench.dataset", description=__doc__.split("\n")[0])
    parser.add_argument("--size", type=int, default=256)
    parser.add_argument("--views", type=int, default=48, help="views per mesh (default 48)")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--shapes", default=f"{cores()}x1,1x{cores()}", help="workers x threads, comma-separated")
    args = parser.parse_args()
    import distributed

    with tempfile.TemporaryDirectory() as scratch:
        folder = pathlib.Path(scratch)
        spec = write_spec(folder, args.size, args.views)
        images = 4 * args.views
        dataset.render(spec, folder / "warm", client="single-process")  # compile, and warm the file cache
        shapes = [tuple(int(n) for n in shape.split("x")) for shape in args.shapes.split(",")]
        rates = {"one process": []} | {f"LocalCluster {w}x{t}": [] for w, t in shapes}
        cpu = {name: [] for name in rates}  # ms of CPU per image: this process (and the cluster's scheduler
        # thread, which runs in it) plus the workers'
        started, stops = {}, {}
        for workers, threads in shapes:  # one cluster at a time, its rounds alternating with one process's
            name = f"LocalCluster {workers}x{threads}"
            start = time.perf_counter()
            cluster = distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                               host="127.0.0.1", dashboard_address=None,
                                               scheduler_kwargs={"dashboard": False,
                                                                 "dashboard_address": "127.0.0.1:0"})
            client = distributed.Client(cluster)
            up = time.perf_counter() - start
            # the first tasks import raster in each worker and load its compiled kernels
            first = dataset.render(spec, folder / "warm", client, threads_per_worker=threads, overwrite=True)
            started[workers, threads] = (up, images / first.elapsed)
            for _ in range(args.rounds):
                before = time.process_time()
                summary = dataset.render(spec, folder / "out", client="single-process", overwrite=True)
                rates["one process"].append(images / summary.elapsed)
                cpu["one process"].append((time.process_time() - before) * 1000 / images)
                before, workers_before = time.process_time(), sum(client.run(time.process_time).values())
                summary = dataset.render(spec, folder / "out", client, threads_per_worker=threads, overwrite=True)
                rates[name].append(images / summary.elapsed)
                spent = time.process_time() - before + sum(client.run(time.process_time).values()) - workers_before
                cpu[name].append(spent * 1000 / images)
            start = time.perf_counter()
            client.close()
            cluster.close()
            stops[workers, threads] = time.perf_counter() - start
    baseline = statistics.median(rates["one process"])
    print(f"{images} images of {args.size}x{args.size} with depth and ids per round, {args.rounds} rounds "
          f"(median images/s; {cores()} cores)")
    print("| run | images/s | against one process | CPU ms per image |")
    print("|---|---|---|---|")
    for name, values in rates.items():
        median = statistics.median(values)
        print(f"| {name} | {median:.1f} | {median / baseline:.2f}x | {statistics.median(cpu[name]):.1f} |")
    for shape in shapes:
        up, first = started[shape]
        print(f"LocalCluster {shape[0]}x{shape[1]}: start {up:.1f} s, first run {first:.1f} images/s (workers "
              f"import raster and load its kernels), stop {stops[shape]:.1f} s")


if __name__ == "__main__":
    main()
