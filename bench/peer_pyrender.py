"""The pyrender peer: a raster.Scene drawn by pyrender's OffscreenRenderer on Mesa's llvmpipe through EGL.

The contract is bench/peers.py's: `PyrenderPeer()` raises PeerUnavailable without pyrender or an EGL
llvmpipe context; `prepare(scene, width, height, samples=1, color_space="linear")` builds a pyrender.Scene
once, untimed, or raises PeerCannotDraw (pyrender always draws 4x multisampled and gamma-encoded: a scene
asking for samples=1 is drawn 4x all the same, one asking for 2, 8 or 16 is refused, and since its colours
are never raster's the color_space changes nothing); `PyrenderScene.render()` is one frame as a pyrender
user has it, `OffscreenRenderer.render(scene)`: upload check, clear, draw into pyrender's 4x multisampled
framebuffer, resolve, and read back colour and depth into numpy (pyrender always returns both, the depth
converted to linear units in numpy); `object_ids()` is an untimed pass of pyrender's segmentation mode (RenderFlags.SEG,
one colour per node, multisampling off).

pyrender pins PyOpenGL 3.1.0, which moderngl does not use, so the two peers share one environment and one
process. They share Mesa's EGL display too: pyrender's `OffscreenRenderer.delete()` terminates it, which
would take the llvmpipe peer's context with it, so this module keeps one renderer for the life of the
process, however many PyrenderPeers are made, and resizes it per scene; each side makes its own context
current before it draws.

What pyrender is given, and what it computes differently from raster:
- Geometry: each object's mesh as one pyrender primitive placed by the object's transform; a flat object's
  faces get vertices of their own carrying the face normal. Cameras: perspective only (pyrender's
  PerspectiveCamera at the camera's pose, fovy, near, far and aspect).
- Shading: pyrender's metallic-roughness PBR (Cook-Torrance: GGX, Smith, Schlick), lit per fragment for
  every object whatever its `shading` (flat objects with the face normal), then gamma 1/2.2, with 4x
  multisampling. A material becomes base colour k_d, metallic 0 and roughness (2 / (shininess + 2))^(1/4)
  (the GGX width that matches a Blinn-Phong exponent); its k_a and k_s have no counterpart (pyrender's
  ambient term is base colour x the scene's ambient light, here the lights' summed ambient).
- Lights (at most 4 of each kind): a directional light keeps its direction, a point light its position,
  both with colour L_d and intensity pi (so that the Lambert term k_d L_d n.l / pi is raster's); pyrender
  attenuates point lights by 1 / d^2, so the intensity is scaled to give raster's attenuation at the
  distance from the light to the centre of the objects. L_a goes into the ambient light, L_s has no
  counterpart. The colours are not raster's, so only coverage is compared.
- Unlit, normals and depth objects, textures and vertex colours cannot be drawn; the segmentation pass
  culls back faces of double-sided objects too, so a double-sided object cannot be checked and is refused.
"""

import functools
import math
import os
from importlib import metadata

import numpy as np

from raster.pipeline.kernels import KERNELS

from .peer import PeerCannotDraw, PeerUnavailable, casts_shadows, id_colour, object_ids

MAX_LIGHTS = 4  # of each kind: pyrender's MAX_N_LIGHTS
PYRENDER_SAMPLES = 4  # the multisampling of pyrender's OffscreenRenderer, always on
LIT_KERNELS = (KERNELS["flat"], KERNELS["gouraud"], KERNELS["phong"])


@functools.lru_cache(maxsize=None)
def _offscreen_renderer():
    """pyrender's OffscreenRenderer, with the GL renderer and version it draws with: one for the process,
    whatever the number of PyrenderPeers. Deleting one, as collecting it does, terminates the EGL display
    that every context in the process shares, and the llvmpipe peer's context then draws garbage without
    an error."""
    import pyrender
    from OpenGL import GL

    renderer = pyrender.OffscreenRenderer(1, 1)
    return renderer, GL.glGetString(GL.GL_RENDERER).decode(), GL.glGetString(GL.GL_VERSION).decode()


class PyrenderPeer:
    """pyrender's offscreen renderer on llvmpipe; `prepare(scene, width, height)` gives a PyrenderScene."""

    name = "pyrender"
    compares_colour = False

    def __init__(self):
        # before OpenGL is first imported: PyOpenGL picks its platform then, llvmpipe reads these at load
        os.environ["PYOPENGL_PLATFORM"] = "egl"
        os.environ["LIBGL_ALWAYS_SOFTWARE"] = "1"
        os.environ["LP_NUM_THREADS"] = "2"
        try:
            import pyrender
        except ImportError as exc:
            raise PeerUnavailable("pyrender is not installed (pip install -e '.[peers]')" if exc.name == "pyrender"
                                  else f"pyrender does not import: {exc}") from None
        except Exception as exc:  # PyOpenGL reports a missing libEGL at import, in several ways
            raise PeerUnavailable(f"pyrender does not import: {exc}") from None
        self.pyrender = pyrender
        try:
            self._renderer, renderer, version = _offscreen_renderer()
        except Exception as exc:
            raise PeerUnavailable(f"pyrender has no EGL context: {exc}") from None
        if "llvmpipe" not in renderer:
            raise PeerUnavailable(f"EGL gave pyrender {renderer!r}, not Mesa's llvmpipe")
        self.version = (f"pyrender {metadata.version('pyrender')}, PyOpenGL {metadata.version('PyOpenGL')}, "
                        f"{renderer}, OpenGL {version}")
        self.threads = f"LP_NUM_THREADS={os.environ['LP_NUM_THREADS']}"

    def prepare(self, scene, width, height, samples=1, color_space="linear"):
        if samples not in (1, PYRENDER_SAMPLES):
            raise PeerCannotDraw(f"pyrender always multisamples {PYRENDER_SAMPLES}x; samples={samples} asked")
        if casts_shadows(scene):
            # its directional and spot shadows are not raster's fit, cube maps and filter
            raise PeerCannotDraw("its lights cast shadows: pyrender's are not raster's maps and filter")
        return PyrenderScene(self, scene, width, height)


