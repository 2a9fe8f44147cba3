"""Triangle meshes: the geometry a scene object draws, and the attributes it carries.

A `Mesh` holds, in object space:
  positions (N, 3) float64
  faces     (M, 3) int32, indices into positions, counter-clockwise seen from
            the front (OpenGL's default front face)
  normals   (N, 3) float64, unit length, one per vertex
  uv        (N, 2) float64 texture coordinates (OpenGL's: v = 0 at the image's
            bottom row), or None
  colors    (N, 4) float64 RGBA vertex colours in [0, 1] (given as RGB, alpha 1), or None;
            a vertex colour multiplies k_a and k_d, as glTF's COLOR_0 multiplies the base
            colour (alpha is kept, not drawn: raster draws opaque)
The arrays are validated once, made read-only and shared by every object that
draws the mesh, so the renderer can pack them once and reuse them every frame.

Normals from a mesh's shape (`Mesh.from_trimesh`, `raster.load_asset`, `raster.load_mesh`):
  "vertex"  one normal per vertex, the area-weighted average of its faces' normals
  "face"    every face its own three vertices carrying its geometric normal (faceted)
  "auto"    the normals the mesh came with (its file's), else crease normals: the corners of a
            vertex whose faces meet across edges at less than `crease_angle` degrees (30 unless
            given) share their area-weighted average; across a sharper edge the vertex is split,
            so a box keeps its corners and a sphere stays smooth. Vertices at the same position
            count as one for this (files split them at texture seams, which must not crease).
Splitting a vertex copies its uv and colour; per-face colours become per-vertex ones
the same way.
"""

import math
import numbers
import os

import numpy as np

from ..errors import MeshError, RasterTypeError, warn_dropped
from ..pipeline.limits import MAX_ELEMENTS, MAX_FACES, MAX_UV, MAX_VALUE
from .material import Material, gltf_uv, material_from_trimesh
from ..validate import bounded, choice, frozen, real, real_array, show

NORMAL_MODES = ("auto", "vertex", "face")
DEFAULT_CREASE_ANGLE = 30.0
# A normal whose squared length is this close to 1 is unit length to rounding
UNIT_TOLERANCE = 1e-12


def _float_array(name, value, columns):
    """An (N, columns) float64 copy of `value`, finite; sizes are checked before the copy is made."""
    array = real_array(name, value, f"an (N, {columns}) array of real numbers", MeshError)
    if array.size == 0:
        array = array.reshape(0, columns)  # [] is an empty mesh
    if array.ndim != 2 or array.shape[1] != columns:
        raise RasterTypeError(f"{name} must have shape (N, {columns}); got {array.shape}")
    if len(array) > MAX_ELEMENTS:
        raise MeshError(f"{name}: {len(array)} vertices is more than the {MAX_ELEMENTS} supported")
    array = np.array(array, dtype=np.float64)
    bad = np.flatnonzero(~np.all(np.isfinite(array), axis=1))
    if len(bad):
        raise MeshError(f"{name}[{bad[0]}] must be finite; got {array[bad[0]].tolist()} "
                        f"({len(bad)} of {len(array)} vertices are not finite)")
    return array


def _face_array(value, vertex_count):
    try:
        array = np.asarray(value)
    except (TypeError, ValueError):  # ragged nested sequences
        raise RasterTypeError("Mesh faces must be an (M, 3) array of integers") from None
    if array.size == 0:
        array = array.reshape(0, 3).astype(np.int32)
    # Python integers numpy keeps as objects (beyond 64 bits) are compared as they are: out of range
    integral = array.dtype.kind in "iu" or (array.dtype == object and all(
        isinstance(v, numbers.Integral) and not isinstance(v, (bool, np.bool_)) for v in array.flat))
    if array.dtype.kind == "f" and np.all(np.isfinite(array)) and np.all(array == np.round(array)):
        integral = True  # whole numbers stored as floats, as some loaders return them
    if not integral:
        raise RasterTypeError(f"Mesh faces must be an (M, 3) array of integers; got dtype {array.dtype}")
    if array.ndim != 2 or array.shape[1] != 3:
        raise RasterTypeError(f"Mesh faces must have shape (M, 3); got {array.shape}")
    if len(array) > MAX_FACES:
        raise MeshError(f"Mesh faces: {len(array)} faces is more than the {MAX_FACES} supported")
    if len(array):
        # compared before any cast, so that no index wraps around into range
        outside = (array < 0) | (array >= vertex_count)
        if outside.any():
            face, corner = (int(i) for i in np.argwhere(outside)[0])
            raise MeshError(f"Mesh faces[{face}][{corner}] = {show(array[face, corner])} is out of range: "
                            f"expected 0 <= index < {vertex_count} (the number of positions); "
                            f"{int(outside.sum())} indices are out of range")
    return array.astype(np.int32)


