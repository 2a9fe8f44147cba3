"""The command line: raster render / info / demo (output patterns, turntables, AOVs, skipping, exit codes,
atomic writes, interruption, worker processes) run in-process through raster.cli.main, plus a few real
processes for what only a process shows (console script, signals, one-line errors)."""

import io
import os
import pathlib
import re
import shutil
import signal
import subprocess
import sys
import time

import imageio.v2 as iio2
import imageio.v3 as iio
import imageio_ffmpeg
import numpy as np
import pytest
import trimesh

import raster
from commands import run
from compare import leftovers
from raster.cli import jobs
from raster.cli.demo import shaded_spheres
from raster.cli import main
from scenes import BALL, scene_file

# A unit octahedron with a red MTL material, as OBJ text.
OCTAHEDRON = """mtllib red.mtl
usemtl red
v 1 0 0
v -1 0 0
v 0 1 0
v 0 -1 0
v 0 0 1
v 0 0 -1
f 1 3 5
f 3 2 5
f 2 4 5
f 4 1 5
f 3 1 6
f 2 3 6
f 4 2 6
f 1 4 6
"""


def api_render(path, degrees=0.0, **size):
    scene, width, height = raster.load_scene(path)
    if degrees:
        scene.camera = scene.camera.orbited(degrees)
    return raster.Renderer(size.get("width", width), size.get("height", height)).render(scene, aovs=("normals",))


# ---------------------------------------------------------------- outputs and patterns

def test_one_scene_to_name_png_in_the_current_folder(tmp_path, capsys, monkeypatch):
    scene = scene_file(tmp_path / "scenes")
    monkeypatch.chdir(tmp_path)
    status, _, err = run(capsys, "render", scene)
    assert status == 0, err
    assert np.array_equal(iio.imread(tmp_path / "ball.png"), api_render(scene).color)
    assert "rendered 1 image" in err and leftovers(tmp_path) == []


def test_pattern_with_name_and_frame(tmp_path, capsys):
    first, second = scene_file(tmp_path, "first"), scene_file(tmp_path, "second")
    status, _, err = run(capsys, "render", first, second, "--frames", "2",
                         "-o", tmp_path / "out" / "{name}-{frame:03d}.png")
    assert status == 0, err
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == [
        "first-000.png", "first-001.png", "second-000.png", "second-001.png"]


def test_output_folder_takes_the_default_names(tmp_path, capsys):
    scene = scene_file(tmp_path)
    status, _, err = run(capsys, "render", scene, "--frames", "2", "-o", f"{tmp_path / 'renders'}/")
    assert status == 0, err
    assert sorted(p.name for p in (tmp_path / "renders").iterdir()) == ["ball_0000.png", "ball_0001.png"]


def test_width_height_override_and_jpeg(tmp_path, capsys):
    scene = scene_file(tmp_path)
    status, _, err = run(capsys, "render", scene, "--width", "30", "--height", "20", "-o", tmp_path / "x.jpg")
    assert status == 0, err
    with open(tmp_path / "x.jpg", "rb") as file:
        assert file.read(3) == b"\xff\xd8\xff"  # a JPEG, chosen by the suffix
    assert iio.imread(tmp_path / "x.jpg").shape == (20, 30, 3)


def test_folder_and_glob_inputs(tmp_path, capsys):
    scene_file(tmp_path / "set", "a")
    scene_file(tmp_path / "set", "b")
    status, _, err = run(capsys, "render", tmp_path / "set", "-o", tmp_path / "folder" / "{name}.png")
    assert status == 0, err
    assert sorted(p.name for p in (tmp_path / "folder").iterdir()) == ["a.png", "b.png"]
    status, _, err = run(capsys, "render", str(tmp_path / "set" / "*.toml"), "-o", tmp_path / "glob" / "{name}.png")
    assert status == 0, err
    assert sorted(p.name for p in (tmp_path / "glob").iterdir()) == ["a.png", "b.png"]



def test_a_folder_of_meshes_renders_each_as_its_glob_would(tmp_path, capsys):
    meshes = tmp_path / "meshes"
    meshes.mkdir()
    (meshes / "octa.obj").write_text(OCTAHEDRON.replace("mtllib red.mtl\n", ""))
    trimesh.creation.box().export(meshes / "box.ply")
    (meshes / "notes.txt").write_text("not a mesh")
    status, _, err = run(capsys, "render", meshes, "-o", tmp_path / "folder" / "{name}.png", "--width", "32",
                         "--height", "24")
    assert status == 0, err
    status, _, err = run(capsys, "render", str(meshes / "*.obj"), str(meshes / "*.ply"), "-o",
                         tmp_path / "glob" / "{name}.png", "--width", "32", "--height", "24")
    assert status == 0, err
    assert sorted(p.name for p in (tmp_path / "folder").iterdir()) == ["box.png", "octa.png"]
    for name in ("box.png", "octa.png"):
        assert np.array_equal(iio.imread(tmp_path / "folder" / name), iio.imread(tmp_path / "glob" / name))
    (meshes / "octa.obj").unlink(), (meshes / "box.ply").unlink()
    status, _, err = run(capsys, "render", meshes, "-o", tmp_path / "none" / "{name}.png")
    assert status != 0 and "holds no scene files (*.toml) and no mesh files" in err



