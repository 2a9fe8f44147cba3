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
its vertices reordered to a positive area.

Outputs: layout.Projected (per vertex) and layout.Setup (per raster
triangle and per face; its barycentric planes are valid on the whole visible
part of a face, clipped or not).
"""

import math

import numpy as np
from numba import njit, prange

from .limits import GUARD_PIXELS, MAX_POLYGON, SUBPIXEL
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


@njit(cache=True)
def _project_vertex(v, clip, width, height, projected):
    """Classify vertex v against the clip planes and, inside them all, project it (one work item)."""
    gx, gy = _guard(width, height)
    x = clip[v, 0]
    y = clip[v, 1]
    z = clip[v, 2]
    w = clip[v, 3]
    code = 0 if w > 0.0 else 1
    for plane in range(6):
        if _plane_distance(plane, x, y, z, w, gx, gy) < 0.0:
            code |= 1 << plane
    for plane in range(2, 6):
        if _plane_distance(plane, x, y, z, w, 1.0, 1.0) < 0.0:
            code |= 1 << (plane + 4)
    projected.outcode[v] = code
    if code & CLIP_BITS == 0:
        X, Y = _snap(x, y, w, width, height)
        projected.screen[v, 0] = X
        projected.screen[v, 1] = Y
        projected.window_z[v] = z / w * 0.5 + 0.5


@njit(cache=True, parallel=True)
def _project_vertices(clip, width, height, projected):
    """Classify and project every vertex once, for the faces that share it.

    outcode bit k (0-5) is set when the vertex is outside clip plane k (a vertex
    with w <= 0 counts as outside the near plane), bit 6 + k when outside
    frustum plane 2 + k (x, y = +-w). A vertex inside all six clip planes gets
    its snapped screen X, Y and its window depth.
    """
    for v in prange(clip.shape[0]):
        _project_vertex(v, clip, width, height, projected)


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


@njit(cache=True)
def _emit(poly, a, b, c, width, height, back, face, slot, setup):
    """Project, snap and cull the triangle of polygon corners a, b, c into `slot`.

    Keeps only the side `back` says the face was seen from; returns 1 front, -1 back, 0 dropped.
    """
    setup.tri_face[slot] = -1
    if not (poly[a, 3] > 0.0 and poly[b, 3] > 0.0 and poly[c, 3] > 0.0):
        return 0
    X0, Y0 = _snap(poly[a, 0], poly[a, 1], poly[a, 3], width, height)
    X1, Y1 = _snap(poly[b, 0], poly[b, 1], poly[b, 3], width, height)
    X2, Y2 = _snap(poly[c, 0], poly[c, 1], poly[c, 3], width, height)
    depths = (poly[a, 2] / poly[a, 3] * 0.5 + 0.5, poly[b, 2] / poly[b, 3] * 0.5 + 0.5,
              poly[c, 2] / poly[c, 3] * 0.5 + 0.5)
    return _emit_snapped((X0, X1, X2), (Y0, Y1, Y2), depths, width, height, not back, back, face, slot, setup)


@njit(cache=True)
def _emit_snapped(xs, ys, depths, width, height, keep_front, keep_back, face, slot, setup):
    """Cull a snapped triangle (xs, ys in 1/SUBPIXEL px) and store it in `slot`; returns 1 front, -1 back, 0 dropped."""
    X0, X1, X2 = xs
    Y0, Y1, Y2 = ys
    d0, d1, d2 = depths
    tri_xy, tri_z, tri_bbox, tri_face = setup.tri_xy, setup.tri_z, setup.tri_bbox, setup.tri_face
    tri_face[slot] = -1
    area = (X1 - X0) * (Y2 - Y0) - (Y1 - Y0) * (X2 - X0)
    if area == 0:
        return 0
    facing = 1 if area < 0 else -1
    if (facing == 1 and not keep_front) or (facing == -1 and not keep_back):
        return 0
    if area < 0:
        X1, Y1, X2, Y2 = X2, Y2, X1, Y1
        d1, d2 = d2, d1
    half = SUBPIXEL // 2
    bx0 = max(0, -((half - min(X0, X1, X2)) // SUBPIXEL))
    by0 = max(0, -((half - min(Y0, Y1, Y2)) // SUBPIXEL))
    bx1 = min(width - 1, (max(X0, X1, X2) - half) // SUBPIXEL)
    by1 = min(height - 1, (max(Y0, Y1, Y2) - half) // SUBPIXEL)
    if bx0 > bx1 or by0 > by1:
        return 0
    tri_xy[slot, 0] = X0
    tri_xy[slot, 1] = Y0
    tri_xy[slot, 2] = X1
    tri_xy[slot, 3] = Y1
    tri_xy[slot, 4] = X2
    tri_xy[slot, 5] = Y2
    tri_z[slot, 0] = d0
    tri_z[slot, 1] = d1
    tri_z[slot, 2] = d2
    tri_bbox[slot, 0] = bx0
    tri_bbox[slot, 1] = by0
    tri_bbox[slot, 2] = bx1
    tri_bbox[slot, 3] = by1
    tri_face[slot] = face
    return facing


@njit(cache=True)
def _barycentric_planes(clip, i0, i1, i2, width, height, face_bary, f):
    """Write face f's perspective-correct barycentric planes; returns det (< 0: front face)."""
    # screen-space homogeneous vertices (x w, y w, w) of the three corners
    ax, ay, aw = _homogeneous_screen(clip, i0, width, height)
    bx, by, bw = _homogeneous_screen(clip, i1, width, height)
    cx, cy, cw = _homogeneous_screen(clip, i2, width, height)
    _cross_into(face_bary, f, 0, bx, by, bw, cx, cy, cw)
    _cross_into(face_bary, f, 1, cx, cy, cw, ax, ay, aw)
    _cross_into(face_bary, f, 2, ax, ay, aw, bx, by, bw)
    return ax * face_bary[f, 0, 0] + ay * face_bary[f, 0, 1] + aw * face_bary[f, 0, 2]


