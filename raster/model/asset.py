"""Assets: mesh files and trimesh objects as the parts their authors made.

`load_asset(path_or_trimesh)` returns a list of `AssetPart(mesh, material,
world_from_object, name)`, one per drawn piece, in the order of trimesh's scene
graph:
  glTF / GLB        one part per node and primitive of the file's scene; world_from_object is
                    the product of the node transforms from the root (T * R * S or the node's
                    matrix); a mesh drawn by several nodes is one Mesh, shared. The node tree
                    is checked first: a cycle, or a node with two parents, is a MeshFileError.
                    Its materials are PBRMaterials, with what trimesh does not keep of them read
                    from the file's JSON (gltf.tag_materials).
  OBJ / MTL         one part per material (usemtl); Ka, Kd, Ks, Ns and map_Kd
  PLY, STL, OFF     one part; PLY vertex or face colours
  trimesh.Trimesh   one part, name the mesh's own; trimesh.Scene: its graph, as a glTF's
Each mesh carries its file's normals (with normals="auto", else crease normals),
uv and colours (raster.mesh), its material the file's (raster.material.
material_from_trimesh); a part with colours and no material gets white (k_a =
k_d = 1, so the colours are the surface's), any other part Material(). A node
whose transform mirrors (negative determinant) gets its faces reversed, so that
its front faces stay counter-clockwise on screen, as glTF requires.

What is not drawn as the file has it (a normal map, a texture on a second uv
set, transparency, glTF extensions, lights, cameras, animations, and each lost
texture or MTL file with why: raster.model.gltf and raster.model.obj find them)
is said in one raster.AssetWarning per file. Those modules also check a glTF's
accessors and an OBJ's face indices before trimesh parses the file.

`load_mesh(path)` is the same file as one mesh: the parts moved by their
transforms and concatenated, in the first part's material.
"""

import bz2
import gzip
import io
import os
import zipfile
from typing import NamedTuple

import numpy as np

from ..errors import MeshError, MeshFileError, RasterTypeError, warn_dropped
from ..io.inputs import InputError, file_limit, read_input, trimesh_resolver
from . import gltf, obj
from .material import Material, texture_maps
from .mesh import DEFAULT_CREASE_ANGLE, NORMAL_MODES, Mesh, checked_crease_angle, convert_trimesh
from ..validate import choice


class AssetPart(NamedTuple):
    """One drawn piece of an asset: `scene.add(part.mesh, part.material, part.world_from_object, part.name)`.

    Attributes
    ----------
    mesh : Mesh
        The piece's mesh (shared by every part that draws it).
    material : Material
        Its material: the file's, or ``Material()``; white (k_a = k_d = 1) for a part with colours and
        no material, so that its colours are the surface's.
    world_from_object : numpy.ndarray
        (4, 4) float64, read-only: where the file places it.
    name : str
        Its name in the file: a glTF node's (the node's mesh's when the node has none), an OBJ material
        group's.

    Examples
    --------
    >>> import numpy as np, trimesh, raster
    >>> moved = trimesh.Scene()
    >>> _ = moved.add_geometry(trimesh.creation.box(), node_name="crate", transform=np.diag([1.0, 1.0, 1.0, 1.0]))
    >>> (part,) = raster.load_asset(moved)
    >>> part.name, part.world_from_object.shape
    ('crate', (4, 4))
    >>> scene = raster.Scene()
    >>> scene.add(part.mesh, part.material, part.world_from_object, part.name)
    0
    """
    mesh: Mesh
    material: Material
    world_from_object: np.ndarray  # (4, 4) float64, read-only
    name: str


