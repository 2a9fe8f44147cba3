"""OBJ files checked around trimesh's parse: face indices, and the MTL and textures that are lost.

`checked_faces(where, data)` -> the OBJ's bytes for trimesh, or MeshFileError naming the line. OBJ counts
positions (v), texture coordinates (vt) and normals (vn) from 1, and a negative index from the last one
defined before its line (-1 is the latest). Index 0, a positive index beyond the file's count, and a
negative one reaching back past the first are errors: trimesh would take 0 as the last vertex and wrap or
drop the others. A negative index on a line that more vertices follow is rewritten as the positive one it
means, since trimesh counts negatives from the end of the file. Files of several million faces are
checked with numpy (a few tenths of a second per million faces); a file it cannot vouch for (continued
lines, indented or commented face lines, mixed v/vt/vn forms) is read line by line, which finds the line.

`note_materials(path, data, loaded, limit, notes)` appends to `notes` the materials an OBJ loses: its
MTL file when that is not read (missing, not a regular file, outside the OBJ's folder; and mtllib
statements beyond the first, which trimesh does not read), and each map_Kd texture trimesh did not load,
with the reason. Which file a name reads is raster.io.references' rule, the loader's: a file the loader
refuses is never opened here.
"""

import numpy as np

from ..errors import MeshFileError
from ..io import references
from ..io.inputs import InputError, read_input
from .texture import unreadable

SLOTS = ("position", "texture coordinate", "normal")
KEYWORDS = (b"v", b"vt", b"vn")
_SKIPPED = -(2**62)  # stands for the empty vt of "1//3" in the numpy check


def checked_faces(where, data):
    """The bytes trimesh should parse for an OBJ's `data`, once its face indices are checked."""
    if _fast_check(data):
        return data
    return _line_by_line(where, data)


def _fast_check(data):
    """Whether every face index of `data` is valid and means what trimesh takes it for; False when unsure."""
    if b"\\" in data:  # continued lines
        return False
    lines = data.split(b"\n")
    ends = np.cumsum(np.fromiter(map(len, lines), dtype=np.int64, count=len(lines)) + 1)
    starts = np.concatenate([[0], ends[:-1]])
    padded = np.frombuffer(data + b"\n\n\n", dtype=np.uint8)
    first, second, third = padded[starts], padded[starts + 1], padded[starts + 2]
    blank = (first == 32) | (first == 9) | (first == 13)
    if blank.any():
        stripped = [line.strip() for line in np.asarray(lines, dtype=object)[blank]]
        if any(line[:1] in (b"v", b"f") for line in stripped):  # an indented element: read line by line
            return False
    space = lambda c: (c == 32) | (c == 9)  # noqa: E731
    kinds = [(first == 118) & space(second), (first == 118) & (second == 116) & space(third),
             (first == 118) & (second == 110) & space(third)]
    faces = (first == 102) & space(second)
    if not faces.any():
        return True
    totals = [int(k.sum()) for k in kinds]
    before = [np.cumsum(k)[faces] for k in kinds]  # per face line, how many of each are defined before it
    face_lines = [line[2:] for line, is_face in zip(lines, faces.tolist()) if is_face]
    text = b" ".join(face_lines).translate(_SPACES)
    if text.translate(None, b"0123456789/-+ ") or str(_SKIPPED).encode()[1:] in text:
        return False  # comments, or words: line by line
    text = text.replace(b"//", b"/" + str(_SKIPPED).encode() + b"/")
    buffer = np.frombuffer(text, dtype=np.uint8)
    token = buffer != 32
    token_starts = np.flatnonzero(token & ~np.concatenate([[False], token[:-1]]))
    if not len(token_starts):
        return True
    slashes = np.bincount(np.searchsorted(token_starts, np.flatnonzero(buffer == 47), side="right") - 1,
                          minlength=len(token_starts))
    form = int(slashes[0])
    if form > 2 or not np.all(slashes == form):
        return False
    try:
        numbers = np.fromstring(text.replace(b"/", b" "), dtype=np.int64, sep=" ")
    except ValueError:
        return False
    if len(numbers) != len(token_starts) * (form + 1):
        return False
    numbers = numbers.reshape(-1, form + 1)  # an index beyond int64 is clamped, and so out of range below
    line_offsets = np.concatenate([[0], np.cumsum(np.fromiter(map(len, face_lines), dtype=np.int64) + 1)[:-1]])
    line_of = np.searchsorted(line_offsets, token_starts, side="right") - 1
    for slot in range(form + 1):
        index = numbers[:, slot]
        given = index != _SKIPPED
        if slot == 0 and not given.all():
            return False
        so_far = before[slot][line_of]
        bad = given & ((index == 0) | (index > totals[slot]) | ((index < 0) & (-index > so_far)))
        rewritten = given & (index < 0) & (so_far < totals[slot])
        if bad.any() or rewritten.any():
            return False
    return True


_SPACES = bytes.maketrans(b"\t\r", b"  ")