@njit(cache=True, inline="always")
def _homogeneous_screen(clip, i, width, height):
    w = clip[i, 3]
    return (clip[i, 0] * 0.5 + w * 0.5) * width, (w * 0.5 - clip[i, 1] * 0.5) * height, w


@njit(cache=True, inline="always")
def _cross_into(out, f, k, ax, ay, aw, bx, by, bw):
    out[f, k, 0] = ay * bw - aw * by
    out[f, k, 1] = aw * bx - ax * bw
    out[f, k, 2] = ax * by - ay * bx


@njit(cache=True)
def _setup_face(f, clip, projected, geometry, double_sided_object, width, height, setup):
    """Set up face f if it needs no clipping; else count its fan (one work item of _setup_faces)."""
    outcode, screen, window_z = projected
    i0 = geometry.faces[f, 0]
    i1 = geometry.faces[f, 1]
    i2 = geometry.faces[f, 2]
    double_sided = double_sided_object[geometry.face_object[f]]
    setup.face_count[f] = 0
    setup.face_clipped[f] = 0
    setup.face_back[f] = 0
    setup.tri_face[f] = -1
    c0 = outcode[i0]
    c1 = outcode[i1]
    c2 = outcode[i2]
    if c0 & c1 & c2:
        # wholly outside one plane
        return
    if (c0 | c1 | c2) & CLIP_BITS:
        det = _barycentric_planes(clip, i0, i1, i2, width, height, setup.face_bary, f)
        if det == 0.0 or (det > 0.0 and not double_sided):
            return
        gx, gy = _guard(width, height)
        poly = np.empty((MAX_POLYGON, 4))
        scratch = np.empty((MAX_POLYGON, 4))
        count = _clip_polygon(clip, i0, i1, i2, gx, gy, poly, scratch)
        if count >= 3:
            setup.face_clipped[f] = 1
            setup.face_back[f] = 1 if det > 0.0 else 0
            setup.face_count[f] = count - 2
        return
    facing = _emit_snapped((screen[i0, 0], screen[i1, 0], screen[i2, 0]), (screen[i0, 1], screen[i1, 1], screen[i2, 1]),
                           (window_z[i0], window_z[i1], window_z[i2]), width, height, True, double_sided, f, f, setup)
    if facing != 0:
        setup.face_count[f] = 1
        setup.face_back[f] = 1 if facing < 0 else 0
        _barycentric_planes(clip, i0, i1, i2, width, height, setup.face_bary, f)


@njit(cache=True, parallel=True)
def _setup_faces(clip, projected, geometry, double_sided_object, width, height, setup):
    """Pass 1: set up every face that needs no clipping; count the fan of every face that does."""
    for f in prange(geometry.faces.shape[0]):
        _setup_face(f, clip, projected, geometry, double_sided_object, width, height, setup)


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


@njit(cache=True)
def _setup_fan(f, clip, faces, width, height, setup):
    """Clip face f and set up its fan in slots F + fan_start[f] + k (one work item of _setup_clipped)."""
    gx, gy = _guard(width, height)
    poly = np.empty((MAX_POLYGON, 4))
    scratch = np.empty((MAX_POLYGON, 4))
    count = _clip_polygon(clip, faces[f, 0], faces[f, 1], faces[f, 2], gx, gy, poly, scratch)
    back = setup.face_back[f] != 0
    for k in range(count - 2):
        _emit(poly, 0, k + 1, k + 2, width, height, back, f, faces.shape[0] + setup.fan_start[f] + k, setup)


@njit(cache=True, parallel=True)
def _setup_clipped(clip, faces, width, height, clipped, setup):
    """Pass 2: clip each face in `clipped` and set up its fan."""
    for j in prange(clipped.shape[0]):
        _setup_fan(clipped[j], clip, faces, width, height, setup)
