"""Procedural meshes, centred on the origin, faces counter-clockwise seen from outside.

tetra_sphere is the lecture's sphere (Angel's ShadedSphere examples): a regular
tetrahedron whose faces are split recursively into four, every new vertex
pushed out to the unit sphere.

uv_sphere, box, plane and torus carry texture coordinates (OpenGL's: v up the
image), each seen unmirrored from outside: uv_sphere and torus have a seam of
duplicated vertices where u wraps from 1 to 0 (and torus where v does), so that
no face spans the whole image. tetra_sphere and icosphere have none: a texture
goes on uv_sphere.
"""

import math

import numpy as np

from ..errors import MeshError, RasterTypeError
from ..pipeline.memory import available_memory
from ..pipeline.limits import MAX_FACES, PRIMITIVE_BYTES_PER_FACE
from .mesh import Mesh, face_normals
from ..validate import choice, positive_int, real, show, vector

SPHERE_NORMALS = ("true", "face")


def _non_negative_int(name, value):
    if isinstance(value, (int, np.integer)) and not isinstance(value, bool) and value == 0:
        return 0
    return positive_int(name, value, MeshError)


def _check_size(primitive, counts, faces):
    """Refuse, before anything is allocated, a mesh beyond raster's face limit or the memory available to
    build it. counts: the primitive's count arguments by name; faces(*counts): the faces they make.

    Each of these primitives makes at least as many faces as any one of its counts, so a count over the
    limit is named alone (and the product of counts within it stays small enough to print). Vertices need
    no check of their own: there are at most four per face, within the 2^31 - 1 vertex limit.
    """
    for name, value in counts.items():
        if value > MAX_FACES:
            raise MeshError(f"{primitive} {name} must be at most {MAX_FACES:,} (the most faces a mesh may "
                            f"have); got {show(value)!r}")
    total = faces(*counts.values())
    given = " and ".join(f"{name} {value}" for name, value in counts.items())
    if total > MAX_FACES:
        raise MeshError(f"{primitive} {given} make {total:,} faces; at most {MAX_FACES:,} are supported")
    needed, available = total * PRIMITIVE_BYTES_PER_FACE, available_memory()
    if available is not None and needed > available:
        raise MeshError(f"{primitive} {given} make {total:,} faces, which need about {needed:,} bytes to build, "
                        f"but only {available:,} bytes of memory are available")


def _split_faces(positions, faces, uv=None):
    """Every face gets its own three vertices carrying its geometric normal (a faceted look), and its uv."""
    corners = positions[faces].reshape(-1, 3)
    normals = np.repeat(face_normals(positions, faces), 3, axis=0)
    return Mesh(corners, np.arange(len(corners)).reshape(-1, 3), normals,
                None if uv is None else uv[faces].reshape(-1, 2))


def _subdivide_on_sphere(positions, faces, levels):
    """Split each face into four `levels` times, new vertices normalised onto the unit sphere.

    Children are (a, ab, ac), (ab, b, bc), (bc, c, ac), (ab, bc, ac), the order of
    Angel's divideTriangle; shared edge midpoints are computed once, so the mesh
    stays watertight.
    """
    positions = [tuple(p) for p in positions]
    for _ in range(levels):
        midpoint_of = {}

        def midpoint(i, j):
            key = (min(i, j), max(i, j))
            if key not in midpoint_of:
                m = np.add(positions[i], positions[j]) * 0.5
                positions.append(tuple(m / np.linalg.norm(m)))
                midpoint_of[key] = len(positions) - 1
            return midpoint_of[key]

        children = []
        for a, b, c in faces:
            ab, ac, bc = midpoint(a, b), midpoint(a, c), midpoint(b, c)
            children += [(a, ab, ac), (ab, b, bc), (bc, c, ac), (ab, bc, ac)]
        faces = children
    return np.array(positions, dtype=np.float64), np.array(faces, dtype=np.int64).reshape(-1, 3)


def _orient_outward(positions, faces):
    """Reorder each face so that it is counter-clockwise seen from outside (the origin inside)."""
    faces = faces.copy()
    centre = positions[faces].mean(axis=1)
    inward = np.einsum("ij,ij->i", face_normals(positions, faces), centre) < 0
    faces[inward] = faces[inward][:, ::-1]
    return faces


def _sphere_normals(name, positions, faces, normals, uv=None):
    choice(f"{name} normals", normals, SPHERE_NORMALS, MeshError)
    if normals == "face":
        return _split_faces(positions, faces, uv)
    return Mesh(positions, faces, positions, uv)


