"""raster dataset: the same files and index whatever runs them (one process, a LocalCluster, a `dask scheduler`
with two `dask worker` processes), a worker killed mid-run, an interrupted client resuming, a bad input among
good ones, the index's cameras against the pixels, and bad specs. Every server is started here on 127.0.0.1
and stopped; no dashboard is served."""

import json
import os
import pathlib
import signal
import socket
import subprocess
import sys
import threading
import time

import imageio.v3 as iio
import numpy as np
import pytest
import trimesh

from commands import descendants, running, wait_until
from compare import assert_same_tree, tree
from raster import dataset
from raster.cli import main
from raster.dataset import work
from raster.dataset.index import COLUMNS
from scenes import BOX_EXTENTS, BOX_ROTATION, MTL, write_box_obj
from scenes import dataset_spec as bad_spec  # the error tests' specs: a box and the spec's text

distributed = pytest.importorskip("distributed")

SPEC = """
[dataset]
inputs = ["meshes/*"]
width = 48
height = 40
aov = ["depth", "normal", "id"]
seed = 7

[views]
kind = "orbit"
count = {count}
elevation = {elevations}

[lighting]
key_azimuth = [-60.0, 60.0]
key_intensity = [0.6, 1.0]

[materials]
shininess = [8.0, 64.0]
per = "input"
"""


# every AOV and every format: what the client writes from the gathered rows must not depend on the runner
EVERY_OUTPUT = ('aov = ["depth", "normal", "id", "mask", "flow", "object_coordinates", "uv", "face"]\n'
                'formats = ["bop", "coco", "nerfstudio", "colmap", "nerf_synthetic"]')


def make_corpus(folder, count, elevations, every_output=False):
    meshes = folder / "meshes"
    meshes.mkdir(parents=True)
    write_box_obj(meshes / "box.obj")
    ball = trimesh.creation.icosphere(subdivisions=2)
    ball.apply_scale((1.0, 0.7, 1.2))
    ball.export(meshes / "ball.ply")
    pair = trimesh.Scene()
    pair.add_geometry(trimesh.creation.box(extents=(2.0, 0.3, 2.0)), node_name="base", geom_name="base",
                      transform=trimesh.transformations.translation_matrix((0.0, -0.6, 0.0)))
    pair.add_geometry(trimesh.creation.torus(0.7, 0.2), node_name="ring", geom_name="ring")
    pair.export(meshes / "pair.glb")
    spec = folder / "spec.toml"
    text = SPEC.format(count=count, elevations=list(elevations))
    spec.write_text(text.replace('aov = ["depth", "normal", "id"]', EVERY_OUTPUT) if every_output else text)
    return spec


def run_cli(*argv, timeout=300, **options):
    """`raster dataset ...` in a process of its own: (exit status, stderr)."""
    command = [sys.executable, "-m", "raster", "dataset", *map(str, argv)]
    done = subprocess.run(command, capture_output=True, text=True, timeout=timeout, **options)
    return done.returncode, done.stderr


@pytest.fixture(scope="module")
def corpus(tmp_path_factory):
    """A spec of three meshes (an OBJ with its MTL, a PLY, a two-part GLB) x 8 views, and its single-process
    render (the reference every other run must equal byte for byte)."""
    folder = tmp_path_factory.mktemp("corpus")
    spec = make_corpus(folder, 4, (10.0, 45.0))
    reference = folder / "reference"
    summary = dataset.render(spec, reference, client="single-process")
    assert summary.rendered == 24 and not summary.failures
    return spec, reference


@pytest.fixture(scope="module")
def full_corpus(tmp_path_factory):
    """The corpus with every AOV and every format, and its single-process render."""
    folder = tmp_path_factory.mktemp("full")
    spec = make_corpus(folder, 4, (10.0, 45.0), every_output=True)
    reference = folder / "reference"
    summary = dataset.render(spec, reference, client="single-process")
    assert summary.rendered == 24 and not summary.failures
    for written in ("bop/train_pbr/000000/scene_gt.json", "coco/annotations.json", "box/transforms.json",
                    "box/colmap/sparse/0/points3D.txt", "box/nerf_synthetic/transforms_test.json",
                    "box/0003.uv.npy", "box/0003.flow_backward.npy"):
        assert (reference / written).is_file(), written
    return spec, reference


@pytest.fixture(scope="module")
def long_corpus(tmp_path_factory):
    """The same meshes x 48 views: a run long enough to kill a worker or interrupt the client in."""
    folder = tmp_path_factory.mktemp("long")
    spec = make_corpus(folder, 16, (0.0, 30.0, 60.0))
    reference = folder / "reference"
    dataset.render(spec, reference, client="single-process")
    return spec, reference


class DaskProcesses:
    """A `dask scheduler` and `dask worker` processes (no nanny: a worker's pid is the process's), all on
    127.0.0.1 with their HTTP endpoints on loopback and no dashboard."""

    def __init__(self, folder, workers=2):
        self.folder = folder
        folder.mkdir(parents=True, exist_ok=True)
        self.logs = []
        scheduler_file = folder / "scheduler.json"
        environment = dict(os.environ, NUMBA_NUM_THREADS="1")
        self.scheduler = self._start(["scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                                      "--dashboard-address", "127.0.0.1:0", "--scheduler-file",
                                      str(scheduler_file)], environment, "scheduler")
        deadline = time.monotonic() + 60
        while not scheduler_file.exists() or not scheduler_file.read_text().strip():
            assert self.scheduler.poll() is None, self.log("scheduler")
            assert time.monotonic() < deadline, "the scheduler did not start"
            time.sleep(0.1)
        time.sleep(0.2)
        self.address = json.loads(scheduler_file.read_text())["address"]
        self.workers = [self._start(["worker", self.address, "--nthreads", "1", "--no-nanny", "--no-dashboard",
                                     "--dashboard-address", "127.0.0.1:0", "--host", "127.0.0.1", "--name",
                                     f"w{i}"], environment, f"w{i}") for i in range(workers)]
        with distributed.Client(self.address, timeout=60) as client:
            client.wait_for_workers(workers, timeout=120)

    def _start(self, argv, environment, name):
        log = open(self.folder / f"{name}.log", "w")
        self.logs.append(log)
        return subprocess.Popen([sys.executable, "-m", "dask", *argv], stdout=log, stderr=subprocess.STDOUT,
                                env=environment, cwd=self.folder)

    def log(self, name):
        return (self.folder / f"{name}.log").read_text()

    def stop(self):
        for process in self.workers + [self.scheduler]:
            if process.poll() is None:
                process.terminate()
        for process in self.workers + [self.scheduler]:
            try:
                process.wait(timeout=20)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()
        for log in self.logs:
            log.close()


@pytest.fixture(scope="module")
def dask_processes(tmp_path_factory):
    processes = DaskProcesses(tmp_path_factory.mktemp("dask"))
    yield processes
    processes.stop()


# ---------------------------------------------------------------- what a run writes