def test_up_z_draws_a_z_up_file_as_the_same_model_turned_y_up_is_drawn(tmp_path, capsys):
    cone = trimesh.creation.cone(0.5, 2.0)  # its axis along +z, as STL and CAD files have it
    cone.export(tmp_path / "cone_z.stl")
    turned = cone.copy()
    turned.apply_transform(trimesh.transformations.rotation_matrix(-np.pi / 2, [1, 0, 0]))  # +z to +y
    turned.export(tmp_path / "cone_y.stl")
    for name, extra in (("cone_z", ["--up", "z"]), ("cone_y", []), ("plain", [])):
        source = "cone_z" if name == "plain" else name
        status, _, err = run(capsys, "render", tmp_path / f"{source}.stl", "-o", tmp_path / f"{name}.png", "--width",
                             "64", "--height", "48", *extra)
        assert status == 0, err
    up_z, y_up, plain = (iio.imread(tmp_path / f"{n}.png").astype(int) for n in ("cone_z", "cone_y", "plain"))
    assert np.abs(up_z - y_up).max() <= 1 and (up_z != y_up).any(axis=2).mean() < 0.001
    assert (np.abs(up_z - plain).max(axis=2) > 16).mean() > 0.05  # the default view differs: the cone lies down
    status, out, _ = run(capsys, "info", tmp_path / "cone_z.stl", "--up", "z")
    assert status == 0 and "up (0, 0, 1)" in out


def test_up_for_scene_files_alone_is_a_usage_error(tmp_path, capsys):
    scene = scene_file(tmp_path)
    status, _, err = run(capsys, "render", scene, "--up", "z", "-o", tmp_path / "x.png")
    assert status == 2 and "--up z frames mesh files, and every input is a scene file" in err
    assert not (tmp_path / "x.png").exists()


# ---------------------------------------------------------------- turntables

def test_turntable_as_numbered_images(tmp_path, capsys):
    scene = scene_file(tmp_path)
    status, _, err = run(capsys, "render", scene, "--frames", "4", "--orbit", "360",
                         "-o", tmp_path / "t_{frame:04d}.png")
    assert status == 0, err
    frames = [iio.imread(tmp_path / f"t_{k:04d}.png") for k in range(4)]
    for k, image in enumerate(frames):  # a full turn in four equal steps, the first unturned
        assert np.array_equal(image, api_render(scene, 90.0 * k).color)
    assert all(not np.array_equal(frames[0], image) for image in frames[1:])


def test_orbit_angles():
    assert jobs.orbit_angles(4, 360.0) == [0.0, 90.0, 180.0, 270.0]  # a loop does not repeat frame 0
    assert jobs.orbit_angles(3, 90.0) == [0.0, 45.0, 90.0]  # an arc ends where asked
    assert jobs.orbit_angles(1, 30.0) == [30.0]


def test_turntable_as_animated_gif(tmp_path, capsys):
    scene = scene_file(tmp_path)
    status, _, err = run(capsys, "render", scene, "--frames", "3", "-o", tmp_path / "{name}.gif")
    assert status == 0, err
    frames = iio.imread(tmp_path / "ball.gif", index=None)
    assert frames.shape == (3, 40, 48, 3)
    assert not np.array_equal(frames[0], frames[1])


def test_turntable_as_mp4_with_an_odd_size(tmp_path, capsys):
    scene = scene_file(tmp_path)
    status, _, err = run(capsys, "render", scene, "--frames", "5", "--width", "33", "--height", "21",
                         "-o", tmp_path / "spin.mp4")
    assert status == 0, err
    reader = iio2.get_reader(tmp_path / "spin.mp4", "FFMPEG")
    assert reader.count_frames() == 5
    assert reader.get_meta_data()["size"] == (34, 22)  # padded to the even size H.264 needs


@pytest.mark.parametrize("fps", [0.001, 1000.0, 29.97])
def test_an_mp4_at_the_ends_of_its_frame_rates_plays(tmp_path, capsys, fps):
    scene = scene_file(tmp_path)
    status, _, err = run(capsys, "render", scene, "--frames", "3", "--fps", fps, "-o", tmp_path / "spin.mp4")
    assert status == 0, err
    reader = iio2.get_reader(tmp_path / "spin.mp4", "FFMPEG")
    assert reader.count_frames() == 3
    # the stream's rate as ffmpeg reads it back ("1k fps": imageio's metadata reads that as 0)
    probe = subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), "-hide_banner", "-i", str(tmp_path / "spin.mp4")],
                           capture_output=True, text=True)
    rate = re.search(r"Video: .*, ([0-9.]+)(k?) fps", probe.stderr)
    assert float(rate.group(1)) * (1000 if rate.group(2) else 1) == pytest.approx(fps, rel=1e-3), probe.stderr


