"""Unproject: a frame's pixels back to view-space points, and those points through a matrix per object.

The compiled half of raster/surface.py (the AOVs made from geometry after the tiles: object coordinates,
uv, flow): a loop over the image, no (n, 3) temporaries (NumPy's took 20 to 30 times as long).
Inputs:
  object_id      (H, W) int32     Frame.object_id: the object seen, -1 for none
  depth          (H, W) float32   eye-space distance along the view axis (Frame.depth)
  view_from_clip (4, 4) float64   the camera's inverse projection (clip_from_view's inverse)
  matrices       (O, 4, 4) float64  one per object: view space of the frame to where its points go
  face_id        (H, W) int32     the packed face seen (Geometry.faces' row), for _texture_coordinates,
                 with the vertex stage's eye_position (V, 3) float64, Geometry.faces (F, 3) int32 and
                 uv (V, 2) float64 (NaN on a mesh without)
Outputs (each function a compiled loop that writes only where a face is seen, given a NaN image to
write into: transformed's and projected's are one, _mapped):
  texture_coordinates  (H, W, 2) float32: the uv of the point where the pixel centre's ray meets its
                 face's plane, from the face's corners (perspective-correct, in float64)
  local_faces    face_id (H, W) int32 in place: the packed face less face_start (O,) of its object, its
                 row in its own mesh's faces
  transformed    (H, W, 3) float32: each pixel's point (on its ray at view-space z = -depth) through its
                 object's matrix (affine)
  projected      (H, W, 2) float32: each pixel's point through its object's matrix (to a clip space), as
                 pixel coordinates (x right, y down, OpenCV's centres at integers) minus the pixel's own;
                 NaN also where the point is behind that camera (clip w <= 0)
"""

import numpy as np

from ._jit import njit


@njit(cache=True, inline="always", error_model="numpy")
def _ray(x, y, m, width, height):
    """Pixel (x, y)'s centre's ray: its points at ndc z = -1 and z = 1, view space."""
    nx = (x + 0.5) * (2.0 / width) - 1.0
    ny = 1.0 - (y + 0.5) * (2.0 / height)
    to_near = 1.0 / (m[3, 0] * nx + m[3, 1] * ny + m[3, 3] - m[3, 2])
    to_far = 1.0 / (m[3, 0] * nx + m[3, 1] * ny + m[3, 3] + m[3, 2])
    bx = m[0, 0] * nx + m[0, 1] * ny + m[0, 3]
    by = m[1, 0] * nx + m[1, 1] * ny + m[1, 3]
    bz = m[2, 0] * nx + m[2, 1] * ny + m[2, 3]
    near = ((bx - m[0, 2]) * to_near, (by - m[1, 2]) * to_near, (bz - m[2, 2]) * to_near)
    far = ((bx + m[0, 2]) * to_far, (by + m[1, 2]) * to_far, (bz + m[2, 2]) * to_far)
    return near, far


@njit(cache=True, inline="always", error_model="numpy")
def _point(x, y, depth, m, width, height):
    """The view-space point of pixel (x, y)'s centre's ray at eye-space distance `depth`."""
    near, far = _ray(x, y, m, width, height)
    t = (-np.float64(depth) - near[2]) / (far[2] - near[2])
    return (near[0] + t * (far[0] - near[0]), near[1] + t * (far[1] - near[1]), near[2] + t * (far[2] - near[2]))


