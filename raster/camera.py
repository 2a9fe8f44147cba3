"""Cameras: `view_from_world` (look-at) and `clip_from_view` (projection).

Both matrices are 4x4 float64 and follow OpenGL: the eye looks down -z in view
space, `clip_from_view` is gluPerspective (fovy in degrees) or glOrtho, and
clip space maps the view volume to the cube [-1, 1]^3 after the divide by w.
"""

import math

import numpy as np

from .errors import CameraError, RasterTypeError
from .limits import MAX_VALUE
from .mesh import Mesh
from .validate import bounded, choice, real, real_array, show, vector

PROJECTIONS = ("perspective", "orthographic")
# 1 - cos of the smallest angle accepted between up and the view direction (about 1.4e-6 rad)
PARALLEL = 1e-12


def unit(v):
    """v / |v|, scaled by its largest component first so that neither 1e30 nor 1e-200 over- or underflows."""
    return v / np.abs(v).max() / np.linalg.norm(v / np.abs(v).max())


def look_at(eye, target, up):
    """view_from_world as gluLookAt: the eye at the origin looking down -z, up along +y.

    A camera changed after construction into eye == target gives NaN, which
    Scene.pack_frame refuses.
    """
    with np.errstate(invalid="ignore", divide="ignore"):
        forward = unit(target - eye)
        side = unit(np.cross(forward, unit(up)))
    true_up = np.cross(side, forward)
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