def load_asset(asset, normals="auto", crease_angle=DEFAULT_CREASE_ANGLE):
    """The parts of a mesh file, trimesh.Scene or trimesh.Trimesh (see the module docstring).

    glTF / GLB gives one part per node and primitive of its scene, placed by the node transforms; OBJ
    one part per material (``usemtl``); PLY, STL and OFF one part. Each mesh carries the file's
    normals, uv and colours, and each part its file's material.

    Parameters
    ----------
    asset : str, os.PathLike, trimesh.Scene or trimesh.Trimesh
        A mesh file (any format trimesh reads) or a trimesh object.
    normals : {"auto", "vertex", "face"}
        ``"auto"``: the file's normals, else crease normals at `crease_angle` degrees; ``"vertex"`` or
        ``"face"`` (`Mesh.from_trimesh` explains each).
    crease_angle : float
        Degrees, in [0, 180].

    Returns
    -------
    list of AssetPart
        In the order of trimesh's scene graph.

    Raises
    ------
    MeshFileError
        A missing file, a folder, an unsupported suffix, a file trimesh cannot parse or holding no
        triangles, a node graph with a cycle or a node with two parents, a file beyond the size bound;
        the message names the file and the reason.
    MeshError
        An unknown `normals`, a `crease_angle` out of range.

    Warns
    -----
    AssetWarning
        Once per file, listing what is dropped or not drawn as the file has it (a texture slot, a
        normal map, transparency, glTF extensions, lights, cameras, animations, an unreadable texture).

    Examples
    --------
    >>> import os, tempfile, trimesh, raster
    >>> path = os.path.join(tempfile.mkdtemp(), "pair.glb")
    >>> _ = trimesh.Scene({"box": trimesh.creation.box(), "ball": trimesh.creation.icosphere()}).export(path)
    >>> parts = raster.load_asset(path)
    >>> len(parts), sorted(len(part.mesh.faces) for part in parts)
    (2, [12, 1280])
    """
    parts, notes, where = _load("load_asset", asset, normals, crease_angle)
    warn_dropped(where, notes)
    return parts


def load_mesh(path, normals="auto", crease_angle=DEFAULT_CREASE_ANGLE):
    """A mesh file (any format trimesh reads: OBJ, PLY, STL, GLB, OFF, ...) as one Mesh.

    The file's parts (load_asset) are moved by their node transforms and
    concatenated; the mesh keeps their uv (when every part has them) and colours
    (white where a part has none), and its `material` is the first part's. Use
    raster.load_asset when the file holds several materials, textures or meshes
    that should stay apart (each its own material and object id): load_mesh says
    so in an AssetWarning when it merges different materials.

    Parameters
    ----------
    path : str or os.PathLike
        The mesh file.
    normals, crease_angle
        As `load_asset`.

    Returns
    -------
    Mesh
        Named after the file, its ``material`` the first part's (or None when the file declares none).

    Raises
    ------
    MeshFileError, MeshError
        As `load_asset`.

    Examples
    --------
    >>> import os, tempfile, trimesh, raster
    >>> path = os.path.join(tempfile.mkdtemp(), "ball.obj")
    >>> _ = trimesh.creation.icosphere(subdivisions=2).export(path)
    >>> raster.load_mesh(path).faces.shape
    (320, 3)
    """
    parts, notes, where = _load("load_mesh", path, normals, crease_angle)
    name = os.path.splitext(os.path.basename(os.fspath(path)))[0]
    if len(parts) == 1 and np.array_equal(parts[0].world_from_object, np.eye(4)):
        mesh = parts[0].mesh
        mesh.name = name
        warn_dropped(where, notes)
        return mesh
    materials = [part.material for part in parts]
    if any(_material_key(m) != _material_key(materials[0]) for m in materials[1:]):
        notes.append(f"{len(parts)} parts in {len({_material_key(m) for m in materials})} materials merged into "
                     f"the first part's (raster.load_asset keeps them apart)")
    positions, normal_rows, faces, uv, colors = [], [], [], [], []
    start = 0
    for part in parts:
        m, matrix = part.mesh, part.world_from_object
        positions.append(m.positions @ matrix[:3, :3].T + matrix[:3, 3])
        normal_rows.append(m.normals @ np.linalg.inv(matrix[:3, :3]))  # the inverse transpose; Mesh normalises
        faces.append(m.faces.astype(np.int64) + start)
        uv.append(m.uv)
        colors.append(m.colors if m.colors is not None else np.ones((len(m.positions), 4)))
        start += len(m.positions)
    if any(u is not None for u in uv) and any(u is None for u in uv):
        notes.append("texture coordinates of some parts (dropped: not every part has them)")
    merged_uv = np.concatenate(uv) if all(u is not None for u in uv) else None
    merged_colors = np.concatenate(colors) if any(p.mesh.colors is not None for p in parts) else None
    try:
        mesh = Mesh(np.concatenate(positions), np.concatenate(faces), np.concatenate(normal_rows), merged_uv,
                    merged_colors, material=materials[0], name=name)
    except MeshError as exc:
        raise MeshFileError(f"{where}: {exc}") from None
    warn_dropped(where, notes)
    return mesh


