"""Matrices: OpenGL's view and projection matrices, 4x4 float64.

`look_at` is gluLookAt's view_from_world (the eye at the origin looking down -z, up along +y);
`perspective`, `orthographic` and `frustum` are clip_from_view as gluPerspective (fovy in degrees),
glOrtho and glFrustum build them; clip space maps the view volume to the cube [-1, 1]^3 after the
divide by w. Cameras (camera.py) and shadow maps (shadows.py) are made of them.
"""

import math

import numpy as np


def unit(v):
    """v / |v|, scaled by its largest component first so that neither 1e30 nor 1e-200 over- or underflows."""
    return v / np.abs(v).max() / np.linalg.norm(v / np.abs(v).max())


def _cross(a, b):
    """a x b of two 3-vectors: numpy.cross's products and differences, without its 100 us of axis handling
    (a dataset's view asks for its camera's matrices a dozen times)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def look_at(eye, target, up):
    """view_from_world as gluLookAt: the eye at the origin looking down -z, up along +y.

    A camera changed after construction into eye == target gives NaN, which
    Scene.pack_frame refuses.
    """
    with np.errstate(invalid="ignore", divide="ignore"):
        forward = unit(target - eye)
        side = unit(_cross(forward, unit(up)))
    true_up = _cross(side, forward)
    view_from_world = np.eye(4)
    view_from_world[0, :3] = side
    view_from_world[1, :3] = true_up
    view_from_world[2, :3] = -forward
    view_from_world[:3, 3] = -view_from_world[:3, :3] @ eye
    return view_from_world


def perspective(fovy, aspect, near, far):
    """clip_from_view as gluPerspective (fovy in degrees)."""
    f = 1.0 / math.tan(math.radians(fovy) / 2.0)
    clip_from_view = np.zeros((4, 4))
    clip_from_view[0, 0] = f / aspect
    clip_from_view[1, 1] = f
    clip_from_view[2, 2] = (far + near) / (near - far)
    clip_from_view[2, 3] = 2.0 * far * near / (near - far)
    clip_from_view[3, 2] = -1.0
    return clip_from_view


def orthographic(left, right, bottom, top, near, far):
    """clip_from_view as glOrtho (near and far are distances along -z; near may be negative)."""
    clip_from_view = np.eye(4)
    clip_from_view[0, 0] = 2.0 / (right - left)
    clip_from_view[1, 1] = 2.0 / (top - bottom)
    clip_from_view[2, 2] = -2.0 / (far - near)
    clip_from_view[0, 3] = -(right + left) / (right - left)
    clip_from_view[1, 3] = -(top + bottom) / (top - bottom)
    clip_from_view[2, 3] = -(far + near) / (far - near)
    return clip_from_view


def frustum(left, right, bottom, top, near, far):
    """clip_from_view as glFrustum: the near plane's window [left, right] x [bottom, top] at distance near."""
    clip_from_view = np.zeros((4, 4))
    clip_from_view[0, 0] = 2.0 * near / (right - left)
    clip_from_view[1, 1] = 2.0 * near / (top - bottom)
    clip_from_view[0, 2] = (right + left) / (right - left)
    clip_from_view[1, 2] = (top + bottom) / (top - bottom)
    clip_from_view[2, 2] = (far + near) / (near - far)
    clip_from_view[2, 3] = 2.0 * far * near / (near - far)
    clip_from_view[3, 2] = -1.0
    return clip_from_view