@pytest.mark.parametrize("fps, delay", [(100.0, 10), (60.0, 20), (24.0, 40), (0.0016, 625000), (100 / 65535, 655350)])
def test_a_gif_holds_each_frame_for_the_nearest_hundredth_of_a_second(tmp_path, capsys, fps, delay):
    # GIF delays are 1/100 s: 60 fps is 2/100 s (Pillow alone would truncate it to 1/100 s: 100 fps)
    scene = scene_file(tmp_path)
    status, _, err = run(capsys, "render", scene, "--frames", "2", "--fps", repr(fps), "-o", tmp_path / "a.gif")
    assert status == 0, err
    assert iio.immeta(tmp_path / "a.gif")["duration"] == delay


def test_a_gif_too_large_to_hold_is_refused_before_rendering(tmp_path, capsys, monkeypatch):
    scene = scene_file(tmp_path)
    monkeypatch.setattr(raster.pipeline.memory, "available_memory", lambda: 10**9)
    status, _, err = run(capsys, "render", scene, "--frames", "100000", "--width", "1000", "--height", "1000",
                         "-o", tmp_path / "a.gif")
    assert status == 1
    assert (f"{tmp_path / 'a.gif'}: a .gif of 100000 frames of 1000x1000, held until written, needs "
            f"600,000,000,000 bytes, but only 1,000,000,000 bytes of memory are available") in err
    assert list(tmp_path.iterdir()) == [scene]


# ---------------------------------------------------------------- AOVs

def test_aovs_beside_each_image(tmp_path, capsys):
    scene = scene_file(tmp_path)
    status, _, err = run(capsys, "render", scene, "--aov", "depth,normal,id", "-o", tmp_path / "out" / "{name}.png")
    assert status == 0, err
    expected = api_render(scene)
    out = tmp_path / "out"
    depth = np.load(out / "ball.depth.npy")
    assert depth.dtype == np.float32 and np.array_equal(depth, expected.depth)
    drawn = expected.object_id >= 0
    assert np.all(depth[~drawn] == 0) and np.all(depth[drawn] > 0)
    preview = iio.imread(out / "ball.depth.png")
    assert preview.dtype == np.uint16 and preview.max() == 65535
    assert np.all(preview[~drawn] == 0) and np.all(preview[drawn] > 0)
    nearest = np.unravel_index(np.argmin(np.where(drawn, depth, np.inf)), depth.shape)
    assert preview[nearest] == 65535
    ids = np.load(out / "ball.id.npy")
    assert ids.dtype == np.int32 and np.array_equal(ids, expected.object_id)
    normals = iio.imread(out / "ball.normal.png").astype(float) / 255.0 * 2.0 - 1.0
    assert np.allclose(normals[drawn], expected.normals[drawn], atol=1.5 / 255 * 2)
    assert np.all(iio.imread(out / "ball.normal.png")[~drawn] == 0)


# ---------------------------------------------------------------- skipping, resuming, overwriting

def test_existing_outputs_are_skipped_unless_overwrite(tmp_path, capsys):
    scene = scene_file(tmp_path)
    target = tmp_path / "ball.png"
    assert run(capsys, "render", scene, "-o", target)[0] == 0
    target.write_bytes(b"marker")  # a skipped file is not touched
    status, _, err = run(capsys, "render", scene, "-o", target)
    assert status == 0 and target.read_bytes() == b"marker" and "skipped 1" in err
    status, _, err = run(capsys, "render", scene, "-o", target, "--overwrite")
    assert status == 0 and np.array_equal(iio.imread(target), api_render(scene).color)


def test_a_rerun_renders_only_the_missing_frames(tmp_path, capsys):
    scene = scene_file(tmp_path)
    pattern = tmp_path / "f{frame}.png"
    assert run(capsys, "render", scene, "--frames", "3", "-o", pattern)[0] == 0
    (tmp_path / "f0.png").write_bytes(b"marker")
    (tmp_path / "f1.png").unlink()
    status, _, err = run(capsys, "render", scene, "--frames", "3", "-o", pattern)
    assert status == 0 and "rendered 1 image" in err and "skipped 2" in err
    assert (tmp_path / "f0.png").read_bytes() == b"marker"
    assert np.array_equal(iio.imread(tmp_path / "f1.png"), api_render(scene, 120.0).color)


def test_a_missing_aov_renders_the_frame_again(tmp_path, capsys):
    scene = scene_file(tmp_path)
    argv = ("render", scene, "--aov", "id", "-o", tmp_path / "ball.png")
    assert run(capsys, *argv)[0] == 0
    (tmp_path / "ball.id.npy").unlink()
    status, _, err = run(capsys, *argv)
    assert status == 0 and "rendered 1 image" in err and (tmp_path / "ball.id.npy").exists()