def tetra_sphere(subdivisions=3, normals="true"):
    """The lecture's unit sphere: a tetrahedron subdivided `subdivisions` times (4 * 4^n faces).

    Angel's ShadedSphere examples: each face split into four, every new vertex pushed out to the unit
    sphere.

    Parameters
    ----------
    subdivisions : int
        0 to 10.
    normals : {"true", "face"}
        ``"true"``: n = p at every vertex (the sphere's true normals, ShadedSphere1/2); ``"face"``:
        every triangle its own normal (a faceted sphere, ShadedSphere3/4).

    Returns
    -------
    Mesh
        Centred on the origin, faces counter-clockwise seen from outside.

    Raises
    ------
    MeshError
        `subdivisions` out of range, an unknown `normals`.

    Examples
    --------
    >>> import raster
    >>> raster.primitives.tetra_sphere(3)
    <Mesh: 130 vertices, 256 faces>
    >>> raster.primitives.tetra_sphere(3, normals="face")    # three vertices of its own per face
    <Mesh: 768 vertices, 256 faces>
    """
    subdivisions = _non_negative_int("tetra_sphere subdivisions", subdivisions)
    if subdivisions > 10:
        raise MeshError(f"tetra_sphere subdivisions must be <= 10 (4 * 4^10 faces); got {subdivisions}")
    third, r2 = 1.0 / 3.0, math.sqrt(2.0)
    corners = np.array([
        (0.0, 0.0, -1.0),
        (0.0, 2.0 * r2 / 3.0, third),
        (-math.sqrt(6.0) / 3.0, -r2 / 3.0, third),
        (math.sqrt(6.0) / 3.0, -r2 / 3.0, third),
    ])
    # Angel's tetrahedron(a, b, c, d): faces abc, dcb, adb, acd
    positions, faces = _subdivide_on_sphere(corners, [(0, 1, 2), (3, 2, 1), (0, 3, 1), (0, 2, 3)], subdivisions)
    return _sphere_normals("tetra_sphere", positions, _orient_outward(positions, faces), normals)