def test_a_run_writes_every_view_its_aovs_and_an_index_row_with_its_camera(corpus):
    spec, reference = corpus
    frame = dataset.load_index(reference)
    assert list(frame.columns) == list(COLUMNS)
    assert len(frame) == 24
    assert sorted(set(frame["name"])) == ["ball", "box", "pair"]
    assert (frame.groupby("name")["view"].apply(sorted) == [list(range(8))] * 3).all()
    for row in frame.itertuples():
        for column in ("image", "depth", "depth_preview", "normal", "id"):
            assert (reference / getattr(row, column)).is_file()
        assert getattr(row, "image") == f"{row.name}/{row.view:04d}.png"
        assert row.K.shape == (3, 3) and row.world_from_camera.shape == (4, 4)
        assert (row.width, row.height, row.seed) == (48, 40, 7) and 0 < row.near < row.far
        ids = np.load(reference / row.id)
        assert set(np.unique(ids)) - {-1} <= set(row.object_names) and (ids >= 0).mean() > 0.1
    pair = frame[frame["name"] == "pair"].iloc[0]
    assert sorted(pair.object_names.items()) in ([(0, "base"), (1, "ring")], [(0, "ring"), (1, "base")])
    # The index.jsonl holds the same rows as the parquet file
    lines = [json.loads(line) for line in (reference / "index.jsonl").read_text().splitlines()]
    assert [(r["input"], r["view"]) for r in lines] == list(zip(frame["input"], frame["view"]))
    assert all(np.array_equal(r["world_from_camera"], m) for r, m in zip(lines, frame["world_from_camera"]))
    assert (reference / "failures.jsonl").read_text() == ""
    # The views differ: eight cameras, and lights drawn for each image
    colours = {(reference / r).read_bytes() for r in frame[frame["name"] == "ball"]["image"]}
    assert len(colours) == 8


@pytest.mark.slow  # real Dask processes
def test_a_local_cluster_run_writes_the_same_bytes_as_one_process(full_corpus, tmp_path, capsys):
    spec, reference = full_corpus  # the formats too, written by the client from the rows it gathered
    out = tmp_path / "out"
    status = main(["dataset", str(spec), "-o", str(out), "--workers", "2", "--threads-per-worker", "1",
                   "--chunk", "3", "--no-dashboard"])
    err = capsys.readouterr().err
    assert status == 0, err
    assert "rendered 24 images" in err and "2 workers x 1 thread" in err
    assert_same_tree(out, reference)


@pytest.mark.slow  # real Dask processes
def test_a_dask_scheduler_and_two_workers_write_the_same_bytes_shipped_or_gathered_or_not(
        full_corpus, dask_processes, tmp_path):
    spec, reference = full_corpus  # every AOV and format, the workers' files sent back whole or not
    status, err = run_cli(spec, "-o", tmp_path / "shared", "--scheduler", dask_processes.address, "--chunk", "2")
    assert status == 0, err
    assert "2 workers of tcp://127.0.0.1" in err
    assert_same_tree(tmp_path / "shared", reference)
    status, err = run_cli(spec, "-o", tmp_path / "gathered", "--scheduler", dask_processes.address,
                          "--ship-inputs", "--gather")
    assert status == 0, err
    assert_same_tree(tmp_path / "gathered", reference)


@pytest.mark.slow  # real Dask processes
def test_a_bad_input_among_good_ones_is_recorded_in_failures_and_the_rest_complete(corpus, dask_processes,
                                                                                 tmp_path):
    spec, reference = corpus
    folder = spec.parent
    (folder / "broken").mkdir(exist_ok=True)
    (folder / "broken" / "bad.ply").write_bytes(b"ply\nformat nonsense\n\x00\x01\x02")
    bad_spec = folder / "with_bad.toml"
    bad_spec.write_text(spec.read_text().replace('inputs = ["meshes/*"]', 'inputs = ["meshes/*", "broken/*.ply"]'))
    status, err = run_cli(bad_spec, "-o", tmp_path / "out", "--scheduler", dask_processes.address)
    assert status == 1, err
    (failure,) = [json.loads(line) for line in (tmp_path / "out" / "failures.jsonl").read_text().splitlines()]
    assert failure["input"] == "broken/bad.ply" and failure["views"] == list(range(8))
    assert "bad.ply" in failure["error"] and "cannot read" in failure["error"]
    assert "broken/bad.ply" in err and "1 input failed (8 images" in err
    frame = dataset.load_index(tmp_path / "out")
    assert len(frame) == 24 and "bad" not in set(frame["name"])
    for name in ("ball", "box", "pair"):
        for path in (reference / name).iterdir():
            assert (tmp_path / "out" / name / path.name).read_bytes() == path.read_bytes()


def test_a_job_too_small_for_a_cluster_runs_in_this_process_and_says_so(corpus, tmp_path, capsys, monkeypatch):
    """Without --workers, a job under SMALL_JOB_PIXELS does not start the default LocalCluster (its workers'
    start-up would cost more than the job): it renders here, says so and names the flag that forces one,
    and its files are the reference's byte for byte."""
    from raster.dataset import run

    spec, reference = corpus
    started = []
    monkeypatch.setattr(run, "_connected", lambda *args: started.append(args))  # a cluster would fail here
    assert main(["dataset", str(spec), "-o", str(tmp_path / "out")]) == 0
    err = capsys.readouterr().err
    assert "24 images of 48 x 40 is too small a job to repay starting a cluster" in err and "--workers N" in err
    assert started == []
    assert_same_tree(tmp_path / "out", reference)
    # a job at the limit's size starts the cluster
    monkeypatch.setattr(run, "SMALL_JOB_PIXELS", 24 * 48 * 40)
    with pytest.raises(TypeError):  # the stand-in above is no context manager: the cluster path was taken
        dataset.render(spec, tmp_path / "again", overwrite=True)
    assert len(started) == 1


# ---------------------------------------------------------------- losing a worker, interrupting the client

@pytest.mark.slow  # real Dask processes
def test_a_worker_killed_mid_run_loses_nothing_and_duplicates_nothing(long_corpus, tmp_path):
    spec, reference = long_corpus
    processes = DaskProcesses(tmp_path / "dask")
    try:
        out = tmp_path / "out"
        with distributed.Client(processes.address, timeout=60) as client:
            pids = client.run(os.getpid)  # worker address -> its process
            outcome = {}
            runner = threading.Thread(target=lambda: outcome.update(
                summary=dataset.render(spec, out, client, chunk=2)))
            runner.start()
            deadline = time.monotonic() + 120
            victim = None
            while victim is None and time.monotonic() < deadline:
                busy = [address for address, keys in client.processing().items() if len(keys) >= 2]
                if busy and out.exists() and list(out.glob("*/*.json")):
                    victim = busy[0]
                time.sleep(0.01)
            assert victim is not None, "no worker was ever busy with tasks to lose"
            os.kill(pids[victim], signal.SIGKILL)
            done_at_kill = len(list(out.glob("*/*.json")))
            runner.join(timeout=300)
            assert not runner.is_alive()
        assert done_at_kill < 144, "the run was over before the worker was killed"
        summary = outcome["summary"]
        assert summary.rendered == 144 and not summary.failures
        assert_same_tree(out, reference)  # every image whole and identical, no half-written file left
        assert len(dataset.load_index(out)) == 144
    finally:
        processes.stop()


