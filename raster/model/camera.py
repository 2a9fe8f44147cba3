"""Cameras: `view_from_world` (look-at) and `clip_from_view` (projection).

Both matrices are 4x4 float64 and follow OpenGL: the eye looks down -z in view
space, `clip_from_view` is gluPerspective (fovy in degrees), glOrtho or
glFrustum (an off-axis perspective, which pinhole intrinsics with an off-centre
principal point need), and clip space maps the view volume to the cube
[-1, 1]^3 after the divide by w.

Poses and intrinsics, as datasets store them:
  world_from_camera  4x4 rigid transform whose columns are the camera's axes and position in
                     world space. OpenGL convention (pyrender's camera node pose): x right, y up,
                     looking down -z. OpenCV convention: x right, y down, looking down +z; the two
                     differ by diag(1, -1, -1, 1) on the right.
  K (intrinsics)     [[fx, 0, cx], [0, fy, cy], [0, 0, 1]] in pixels, OpenCV convention: a point
                     (X, Y, Z) in OpenCV camera axes lands at u = fx X / Z + cx (columns, right),
                     v = fy Y / Z + cy (rows, down), the centre of the top-left pixel at (0, 0).
"""

import math
from collections.abc import Mapping
from types import MappingProxyType

import numpy as np

from ..errors import CameraError, RasterTypeError
from ..pipeline.limits import MAX_SIZE
from ..matrices import frustum, look_at, orthographic, perspective, unit
from . import framing
from ..validate import choice, frozen, matrix4, positive_int, real, vector

PROJECTIONS = ("perspective", "orthographic", "frustum")
CONVENTIONS = ("opencv", "opengl")
# 1 - cos of the smallest angle accepted between up and the view direction (about 1.4e-6 rad)
PARALLEL = 1e-12
# How far a pose's 3x3 may be from a rotation (R^T R - I, elementwise) and its last row from
# (0, 0, 0, 1): poses stored in float32 are off by about 1e-7
RIGID_TOLERANCE = 1e-5
# OpenCV camera axes (x right, y down, z forward) in OpenGL's (x right, y up, z backward), and back
OPENCV_FROM_OPENGL = np.diag([1.0, -1.0, -1.0, 1.0])


# The projection parameters of each kind of camera, in the order they are checked
PARAMETERS = {"perspective": ("fovy", "near", "far"),
              "orthographic": ("left", "right", "bottom", "top", "near", "far"),
              "frustum": ("near", "far", "left", "right", "bottom", "top")}


def _near_far(name, near, far, positive=True):
    """near and far as floats, near > 0 (when `positive`: a perspective's) and near < far."""
    near, far = real(f"{name} near", near, CameraError), real(f"{name} far", far, CameraError)
    if positive and not near > 0:
        raise CameraError(f"{name} near must be > 0; got {near!r}")
    if not near < far:
        raise CameraError(f"{name} near must be < far; got near={near!r}, far={far!r}")
    return near, far


def _checked_params(projection, params):
    """The parameters of a `projection` camera as a read-only {name: float}, checked as its constructor checks them."""
    name = f"Camera.{projection}"
    if not isinstance(params, Mapping):
        raise RasterTypeError(f"Camera params must be a mapping of {', '.join(PARAMETERS[projection])}; "
                              f"got {type(params).__name__}")
    if set(params) != set(PARAMETERS[projection]):
        raise CameraError(f"Camera params ({projection}) must be exactly {', '.join(PARAMETERS[projection])}; got "
                          f"{', '.join(map(str, params))} (for another projection, make a new camera with "
                          f"Camera.perspective, Camera.orthographic or Camera.frustum)")
    p = {key: real(f"{name} {key}", params[key], CameraError) for key in PARAMETERS[projection]}
    if projection == "perspective" and not 0.0 < p["fovy"] < 180.0:
        raise CameraError(f"{name} fovy must be in (0, 180) degrees; got {p['fovy']!r}")
    _near_far(name, p["near"], p["far"], positive=projection != "orthographic")
    for low, high in (("left", "right"), ("bottom", "top")):
        if projection == "orthographic" and p[low] == p[high]:
            raise CameraError(f"{name} {low} and {high} must differ; both are {p[low]!r}")
        if projection == "frustum" and not p[low] < p[high]:
            raise CameraError(f"{name} {low} must be < {high}; got {low}={p[low]!r}, {high}={p[high]!r}")
    return MappingProxyType({key: p[key] for key in params})