def _material_key(material):
    """What makes two materials draw alike (their repr, and the texture by identity)."""
    return repr(material), tuple(id(texture) for _, texture in texture_maps(material))


def _load(caller, asset, normals, crease_angle):
    """(parts, notes, where) of a path or trimesh object; `where` names it in messages."""
    import trimesh

    choice(f"{caller} normals", normals, NORMAL_MODES, MeshError)
    crease_angle = checked_crease_angle(crease_angle)
    notes = []
    if isinstance(asset, (trimesh.Scene, trimesh.Trimesh)):
        where = f"{caller}({type(asset).__name__})"
        loaded, label = asset, asset.metadata.get("name") if isinstance(asset, trimesh.Trimesh) else None
        node_names = None
    elif isinstance(asset, (str, os.PathLike)):
        path = os.fspath(asset)
        where = f"{caller}: {path}"
        loaded, node_names = _read(caller, path, notes)
        label = os.path.splitext(os.path.basename(path))[0]
    else:
        raise RasterTypeError(f"{caller} expects a file path, a trimesh.Scene or a trimesh.Trimesh; "
                              f"got {type(asset).__name__}")
    if isinstance(loaded, trimesh.Trimesh):
        pieces = [(label or "mesh", loaded, np.eye(4), label or "mesh")]
    elif isinstance(loaded, trimesh.Scene):
        # a Scene built in Python has not been through gltf.check: trimesh's own walk of a
        # cyclic graph fails with a bare ValueError ("Iteration limit exceeded!")
        gltf.check_forest(where, [tuple(edge[:2]) for edge in loaded.graph.to_edgelist()], "scene graph nodes")
        pieces = []
        for node in loaded.graph.nodes_geometry:
            matrix, geometry_name = loaded.graph[node]
            name = str(node) if node_names is None else _node_name(loaded.graph, node, geometry_name, node_names)
            pieces.append((geometry_name, loaded.geometry[geometry_name], matrix, name))
    else:
        raise MeshFileError(f"{where} holds a {type(loaded).__name__}, not triangles")
    parts = _parts(where, pieces, normals, crease_angle, notes)
    if not parts:
        kinds = sorted({type(g).__name__ for _, g, _, _ in pieces if not isinstance(g, trimesh.Trimesh)})
        held = f"a {' and a '.join(kinds)}, not triangles" if kinds else "no triangles"
        raise MeshFileError(f"{where} holds {held}")
    return parts, notes, where


def _node_name(graph, frame, geometry_name, node_names):
    """A glTF part's name: its node's, or the mesh's when the node has none (trimesh names such a node by its
    index, and a primitive of a multi-primitive mesh by a frame of its own under the node's)."""
    named, unnamed = node_names
    while frame not in named and frame not in unnamed and frame in graph.transforms.parents:
        frame = graph.transforms.parents[frame]  # a frame trimesh added: the node is above it
    return frame if frame in named else geometry_name


def _gltf_node_names(header):
    """(names of the file's named nodes, trimesh's names of its unnamed ones: their indices) of a glTF / GLB
    file's JSON header; None without one (trimesh says why)."""
    nodes = header.get("nodes", []) if header is not None else None
    if not isinstance(nodes, list):
        return None
    named = {n["name"] for n in nodes if isinstance(n, dict) and isinstance(n.get("name"), str)}
    return named, {str(i) for i, n in enumerate(nodes) if not (isinstance(n, dict) and isinstance(n.get("name"), str))}


