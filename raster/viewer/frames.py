"""Frames for the browser: FrameSpec (state.py) -> raster.Frame -> the image shown -> JPEG or PNG bytes.

`FrameRenderer` belongs to one tab and is used from the render thread only: it
keeps that tab's raster.Scene (updated from each FrameSpec, so the scene's packed
geometry is reused while the meshes stay the same) and a Renderer per frame
size and render settings (samples, color_space, alpha: the scene file's, as
`raster render` uses them). `render(spec)` returns a raster.Frame;
`shown(frame, aov, alpha)` the (H, W, 3) uint8 image of an AOV, (H, W, 4) for
colour with alpha:

  color    frame.color as raster renders it; with alpha, frame.rgba (what `raster render` writes to a PNG)
  depth    nearest drawn pixel white, farthest 20% grey, linear in eye-space depth; background black
  normals  eye-space normals as 0.5 n + 0.5; background black
  ids      one colour per object id (hues a golden angle apart); background black

`encode(image, fmt)`: "jpeg" (quality JPEG_QUALITY, colour only) for frames while the user
drags, "png" (zlib level PNG_LEVEL, lossless) once the view is still and for
saved images. At 800x600 JPEG costs a fraction of PNG's encoding time (docs/viewer.md,
Interactive first: `python -m bench.viewer`).
"""

import io
from collections import OrderedDict

import numpy as np
from PIL import Image

import raster

JPEG_QUALITY = 90
PNG_LEVEL = 1  # zlib's fastest: still frames are sent over the loopback, where size matters little
RENDERERS_KEPT = 3  # full size and the preview sizes of one tab
# the anti-aliasing sample counts raster.Renderer takes
SAMPLES_AVAILABLE = (1, 2, 4, 8, 16)
FARTHEST_GREY = 0.2


class FrameRenderer:
    """One tab's Scene and Renderers (render thread only)."""

    def __init__(self):
        self._scene = None
        self._renderers = OrderedDict()

    def scene(self, spec):
        """The tab's raster.Scene, set to `spec` (objects are rebuilt only if their number changes)."""
        if self._scene is None or len(self._scene.objects) != len(spec.meshes):
            self._scene = raster.Scene(camera=spec.camera)
            for mesh, material, transform in zip(spec.meshes, spec.materials, spec.transforms):
                self._scene.add(mesh, material, transform)
        scene = self._scene
        scene.camera, scene.lights, scene.background = spec.camera, spec.lights, spec.background
        for placed, mesh, material, transform in zip(scene.objects, spec.meshes, spec.materials, spec.transforms):
            if placed.mesh is not mesh:
                placed.mesh = mesh
            placed.material = material
            if placed.transform is not transform:
                placed.transform = transform
        return scene

    def renderer(self, width, height, samples=1, color_space="linear", alpha=False):
        key = (width, height, samples, color_space, alpha)
        if key not in self._renderers:
            self._renderers[key] = raster.Renderer(width, height, samples=samples, color_space=color_space,
                                                   alpha=alpha)
            while len(self._renderers) > RENDERERS_KEPT:
                self._renderers.popitem(last=False)
        self._renderers.move_to_end(key)
        return self._renderers[key]

    def render(self, spec):
        scene = self.scene(spec)
        renderer = self.renderer(spec.width, spec.height, spec.samples, spec.color_space, spec.alpha)
        return renderer.render(scene, normals=spec.aov == "normals")


def _id_colours(count):
    hue = (np.arange(count) * 0.61803398875) % 1.0
    # HSV to RGB with saturation 0.65 and value 0.95, vectorised
    sector = hue * 6.0
    channels = np.clip(np.abs((sector[:, None] + (0.0, 4.0, 2.0)) % 6.0 - 3.0) - 1.0, 0.0, 1.0)
    return np.round(255 * 0.95 * (1.0 - 0.65 + 0.65 * channels)).astype(np.uint8)


def shown(frame, aov, alpha=False):
    """The (H, W, 3) uint8 image of `aov`, (H, W, 4) for colour with `alpha` (see the module docstring)."""
    if aov == "color":
        return frame.rgba if alpha else frame.color
    drawn = frame.object_id >= 0
    image = np.zeros(frame.color.shape, dtype=np.uint8)
    if aov == "depth":
        depth = frame.depth[drawn]
        if depth.size:
            near, far = float(depth.min()), float(depth.max())
            scale = (1.0 - FARTHEST_GREY) / (far - near) if far > near else 0.0
            image[drawn] = np.round(255 * (1.0 - (depth - near) * scale)).astype(np.uint8)[:, None]
    elif aov == "normals":
        image[drawn] = np.round(255 * np.clip(0.5 * frame.normals[drawn] + 0.5, 0.0, 1.0)).astype(np.uint8)
    elif aov == "ids":
        ids = frame.object_id[drawn]
        if ids.size:
            image[drawn] = _id_colours(int(ids.max()) + 1)[ids]
    else:
        raise ValueError(f"unknown AOV {aov!r}")
    return image


def encode(image, fmt):
    """`image` as JPEG or PNG bytes."""
    buffer = io.BytesIO()
    if fmt == "jpeg":
        Image.fromarray(np.ascontiguousarray(image[..., :3])).save(buffer, "JPEG", quality=JPEG_QUALITY)
    else:
        Image.fromarray(image).save(buffer, "PNG", compress_level=PNG_LEVEL)
    return buffer.getvalue()