def _check(scene):
    if scene.camera.projection != "perspective":
        raise PeerCannotDraw(f"the pyrender peer takes perspective cameras only; this one is {scene.camera.projection}")
    for kind in ("directional", "point"):
        count = sum(light.kind == kind for light in scene.lights)
        if count > MAX_LIGHTS:
            raise PeerCannotDraw(f"pyrender draws at most {MAX_LIGHTS} {kind} lights; this scene has {count}")
    for o, item in enumerate(scene.objects):
        if KERNELS[item.material.shading] not in LIT_KERNELS:
            raise PeerCannotDraw(f"object {o} is shaded {item.material.shading!r}; pyrender lights every object")
        if item.material.diffuse_texture is not None or item.mesh.colors is not None:
            raise PeerCannotDraw(f"object {o} is textured or has vertex colours, which the pyrender peer "
                                 f"does not pass on")
        if item.material.double_sided:
            raise PeerCannotDraw(f"object {o} is double-sided, which pyrender's segmentation pass culls")


def _primitive(pyrender, item):
    mesh, material = item.mesh, item.material
    if material.shading == "flat":
        corners = mesh.positions[mesh.faces]
        positions = corners.reshape(-1, 3)
        normals = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
        normals = np.repeat(normals / np.linalg.norm(normals, axis=1, keepdims=True), 3, axis=0)
        faces = np.arange(len(positions)).reshape(-1, 3)
    else:
        positions, normals, faces = mesh.positions, mesh.normals, mesh.faces
    pbr = pyrender.MetallicRoughnessMaterial(baseColorFactor=(*material.diffuse, 1.0), metallicFactor=0.0,
                                             roughnessFactor=(2.0 / (material.shininess + 2.0)) ** 0.25)
    return pyrender.Primitive(positions=positions.astype(np.float32), normals=normals.astype(np.float32),
                              indices=faces.astype(np.uint32), material=pbr)


def _lights(pyrender, scene):
    """(pyrender light, pose) for each of the scene's lights."""
    world_from_camera = scene.camera.world_from_camera
    centre = np.mean([item.transform[:3, 3] for item in scene.objects], axis=0) if scene.objects else np.zeros(3)
    lights = []
    for light in scene.lights:
        position = world_from_camera @ light.position if light.space == "camera" else light.position
        pose = np.eye(4)
        if light.kind == "directional":
            # a pyrender directional light shines down its node's -z
            z = position[:3] / np.linalg.norm(position[:3])
            helper = np.array([0.0, 1.0, 0.0]) if abs(z[1]) < 0.9 else np.array([1.0, 0.0, 0.0])
            x = np.cross(helper, z)
            x /= np.linalg.norm(x)
            pose[:3, :3] = np.column_stack([x, np.cross(z, x), z])
            lights.append((pyrender.DirectionalLight(color=light.diffuse, intensity=math.pi), pose))
        else:
            pose[:3, 3] = position[:3]
            d = float(np.linalg.norm(position[:3] - centre))
            a, b, c = light.attenuation
            falloff = min(1.0, 1.0 / (a + b * d + c * d * d))
            lights.append((pyrender.PointLight(color=light.diffuse, intensity=math.pi * max(d * d, 1e-12) * falloff),
                           pose))
    return lights


class PyrenderScene:
    """One scene as a pyrender.Scene, drawn by the peer's renderer at width x height."""

    def __init__(self, peer, scene, width, height):
        _check(scene)
        pyrender = peer.pyrender
        self.notes = ()
        self.width, self.height = width, height
        ambient = np.sum([light.ambient for light in scene.lights], axis=0) if scene.lights else np.zeros(3)
        self._scene = pyrender.Scene(bg_color=(*scene.background, 1.0), ambient_light=ambient)
        self._ids = {}
        for o, item in enumerate(scene.objects):
            node = self._scene.add(pyrender.Mesh([_primitive(pyrender, item)]), pose=item.transform)
            self._ids[node] = id_colour(o)
        camera = scene.camera
        self._scene.add(pyrender.PerspectiveCamera(yfov=math.radians(camera.params["fovy"]), znear=camera.near,
                                                   zfar=camera.far, aspectRatio=camera.aspect),
                        pose=camera.world_from_camera)
        for light, pose in _lights(pyrender, scene):
            self._scene.add(light, pose=pose)
        self._renderer = peer._renderer
        self._seg = pyrender.RenderFlags.SEG

    def _resize(self):
        self._renderer.viewport_width, self._renderer.viewport_height = self.width, self.height

    def render(self):
        """Draw one frame; returns the colour image (H, W, 3) uint8, row 0 at the top."""
        self._resize()
        colour, _ = self._renderer.render(self._scene)
        return colour

    def object_ids(self):
        """Which object each pixel shows, (H, W) int32, -1 for background."""
        self._resize()
        colour, _ = self._renderer.render(self._scene, flags=self._seg, seg_node_map=self._ids)
        return object_ids(colour)

    def release(self):
        """Drop the scene: pyrender frees its buffers when the renderer next draws another scene."""
        self._scene = self._ids = None