# ---------------------------------------------------------------- failures and exit codes

def test_one_failing_input_is_reported_and_the_others_render(tmp_path, capsys):
    good = scene_file(tmp_path, "good")
    bad = scene_file(tmp_path, "bad", "[render]\nwidth = 0\n")
    missing = tmp_path / "missing.toml"
    status, _, err = run(capsys, "render", bad, good, missing, "-o", tmp_path / "{name}.png")
    assert status == 1
    assert (tmp_path / "good.png").exists() and not (tmp_path / "bad.png").exists()
    assert f"{bad}: render.width: " in err and f"{missing}: no such file" in err
    assert "2 inputs failed" in err


def test_a_scene_with_a_missing_mesh_writes_nothing(tmp_path, capsys):
    scene = scene_file(tmp_path, "lost", '[[objects]]\nmesh = "gone.obj"\n')
    status, _, err = run(capsys, "render", scene, "--aov", "depth", "-o", tmp_path / "{name}.png")
    assert status == 1 and f"{scene}: objects[0].mesh: no such file" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["lost.toml"]
    assert len(err.strip().splitlines()) == 1  # a single failed input: just its error line


@pytest.mark.parametrize("argv, reason", [
    (["--frames", "0"], "--frames: expected an integer from 1 to 100,000; got '0'"),
    # the planner would list every frame: refused before it does
    (["--frames", "100000000", "-o", "{name}.mp4"], "--frames: expected an integer from 1 to 100,000"),
    (["--frames", "100001", "-o", "{name}_{frame}.png"], "--frames: expected an integer from 1 to 100,000"),
    (["--fps", "1e-6", "-o", "{name}.mp4"], "--fps 1e-06: a .mp4 holds frame rates from 0.001 to 1000"),
    (["--fps", "1000.5", "-o", "{name}.mp4"], "--fps: expected a number above 0 and at most 1000; got '1000.5'"),
    (["--fps", "1e300", "-o", "{name}.mp4"], "--fps: expected a number above 0 and at most 1000; got '1e300'"),
    (["--fps", "0.001", "-o", "{name}.gif"], "--fps 0.001: a .gif holds frame rates from 0.001526 to 100"),
    (["--fps", "150", "-o", "{name}.gif"], "a .gif holds frame rates from 0.001526 to 100"),
    (["--fps", "0", "-o", "{name}.gif"], "--fps: expected a number above 0"),
    (["--fps", "nan"], "--fps: expected a number above 0"),
    (["--fps=-inf"], "--fps: expected a number above 0"),
    (["--width", "0"], "--width: expected an integer from 1 to 32,768; got '0'"),
    (["--width", "32769"], "--width: expected an integer from 1 to 32,768; got '32769'"),
    (["--height", "1e3"], "--height: expected an integer from 1 to 32,768; got '1e3'"),
    (["--height", "9" * 400], "--height: expected an integer from 1 to 32,768"),
    (["--jobs", "0"], "--jobs: expected an integer from 1 to"),
    (["--jobs", "1000000"], "--jobs: expected an integer from 1 to"),
    (["--orbit", "1e300", "--frames", "2"], "--orbit: expected a number from -360000 to 360000; got '1e300'"),
    (["--orbit", "nan"], "--orbit: expected a number from -360000 to 360000; got 'nan'"),
    (["--samples", "99999999999999999999"], "--samples: invalid choice"),
    # padding the formatting would allocate, and names no file system takes
    (["-o", "{frame:099999999999}.png"], "{frame:099999999999} pads to 99999999999 characters; expected a width "
                                         "of at most 255"),
    (["-o", "{name:>300}.png"], "pads to 300 characters"),
    (["-o", "{frame:.999999999}.png"], "pads to 999999999 characters"),
    (["-o", "{frame:{name}}.png"], "a field inside a format spec"),
    (["-o", "{frame:c}.png"], "gives '\\x00.png', which holds a NUL byte"),
    (["-o", "{name}" + "x" * 300 + ".png"], "of 308 bytes; expected at most 255"),
    (["-o", "{name}" + "é" * 126 + ".png"], "of 260 bytes; expected at most 255"),  # bytes, not characters
    (["--aov", "depth", "-o", "{name}" + "x" * 242 + ".png"], "of 256 bytes; expected at most 255"),  # .depth.npy
    (["--aov", "depth,albedo"], "--aov"),
    (["--bogus"], "unrecognized arguments: --bogus"),
    (["-o", "{name}.tiff"], "cannot write .tiff; use .png, .jpg, .jpeg or .bmp, or .gif or .mp4 for an animation"),
    (["-o", "{name}"], "without a suffix"),
    (["-o", "{scene}.png"], "unknown field {scene}"),
    (["-o", "{frame:q}.png"], "Unknown format code"),
    (["-o", "{name.png"], "literal braces"),
    (["--frames", "3", "-o", "one.png"], "put {frame} in the pattern"),
    (["--frames", "3", "-o", "{name}_{frame}.gif"], "{frame} has no value"),
    (["--aov", "depth", "-o", "{name}.gif"], "--aov writes images beside each frame"),
])
def test_usage_errors_exit_2_with_one_line_and_write_nothing(tmp_path, capsys, monkeypatch, argv, reason):
    scene = scene_file(tmp_path / "in")
    monkeypatch.chdir(tmp_path)
    status, _, err = run(capsys, "render", scene, *argv)
    assert status == 2
    assert len(err.strip().splitlines()) == 1 and reason in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in"]