def icosphere(subdivisions=3, normals="true"):
    """A unit sphere from a subdivided icosahedron (20 * 4^n faces).

    Parameters
    ----------
    subdivisions : int
        0 to 9.
    normals : {"true", "face"}
        As `tetra_sphere`.

    Returns
    -------
    Mesh
        Centred on the origin, faces counter-clockwise seen from outside.

    Raises
    ------
    MeshError
        `subdivisions` out of range, an unknown `normals`.

    Examples
    --------
    >>> import raster
    >>> raster.primitives.icosphere(2)
    <Mesh: 162 vertices, 320 faces>
    """
    subdivisions = _non_negative_int("icosphere subdivisions", subdivisions)
    if subdivisions > 9:
        raise MeshError(f"icosphere subdivisions must be <= 9 (20 * 4^9 faces); got {subdivisions}")
    t = (1.0 + math.sqrt(5.0)) / 2.0
    corners = np.array([(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t),
                        (0, -1, -t), (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)], dtype=float)
    corners /= np.linalg.norm(corners, axis=1)[:, None]
    faces = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4), (11, 10, 2),
             (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9), (4, 9, 5),
             (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    positions, faces = _subdivide_on_sphere(corners, faces, subdivisions)
    return _sphere_normals("icosphere", positions, _orient_outward(positions, faces), normals)


def uv_sphere(rings=16, segments=32, normals="true"):
    """A unit sphere of `rings` latitude bands and `segments` longitude slices.

    Parameters
    ----------
    rings : int
        At least 2.
    segments : int
        At least 3.
    normals : {"true", "face"}
        As `tetra_sphere`.

    Returns
    -------
    Mesh
        2 segments (rings - 1) faces about the y axis, its poles at y = +1 and -1; uv: u the longitude
        from +x toward -z (eastward seen from outside, north up), v = 1 at the north pole (+y), 0 at the
        south: an equirectangular image wraps it. The seam (u = 0 and 1) and each pole's face corners are
        vertices of their own.

    Raises
    ------
    MeshError
        Too few rings or segments, or more faces than a mesh may hold or memory can build.

    Examples
    --------
    >>> import raster
    >>> raster.primitives.uv_sphere(rings=4, segments=8)
    <Mesh: 43 vertices, 48 faces, uv>
    """
    rings = positive_int("uv_sphere rings", rings, MeshError)
    segments = positive_int("uv_sphere segments", segments, MeshError)
    if rings < 2 or segments < 3:
        raise MeshError(f"uv_sphere needs rings >= 2 and segments >= 3; got {rings}, {segments}")
    _check_size("uv_sphere", dict(rings=rings, segments=segments), lambda r, s: 2 * s * (r - 1))
    theta = np.linspace(0.0, math.pi, rings + 1)[1:-1]
    # segments + 1 longitudes: the last repeats the first's positions at u = 1 (the seam)
    phi = np.linspace(0.0, 2.0 * math.pi, segments + 1)
    phi[-1] = 0.0  # the seam's positions exactly the first longitude's (cos and sin of 2 pi are not 1 and 0)
    ring = np.stack([np.outer(np.sin(theta), np.cos(phi)), np.outer(np.cos(theta), np.ones_like(phi)),
                     -np.outer(np.sin(theta), np.sin(phi))], axis=-1).reshape(-1, 3)
    columns = segments + 1
    u = np.arange(columns) / segments
    ring_uv = np.stack([np.tile(u, len(theta)), np.repeat(1.0 - theta / math.pi, columns)], axis=-1)
    # a pole vertex per slice, at the middle of its u range
    pole_u = (np.arange(segments) + 0.5) / segments
    positions = np.vstack([np.tile((0.0, 1.0, 0.0), (segments, 1)), ring, np.tile((0.0, -1.0, 0.0), (segments, 1))])
    uv = np.vstack([np.stack([pole_u, np.ones(segments)], -1), ring_uv, np.stack([pole_u, np.zeros(segments)], -1)])
    first = segments  # the first ring vertex
    south = first + len(ring)
    # per slice s (to its neighbour n = s + 1): the north cap's face, two per band, the south cap's face
    s = np.arange(segments)[:, None]
    n = s + 1
    r = np.arange(rings - 2)[None, :]
    a, b = first + r * columns + s, first + r * columns + n
    c, d = a + columns, b + columns
    bands = np.stack([np.stack([a, c, d], -1), np.stack([a, d, b], -1)], axis=2).reshape(segments, -1, 3)
    base = first + (rings - 2) * columns
    north_cap = np.stack([s, first + s, first + n], -1)
    south_cap = np.stack([base + s, south + s, base + n], -1)
    faces = np.concatenate([north_cap, bands, south_cap], axis=1).reshape(-1, 3)
    return _sphere_normals("uv_sphere", positions, _orient_outward(positions, faces), normals, uv)


def box(size=(1.0, 1.0, 1.0)):
    """An axis-aligned box with sides `size`, each face flat (12 triangles, each with its own 3 vertices).

    Each side carries the whole texture (uv from 0 to 1), upright and unmirrored seen from outside: on the
    four sides up is +y, on the top up is -z, on the bottom +z.

    Parameters
    ----------
    size : sequence of 3 float
        The sides along x, y and z, positive.

    Returns
    -------
    Mesh
        Centred on the origin.

    Raises
    ------
    MeshError
        A side that is not positive.

    Examples
    --------
    >>> import raster
    >>> raster.primitives.box((2, 0.1, 2)).bounds.tolist()
    [[-1.0, -0.05, -1.0], [1.0, 0.05, 1.0]]
    """
    half = vector("box size", size, 3, MeshError) / 2.0
    if not np.all(half > 0):
        raise MeshError(f"box size must be three positive numbers; got {size!r}")
    positions, faces, uv = [], [], []
    for axis in range(3):
        for sign in (-1.0, 1.0):
            u, v = (axis + 1) % 3, (axis + 2) % 3
            outward = np.zeros(3)
            outward[axis] = sign
            # the image's up on this side, and its right: right x up = the outward normal (unmirrored)
            up = np.array([0.0, 0.0, -sign]) if axis == 1 else np.array([0.0, 1.0, 0.0])
            right = np.cross(up, outward)
            base = len(positions)
            for du, dv in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                p = np.zeros(3)
                p[axis], p[u], p[v] = sign * half[axis], du * half[u], dv * half[v]
                positions.append(p)
                uv.append((0.5 + p @ right / (2.0 * abs(half @ right)), 0.5 + p @ up / (2.0 * abs(half @ up))))
            quad = [(base, base + 1, base + 2), (base, base + 2, base + 3)]
            faces += quad if sign > 0 else [f[::-1] for f in quad]
    return _split_faces(np.array(positions), np.array(faces, dtype=np.int64), np.array(uv))


def plane(size=(2.0, 2.0), divisions=(1, 1)):
    """A flat grid in the xz-plane facing +y, `size` wide, cut into `divisions` quads.

    Parameters
    ----------
    size : sequence of 2 float
        Its extent along x and z, positive.
    divisions : sequence of 2 int
        Quads along x and z (two triangles each).

    Returns
    -------
    Mesh
        Centred on the origin, every normal +y; uv from (0, 0) at (-x, +z) to (1, 1) at (+x, -z): the
        image upright seen from above with -z up, as from a camera on +z looking down and ahead.

    Raises
    ------
    MeshError
        A size that is not positive, or more faces than a mesh may hold or memory can build.
    RasterTypeError
        `divisions` that are not two integers.

    Examples
    --------
    >>> import raster
    >>> raster.primitives.plane((10, 10), divisions=(4, 2))
    <Mesh: 15 vertices, 16 faces, uv>
    """
    width, depth = vector("plane size", size, 2, MeshError)
    if not (width > 0 and depth > 0):
        raise MeshError(f"plane size must be two positive numbers; got {size!r}")
    if isinstance(divisions, (str, bytes)) or not hasattr(divisions, "__len__") or len(divisions) != 2:
        raise RasterTypeError(f"plane divisions must be two positive integers; got {divisions!r}")
    nx, nz = (positive_int(f"plane divisions[{i}]", d, MeshError) for i, d in enumerate(divisions))
    _check_size("plane", {"divisions[0]": nx, "divisions[1]": nz}, lambda x, z: 2 * x * z)
    xs = np.linspace(-width / 2, width / 2, nx + 1)
    zs = np.linspace(-depth / 2, depth / 2, nz + 1)
    gx, gz = np.meshgrid(xs, zs)
    positions = np.stack([gx.ravel(), np.zeros(gx.size), gz.ravel()], axis=1)
    i = np.arange(nz)[:, None] * (nx + 1) + np.arange(nx)[None, :]
    a, b, c, d = i, i + 1, i + nx + 1, i + nx + 2
    faces = np.stack([np.stack([a, c, d], -1), np.stack([a, d, b], -1)], axis=2).reshape(-1, 3)
    uv = np.stack([positions[:, 0] / width + 0.5, 0.5 - positions[:, 2] / depth], axis=1)
    return Mesh(positions, faces, np.tile((0.0, 1.0, 0.0), (len(positions), 1)), uv)


def torus(major_radius=1.0, minor_radius=0.35, major_segments=48, minor_segments=24):
    """A torus around the y axis with smooth (true) normals.

    Parameters
    ----------
    major_radius : float
        The distance from the centre to the middle of the tube.
    minor_radius : float
        The tube's radius, 0 < minor_radius < major_radius.
    major_segments, minor_segments : int
        Segments around the ring and around the tube, at least 3 each.

    Returns
    -------
    Mesh
        2 major_segments minor_segments faces, centred on the origin; uv: u around the ring, v around the
        tube, unmirrored seen from outside, with a seam of vertices of their own where each wraps.

    Raises
    ------
    MeshError
        Radii or segments out of range, or more faces than a mesh may hold or memory can build.

    Examples
    --------
    >>> import raster
    >>> raster.primitives.torus(major_segments=8, minor_segments=4)
    <Mesh: 45 vertices, 64 faces, uv>
    """
    big = real("torus major_radius", major_radius, MeshError)
    small = real("torus minor_radius", minor_radius, MeshError)
    n_major = positive_int("torus major_segments", major_segments, MeshError)
    n_minor = positive_int("torus minor_segments", minor_segments, MeshError)
    if not (0 < small < big) or n_major < 3 or n_minor < 3:
        raise MeshError("torus needs 0 < minor_radius < major_radius and at least 3 segments each way")
    _check_size("torus", dict(major_segments=n_major, minor_segments=n_minor), lambda a, b: 2 * a * b)
    # n + 1 angles each way: the last repeats the first's positions (the seams, at u = 1 and v = 1)
    u = np.linspace(0, 2 * math.pi, n_major + 1)
    v = np.linspace(0, 2 * math.pi, n_minor + 1)
    u[-1] = v[-1] = 0.0  # exactly the first angle's positions (cos and sin of 2 pi are not 1 and 0)
    u, v = u[:, None], v[None, :]
    centre = np.stack([np.cos(u), np.zeros_like(u), np.sin(u)], -1)
    normal = np.stack([np.cos(u) * np.cos(v), np.sin(v) * np.ones_like(u), np.sin(u) * np.cos(v)], -1)
    positions = (big * centre + small * normal).reshape(-1, 3)
    columns = n_minor + 1
    # u runs against the ring's angle (+x toward -z) so that the image is unmirrored seen from outside
    uv = np.stack(np.meshgrid(1.0 - np.arange(n_major + 1) / n_major, np.arange(n_minor + 1) / n_minor,
                              indexing="ij"), axis=-1).reshape(-1, 2)
    i = np.arange(n_major)[:, None]
    j = np.arange(n_minor)[None, :]
    a = i * columns + j
    b = (i + 1) * columns + j
    c = (i + 1) * columns + j + 1
    d = i * columns + j + 1
    faces = np.stack([np.stack([a, b, c], -1), np.stack([a, c, d], -1)], axis=2).reshape(-1, 3)
    normals = normal.reshape(-1, 3)
    # orient against the true normals: counter-clockwise seen from outside
    inward = np.einsum("ij,ij->i", face_normals(positions, faces), normals[faces[:, 0]]) < 0
    faces[inward] = faces[inward][:, ::-1]
    return Mesh(positions, faces, normals, uv)