def _checked_normals(value, shape):
    normals = _float_array("Mesh normals", value, 3)
    if normals.shape != shape:
        raise RasterTypeError(f"Mesh normals must have the shape of positions {shape}; got {normals.shape}")
    zero = np.flatnonzero(~(np.abs(normals).max(axis=1, initial=0.0) > 0))
    if len(zero):
        raise MeshError(f"Mesh normals[{zero[0]}] has zero length; every vertex needs a direction "
                        f"({len(zero)} normals are zero)")
    return normals


def _restored_mesh(positions, faces, normals, uv, colors, material, name):
    """A copied or unpickled Mesh, every array checked again as the constructor checks it.

    Normals already of unit length (to rounding) are kept as they are, so that a copy draws exactly
    as its original; any other is normalised.
    """
    positions, faces = _checked_geometry(positions, faces)
    normals = _checked_normals(normals, positions.shape)
    unit = np.abs(np.einsum("ij,ij->i", normals, normals) - 1.0) <= UNIT_TOLERANCE
    normals = np.where(unit[:, None], normals, _unit_rows(normals)[0])
    mesh = Mesh.__new__(Mesh)
    mesh._set(positions, faces, normals, uv, colors, material, name)
    return mesh


def _unit_rows(vectors):
    """Rows scaled to unit length and their pre-normalisation length > 0 mask.

    Each row is first divided by its largest component, so that neither a huge
    (1e200) nor a tiny (1e-200) vector overflows or underflows its length.
    """
    largest = np.abs(vectors).max(axis=1, initial=0.0)
    nonzero = largest > 0
    scaled = vectors / np.where(nonzero, largest, 1.0)[:, None]
    length = np.linalg.norm(scaled, axis=1)
    return scaled / np.where(nonzero, length, 1.0)[:, None], nonzero


def face_normals(positions, faces):
    """Unnormalised geometric normals, (M, 3): twice each face's area vector."""
    p0, p1, p2 = (positions[faces[:, k]] for k in range(3))
    return np.cross(p1 - p0, p2 - p0)


def averaged_normals(positions, faces):
    """Vertex normals as the normalised, area-weighted average of the adjacent faces' normals.

    A vertex no non-degenerate face touches gets +z, so the array stays unit length.
    """
    # area weights are relative, so the positions may be rescaled first: then no
    # cross product of huge (1e30) coordinates overflows, nor of tiny ones underflows
    extent = np.abs(positions).max(initial=0.0)
    area_vectors = face_normals(positions / extent if extent > 0 else positions, faces)
    sums = np.zeros_like(positions)
    for k in range(3):
        np.add.at(sums, faces[:, k], area_vectors)
    normals, nonzero = _unit_rows(sums)
    normals[~nonzero] = (0.0, 0.0, 1.0)
    return normals




def _uv_array(value, count):
    uv = _float_array("Mesh uv", value, 2)
    if len(uv) != count:
        raise RasterTypeError(f"Mesh uv must have one row per position, shape ({count}, 2); got {uv.shape}")
    bounded("Mesh uv", uv, MeshError, MAX_UV)
    return uv


