"""Triangle meshes: the geometry a scene object draws.

A `Mesh` holds, in object space:
  positions (N, 3) float64
  faces     (M, 3) int32, indices into positions, counter-clockwise seen from
            the front (OpenGL's default front face)
  normals   (N, 3) float64, unit length, one per vertex
The arrays are validated once, made read-only and shared by every object that
draws the mesh, so the renderer can pack them once and reuse them every frame.
"""

import os

import numpy as np

from .errors import MeshError, MeshFileError, RasterTypeError
from .limits import MAX_ELEMENTS, MAX_FACES, MAX_VALUE
from .validate import bounded, choice, real_array, show

NORMAL_MODES = ("vertex", "face")


def _float_array(name, value, columns):
    """An (N, columns) float64 copy of `value`, finite; sizes are checked before the copy is made."""
    array = real_array(name, value, f"an (N, {columns}) array of real numbers")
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
    integral = array.dtype.kind in "iu"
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


class Mesh:
    """An indexed triangle mesh with per-vertex normals (see the module docstring).

    The arrays are read-only properties: a mesh is validated once, when built.
    Empty meshes (no faces) and degenerate, zero-area faces are allowed and draw
    nothing; positions must be finite and at most MAX_VALUE (1e30) in size.
    """

    def __init__(self, positions, faces, normals=None, *, material=None, name=None):
        positions, faces = _checked_geometry(positions, faces)
        if normals is None:
            normals = averaged_normals(positions, faces)
        else:
            normals = _float_array("Mesh normals", normals, 3)
            if normals.shape != positions.shape:
                raise RasterTypeError(f"Mesh normals must have the shape of positions {positions.shape}; "
                                      f"got {normals.shape}")
            normals, nonzero = _unit_rows(normals)
            zero = np.flatnonzero(~nonzero)
            if len(zero):
                raise MeshError(f"Mesh normals[{zero[0]}] has zero length; every vertex needs a direction "
                                f"({len(zero)} normals are zero)")
        for array in (positions, faces, normals):
            array.flags.writeable = False
        self._positions = positions
        self._faces = faces
        self._normals = normals
        self._extent = float(np.abs(positions).max(initial=0.0))
        # The material a mesh file declared (OBJ/MTL), used when no material is given.
        self.material = material
        self.name = name

    positions = property(lambda self: self._positions, doc="(N, 3) float64 object-space positions, read-only")
    faces = property(lambda self: self._faces, doc="(M, 3) int32 vertex indices, read-only")
    normals = property(lambda self: self._normals, doc="(N, 3) float64 unit normals, read-only")
    extent = property(lambda self: self._extent, doc="the largest absolute position component (0 when empty)")

    def __repr__(self):
        label = f" {self.name!r}" if self.name else ""
        return f"<Mesh{label}: {len(self.positions)} vertices, {len(self.faces)} faces>"

    @property
    def bounds(self):
        """(2, 3) array: the minimum and maximum corner of the positions (zeros when empty)."""
        if len(self.positions) == 0:
            return np.zeros((2, 3))
        return np.array([self.positions.min(axis=0), self.positions.max(axis=0)])

    @classmethod
    def from_trimesh(cls, tm, normals="vertex", *, material=None, name=None):
        """A Mesh from a `trimesh.Trimesh`.

        normals="vertex": area-weighted averaged vertex normals on the shared vertices.
        normals="face":   every face gets its own three vertices carrying its normal,
                          so each triangle shades as a flat facet (+z for a zero-area face).
        """
        choice("Mesh.from_trimesh normals", normals, NORMAL_MODES, MeshError)
        if normals == "vertex":
            return cls(tm.vertices, tm.faces, material=material, name=name)
        positions, faces = _checked_geometry(tm.vertices, tm.faces)
        corners = positions[faces].reshape(-1, 3)
        extent = np.abs(positions).max(initial=0.0)
        area_vectors = face_normals(positions / extent if extent > 0 else positions, faces)
        face_normal, nonzero = _unit_rows(area_vectors)
        face_normal[~nonzero] = (0.0, 0.0, 1.0)
        return cls(corners, np.arange(len(corners)).reshape(-1, 3), np.repeat(face_normal, 3, axis=0),
                   material=material, name=name)


def _checked_geometry(positions, faces):
    """Validated (positions float64, faces int32) of a mesh."""
    positions = _float_array("Mesh positions", positions, 3)
    bounded("Mesh positions", positions, MeshError, MAX_VALUE)
    return positions, _face_array(faces, len(positions))


def load_mesh(path, normals="vertex"):
    """Load any mesh format trimesh reads (OBJ, PLY, STL, GLB, OFF, ...).

    A file holding a scene of several meshes is flattened: every mesh is moved by
    its node transform and all are concatenated. An OBJ's MTL material (Ka, Kd,
    Ks, Ns) becomes the mesh's `material`.
    """
    import trimesh

    from .material import material_from_trimesh

    choice("load_mesh normals", normals, NORMAL_MODES, MeshError)
    path = os.fspath(path)
    if not os.path.exists(path):
        raise MeshFileError(f"load_mesh: no such file: {path}")
    if os.path.isdir(path):
        raise MeshFileError(f"load_mesh: {path} is a folder, not a mesh file")
    formats = sorted(trimesh.available_formats())
    if not any(path.lower().endswith("." + f) for f in formats):
        suffix = os.path.splitext(path)[1]
        found = f"its suffix {suffix!r} is not one" if suffix else "it has no suffix to tell its format by"
        raise MeshFileError(f"load_mesh: {path} is not in a supported mesh format ({found}); "
                            f"supported: {', '.join('.' + f for f in formats)}")
    try:
        loaded = trimesh.load(path, process=False)
    except Exception as exc:  # trimesh raises many kinds for unreadable files
        reason = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise MeshFileError(f"load_mesh: cannot read {path}: {reason}") from None
    if isinstance(loaded, trimesh.Scene):
        if not loaded.geometry:
            raise MeshFileError(f"load_mesh: {path} holds no triangles")
        material = None
        for geometry in loaded.geometry.values():
            material = material or material_from_trimesh(geometry)
        meshes = [g for g in loaded.dump() if isinstance(g, trimesh.Trimesh)]
        if not meshes:
            raise MeshFileError(f"load_mesh: {path} holds no triangle meshes")
        tm = trimesh.util.concatenate(meshes)
    elif isinstance(loaded, trimesh.Trimesh):
        tm = loaded
        material = material_from_trimesh(tm)
    else:
        raise MeshFileError(f"load_mesh: {path} holds a {type(loaded).__name__}, not triangles")
    if len(tm.faces) == 0:
        raise MeshFileError(f"load_mesh: {path} holds no triangles")
    name = os.path.splitext(os.path.basename(path))[0]
    try:
        return Mesh.from_trimesh(tm, normals, material=material, name=name)
    except MeshError as exc:
        raise MeshFileError(f"load_mesh: {path}: {exc}") from None
