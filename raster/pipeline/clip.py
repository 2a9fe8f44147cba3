"""Clip and setup: clip-space triangles to snapped, culled screen triangles.

Inputs: clip (V, 4) float64 from the vertex stage (layout.Vertices), the
Geometry's faces and face_object, and Materials.double_sided per object.

Clipping: every vertex is classified and projected once (_project_vertices).
A triangle with a vertex outside the near plane (z >= -w), the far plane
(z <= w) or the guard band (|x|, |y| <= g w, GUARD_PIXELS beyond the viewport)
is clipped in homogeneous clip space (Sutherland-Hodgman) and the polygon cut
into a fan. Everything else goes through as it is; a triangle wholly outside
one frustum plane is rejected.

Setup: perspective divide; viewport transform with row 0 at the top,
  sx = (x / w * 0.5 + 0.5) * width,   sy = (0.5 - y / w * 0.5) * height
pixel centres at (i + 0.5, j + 0.5); positions snapped to fixed point with
SUBPIXEL_BITS fractional bits, X = floor(sx * 256 + 0.5); window depth
z / w * 0.5 + 0.5. The front face is counter-clockwise in NDC (OpenGL's
default), which is a negative signed area in the y-down screen. Back faces are
culled unless the object is double-sided; every kept triangle is stored with
its vertices reordered to a positive area. A face whose corners lie on a line to
within rounding (Geometry.face_on_a_line, limits.ON_A_LINE) is not drawn.

Outputs: layout.Projected (per vertex) and layout.Setup (per raster
triangle and per face; its barycentric planes are valid on the whole visible
part of a face, clipped or not).
"""

import math

import numpy as np

from ._jit import njit
from .limits import GUARD_PIXELS, MAX_POLYGON, ON_A_LINE, SUBPIXEL
from .parallel import next_item, run

# Vertices and faces per work item: small enough that a busy core delays little, large
# enough that taking an item costs nothing
VERTEX_CHUNK = 2048
FACE_CHUNK = 4096
# outcode bits of the six clip planes (near, far, guard band)
CLIP_BITS = 63


@njit(cache=True, inline="always")
def _plane_distance(plane, x, y, z, w, gx, gy):
    """Signed distance of a clip-space point to clip plane `plane`: >= 0 inside."""
    if plane == 0:
        return z + w
    if plane == 1:
        return w - z
    if plane == 2:
        return x + gx * w
    if plane == 3:
        return gx * w - x
    if plane == 4:
        return y + gy * w
    return gy * w - y


@njit(cache=True, inline="always")
def _guard(width, height):
    return 1.0 + 2.0 * GUARD_PIXELS / width, 1.0 + 2.0 * GUARD_PIXELS / height


@njit(cache=True, inline="always")
def _outcode(x, y, z, w, gx, gy):
    """The clip-plane and frustum-side bits of a clip-space point (see _project_vertices)."""
    code = 0 if w > 0.0 else 1
    for plane in range(6):
        if _plane_distance(plane, x, y, z, w, gx, gy) < 0.0:
            code |= 1 << plane
    for plane in range(2, 6):
        if _plane_distance(plane, x, y, z, w, 1.0, 1.0) < 0.0:
            code |= 1 << (plane + 4)
    return code


@njit(cache=True, nogil=True)
def _project_vertices(counter, clip, width, height, projected):
    """Classify and project every vertex once, for the faces that share it.

    outcode bit k (0-5) is set when the vertex is outside clip plane k (a vertex
    with w <= 0 counts as outside the near plane), bit 6 + k when outside
    frustum plane 2 + k (x, y = +-w). A vertex inside all six clip planes gets
    its snapped screen X, Y and its window depth.
    """
    # the arrays are taken out of their tuple once: in a loop, a helper given arrays
    # with branches in it costs reference-count updates per call (see layout.py)
    outcode, screen, window_z = projected.outcode, projected.screen, projected.window_z
    gx, gy = _guard(width, height)
    count = clip.shape[0]
    while True:
        first = next_item(counter) * VERTEX_CHUNK
        if first >= count:
            break
        for v in range(first, min(count, first + VERTEX_CHUNK)):
            x = clip[v, 0]
            y = clip[v, 1]
            z = clip[v, 2]
            w = clip[v, 3]
            code = _outcode(x, y, z, w, gx, gy)
            outcode[v] = code
            if code & CLIP_BITS == 0:
                X, Y = _snap(x, y, w, width, height)
                screen[v, 0] = X
                screen[v, 1] = Y
                window_z[v] = z / w * 0.5 + 0.5