def _color_array(value, count):
    expected = "an (N, 3) or (N, 4) array of floats in [0, 1] or of uint8 (0-255)"
    array = real_array("Mesh colors", value, expected, MeshError)
    if array.size == 0:
        array = array.reshape(0, 4)
    if array.ndim != 2 or array.shape[1] not in (3, 4):
        raise RasterTypeError(f"Mesh colors must have shape (N, 3) or (N, 4); got {array.shape}")
    if len(array) != count:
        raise RasterTypeError(f"Mesh colors must have one row per position, shape ({count}, 3) or ({count}, 4); "
                              f"got {array.shape}")
    if array.dtype == np.uint8:
        colors = array / 255.0
    elif array.dtype.kind == "f":
        colors = np.array(array, dtype=np.float64)
        bad = ~((colors >= 0.0) & (colors <= 1.0))
        if bad.any():
            row, column = (int(i) for i in np.argwhere(bad)[0])
            raise MeshError(f"Mesh colors[{row}][{column}] = {float(colors[row, column])!r} is out of range: "
                            f"expected floats in [0, 1] (or uint8 0-255); {int(bad.any(axis=1).sum())} "
                            f"vertices are out of range")
    else:
        raise RasterTypeError(f"Mesh colors must be {expected}; got dtype {array.dtype} (write 8-bit colours "
                              f"as uint8, e.g. np.array(colors, dtype=np.uint8))")
    if colors.shape[1] == 3:
        colors = np.column_stack([colors, np.ones(len(colors))])
    return colors


def checked_crease_angle(value):
    angle = real("crease_angle", value, MeshError)
    if not 0.0 <= angle <= 180.0:
        raise MeshError(f"crease_angle must be in [0, 180] degrees; got {show(value)!r}")
    return angle


def _unit_face_normals(positions, faces):
    """Unit geometric normals (M, 3) and their area vectors (M, 3); +z for a zero-area face.

    Positions are rescaled first (area weights are relative), so that no cross
    product of huge (1e30) coordinates overflows, nor of tiny ones underflows.
    """
    extent = np.abs(positions).max(initial=0.0)
    area_vectors = face_normals(positions / extent if extent > 0 else positions, faces)
    unit, nonzero = _unit_rows(area_vectors)
    unit[~nonzero] = (0.0, 0.0, 1.0)
    return unit, area_vectors, nonzero


def _ranks(columns):
    """For rows of small non-negative integer columns, each row's rank among the distinct rows (lexicographic)."""
    code = np.zeros(len(columns[0]), dtype=np.int64)
    for column in columns:
        code = code * (int(column.max(initial=0)) + 1) + column
        code = np.unique(code, return_inverse=True)[1].reshape(-1)  # ranks stay below 3 M: no overflow
    return code


def _crease_groups(positions, faces, crease_angle):
    """Smoothing groups of the corners (M, 3) and each group's unit normal (see the module docstring)."""
    import scipy.sparse
    from scipy.sparse.csgraph import connected_components

    count = len(faces)
    unit, area_vectors, nonzero = _unit_face_normals(positions, faces)
    # equal positions, one id each (1-D uniques per coordinate: several times faster than rows)
    weld = _ranks([np.unique(positions[:, k], return_inverse=True)[1].reshape(-1) for k in range(3)])
    welded = weld[faces].astype(np.int64)
    # Each face edge (a, b) with the corners at its ends; a shared edge joins the corners at each end
    corner = np.arange(3 * count, dtype=np.int64).reshape(count, 3)
    a, b = welded, welded[:, [1, 2, 0]]
    corner_a, corner_b = corner, corner[:, [1, 2, 0]]
    swap = a > b
    a, b = np.where(swap, b, a).ravel(), np.where(swap, a, b).ravel()
    corner_a, corner_b = np.where(swap, corner_b, corner_a).ravel(), np.where(swap, corner_a, corner_b).ravel()
    proper = a != b
    key = (a * (int(weld.max(initial=0)) + 1) + b)[proper]
    order = np.argsort(key, kind="stable")
    key, corner_a, corner_b = key[order], corner_a[proper][order], corner_b[proper][order]
    shared = np.flatnonzero(key[1:] == key[:-1])
    f, g = corner_a[shared] // 3, corner_a[shared + 1] // 3
    cosine = np.einsum("ij,ij->i", unit[f], unit[g])
    smooth = shared[nonzero[f] & nonzero[g] & (cosine >= math.cos(math.radians(crease_angle)))]
    rows = np.concatenate([corner_a[smooth], corner_b[smooth]])
    cols = np.concatenate([corner_a[smooth + 1], corner_b[smooth + 1]])
    graph = scipy.sparse.coo_matrix((np.ones(len(rows), dtype=np.int8), (rows, cols)), shape=(3 * count,) * 2)
    groups, labels = connected_components(graph, directed=False)
    weights = np.repeat(area_vectors, 3, axis=0)
    sums = np.column_stack([np.bincount(labels, weights[:, k], minlength=groups) for k in range(3)])
    normals, length = _unit_rows(sums)
    normals[~length] = (0.0, 0.0, 1.0)
    return labels.reshape(count, 3), normals