def _line_by_line(where, data):
    """Check every face line in order; the bytes to parse (negatives made positive where vertices follow)."""
    # surrogateescape: the bytes of names that are not UTF-8 come back as they were when the text is rewritten
    text = data.decode("utf-8", errors="surrogateescape").replace("\r\n", "\n").replace("\r", "\n")
    physical = text.split("\n")
    logical = []  # (line number, text), continued lines joined as trimesh joins them
    number = 0
    while number < len(physical):
        start, line = number + 1, physical[number]
        while line.endswith("\\") and number + 1 < len(physical):
            number += 1
            line = line[:-1] + physical[number]
        logical.append((start, line))
        number += 1
    totals = [0, 0, 0]
    for _, line in logical:
        words = line.split(None, 1)
        if words and words[0].encode() in KEYWORDS:
            totals[KEYWORDS.index(words[0].encode())] += 1
    counts, out, changed = [0, 0, 0], [], False
    for number, line in logical:
        words = line.split()
        if words and words[0].encode() in KEYWORDS:
            counts[KEYWORDS.index(words[0].encode())] += 1
        if not words or words[0] != "f":
            out.append(line)
            continue
        corners = []
        for word in words[1:]:
            if word.startswith("#"):
                break
            parts = word.split("/")
            if len(parts) > 3:
                raise MeshFileError(f"{where}: line {number} ({_shown(line)}): {word!r} has more than v/vt/vn")
            fixed = []
            for slot, part in enumerate(parts):
                if part == "" and slot > 0:
                    fixed.append(part)
                    continue
                try:
                    index = int(part)
                except ValueError:
                    raise MeshFileError(f"{where}: line {number} ({_shown(line)}): {part!r} is not a "
                                        f"{SLOTS[slot]} index") from None
                what = f"{SLOTS[slot]} index {index}" if len(part) <= 20 else f"{SLOTS[slot]} index {part[:20]}..."
                named = f"{KEYWORDS[slot].decode()} line{'s' if totals[slot] != 1 else ''}"
                if index == 0:
                    raise MeshFileError(f"{where}: line {number} ({_shown(line)}): {what}: OBJ counts from 1 (and "
                                        f"from -1 back from the latest), so 0 names no {SLOTS[slot]}")
                if index > totals[slot]:
                    raise MeshFileError(f"{where}: line {number} ({_shown(line)}): {what} is out of range: the "
                                        f"file has {totals[slot]:,} {named}")
                if index < 0 and -index > counts[slot]:
                    raise MeshFileError(f"{where}: line {number} ({_shown(line)}): {what} is out of range: it "
                                        f"counts back from the {counts[slot]:,} {SLOTS[slot]}s defined before the "
                                        f"line")
                if index < 0 and counts[slot] < totals[slot]:  # trimesh counts from the end of the file
                    index = counts[slot] + index + 1
                    changed = True
                fixed.append(str(index))
            corners.append("/".join(fixed))
        out.append(" ".join(["f"] + corners))
    return "\n".join(out).encode("utf-8", errors="surrogateescape") if changed else data


def _shown(line):
    line = line.strip()
    return repr(line if len(line) <= 60 else line[:57] + "...")


def note_materials(path, data, loaded, limit, notes):
    """Note the MTL files and map_Kd textures an OBJ loses (see the module docstring)."""
    import os

    import trimesh

    text = data.decode("utf-8", errors="replace")
    folder = os.path.dirname(path)
    library = references.obj_library(text)
    if library is None:
        return
    for other in references.obj_libraries(text)[1:]:
        if other != library:
            notes.append(f"mtllib {other}: only the first mtllib of a file is read (its materials dropped)")
    reference = references.resolve(folder, library)
    if reference.path is None:
        notes.append(f"mtllib {library}: {reference.reason} (materials dropped)")
        return
    if reference.reason:
        notes.append(f"mtllib {library}: {reference.reason}")
    try:
        mtl = read_input(reference.path, "a material file", limit)
    except InputError as exc:
        notes.append(f"mtllib {library}: {'no such file' if exc.missing else exc.reason} (materials dropped)")
        return
    wanted = {material: name for material, name in references.mtl_textures(mtl.decode("utf-8", errors="replace"))
              if material is not None}
    geometries = loaded.geometry.values() if isinstance(loaded, trimesh.Scene) else [loaded]
    for geometry in geometries:
        material = getattr(getattr(geometry, "visual", None), "material", None)
        name = getattr(material, "name", None)
        if name in wanted and getattr(material, "image", None) is None:
            notes.append(f"map_Kd {wanted[name]} of material {name!r}: {_texture_reason(folder, wanted[name], limit)} "
                         f"(drawn untextured)")


def _texture_reason(folder, name, limit):
    """Why trimesh did not load the texture `name` of an OBJ in `folder`."""
    reference = references.resolve(folder, name)
    if reference.path is None:
        return f"cannot be read: {reference.reason}"
    try:
        data = read_input(reference.path, "an image file", limit)
    except InputError as exc:
        return f"cannot be read: {'no such file' if exc.missing else exc.reason}"
    reason = unreadable(data)
    return f"cannot be read: {reason}" if reason else "cannot be read"
