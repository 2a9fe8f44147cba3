"""Frames for the browser: FrameSpec (state.py) -> raster.Frame -> the image shown -> raw, JPEG or PNG bytes.

`FrameRenderer` belongs to one tab and is used from the render thread only: it
keeps that tab's raster.Scene (updated from each FrameSpec, so the scene's packed
geometry is reused while the meshes stay the same) and a Renderer per frame
size and render settings (samples, color_space, alpha: the scene file's, as
`raster render` uses them). `render(spec)` returns a raster.Frame;
`shown(frame, aov, alpha)` the (H, W, 3) uint8 image of an AOV, its row's
`display` (raster/aovs.py), or (H, W, 4) for colour with alpha:

  color      frame.color as raster renders it; with alpha, frame.rgba (what `raster render` writes to a PNG)
  depth      nearest drawn pixel white, farthest 20% grey, linear in eye-space depth; background black
  normals    eye-space normals as 0.5 n + 0.5; background black
  object_id  one colour per object id (hues a golden angle apart); background black

`encoded(frame, aov, alpha, fmt)`: "jpeg" (quality JPEG_QUALITY, colour only) for frames while the
user drags; "raw" once the view is still: the pixels themselves (`still_pixels`: RGBA8, alpha 255
where the image has none, rows top first), exactly what `raster render` writes, with nothing to
encode or decode (the page draws them as ImageData); "png" (zlib level PNG_LEVEL, lossless) for
saved images. At 800x600 (`python -m bench.viewer`, docs/viewer.md's Interactive first) a PNG
takes 12-25 ms to encode, longer than the render, a JPEG 1.2-2 ms, the raw bytes 0.2-0.3 ms; over
the loopback the 1.9 MB of a raw 800x600 frame cost less than either.
"""

import io
from collections import OrderedDict

import numpy as np
from PIL import Image

import raster
from ..aovs import AOVS
from ..pipeline.framebuffer import SHIFTS

JPEG_QUALITY = 90
PNG_LEVEL = 1  # zlib's fastest: still frames are sent over the loopback, where size matters little
RENDERERS_KEPT = 3  # full size and the preview sizes of one tab
# the anti-aliasing sample counts raster.Renderer takes
SAMPLES_AVAILABLE = (1, 2, 4, 8, 16)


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
        return renderer.render(scene, aovs=(spec.aov,))


def with_alpha(aov, alpha):
    """Whether the image shown of `aov` has an alpha channel: colour, rendered with `alpha`."""
    return aov == "color" and bool(alpha)


def shown(frame, aov, alpha=False):
    """The (H, W, 3) uint8 image of `aov`, a name the viewer shows, (H, W, 4) for colour with `alpha` (see
    the module docstring)."""
    if with_alpha(aov, alpha):
        return frame.rgba
    display = AOVS[aov].display if aov in AOVS else None
    if display is None:
        raise ValueError(f"unknown AOV {aov!r}")
    return display(frame)


def still_pixels(frame, aov, alpha=False):
    """The (H, W, 4) RGBA8 pixels of what `shown` shows, alpha 255 where the image has none: a still
    ("raw") frame's."""
    if with_alpha(aov, alpha):
        return frame.rgba
    if aov == "color":
        # the packed colour buffer with its alpha bytes set, as words: a tenth of a strided byte copy
        opaque = np.uint32(255) << np.uint32(SHIFTS[3])
        return (frame.rgba.view(np.uint32) | opaque).view(np.uint8)
    image = shown(frame, aov)
    pixels = np.full(image.shape[:2] + (4,), 255, dtype=np.uint8)
    pixels[..., :3] = image
    return pixels


def encoded(frame, aov, alpha, fmt):
    """The bytes of `fmt` ("raw", "jpeg" or "png", see the module docstring) of what is shown of `frame`."""
    if fmt == "raw":
        return still_pixels(frame, aov, alpha).tobytes()
    buffer = io.BytesIO()
    if fmt == "jpeg":
        if aov == "color":
            # the packed buffer as Pillow's RGBX, its alpha bytes skipped: the same JPEG as of frame.color,
            # without copying the (strided) colour out first, which took three quarters of the time
            height, width = frame.rgba.shape[:2]
            image = Image.frombuffer("RGBX", (width, height), frame.rgba, "raw", "RGBX", 0, 1)
        else:
            image = Image.fromarray(shown(frame, aov))
        image.save(buffer, "JPEG", quality=JPEG_QUALITY)
    else:
        Image.fromarray(shown(frame, aov, alpha)).save(buffer, "PNG", compress_level=PNG_LEVEL)
    return buffer.getvalue()
