"""The pixerise peer: a raster.Scene drawn by pixerise, a NumPy + Numba scanline renderer (PyPI `pixerise`).

The contract is bench/peers.py's: `PixerisePeer()` raises PeerUnavailable without pixerise;
`prepare(scene, width, height, samples=1, color_space="linear")` converts the scene once, untimed, or raises
PeerCannotDraw (pixerise has no anti-aliasing: samples must be 1; its colours are never raster's, so the
color_space changes nothing);
`PixeriseScene.render()` is one frame, `Renderer.render(scene, GOURAUD)` (clear + transform, cull, clip
and rasterize every object) and the copy of pixerise's (W, H, 3) canvas into an (H, W, 3) uint8 image;
`object_ids()` is an untimed second pass with every object in its own colour.

What pixerise is given, and what it computes differently from raster:
- Geometry: each object's mesh is one pixerise model, its vertices placed once in pixerise's camera space
  (raster's eye space with z negated: pixerise's camera looks down +z). A pixerise instance takes a
  translation, Euler angles and a scale and its camera a position and Euler angles, which express neither
  a 4x4 world_from_object nor the change of handedness; every frame pixerise still runs its whole vertex
  stage, with identity instance and camera transforms.
- Camera: centred perspective projections only (no orthographic camera, no off-axis frustum); pixerise's
  viewport is the frustum's cross-section at distance 1. It clips at the near plane max(near, 1) and has no
  far plane. Vertices snap to whole pixels, so silhouettes lie up to 2 pixels from raster's and coverage
  agrees only approximately.
- Lighting: one white directional light with a scalar ambient a: colour = k_d (0-255) x (a + (1 - a)
  max(n.l, 0)), truncated to an integer, with a the mean of the scene's summed light ambient. No specular
  term, no light colour, no point light: a scene without a directional light cannot be drawn; point
  lights, further directional lights and the light's colour are left out (said in `notes`). Phong objects
  are lit per vertex like Gouraud ones (pixerise's Gouraud interpolates intensity linearly in screen
  space); flat ones with the face normal. Unlit, normals and depth objects, textures, vertex colours and
  double-sided objects (pixerise always culls back faces) cannot be drawn. The colours are not raster's,
  so only coverage is compared.
- pixerise culls the faces whose normal, cross(v1 - v0, v2 - v0) in its camera space, points towards the
  eye, and lights with that normal: so its vertex normals and its light direction are given negated, and
  the faces raster draws are drawn and lit as raster lights them.
- Threads: pixerise's kernels are serial, one core.
"""

from importlib import metadata

import numpy as np

from raster.pipeline.kernels import KERNELS

from .peer import PeerCannotDraw, PeerUnavailable, casts_shadows, id_colour, object_ids

# raster's eye space (x right, y up, looking down -z) into pixerise's camera space (looking down +z)
PIXERISE_FROM_VIEW = np.diag([1.0, 1.0, -1.0])
DRAWN_KERNELS = (KERNELS["flat"], KERNELS["gouraud"], KERNELS["phong"])


class PixerisePeer:
    """pixerise's renderer; `prepare(scene, width, height)` gives a PixeriseScene to draw."""

    name = "pixerise"
    compares_colour = False
    threads = "1 thread (serial kernels)"

    def __init__(self):
        try:
            from pixerise import pixerise, scene
        except ImportError as exc:
            raise PeerUnavailable("pixerise is not installed (pip install -e '.[peers]')" if exc.name == "pixerise"
                                  else f"pixerise does not import: {exc}") from None
        self._pixerise, self._scene = pixerise, scene
        self.version = f"pixerise {metadata.version('pixerise')}, numba {metadata.version('numba')}"

    def prepare(self, scene, width, height, samples=1, color_space="linear"):
        if samples != 1:
            raise PeerCannotDraw(f"pixerise has no anti-aliasing (one sample per pixel); samples={samples} asked")
        if casts_shadows(scene):
            raise PeerCannotDraw("pixerise has no shadows")
        return PixeriseScene(self._pixerise, self._scene, scene, width, height)


def _viewport(camera, width, height):
    """pixerise's viewport (width, height at distance 1) for a raster camera, or PeerCannotDraw."""
    if camera.projection != "perspective":
        raise PeerCannotDraw(f"pixerise has perspective cameras only; this camera is {camera.projection}")
    clip_from_view = camera.clip_from_view(width, height)
    return 2.0 / clip_from_view[0, 0], 2.0 / clip_from_view[1, 1]


