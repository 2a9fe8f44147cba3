"""Only regular files are read (raster.inputs): FIFOs, devices, sockets and folders are refused, wherever
a path reaches raster (a scene file, a mesh file, a texture, a glTF buffer or image uri, an OBJ's
mtllib and map_Kd), and no file is read beyond its size bound.

A FIFO with no writer blocks an ordinary open() forever, so the cases run in a child process with a
timeout: a hang fails the case instead of hanging the suite. The child's address space is capped, so
that reading /dev/zero without end fails quickly rather than filling the machine's memory.
"""

import json
import os
import socket
import subprocess
import sys
import textwrap
import warnings

import pytest

import assets
import raster
from raster import MeshFileError, SceneFileError, TextureError
from raster.io.inputs import InputError, read_input

TIMEOUT = 120  # seconds for the child to import raster and run every case; each case alone is instant
ADDRESS_SPACE = 8 * 2**30  # the child's cap: raster and numba need ~2 GiB of it

CHILD = textwrap.dedent("""
    import json, resource, sys, warnings
    resource.setrlimit(resource.RLIMIT_AS, ({cap}, {cap}))
    import raster
    for name, code in json.loads(sys.argv[1]):
        with warnings.catch_warnings(record=True) as said:
            warnings.simplefilter("always")
            try:
                exec(code)
                outcome = ["ok", "; ".join(str(w.message) for w in said)]
            except BaseException as exc:
                outcome = [type(exc).__name__, str(exc)]
        print(json.dumps([name] + outcome), flush=True)
""")