def _checked(projection, params, eye, target, up, aspect):
    """Every attribute of a camera checked, together: (projection, params, eye, target, up, aspect)."""
    projection = choice("Camera projection", projection, PROJECTIONS, CameraError)
    params = _checked_params(projection, params)
    eye = frozen(vector("Camera eye", eye, 3, CameraError))
    target = frozen(vector("Camera target", target, 3, CameraError))
    up = frozen(vector("Camera up", up, 3, CameraError))
    forward = target - eye
    if not forward.any():
        raise CameraError(f"Camera eye and target must differ; both are {eye.tolist()}")
    if not up.any():
        raise CameraError("Camera up must be a non-zero vector; got [0.0, 0.0, 0.0]")
    if abs(unit(forward) @ unit(up)) > 1.0 - PARALLEL:
        raise CameraError(f"Camera up {up.tolist()} is parallel to the view direction "
                          f"{forward.tolist()}; choose an up vector across it")
    if aspect is not None:
        aspect = real("Camera aspect", aspect, CameraError)
        if not aspect > 0:
            raise CameraError(f"Camera aspect must be > 0 (or None for width/height); got {aspect!r}")
    state = (projection, params, eye, target, up, aspect)
    # the projection of the narrowest render (1 x MAX_SIZE) has the largest entries a render can meet
    matrices = _matrices(state, 1, MAX_SIZE)
    if not all(np.all(np.isfinite(m)) for m in matrices):
        raise CameraError(f"Camera: its view or projection matrix cannot be finite (a range too narrow or too "
                          f"wide for float64); got {projection} {dict(params)}, eye {eye.tolist()}, "
                          f"target {target.tolist()}, up {up.tolist()}, aspect {aspect!r}")
    return state


def _matrices(state, width, height):
    """(view_from_world, clip_from_view) of a camera's state for a width x height render; inf where they overflow."""
    projection, p, eye, target, up, aspect = state
    with np.errstate(all="ignore"):
        view_from_world = look_at(eye, target, up)
        try:
            if projection == "perspective":
                clip_from_view = perspective(p["fovy"], aspect if aspect is not None else width / height,
                                             p["near"], p["far"])
            else:
                make = frustum if projection == "frustum" else orthographic
                clip_from_view = make(p["left"], p["right"], p["bottom"], p["top"], p["near"], p["far"])
        except (ZeroDivisionError, OverflowError):  # tan(fovy / 2) underflowing to 0, in Python floats
            clip_from_view = np.full((4, 4), np.inf)
    return view_from_world, clip_from_view


def _attribute(index, doc):
    """A camera attribute whose assignment checks the whole camera with the new value, and keeps it unchanged
    when that fails."""
    def set_value(self, value):
        state = list(self._state)
        state[index] = value
        self._state = _checked(*state)
    return property(lambda self: self._state[index], set_value, doc=doc)


def _rigid(name, value):
    """A world_from_camera pose checked to be a rotation and a translation, as a float64 4x4."""
    pose = matrix4(name, value, CameraError)
    if np.abs(pose[3] - (0.0, 0.0, 0.0, 1.0)).max() > RIGID_TOLERANCE:
        raise CameraError(f"{name} must be a rigid transform with last row (0, 0, 0, 1); got {pose[3].tolist()}")
    rotation = pose[:3, :3]
    if np.abs(rotation.T @ rotation - np.eye(3)).max() > RIGID_TOLERANCE or np.linalg.det(rotation) < 0:
        singular = np.linalg.svd(rotation, compute_uv=False)
        raise CameraError(f"{name} must be a rigid transform (a rotation and a translation): its 3x3 has "
                          f"singular values {np.round(singular, 9).tolist()} and determinant "
                          f"{np.linalg.det(rotation):.9g}, where a rotation has 1, 1, 1 and +1 "
                          f"(no scale, shear or mirror)")
    return pose


def _placement(pose):
    """(eye, target, up) that look_at turns back into the OpenGL pose `pose`."""
    eye = pose[:3, 3]
    # the target as far out as the eye is large, so that target - eye keeps the direction's precision
    target = eye - pose[:3, 2] * max(1.0, float(np.abs(eye).max()))
    return eye, target, pose[:3, 1]