def _light(scene):
    """(unit direction to the light in raster's eye space, scalar ambient, notes) for pixerise's one light."""
    lights = scene.lights
    directional = [i for i, light in enumerate(lights) if light.kind == "directional"]
    if not directional:
        raise PeerCannotDraw(f"pixerise has one directional light only; this scene has {len(lights)} point "
                             f"light{'s' * (len(lights) != 1)} and no directional light")
    light = lights[directional[0]]
    position = light.position if light.space == "camera" else scene.camera.view_from_world @ light.position
    direction = position[:3] / np.linalg.norm(position[:3])
    ambient = float(np.clip(np.sum([l.ambient for l in lights], axis=0).mean(), 0.0, 1.0))
    notes = []
    if len(lights) > 1:
        notes.append(f"lit by light {directional[0]} alone (pixerise has one directional light; "
                     f"{len(lights) - 1} other light{'s' * (len(lights) != 2)} left out)")
    if np.any(light.diffuse != 1.0):
        notes.append(f"its light's colour {light.diffuse.tolist()} left out (pixerise's light is white)")
    return direction, ambient, notes


def _check_object(o, item):
    material, mesh = item.material, item.mesh
    kernel = KERNELS[material.shading]
    if kernel not in DRAWN_KERNELS:
        raise PeerCannotDraw(f"object {o} is shaded {material.shading!r}; pixerise shades flat or Gouraud only")
    if material.double_sided:
        raise PeerCannotDraw(f"object {o} is double-sided; pixerise always culls back faces")
    if material.diffuse_texture is not None or mesh.colors is not None:
        raise PeerCannotDraw(f"object {o} is textured or has vertex colours; pixerise has one colour per object")


class PixeriseScene:
    """One scene as pixerise models and instances, drawn on a width x height canvas."""

    def __init__(self, pixerise, pxscene, scene, width, height):
        viewport = _viewport(scene.camera, width, height)
        direction, ambient, notes = _light(scene)
        for o, item in enumerate(scene.objects):
            _check_object(o, item)
        if any(item.material.shading == "phong" for item in scene.objects):
            notes.append("Phong objects lit per vertex (pixerise has flat and Gouraud shading only)")
        if scene.camera.near < 1.0:
            notes.append(f"clipped at distance 1, not at the camera's near plane {scene.camera.near:g} "
                         f"(pixerise's near plane is at least 1)")
        if ambient <= 0.001:
            notes.append("no ambient light: pixerise skips the Gouraud pixels it would draw black, depth and all")
        self.notes = tuple(notes)
        self.width, self.height = width, height
        self._mode = pixerise.ShadingMode.GOURAUD
        view_from_world = scene.camera.view_from_world
        colour_scene, id_scene = pxscene.Scene(), pxscene.Scene()
        for o, item in enumerate(scene.objects):
            view_from_object = view_from_world @ item.transform
            pixerise_from_object = PIXERISE_FROM_VIEW @ view_from_object[:3]
            positions = item.mesh.positions @ pixerise_from_object[:, :3].T + pixerise_from_object[:, 3]
            normals = None
            if item.material.shading != "flat":
                # pixerise lights a vertex with its normal pointing away from the eye, as its face normals do
                normals = item.mesh.normals @ np.linalg.inv(view_from_object[:3, :3]) @ -PIXERISE_FROM_VIEW
                normals /= np.linalg.norm(normals, axis=1, keepdims=True)
            model = pxscene.Model()
            model.add_group(positions, item.mesh.faces, normals)
            for target, colour in ((colour_scene, np.round(255 * item.material.diffuse)),
                                   (id_scene, id_colour(o))):
                target.add_model(f"object {o}", model)
                target.add_instance(f"object {o}", pxscene.Instance(_model=f"object {o}",
                                                                    _color=np.asarray(colour, dtype=np.int32)))
        # pixerise lights with the negated direction, towards the light, negated again for its normals
        light = PIXERISE_FROM_VIEW @ direction
        colour_scene.set_directional_light(pxscene.DirectionalLight(_direction=light, _ambient=ambient))
        # lit at ambient 1 every pixel is its object's id colour exactly (never black, which pixerise would skip)
        id_scene.set_directional_light(pxscene.DirectionalLight(_direction=light, _ambient=1.0))
        self._scenes = colour_scene, id_scene
        self._canvas = pixerise.Canvas((width, height))
        background = tuple(int(c) for c in np.round(255 * scene.background))
        self._renderers = tuple(pixerise.Renderer(self._canvas, pixerise.ViewPort(viewport, scene.camera.near,
                                                                                self._canvas), colour)
                                for colour in (background, (0, 0, 0)))
        self._image = np.empty((height, width, 3), dtype=np.uint8)

    def _draw(self, which):
        self._renderers[which].render(self._scenes[which], self._mode)
        # the canvas is indexed [x, y], row 0 at the top
        np.copyto(self._image, self._canvas.color_buffer.transpose(1, 0, 2))
        return self._image

    def render(self):
        """Draw one frame; returns the colour image (H, W, 3) uint8, row 0 at the top (overwritten by the next call)."""
        return self._draw(0)

    def object_ids(self):
        """Which object each pixel shows, (H, W) int32, -1 for background."""
        return object_ids(self._draw(1))

    def release(self):
        self._scenes = self._renderers = self._canvas = None