@pytest.mark.slow  # real Dask processes
def test_an_interrupted_run_resumes_where_it_stopped_and_ends_identical(long_corpus, tmp_path):
    spec, reference = long_corpus
    out = tmp_path / "out"
    command = [sys.executable, "-m", "raster", "dataset", str(spec), "-o", str(out), "--workers", "2",
               "--chunk", "1", "--no-dashboard"]
    process = subprocess.Popen(command, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while not list(out.glob("*/*.json")):
        assert process.poll() is None and time.monotonic() < deadline, process.stderr.read()
        time.sleep(0.01)
    process.send_signal(signal.SIGINT)
    err = process.communicate(timeout=60)[1]
    assert process.returncode == 130, err
    assert "interrupted" in err and "rerun the same command to resume" in err
    finished = len(list(out.glob("*/*.json")))
    assert 0 < finished < 144
    status, err = run_cli(*command[4:])
    assert status == 0, err
    skipped = int(err.split("skipped ")[1].split()[0])
    assert skipped >= finished and f"rendered {144 - skipped} images" in err
    assert_same_tree(out, reference)


@pytest.mark.slow  # real Dask processes
@pytest.mark.skipif(not os.path.isdir("/proc/self"), reason="reads processes from /proc (Linux)")
def test_killing_the_client_ends_its_local_cluster_and_the_rerun_completes(long_corpus, tmp_path):
    spec, reference = long_corpus
    out = tmp_path / "out"
    process = subprocess.Popen([sys.executable, "-m", "raster", "dataset", str(spec), "-o", str(out), "--workers",
                                "2", "--chunk", "1", "--no-dashboard"], stderr=subprocess.DEVNULL)
    try:
        assert wait_until(lambda: list(out.glob("*/*.json")), 300)
        cluster = [pid for pid in descendants(process.pid) if running(pid)]
        assert len(cluster) >= 2  # the workers (and their nannies)
        process.kill()
        process.wait()
        assert wait_until(lambda: not any(running(pid) for pid in cluster), 30), \
            [pid for pid in cluster if running(pid)]
    finally:
        process.kill()
        process.wait()
    status, err = run_cli(spec, "-o", out, "--single-process")  # removes what the killed workers left
    assert status == 0, err
    assert_same_tree(out, reference)


@pytest.mark.slow  # real Dask processes
def test_a_scheduler_killed_mid_run_is_said_once_its_views_listed_and_a_rerun_resumes(long_corpus, tmp_path):
    spec, reference = long_corpus
    processes = DaskProcesses(tmp_path / "dask", workers=1)
    out = tmp_path / "out"
    try:
        process = subprocess.Popen([sys.executable, "-m", "raster", "dataset", str(spec), "-o", str(out),
                                    "--scheduler", processes.address, "--chunk", "1"], stderr=subprocess.PIPE,
                                   text=True)
        deadline = time.monotonic() + 120
        while not list(out.glob("*/*.json")):
            assert process.poll() is None and time.monotonic() < deadline, process.stderr.read()
            time.sleep(0.01)
        processes.scheduler.send_signal(signal.SIGKILL)
        err = process.communicate(timeout=120)[1]
    finally:
        processes.stop()
    assert process.returncode == 3, err
    lines = err.strip().splitlines()
    assert sum("lost the Dask scheduler at tcp://127.0.0.1:" in line for line in lines) == 1, err
    assert "Traceback" not in err and "Cancelled" not in err and len(lines) <= 4, err
    assert "rerun the same command to resume" in err
    listed = [json.loads(line) for line in (out / "failures.jsonl").read_text().splitlines()]
    assert listed and all(record["error"].startswith("not rendered: lost the Dask scheduler") for record in listed)
    frame = dataset.load_index(out)
    indexed = set(zip(frame["input"], frame["view"]))
    missing = {(record["input"], view) for record in listed for view in record["views"]}
    assert not indexed & missing and len(indexed) + len(missing) == 144  # each view indexed or listed, once
    assert all((out / path).is_file() for path in frame["image"])
    status, err = run_cli(spec, "-o", out, "--single-process")
    assert status == 0, err
    assert f"skipped {len(indexed)} complete" in err and f"rendered {len(missing)} images" in err
    assert_same_tree(out, reference)


# ---------------------------------------------------------------- resuming, the tasks on their own

@pytest.mark.slow  # 24 views rendered four times over: 3-4 s
def test_a_rerun_skips_complete_views_redoes_missing_files_and_a_changed_spec(corpus, tmp_path):
    spec, reference = corpus
    out = tmp_path / "out"
    assert dataset.render(spec, out, client="single-process").rendered == 24
    (out / "ball" / "0003.depth.npy").unlink()
    summary = dataset.render(spec, out, client="single-process")
    assert (summary.rendered, summary.skipped) == (1, 23)
    assert_same_tree(out, reference)
    assert dataset.render(spec, out, client="single-process", overwrite=True).rendered == 24
    changed = spec.parent / "seed8.toml"
    changed.write_text(spec.read_text().replace("seed = 7", "seed = 8"))
    assert dataset.render(changed, out, client="single-process").rendered == 24
    assert set(dataset.load_index(out)["seed"]) == {8}


def test_a_task_renders_from_shipped_bytes_and_gathers_its_files_without_touching_disk(corpus, tmp_path):
    spec, reference = corpus
    copy = tmp_path / "copy"
    copy.mkdir()
    for name in ("box.obj", "red.mtl"):
        (copy / name).write_bytes((spec.parent / "meshes" / name).read_bytes())
    shipped = work.ship(str(copy / "box.obj"))
    assert [name for name, _ in shipped.files] == ["box.obj", "red.mtl"]
    for name in ("box.obj", "red.mtl"):
        (copy / name).unlink()  # the worker has only the bytes
    recipe = dataset.read_spec(spec)
    (source,) = [s for s in recipe.inputs if s.name == "box"]
    result = work.render_unit(work.Unit(source, (2, 5), recipe.recipe, None), shipped)
    assert result.error is None and [row["view"] for row in result.rows] == [2, 5]
    assert not list(copy.iterdir())
    for relative, data in result.files.items():
        assert (reference / relative).read_bytes() == data, relative
    assert len(result.files) == 2 * 6



def triangle_gltf(images):
    """A .gltf of one textured triangle reading tri.bin, with `images` (dicts) as its images."""
    return json.dumps({
        "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "material": 0}]}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                       "min": [0, 0, 0], "max": [1, 1, 0]},
                      {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36},
                        {"buffer": 0, "byteOffset": 36, "byteLength": 24}],
        "buffers": [{"uri": "tri.bin", "byteLength": 60}],
        "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}],
        "textures": [{"source": i} for i in range(len(images))], "images": images})


def shipped_names(path):
    return [name for name, _ in work.ship(str(path)).files]


