"""Camera.framing's geometry: the points to frame, and the view that holds their bounding sphere.

  points(name, bounds_or_mesh)   (N, 3) float64 world-space points of a Mesh, its bounds or any points
  sphere_view(name, points, fovy, toward_eye, aspect)
                                 (fovy, near, far, eye, centre) of a perspective camera from the unit
                                 vector toward_eye that sees their bounding sphere whole
Both raise CameraError (or RasterTypeError for a wrong shape) naming `name`'s argument.
  world_from_y_up(up)            (3, 3) rotation taking a +y-up view of a model (its front +z) to one whose
                                 up is the axis `up` of UP_AXES: "z" for Z-up files (STL, CAD), whose
                                 front is then -y
"""

import math

import numpy as np

from ..errors import CameraError, RasterTypeError
from ..pipeline.limits import MAX_VALUE
from ..validate import bounded, real_array
from .mesh import Mesh


UP_AXES = ("y", "z", "x", "-y", "-z", "-x")


def world_from_y_up(up):
    """The rotation taking +y to the axis `up` (one of UP_AXES), about x for a z axis and about z for an x."""
    turn = {"y": ("x", 0), "z": ("x", 90), "-z": ("x", -90), "-y": ("x", 180), "x": ("z", -90), "-x": ("z", 90)}
    axis, degrees = turn[up]
    c, s = round(math.cos(math.radians(degrees))), round(math.sin(math.radians(degrees)))  # exact: quarter turns
    if axis == "x":
        return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def points(name, bounds_or_mesh):
    """The (N, 3) points to frame, N >= 1, each within the coordinate limit."""
    if isinstance(bounds_or_mesh, Mesh):
        points = bounds_or_mesh.positions
        if len(points) == 0:
            raise CameraError(f"{name}: the mesh has no vertices to frame")
    else:
        points = real_array(f"{name} bounds_or_mesh", bounds_or_mesh,
                            "a raster.Mesh, its bounds (2, 3) or (N, 3) points", CameraError)
        if points.ndim != 2 or points.shape[1] != 3 or len(points) == 0:
            raise RasterTypeError(f"{name} bounds_or_mesh must be a raster.Mesh, its bounds (2, 3) or "
                                  f"(N, 3) points with N >= 1; got shape {points.shape}")
        points = np.asarray(points, dtype=np.float64)
        bounded(f"{name} bounds_or_mesh", points, CameraError)
    return points


def sphere_view(name, points, fovy, toward_eye, aspect):
    """The camera that holds the points' bounding sphere, fovy widened near the coordinate limit."""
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
    return fovy, (distance - radius) * 0.9, (distance + radius) * 1.1, centre + distance * toward_eye, centre