class Camera:
    """A placed camera with a perspective or orthographic projection.

    Build one with `Camera.perspective(...)` or `Camera.orthographic(...)`.
    """

    def __init__(self, projection, params, eye, target, up, aspect=None):
        self.projection = choice("Camera projection", projection, PROJECTIONS, CameraError)
        self.params = params
        self.eye = vector("Camera eye", eye, 3, CameraError)
        self.target = vector("Camera target", target, 3, CameraError)
        self.up = vector("Camera up", up, 3, CameraError)
        forward = self.target - self.eye
        if not forward.any():
            raise CameraError(f"Camera eye and target must differ; both are {self.eye.tolist()}")
        if not self.up.any():
            raise CameraError("Camera up must be a non-zero vector; got [0.0, 0.0, 0.0]")
        if abs(unit(forward) @ unit(self.up)) > 1.0 - PARALLEL:
            raise CameraError(f"Camera up {self.up.tolist()} is parallel to the view direction "
                              f"{forward.tolist()}; choose an up vector across it")
        if aspect is not None:
            aspect = real("Camera aspect", aspect, CameraError)
            if not aspect > 0:
                raise CameraError(f"Camera aspect must be > 0 (or None for width/height); got {show(aspect)!r}")
        self.aspect = aspect

    @classmethod
    def perspective(cls, fovy=45.0, near=0.1, far=100.0, eye=(0, 0, 3), target=(0, 0, 0), up=(0, 1, 0),
                    aspect=None):
        """gluPerspective(fovy, aspect, near, far) from `eye` looking at `target`.

        aspect=None uses the render's width / height.
        """
        fovy = real("Camera.perspective fovy", fovy, CameraError)
        near = real("Camera.perspective near", near, CameraError)
        far = real("Camera.perspective far", far, CameraError)
        if not 0.0 < fovy < 180.0:
            raise CameraError(f"Camera.perspective fovy must be in (0, 180) degrees; got {fovy!r}")
        if not near > 0:
            raise CameraError(f"Camera.perspective near must be > 0; got {near!r}")
        if not near < far:
            raise CameraError(f"Camera.perspective near must be < far; got near={near!r}, far={far!r}")
        return cls("perspective", dict(fovy=fovy, near=near, far=far), eye, target, up, aspect)

    @classmethod
    def orthographic(cls, left=-1.0, right=1.0, bottom=-1.0, top=1.0, near=0.1, far=100.0, eye=(0, 0, 3),
                     target=(0, 0, 0), up=(0, 1, 0)):
        """glOrtho(left, right, bottom, top, near, far) from `eye` looking at `target`."""
        values = {}
        for key, value in dict(left=left, right=right, bottom=bottom, top=top, near=near, far=far).items():
            values[key] = real(f"Camera.orthographic {key}", value, CameraError)
        if values["left"] == values["right"]:
            raise CameraError(f"Camera.orthographic left and right must differ; both are {values['left']!r}")
        if values["bottom"] == values["top"]:
            raise CameraError(f"Camera.orthographic bottom and top must differ; both are {values['bottom']!r}")
        if not values["near"] < values["far"]:
            raise CameraError(f"Camera.orthographic near must be < far; got near={values['near']!r}, "
                              f"far={values['far']!r}")
        return cls("orthographic", values, eye, target, up)

    @classmethod
    def framing(cls, bounds_or_mesh, fovy=30.0, direction=(0.5, 0.35, 1.0), aspect=None, up=(0, 1, 0)):
        """A perspective camera whose view holds the bounding sphere of `bounds_or_mesh`.

        bounds_or_mesh: a raster.Mesh, its `bounds` (2, 3), or any (N, 3) points (world space).
        The sphere is centred on the middle of their bounding box and reaches the farthest point.
        direction: where the eye is seen from that centre (it looks back along -direction); the
        default is a three-quarter view from the front, right and above. The eye is placed where the
        sphere just touches the narrower sides of the view: those of a view `aspect` (width / height)
        wide, or, with aspect=None (the render's width / height), of a square one, so a portrait
        render should pass its aspect. near and far enclose the sphere with 10% to spare.

        Placed near the coordinate limit (10^30), the eye goes no farther than that limit allows
        and fovy is widened to hold the sphere; CameraError if no camera within it can.
        """
        name = "Camera.framing"
        if isinstance(bounds_or_mesh, Mesh):
            points = bounds_or_mesh.positions
            if len(points) == 0:
                raise CameraError(f"{name}: the mesh has no vertices to frame")
        else:
            points = real_array(f"{name} bounds_or_mesh", bounds_or_mesh,
                                "a raster.Mesh, its bounds (2, 3) or (N, 3) points")
            if points.ndim != 2 or points.shape[1] != 3 or len(points) == 0:
                raise RasterTypeError(f"{name} bounds_or_mesh must be a raster.Mesh, its bounds (2, 3) or "
                                      f"(N, 3) points with N >= 1; got shape {points.shape}")
            points = np.asarray(points, dtype=np.float64)
            bounded(f"{name} bounds_or_mesh", points, CameraError)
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

        # Bounding sphere; a point, or points closer than 1e-6 of their distance from the origin, get a
        # radius the eye can stand off at without centre + distance rounding back to the centre.
        centre = (points.min(axis=0) + points.max(axis=0)) / 2.0
        radius = float(np.sqrt(((points - centre) ** 2).sum(axis=1).max()))
        radius = max(radius, 1e-6 * float(np.abs(centre).max())) or 1.0

        # The sphere touches the narrower sides: sin(half angle) = radius / distance
        fit_aspect = 1.0 if aspect is None else aspect
        half_height = math.radians(fovy) / 2.0
        half_narrow = min(half_height, math.atan(math.tan(half_height) * fit_aspect))
        distance = radius / math.sin(half_narrow)

        # Keep the eye inside the coordinate limit; widen the view to make up for a shorter distance
        room = min((MAX_VALUE - c * math.copysign(1.0, u)) / abs(u) for c, u in zip(centre, toward_eye) if u)
        room *= 1.0 - 1e-9  # rounding of centre + distance * direction
        if distance > room:
            if not radius < room:
                raise CameraError(f"{name}: a sphere of radius {radius:g} about {centre.tolist()} cannot be "
                                  f"seen whole from a camera within +-{MAX_VALUE:g}; scale the scene down")
            distance = room
            half_narrow = math.asin(radius / distance)
            half_height = half_narrow if fit_aspect >= 1.0 else math.atan(math.tan(half_narrow) / fit_aspect)
            fovy = math.degrees(2.0 * half_height)
        return cls.perspective(fovy=fovy, near=(distance - radius) * 0.9, far=(distance + radius) * 1.1,
                               eye=centre + distance * toward_eye, target=centre, up=up, aspect=aspect)

    @property
    def view_from_world(self):
        return look_at(self.eye, self.target, self.up)

    @property
    def near(self):
        return self.params["near"]

    @property
    def far(self):
        return self.params["far"]

    def clip_from_view(self, width, height):
        """The projection for a render of width x height pixels."""
        p = self.params
        if self.projection == "perspective":
            aspect = self.aspect if self.aspect is not None else width / height
            return perspective(p["fovy"], aspect, p["near"], p["far"])
        return orthographic(p["left"], p["right"], p["bottom"], p["top"], p["near"], p["far"])

    def orbited(self, degrees):
        """This camera with its eye turned by `degrees` about the up axis through the target."""
        axis = self.up / np.linalg.norm(self.up)
        offset = self.eye - self.target
        angle = math.radians(degrees)
        # Rodrigues' rotation of the eye offset about the up axis
        rotated = (offset * math.cos(angle) + np.cross(axis, offset) * math.sin(angle)
                   + axis * (axis @ offset) * (1.0 - math.cos(angle)))
        camera = Camera.__new__(Camera)
        camera.__dict__.update(self.__dict__)
        camera.eye = self.target + rotated
        return camera

    def __repr__(self):
        params = ", ".join(f"{k}={v!r}" for k, v in self.params.items())
        return (f"Camera.{self.projection}({params}, eye={self.eye.tolist()}, target={self.target.tolist()}, "
                f"up={self.up.tolist()})")