def test_ship_inputs_sends_exactly_the_files_the_loader_reads_and_nothing_it_refuses(tmp_path):
    import imageio.v3 as iio
    import warnings

    import raster

    secret = tmp_path / "private" / "secret.txt"
    secret.parent.mkdir()
    secret.write_text("the owner's secret")
    model = tmp_path / "data" / "model"
    model.mkdir(parents=True)
    (model / "tri.bin").write_bytes(np.array([0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 1], np.float32).tobytes())
    red, blue = np.full((2, 2, 3), (255, 0, 0), np.uint8), np.full((2, 2, 3), (0, 0, 255), np.uint8)
    (model / "tex.png").write_bytes(iio.imwrite("<bytes>", red, extension=".png"))
    os.symlink(secret, model / "link.png")
    # glTF: its buffer and an image in its folder are read; a uri climbing out, an absolute one, a link
    # leading out and a data uri are not files it reads
    (model / "scene.gltf").write_text(triangle_gltf([{"uri": "tex.png"}, {"uri": "../../private/secret.txt"},
                                                     {"uri": str(secret)}, {"uri": "link.png"},
                                                     {"uri": "data:image/png;base64,AAAA"}]))
    assert shipped_names(model / "scene.gltf") == ["scene.gltf", "tri.bin", "tex.png"]
    assert all(b"the owner's secret" not in data for _, data in work.ship(str(model / "scene.gltf")).files)
    # a GLB's uris likewise (its embedded buffer is no file)
    import assets

    assets.write_glb(model / "embedded.glb", [dict(positions=assets.TETRA, indices=assets.TETRA_FACES)],
                     [{"mesh": 0}], [0], extra={"images": [{"uri": "../../private/secret.txt"}, {"uri": "tex.png"}]})
    assert shipped_names(model / "embedded.glb") == ["embedded.glb", "tex.png"]
    # OBJ: an absolute mtllib outside the folder reads nothing (trimesh would take a red.mtl beside the OBJ)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (elsewhere / "red.mtl").write_text(MTL)
    vertices = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n"
    (model / "absolute.obj").write_text(f"mtllib {elsewhere / 'red.mtl'}\nusemtl red\n{vertices}f 1/1 2/2 3/3\n")
    (model / "climbs.obj").write_text(f"mtllib ../../elsewhere/red.mtl\nusemtl red\n{vertices}f 1/1 2/2 3/3\n")
    assert shipped_names(model / "absolute.obj") == ["absolute.obj"]
    assert shipped_names(model / "climbs.obj") == ["climbs.obj"]
    # an MTL in a subfolder: its map_Kd is found from the OBJ's folder, as trimesh's resolver finds it, not
    # from the MTL's (a decoy there); a map_Kd that climbs out is not read
    (model / "mats" / "tex").mkdir(parents=True)
    (model / "tex" / "wood.png").parent.mkdir()
    (model / "tex" / "wood.png").write_bytes(iio.imwrite("<bytes>", red, extension=".png"))
    (model / "mats" / "tex" / "wood.png").write_bytes(iio.imwrite("<bytes>", blue, extension=".png"))
    (model / "mats" / "m.mtl").write_text("newmtl wood\nKd 1 1 1\nmap_Kd tex/wood.png\n"
                                          "newmtl stolen\nmap_Kd ../../private/secret.txt\n")
    (model / "wood.obj").write_text(f"mtllib mats/m.mtl\nusemtl wood\n{vertices}f 1/1 2/2 3/3\n")
    assert shipped_names(model / "wood.obj") == ["wood.obj", os.path.join("mats", "m.mtl"),
                                                 os.path.join("tex", "wood.png")]
    # the shipped files alone load as the originals do: the red texture, not the decoy
    copy = tmp_path / "copy"
    for relative, data in work.ship(str(model / "wood.obj")).files:
        (copy / relative).parent.mkdir(parents=True, exist_ok=True)
        (copy / relative).write_bytes(data)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for path in (model / "wood.obj", copy / "wood.obj"):
            (part,) = raster.load_asset(path)
            assert part.material.diffuse_texture.image[0, 0].tolist() == [255, 0, 0, 255], path
    # a scene file's own paths are joined to its folder, and what its meshes read is found by their rules
    (tmp_path / "data" / "scene.toml").write_text('[[objects]]\nmesh = "model/wood.obj"\n'
                                                  '[[objects]]\nmesh = { path = "model/climbs.obj" }\n'
                                                  '[objects.material]\ndiffuse_texture = "model/tex.png"\n')
    assert shipped_names(tmp_path / "data" / "scene.toml") == [
        "scene.toml", os.path.join("model", "wood.obj"), os.path.join("model", "climbs.obj"),
        os.path.join("model", "tex.png"), os.path.join("model", "mats", "m.mtl"),
        os.path.join("model", "tex", "wood.png")]

# ---------------------------------------------------------------- the cameras in the index

def test_a_vertex_projected_with_the_rows_K_and_pose_lands_where_the_render_draws_it(corpus):
    spec, reference = corpus
    frame = dataset.load_index(reference)
    half = np.array(BOX_EXTENTS) / 2.0
    opencv_from_opengl = np.diag([1.0, -1.0, -1.0, 1.0])
    rows = frame[frame["name"] == "box"]
    assert len(rows) == 8
    checked = 0
    for row in rows.itertuples():
        ids, depth = np.load(reference / row.id), np.load(reference / row.depth)
        # The corner all three of whose faces face the eye: inside the box's outline, drawn around it
        eye = BOX_ROTATION.T @ row.world_from_camera[:3, 3]  # in the box's own axes
        if not np.all(np.abs(eye) > half):
            continue
        corner = BOX_ROTATION @ (np.sign(eye) * half)
        camera_from_world = np.linalg.inv(row.world_from_camera @ opencv_from_opengl)
        x, y, z = camera_from_world[:3, :3] @ corner + camera_from_world[:3, 3]
        u, v, _ = row.K @ (np.array([x, y, z]) / z)
        column, line = int(round(u)), int(round(v))
        assert 0 <= column < row.width and 0 <= line < row.height
        assert ids[line, column] == 0, (row.view, u, v)
        pixel = z / row.K[0, 0]  # a pixel's width at the corner's depth
        assert abs(depth[line, column] - z) < 3 * pixel, (row.view, depth[line, column], z)
        # Every drawn pixel, back-projected along its ray by its depth, lies on the box
        lines, columns = np.nonzero(ids == 0)
        depths = depth[lines, columns].astype(np.float64)
        rays = np.linalg.inv(row.K) @ np.vstack([columns, lines, np.ones(len(depths))])
        world = (row.world_from_camera @ opencv_from_opengl @ np.vstack([rays * depths, np.ones(len(depths))]))[:3]
        in_box = (BOX_ROTATION.T @ world).T
        error = np.abs(np.abs(in_box / half).max(axis=1) - 1.0).max()
        assert error < 2e-3, (row.view, error)  # float32 depth: 1e-4 here; a tenth of a pixel off in K: 1e-2
        checked += 1
    assert checked >= 4


def test_pose_views_render_from_the_poses_given_in_either_convention(tmp_path):
    folder = tmp_path
    (folder / "meshes").mkdir()
    write_box_obj(folder / "meshes" / "box.obj")
    pose = np.eye(4)
    pose[:3, 3] = (0.3, 0.2, 4.0)
    turned = trimesh.transformations.rotation_matrix(np.radians(90), (0, 1, 0)) @ pose
    for convention, flip in (("opengl", np.eye(4)), ("opencv", np.diag([1.0, -1.0, -1.0, 1.0]))):
        given = [(p @ flip).tolist() for p in (pose, turned)]
        spec = folder / f"{convention}.toml"
        spec.write_text(f'[dataset]\ninputs = "meshes/box.obj"\nwidth = 32\nheight = 24\n'
                        f'[views]\nkind = "poses"\nconvention = "{convention}"\nposes = {json.dumps(given)}\n')
        dataset.render(spec, folder / convention, client="single-process")
        frame = dataset.load_index(folder / convention)
        assert len(frame) == 2
        for stored, expected in zip(frame["world_from_camera"], (pose, turned)):
            np.testing.assert_allclose(stored, expected, atol=1e-12)
    assert tree(folder / "opengl")["box/0001.png"] == tree(folder / "opencv")["box/0001.png"]


