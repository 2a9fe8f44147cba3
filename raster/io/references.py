"""References: the files a mesh file reads besides itself, found by the rules its loader follows.

One set of rules, used by the loader (raster.io.inputs' trimesh resolver; raster.model.gltf's and
raster.model.obj's checks of what was dropped) and by `raster dataset --ship-inputs` (which sends exactly
these files), so that what is shipped is what is read:

  resolve(folder, name) -> Reference      the file `name` reads in a mesh file of `folder`, by trimesh's
                                          FilePathResolver: the name itself, then without a leading "/",
                                          then its last component, the first that exists and resolves
                                          (symbolic links followed) inside the folder. A name that only
                                          escapes it ("../red.mtl", "/abs/path/red.mtl") reads nothing.
  obj_library(text) -> name or None       the one MTL file an OBJ reads: what follows trimesh's first
                                          "mtllib" up to the end of its line
  mtl_textures(text) -> [(material, name)] the map_Kd files of an MTL, each the whole rest of its line, with
                                          the material it belongs to (None before any newmtl: trimesh
                                          drops it)
  gltf_header(data) -> (header, BIN)     the JSON of a .gltf or .glb file's bytes, and a GLB's BIN chunk
                                          (None for a .gltf); None when the JSON cannot be read
  gltf_files(header) -> [(what, uri)]     the buffer and image uris a glTF / GLB reads from files:
                                          buffers[i].uri, images[i].uri of images without a bufferView,
                                          not KTX2; a uri holding "base64," is data, not a file

Names are matched as written: trimesh does not percent-decode glTF uris, nor read MTL texture options
(`map_Kd -s 2 2 wood.png` names the file "-s 2 2 wood.png").
"""

import json
import os
import struct
from pathlib import Path
from typing import NamedTuple


class Reference(NamedTuple):
    """Where a mesh file's reference `name` leads."""
    name: str  # as the file writes it
    path: str  # the file read (inside the folder, links not resolved: where a copy must be), or None
    reason: str  # why nothing is read ("no such file", "outside the file's folder"), or how `name` was read


def resolve(folder, name):
    """The file a mesh file in `folder` reads for the reference `name` (see the module docstring)."""
    try:
        root = Path(folder).resolve()
    except (OSError, RuntimeError, ValueError):
        return Reference(name, None, "no such file")
    stripped = name.strip()
    # FilePathResolver's candidates, each stripped again as its absolute() strips them
    for candidate in (stripped, stripped.lstrip("/"), os.path.split(name)[-1].strip()):
        if not _inside(root, candidate):
            continue
        real = (root / candidate).resolve()
        if os.path.lexists(real):
            path = os.path.normpath(os.path.join(folder, candidate))
            how = None if candidate == stripped else f"read as {os.path.relpath(path, folder)} in the file's folder"
            return Reference(name, path, how)
    if not _inside(root, stripped):
        return Reference(name, None, f"outside the file's folder {root} (a mesh file reads only files in its "
                                     f"folder and below)")
    return Reference(name, None, "no such file")


def _inside(root, name):
    """Whether `name` under `root` resolves (links followed) to `root` or below."""
    try:
        return (root / name).resolve().is_relative_to(root)
    except (OSError, RuntimeError, ValueError):  # a link loop, a NUL byte: nothing to read there
        return False


def obj_library(text):
    """The MTL file name an OBJ's text reads (trimesh reads the first mtllib only), or None."""
    text = "\n{}\n".format(text.strip().replace("\r\n", "\n")).replace("\\\n", "")
    start = text.find("mtllib")
    if start < 0:
        return None
    return text[start + 6:text.find("\n", start)].strip()


def obj_libraries(text):
    """Every mtllib statement of an OBJ's text (the names after it, as written), in order."""
    statements = (line.split(None, 1) for line in text.splitlines())
    return [words[1].strip() for words in statements if len(words) == 2 and words[0] == "mtllib"]


def mtl_textures(text):
    """(material name or None, map_Kd file name) of an MTL's text, in order, as trimesh's parse_mtl reads them."""
    found, material = [], None
    for line in str.splitlines(text.strip()):
        words = line.strip().split()
        if len(words) <= 1:
            continue
        key = words[0].lower()
        if key == "newmtl":
            material = " ".join(words[1:])
        elif key == "map_kd":
            found.append((material, line[line.lower().index("map_kd") + 6:].strip()))
    return found


def gltf_files(header):
    """(what, uri) of the files a glTF header reads: buffers[i] and images[i] (see the module docstring)."""
    found = []
    for key in ("buffers", "images"):
        items = header.get(key)
        for i, item in enumerate(items if isinstance(items, list) else []):
            if not isinstance(item, dict) or not isinstance(item.get("uri"), str) or "base64," in item["uri"]:
                continue
            if key == "images" and ("bufferView" in item or item.get("mimeType") == "image/ktx2"):
                continue
            found.append((f"{key}[{i}]", item["uri"]))
    return found


def gltf_header(data):
    """(header, the GLB's BIN chunk as bytes or None) of a .gltf or .glb file's bytes, or None when its
    JSON cannot be read."""
    binary = None
    try:
        if data[:4] == b"glTF":
            length, kind = struct.unpack_from("<I4s", data, 12)
            if kind != b"JSON":
                return None
            end = 20 + length
            if len(data) >= end + 8:
                size = min(struct.unpack_from("<I", data, end)[0], len(data) - end - 8)
                binary = data[end + 8:end + 8 + size]
            data = data[20:end]
        header = json.loads(data.decode("utf-8"))
    except (ValueError, struct.error, RecursionError):
        return None
    return (header, binary) if isinstance(header, dict) else None


def gltf_bytes(data, header):
    """A .gltf or .glb file's bytes `data` with its JSON replaced by `header` (a GLB's other chunks kept)."""
    text = json.dumps(header, separators=(",", ":")).encode("utf-8")
    if data[:4] != b"glTF":
        return text
    length = struct.unpack_from("<I", data, 12)[0]
    text += b" " * (-len(text) % 4)  # chunks are 4-byte aligned; JSON pads with spaces
    rest = data[20 + length:]
    total = 12 + 8 + len(text) + len(rest)
    return struct.pack("<4sII", b"glTF", struct.unpack_from("<I", data, 4)[0], total) + \
        struct.pack("<I4s", len(text), b"JSON") + text + rest