@njit(cache=True, inline="always")
def _onto_plane(plane, points, i, gx, gy):
    """Set the coordinate that clip plane `plane` constrains so that point i lies exactly on it.

    Between vertices many orders of magnitude apart the interpolated point can
    land far off the plane (cancellation); the plane's own equation is exact.
    """
    w = points[i, 3]
    if plane == 0:
        points[i, 2] = -w
    elif plane == 1:
        points[i, 2] = w
    elif plane == 2:
        points[i, 0] = -gx * w
    elif plane == 3:
        points[i, 0] = gx * w
    elif plane == 4:
        points[i, 1] = -gy * w
    else:
        points[i, 1] = gy * w


@njit(cache=True)
def _clip_polygon(clip, i0, i1, i2, gx, gy, poly, scratch):
    """Clip triangle (i0, i1, i2) against the six clip planes into `poly`; returns its vertex count."""
    for k in range(4):
        poly[0, k] = clip[i0, k]
        poly[1, k] = clip[i1, k]
        poly[2, k] = clip[i2, k]
    count = 3
    for plane in range(6):
        out = 0
        for a in range(count):
            da = _plane_distance(plane, poly[a, 0], poly[a, 1], poly[a, 2], poly[a, 3], gx, gy)
            b = (a + 1) % count
            db = _plane_distance(plane, poly[b, 0], poly[b, 1], poly[b, 2], poly[b, 3], gx, gy)
            if da >= 0.0:
                for k in range(4):
                    scratch[out, k] = poly[a, k]
                out += 1
            if (da >= 0.0) != (db >= 0.0):
                # Interpolate from the end nearer the plane (the inside one on a tie): accurate
                # when the ends are orders of magnitude apart, and the same choice from either
                # direction, so the two triangles sharing this edge compute bit-identical points.
                if abs(da) < abs(db) or (abs(da) == abs(db) and da >= 0.0):
                    t = da / (da - db)
                    for k in range(4):
                        scratch[out, k] = poly[a, k] + t * (poly[b, k] - poly[a, k])
                else:
                    t = db / (db - da)
                    for k in range(4):
                        scratch[out, k] = poly[b, k] + t * (poly[a, k] - poly[b, k])
                _onto_plane(plane, scratch, out, gx, gy)
                out += 1
        count = out
        for a in range(count):
            for k in range(4):
                poly[a, k] = scratch[a, k]
        if count < 3:
            return 0
    return count


@njit(cache=True, inline="always")
def _snap(x, y, w, width, height):
    sx = (x / w * 0.5 + 0.5) * width
    sy = (0.5 - y / w * 0.5) * height
    return np.int64(math.floor(sx * SUBPIXEL + 0.5)), np.int64(math.floor(sy * SUBPIXEL + 0.5))