def test_up_z_renders_a_z_up_input_as_the_same_model_turned_y_up_is_rendered(tmp_path):
    # the views and the input's own key light turn with the up axis; the lighting table's are camera space
    cone = trimesh.creation.cone(0.5, 2.0)  # along +z, as CAD files stand
    (tmp_path / "z").mkdir(), (tmp_path / "y").mkdir()
    cone.export(tmp_path / "z" / "cone.stl")
    cone.apply_transform(trimesh.transformations.rotation_matrix(-np.pi / 2, [1, 0, 0]))  # +z to +y
    cone.export(tmp_path / "y" / "cone.stl")
    for folder, up in (("z", 'up = "z"\n'), ("y", "")):
        spec = tmp_path / f"{folder}.toml"
        spec.write_text(f'[dataset]\ninputs = "{folder}/cone.stl"\nwidth = 48\nheight = 40\n{up}'
                        f'[views]\ncount = 3\nelevation = [10.0, 50.0]\n')
        dataset.render(spec, tmp_path / f"out_{folder}", client="single-process")
    for k in range(6):
        z_up, y_up = (iio.imread(tmp_path / f"out_{f}" / "cone" / f"{k:04d}.png").astype(int) for f in "zy")
        assert np.abs(z_up - y_up).max() <= 1 and (z_up != y_up).any(axis=2).mean() < 0.002, k
    rows = dataset.load_index(tmp_path / "out_z")
    turned = np.array(rows["world_from_camera"][0])
    assert np.allclose(turned[:3, 1] @ (0.0, 0.0, 1.0), np.cos(np.radians(10.0)))  # the camera's up leans on +z


def test_a_gltf_input_is_written_srgb_as_raster_render_writes_it_unless_the_spec_says(tmp_path):
    import assets
    import reference

    (tmp_path / "in").mkdir()
    assets.write_three_meshes_glb(tmp_path / "in" / "three.glb")
    write_box_obj(tmp_path / "in" / "box.obj")
    images = {}
    for space in ("auto", "linear", "srgb"):
        spec = tmp_path / f"{space}.toml"
        spec.write_text(f'[dataset]\ninputs = "in/*"\nwidth = 40\nheight = 32\ncolor_space = "{space}"\n'
                        f'[views]\ncount = 1\n')
        dataset.render(spec, tmp_path / space, client="single-process")
        images[space] = {name: iio.imread(tmp_path / space / name / "0000.png").astype(float) for name in ("three", "box")}
    assert np.array_equal(images["auto"]["three"], images["srgb"]["three"])  # glTF materials: sRGB
    assert np.array_equal(images["auto"]["box"], images["linear"]["box"])  # the lecture's: linear
    for name in ("three", "box"):  # the same frame, encoded: within the 8-bit linear value's half level
        linear, srgb = images["linear"][name], images["srgb"][name]
        low = 255 * reference.srgb_encode(np.clip(linear - 0.5, 0, 255) / 255) - 1
        high = 255 * reference.srgb_encode(np.clip(linear + 0.5, 0, 255) / 255) + 1
        assert np.all((low <= srgb) & (srgb <= high)) and (srgb > linear + 20).any(), name


def test_inputs_with_the_same_file_name_get_folders_from_their_paths(tmp_path):
    for folder in ("chairs/a", "chairs/b", "other"):
        (tmp_path / folder).mkdir(parents=True)
    write_box_obj(tmp_path / "chairs" / "a" / "model.obj")
    write_box_obj(tmp_path / "chairs" / "b" / "model.obj")
    write_box_obj(tmp_path / "other" / "box.obj")
    spec = tmp_path / "spec.toml"
    spec.write_text('[dataset]\ninputs = ["chairs/**/*.obj", "other/*", "chairs/a/model.obj"]\n[views]\ncount = 1\n')
    inputs = dataset.read_spec(spec).inputs
    assert [(s.key, s.name) for s in inputs] == [("chairs/a/model.obj", "a/model"), ("chairs/b/model.obj", "b/model"),
                                                 ("other/box.obj", "box")]  # each once; red.mtl is no input
    dataset.render(spec, tmp_path / "out", client="single-process")
    assert sorted(dataset.load_index(tmp_path / "out")["image"]) == ["a/model/0000.png", "b/model/0000.png",
                                                                      "box/0000.png"]


# ---------------------------------------------------------------- bad specs, no scheduler, no Dask

