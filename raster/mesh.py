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
from .validate import choice

# Faces and vertices are addressed with int32 inside the kernels, and a face's
# id is stored per pixel in an int32 visibility buffer.
MAX_ELEMENTS = 2**31 - 1

NORMAL_MODES = ("vertex", "face")


def _float_array(name, value, columns):
    try:
        array = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise RasterTypeError(f"{name} must be an (N, {columns}) array of real numbers") from None
    if array.ndim != 2 or array.shape[1] != columns:
        raise RasterTypeError(f"{name} must have shape (N, {columns}); got {array.shape}")
    bad = np.flatnonzero(~np.all(np.isfinite(array), axis=1))
    if len(bad):
        raise MeshError(f"{name}[{bad[0]}] must be finite; got {array[bad[0]].tolist()} "
                        f"({len(bad)} vertices are not finite)")
    return array


def _face_array(value, vertex_count):
    array = np.asarray(value)
    if array.size == 0:
        array = array.reshape(0, 3)
    if array.dtype.kind not in "iu":
        if array.dtype.kind == "f" and np.all(np.isfinite(array)) and np.all(array == np.round(array)):
            array = array.astype(np.int64)
        else:
            raise RasterTypeError(f"Mesh faces must be an (M, 3) array of integers; got dtype {array.dtype}")
    if array.ndim != 2 or array.shape[1] != 3:
        raise RasterTypeError(f"Mesh faces must have shape (M, 3); got {array.shape}")
    if len(array) > MAX_ELEMENTS:
        raise MeshError(f"Mesh faces: {len(array)} faces is more than the {MAX_ELEMENTS} supported")
    if len(array):
        low, high = array.min(), array.max()
        if low < 0 or high >= vertex_count:
            flat = np.flatnonzero((array < 0) | (array >= vertex_count))[0]
            face, corner = divmod(int(flat), 3)
            raise MeshError(f"Mesh faces[{face}][{corner}] = {array[face, corner]} is out of range: "
                            f"expected 0 <= index < {vertex_count} (the number of positions)")
    return array.astype(np.int32)


def face_normals(positions, faces):
    """Unnormalised geometric normals, (M, 3): twice each face's area vector."""
    p0, p1, p2 = (positions[faces[:, k]] for k in range(3))
    return np.cross(p1 - p0, p2 - p0)


def averaged_normals(positions, faces):
    """Vertex normals as the normalised, area-weighted average of the adjacent faces' normals.

    A vertex no non-degenerate face touches gets +z, so the array stays unit length.
    """
    sums = np.zeros_like(positions)
    area_vectors = face_normals(positions, faces)
    for k in range(3):
        np.add.at(sums, faces[:, k], area_vectors)
    length = np.linalg.norm(sums, axis=1)
    lonely = ~(length > 0)
    sums[lonely] = (0.0, 0.0, 1.0)
    length[lonely] = 1.0
    return sums / length[:, None]


class Mesh:
    """An indexed triangle mesh with per-vertex normals (see the module docstring)."""

    def __init__(self, positions, faces, normals=None, *, material=None, name=None):
        positions = _float_array("Mesh positions", positions, 3)
        if len(positions) > MAX_ELEMENTS:
            raise MeshError(f"Mesh positions: {len(positions)} vertices is more than the {MAX_ELEMENTS} supported")
        faces = _face_array(faces, len(positions))
        if normals is None:
            normals = averaged_normals(positions, faces)
        else:
            normals = _float_array("Mesh normals", normals, 3)
            if normals.shape != positions.shape:
                raise RasterTypeError(f"Mesh normals must have the shape of positions {positions.shape}; "
                                      f"got {normals.shape}")
            length = np.linalg.norm(normals, axis=1)
            zero = np.flatnonzero(~(length > 0))
            if len(zero):
                raise MeshError(f"Mesh normals[{zero[0]}] has zero length; every vertex needs a direction")
            normals = normals / length[:, None]
        for array in (positions, faces, normals):
            array.flags.writeable = False
        self.positions = positions
        self.faces = faces
        self.normals = normals
        # The material a mesh file declared (OBJ/MTL), used when no material is given.
        self.material = material
        self.name = name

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

        normals="vertex": trimesh's averaged vertex normals on the shared vertices.
        normals="face":   every face gets its own three vertices carrying its normal,
                          so each triangle shades as a flat facet.
        """
        choice("Mesh.from_trimesh normals", normals, NORMAL_MODES, MeshError)
        positions = np.asarray(tm.vertices, dtype=np.float64)
        faces = np.asarray(tm.faces, dtype=np.int64).reshape(-1, 3)
        if normals == "face":
            corners = positions[faces].reshape(-1, 3)
            area_vectors = np.repeat(face_normals(positions, faces), 3, axis=0)
            length = np.linalg.norm(area_vectors, axis=1)
            degenerate = ~(length > 0)
            area_vectors[degenerate] = (0.0, 0.0, 1.0)
            return cls(corners, np.arange(len(corners)).reshape(-1, 3), area_vectors,
                       material=material, name=name)
        return cls(positions, faces, averaged_normals(positions, faces), material=material, name=name)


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
