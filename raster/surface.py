"""Surface: where each pixel's visible point is, from a frame's depth and object ids and its scene's camera.

The AOVs that follow from geometry rather than from shading, computed after the tiles in NumPy:
  surface_points(depth, object_id, camera, width, height)  (H, W, 3) float64 world points, NaN on background
  object_coordinates(depth, object_id, scene, width, height) (H, W, 3) float32, each in its object's own
                                                              frame (before world_from_object), NaN on
                                                              background: the object_coordinates AOV
  flow(frame, scene_a, scene_b), flow_to(...)               (H, W, 2) float32: where the point seen at each
                                                              pixel of `frame` (rendered from scene_a)
                                                              projects in scene_b's view (its camera and
                                                              its objects' transforms), minus the pixel
The point of a pixel is on the ray through its centre at the depth the frame holds (eye-space distance
along the view axis, float32: relative error about 6e-8); pixels are OpenCV's, centres at integers.
"""

import numpy as np

from .errors import RasterTypeError, RasterValueError


def surface_points(depth, object_id, camera, width, height):
    """(H, W, 3) float64 world points of the pixels where a face is seen (object_id >= 0), NaN elsewhere."""
    view_from_clip = np.linalg.inv(camera.clip_from_view(width, height))
    world = np.full((height * width, 3), np.nan)
    seen = np.flatnonzero(object_id.ravel() >= 0)  # only those: a view is often mostly background
    rows, columns = np.divmod(seen, width)
    ndc = np.stack([2.0 * (columns + 0.5) / width - 1.0, 1.0 - 2.0 * (rows + 0.5) / height], axis=1)
    base = ndc @ view_from_clip[:, :2].T + view_from_clip[:, 3]  # homogeneous view point at ndc z = 0
    near = base - view_from_clip[:, 2]  # the ray's points on the near and far planes (ndc z = -1, 1)
    far = base + view_from_clip[:, 2]
    near, far = near[:, :3] / near[:, 3:], far[:, :3] / far[:, 3:]
    distance = depth.ravel()[seen].astype(np.float64)
    t = (-distance - near[:, 2]) / (far[:, 2] - near[:, 2])  # where the ray's view-space z is -depth
    view = near + t[:, None] * (far - near)
    world[seen] = view @ camera.world_from_camera[:3, :3].T + camera.world_from_camera[:3, 3]
    return world.reshape(height, width, 3)


def object_coordinates(depth, object_id, scene, width, height):
    """(H, W, 3) float32: each visible pixel's point in its object's own frame, NaN on background."""
    world = surface_points(depth, object_id, scene.camera, width, height)
    out = np.full(world.shape, np.nan)
    for k, placed in enumerate(scene.objects):
        seen = object_id == k
        if seen.any():
            object_from_world = np.linalg.inv(placed.transform)
            out[seen] = world[seen] @ object_from_world[:3, :3].T + object_from_world[:3, 3]
    return out.astype(np.float32)


def flow(frame, scene_a, scene_b):
    """Optical flow from a frame to another view, exact from geometry (occlusion ignored, as Kubric does).

    Parameters
    ----------
    frame : Frame
        Rendered from `scene_a` (its depth and object ids are read).
    scene_a, scene_b : Scene
        The scene as `frame` was rendered, and as the other view sees it: its camera, and each object's
        transform (objects may move between the two, as long as there are as many in each).

    Returns
    -------
    numpy.ndarray
        (H, W, 2) float32: for each pixel where a face is seen, where its surface point projects in
        scene_b's view (x right, y down, OpenCV pixel centres at integers) minus the pixel's own position;
        NaN on background and for points behind scene_b's camera.

    Raises
    ------
    RasterTypeError
        Something that is not a Frame with depth and object ids, or not a Scene.
    RasterValueError
        Scenes of different object counts.

    Examples
    --------
    >>> import numpy as np, raster
    >>> scene = raster.Scene(camera=raster.Camera.perspective(40.0, 0.5, 10.0, eye=(0, 0, 4), target=(0, 0, 0)))
    >>> scene.add(raster.primitives.box())
    0
    >>> frame = raster.render(scene, 32, 24)
    >>> moved = raster.Scene(camera=raster.Camera.perspective(40.0, 0.5, 10.0, eye=(0.2, 0, 4),
    ...                                                       target=(0.2, 0, 0)))
    >>> _ = moved.add(raster.primitives.box())
    >>> motion = raster.flow(frame, scene, moved)
    >>> bool(np.nanmean(motion[..., 0]) < 0), bool(np.isnan(motion[0, 0, 0]))   # the box slides left
    (True, True)
    """
    from .model.scene import Scene

    for name, value in (("scene_a", scene_a), ("scene_b", scene_b)):
        if not isinstance(value, Scene):
            raise RasterTypeError(f"flow {name} must be a raster.Scene; got {type(value).__name__}")
    if getattr(frame, "depth", None) is None or getattr(frame, "object_id", None) is None:
        raise RasterTypeError(f"flow frame must be a raster.Frame with depth and object ids; got "
                              f"{type(frame).__name__}")
    if len(scene_a.objects) != len(scene_b.objects):
        raise RasterValueError(f"flow: scene_a has {len(scene_a.objects)} objects and scene_b "
                               f"{len(scene_b.objects)}; the same objects must be in both")
    return flow_to(frame.depth, frame.object_id, scene_a, [o.transform for o in scene_b.objects], scene_b.camera)


def flow_to(depth, object_id, scene, transforms, camera, local=None):
    """flow's work: from a frame's depth and ids (rendered from `scene`) to `camera`'s view of the objects
    placed by `transforms` (world_from_object each, in the scene's order). `local`: the frame's
    object_coordinates, when made already (a dataset's view flows to two others from one)."""
    height, width = depth.shape
    if local is None:
        local = object_coordinates(depth, object_id, scene, width, height)
    local = local.astype(np.float64)
    world = np.full(local.shape, np.nan)
    for k, transform in enumerate(transforms):
        seen = object_id == k
        world[seen] = local[seen] @ transform[:3, :3].T + transform[:3, 3]
    clip = world.reshape(-1, 3) @ (camera.clip_from_view(width, height) @ camera.view_from_world)[:, :3].T \
        + (camera.clip_from_view(width, height) @ camera.view_from_world)[:, 3]
    in_front = clip[:, 3] > 0
    x = ((clip[:, 0] / clip[:, 3] + 1.0) * 0.5 * width - 0.5).reshape(height, width)
    y = ((1.0 - clip[:, 1] / clip[:, 3]) * 0.5 * height - 0.5).reshape(height, width)
    rows, columns = np.mgrid[0:height, 0:width]
    motion = np.stack([x - columns, y - rows], axis=-1)
    motion[~in_front.reshape(height, width)] = np.nan
    return motion.astype(np.float32)