@njit(cache=True, error_model="numpy")
def _texture_coordinates(object_id, face_id, view_from_clip, eye_position, faces, uv, out):
    height, width = object_id.shape
    for y in range(height):
        for x in range(width):
            if object_id[y, x] < 0:
                continue
            near, far = _ray(x, y, view_from_clip, width, height)
            f = face_id[y, x]
            i0, i1, i2 = faces[f, 0], faces[f, 1], faces[f, 2]
            # the ray met with the face's plane, in the face's barycentric coordinates (Moller-Trumbore)
            e1 = (eye_position[i1, 0] - eye_position[i0, 0], eye_position[i1, 1] - eye_position[i0, 1],
                  eye_position[i1, 2] - eye_position[i0, 2])
            e2 = (eye_position[i2, 0] - eye_position[i0, 0], eye_position[i2, 1] - eye_position[i0, 1],
                  eye_position[i2, 2] - eye_position[i0, 2])
            o = (near[0] - eye_position[i0, 0], near[1] - eye_position[i0, 1], near[2] - eye_position[i0, 2])
            d = (far[0] - near[0], far[1] - near[1], far[2] - near[2])
            across = _cross(d, e2)
            determinant = _dot(e1, across)
            if determinant == 0.0:
                continue  # the ray along the face's plane: no point to name
            b1 = _dot(o, across) / determinant
            b2 = _dot(d, _cross(o, e1)) / determinant
            b0 = 1.0 - b1 - b2
            out[y, x, 0] = b0 * uv[i0, 0] + b1 * uv[i1, 0] + b2 * uv[i2, 0]
            out[y, x, 1] = b0 * uv[i0, 1] + b1 * uv[i1, 1] + b2 * uv[i2, 1]


@njit(cache=True, error_model="numpy")
def _local_faces(object_id, face_start, face_id):
    height, width = object_id.shape
    for y in range(height):
        for x in range(width):
            if object_id[y, x] >= 0:
                face_id[y, x] -= face_start[object_id[y, x]]


@njit(cache=True, inline="always", error_model="numpy")
def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@njit(cache=True, inline="always", error_model="numpy")
def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@njit(cache=True, error_model="numpy")
def _mapped(object_id, depth, view_from_clip, matrices, projective, out):
    """transformed's (projective False: out (H, W, 3)) and projected's (True: out (H, W, 2)) loop."""
    height, width = object_id.shape
    for y in range(height):
        for x in range(width):
            k = object_id[y, x]
            if k < 0:
                continue
            m = matrices[k]
            px, py, pz = _point(x, y, depth[y, x], view_from_clip, width, height)
            if not projective:
                for i in range(3):
                    out[y, x, i] = m[i, 0] * px + m[i, 1] * py + m[i, 2] * pz + m[i, 3]
                continue
            w = m[3, 0] * px + m[3, 1] * py + m[3, 2] * pz + m[3, 3]
            if w <= 0.0:
                continue  # behind the camera
            cx = (m[0, 0] * px + m[0, 1] * py + m[0, 2] * pz + m[0, 3]) / w
            cy = (m[1, 0] * px + m[1, 1] * py + m[1, 2] * pz + m[1, 3]) / w
            out[y, x, 0] = (cx + 1.0) * (0.5 * width) - 0.5 - x
            out[y, x, 1] = (1.0 - cy) * (0.5 * height) - 0.5 - y

def _nan_image(shape, channels):
    return np.full(tuple(shape) + (channels,), np.nan, dtype=np.float32)


def local_faces(object_id, face_start, face_id):
    """face_id (H, W) int32, the packed faces the kernels wrote, made in place each its object's own row."""
    _local_faces(object_id, face_start.astype(np.int32), face_id)


def transformed(object_id, depth, view_from_clip, matrices):
    """(H, W, 3) float32: each seen pixel's point through its object's matrix, NaN elsewhere."""
    out = _nan_image(depth.shape, 3)
    _mapped(object_id, depth, view_from_clip, np.ascontiguousarray(matrices, dtype=np.float64), False, out)
    return out


def projected(object_id, depth, view_from_clip, matrices):
    """(H, W, 2) float32: each seen pixel's point through its object's matrix to another view's pixels,
    less its own; NaN elsewhere and behind that view's camera."""
    out = _nan_image(depth.shape, 2)
    _mapped(object_id, depth, view_from_clip, np.ascontiguousarray(matrices, dtype=np.float64), True, out)
    return out


def texture_coordinates(object_id, face_id, view_from_clip, eye_position, faces, uv):
    """(H, W, 2) float32: the uv of each seen pixel's point on its face, NaN elsewhere."""
    out = _nan_image(object_id.shape, 2)
    _texture_coordinates(object_id, face_id, view_from_clip, eye_position, faces, uv, out)
    return out
