"""Every writer leaves a whole file or none: a full disk (a real small tmpfs, where this machine lets us
mount one), an encoder that fails, a killed run. Checked through the command line's real processes (what
a user sees on stderr, the exit status, what is left on disk, what a rerun does) and through Frame.save and
raster.output directly; plus the temporaries' names and their cleanup."""

import errno
import json
import os
import pathlib
import subprocess
import sys

import imageio.v3 as iio
import imageio_ffmpeg
import numpy as np
import pytest

import raster
from commands import run
from compare import assert_same_tree, leftovers
from raster.io import output
from scenes import BALL, GALLERY, dataset_spec, scene_file

# The test scene at 320x240: its PNG, JPEG, GIF, MP4 and AOVs are each more than a few KiB, so that a disk
# with 4 KiB free takes part of them (the case that left a truncated file under the final name).
BIG_SCENE = BALL.replace("width = 48", "width = 320").replace("height = 40", "height = 240")
TMPFS_BYTES = 2 * 1024 * 1024


def raster_process(*argv, **kwargs):
    return subprocess.run([sys.executable, "-m", "raster", *map(str, argv)], capture_output=True, text=True,
                          timeout=300, **kwargs)


def message_lines(err):
    """stderr without the notice of a cold Numba cache."""
    return [line for line in err.strip().splitlines() if not line.startswith("raster: compiling")]


@pytest.fixture
def small_disk(tmp_path):
    """A folder on a tmpfs of TMPFS_BYTES, with `fill(free)` to leave only `free` bytes of it free."""
    folder = tmp_path / "disk"
    folder.mkdir()
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={TMPFS_BYTES}", "tmpfs", str(folder)],
                             capture_output=True, text=True)
    if mounted.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here (needs root and a mount namespace that allows it): "
                    f"{mounted.stderr.strip() or mounted.returncode}")

    class Disk:
        path = folder

        @staticmethod
        def fill(free):
            """Write a filler file until at most `free` bytes are left (tmpfs counts whole 4 KiB pages)."""
            with open(folder / "filler", "ab") as file:
                while os.statvfs(folder).f_bavail * os.statvfs(folder).f_frsize > free:
                    try:
                        file.write(b"\0" * 4096)
                        file.flush()
                    except OSError as exc:
                        assert exc.errno == errno.ENOSPC
                        break

        @staticmethod
        def empty():
            (folder / "filler").unlink()

    try:
        yield Disk
    finally:
        subprocess.run(["umount", "-l", str(folder)], check=True)


# Each output and the files it writes: (arguments, files written under their final names)
KINDS = {
    "jpeg": (["-o", "{name}.jpg"], ["ball.jpg"]),
    "png": (["-o", "{name}.png"], ["ball.png"]),
    "gif": (["-o", "{name}.gif", "--frames", "12"], ["ball.gif"]),
    "mp4": (["-o", "{name}.mp4", "--frames", "30"], ["ball.mp4"]),
    "aov-npy-and-16-bit-png": (["-o", "{name}.png", "--aov", "depth,id"],
                               ["ball.png", "ball.depth.npy", "ball.depth.png", "ball.id.npy"]),
    "aov-normal-png": (["-o", "{name}.png", "--aov", "normal"], ["ball.png", "ball.normal.png"]),
}


def check_whole(path, frames):
    """The file reads back as a whole image or animation of `frames` frames."""
    if path.suffix == ".npy":
        assert np.load(path).shape == (240, 320)
    elif path.suffix == ".mp4":
        assert sum(1 for _ in imageio_ffmpeg.read_frames(str(path))) - 1 == frames  # the first item: metadata
    elif path.suffix == ".gif":
        assert iio.imread(path).shape == (frames, 240, 320, 3)
    else:
        assert iio.imread(path).shape[:2] == (240, 320)