class Camera:
    """A placed camera with a perspective or orthographic projection.

    Build one with `Camera.perspective(...)`, `Camera.orthographic(...)`, `Camera.frustum(...)`,
    `Camera.from_pose(world_from_camera, ...)` or `Camera.from_intrinsics(fx, fy, cx, cy, ...)`;
    `Camera.framing(...)` (and `Scene.frame`) fits one to what it should see. The matrices follow
    OpenGL: the eye looks down -z in view space, and clip space maps the view volume to [-1, 1]^3.

    Parameters
    ----------
    projection : {"perspective", "orthographic", "frustum"}
        The kind of projection.
    params : mapping
        Exactly the projection's parameters (``PARAMETERS``): perspective fovy, near, far;
        orthographic and frustum left, right, bottom, top, near, far.
    eye, target, up : sequence of 3 float
        gluLookAt's: where the eye is, the point it looks at, and which way is up (not parallel to
        target - eye).
    aspect : float, optional
        A perspective's width / height; None uses each render's.

    Attributes
    ----------
    projection, params, eye, target, up, aspect
        As given, each checked with the whole camera when assigned; ``eye``, ``target`` and ``up``
        are read-only (3,) float64.
    near, far : float
        ``params["near"]`` and ``params["far"]``.
    view_from_world : numpy.ndarray
        (4, 4) float64: gluLookAt's matrix.
    world_from_camera : numpy.ndarray
        (4, 4) float64: the camera's pose, OpenGL axes.

    Raises
    ------
    CameraError
        eye equal to target, up zero or parallel to the view direction, fovy outside (0, 180), near <=
        0 for a perspective, near >= far, an empty orthographic or frustum window, a view or projection
        matrix that cannot be finite at some render size, params without exactly the projection's names.

    Examples
    --------
    >>> import raster
    >>> camera = raster.Camera.perspective(fovy=60.0, near=0.5, far=20.0, eye=(0, 1, 4), target=(0, 0, 0))
    >>> camera.view_from_world.shape, camera.clip_from_view(640, 480).shape
    ((4, 4), (4, 4))
    >>> camera.near = 1.0          # checked with the rest of the camera
    >>> camera.params["near"]
    1.0
    >>> raster.Camera.perspective(eye=(0, 0, 0), target=(0, 0, 0))
    Traceback (most recent call last):
    ...
    raster.errors.CameraError: Camera eye and target must differ; both are [0.0, 0.0, 0.0]
    """

    def __init__(self, projection, params, eye, target, up, aspect=None):
        self._state = _checked(projection, params, eye, target, up, aspect)

    projection = _attribute(0, "'perspective', 'orthographic' or 'frustum'")
    params = _attribute(1, "the projection's parameters, read-only {name: float} (PARAMETERS): assign a new mapping")
    eye = _attribute(2, "(3,) float64, read-only")
    target = _attribute(3, "(3,) float64, read-only")
    up = _attribute(4, "(3,) float64, read-only")
    aspect = _attribute(5, "width / height of the view, or None for the render's")

    def __reduce__(self):
        # made again through the checks: an unpickled array would be writable, and a pickle may come from anywhere
        projection, params, eye, target, up, aspect = self._state
        return Camera, (projection, dict(params), eye, target, up, aspect)

    @classmethod
    def perspective(cls, fovy=45.0, near=0.1, far=100.0, eye=(0, 0, 3), target=(0, 0, 0), up=(0, 1, 0),
                    aspect=None):
        """gluPerspective(fovy, aspect, near, far) from `eye` looking at `target`.

        Parameters
        ----------
        fovy : float
            The vertical field of view in degrees, in (0, 180).
        near, far : float
            The clip planes' distances along the view axis, 0 < near < far.
        eye, target, up : sequence of 3 float
            gluLookAt's placement.
        aspect : float, optional
            width / height; None uses the render's.

        Returns
        -------
        Camera

        Raises
        ------
        CameraError
            As `Camera`.

        Examples
        --------
        >>> import raster
        >>> camera = raster.Camera.perspective(fovy=90.0, near=1.0, far=10.0)
        >>> round(float(camera.clip_from_view(100, 100)[0, 0]), 12)      # cot(fovy / 2) / aspect
        1.0
        """
        return cls("perspective", dict(fovy=fovy, near=near, far=far), eye, target, up, aspect)

    @classmethod
    def orthographic(cls, left=-1.0, right=1.0, bottom=-1.0, top=1.0, near=0.1, far=100.0, eye=(0, 0, 3),
                     target=(0, 0, 0), up=(0, 1, 0)):
        """glOrtho(left, right, bottom, top, near, far) from `eye` looking at `target`.

        Parameters
        ----------
        left, right, bottom, top : float
            The view window in view-space units (left != right, bottom != top).
        near, far : float
            The clip planes' distances along the view axis (near < far; near may be negative).
        eye, target, up : sequence of 3 float
            gluLookAt's placement.

        Returns
        -------
        Camera

        Raises
        ------
        CameraError
            As `Camera`.

        Examples
        --------
        >>> import raster
        >>> camera = raster.Camera.orthographic(-3, 3, -3, 3, -10, 10, eye=(0, 0, 1.5))
        >>> camera.projection
        'orthographic'
        """
        return cls("orthographic", dict(left=left, right=right, bottom=bottom, top=top, near=near, far=far), eye,
                   target, up)

    @classmethod
    def framing(cls, bounds_or_mesh, fovy=30.0, direction=(0.5, 0.35, 1.0), aspect=None, up=(0, 1, 0)):
        """A perspective camera whose view holds the bounding sphere of `bounds_or_mesh`.

        The sphere is centred on the middle of the points' bounding box and reaches the farthest point.
        The eye is placed where the sphere just touches the narrower sides of the view: those of a view
        `aspect` (width / height) wide, or, with aspect=None (the render's width / height), of a square
        one, so a portrait render should pass its aspect. near and far enclose the sphere with 10% to
        spare. Placed near the coordinate limit (10^30), the eye goes no farther than that limit allows
        and fovy is widened to hold the sphere.

        Parameters
        ----------
        bounds_or_mesh : Mesh or array_like
            A raster.Mesh, its `bounds` (2, 3), or any (N, 3) points (world space).
        fovy : float
            Degrees, in (0, 180).
        direction : sequence of 3 float
            Where the eye is seen from the centre (it looks back along -direction); the default is a
            three-quarter view from the front, right and above.
        aspect : float, optional
            The width / height to fit; None fits a square view and renders at each render's.
        up : sequence of 3 float
            The camera's up.

        Returns
        -------
        Camera
            A perspective camera.

        Raises
        ------
        CameraError
            No points, a bad `fovy`, `direction` or `aspect`, or a sphere no camera within the
            coordinate limit can see whole.

        Examples
        --------
        >>> import raster
        >>> camera = raster.Camera.framing([(-1, -1, -1), (1, 1, 1)], fovy=30.0, direction=(0, 0, 1))
        >>> camera.target.tolist()
        [0.0, 0.0, 0.0]
        >>> round(float(camera.eye[2]), 3)        # sqrt(3) / sin(15 degrees)
        6.692
        """
        name = "Camera.framing"
        points = framing.points(name, bounds_or_mesh)
        fovy = real(f"{name} fovy", fovy, CameraError)
        if not 0.0 < fovy < 180.0:
            raise CameraError(f"{name} fovy must be in (0, 180) degrees; got {fovy!r}")
        toward_eye = vector(f"{name} direction", direction, 3, CameraError)
        if not toward_eye.any():
            raise CameraError(f"{name} direction must be a non-zero vector; got [0.0, 0.0, 0.0]")
        toward_eye = unit(toward_eye)
        if aspect is not None:
            aspect = real(f"{name} aspect", aspect, CameraError)
            if not aspect > 0:
                raise CameraError(f"{name} aspect must be > 0 (or None for width/height); got {aspect!r}")

        fovy, near, far, eye, centre = framing.sphere_view(name, points, fovy, toward_eye, aspect)
        return cls.perspective(fovy=fovy, near=near, far=far, eye=eye, target=centre, up=up, aspect=aspect)

    @classmethod
    def frustum(cls, left=-0.1, right=0.1, bottom=-0.1, top=0.1, near=0.1, far=100.0, eye=(0, 0, 3),
                target=(0, 0, 0), up=(0, 1, 0)):
        """glFrustum(left, right, bottom, top, near, far) from `eye` looking at `target`: an off-axis perspective.

        Parameters
        ----------
        left, right, bottom, top : float
            The window [left, right] x [bottom, top] on the near plane, in view-space units (left <
            right, bottom < top).
        near, far : float
            0 < near < far.
        eye, target, up : sequence of 3 float
            gluLookAt's placement.

        Returns
        -------
        Camera

        Raises
        ------
        CameraError
            As `Camera`.

        Examples
        --------
        >>> import raster
        >>> raster.Camera.frustum(-0.1, 0.3, -0.1, 0.1, 0.1, 100.0).projection
        'frustum'
        """
        return cls("frustum", dict(left=left, right=right, bottom=bottom, top=top, near=near, far=far), eye,
                   target, up)

    @classmethod
    def from_pose(cls, world_from_camera, fovy=45.0, near=0.1, far=100.0, aspect=None):
        """A perspective camera placed by a 4x4 pose (OpenGL convention: looking down -z, y up).

        Parameters
        ----------
        world_from_camera : array_like
            (4, 4) rigid transform (a rotation and a translation), as pyrender's camera node pose.
        fovy, near, far, aspect
            As `Camera.perspective`.

        Returns
        -------
        Camera

        Raises
        ------
        CameraError
            A pose that is not rigid (its singular values and determinant are given).

        Examples
        --------
        >>> import numpy as np, raster
        >>> pose = np.eye(4)
        >>> pose[:3, 3] = (0, 0, 5)          # at z = 5, looking down -z
        >>> camera = raster.Camera.from_pose(pose)
        >>> camera.eye.tolist(), np.allclose(camera.world_from_camera, pose)
        ([0.0, 0.0, 5.0], True)
        """
        pose = _rigid("Camera.from_pose world_from_camera", world_from_camera)
        return cls.perspective(fovy, near, far, *_placement(pose), aspect=aspect)

    @classmethod
    def from_intrinsics(cls, fx, fy, cx, cy, width, height, near=0.1, far=100.0, world_from_camera=None,
                        convention="opencv"):
        """A pinhole camera from intrinsics in pixels (OpenCV's K, see the module docstring).

        An off-centre principal point gives an off-axis (glFrustum) projection.

        Parameters
        ----------
        fx, fy : float
            Focal lengths in pixels, > 0.
        cx, cy : float
            The principal point in pixels, the centre of the top-left pixel at (0, 0).
        width, height : int
            The image the intrinsics are for: render at that size (or the picture is scaled to the
            render's).
        near, far : float
            0 < near < far.
        world_from_camera : array_like, optional
            (4, 4) rigid pose (identity when None), its axes in `convention`.
        convention : {"opencv", "opengl"}
            ``"opencv"``: x right, y down, z forward; ``"opengl"``: x right, y up, looking down -z.

        Returns
        -------
        Camera
            A ``"frustum"`` camera.

        Raises
        ------
        CameraError
            fx or fy <= 0, a bad size, near or far, a pose that is not rigid, an unknown `convention`.

        Examples
        --------
        >>> import numpy as np, raster
        >>> camera = raster.Camera.from_intrinsics(500.0, 500.0, 319.5, 239.5, 640, 480)
        >>> np.round(camera.intrinsics(640, 480), 6).tolist()      # K back
        [[500.0, 0.0, 319.5], [0.0, 500.0, 239.5], [0.0, 0.0, 1.0]]
        """
        name = "Camera.from_intrinsics"
        convention = choice(f"{name} convention", convention, CONVENTIONS, CameraError)
        focal = {}
        for key, value in dict(fx=fx, fy=fy).items():
            focal[key] = real(f"{name} {key}", value, CameraError)
            if not focal[key] > 0:
                raise CameraError(f"{name} {key} must be > 0 (pixels); got {focal[key]!r}")
        cx, cy = real(f"{name} cx", cx, CameraError), real(f"{name} cy", cy, CameraError)
        width = positive_int(f"{name} width", width, CameraError)
        height = positive_int(f"{name} height", height, CameraError)
        near, far = _near_far(name, near, far)
        pose = np.eye(4) if world_from_camera is None else _rigid(f"{name} world_from_camera", world_from_camera)
        if convention == "opencv":
            pose = pose @ OPENCV_FROM_OPENGL
        # the near-plane window whose pixel (i, j) has its centre where K puts u = i, v = j
        left = -near * (cx + 0.5) / focal["fx"]
        right = near * (width - cx - 0.5) / focal["fx"]
        top = near * (cy + 0.5) / focal["fy"]
        bottom = -near * (height - cy - 0.5) / focal["fy"]
        return cls.frustum(left, right, bottom, top, near, far, *_placement(pose))

    @property
    def world_from_camera(self):
        """The camera's 4x4 pose in OpenGL convention (x right, y up, looking down -z); its inverse is view_from_world.

        The OpenCV pose (x right, y down, z forward) is world_from_camera @ diag(1, -1, -1, 1).

        Returns
        -------
        numpy.ndarray
            (4, 4) float64: the camera's axes and position in world space, as columns.
        """
        view_from_world = self.view_from_world
        pose = np.eye(4)
        pose[:3, :3] = view_from_world[:3, :3].T
        pose[:3, 3] = self.eye
        return pose

    def intrinsics(self, width, height):
        """The 3x3 K (OpenCV convention, pixels) of this camera rendering width x height pixels.

        Parameters
        ----------
        width, height : int
            The render's size.

        Returns
        -------
        numpy.ndarray
            (3, 3) float64 ``[[fx, 0, cx], [0, fy, cy], [0, 0, 1]]``: u = fx X / Z + cx (right),
            v = fy Y / Z + cy (down), pixel centres at integers.

        Raises
        ------
        CameraError
            An orthographic camera (it has no pinhole intrinsics), or a bad size.

        Examples
        --------
        >>> import numpy as np, raster
        >>> np.round(raster.Camera.perspective(fovy=90.0).intrinsics(200, 100), 9).tolist()
        [[50.0, 0.0, 99.5], [0.0, 50.0, 49.5], [0.0, 0.0, 1.0]]
        """
        width = positive_int("Camera.intrinsics width", width, CameraError)
        height = positive_int("Camera.intrinsics height", height, CameraError)
        if self.projection == "orthographic":
            raise CameraError("Camera.intrinsics: an orthographic camera has no pinhole intrinsics")
        clip_from_view = self.clip_from_view(width, height)
        return np.array([
            [clip_from_view[0, 0] * width / 2.0, 0.0, (1.0 - clip_from_view[0, 2]) * width / 2.0 - 0.5],
            [0.0, clip_from_view[1, 1] * height / 2.0, (1.0 + clip_from_view[1, 2]) * height / 2.0 - 0.5],
            [0.0, 0.0, 1.0]])

    @property
    def view_from_world(self):
        """(4, 4) float64: world space to view space, gluLookAt(eye, target, up)."""
        return _matrices(self._state, 1, 1)[0]

    near = property(lambda self: self.params["near"], lambda self, value: setattr(
        self, "params", dict(self.params, near=value)), doc="params['near']; assigned as params with it changed")
    far = property(lambda self: self.params["far"], lambda self, value: setattr(
        self, "params", dict(self.params, far=value)), doc="params['far']; assigned as params with it changed")

    def clip_from_view(self, width, height):
        """The projection for a render of width x height pixels.

        Parameters
        ----------
        width, height : int
            The render's size (a perspective with aspect=None uses width / height).

        Returns
        -------
        numpy.ndarray
            (4, 4) float64: view space to clip space (gluPerspective, glOrtho or glFrustum).
        """
        return _matrices(self._state, width, height)[1]

    def orbited(self, degrees):
        """This camera with its eye turned by `degrees` about the up axis through the target.

        Parameters
        ----------
        degrees : float
            The turn, counter-clockwise seen from above (from +up).

        Returns
        -------
        Camera
            A new camera; this one is unchanged.

        Examples
        --------
        >>> import numpy as np, raster
        >>> camera = raster.Camera.perspective(eye=(0, 0, 3))
        >>> np.round(camera.orbited(90).eye, 6).tolist()
        [3.0, 0.0, 0.0]
        """
        axis = self.up / np.linalg.norm(self.up)
        offset = self.eye - self.target
        angle = math.radians(degrees)
        # Rodrigues' rotation of the eye offset about the up axis
        rotated = (offset * math.cos(angle) + np.cross(axis, offset) * math.sin(angle)
                   + axis * (axis @ offset) * (1.0 - math.cos(angle)))
        return Camera(self.projection, self.params, self.target + rotated, self.target, self.up, self.aspect)

    def __repr__(self):
        params = ", ".join(f"{k}={v!r}" for k, v in self.params.items())
        return (f"Camera.{self.projection}({params}, eye={self.eye.tolist()}, target={self.target.tolist()}, "
                f"up={self.up.tolist()})")
