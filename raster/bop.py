"""A BOP renderer backend: bop_toolkit's renderer interface, drawn by raster on the CPU (no EGL, no GPU).

bop_toolkit's evaluation scripts (visibility masks, the VSD error) render each object model alone at a
pose: `Renderer(width, height)`, `add_object(obj_id, model_path)`, then `render_object(obj_id, R, t, fx,
fy, cx, cy)` -> {"rgb", "depth"}, as its `renderer.create_renderer` backends give them. This is that
interface:
  - the models are BOP's PLY files (millimetres, with or without vertex colours; what trimesh reads);
  - R (3x3) and t (3, mm) are the model-to-camera pose in OpenCV axes (x right, y down, looking down
    +z), as scene_gt.json holds them; fx, fy, cx, cy the intrinsics, OpenCV's (pixel centres at integers);
  - "depth" is (H, W) float32: the distance along the camera's z axis in the model's units (mm), 0 where
    the model is not seen; "rgb" (H, W, 3) uint8: the model lit by a headlight, in its vertex colours
    (grey without), on black.
Near and far planes are bop_toolkit's defaults, 10 and 10,000 (mm), unless given.
"""

import numpy as np

from .errors import RasterTypeError, RasterValueError


class Renderer:
    """bop_toolkit's renderer interface on raster (see the module docstring).

    Parameters
    ----------
    width, height : int
        The images' size in pixels.
    mode : {"rgb+depth", "depth", "rgb"}
        What render_object returns (bop_toolkit's renderer modes).
    shading : str
        How the models are shaded: bop_toolkit's "phong" or "flat", or any of raster's shadings.
    bg_color : sequence of 4 float
        The background of "rgb" (RGBA in [0, 1]; the alpha is ignored).
    near, far : float
        The clip planes, in the models' units (mm).

    Examples
    --------
    >>> import os, tempfile, numpy as np, trimesh, raster.bop
    >>> path = os.path.join(tempfile.mkdtemp(), "obj_000001.ply")
    >>> _ = trimesh.creation.box(extents=(50, 50, 50)).export(path)
    >>> renderer = raster.bop.Renderer(64, 48)
    >>> renderer.add_object(1, path)
    >>> out = renderer.render_object(1, np.eye(3), [0, 0, 400], 60.0, 60.0, 31.5, 23.5)
    >>> out["depth"].shape, round(float(out["depth"][24, 32]))      # the near face, 25 mm before the centre
    ((48, 64), 375)
    """

    def __init__(self, width, height, mode="rgb+depth", shading="phong", bg_color=(0.0, 0.0, 0.0, 0.0),
                 near=10.0, far=10000.0):
        from .renderer import Renderer as Engine
        from .validate import choice

        self.mode = choice("raster.bop.Renderer mode", mode, ("rgb+depth", "depth", "rgb"), RasterValueError)
        from .model.material import Material

        self.shading = Material(shading=shading).shading  # bop_toolkit's "phong" or "flat" (or any of raster's)
        self.background = tuple(float(v) for v in np.asarray(bg_color, dtype=np.float64).reshape(-1)[:3])
        if not (0 < near < far):
            raise RasterValueError(f"raster.bop.Renderer needs 0 < near < far; got {near!r}, {far!r}")
        self.width, self.height, self.near, self.far = int(width), int(height), float(near), float(far)
        self._engine = Engine(self.width, self.height)
        self._models = {}

    def add_object(self, obj_id, model_path, **kwargs):
        """Load the model of `obj_id` (a BOP model PLY, in mm) to render it later.

        Parameters
        ----------
        obj_id : int
            The object's id, as scene_gt.json gives it.
        model_path : str or os.PathLike
            Its model file.
        **kwargs
            bop_toolkit's backends' own options (surf_color and the like); ignored.
        """
        from .model.asset import load_mesh

        self._models[obj_id] = load_mesh(model_path)

    def remove_object(self, obj_id):
        """Forget the model of `obj_id`.

        Parameters
        ----------
        obj_id : int
            An id given to add_object.
        """
        self._models.pop(obj_id, None)

    def render_object(self, obj_id, R, t, fx, fy, cx, cy):
        """The model of `obj_id` at pose (R, t) seen through the intrinsics (see the module docstring).

        Parameters
        ----------
        obj_id : int
            An id given to add_object.
        R : array_like
            (3, 3) model-to-camera rotation, OpenCV axes.
        t : array_like
            (3,) or (3, 1) model-to-camera translation, in the model's units (mm).
        fx, fy, cx, cy : float
            The intrinsics in pixels, OpenCV's convention.

        Returns
        -------
        dict
            ``"rgb"`` (H, W, 3) uint8 and ``"depth"`` (H, W) float32 (mm along the camera's z axis, 0 where
            nothing is seen), as the renderer's mode asks for.

        Raises
        ------
        RasterValueError
            An obj_id never added, a pose or intrinsics of the wrong shape.
        """
        from .model.camera import Camera
        from .model.light import Light
        from .model.material import Material
        from .model.scene import Scene

        if obj_id not in self._models:
            raise RasterValueError(f"raster.bop.Renderer.render_object: object {obj_id!r} was not added "
                                   f"(add_object first); added: {sorted(self._models)}")
        rotation = np.asarray(R, dtype=np.float64)
        translation = np.asarray(t, dtype=np.float64).reshape(-1)
        if rotation.shape != (3, 3) or translation.shape != (3,):
            raise RasterTypeError(f"raster.bop.Renderer.render_object: R must be 3x3 and t 3 numbers; got shapes "
                                  f"{rotation.shape} and {np.shape(t)}")
        camera = Camera.from_intrinsics(float(fx), float(fy), float(cx), float(cy), self.width, self.height,
                                        near=self.near, far=self.far, convention="opencv")  # at the origin
        mesh = self._models[obj_id]
        # grey, or the vertex colours (which multiply k_a and k_d), under a headlight
        material = Material(ambient=(0.3,) * 3, diffuse=(0.7,) * 3, specular=(0.0,) * 3, shading=self.shading,
                            double_sided=True)
        scene = Scene(camera=camera, lights=[Light(position=(0.0, 0.0, 1.0, 0.0), space="camera")],
                      background=self.background)
        world_from_object = np.eye(4)
        world_from_object[:3, :3], world_from_object[:3, 3] = rotation, translation
        scene.add(mesh, material, world_from_object)
        frame = self._engine.render(scene)
        out = {}
        if "rgb" in self.mode:
            out["rgb"] = np.ascontiguousarray(frame.color)
        if "depth" in self.mode:
            out["depth"] = np.where(frame.object_id >= 0, frame.depth, 0.0).astype(np.float32)
        return out
