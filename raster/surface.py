"""Surface: where each pixel's visible point is, from a frame's depth and object ids and its scene's camera.

The AOVs that follow from geometry rather than from shading, computed after the tiles (the loops are
raster/pipeline/unproject.py's, compiled):
  object_coordinates(depth, object_id, scene)  (H, W, 3) float32, each point in its object's own frame
                                               (before world_from_object), NaN on background: the
                                               object_coordinates AOV
  texture_coordinates(object_id, face_id, ...)
                                               (H, W, 2) float32 uv of the point on its face (the ray
                                               through the pixel centre met with the face's plane,
                                               Mesh.uv interpolated), NaN on background and on meshes
                                               without uv: the uv AOV
  flow(frame, scene_a, scene_b), flow_to(...), neighbour_flows(...)
                                               (H, W, 2) float32: where the point seen at each pixel of
                                               `frame` (rendered from scene_a) projects in scene_b's view
                                               (its camera and its objects' transforms), minus the pixel
The point of a pixel is on the ray through its centre at the depth the frame holds (eye-space distance
along the view axis, float32: relative error about 6e-8); pixels are OpenCV's, centres at integers.
"""

import numpy as np

from .errors import RasterTypeError, RasterValueError


def _transforms(objects):
    """(O, 4, 4) float64 world_from_object of each object."""
    return np.array([o.transform for o in objects], dtype=np.float64).reshape(-1, 4, 4)


def _frame_arrays(depth, object_id, camera):
    """The kernels' forms of a frame: C-contiguous float32 depth, int32 ids, and view_from_clip."""
    height, width = depth.shape
    return (np.ascontiguousarray(depth, dtype=np.float32), np.ascontiguousarray(object_id, dtype=np.int32),
            np.linalg.inv(camera.clip_from_view(width, height)))


def object_coordinates(depth, object_id, scene):
    """(H, W, 3) float32: each visible pixel's point in its object's own frame, NaN on background."""
    from .pipeline.unproject import transformed

    depth, object_id, view_from_clip = _frame_arrays(depth, object_id, scene.camera)
    object_from_view = np.linalg.inv(_transforms(scene.objects)) @ scene.camera.world_from_camera
    return transformed(object_id, depth, view_from_clip, object_from_view)


def texture_coordinates(object_id, face_id, eye_position, faces, scene):
    """(H, W, 2) float32: the uv of each visible pixel's point on its face (face_id (H, W): the packed face,
    a row of `faces`, Scene.pack_geometry's; eye_position: the vertex stage's), as the kernels interpolate
    it (perspective-correct, at the pixel centre), but in float64 from the face's own corners; NaN on
    background and on an object whose mesh has no uv."""
    from .pipeline import unproject

    height, width = object_id.shape
    uv = np.concatenate([o.mesh.uv if o.mesh.uv is not None else np.full((len(o.mesh.positions), 2), np.nan)
                         for o in scene.objects] + [np.zeros((0, 2))])
    return unproject.texture_coordinates(np.ascontiguousarray(object_id, dtype=np.int32),
                                         np.ascontiguousarray(face_id, dtype=np.int32),
                                         np.linalg.inv(scene.camera.clip_from_view(width, height)), eye_position,
                                         faces, uv)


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
    # the compiled loops index each object's matrix by the frame's ids: a frame of another scene is refused
    depth, ids = np.asarray(frame.depth), np.asarray(frame.object_id)
    if depth.ndim != 2 or ids.shape != depth.shape or not np.issubdtype(ids.dtype, np.integer):
        raise RasterValueError(f"flow frame: depth and object_id must be (H, W) images of one shape, the ids "
                               f"integers; got {depth.shape} and {ids.shape} {ids.dtype}")
    if ids.size and int(ids.max()) >= len(scene_a.objects):
        count = len(scene_a.objects)
        raise RasterValueError(f"flow frame: its object ids go up to {int(ids.max())}, but scene_a has {count} "
                               f"object{'' if count == 1 else 's'}: the frame must be rendered from scene_a")
    return flow_to(depth, ids, scene_a, [o.transform for o in scene_b.objects], scene_b.camera)


def neighbour_flows(frame, scene, next_camera, previous_camera):
    """(2, H, W, 2) float32: the flow of `frame` (rendered from `scene`) to the next view's camera and to the
    previous one's, the objects where they are: the flow AOV of a dataset's view or a --frames frame."""
    transforms = [placed.transform for placed in scene.objects]
    return np.stack([flow_to(frame.depth, frame.object_id, scene, transforms, camera)
                     for camera in (next_camera, previous_camera)])


def flow_to(depth, object_id, scene, transforms, camera):
    """flow's work: from a frame's depth and ids (rendered from `scene`) to `camera`'s view of the objects
    placed by `transforms` (world_from_object each, in the scene's order)."""
    from .pipeline.unproject import projected

    depth, object_id, view_from_clip = _frame_arrays(depth, object_id, scene.camera)
    height, width = depth.shape
    # the point's own object frame, moved: one matrix an object from the frame's view to the other's clip
    clip_from_view = (camera.clip_from_view(width, height) @ camera.view_from_world
                      @ np.array(transforms, dtype=np.float64).reshape(-1, 4, 4)
                      @ np.linalg.inv(_transforms(scene.objects)) @ scene.camera.world_from_camera)
    return projected(object_id, depth, view_from_clip, clip_from_view)