def _parts(where, pieces, normals, crease_angle, notes):
    """AssetParts of (geometry key, trimesh geometry, world_from_object, name) pieces; one Mesh per geometry."""
    import trimesh

    meshes = {}
    parts = []
    for key, geometry, matrix, name in pieces:
        if not isinstance(geometry, trimesh.Trimesh):
            notes.append(f"a {type(geometry).__name__} (not triangles: dropped)")
            continue
        if len(geometry.faces) == 0:
            continue
        matrix = np.array(matrix, dtype=np.float64)
        if not (np.all(np.isfinite(matrix)) and np.linalg.svd(matrix[:3, :3], compute_uv=False)[2] > 0):
            notes.append(f"node {name!r}, whose transform is singular or not finite (a zero scale hides it: "
                         f"dropped)")
            continue
        mirrored = bool(np.linalg.det(matrix[:3, :3]) < 0)
        if (key, mirrored) not in meshes:
            if key not in meshes:
                try:
                    meshes[key] = convert_trimesh(Mesh, geometry, normals, crease_angle, None, key, notes)
                except MeshError as exc:
                    raise MeshFileError(f"{where}: {exc}") from None
            if mirrored:
                m = meshes[key]
                meshes[key, True] = Mesh(m.positions, m.faces[:, ::-1], m.normals, m.uv, m.colors,
                                         material=m.material, name=m.name)
            else:
                meshes[key, False] = meshes[key]
        mesh = meshes[key, mirrored]
        material = mesh.material if mesh.material is not None else Material()
        matrix.flags.writeable = False
        parts.append(AssetPart(mesh, material, matrix, name))
    return parts


# Suffixes trimesh does not know, as the format it reads them in
SUFFIX_ALIASES = {"tgz": "tar.gz", "tbz2": "tar.bz2"}
# The file type trimesh is given for an archive: its decompress takes any type ending in "bz2" for a bare bz2
# stream (a .tar.bz2 became one member, the tar itself, and no triangles), and its tar branch opens any
# compression (tarfile's mode "r")
TRIMESH_ARCHIVE_TYPE = {"tar.bz2": "tar.gz"}
# Formats trimesh reads only with a library raster does not install: (what the format is, what to install)
OPTIONAL_FORMATS = {"dae": ("a COLLADA file", "pip install pycollada"),
                    "zae": ("a zipped COLLADA file", "pip install pycollada"),
                    "3mf": ("a 3MF file", "pip install lxml networkx")}


def is_mesh_file(path):
    """Whether load_asset reads `path` by its suffix (a format trimesh reads here, or an alias of one)."""
    import trimesh

    return _file_type(os.fspath(path), trimesh.available_formats()) is not None


def _file_type(path, formats):
    """The trimesh file type of `path` (the longest matching suffix: "x.tar.bz2" is a tar.bz2), or None."""
    lower = path.lower()
    matching = [f for f in formats if lower.endswith("." + f)]
    matching += [f for alias, f in SUFFIX_ALIASES.items() if f in formats and lower.endswith("." + alias)]
    return max(matching, key=len) if matching else None


def _read(caller, path, notes):
    """(what trimesh loads from `path`: a Scene, Trimesh or other geometry, after checking the file; for a
    glTF / GLB file its node names as _gltf_node_names gives them, else None)."""
    import trimesh

    formats = sorted(trimesh.available_formats())
    file_type = _file_type(path, formats)

    def check_suffix():
        if file_type is None:
            suffix = os.path.splitext(path)[1]
            optional = OPTIONAL_FORMATS.get(suffix.lower().lstrip("."))
            if optional:
                raise MeshFileError(f"{caller}: {path} is {optional[0]}, which trimesh reads only with a library "
                                    f"that is not installed here ({optional[1]})")
            found = f"its suffix {suffix!r} is not one" if suffix else "it has no suffix to tell its format by"
            aliases = [f".{alias}" for alias, f in SUFFIX_ALIASES.items() if f in formats]
            raise MeshFileError(f"{caller}: {path} is not in a supported mesh format ({found}); "
                                f"supported: {', '.join(sorted(['.' + f for f in formats] + aliases))}")

    limit = file_limit()
    try:
        data = read_input(path, "a mesh file", limit, check_suffix)
    except InputError as exc:
        raise MeshFileError(f"{caller}: {exc}") from None
    node_names = materials = header = None
    if _check_archive(caller, path, file_type, data, limit):
        node_names = _check_members(f"{caller}: {path}", path, file_type, data, limit, notes)
    elif file_type in ("gltf", "glb"):
        header = gltf.check(f"{caller}: {path}", path, data, limit, notes)
        node_names = _gltf_node_names(header)
        if header is not None:
            data = gltf.select_texture_sets(data, header, notes)
            data, materials = gltf.tag_materials(data, header)
    elif file_type == "obj":
        data = obj.checked_faces(f"{caller}: {path}", data)
    # trimesh reads what the file references (buffers, materials, textures) through read_input as well
    resolver = trimesh_resolver(path, "a file a mesh file references", limit)
    stream = io.BytesIO(data)
    stream.name = path  # trimesh names a bz2's member by its archive's name ("mesh.obj.bz2": an OBJ)
    try:
        loaded = trimesh.load(stream, file_type=TRIMESH_ARCHIVE_TYPE.get(file_type, file_type), resolver=resolver,
                              process=False)
    except InputError as exc:
        raise MeshFileError(f"{caller}: cannot read {path}: {exc}") from None
    except Exception as exc:  # trimesh raises many kinds for unreadable files
        reason = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise MeshFileError(f"{caller}: cannot read {path}: {reason}") from None
    if file_type == "obj":
        obj.note_materials(path, data, loaded, limit, notes)
    if materials is not None:
        _untag_materials(loaded, materials, header)
    return loaded, node_names