def test_a_bad_spec_reports_every_error_with_its_key_before_anything_renders(tmp_path, capsys):
    spec = bad_spec(tmp_path, """
        [dataset]
        inputs = ["meshes/*.obj", "missing/*.glb"]
        width = 0
        colour = "red"
        aov = ["depth", "albedo"]
        [views]
        count = 0
        elevation = [15.0, 135.0]
        zoom = 2
        [lighting]
        key_intensity = [1.0, 0.5]
        [materials]
        glossy = true
        """)
    with pytest.raises(dataset.SpecError) as caught:
        dataset.read_spec(spec)
    errors = caught.value.errors
    expected = ["dataset.colour: unknown key; expected one of inputs, width, height, aov",
                "dataset.inputs[1]: 'missing/*.glb' matches no file", "dataset.width: must be a positive integer",
                "dataset.aov: must be a list of any of depth, normals (or normal), object_id (or id)", "views.zoom: unknown key",
                "views.count: must be a positive integer; got 0", "views.elevation: must be a number of degrees in",
                "lighting.key_intensity: low must be <= high", "materials.glossy: unknown key"]
    for text in expected:
        assert any(line.startswith(f"{spec}: {text}") for line in errors), (text, errors)
    assert len(errors) == len(expected), errors
    status = main(["dataset", str(spec), "-o", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert status == 2 and err.count("raster dataset: ") == len(expected)
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("text, error", [
    ("[dataset]\ninputs = []\n", "dataset.inputs: must be a glob or a non-empty list of globs"),
    ("[dataset]\ninputs = 'meshes/*.obj'\n[views]\ncount = -3\n", "views.count: must be a positive integer; got -3"),
    ("[dataset]\ninputs = 'meshes/*.obj'\n[views]\nkind = 'spiral'\n", "views.kind: must be one of 'orbit'"),
    ("[dataset]\ninputs = 'meshes/*.obj'\n[views]\nkind = 'poses'\nposes = [[[2, 0, 0, 0], [0, 1, 0, 0], "
     "[0, 0, 1, 0], [0, 0, 0, 1]]]\n", "views.poses[0]: must be a rigid transform"),
    ("[dataset]\ninputs = 'meshes/*.obj'\n[views]\nkind = 'random'\nelevation = 30\n",
     "views.elevation: must be [low, high]"),
    ("[dataset]\ninputs = 'meshes/*.obj'\nseed = -1\n", "dataset.seed: must be an integer >= 0"),
    ("[dataset]\ninputs = 'meshes/*.obj'\nup = 'w'\n", "dataset.up: must be one of 'y', 'z', 'x', '-y', '-z', '-x'"),
    ("[dataset]\ninputs = 'meshes/*.obj'\ncolor_space = 'rgb'\n", "dataset.color_space: must be one of 'auto', "
                                                                  "'linear', 'srgb'"),
    ("[dataset]\ninputs = 'meshes/*.obj'\ncolor_space = ['srgb']\n", "dataset.color_space: must be one of"),
    ("[views]\ncount = 2\n", "needs a [dataset] table"),
    ("[dataset\n", "line 1, column 9: TOML syntax error"),
])
def test_each_kind_of_bad_value_is_named(tmp_path, text, error):
    with pytest.raises(dataset.SpecError, match=None) as caught:
        dataset.read_spec(bad_spec(tmp_path, text))
    assert any(error in line for line in caught.value.errors), caught.value.errors


@pytest.mark.slow  # a Dask client waits out its 2 s timeout, twice
def test_a_scheduler_that_does_not_answer_is_a_clear_error_within_the_timeout(tmp_path, capsys):
    spec = bad_spec(tmp_path, "[dataset]\ninputs = 'meshes/*.obj'\n[views]\ncount = 1\n")
    silent = socket.socket()
    silent.bind(("127.0.0.1", 0))
    silent.listen()  # accepts connections and never says a word
    closed = socket.socket()
    closed.bind(("127.0.0.1", 0))  # bound, not listening: connections are refused
    try:
        for sock in (silent, closed):
            address = f"tcp://127.0.0.1:{sock.getsockname()[1]}"
            start = time.monotonic()
            status = main(["dataset", str(spec), "-o", str(tmp_path / "out"), "--scheduler", address,
                           "--timeout", "2"])
            elapsed = time.monotonic() - start
            err = capsys.readouterr().err
            assert status == 2, err
            assert f"raster dataset: cannot reach the Dask scheduler at {address} within 2 s" in err
            assert elapsed < 30, elapsed
    finally:
        silent.close()
        closed.close()
    assert not list((tmp_path / "out").glob("*/*.png"))


@pytest.mark.slow  # two raster dataset processes
def test_without_dask_the_command_says_which_extra_to_install(tmp_path):
    spec = bad_spec(tmp_path, "[dataset]\ninputs = 'meshes/*.obj'\n[views]\ncount = 1\n")
    program = ("import sys; sys.modules['distributed'] = None; from raster.cli import main; "
               f"sys.exit(main(['dataset', {str(spec)!r}, '--workers', '2', '-o', {str(tmp_path / 'out')!r}]))")
    done = subprocess.run([sys.executable, "-c", program], capture_output=True, text=True, timeout=120)
    assert done.returncode == 2, done.stderr
    assert 'Dask distributed, which is not installed here: pip install "raster[cluster]"' in done.stderr
    # one process needs no Dask: asked for, or chosen for a job too small to repay a cluster
    for option, said in (("'--single-process', ", ""), ("", "too small a job to repay starting a cluster")):
        out = tmp_path / f"out{len(option)}"
        run = program.replace("'--workers', '2', ", option).replace(repr(str(tmp_path / "out")), repr(str(out)))
        done = subprocess.run([sys.executable, "-c", run], capture_output=True, text=True, timeout=120)
        assert done.returncode == 0 and said in done.stderr, done.stderr
        assert (out / "box" / "0000.png").is_file()


@pytest.mark.parametrize("argv, reason", [
    (["--workers", "0"], "--workers: expected an integer from 1 to"),
    (["--workers", "100000"], "--workers: expected an integer from 1 to"),
    (["--threads-per-worker", "4096"], "--threads-per-worker: expected an integer from 1 to 1,024; got '4096'"),
    (["--chunk", "0"], "--chunk: expected an integer from 1 to 100,000; got '0'"),
    (["--chunk", "9" * 30], "--chunk: expected an integer from 1 to 100,000"),
    (["--timeout", "inf"], "--timeout: expected a number above 0 and at most 86400; got 'inf'"),
    (["--timeout", "nan"], "--timeout: expected a number above 0"),
    (["--timeout", "0"], "--timeout: expected a number above 0"),
])
def test_numeric_options_out_of_range_are_usage_errors(tmp_path, capsys, argv, reason):
    spec = bad_spec(tmp_path, "[dataset]\ninputs = 'meshes/*.obj'\n[views]\ncount = 1\n")
    assert main(["dataset", str(spec), "-o", str(tmp_path / "out"), *argv]) == 2
    err = capsys.readouterr().err
    assert reason in err and len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "out").exists()


def test_an_output_that_is_a_file_or_bad_options_are_refused_before_anything_renders(tmp_path, capsys):
    spec = bad_spec(tmp_path, "[dataset]\ninputs = 'meshes/*.obj'\n[views]\ncount = 1\n")
    (tmp_path / "taken").write_text("")
    assert main(["dataset", str(spec), "-o", str(tmp_path / "taken"), "--single-process"]) == 2
    assert "cannot make the output folder" in capsys.readouterr().err
    assert main(["dataset", str(spec), "-o", str(tmp_path / "out"), "--single-process", "--workers", "2"]) == 2
    assert "--single-process renders here, without workers: drop --workers" in capsys.readouterr().err
    with pytest.raises(dataset.DatasetError, match="chunk must be a positive integer; got 0"):
        dataset.render(spec, tmp_path / "out", client="single-process", chunk=0)
    assert not list(tmp_path.glob("out/*/*.png"))


# ---------------------------------------------------------------- nothing written outside OUT

def files_under(folder):
    return {p for p in pathlib.Path(folder).rglob("*") if p.is_file()}


def test_clashing_inputs_above_the_spec_get_folders_inside_out(tmp_path):
    spec_folder = tmp_path / "spec"
    for folder in ("elsewhere", "spec/b", "spec/c"):
        (tmp_path / folder).mkdir(parents=True)
    write_box_obj(tmp_path / "elsewhere" / "model.obj")
    write_box_obj(tmp_path / "spec" / "b" / "model.obj")
    # model.obj, model.ply and model.obj.ply: the stems clash, then "model.obj" twice
    write_box_obj(tmp_path / "spec" / "c" / "model.obj")
    trimesh.creation.box().export(tmp_path / "spec" / "c" / "model.ply")
    trimesh.creation.box().export(tmp_path / "spec" / "c" / "model.obj.ply")
    (tmp_path / "spec" / "c" / "index.jsonl.ply").write_bytes((tmp_path / "spec" / "c" / "model.ply").read_bytes())
    spec = spec_folder / "spec.toml"
    spec.write_text('[dataset]\ninputs = ["../elsewhere/model.obj", "b/model.obj", "c/*"]\nwidth = 16\nheight = 16\n'
                    '[views]\ncount = 1\n')
    inputs = dataset.read_spec(spec).inputs
    names = [s.name for s in inputs]
    assert len(set(names)) == len(names) == 6
    assert all(".." not in name.split("/") and not name.startswith("/") for name in names), names
    assert names[:2] == ["elsewhere/model", "spec/b/model"]
    assert "index.jsonl" not in names  # OUT's own index file
    before = files_under(tmp_path)
    out = tmp_path / "out"
    summary = dataset.render(spec, out, client="single-process")
    assert summary.rendered == 6 and not summary.failures
    new = files_under(tmp_path) - before
    assert new and all(out in p.parents for p in new), sorted(map(str, new - files_under(out)))
    assert len(dataset.load_index(out)) == 6 and (out / "index.jsonl").is_file()


def test_a_link_in_out_to_elsewhere_is_refused_before_anything_is_written(tmp_path, capsys):
    spec = bad_spec(tmp_path, "[dataset]\ninputs = 'meshes/*.obj'\nwidth = 16\nheight = 16\n[views]\ncount = 2\n")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    out = tmp_path / "out"
    out.mkdir()
    (out / "box").symlink_to(elsewhere)
    with pytest.raises(dataset.DatasetError, match=r"refusing to write .*out/box/view: its folder resolves to "
                                                  r".*elsewhere, outside"):
        dataset.render(spec, out, client="single-process")
    assert not list(elsewhere.iterdir())
    assert main(["dataset", str(spec), "-o", str(out), "--single-process"]) == 2
    assert "outside" in capsys.readouterr().err
    # a folder deeper down linked out, and a link up out of OUT
    (out / "box").unlink()
    (out / "box").mkdir()
    (out / "nested").symlink_to(tmp_path)
    from raster.dataset import paths

    assert paths.inside(str(out), "box/0000.png") == str(out / "box" / "0000.png")
    for relative in ("nested/elsewhere/0000.png", "../elsewhere/0000.png", "box/../../x.png"):
        with pytest.raises(dataset.DatasetError, match="outside"):
            paths.inside(str(out), relative)
    assert not list(elsewhere.iterdir())


# ---------------------------------------------------------------- one run per OUT

HOLD_LOCK = ("import sys; from raster.dataset import lock\n"
             "with lock.held(sys.argv[1]):\n    print('held', flush=True)\n    sys.stdin.read()\n")


def test_a_second_run_into_a_locked_out_is_refused_naming_the_holder(tmp_path, capsys):
    spec = bad_spec(tmp_path, "[dataset]\ninputs = 'meshes/*.obj'\nwidth = 16\nheight = 16\n[views]\ncount = 2\n")
    out = tmp_path / "out"
    out.mkdir()
    holder = subprocess.Popen([sys.executable, "-c", HOLD_LOCK, str(out)], stdin=subprocess.PIPE,
                              stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline() == "held\n"
        lock_file = out / ".raster-dataset.lock"
        record = json.loads(lock_file.read_text())
        assert record["pid"] == holder.pid and record["host"] == socket.gethostname()
        with pytest.raises(dataset.DatasetError) as caught:
            dataset.render(spec, out, client="single-process")
        message = str(caught.value)
        assert f"pid {holder.pid} on {socket.gethostname()}" in message and str(lock_file) in message
        assert main(["dataset", str(spec), "-o", str(out), "--single-process"]) == 2
        err = capsys.readouterr().err
        assert f"pid {holder.pid}" in err and "Traceback" not in err
        assert not list(out.glob("*/*")) and not (out / "index.jsonl").exists()
    finally:
        holder.communicate("")
    assert not (out / ".raster-dataset.lock").exists()  # released on the way out
    assert dataset.render(spec, out, client="single-process").rendered == 2
    assert not (out / ".raster-dataset.lock").exists()


def test_a_stale_lock_of_a_dead_process_here_is_broken_and_others_are_not(tmp_path, capsys):
    spec = bad_spec(tmp_path, "[dataset]\ninputs = 'meshes/*.obj'\nwidth = 16\nheight = 16\n[views]\ncount = 1\n")
    out = tmp_path / "out"
    out.mkdir()
    lock_file = out / ".raster-dataset.lock"
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()  # its pid is free (and not reused within this test, as Linux counts pids up)
    lock_file.write_text(json.dumps({"pid": dead.pid, "host": socket.gethostname(), "process_start": None,
                                     "started": "2020-01-01 00:00:00 +0000", "command": "raster dataset"}))
    assert main(["dataset", str(spec), "-o", str(out), "--single-process"]) == 0
    assert f"broke the lock of pid {dead.pid}, which is no longer running" in capsys.readouterr().err
    assert not lock_file.exists()
    # a live pid whose start time is not the recorded one: the pid was reused, the holder is gone
    lock_file.write_text(json.dumps({"pid": os.getpid(), "host": socket.gethostname(), "process_start": 1,
                                     "started": "2020-01-01 00:00:00 +0000"}))
    assert dataset.render(spec, out, client="single-process", overwrite=True).rendered == 1
    # another host's holder cannot be checked, and a lock that names no holder is no one's to break
    for text, reason in ((json.dumps({"pid": dead.pid, "host": "render-node-7.example"}),
                          f"pid {dead.pid} on render-node-7.example.*remove {lock_file}"),
                         ("[" * 100_000, "names no holder that can be read; remove it"),
                         ("", "names no holder")):
        lock_file.write_text(text)
        with pytest.raises(dataset.DatasetError, match=reason):
            dataset.render(spec, out, client="single-process")
        assert lock_file.read_text() == text


# ---------------------------------------------------------------- absurd sizes

def test_view_counts_beyond_the_index_are_spec_errors(tmp_path):
    for views, error in (("count = 4000000000000", "views.count: 4,000,000,000,000 is more than the "
                                                   "2,147,483,647 views an input may have (the index's view "
                                                   "column is int32)"),
                         ("count = 1073741824\nelevation = [0.0, 10.0, 20.0]",
                          "views.count: 1,073,741,824 x 3 elevations = 3,221,225,472 views is more than"),
                         ("kind = 'random'\ncount = 2147483648", "is more than the 2,147,483,647 views")):
        spec = bad_spec(tmp_path, f"[dataset]\ninputs = 'meshes/*.obj'\n[views]\n{views}\n")
        start = time.monotonic()
        with pytest.raises(dataset.SpecError) as caught:
            dataset.read_spec(spec)
        assert time.monotonic() - start < 10
        assert any(error in line for line in caught.value.errors), caught.value.errors


def test_more_images_than_the_memory_or_the_disk_can_hold_are_refused_before_anything_runs(tmp_path, capsys):
    from raster.pipeline.memory import available_memory

    out = tmp_path / "out"
    spec = bad_spec(tmp_path, "[dataset]\ninputs = 'meshes/*.obj'\n[views]\ncount = 2000000000\n")
    start = time.monotonic()
    assert main(["dataset", str(spec), "-o", str(out), "--single-process"]) == 2
    err = capsys.readouterr().err
    assert time.monotonic() - start < 30
    assert "2,000,000,000 images: their index rows alone need about 16,384,000,000,000 bytes of memory" in err
    assert not out.exists()
    # The disk: more 32768 x 32768 views with depth and ids (8.6 GB each, exactly, in .npy files alone) than
    # tmp_path's filesystem has free, but few enough for the memory
    disk = os.statvfs(tmp_path)
    free = disk.f_bavail * disk.f_frsize
    count = free // (2 * 4 * 32768 * 32768) + 1
    assert count * 8192 < available_memory()
    spec = bad_spec(tmp_path, f"[dataset]\ninputs = 'meshes/*.obj'\nwidth = 32768\nheight = 32768\n"
                              f"aov = ['depth', 'id']\n[views]\ncount = {count}\n")
    assert main(["dataset", str(spec), "-o", str(out), "--single-process"]) == 2
    err = capsys.readouterr().err
    assert f"{count:,} images to render need at least" in err and "bytes free" in err, err
    assert not list(out.glob("*/*")) and not (out / ".raster-dataset.lock").exists()


@pytest.mark.slow  # a run of a few seconds on a terminal
def test_checking_a_large_out_shows_progress_on_a_terminal(tmp_path):
    import fcntl
    import pty
    import select
    import struct
    import termios

    spec = bad_spec(tmp_path, "[dataset]\ninputs = 'meshes/*.obj'\nwidth = 8\nheight = 8\n[views]\n"
                              "count = 400000\n")
    out = tmp_path / "out"
    (out / "box").mkdir(parents=True)  # so that every view's files are looked for
    leader, follower = pty.openpty()
    # a terminal 80 columns wide, as a user's is (a new pty has 0, which tqdm draws no bar in)
    fcntl.ioctl(follower, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 80, 0, 0))
    process = subprocess.Popen([sys.executable, "-m", "raster", "dataset", str(spec), "-o", str(out),
                                "--single-process"], stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                               stderr=follower)
    os.close(follower)
    seen = b""
    try:
        deadline = time.monotonic() + 120
        while b"checking OUT" not in seen and time.monotonic() < deadline:
            # a read that blocks only as long as the deadline allows: a silent process must not hang the test
            if not select.select([leader], [], [], max(0.0, deadline - time.monotonic()))[0]:
                break
            try:
                chunk = os.read(leader, 4096)
            except OSError:  # the process has exited and closed its end
                break
            if not chunk:
                break
            seen += chunk
    finally:
        process.kill()
        process.wait()
        os.close(leader)
    assert b"raster dataset: checking OUT" in seen and b"view" in seen, seen[-500:]


# ---------------------------------------------------------------- junk files

@pytest.mark.parametrize("name, content, reason", [
    ("poses.json", "[[[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 1" + "0" * 400 + "], [0, 0, 0, 1]]]",
     "poses.json: pose 0[2][3] = an integer of 401 digits is beyond the float range"),
    ("poses.json", "[" * 100_000, "poses.json: JSON arrays nested too deeply to read"),
    ("poses.json", "[[[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 1e999], [0, 0, 0, 1]]]",
     "poses.json: pose 0[2][3] must be finite"),
    ("poses.json", '[[[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, "5"], [0, 0, 0, 1]]]',
     "poses.json: pose 0[2][3] must be a number; got '5' (string)"),
    ("poses.json", "[[[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 5]]]", "poses.json: pose 0 must be 4 rows of 4 numbers"),
    ("poses.json", '{"poses": []}', "poses.json must hold a non-empty list of 4x4 matrices"),
    ("poses.json", b"\xff\xfe[]", "poses.json is not UTF-8 text"),
    ("poses.json", "[[1, 2", "poses.json is not JSON: Expecting"),
    ("poses.json", "[" + "1" * 5000 + "]", "poses.json is not JSON: Exceeds the limit"),
    ("poses.npy", "complex", "poses.npy must hold an (N, 4, 4) array of numbers (world_from_camera); got shape "
                             "(2, 4, 4), dtype complex128"),
    ("poses.npy", "object", "poses.npy must hold an (N, 4, 4) array of numbers"),
    ("poses.npy", "truncated", "poses.npy holds 100 bytes of data, not the 256 its header says"),
    ("poses.npy", "header", "poses.npy is not a .npy file numpy can read"),
    ("poses.npy", b"not numpy at all", "poses.npy is not a .npy file numpy can read"),
    ("missing.json", None, "views.poses: no such file: "),
])
def test_a_poses_file_that_is_not_poses_is_a_spec_error_naming_it(tmp_path, capsys, name, content, reason):
    spec = bad_spec(tmp_path, f"[dataset]\ninputs = 'meshes/*.obj'\n[views]\nkind = 'poses'\nposes = '{name}'\n")
    path = tmp_path / name
    pose = np.eye(4)
    pose[2, 3] = 5.0
    if content == "complex":
        np.save(path, np.stack([pose, pose]).astype(complex))
    elif content == "object":
        np.save(path, np.array([[None] * 4] * 4, dtype=object)[None], allow_pickle=True)
    elif content in ("truncated", "header"):
        np.save(path, np.stack([pose, pose]))  # a 128-byte header and 256 bytes of float64
        data = path.read_bytes()
        assert len(data) == 128 + 256
        if content == "truncated":
            path.write_bytes(data[:228])
        else:
            path.write_bytes(data.replace(b"'shape': (2, 4, 4)", b"'shape': (2, 4, (4"))
    elif content is not None:
        path.write_bytes(content.encode() if isinstance(content, str) else content)
    with pytest.raises(dataset.SpecError) as caught:
        dataset.read_spec(spec)
    assert any(reason in line and (name in line) for line in caught.value.errors), caught.value.errors
    assert main(["dataset", str(spec), "-o", str(tmp_path / "out"), "--single-process"]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and reason in err


def test_a_views_json_in_out_that_is_junk_is_rendered_again(corpus, tmp_path):
    spec, reference = corpus
    out = tmp_path / "out"
    assert dataset.render(spec, out, client="single-process").rendered == 24
    token = json.loads((out / "box" / "0001.json").read_text())["recipe"]
    junk = {"0000": "[" * 100_000, "0001": json.dumps({"recipe": token, "view": 1}),  # its token, not a row
            "0002": json.dumps({**json.loads((out / "box" / "0002.json").read_text()), "view": "two"}),
            "0003": b"\xff" * 10}
    for stem, text in junk.items():
        (out / "box" / f"{stem}.json").write_bytes(text.encode() if isinstance(text, str) else text)
    summary = dataset.render(spec, out, client="single-process")
    assert (summary.rendered, summary.skipped) == (4, 20)
    assert_same_tree(out, reference)


# ---------------------------------------------------------------- globs over link loops

@pytest.mark.slow  # globs walking link loops, and a run: about 3 s
def test_a_recursive_glob_over_link_loops_ends_and_takes_each_file_once(tmp_path):
    meshes = tmp_path / "meshes"
    (meshes / "sub").mkdir(parents=True)
    write_box_obj(meshes / "box.obj")
    write_box_obj(meshes / "sub" / "deep.obj")
    (meshes / "a").symlink_to(".")  # two loops back to meshes: 2^40 paths for a walk that follows them
    (meshes / "b").symlink_to(".")
    (meshes / "sub" / "up").symlink_to("..")
    outside = tmp_path / "linked"
    outside.mkdir()
    write_box_obj(outside / "far.obj")
    (meshes / "far").symlink_to(outside)  # a link to a folder elsewhere is walked, once
    spec = tmp_path / "spec.toml"
    spec.write_text('[dataset]\ninputs = ["meshes/**/*.obj", "meshes/*/*.obj"]\n[views]\ncount = 1\n')
    program = ("import sys; from raster import dataset; "
               "print([s.key for s in dataset.read_spec(sys.argv[1]).inputs])")
    done = subprocess.run([sys.executable, "-c", program, str(spec)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    keys = eval(done.stdout)
    assert sorted(keys) == ["meshes/box.obj", "meshes/far/far.obj", "meshes/sub/deep.obj"], keys


def test_expand_matches_what_glob_matches_where_there_is_no_loop(tmp_path):
    import glob

    from raster.dataset import paths

    for folder in ("a/b/c", "a/.hidden", "d", ".top"):
        (tmp_path / folder).mkdir(parents=True)
    for name in ("a/x.obj", "a/b/y.obj", "a/b/c/z.OBJ", "a/.hidden/h.obj", "a/.dot.obj", "d/w.glb", ".top/t.obj",
                 "v1.ply", "v2.ply", "v10.ply"):
        (tmp_path / name).write_text("")
    for pattern in ("**/*.obj", "**", "a/**", "a/**/*.obj", "*/*.obj", "v?.ply", "v[0-9]*.ply", "a/.*",
                    "**/.hidden/*", ".top/*", "a/b/y.obj", "missing/*.obj", "a/**/**/z.OBJ", "*/b"):
        absolute = str(tmp_path / pattern)
        files = [p for p in paths.expand(absolute) if os.path.isfile(p)]  # the inputs are the files matched
        assert files == sorted(p for p in set(glob.glob(absolute, recursive=True)) if os.path.isfile(p)), pattern