def _split(positions, faces, mode, crease_angle, given_normals, corner_key):
    """The vertices of a mesh with `mode`'s normals (see the module docstring).

    Returns (source (K,) the position index of each new vertex and corners (K,) one
    of its corners, 3 f + k, both None when the vertices stay as given; faces (M, 3);
    normals (K, 3), or None for averaged ones). A new vertex is one distinct
    (position index, normal group, corner_key) among the corners; corner_key (M, 3)
    splits vertices further (per-face colours).
    """
    if mode != "face" and corner_key is None and (mode == "vertex" or given_normals is not None):
        return None, None, faces, given_normals if mode == "auto" else None
    count = len(faces)
    if mode == "face":  # every corner its own vertex, in corner order
        corners = np.arange(3 * count, dtype=np.int64)
        new_faces = corners.reshape(count, 3)
    else:
        if mode == "auto" and given_normals is None:
            group, group_normals = _crease_groups(positions, faces, crease_angle)
        else:
            group = faces.astype(np.int64)
        columns = [faces.ravel().astype(np.int64), group.ravel()]
        if corner_key is not None:
            columns.append(corner_key.ravel().astype(np.int64))
        rank = _ranks(columns)
        corners = np.unique(rank, return_index=True)[1]  # the first corner of each new vertex
        new_faces = rank.reshape(count, 3)
    source = faces.ravel()[corners]
    if mode == "face":
        normals = _unit_face_normals(positions, faces)[0][corners // 3]
    elif mode == "auto" and given_normals is None:
        normals = group_normals[group.ravel()[corners]]
    elif given_normals is not None:
        normals = given_normals[source]
    else:
        normals = averaged_normals(positions, faces)[source]
    return source, corners, new_faces, normals


class Mesh:
    """An indexed triangle mesh with per-vertex normals, and optional uv and colours (see the module docstring).

    The arrays are read-only properties whose memory cannot be made writable: a mesh is validated
    when built, and a copy or unpickled mesh is validated again.
    Empty meshes (no faces) and degenerate, zero-area faces are allowed and draw
    nothing; positions must be finite and at most MAX_VALUE (1e30) in size, uv
    finite and at most MAX_UV (2^20), colours floats in [0, 1] or uint8.

    Parameters
    ----------
    positions : array_like
        (N, 3) real numbers: object-space vertex positions.
    faces : array_like
        (M, 3) integers: indices into `positions`, counter-clockwise seen from the front (OpenGL's
        default front face).
    normals : array_like, optional
        (N, 3) per-vertex normals, normalised here; None: the area-weighted average of the faces'
        normals at each vertex.
    uv : array_like, optional
        (N, 2) texture coordinates, OpenGL's (v = 0 at the image's bottom row).
    colors : array_like, optional
        (N, 3) or (N, 4) vertex colours: floats in [0, 1] or uint8 (value / 255); RGB gets alpha 1.
    material : Material, optional
        The material the mesh's file declared, used by `Scene.add` when it is given none.
    name : str, optional
        A name, shown in messages (a file's, a glTF node's).

    Attributes
    ----------
    positions : numpy.ndarray
        (N, 3) float64, read-only.
    faces : numpy.ndarray
        (M, 3) int32, read-only.
    normals : numpy.ndarray
        (N, 3) float64 unit normals, read-only.
    uv : numpy.ndarray or None
        (N, 2) float64, read-only.
    colors : numpy.ndarray or None
        (N, 4) float64 RGBA in [0, 1], read-only.
    extent : float
        The largest absolute position component (0 when empty).
    bounds : numpy.ndarray
        (2, 3): the minimum and the maximum corner of the positions.

    Raises
    ------
    RasterTypeError
        An array of the wrong shape or dtype (faces that are not integers, colours of another integer
        type than uint8).
    MeshError
        A face index out of range (face and corner named), a position, normal or uv that is not finite
        or too large, a zero-length normal, a colour outside [0, 1], more than 2^31 - 1 vertices or
        195,225,786 faces.

    Examples
    --------
    >>> import raster
    >>> square = raster.Mesh([(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)], [(0, 1, 2), (0, 2, 3)],
    ...                      uv=[(0, 0), (1, 0), (1, 1), (0, 1)])
    >>> square
    <Mesh: 4 vertices, 2 faces, uv>
    >>> square.normals[0].tolist()       # both faces are counter-clockwise seen from +z
    [0.0, 0.0, 1.0]
    >>> square.bounds.tolist()
    [[0.0, 0.0, 0.0], [1.0, 1.0, 0.0]]
    >>> square.positions.flags.writeable
    False
    """

    def __init__(self, positions, faces, normals=None, uv=None, colors=None, *, material=None, name=None):
        positions, faces = _checked_geometry(positions, faces)
        if normals is not None:
            normals = _checked_normals(normals, positions.shape)
        self._set(positions, faces, averaged_normals(positions, faces) if normals is None else _unit_rows(normals)[0],
                  uv, colors, material, name)

    def _set(self, positions, faces, normals, uv, colors, material, name):
        uv = None if uv is None else _uv_array(uv, len(positions))
        colors = None if colors is None else _color_array(colors, len(positions))
        # frozen copies: what the renderer packs cannot change after these checks
        self._positions, self._faces, self._normals = frozen(positions), frozen(faces), frozen(normals)
        self._uv = None if uv is None else frozen(uv)
        self._colors = None if colors is None else frozen(colors)
        self._extent = float(np.abs(positions).max(initial=0.0))
        self._faces_on_a_line = None  # Scene.pack_geometry's, found once
        # The material a mesh file declared, used when no material is given.
        self.material = material
        self.name = name

    def __reduce__(self):
        return _restored_mesh, (self._positions, self._faces, self._normals, self._uv, self._colors,
                                self.material, self.name)

    positions = property(lambda self: self._positions, doc="(N, 3) float64 object-space positions, read-only")
    faces = property(lambda self: self._faces, doc="(M, 3) int32 vertex indices, read-only")
    normals = property(lambda self: self._normals, doc="(N, 3) float64 unit normals, read-only")
    uv = property(lambda self: self._uv, doc="(N, 2) float64 texture coordinates (v = 0 at the bottom), or None")
    colors = property(lambda self: self._colors, doc="(N, 4) float64 RGBA vertex colours in [0, 1], or None")
    extent = property(lambda self: self._extent, doc="the largest absolute position component (0 when empty)")

    def __repr__(self):
        label = f" {self.name!r}" if self.name else ""
        extras = "".join(f", {what}" for what, array in (("uv", self._uv), ("colors", self._colors))
                         if array is not None)
        return f"<Mesh{label}: {len(self.positions)} vertices, {len(self.faces)} faces{extras}>"

    @property
    def bounds(self):
        """(2, 3) array: the minimum and maximum corner of the positions (zeros when empty).

        Returns
        -------
        numpy.ndarray
            ``[minimum, maximum]``, float64.
        """
        if len(self.positions) == 0:
            return np.zeros((2, 3))
        return np.array([self.positions.min(axis=0), self.positions.max(axis=0)])

    @classmethod
    def from_trimesh(cls, tm, normals="auto", *, crease_angle=DEFAULT_CREASE_ANGLE, material=None, name=None):
        """A Mesh from a `trimesh.Trimesh`, with its texture coordinates, colours and material.

        The trimesh's visual gives uv (TextureVisuals), vertex or face colours (ColorVisuals, or glTF's
        COLOR_0 beside a texture) and, unless `material` is given, the material its file declared
        (``raster.model.material.material_from_trimesh``). ``scene.add(tm)`` calls this. For a
        trimesh.Scene, or a file of several parts, use `raster.load_asset`.

        Parameters
        ----------
        tm : trimesh.Trimesh
            The mesh.
        normals : {"auto", "vertex", "face"}
            ``"auto"``: the trimesh's own vertex normals when it has them (as loaded from its file),
            else crease normals; ``"vertex"``: every vertex the area-weighted average of its faces';
            ``"face"``: every face its own normal (faceted). The module docstring says more.
        crease_angle : float
            Degrees, for ``"auto"``: faces meeting at a sharper angle do not share a normal.
        material : Material, optional
            The material to carry instead of the file's.
        name : str, optional
            The mesh's name.

        Returns
        -------
        Mesh
            The mesh, its vertices split where normals or face colours differ.

        Raises
        ------
        RasterTypeError
            `tm` is not a trimesh.Trimesh (a path, a trimesh.Scene, a PointCloud: what to use instead
            is said).
        MeshError
            An unknown `normals` mode, a `crease_angle` outside [0, 180], or geometry Mesh refuses.

        Warns
        -----
        AssetWarning
            Once, listing what could not be carried over.

        Examples
        --------
        >>> import trimesh, raster
        >>> mesh = raster.Mesh.from_trimesh(trimesh.creation.box(), normals="auto")
        >>> len(mesh.faces), len(mesh.positions)     # the corners split at the 90-degree edges
        (12, 24)
        """
        notes = []
        mesh = convert_trimesh(cls, tm, normals, crease_angle, material, name, notes)
        warn_dropped("Mesh.from_trimesh", notes)
        return mesh


def convert_trimesh(cls, tm, normals, crease_angle, material, name, notes):
    """Mesh.from_trimesh, with what it could not carry over appended to `notes` rather than warned."""
    _require_trimesh(tm)
    choice("Mesh.from_trimesh normals", normals, NORMAL_MODES, MeshError)
    crease_angle = checked_crease_angle(crease_angle)
    positions, faces = _checked_geometry(tm.vertices, tm.faces)
    count = len(positions)
    given = None
    if normals == "auto" and "vertex_normals" in getattr(tm, "_cache", ()):  # set or loaded, not computed
        given = np.asarray(tm.vertex_normals, dtype=np.float64)
        largest = np.abs(given).max(axis=1, initial=0.0) if given.shape == (count, 3) else None
        if largest is None or not np.all(np.isfinite(given)) or not np.all(largest > 0):
            notes.append("vertex normals that are not finite and non-zero everywhere (crease normals used)")
            given = None
    uv, colors, face_colors = _visual_arrays(tm, count, len(faces), notes)
    moved = gltf_uv(tm, uv)  # a glTF texture transform, applied once to the one set a Mesh has
    if moved is not uv and not (np.all(np.isfinite(moved)) and np.abs(moved).max(initial=0.0) <= MAX_UV):
        notes.append(f"a KHR_texture_transform taking texture coordinates beyond {MAX_UV:g} (ignored)")
    else:
        uv = moved
    corner_key = None
    if face_colors is not None:
        corner_key = np.repeat(np.unique(face_colors, axis=0, return_inverse=True)[1].reshape(-1, 1), 3, axis=1)
    if material is None:
        material = material_from_trimesh(tm, notes)
        if material is None and (colors is not None or face_colors is not None):
            # the colours are the surface's: k_a = k_d = colour, as glColorMaterial's default
            material = Material(ambient=(1.0, 1.0, 1.0), diffuse=(1.0, 1.0, 1.0))
    source, corners, faces, vertex_normals = _split(positions, faces, normals, crease_angle, given, corner_key)
    if source is not None:
        positions = positions[source]
        uv = None if uv is None else uv[source]
        colors = None if colors is None else colors[source]
        if face_colors is not None:
            colors = face_colors[corners // 3]
    return cls(positions, faces, vertex_normals, uv, colors, material=material, name=name)


def _file_colors(values, what, notes):
    """Colours from a file or trimesh as floats in [0, 1]: uint8 and uint16 scaled, floats clamped with a note."""
    values = np.asarray(values)
    if values.dtype == np.uint8:
        return values / 255.0
    if values.dtype == np.uint16:
        return values / 65535.0
    values = np.array(values, dtype=np.float64)
    if not np.all(np.isfinite(values)):
        notes.append(f"{what} that are not finite (dropped)")
        return None
    if values.min(initial=0.0) < 0.0 or values.max(initial=1.0) > 1.0:
        notes.append(f"{what} outside [0, 1] (clamped)")
    return np.clip(values, 0.0, 1.0)


def _visual_arrays(tm, vertex_count, face_count, notes):
    """(uv (N, 2), vertex colours (N, 3|4), face colours (M, 3|4)) of a trimesh's visual; each may be None."""
    visual = getattr(tm, "visual", None)
    kind = getattr(visual, "kind", None)
    uv = colors = face_colors = None
    if kind == "texture":
        uv = getattr(visual, "uv", None)
        if uv is not None:
            uv = np.asarray(uv, dtype=np.float64)
            if uv.ndim != 2 or uv.shape[1] < 2 or len(uv) != vertex_count:
                notes.append(f"texture coordinates of shape {uv.shape} for {vertex_count} vertices (dropped)")
                uv = None
            else:
                uv = uv[:, :2]
                if not np.all(np.isfinite(uv)) or np.abs(uv).max(initial=0.0) > MAX_UV:
                    notes.append(f"texture coordinates that are not finite or beyond {MAX_UV:g} (dropped)")
                    uv = None
        stored = getattr(visual, "vertex_attributes", {}).get("color")  # glTF COLOR_0 beside a material
        if stored is not None:
            colors = _file_colors(stored, "vertex colours", notes)
    elif kind == "vertex":
        colors = _file_colors(visual.vertex_colors, "vertex colours", notes)
    elif kind == "face":
        face_colors = _file_colors(visual.face_colors, "face colours", notes)
    for name, array, rows in (("vertex colours", colors, vertex_count), ("face colours", face_colors, face_count)):
        if array is not None and (array.ndim != 2 or array.shape[1] not in (3, 4) or len(array) != rows):
            notes.append(f"{name} of shape {array.shape} for {rows} rows (dropped)")
            if name == "vertex colours":
                colors = None
            else:
                face_colors = None
    return uv, colors, face_colors


def _require_trimesh(tm):
    """Raise a RasterTypeError naming what `tm` is, unless it is a trimesh.Trimesh."""
    import trimesh

    if isinstance(tm, trimesh.Trimesh):
        return
    if tm is None:
        got = "None"
    elif isinstance(tm, (str, bytes, os.PathLike)):
        got = f"a path ({os.fsdecode(tm)!r}): load a file with raster.load_asset or raster.load_mesh"
    elif isinstance(tm, trimesh.Scene):
        got = ("a trimesh.Scene: raster.load_asset(scene) gives its parts with their transforms and materials, "
               "and Scene.add_asset(scene) adds them all")
    elif isinstance(tm, trimesh.PointCloud):
        got = "a trimesh.PointCloud, which has no triangles"
    else:
        got = f"a {type(tm).__module__}.{type(tm).__qualname__}"
    raise RasterTypeError(f"Mesh.from_trimesh expects a trimesh.Trimesh; got {got}")


def _checked_geometry(positions, faces):
    """Validated (positions float64, faces int32) of a mesh."""
    positions = _float_array("Mesh positions", positions, 3)
    bounded("Mesh positions", positions, MeshError, MAX_VALUE)
    return positions, _face_array(faces, len(positions))