def _untag_materials(loaded, materials, header):
    """Give each material trimesh read from a tagged glTF file (gltf.tag_materials) its own name back, as
    `raster_gltf` the JSON object the file wrote for it and as `raster_sampling` its textures' samplers
    (gltf.texture_sampling): material_from_trimesh reads what trimesh does not."""
    import trimesh

    geometries = loaded.geometry.values() if isinstance(loaded, trimesh.Scene) else [loaded]
    for geometry in geometries:
        material = getattr(getattr(geometry, "visual", None), "material", None)
        for each in getattr(material, "materials", None) or [material]:
            source = gltf.gltf_material(each, materials)
            if source is not None:
                each.raster_gltf = source
                each.raster_sampling = gltf.texture_sampling(source, header)


def _check_archive(caller, path, file_type, data, limit):
    """Refuse an archive whose contents exceed `limit` bytes, before trimesh decompresses any of it.

    A zip's directory declares each member's size (and zipfile reads no more than that); a gzip or bzip2
    stream declares nothing, so it is decompressed here a chunk at a time, up to the limit, and dropped.
    An archive that cannot be read is left to trimesh to say why. Returns whether `file_type` is an archive's.
    """
    if file_type == "zip":
        try:
            total = sum(info.file_size for info in zipfile.ZipFile(io.BytesIO(data)).infolist())
        except (zipfile.BadZipFile, OSError, ValueError):
            return
        declared = "its directory declares"
    elif file_type in ("bz2", "tar.bz2", "tar.gz"):
        total = 0
        stream = io.BytesIO(data)
        try:  # GzipFile's first argument is a file name: its stream goes by keyword
            with gzip.GzipFile(fileobj=stream) if file_type == "tar.gz" else bz2.BZ2File(stream) as stream:
                while total <= limit and (chunk := stream.read(2**20)):
                    total += len(chunk)
        except (OSError, EOFError, ValueError):
            return
        declared = "it decompresses to more than" if total > limit else ""
    else:
        return
    if total > limit:
        raise MeshFileError(f"{caller}: {path}: {declared} {total:,} bytes of contents; an archive may hold at "
                            f"most {limit:,} bytes here (the memory available to parse them)")
    return True


def _check_members(where, path, file_type, data, limit, notes):
    """Check an archive's glTF, GLB and OBJ members as files of their own are checked, before trimesh loads
    them (it skips a member that fails, so a member's MemoryError would be silent): decompressed as trimesh
    decompresses them, within `limit` (_check_archive). An OBJ member's negative indices are checked but not
    rewritten. Returns the node names (_gltf_node_names) of an archive whose one mesh file is a glTF, else
    None."""
    import trimesh

    stream = io.BytesIO(data)
    stream.name = path  # a bz2's member is named by its archive's name, as trimesh names it
    try:
        members = trimesh.util.decompress(stream, TRIMESH_ARCHIVE_TYPE.get(file_type, file_type))
    except Exception:  # an archive trimesh cannot read: trimesh says why
        return None
    headers, mesh_files = [], 0
    for name, member in members.items():
        suffix = name.lower().rsplit(".", 1)[-1]
        name = os.path.basename(name) if file_type == "bz2" else name  # the archive's path, less ".bz2"
        mesh_files += is_mesh_file(name)
        if suffix in ("gltf", "glb"):
            headers.append(gltf.check(f"{where}: {name}", None, member.read(), limit, notes))
        elif suffix == "obj":
            obj.checked_faces(f"{where}: {name}", member.read())
    # trimesh renames nodes when it joins several files' scenes: names are known for one file alone
    return _gltf_node_names(headers[0]) if mesh_files == 1 and len(headers) == 1 else None