@pytest.mark.slow  # full disk: a tmpfs mounted and filled (root only); two raster processes each
@pytest.mark.parametrize("free", [0, 4096], ids=["full", "4KiB-free"])
@pytest.mark.parametrize("kind", list(KINDS))
def test_a_full_disk_fails_the_input_leaves_nothing_and_the_rerun_renders_it(tmp_path, small_disk, kind, free):
    scene = scene_file(tmp_path, "ball", BIG_SCENE)
    arguments, files = KINDS[kind]
    arguments = [a if not a.startswith("{name}") else str(small_disk.path / a) for a in arguments]
    frames = int(arguments[arguments.index("--frames") + 1]) if "--frames" in arguments else 1
    small_disk.fill(free)
    result = raster_process("render", scene, *arguments)
    lines = message_lines(result.stderr)
    assert result.returncode == 1, result.stderr
    # One line: the input, the file being written (its final name) and the cause; nothing else, no
    # "Exception ignored", no ffmpeg output
    assert len(lines) == 1 and "No space left on device" in lines[0], result.stderr
    assert lines[0].startswith(f"raster render: {scene}: cannot write {small_disk.path}/ball."), lines
    written = lines[0].split("cannot write ")[1].split(":")[0]
    assert os.path.basename(written) in files
    # No partial file, no temporary: what fitted before the failing file is there whole, that file is not
    left = sorted(p.name for p in small_disk.path.iterdir() if p.name != "filler")
    assert set(left) <= set(files) - {os.path.basename(written)}, left
    for name in left:
        check_whole(small_disk.path / name, frames)
    small_disk.empty()
    result = raster_process("render", scene, *arguments)  # the rerun skips nothing: nothing was complete
    assert result.returncode == 0 and "skipped" not in result.stderr, result.stderr
    assert sorted(p.name for p in small_disk.path.iterdir()) == sorted(files)
    for name in files:
        check_whole(small_disk.path / name, frames)


@pytest.mark.slow  # full disk: a tmpfs mounted and filled (root only)
def test_frame_save_on_a_full_disk_raises_naming_the_file_and_leaves_nothing(small_disk):
    frame = raster.render(raster.load_scene(GALLERY / "shaded_sphere2.toml")
                          .scene, 320, 240)
    small_disk.fill(0)
    for name in ("a.png", "a.jpg", "a.bmp"):
        target = small_disk.path / name
        with pytest.raises(OSError) as caught:
            frame.save(target)
        assert caught.value.errno == errno.ENOSPC and caught.value.filename == str(target)
        assert sorted(p.name for p in small_disk.path.iterdir()) == ["filler"]


@pytest.mark.slow  # full disk: a tmpfs mounted and filled (root only)
def test_every_writer_on_a_full_disk_raises_naming_its_file(small_disk):
    small_disk.fill(0)
    pixels = np.random.default_rng(0).integers(0, 255, (64, 64, 3), dtype=np.uint8)
    writers = {"a.png": lambda p: output.write_image(p, pixels), "a.jpg": lambda p: output.write_image(p, pixels),
               "a16.png": lambda p: output.write_image(p, pixels[:, :, 0].astype(np.uint16) * 257),
               "a.npy": lambda p: output.write_array(p, pixels), "a.json": lambda p: output.write_bytes(p, b"{}" * 9999)}
    for name, write in writers.items():
        target = str(small_disk.path / name)
        with pytest.raises(OSError) as caught:
            write(target)
        assert caught.value.errno == errno.ENOSPC and caught.value.filename == target, name
    assert sorted(p.name for p in small_disk.path.iterdir()) == ["filler"]


@pytest.mark.slow  # full disk: a tmpfs mounted and filled (root only)
def test_the_dataset_index_on_a_full_disk_is_not_left_truncated(small_disk):
    from raster.dataset.index import COLUMNS, write_index

    row = dict({column: None for column in COLUMNS},  # an AOV's file not asked for, and no objects' counts
               input="a.obj", name="a", view=0, image="a/0000.png", width=8, height=8, K=np.eye(3).tolist(),
               world_from_camera=np.eye(4).tolist(), near=0.1, far=10.0, seed=0, object_names={0: "a"})
    small_disk.fill(0)
    with pytest.raises(OSError) as caught:
        write_index(str(small_disk.path), [dict(row, view=v) for v in range(2000)])
    assert caught.value.errno == errno.ENOSPC and caught.value.filename.startswith(str(small_disk.path / "index."))
    assert sorted(p.name for p in small_disk.path.iterdir()) == ["filler"]


