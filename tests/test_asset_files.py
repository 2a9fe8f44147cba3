"""Asset files under attack: glTF accessors that would make trimesh allocate without bound or read past their
buffers (in a file or an archive), textures and MTL files that are lost (each said once, with why),
references that leave the model's folder (never opened), and OBJ face indices that name no vertex.

Every file is written here, byte by byte from the formats' specifications; the expected messages, bounds and
positions are worked out by hand from what each file declares.
"""

import bz2
import io
import json
import os
import re
import struct
import tarfile
import time
import warnings
import zipfile

import numpy as np
import pytest

import assets
import raster
import raster.io.inputs
import raster.model.gltf
import raster.model.obj
from raster import MeshFileError, load_asset

TRIANGLE = np.array([(0, 0, 0), (1, 0, 0), (0, 1, 0)], np.float32)
TRIANGLE_UV = np.array([(0, 0), (1, 0), (0, 1)], np.float32)


def quiet(function, *args, **kwargs):
    """function(...) with its warnings recorded; returns (result, [warning messages])."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = function(*args, **kwargs)
    return result, [str(w.message) for w in caught]


def bounded_memory(monkeypatch, available):
    """The memory raster.io.inputs sees, so that its file bound is available / 20 bytes."""
    monkeypatch.setattr(raster.io.inputs, "available_memory", lambda: available)
    return available // 20


def glb_bytes(document, binary=b""):
    """A GLB of a JSON document and a BIN chunk (none when empty), padded as glTF 2.0 requires."""
    text = json.dumps(document).encode()
    text += b" " * (-len(text) % 4)
    binary += b"\0" * (-len(binary) % 4)
    chunks = struct.pack("<I4s", len(text), b"JSON") + text
    if binary:
        chunks += struct.pack("<I4s", len(binary), b"BIN\0") + binary
    return struct.pack("<4sII", b"glTF", 2, 12 + len(chunks)) + chunks


def triangle_document(accessors=None, views=None, buffer=None, images=None, texture_index=0):
    """A one-triangle glTF document; its buffer holds TRIANGLE (36 bytes) then TRIANGLE_UV (24 bytes)."""
    document = {
        "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}}]}],
        "accessors": accessors or [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"}],
        "bufferViews": views or [{"buffer": 0, "byteOffset": 0, "byteLength": 36},
                                 {"buffer": 0, "byteOffset": 36, "byteLength": 24}],
        "buffers": [buffer or {"byteLength": 60}],
    }
    if images is not None:
        document["meshes"][0]["primitives"][0]["material"] = 0
        document["materials"] = [{"name": "skin", "pbrMetallicRoughness": {"baseColorTexture":
                                                                            {"index": texture_index}}}]
        document["textures"] = [{"source": i} for i in range(len(images))]
        document["images"] = images
    return document


TRIANGLE_BYTES = TRIANGLE.tobytes() + TRIANGLE_UV.tobytes()


# ---- glTF accessors, bounded before trimesh allocates ----

def bufferless_glb(path, count, kind="VEC3", component=5126, sparse=None):
    """A GLB (a few hundred bytes) whose only accessor, POSITION, has no bufferView and `count` elements."""
    accessor = {"componentType": component, "count": count, "type": kind}
    document = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
                "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}], "accessors": [accessor]}
    binary = b""
    if sparse is not None:  # one sparse value: index 0 (uint32) and a VEC3 float
        accessor["sparse"] = {"count": sparse, "indices": {"bufferView": 0, "componentType": 5125},
                              "values": {"bufferView": 1}}
        document["bufferViews"] = [{"buffer": 0, "byteLength": 4}, {"buffer": 0, "byteOffset": 4, "byteLength": 12}]
        document["buffers"] = [{"byteLength": 16}]
        binary = bytes(16)
    path.write_bytes(glb_bytes(document, binary))
    return path


@pytest.mark.parametrize("count, kind, component, sparse, element", [
    (1_000_000, "VEC3", 5126, None, 12),  # 12 MB of zeros against a 10 MB bound
    (3_000_000, "SCALAR", 5125, None, 4),
    (1_000_000, "VEC3", 5126, 1, 12),  # sparse: its count bounds what trimesh allocates too
    (400_000, "MAT4", 5126, None, 64),
])
def test_a_bufferless_accessor_is_bounded_by_its_count_against_the_memory_bound(
        tmp_path, monkeypatch, count, kind, component, sparse, element):
    path = bufferless_glb(tmp_path / "zeros.glb", count, kind, component, sparse)
    limit = bounded_memory(monkeypatch, 20 * 10_000_000)
    with pytest.raises(MeshFileError, match=rf"load_asset: .*zeros.glb: accessors\[0\] has no bufferView and a count "
                                            rf"of {count:,} {kind}: {count * element:,} bytes of zeros to allocate; an "
                                            rf"accessor may decode to at most {limit:,} bytes here"):
        quiet(load_asset, path)


def test_the_592_byte_glb_of_99_million_vertices_is_refused_at_once_without_allocating(tmp_path, monkeypatch):
    path = bufferless_glb(tmp_path / "attack.glb", 99_000_000)
    assert path.stat().st_size < 600
    limit = bounded_memory(monkeypatch, 20 * 2**30)  # 1 GiB: less than the accessor's 1,188,000,000 bytes
    allocated = []
    real_zeros = np.zeros
    monkeypatch.setattr(np, "zeros", lambda shape, *a, **k: allocated.append(shape) or real_zeros(shape, *a, **k))
    start = time.monotonic()
    with pytest.raises(MeshFileError, match=rf"accessors\[0\] has no bufferView and a count of 99,000,000 VEC3: "
                                            rf"1,188,000,000 bytes of zeros to allocate; an accessor may decode to at "
                                            rf"most {limit:,} bytes"):
        load_asset(path)
    assert time.monotonic() - start < 5.0
    assert not any(np.prod(shape) >= 99_000_000 for shape in allocated)


@pytest.mark.parametrize("archive", ["zip", "tar.gz", "bz2"])
def test_an_archived_glb_or_obj_is_checked_as_the_file_itself_would_be(tmp_path, monkeypatch, archive):
    # trimesh skips an archive member that fails to load, so an unchecked member's allocation goes unsaid
    glb = bufferless_glb(tmp_path / "zeros.glb", 1_000_000).read_bytes()
    obj = FOUR.encode() + b"f 1 2 3\nf 0 2 3\n"
    limit = bounded_memory(monkeypatch, 20 * 10_000_000)
    for name, data, pattern in (("zeros.glb", glb, rf"accessors\[0\] has no bufferView and a count of 1,000,000 VEC3: "
                                                   rf"12,000,000 bytes of zeros to allocate; an accessor may decode to "
                                                   rf"at most {limit:,} bytes"),
                                ("zero.obj", obj, r"line 6 \('f 0 2 3'\): position index 0")):
        path = tmp_path / f"{name}.{archive}"
        if archive == "zip":
            with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as file:
                file.writestr(f"inner/{name}", data)
        elif archive == "bz2":
            path.write_bytes(bz2.compress(data))
        else:
            with tarfile.open(path, "w:gz") as file:
                info = tarfile.TarInfo(f"inner/{name}")
                info.size = len(data)
                file.addfile(info, io.BytesIO(data))
        with pytest.raises(MeshFileError, match=rf"load_asset: .*{name}.{archive}: (inner/)?{name}: {pattern}"):
            quiet(load_asset, path)


def archived(path, name, data):
    """`data` as member inner/`name` of the archive `path`, its kind told by its suffix as a user names it."""
    tar = {".tar.gz": "w:gz", ".tgz": "w:gz", ".tar.bz2": "w:bz2", ".tbz2": "w:bz2"}
    mode = next((m for s, m in tar.items() if path.name.endswith(s)), None)
    if path.suffix == ".zip":
        with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as file:
            file.writestr(f"inner/{name}", data)
    elif mode is None:
        path.write_bytes(bz2.compress(data))  # a bare .obj.bz2
    else:
        with tarfile.open(path, mode) as file:
            info = tarfile.TarInfo(f"inner/{name}")
            info.size = len(data)
            file.addfile(info, io.BytesIO(data))
    return path


@pytest.mark.parametrize("name", ["box.zip", "box.tar.gz", "box.tgz", "box.tar.bz2", "box.tbz2", "box.obj.bz2"])
def test_every_archive_suffix_gives_the_member_s_triangles(tmp_path, name):
    # trimesh took a .tar.bz2 for a bare bz2 (the tar as one member: no triangles) and knew no .tgz
    obj = FOUR.encode() + b"f 1 2 3\nf 1 3 4\n"
    path = archived(tmp_path / name, "box.obj", obj)
    (part,) = quiet(load_asset, path)[0]
    assert part.mesh.faces.tolist() == [[0, 1, 2], [0, 2, 3]]
    assert np.array_equal(part.mesh.positions, load_asset(archived(tmp_path / "plain.zip", "box.obj", obj))[0]
                          .mesh.positions)


@pytest.mark.parametrize("name", ["parts.zip", "parts.tar.gz", "parts.tgz"])
def test_an_archived_glb_s_unnamed_node_is_named_after_its_mesh_as_the_file_alone_is(tmp_path, name):
    # an archive's glTF was not read for node names: its unnamed node was called "0", not its mesh's name
    assets.write_glb(tmp_path / "parts.glb", [dict(positions=assets.UNIT_QUAD, indices=assets.QUAD_FACES,
                                                   name="panel")], [{"mesh": 0}], [0])
    alone = [part.name for part in load_asset(tmp_path / "parts.glb")]
    path = archived(tmp_path / name, "parts.glb", (tmp_path / "parts.glb").read_bytes())
    assert alone == ["panel"] and [part.name for part in load_asset(path)] == alone


@pytest.mark.parametrize("suffix, install", [(".dae", "pycollada"), (".zae", "pycollada"), (".3mf", "lxml")])
def test_a_format_trimesh_needs_another_library_for_is_refused_saying_which(tmp_path, suffix, install):
    import trimesh

    if suffix[1:] in trimesh.available_formats():
        pytest.skip(f"trimesh reads {suffix} here")
    path = tmp_path / f"model{suffix}"
    path.write_bytes(b"<COLLADA/>")
    with pytest.raises(MeshFileError, match=rf"model\{suffix} is a .*file, which trimesh reads only with a library "
                                            rf"that is not installed here \(pip install {install}"):
        load_asset(path)


@pytest.mark.parametrize("accessors, views, pattern", [
    # count x element past the view: 4 VEC3 floats are 48 bytes, the view 36
    ([{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3"}], None,
     r"accessors\[0\] reads 48 bytes of bufferViews\[0\] \(4 VEC3 of 12 bytes, 12 apart, from byte 0\), which "
     r"holds 36"),
    # the stride counts: 3 elements 16 apart end at 16 x 2 + 12 = 44
    ([{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}],
     [{"buffer": 0, "byteOffset": 0, "byteLength": 36, "byteStride": 16}],
     r"accessors\[0\] reads 44 bytes of bufferViews\[0\] \(3 VEC3 of 12 bytes, 16 apart, from byte 0\)"),
    # and the accessor's own offset: 8 + 24 = 32 of a 24-byte view
    ([{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"},
      {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2", "byteOffset": 8}], None,
     r"accessors\[1\] reads 32 bytes of bufferViews\[1\] \(3 VEC2 of 8 bytes, 8 apart, from byte 8\), which holds 24"),
    # a view past its buffer (60 bytes)
    (None, [{"buffer": 0, "byteOffset": 40, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 24}],
     r"bufferViews\[0\] spans bytes 40 to 76 of buffers\[0\], which has 60"),
    # a sparse accessor's indices past their view
    ([{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
       "sparse": {"count": 3, "indices": {"bufferView": 1, "componentType": 5125, "byteOffset": 16},
                  "values": {"bufferView": 0}}}], None,
     r"accessors\[0\]\.sparse\.indices reads 28 bytes of bufferViews\[1\], which holds 24"),
    ([{"bufferView": 0, "componentType": 5126, "count": -1, "type": "VEC3"}], None,
     r"accessors\[0\]\.count must be an integer >= 0; got -1"),
    ([{"bufferView": 0, "componentType": 5127, "count": 3, "type": "VEC3"}], None,
     r"accessors\[0\]\.componentType must be one of 5120, 5121, 5122, 5123, 5125, 5126; got 5127"),
    ([{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC5"}], None,
     r"accessors\[0\]\.type must be one of SCALAR, VEC2, VEC3, VEC4, MAT2, MAT3, MAT4; got 'VEC5'"),
    ([{"bufferView": 9, "componentType": 5126, "count": 3, "type": "VEC3"}], None,
     r"accessors\[0\]\.bufferView must be the index of a buffer view \(the file has 2\); got 9"),
])
def test_an_accessor_or_view_reading_past_what_holds_it_is_refused(tmp_path, accessors, views, pattern):
    path = tmp_path / "past.glb"
    path.write_bytes(glb_bytes(triangle_document(accessors, views), TRIANGLE_BYTES))
    with pytest.raises(MeshFileError, match=f"load_asset: .*past.glb: {pattern}"):
        quiet(load_asset, path)


def test_accessors_are_bounded_in_all_as_well_as_each(tmp_path, monkeypatch):
    # two accessors of 51 VEC3 floats (612 bytes each) read one 612-byte view: 1,224 bytes decoded in all,
    # trimesh decoding every accessor of the file
    accessor = {"bufferView": 0, "componentType": 5126, "count": 51, "type": "VEC3"}
    document = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
                "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}], "accessors": [accessor, accessor],
                "bufferViews": [{"buffer": 0, "byteLength": 612}], "buffers": [{"byteLength": 612, "uri": "v.bin"}]}
    path = tmp_path / "shared.gltf"
    path.write_text(json.dumps(document))
    (tmp_path / "v.bin").write_bytes(np.arange(153, dtype=np.float32).tobytes())
    bounded_memory(monkeypatch, 20 * 1223)
    with pytest.raises(MeshFileError, match=r"shared.gltf: its accessors decode to 1,224 bytes in all; at most 1,223 "
                                            r"here"):
        quiet(load_asset, path)
    bounded_memory(monkeypatch, 20 * 1224)
    assert len(quiet(load_asset, path)[0][0].mesh.faces) == 17


# ---- lost textures: one warning naming what was dropped and why ----

PNG_RED = assets.png_bytes(np.full((2, 2, 3), (255, 0, 0), np.uint8))
PNG_NOISE = assets.png_bytes(np.random.default_rng(5).integers(0, 256, (32, 32, 3), dtype=np.uint8))


def lost_texture_case(folder, case):
    """The images list of a .gltf in `folder` for `case`, writing the files it needs; and the reason expected."""
    (folder / "tri.bin").write_bytes(TRIANGLE_BYTES)
    outside = folder.parent / "outside.png"
    outside.write_bytes(PNG_RED)
    if case == "missing":
        return [{"uri": "gone.png"}], r"images\[0\] uri 'gone.png': no such file"
    if case == "text":
        (folder / "notes.png").write_text("a note, not an image\n")
        return [{"uri": "notes.png"}], (r"images\[0\] \('notes.png'\) is not an image \(its 21 bytes are in no format "
                                        r"Pillow reads\)")
    if case == "garbage":
        (folder / "noise.jpg").write_bytes(bytes(range(256)) * 4)
        return [{"uri": "noise.jpg"}], r"images\[0\] \('noise.jpg'\) is not an image \(its 1,024 bytes"
    if case == "garbage data uri":
        return [{"uri": "data:image/png;base64,bm90IGFuIGltYWdl"}], r"images\[0\] \(a data uri\) is not an image"
    if case == "outside":
        return [{"uri": "../outside.png"}], r"images\[0\] uri '../outside.png': outside the file's folder"
    if case == "absolute":
        return [{"uri": str(outside)}], rf"images\[0\] uri '{outside}': outside the file's folder"
    if case == "link out":
        os.symlink(outside, folder / "link.png")
        return [{"uri": "link.png"}], r"images\[0\] uri 'link.png': outside the file's folder"
    if case == "a folder":
        (folder / "textures.png").mkdir()
        return [{"uri": "textures.png"}], r"images\[0\] uri 'textures.png': is a folder"
    if case == "ktx2":
        return [{"uri": "t.ktx2", "mimeType": "image/ktx2"}], r"images\[0\] is a KTX2 image \(not read\)"
    if case == "no such texture":
        return [{"uri": "gone.png"}], r"texture 3 does not exist \(the file has 1 textures\)"
    raise ValueError(case)


LOST = ["missing", "text", "garbage", "garbage data uri", "outside", "absolute", "link out", "a folder", "ktx2",
        "no such texture"]


@pytest.mark.parametrize("case", LOST)
def test_a_lost_gltf_texture_is_said_once_with_why(tmp_path, case):
    folder = tmp_path / "model"
    folder.mkdir()
    images, reason = lost_texture_case(folder, case)
    document = triangle_document(buffer={"byteLength": 60, "uri": "tri.bin"}, images=images,
                                 texture_index=3 if case == "no such texture" else 0)
    (folder / "t.gltf").write_text(json.dumps(document))
    (part,), messages = quiet(load_asset, folder / "t.gltf")
    assert part.material.base_color_texture is None
    assert len(messages) == 1, messages
    assert messages[0].count("baseColorTexture") == 1
    pattern = rf"baseColorTexture of material 'skin': {reason}.* \(drawn untextured\)"
    assert len(re.findall(pattern, messages[0])) == 1, messages[0]


@pytest.mark.parametrize("slot", ["metallicRoughnessTexture", "occlusionTexture", "emissiveTexture"])
def test_a_lost_map_of_another_slot_is_said_once_with_why(tmp_path, slot):
    folder = tmp_path / "model"
    folder.mkdir()
    (folder / "tri.bin").write_bytes(TRIANGLE_BYTES)
    document = triangle_document(buffer={"byteLength": 60, "uri": "tri.bin"}, images=[{"uri": "gone.png"}])
    material = document["materials"][0]
    info = material["pbrMetallicRoughness"].pop("baseColorTexture")
    (material["pbrMetallicRoughness"] if slot == "metallicRoughnessTexture" else material)[slot] = info
    (folder / "t.gltf").write_text(json.dumps(document))
    (part,), messages = quiet(load_asset, folder / "t.gltf")
    assert raster.model.material.texture_maps(part.material) == ()
    assert len(messages) == 1 and messages[0].count(slot) == 1, messages
    assert re.search(rf"{slot} of material 'skin': .*gone\.png.* \(dropped\)", messages[0]), messages[0]


@pytest.mark.parametrize("image, reason", [
    (b"\x89PNG\r\n\x1a\n" + bytes(40), r"images\[0\] \(bufferViews\[2\]\) is not an image \(its 48 bytes"),
    (PNG_NOISE[:len(PNG_NOISE) // 2], r"its pixels cannot be decoded"),  # a header Pillow opens, pixels cut off
    (b"GIF89a" + bytes(7), r"images\[0\] \(bufferViews\[2\]\) is not an image"),
])
def test_an_embedded_texture_of_garbage_is_said_once_with_why(tmp_path, image, reason):
    views = [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 24},
             {"buffer": 0, "byteOffset": 60, "byteLength": len(image)}]
    document = triangle_document(views=views, buffer={"byteLength": 60 + len(image)}, images=[{"bufferView": 2}])
    path = tmp_path / "embedded.glb"
    path.write_bytes(glb_bytes(document, TRIANGLE_BYTES + image))
    (part,), messages = quiet(load_asset, path)
    assert part.material.base_color_texture is None and len(messages) == 1
    assert re.search(rf"of material 'skin'.*{reason}.*\(drawn untextured\)", messages[0]), messages[0]


# ---- OBJ: an MTL or texture outside the folder is said, and never opened ----

VERTICES = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n"


@pytest.fixture
def opened(monkeypatch):
    """The paths raster reads while loading (the trimesh resolver's and raster's own checks)."""
    paths = []
    for module in (raster.io.inputs, raster.model.obj, raster.model.gltf):
        real = module.read_input
        monkeypatch.setattr(module, "read_input", lambda path, *a, _real=real, **k: paths.append(
            os.path.realpath(path)) or _real(path, *a, **k))
    return paths


@pytest.mark.parametrize("library", ["../red.mtl", "{outside}", "../../model/../red.mtl", "sub/../../red.mtl"])
def test_an_mtllib_outside_the_folder_is_said_and_never_opened(tmp_path, opened, library):
    folder = tmp_path / "model"
    folder.mkdir()
    (tmp_path / "red.mtl").write_text("newmtl red\nKd 1 0 0\n")
    library = library.format(outside=tmp_path / "red.mtl")
    (folder / "t.obj").write_text(f"mtllib {library}\nusemtl red\n{VERTICES}f 1/1 2/2 3/3\n")
    (part,), messages = quiet(load_asset, folder / "t.obj")
    assert part.material.diffuse.tolist() != [1.0, 0.0, 0.0]  # the outside MTL's Kd was not taken
    assert len(messages) == 1 and f"mtllib {library}: outside the file's folder {folder}" in messages[0]
    assert "(materials dropped)" in messages[0]
    assert all(path.startswith(str(folder.resolve())) for path in opened), opened


def test_an_mtllib_path_that_leaves_is_read_from_the_folder_as_trimesh_reads_it_and_said(tmp_path, opened):
    folder = tmp_path / "model"
    folder.mkdir()
    (tmp_path / "red.mtl").write_text("newmtl red\nKd 1 0 0\n")
    (folder / "red.mtl").write_text("newmtl red\nKd 0 0 1\n")  # trimesh's resolver falls back to the name alone
    (folder / "t.obj").write_text(f"mtllib {tmp_path / 'red.mtl'}\nusemtl red\n{VERTICES}f 1/1 2/2 3/3\n")
    (part,), messages = quiet(load_asset, folder / "t.obj")
    assert part.material.diffuse.tolist() == [0.0, 0.0, 1.0]
    assert len(messages) == 1 and f"mtllib {tmp_path / 'red.mtl'}: read as red.mtl in the file's folder" in messages[0]
    assert all(path.startswith(str(folder.resolve())) for path in opened), opened


@pytest.mark.parametrize("texture, reason", [
    ("../outside.png", r"cannot be read: outside the file's folder"),
    ("{outside}", r"cannot be read: outside the file's folder"),
    ("gone.png", r"cannot be read: no such file"),
    ("notes.png", r"cannot be read: not an image \(its 11 bytes are in no format Pillow reads\)"),
])
def test_a_lost_map_kd_is_said_once_with_why_and_an_outside_one_never_opened(tmp_path, opened, texture, reason):
    folder = tmp_path / "model"
    folder.mkdir()
    (tmp_path / "outside.png").write_bytes(PNG_RED)
    (folder / "notes.png").write_text("not a photo")
    texture = texture.format(outside=tmp_path / "outside.png")
    (folder / "m.mtl").write_text(f"newmtl skin\nKd 1 1 1\nmap_Kd {texture}\n")
    (folder / "t.obj").write_text(f"mtllib m.mtl\nusemtl skin\n{VERTICES}f 1/1 2/2 3/3\n")
    (part,), messages = quiet(load_asset, folder / "t.obj")
    assert part.material.diffuse_texture is None and len(messages) == 1
    assert re.search(rf"map_Kd {re.escape(texture)} of material 'skin': {reason}.* "
                                   rf"\(drawn untextured\)", messages[0]), messages[0]
    assert all(path.startswith(str(folder.resolve())) for path in opened), opened


# ---- OBJ face indices: from 1, negatives from the latest; 0 and out of range are errors naming the line ----

FOUR = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"


@pytest.mark.parametrize("text, pattern", [
    (FOUR + "f 0 2 3\n", r"line 5 \('f 0 2 3'\): position index 0: OBJ counts from 1"),
    (FOUR + "f 1 2 3\nf 1 3 5\n", r"line 6 \('f 1 3 5'\): position index 5 is out of range: the file has 4 v lines"),
    (FOUR + "f -1 -2 -5\n", r"line 5 \('f -1 -2 -5'\): position index -5 is out of range: it counts back from the 4 "
                            r"positions defined before the line"),
    # a negative index counts back from the vertices defined so far, not from the end of the file
    ("v 0 0 0\nv 1 0 0\nf -1 -2 -3\nv 0 1 0\n", r"line 3 \('f -1 -2 -3'\): position index -3 is out of range: it "
                                                 r"counts back from the 2 positions"),
    (FOUR + "vt 0 0\nf 1/1 2/2 3/1\n", r"line 6 \('f 1/1 2/2 3/1'\): texture coordinate index 2 is out of range: the "
                                       r"file has 1 vt line"),
    (FOUR + "vn 0 0 1\nf 1//1 2//0 3//1\n", r"line 6 \('f 1//1 2//0 3//1'\): normal index 0: OBJ counts from 1"),
    (FOUR + "f 1 2 99999999999999999999999\n",
     r"line 5 \('f 1 2 9+'\): position index 99999999999999999999\.\.\. is out of range"),
    # the line as a person counts them: comments, blank lines, CRLF, an indented face, a continued line
    ("# a comment\r\n\r\n" + FOUR.replace("\n", "\r\n") + "  f 4 0 1\r\n", r"line 7 \('f 4 0 1'\): position index 0"),
    (FOUR + "f 1 2 \\\n 0\n", r"line 5 \('f 1 2  0'\): position index 0"),
    (FOUR + "f 1 2 3\n" * 20000 + "f 1 2 -9\n", r"line 20005 \('f 1 2 -9'\): position index -9 is out of range"),
    (FOUR + "f 1 x 3\n", r"line 5 \('f 1 x 3'\): 'x' is not a position index"),
])
def test_an_obj_face_index_that_names_no_vertex_is_an_error_naming_the_line(tmp_path, text, pattern):
    path = tmp_path / "faces.obj"
    path.write_bytes(text.encode())
    with pytest.raises(MeshFileError, match=rf"load_asset: .*faces.obj: {pattern}"):
        quiet(load_asset, path)


def test_valid_negative_indices_name_the_vertices_before_their_line(tmp_path):
    # f -3 -2 -1 after three vertices is f 1 2 3, though more vertices follow (trimesh would count from the end)
    path = tmp_path / "negative.obj"
    path.write_text("v 0 0 0\nv 2 0 0\nv 0 2 0\nf -3 -2 -1\nv 5 5 5\nv 6 5 5\nv 5 6 5\nf 4 5 6\n")
    (part,), _ = quiet(load_asset, path)
    triangles = {tuple(map(tuple, part.mesh.positions[face].tolist())) for face in part.mesh.faces}
    assert triangles == {((0, 0, 0), (2, 0, 0), (0, 2, 0)), ((5, 5, 5), (6, 5, 5), (5, 6, 5))}