def gltf_text(buffer_uri, image_uri=None):
    """A .gltf of one triangle whose buffer (and texture image, if given) are files beside it."""
    document = {
        "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                       "min": [0, 0, 0], "max": [1, 1, 0]}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}],
        "buffers": [{"uri": buffer_uri, "byteLength": 36}],
    }
    if image_uri:
        document["meshes"][0]["primitives"][0]["material"] = 0
        document["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]
        document["textures"] = [{"source": 0}]
        document["images"] = [{"uri": image_uri}]
    return json.dumps(document)


TRIANGLE = bytes(bytearray(b"\0" * 12) + bytearray(b"\0\0\x80?" + b"\0" * 8) + bytearray(b"\0" * 4 + b"\0\0\x80?"
                                                                                            + b"\0" * 4))


@pytest.fixture(scope="module")
def special(tmp_path_factory):
    """A folder of FIFOs (each under a name a reader would accept), links to /dev/zero, a socket, and
    files that reference FIFOs; the socket stays bound while the module's tests run."""
    folder = tmp_path_factory.mktemp("special")
    for name in ("pipe.toml", "pipe.obj", "pipe.png", "pipe.bin", "pipe.mtl"):
        os.mkfifo(folder / name)
    os.symlink("/dev/zero", folder / "zero.toml")
    os.symlink("/dev/zero", folder / "zero.obj")
    server = socket.socket(socket.AF_UNIX)
    server.bind(str(folder / "socket.toml"))
    (folder / "triangle.bin").write_bytes(TRIANGLE)
    (folder / "buffer_pipe.gltf").write_text(gltf_text("pipe.bin"))
    (folder / "image_pipe.gltf").write_text(gltf_text("triangle.bin", "pipe.png"))
    obj = assets.write_two_material_obj(folder)
    (folder / "mtl_pipe.obj").write_text(obj.read_text().replace("mtllib two.mtl", "mtllib pipe.mtl"))
    (folder / "texture_pipe.mtl").write_text(assets.MTL_TWO_MATERIALS.replace("quadrants.png", "pipe.png"))
    (folder / "texture_pipe.obj").write_text(obj.read_text().replace("mtllib two.mtl", "mtllib texture_pipe.mtl"))
    for name, table in (("mesh_pipe.toml", 'mesh = "pipe.obj"'),
                        ("texture_pipe.toml", 'mesh = "two.obj"\n[objects.material]\ndiffuse_texture = "pipe.png"')):
        (folder / name).write_text(f"[[objects]]\n{table}\n")
    yield folder
    server.close()


CASES = {  # name: (code run in the child, folder-relative paths formatted in; what it must give)
    "scene FIFO": ("raster.load_scene('{f}/pipe.toml')", "SceneFileError",
                   "{f}/pipe.toml: is a FIFO (named pipe), not a regular file"),
    "scene /dev/zero": ("raster.load_scene('{f}/zero.toml')", "SceneFileError",
                        "{f}/zero.toml: is a character device, not a regular file"),
    "scene socket": ("raster.load_scene('{f}/socket.toml')", "SceneFileError",
                     "{f}/socket.toml: is a socket, not a regular file"),
    "mesh FIFO": ("raster.load_mesh('{f}/pipe.obj')", "MeshFileError",
                  "load_mesh: {f}/pipe.obj is a FIFO (named pipe), not a regular file"),
    "mesh /dev/zero": ("raster.load_asset('{f}/zero.obj')", "MeshFileError",
                       "load_asset: {f}/zero.obj is a character device, not a regular file"),
    "texture FIFO": ("raster.Texture('{f}/pipe.png')", "TextureError",
                     "Texture: {f}/pipe.png is a FIFO (named pipe), not a regular file"),
    "glTF buffer uri FIFO": ("raster.load_mesh('{f}/buffer_pipe.gltf')", "MeshFileError",
                             "load_mesh: cannot read {f}/buffer_pipe.gltf: {f}/pipe.bin is a FIFO (named pipe)"),
    # trimesh drops a texture it cannot read; the triangle is still drawn, and the loss is said
    "glTF image uri FIFO": ("assert len(raster.load_mesh('{f}/image_pipe.gltf').faces) == 1", "ok",
                            "'pipe.png': is a FIFO (named pipe), not a regular file (drawn untextured)"),
    "OBJ mtllib FIFO": ("raster.load_asset('{f}/mtl_pipe.obj')", "ok",
                        "mtllib pipe.mtl: is a FIFO (named pipe), not a regular file (materials dropped)"),
    "OBJ map_Kd FIFO": ("raster.load_asset('{f}/texture_pipe.obj')", "ok",
                        "map_Kd pipe.png of material 'painted': cannot be read: is a FIFO (named pipe), not a regular "
                        "file (drawn untextured)"),
    "scene's mesh FIFO": ("raster.load_scene('{f}/mesh_pipe.toml')", "SceneFileError",
                          "objects[0].mesh: {f}/pipe.obj is a FIFO (named pipe), not a regular file"),
    "scene's texture FIFO": ("raster.load_scene('{f}/texture_pipe.toml')", "SceneFileError",
                             "objects[0].material.diffuse_texture: {f}/pipe.png is a FIFO (named pipe)"),
}


@pytest.fixture(scope="module")
def outcomes(special):
    """Every case's [error type or "ok", message or warnings], run in one child process."""
    cases = [[name, code.format(f=special)] for name, (code, _, _) in CASES.items()]
    try:
        done = subprocess.run([sys.executable, "-c", CHILD.format(cap=ADDRESS_SPACE), json.dumps(cases)],
                              capture_output=True, text=True, timeout=TIMEOUT, env=os.environ | {
                                  "NUMBA_NUM_THREADS": "1"}).stdout
    except subprocess.TimeoutExpired as exc:  # the cases before the one that hung still count
        done = (exc.stdout or b"").decode()
    return {line[0]: line[1:] for line in map(json.loads, done.splitlines())}


@pytest.mark.slow  # one child process runs the cases, so that a hang cannot stop the suite
@pytest.mark.parametrize("name", CASES)
def test_special_files_are_refused_without_hanging(special, outcomes, name):
    _, kind, message = CASES[name]
    assert name in outcomes, f"{name}: hung (or the child died) before it could answer"
    got_kind, got_message = outcomes[name]
    assert got_kind == kind and message.format(f=special) in got_message, outcomes[name]


def test_a_path_swapped_for_a_fifo_after_its_check_is_refused_on_the_opened_descriptor(tmp_path, monkeypatch):
    # The check before opening sees a regular file; the FIFO put in its place is what os.open opens.
    path, fifo = tmp_path / "scene.toml", tmp_path / "fifo"
    path.write_text("")
    os.mkfifo(fifo)
    real_open = os.open

    def swapping_open(name, flags, *args):
        if os.fspath(name) == str(path):
            os.replace(fifo, path)
        return real_open(name, flags, *args)

    monkeypatch.setattr(os, "open", swapping_open)
    with pytest.raises(SceneFileError, match=f"{path}: is a FIFO"):
        raster.load_scene(path)


def test_sizes_are_bounded_before_and_while_reading(tmp_path):
    path = tmp_path / "big.toml"
    with open(path, "wb") as file:
        file.truncate(5 * 2**20)  # sparse: nothing is written, and nothing should be read
    with pytest.raises(SceneFileError, match=f"{path}: is 5,242,880 bytes; a scene file may be at most "
                                             f"4,194,304 bytes here"):
        raster.load_scene(path)
    small = tmp_path / "small.obj"
    small.write_bytes(b"v 0 0 0\n" * 4)
    assert read_input(small, "a mesh file", 32) == b"v 0 0 0\n" * 4
    with pytest.raises(InputError, match=r"small.obj is 32 bytes; a mesh file may be at most 31 bytes here"):
        read_input(small, "a mesh file", 31)
    # /proc's files are regular but say they have 0 bytes: the bound holds on what is read, too
    with pytest.raises(InputError, match=r"/proc/self/status has more than 10 bytes \(its size said 0\)"):
        read_input("/proc/self/status", "a status", 10)
    assert read_input("/proc/self/status", "a status", 2**20).startswith(b"Name:")


def test_unreadable_and_missing_files_name_the_path(tmp_path):
    locked = tmp_path / "locked.obj"
    locked.write_text("v 0 0 0\n")
    locked.chmod(0)
    if os.access(locked, os.R_OK):
        pytest.skip("running as a user who can read any file (root)")
    with pytest.raises(MeshFileError, match="locked.obj cannot be read: Permission denied"):
        raster.load_mesh(locked)


def test_regular_files_still_load_through_every_route(tmp_path):
    obj = assets.write_two_material_obj(tmp_path)
    (tmp_path / "triangle.bin").write_bytes(TRIANGLE)
    (tmp_path / "triangle.gltf").write_text(gltf_text("triangle.bin"))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        parts = raster.load_asset(obj)
        assert len(raster.load_mesh(tmp_path / "triangle.gltf").faces) == 1
    assert {p.name: p for p in parts}["painted"].material.diffuse_texture is not None
    with pytest.raises(TextureError, match="Texture: no such file: "):
        raster.Texture(tmp_path / "missing.png")