@pytest.mark.slow  # full disk: a tmpfs mounted and filled (root only); three raster dataset processes
@pytest.mark.parametrize("room", ["full", "64KiB", "mid-run"])
def test_a_dataset_on_a_full_disk_fails_in_one_line_each_leaves_whole_files_and_the_rerun_completes(
        tmp_path, small_disk, room):
    # full: not even OUT's lock fits, nothing can start (status 2); 64 KiB: less than the images' least
    # size, said before anything renders (status 2); mid-run: 40 KiB short of the files as written (more
    # than their least size), so the disk fills while rendering (status 1)
    spec = dataset_spec(tmp_path, "[dataset]\ninputs = 'meshes/*.obj'\naov = ['depth', 'normal', 'id']\n"
                              "width = 96\nheight = 64\n[views]\ncount = 6\n")
    reference = tmp_path / "reference"
    assert raster_process("dataset", spec, "-o", reference, "--single-process", "--quiet").returncode == 0
    pages = sum(-(-p.stat().st_size // 4096) * 4096 for p in reference.rglob("*") if p.is_file())
    out = small_disk.path / "out"
    small_disk.fill({"full": 0, "64KiB": 64 * 1024, "mid-run": pages - 10 * 4096}[room])
    result = raster_process("dataset", spec, "-o", out, "--single-process", "--quiet")
    lines = message_lines(result.stderr)
    assert len(lines) == 1, result.stderr
    if room == "full":
        assert result.returncode == 2
        assert lines[0] == f"raster dataset: cannot write the lock {out}/.raster-dataset.lock: No space left on device"
    elif room == "64KiB":
        assert result.returncode == 2
        assert lines[0].startswith("raster dataset: 6 images to render need at least ") and \
            lines[0].endswith(f"but {out} has 61,440 bytes free"), lines
    else:
        assert result.returncode == 1, result.stderr
        assert lines[0].startswith(f"raster dataset: cannot write {out}/"), lines
        assert lines[0].endswith(": No space left on device"), lines
    for path in out.rglob("*"):  # what fitted is whole; nothing else is there
        assert output.TEMPORARY_MARK not in path.name
        if path.suffix == ".npy":
            np.load(path)
        elif path.suffix == ".png":
            iio.imread(path)
        elif path.suffix in (".json", ".jsonl"):
            [json.loads(line) for line in path.read_text().splitlines()]
    small_disk.empty()
    result = raster_process("dataset", spec, "-o", out, "--single-process", "--quiet")
    assert result.returncode == 0, result.stderr
    assert_same_tree(out, reference)


# ---------------------------------------------------------------- the encoders' own failures

def test_an_ffmpeg_failure_is_an_error_naming_the_file_never_output_on_the_terminal(tmp_path, monkeypatch):
    # ffmpeg refuses the stream (an option it does not know): its exit status is checked, its messages kept
    real = output._Ffmpeg.__init__

    def broken(self, path, fps, width, height):
        monkeypatch.setattr(output.subprocess, "Popen", lambda command, **kw: real_popen(
            command[:1] + ["-no-such-option"] + command[1:], **kw))
        real(self, path, fps, width, height)

    real_popen = subprocess.Popen
    monkeypatch.setattr(output._Ffmpeg, "__init__", broken)
    target = tmp_path / "a.mp4"
    with pytest.raises(OSError) as caught, output.atomic_output(str(target)) as temporary:
        animation = output.Animation(temporary, 24.0, 32, 32)
        animation.add(np.zeros((32, 32, 3), np.uint8))
        animation.close()
    assert caught.value.filename == str(target) and "ffmpeg failed (exit status" in caught.value.strerror
    assert "no-such-option" in caught.value.strerror
    assert list(tmp_path.iterdir()) == []


# ---------------------------------------------------------------- /dev/full and closed pipes

@pytest.mark.slow  # a raster process each (about 1 s)
@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="no /dev/full here")
@pytest.mark.parametrize("argv", [["info", "SCENE"], ["--version"], ["render", "--help"], ["info", "--help"]],
                         ids=["info", "version", "help", "info-help"])
def test_standard_output_on_a_full_device_is_one_line_and_status_1(tmp_path, argv):
    scene = scene_file(tmp_path)
    with open("/dev/full", "w") as full:
        result = subprocess.run([sys.executable, "-m", "raster", *[str(scene) if a == "SCENE" else a for a in argv]],
                                stdout=full, stderr=subprocess.PIPE, text=True, timeout=300)
    assert result.returncode == 1, result.stderr
    assert message_lines(result.stderr) == ["raster: cannot write to standard output: No space left on device"]


@pytest.mark.slow  # a raster process each (about 1 s)
@pytest.mark.parametrize("argv", [["info", "SCENES"], ["--version"], ["render", "--help"]],
                         ids=["info", "version", "help"])
def test_a_closed_pipe_ends_the_command_quietly_with_status_141(tmp_path, argv):
    scenes = [str(scene_file(tmp_path, f"s{k}")) for k in range(3)]
    command = [sys.executable, "-m", "raster"] + [b for a in argv for b in (scenes if a == "SCENES" else [a])]
    read, write = os.pipe()
    os.close(read)  # the reader has gone before the first line: `raster info ... | head -0`
    with os.fdopen(write, "w") as pipe:
        result = subprocess.run(command, stdout=pipe, stderr=subprocess.PIPE, text=True, timeout=300)
    assert result.returncode == 141 and message_lines(result.stderr) == [], result.stderr


@pytest.mark.slow  # a raster process behind a shell pipe
def test_info_into_head_prints_the_first_line_and_stops_quietly(tmp_path):
    scenes = [str(scene_file(tmp_path, f"s{k}")) for k in range(40)]
    shell = subprocess.run(f"{sys.executable} -m raster info {' '.join(scenes)} | head -1; "
                           f"echo \"status ${{PIPESTATUS[0]}}\" >&2", shell=True, executable="/bin/bash",
                           capture_output=True, text=True, timeout=300)
    assert shell.stdout == f"{scenes[0]}: scene file, 48x40, background (1, 1, 1)\n"
    assert message_lines(shell.stderr)[-1] in ("status 141", "status 0"), shell.stderr  # 0: all fit in the pipe
    assert "Traceback" not in shell.stderr and "Exception" not in shell.stderr


# ---------------------------------------------------------------- Frame.save

@pytest.mark.parametrize("name", ["x.txt", "x", "x.tif", "x.gif", "x.mp4"])
def test_frame_save_of_an_unsupported_suffix_names_the_supported_ones(tmp_path, name):
    frame = raster.render(raster.load_scene(GALLERY / "shaded_sphere2.toml")
                          .scene, 16, 16)
    with pytest.raises(raster.RasterError, match=r"expected one of \.png, \.jpg, \.jpeg, \.bmp") as caught:
        frame.save(tmp_path / name)
    assert repr(str(tmp_path / name)) in str(caught.value)
    assert list(tmp_path.iterdir()) == []


def test_frame_save_writes_each_supported_suffix_whole(tmp_path):
    frame = raster.render(raster.load_scene(GALLERY / "shaded_sphere2.toml")
                          .scene, 40, 30)
    for suffix in raster.image.SAVE_SUFFIXES:
        frame.save(tmp_path / f"a{suffix}")
        back = iio.imread(tmp_path / f"a{suffix}")
        assert back.shape == (30, 40, 3)
        if suffix in (".png", ".bmp"):  # lossless
            assert np.array_equal(back, frame.color)
    frame.save(tmp_path / "rgba.png", alpha=True)
    assert np.array_equal(iio.imread(tmp_path / "rgba.png"), frame.rgba)
    with pytest.raises(raster.RasterError, match="alpha=True needs a .png"):
        frame.save(tmp_path / "rgba.bmp", alpha=True)
    assert leftovers(tmp_path) == []


# ---------------------------------------------------------------- temporaries: names and cleanup

def test_temporaries_are_short_and_recognisable_whatever_the_final_name(tmp_path):
    for stem in ("a", "b" * 245, "é" * 120):
        target = tmp_path / f"{stem}.png"
        with output.atomic_output(str(target)) as temporary:
            name = os.path.basename(temporary)
            assert name.startswith(".") and output.TEMPORARY_MARK in name and name.endswith(".png")
            assert len(name) <= 100 and len(os.fsencode(name)) <= 255
            assert output._temporary_pid(name) == os.getpid()
            pathlib.Path(temporary).write_bytes(b"whole")
        assert target.read_bytes() == b"whole"
    assert leftovers(tmp_path) == []


def test_a_scene_named_with_245_characters_renders(tmp_path, capsys):
    scene = scene_file(tmp_path, "n" * 245)
    status, _, err = run(capsys, "render", scene, "-o", tmp_path / "out" / "{name}.png", "--aov", "depth")
    assert status == 0, err
    assert sorted(len(p.name) for p in (tmp_path / "out").iterdir()) == [249, 255, 255]  # .png, .depth.{npy,png}


def dead_pid():
    process = subprocess.Popen([sys.executable, "-c", "pass"])
    process.wait()
    return process.pid


def test_a_rerun_removes_the_temporaries_a_killed_run_left_and_only_those(tmp_path, capsys):
    scene = scene_file(tmp_path)
    out = tmp_path / "out"
    out.mkdir()
    live = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        stale = [out / f".ball.{dead_pid()}-abcd1234{output.TEMPORARY_MARK}.png",
                 out / f".ball_0001.{dead_pid()}-x_9y8z7w{output.TEMPORARY_MARK}.png"]
        kept = [out / f".ball.{live.pid}-abcd1234{output.TEMPORARY_MARK}.png",  # a run still writing
                out / ".ball.123-notours.tmp.png", out / "notes.txt"]
        for path in stale + kept:
            path.write_bytes(b"half")
        status, _, err = run(capsys, "render", scene, "-o", out / "{name}.png")
        assert status == 0, err
        assert sorted(p.name for p in out.iterdir()) == sorted([p.name for p in kept] + ["ball.png"])
    finally:
        live.kill()
        live.wait()


@pytest.mark.slow  # two raster processes, one killed
def test_a_killed_write_leaves_only_a_temporary_the_rerun_removes(tmp_path):
    # A process killed with SIGKILL halfway through a file: nothing under the final name, and the rerun
    # removes its temporary and writes the file.
    scene = scene_file(tmp_path)
    out = tmp_path / "out"
    # os.write is the module's, shared by everything: only a write into the output's temporary dies (others,
    # such as tempfile's probe of its folder when the engine first loads, go through)
    program = ("import os, signal, sys\n"
               "from raster import cli\n"
               "from raster.io import output\n"
               "def die(handle, data):\n"
               "    if output.TEMPORARY_MARK not in os.readlink(f'/proc/self/fd/{handle}'):\n"
               "        return os.write_original(handle, data)\n"
               "    os.write_original(handle, data[:100]); os.kill(os.getpid(), signal.SIGKILL)\n"
               "os.write_original = os.write\n"
               "output.os.write = die\n"
               "sys.exit(cli.main(sys.argv[1:]))\n")
    killed = subprocess.run([sys.executable, "-c", program, "render", str(scene), "-o", str(out / "{name}.png")],
                            capture_output=True, text=True, timeout=300)
    assert killed.returncode == -9
    left = [p.name for p in out.iterdir()]
    assert len(left) == 1 and output.TEMPORARY_MARK in left[0] and not (out / "ball.png").exists()
    result = raster_process("render", scene, "-o", out / "{name}.png")
    assert result.returncode == 0 and "rendered 1 image" in result.stderr, result.stderr
    assert [p.name for p in out.iterdir()] == ["ball.png"]


def test_remove_temporaries_keeps_this_processes_and_other_live_ones(tmp_path):
    mine = tmp_path / f".a.{os.getpid()}-abcdefgh{output.TEMPORARY_MARK}.npy"
    theirs = tmp_path / f".a.{dead_pid()}-abcdefgh{output.TEMPORARY_MARK}"
    for path in (mine, theirs):
        path.write_bytes(b"")
    assert output.remove_temporaries(str(tmp_path)) == [str(theirs)]
    assert output.remove_temporaries(str(tmp_path / "missing")) == []
    assert output.remove_temporaries(str(tmp_path), stale_only=False) == [str(mine)]