@njit(cache=True, inline="always")
def _snapped(xs, ys, depths, width, height, keep_front, keep_back, extent):
    """Cull a snapped triangle (xs, ys in 1/SUBPIXEL px): (facing, xy, z, bbox), facing 1 front, -1 back, 0 dropped.

    A kept triangle comes back with its vertices reordered to a positive area:
    xy = (X0, Y0, X1, Y1, X2, Y2), z its window depths, bbox its inclusive pixel
    bounds (x0, y0, x1, y1) inside the viewport: the pixels with a sample within
    the triangle's extent, the samples lying `extent` = (first, last) 1/SUBPIXEL
    px into a pixel (the centre alone: SUBPIXEL / 2 both).
    """
    X0, X1, X2 = xs
    Y0, Y1, Y2 = ys
    d0, d1, d2 = depths
    area = (X1 - X0) * (Y2 - Y0) - (Y1 - Y0) * (X2 - X0)
    facing = 0 if area == 0 else (1 if area < 0 else -1)
    if (facing == 1 and not keep_front) or (facing == -1 and not keep_back):
        facing = 0
    if area < 0:
        X1, Y1, X2, Y2 = X2, Y2, X1, Y1
        d1, d2 = d2, d1
    first, last = extent
    bx0 = max(0, -((last - min(X0, X1, X2)) // SUBPIXEL))
    by0 = max(0, -((last - min(Y0, Y1, Y2)) // SUBPIXEL))
    bx1 = min(width - 1, (max(X0, X1, X2) - first) // SUBPIXEL)
    by1 = min(height - 1, (max(Y0, Y1, Y2) - first) // SUBPIXEL)
    if bx0 > bx1 or by0 > by1:
        facing = 0
    return facing, (X0, Y0, X1, Y1, X2, Y2), (d0, d1, d2), (bx0, by0, bx1, by1)


@njit(cache=True, inline="always")
def _store_triangle(slot, face, xy, z, bbox, tri_xy, tri_z, tri_bbox, tri_face):
    """Write one raster triangle (as _snapped returns it) into its slot."""
    for k in range(6):
        tri_xy[slot, k] = xy[k]
    for k in range(3):
        tri_z[slot, k] = z[k]
    for k in range(4):
        tri_bbox[slot, k] = bbox[k]
    tri_face[slot] = face


@njit(cache=True, inline="always")
def _barycentric_planes(clip, i0, i1, i2, width, height):
    """Face (i0, i1, i2)'s perspective-correct barycentric planes, 3 x 3, and det (< 0: a front face).

    Row k gives vertex k's weight, up to a factor common to the three, as
    row . (x, y, 1) at pixel position (x, y): the cross products of the other
    two corners in homogeneous screen coordinates (x w, y w, w).
    """
    ax, ay, aw = _homogeneous_screen(clip, i0, width, height)
    bx, by, bw = _homogeneous_screen(clip, i1, width, height)
    cx, cy, cw = _homogeneous_screen(clip, i2, width, height)
    row0 = _cross(bx, by, bw, cx, cy, cw)
    row1 = _cross(cx, cy, cw, ax, ay, aw)
    row2 = _cross(ax, ay, aw, bx, by, bw)
    return (row0, row1, row2), ax * row0[0] + ay * row0[1] + aw * row0[2]


@njit(cache=True, inline="always")
def _homogeneous_screen(clip, i, width, height):
    w = clip[i, 3]
    return (clip[i, 0] * 0.5 + w * 0.5) * width, (w * 0.5 - clip[i, 1] * 0.5) * height, w


@njit(cache=True, inline="always")
def _cross(ax, ay, aw, bx, by, bw):
    return ay * bw - aw * by, aw * bx - ax * bw, ax * by - ay * bx


@njit(cache=True, inline="always")
def _store_planes(face_bary, f, planes):
    for i in range(3):
        for k in range(3):
            face_bary[f, i, k] = planes[i][k]


@njit(cache=True, nogil=True)
def _setup_faces(counter, clip, projected, geometry, double_sided_object, width, height, setup, extent):
    """Pass 1: set up every face that needs no clipping; mark every face that does (face_clipped = 1)."""
    # the arrays are taken out of their tuples once (see _project_vertices)
    outcode, screen, window_z = projected.outcode, projected.screen, projected.window_z
    faces, face_object, on_a_line = geometry.faces, geometry.face_object, geometry.face_on_a_line
    tri_xy, tri_z, tri_bbox, tri_face = setup.tri_xy, setup.tri_z, setup.tri_bbox, setup.tri_face
    face_count, face_clipped, face_back, face_bary = (setup.face_count, setup.face_clipped, setup.face_back,
                                                      setup.face_bary)
    count = faces.shape[0]
    while True:
        first = next_item(counter) * FACE_CHUNK
        if first >= count:
            break
        for f in range(first, min(count, first + FACE_CHUNK)):
            i0 = faces[f, 0]
            i1 = faces[f, 1]
            i2 = faces[f, 2]
            double_sided = double_sided_object[face_object[f]]
            face_count[f] = 0
            face_clipped[f] = 0
            face_back[f] = 0
            tri_face[f] = -1
            if on_a_line[f]:
                continue
            c0 = outcode[i0]
            c1 = outcode[i1]
            c2 = outcode[i2]
            if c0 & c1 & c2:
                # wholly outside one plane
                continue
            if (c0 | c1 | c2) & CLIP_BITS:
                # cut later by _count_fans and _setup_clipped, which only a frame that needs them compiles
                planes, det = _barycentric_planes(clip, i0, i1, i2, width, height)
                _store_planes(face_bary, f, planes)
                if det != 0.0 and (det < 0.0 or double_sided):
                    face_clipped[f] = 1
                    face_back[f] = 1 if det > 0.0 else 0
                continue
            facing, xy, z, bbox = _snapped((screen[i0, 0], screen[i1, 0], screen[i2, 0]),
                                           (screen[i0, 1], screen[i1, 1], screen[i2, 1]),
                                           (window_z[i0], window_z[i1], window_z[i2]), width, height, True,
                                           double_sided, extent)
            if facing != 0:
                _store_triangle(f, f, xy, z, bbox, tri_xy, tri_z, tri_bbox, tri_face)
                face_count[f] = 1
                face_back[f] = 1 if facing < 0 else 0
                planes, _ = _barycentric_planes(clip, i0, i1, i2, width, height)
                _store_planes(face_bary, f, planes)


@njit(cache=True)
def _fan_offsets(setup):
    """Exclusive prefix sum of the clipped faces' fan sizes into setup.fan_start; returns the total."""
    face_count, face_clipped, fan_start = setup.face_count, setup.face_clipped, setup.fan_start
    total = 0
    for f in range(face_count.shape[0]):
        fan_start[f] = total
        if face_clipped[f]:
            total += face_count[f]
    return total


@njit(cache=True, nogil=True)
def _count_fans(counter, clip, faces, width, height, clipped, setup):
    """Pass 2, only for a frame with faces to clip: clip each face in `clipped` and count its fan."""
    gx, gy = _guard(width, height)
    poly = np.empty((MAX_POLYGON, 4))
    scratch = np.empty((MAX_POLYGON, 4))
    while True:
        j = next_item(counter)
        if j >= clipped.shape[0]:
            break
        f = clipped[j]
        count = _clip_polygon(clip, faces[f, 0], faces[f, 1], faces[f, 2], gx, gy, poly, scratch)
        setup.face_count[f] = max(count - 2, 0)


@njit(cache=True)
def _setup_fan(f, clip, faces, width, height, setup, extent):
    """Clip face f and set up its fan in slots F + fan_start[f] + k."""
    gx, gy = _guard(width, height)
    poly = np.empty((MAX_POLYGON, 4))
    scratch = np.empty((MAX_POLYGON, 4))
    count = _clip_polygon(clip, faces[f, 0], faces[f, 1], faces[f, 2], gx, gy, poly, scratch)
    back = setup.face_back[f] != 0
    for k in range(count - 2):
        slot = faces.shape[0] + setup.fan_start[f] + k
        setup.tri_face[slot] = -1
        a, b, c = 0, k + 1, k + 2
        if not (poly[a, 3] > 0.0 and poly[b, 3] > 0.0 and poly[c, 3] > 0.0):
            continue
        X0, Y0 = _snap(poly[a, 0], poly[a, 1], poly[a, 3], width, height)
        X1, Y1 = _snap(poly[b, 0], poly[b, 1], poly[b, 3], width, height)
        X2, Y2 = _snap(poly[c, 0], poly[c, 1], poly[c, 3], width, height)
        depths = (poly[a, 2] / poly[a, 3] * 0.5 + 0.5, poly[b, 2] / poly[b, 3] * 0.5 + 0.5,
                  poly[c, 2] / poly[c, 3] * 0.5 + 0.5)
        facing, xy, z, bbox = _snapped((X0, X1, X2), (Y0, Y1, Y2), depths, width, height, not back, back, extent)
        if facing != 0:
            _store_triangle(slot, f, xy, z, bbox, setup.tri_xy, setup.tri_z, setup.tri_bbox, setup.tri_face)


@njit(cache=True, nogil=True)
def _setup_clipped(counter, clip, faces, width, height, clipped, setup, extent):
    """Pass 3: clip each face in `clipped` again (one work item each) and set up its fan."""
    while True:
        j = next_item(counter)
        if j >= clipped.shape[0]:
            break
        _setup_fan(clipped[j], clip, faces, width, height, setup, extent)


@njit(cache=True, error_model="numpy")
def _on_a_line(positions, faces, out):
    for f in range(faces.shape[0]):
        i0, i1, i2 = faces[f, 0], faces[f, 1], faces[f, 2]
        scale = 0.0
        for k in range(3):
            scale = max(scale, abs(positions[i0, k]), abs(positions[i1, k]), abs(positions[i2, k]))
        inverse = 1.0 / scale if scale > 0.0 else 1.0
        a0, a1, a2 = positions[i0, 0] * inverse, positions[i0, 1] * inverse, positions[i0, 2] * inverse
        ex, ey, ez = positions[i1, 0] * inverse - a0, positions[i1, 1] * inverse - a1, positions[i1, 2] * inverse - a2
        gx, gy, gz = positions[i2, 0] * inverse - a0, positions[i2, 1] * inverse - a1, positions[i2, 2] * inverse - a2
        cx, cy, cz = ey * gz - ez * gy, ez * gx - ex * gz, ex * gy - ey * gx
        across = math.sqrt(cx * cx + cy * cy + cz * cz)
        out[f] = across <= ON_A_LINE * (math.sqrt(ex * ex + ey * ey + ez * ez) + math.sqrt(gx * gx + gy * gy + gz * gz))


def on_a_line(positions, faces):
    """(F,) bool: whether each face's corners (positions (V, 3) float64, faces (F, 3) int32, a mesh's own)
    lie on a line to within rounding: its edges' cross product, the corners scaled to at most 1, at most
    limits.ON_A_LINE times the edges' lengths. Such a face is drawn by no stage (Geometry.face_on_a_line)."""
    out = np.empty(len(faces), dtype=np.bool_)
    _on_a_line(np.ascontiguousarray(positions, dtype=np.float64), np.ascontiguousarray(faces, dtype=np.int32), out)
    return out


def _items(count, per_item):
    return -(-count // per_item)


def project(clip, width, height, projected):
    """Classify every vertex against the clip planes and project those inside them all: fills `projected`
    (a layout.Projected of len(clip) rows) from clip (V, 4) float64."""
    run(_project_vertices, _items(len(clip), VERTEX_CHUNK), clip, width, height, projected)


def set_up(clip, projected, geometry, double_sided, width, height, setup, extent, grow):
    """Every face set up into `setup` (a layout.Setup of F rows), the faces to clip clipped into fans
    after the F per-face slots; returns the Setup, whose raster-triangle arrays `grow(setup, rows)`
    (the caller's buffers) lengthened when there are fans. extent: (min, max) of the sample offsets'
    reach into a pixel, in 1/SUBPIXEL px; double_sided (O,) bool per object."""
    face_count = len(geometry.faces)
    run(_setup_faces, _items(face_count, FACE_CHUNK), clip, projected, geometry, double_sided, width, height,
        setup, extent)
    clipped = np.flatnonzero(setup.face_clipped).astype(np.int32)
    if len(clipped):
        # only a frame with faces to clip compiles and runs the clipper
        run(_count_fans, len(clipped), clip, geometry.faces, width, height, clipped, setup)
        setup = grow(setup, face_count + _fan_offsets(setup))
        run(_setup_clipped, len(clipped), clip, geometry.faces, width, height, clipped, setup, extent)
    return setup