def test_two_inputs_writing_one_file_is_a_usage_error(tmp_path, capsys, monkeypatch):
    first, second = scene_file(tmp_path / "a", "x"), scene_file(tmp_path / "b", "x")
    monkeypatch.chdir(tmp_path)
    status, _, err = run(capsys, "render", first, second)  # both would write x.png
    assert status == 2 and f"{first} and {second} would both write x.png" in err
    assert len(err.strip().splitlines()) == 1 and not (tmp_path / "x.png").exists()
    status, _, err = run(capsys, "render", first, scene_file(tmp_path, "y"), "-o", "same.png")
    assert status == 2 and "put {name} in the pattern" in err and not (tmp_path / "same.png").exists()


def test_an_unwritable_output_folder_fails_that_input(tmp_path, capsys):
    scene = scene_file(tmp_path)
    (tmp_path / "file").write_text("a file, not a folder")
    status, _, err = run(capsys, "render", scene, "-o", tmp_path / "file" / "{name}.png")
    assert status == 1 and f"{scene}: cannot write" in err and len(err.strip().splitlines()) == 1


# ---------------------------------------------------------------- atomic writes and interruption

def test_a_write_that_fails_midway_leaves_no_file(tmp_path, capsys, monkeypatch):
    scene = scene_file(tmp_path)
    real_write = os.write

    def half_then_fail(handle, data):  # the file system takes part of the data, then is full
        real_write(handle, data[:len(data) // 2])
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(raster.io.output.os, "write", half_then_fail)
    status, _, err = run(capsys, "render", scene, "-o", tmp_path / "out" / "ball.png")
    assert status == 1 and "No space left on device" in err
    assert list((tmp_path / "out").iterdir()) == []


def test_an_interrupted_batch_keeps_finished_images_and_resumes(tmp_path, capsys, monkeypatch):
    scene = scene_file(tmp_path)
    real_render = raster.Renderer.render
    calls = []

    def interrupt_on_third(self, *args, **kwargs):
        calls.append(1)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real_render(self, *args, **kwargs)

    monkeypatch.setattr(raster.Renderer, "render", interrupt_on_third)
    argv = ("render", scene, "--frames", "4", "-o", tmp_path / "out" / "f{frame}.png")
    status, _, err = run(capsys, *argv)
    assert status == 130 and "interrupted" in err and "resume" in err
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["f0.png", "f1.png"]
    assert iio.imread(tmp_path / "out" / "f1.png").shape == (40, 48, 3)
    monkeypatch.setattr(raster.Renderer, "render", real_render)
    status, _, err = run(capsys, *argv)
    assert status == 0 and "rendered 2 images" in err and "skipped 2" in err


def test_an_interrupted_animation_leaves_no_file(tmp_path, capsys, monkeypatch):
    scene = scene_file(tmp_path)
    real_render = raster.Renderer.render
    calls = []

    def interrupt_on_second(self, *args, **kwargs):
        calls.append(1)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real_render(self, *args, **kwargs)

    monkeypatch.setattr(raster.Renderer, "render", interrupt_on_second)
    status, _, _ = run(capsys, "render", scene, "--frames", "3", "-o", tmp_path / "out" / "spin.mp4")
    assert status == 130 and list((tmp_path / "out").iterdir()) == []


@pytest.mark.slow  # a raster process, and its workers, interrupted
@pytest.mark.parametrize("jobs, signum", [(1, signal.SIGTERM), (2, signal.SIGTERM), (2, signal.SIGINT)],
                         ids=["sigterm", "sigterm-jobs", "ctrl-c-jobs"])
def test_an_interrupted_process_stops_cleanly(tmp_path, jobs, signum):
    scenes = [str(scene_file(tmp_path, name)) for name in ("a", "b")]
    out = tmp_path / "out"
    # A session of its own, so that SIGINT can go to the whole process group as a terminal's Ctrl-C does.
    process = subprocess.Popen([sys.executable, "-m", "raster", "render", *scenes, "--frames", "5000", "--jobs",
                                str(jobs), "-o", str(out / "{name}{frame:04d}.png")], stderr=subprocess.PIPE,
                               text=True, start_new_session=True)
    deadline = time.monotonic() + 120  # a cold Numba cache compiles first
    while len(list(out.glob("[!.]*.png"))) < 3 and time.monotonic() < deadline and process.poll() is None:
        time.sleep(0.02)  # (temporary files start with a dot)
    if signum == signal.SIGINT:
        os.killpg(process.pid, signal.SIGINT)
    else:
        process.send_signal(signum)
    _, err = process.communicate(timeout=60)
    assert process.returncode == {signal.SIGINT: 130, signal.SIGTERM: 143}[signum], err
    lines = [line for line in err.strip().splitlines() if not line.startswith("raster: compiling")]  # a cold cache
    assert "Traceback" not in err and "interrupted" in err and len(lines) == 1, err
    assert leftovers(out) == []
    images = sorted(out.glob("*.png"))
    assert 3 <= len(images) < 10000
    for path in images:  # every file there is a whole image
        assert iio.imread(path).shape == (40, 48, 3)


# ---------------------------------------------------------------- worker processes

@pytest.mark.slow  # two worker processes
def test_jobs_render_in_worker_processes_with_the_cores_split(tmp_path, capsys):
    scenes = [scene_file(tmp_path, name) for name in ("a", "b", "c")]
    broken = scene_file(tmp_path, "broken", "[camera]\nfovy = 500\n")
    status, _, err = run(capsys, "render", *scenes, broken, "--jobs", "2", "--frames", "2",
                         "-o", tmp_path / "out" / "{name}_{frame}.png")
    assert status == 1 and f"{broken}: camera.fovy: " in err
    for path in scenes:
        for frame, degrees in ((0, 0.0), (1, 180.0)):
            image = iio.imread(tmp_path / "out" / f"{path.stem}_{frame}.png")
            assert np.array_equal(image, api_render(path, degrees).color)
    threads = max(1, len(os.sched_getaffinity(0)) // 2)
    assert f"2 workers x {threads} thread" in err  # NUMBA_NUM_THREADS as each worker reports it
    assert leftovers(tmp_path) == []


@pytest.mark.slow  # a raster process and its two workers
def test_a_users_numba_num_threads_caps_each_worker(tmp_path):
    # Each worker takes its share of the cores with numba.set_num_threads, never more threads than Numba
    # launched: with NUMBA_NUM_THREADS=1 set by the user, eight cores split two ways still give 1 each.
    scenes = [str(scene_file(tmp_path, name)) for name in ("a", "b")]
    program = ("import sys, raster.cli as cli; cli.cores = lambda: 8; "
               "sys.exit(cli.main(sys.argv[1:]))")
    result = subprocess.run([sys.executable, "-c", program, "render", *scenes, "--jobs", "2",
                             "-o", str(tmp_path / "{name}.png")], capture_output=True, text=True, timeout=300,
                            env=dict(os.environ, NUMBA_NUM_THREADS="1"))
    assert result.returncode == 0, result.stderr
    assert "2 workers x 1 thread" in result.stderr
    assert sorted(p.name for p in tmp_path.glob("*.png")) == ["a.png", "b.png"]


def test_no_module_imports_main():
    # raster.__main__ imports the command line; the demo lives in raster.demo, so nothing imports it back.
    import ast

    folder = pathlib.Path(raster.__file__).parent
    for path in folder.glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom):
                names = [f"{'.' * node.level}{node.module or ''}"] + [f"{'.' * node.level}{alias.name}"
                                                                        for alias in node.names if not node.module]
            elif isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            else:
                continue
            assert not {".__main__", "raster.__main__"} & set(names), f"{path.name} imports raster.__main__"


# ---------------------------------------------------------------- mesh files as inputs

def test_a_mesh_file_gets_a_framing_camera_and_its_material(tmp_path, capsys):
    (tmp_path / "octahedron.obj").write_text(OCTAHEDRON)
    (tmp_path / "red.mtl").write_text("newmtl red\nKa 0.2 0 0\nKd 0.9 0.1 0.1\nKs 0 0 0\nNs 10\n")
    status, _, err = run(capsys, "render", tmp_path / "octahedron.obj", "--width", "64", "--height", "64",
                         "--aov", "id", "-o", tmp_path / "{name}.png")
    assert status == 0, err
    image = iio.imread(tmp_path / "octahedron.png").astype(int)
    drawn = np.load(tmp_path / "octahedron.id.npy") >= 0
    rows, columns = np.nonzero(drawn)
    # the bounding sphere (radius 1) fills the view, and the octahedron's corners lie on it
    assert max(np.ptp(rows), np.ptp(columns)) > 0.6 * 64
    assert abs(rows.mean() - 31.5) < 8 and abs(columns.mean() - 31.5) < 8
    red = image[drawn]
    assert np.all(red[:, 0] > red[:, 1]) and np.all(red[:, 0] > red[:, 2])  # Kd from the MTL


def test_a_mesh_file_with_gltf_materials_is_written_srgb_unless_told_otherwise(tmp_path, capsys):
    import assets
    from raster.viewer.inputs import open_input

    assets.write_three_meshes_glb(tmp_path / "three.glb")
    scene = jobs.mesh_scene(raster.load_asset(tmp_path / "three.glb"), 48, 48)
    for given, space in (((), "srgb"), (("--color-space", "linear"), "linear")):
        status, _, err = run(capsys, "render", tmp_path / "three.glb", "--width", "48", "--height", "48",
                             *given, "-o", tmp_path / f"{space}.png")
        assert status == 0, err
        expected = raster.Renderer(48, 48, color_space=space).render(scene).color
        assert np.array_equal(iio.imread(tmp_path / f"{space}.png"), expected), space
    assert open_input(str(tmp_path / "three.glb")).color_space == "srgb"  # the viewer shows it so too
    (tmp_path / "octahedron.obj").write_text(OCTAHEDRON)  # the lecture's Material: linear, as before
    assert open_input(str(tmp_path / "octahedron.obj")).color_space == "linear"


def test_a_mesh_file_without_material_is_neutral_grey(tmp_path, capsys):
    import trimesh

    trimesh.creation.box(extents=(1.0, 2.0, 0.5)).export(tmp_path / "brick.stl")
    status, _, err = run(capsys, "render", tmp_path / "brick.stl", "--width", "48", "--height", "48",
                         "-o", tmp_path / "brick.png")
    assert status == 0, err
    image = iio.imread(tmp_path / "brick.png").astype(int)
    drawn = np.any(image < 250, axis=2)
    assert drawn.mean() > 0.1
    assert np.all(np.abs(image[drawn] - image[drawn].mean(axis=1, keepdims=True)) <= 1)


def test_an_unreadable_mesh_file_is_reported(tmp_path, capsys):
    (tmp_path / "junk.ply").write_text("not a mesh")
    status, _, err = run(capsys, "render", tmp_path / "junk.ply", "-o", tmp_path / "{name}.png")
    assert status == 1 and err.startswith(f"raster render: {tmp_path / 'junk.ply'}: ")
    assert not (tmp_path / "junk.png").exists()


# ---------------------------------------------------------------- info, demo, progress

def test_info_describes_a_scene_and_a_mesh(tmp_path, capsys):
    (tmp_path / "octahedron.obj").write_text(OCTAHEDRON)
    scene = scene_file(tmp_path)
    status, out, err = run(capsys, "info", scene, tmp_path / "octahedron.obj")
    assert status == 0, err
    assert f"{scene}: scene file, 48x40" in out
    assert "objects: 1, 16 triangles" in out and "lights: 1" in out
    assert "directional from (1, 1, 1), camera space" in out
    assert "material: phong shading, blinn-phong" in out and "diffuse (1, 0.5, 0.2)" in out
    assert "world bounds: (-0.316497, -0.816497, -1) .. (1.3165, " in out  # moved by translate
    # normals = "auto": the octahedron's faces meet at 109 degrees, so each of its 6 corners is split 4 ways
    assert "octahedron: 8 triangles, 24 vertices, world bounds (-1, -1, -1) .. (1, 1, 1)" in out
    assert not list(tmp_path.glob("*.png"))


def test_info_lists_each_lights_shadows(tmp_path, capsys):
    path = tmp_path / "lit.toml"
    path.write_text('[[lights]]\nposition = [0, 1, 0, 0]\nshadows = true\n'
                    '[[lights]]\nposition = [0, 2, 1, 1]\nshadows = true\nshadow_resolution = 512\n'
                    'shadow_softness = 2.5\n'
                    '[[lights]]\nposition = [1, 1, 1, 0]\n'
                    '[[objects]]\nmesh = { primitive = "box" }\n')
    status, out, err = run(capsys, "info", path)
    assert status == 0, err
    assert "    [0] directional from (0, 1, 0), world space; " in out and "; shadows: 2048x2048 map, softness 1\n" in out
    assert "; shadows: 512x512 cube map, softness 2.5\n" in out
    assert out.count("; no shadows\n") == 1


def test_info_reports_a_broken_file(tmp_path, capsys):
    broken = scene_file(tmp_path, "broken", "[[objects]]\nmesh = { primitive = 'box', colour = 1 }\n")
    status, out, err = run(capsys, "info", broken)
    assert status == 1 and out == ""
    assert err.strip() == (f"raster info: {broken}: objects[0].mesh.colour: unknown key; "
                           f"expected one of primitive, size")


def test_demo_still_works(tmp_path, capsys):
    status, _, err = run(capsys, "demo", "-o", tmp_path / "demo.png", "--size", "16")
    assert status == 0, err
    assert np.array_equal(iio.imread(tmp_path / "demo.png"), shaded_spheres(16))


def test_version(capsys):
    from importlib.metadata import version

    assert main(["--version"]) == 0  # argparse's exit is turned into the status, once stdout is flushed
    out, _ = capsys.readouterr()
    assert out.startswith(f"raster {raster.__version__} (Python ")
    assert raster.__version__ == version("raster")  # the package metadata and the module agree


def test_progress_bar_on_a_terminal(tmp_path, capsys, monkeypatch):
    class Terminal(io.StringIO):
        def isatty(self):
            return True

    terminal = Terminal()
    monkeypatch.setattr(sys, "stderr", terminal)
    scene = scene_file(tmp_path)
    assert main(["render", str(scene), "--frames", "3", "-o", str(tmp_path / "f{frame}.png")]) == 0
    shown = terminal.getvalue()
    assert "3/3" in shown and "img/s" in shown
    assert shown.rstrip().splitlines()[-1].startswith("raster render: rendered 3 images")


def test_quiet_prints_nothing_when_all_is_well(tmp_path, capsys):
    status, out, err = run(capsys, "render", scene_file(tmp_path), "--quiet", "-o", tmp_path / "a.png")
    assert status == 0 and out == "" and err == ""


# ---------------------------------------------------------------- real processes

@pytest.mark.slow  # two raster processes
def test_user_errors_are_one_line_without_traceback_unless_debug(tmp_path):
    broken = scene_file(tmp_path, "broken", "[render]\nwidth = \n")
    command = [sys.executable, "-m", "raster", "render", str(broken), "-o", str(tmp_path / "{name}.png")]
    result = subprocess.run(command, capture_output=True, text=True, timeout=120)
    assert result.returncode == 1
    assert result.stderr.strip() == f"raster render: {broken}: line 2, column 9: TOML syntax error: Invalid value"
    debug = subprocess.run(command + ["--debug"], capture_output=True, text=True, timeout=120)
    assert debug.returncode == 1 and "Traceback" in debug.stderr
    assert list(tmp_path.glob("*.png")) == []


@pytest.mark.slow  # two raster processes
@pytest.mark.skipif(shutil.which("raster") is None, reason="the package is not installed (pip install -e .)")
def test_the_console_script(tmp_path):
    result = subprocess.run(["raster", "render", str(scene_file(tmp_path)), "--quiet", "-o",
                             str(tmp_path / "x.png")], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert iio.imread(tmp_path / "x.png").shape == (40, 48, 3)
    usage = subprocess.run(["raster", "render"], capture_output=True, text=True, timeout=120)
    assert usage.returncode == 2 and len(usage.stderr.strip().splitlines()) == 1


# ---------------------------------------------------------------- anti-aliasing, alpha, colour space

def test_samples_alpha_and_colour_space_from_the_command_line(tmp_path, capsys):
    path = scene_file(tmp_path)
    status, _, err = run(capsys, "render", path, "-o", tmp_path / "aa.png", "--samples", "4", "--alpha",
                         "--color-space", "srgb")
    assert status == 0, err
    scene, width, height = raster.load_scene(path)
    expected = raster.Renderer(width, height, samples=4, color_space="srgb", alpha=True).render(scene)
    assert np.array_equal(iio.imread(tmp_path / "aa.png"), expected.rgba)


def test_samples_alpha_and_colour_space_from_the_scene_file(tmp_path, capsys):
    path = scene_file(tmp_path, text=BALL.replace("[render]\n", '[render]\nsamples = 8\nalpha = true\n'
                                                                  'color_space = "srgb"\n'))
    loaded = raster.load_scene(path)
    assert (loaded.samples, loaded.color_space, loaded.alpha) == (8, "srgb", True)
    status, _, err = run(capsys, "render", path, "-o", tmp_path / "file.png")
    assert status == 0, err
    assert np.array_equal(iio.imread(tmp_path / "file.png"), loaded.renderer().render(loaded.scene).rgba)
    # the command line's word is the last
    status, _, err = run(capsys, "render", path, "-o", tmp_path / "one.png", "--samples", "1")
    assert status == 0, err
    one = raster.Renderer(loaded.width, loaded.height, samples=1, color_space="srgb", alpha=True)
    assert np.array_equal(iio.imread(tmp_path / "one.png"), one.render(loaded.scene).rgba)


def test_bad_anti_aliasing_settings_are_usage_errors(tmp_path, capsys):
    path = scene_file(tmp_path)
    for argv, message in ((["--samples", "3"], "invalid choice: 3"), (["--color-space", "rgb"], "invalid choice"),
                          (["--alpha", "-o", str(tmp_path / "x.jpg")], "--alpha writes the coverage")):
        status, _, err = run(capsys, "render", path, *argv)
        assert status == 2 and message in err, err
    bad = scene_file(tmp_path, "bad", BALL.replace("[render]\n", '[render]\nsamples = 5\ncolor_space = "rgb"\n'))
    status, _, err = run(capsys, "render", bad, "-o", tmp_path / "bad.png")
    assert status == 1
    assert "render.samples: must be one of 1, 2, 4, 8, 16; got 5" in err
    assert "render.color_space: must be one of 'linear', 'srgb'; got 'rgb'" in err
