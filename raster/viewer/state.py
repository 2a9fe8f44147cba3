"""One browser tab's view of the scene: the camera, materials, meshes, lights and what is shown.

`ViewState(template)` starts from the Template's scene (inputs.py) and changes
only through `apply(message)`, a message checked by protocol.py; it raises
MessageError or a RasterError (from raster's own constructors) and then leaves
the state as it was. Every change bumps `version`. Materials, lights and meshes
are replaced, never changed in place, so `frame_spec()` can hand the render
thread a consistent FrameSpec without copying.

The camera is an OrbitCamera: the input's raster.Camera turned about its target
(yaw about its up axis, pitch across it, kept 1 degree off the poles), dollied
(perspective: eye distance, near and far scaled together, so the depth
precision stays the input's; orthographic: the extents scaled) and panned in the
view plane. The aspect follows the frame: perspective cameras use the frame's
width / height, orthographic ones keep their vertical extent and widen or narrow
the horizontal one about its centre.
"""

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

import raster

from .protocol import AOVS, MODELS, MAX_SUBDIVISIONS, SHADINGS, MessageError

POLE_MARGIN = math.radians(1.0)  # the eye stays this far from the up axis, so up never meets the view direction
ZOOM_RANGE = (1e-3, 1e3)  # the eye distance (or orthographic extent) as a multiple of the input's
MATERIAL_FIELDS = ("ambient", "diffuse", "specular", "shininess", "shading", "model", "double_sided")
LIGHT_FIELDS = ("position", "ambient", "diffuse", "specular", "attenuation", "space", "shadows", "shadow_resolution",
                "shadow_softness")


def _unit(v):
    return v / np.linalg.norm(v)


class OrbitCamera:
    """The input's camera, turned, dollied and panned about its target (see the module docstring)."""

    def __init__(self, camera):
        self._home = camera
        self.reset()

    def reset(self):
        home = self._home
        self.projection = home.projection
        self.eye, self.target, self.up = home.eye.copy(), home.target.copy(), _unit(home.up)
        p = home.params
        self.near, self.far = p["near"], p["far"]
        if self.projection == "perspective":
            self.fovy = p["fovy"]
        else:
            self.centre = ((p["left"] + p["right"]) / 2.0, (p["bottom"] + p["top"]) / 2.0)
            self.half_height = (p["top"] - p["bottom"]) / 2.0
            self.x_sign = 1.0 if p["right"] > p["left"] else -1.0  # a mirrored input stays mirrored
        self._home_distance = self.distance
        self._home_half_height = getattr(self, "half_height", None)

    @property
    def distance(self):
        return float(np.linalg.norm(self.eye - self.target))

    def camera(self, width, height):
        """The raster.Camera for a width x height frame."""
        placement = dict(eye=self.eye, target=self.target, up=self.up)
        if self.projection == "perspective":
            return raster.Camera.perspective(fovy=self.fovy, near=self.near, far=self.far, **placement)
        half_width = abs(self.half_height) * width / height * self.x_sign
        (cx, cy), hh = self.centre, self.half_height
        return raster.Camera.orthographic(left=cx - half_width, right=cx + half_width, bottom=cy - hh, top=cy + hh,
                                          near=self.near, far=self.far, **placement)

    def view_from_world(self):
        return self.camera(1, 1).view_from_world

    def orbit(self, yaw, pitch):
        if yaw:
            self.eye = self.camera(1, 1).orbited(yaw).eye
        if pitch:
            offset = self.eye - self.target
            distance = np.linalg.norm(offset)
            height = offset @ self.up
            across = offset - height * self.up
            if not np.linalg.norm(across) > 1e-12 * distance:
                across = np.cross(self.up, np.eye(3)[np.argmin(np.abs(self.up))])
            across = _unit(across)
            polar = math.acos(max(-1.0, min(1.0, height / distance)))
            polar = min(max(polar - math.radians(pitch), POLE_MARGIN), math.pi - POLE_MARGIN)
            self.eye = self.target + distance * (math.cos(polar) * self.up + math.sin(polar) * across)

    def zoom(self, factor):
        if self.projection == "perspective":
            low, high = (self._home_distance * z for z in ZOOM_RANGE)
            factor = min(max(self.distance * factor, low), high) / self.distance
            self.eye = self.target + (self.eye - self.target) * factor
            self.near, self.far = self.near * factor, self.far * factor
        else:
            low, high = (abs(self._home_half_height) * z for z in ZOOM_RANGE)
            self.half_height = math.copysign(min(max(abs(self.half_height) * factor, low), high), self.half_height)

    def pan(self, x, y):
        """Move eye and target so the scene follows the pointer: x, y in fractions of the view's height."""
        forward = _unit(self.target - self.eye)
        side = _unit(np.cross(forward, self.up))
        true_up = np.cross(side, forward)
        if self.projection == "perspective":
            view_height = 2.0 * self.distance * math.tan(math.radians(self.fovy) / 2.0)
        else:
            view_height = 2.0 * abs(self.half_height)
        shift = (-x * side + y * true_up) * view_height
        self.eye, self.target = self.eye + shift, self.target + shift

    def describe(self):
        described = dict(projection=self.projection, eye=self.eye.tolist(), target=self.target.tolist(),
                         up=self.up.tolist(), near=self.near, far=self.far)
        if self.projection == "perspective":
            described["fovy"] = self.fovy
        else:
            described.update(centre=list(self.centre), half_height=self.half_height)
        return described


@dataclass
class ObjectState:
    source: object  # inputs.MeshSource
    mesh: raster.Mesh
    material: raster.Material
    transform: np.ndarray  # world_from_object


@dataclass
class LightState:
    light: raster.Light
    enabled: bool = True


class FrameSpec(NamedTuple):
    """Everything one frame needs, consistent and never changed after it is made (the render thread's input)."""
    camera: raster.Camera
    lights: tuple
    meshes: tuple
    materials: tuple
    transforms: tuple
    background: tuple
    width: int
    height: int
    aov: str
    samples: int
    triangles: int
    input_time: float  # the browser's timestamp of the newest input this frame shows, or None


def material_fields(material):
    return {name: getattr(material, name) for name in MATERIAL_FIELDS}


def light_fields(light):
    return {name: getattr(light, name) for name in LIGHT_FIELDS}


def _plain(value):
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    return value


class ViewState:
    """One tab's view (see the module docstring)."""

    def __init__(self, template, fixed_size=None, samples_available=(1,)):
        scene = template.scene
        self.template = template
        self.camera = OrbitCamera(scene.camera)
        self.background = tuple(scene.background.tolist())
        self.objects = [ObjectState(source, o.mesh, o.material, o.transform)
                        for source, o in zip(template.sources, scene.objects)]
        self.lights = [LightState(light) for light in scene.lights]
        self.fixed_size = fixed_size
        self.width, self.height = fixed_size or (template.width, template.height)
        self.aov = "color"
        self.samples = 1
        self.samples_available = tuple(samples_available)
        self.version = 0
        self.input_time = None
        self._handlers = {"resize": self._resize, "orbit": self._orbit, "pan": self._pan, "zoom": self._zoom,
                          "reset": self._reset, "material": self._material, "mesh": self._mesh,
                          "light": self._light, "display": self._display}

    # ---------------------------------------------------------------- changes

    def apply(self, message):
        """Carry out a checked message (protocol.parse); nothing changes if it raises."""
        self._handlers[message["type"]](message)
        self.version += 1
        if message["t"] is not None:
            self.input_time = message["t"]

    def prepare(self, message):
        """Build, off the event loop, the mesh a "mesh" message asks for (apply then finds it built)."""
        self._mesh_source(message)

    def _resize(self, m):
        if self.fixed_size is None:
            self.width, self.height = m["width"], m["height"]

    def _orbit(self, m):
        self.camera.orbit(m.get("yaw", 0.0), m.get("pitch", 0.0))

    def _pan(self, m):
        self.camera.pan(m.get("x", 0.0), m.get("y", 0.0))

    def _zoom(self, m):
        self.camera.zoom(m["factor"])

    def _reset(self, m):
        self.camera.reset()

    def _object(self, m):
        index = m["object"]
        if index >= len(self.objects):
            raise MessageError(f"{m['type']}.object: there is no object {index}; the scene has "
                               f"{len(self.objects)} (0 to {len(self.objects) - 1})")
        return self.objects[index]

    def _material(self, m):
        target = self._object(m)
        changes = {name: m[name] for name in MATERIAL_FIELDS if name in m}
        target.material = raster.Material(**(material_fields(target.material) | changes))

    def _mesh_source(self, m):
        target = self._object(m)
        source = target.source
        editable = source.editable()
        changes = {}
        if "subdivisions" in m:
            if "subdivisions" not in editable:
                raise MessageError(f"mesh.subdivisions: object {m['object']} ({source.kind} {source.name!r}) "
                                   "has no subdivision level")
            changes["subdivisions"] = m["subdivisions"]
        if "normals" in m:
            modes = source.normal_modes()
            if m["normals"] not in modes:
                raise MessageError(f"mesh.normals: object {m['object']} can have normals "
                                   f"{', '.join(map(repr, modes)) or '(none: it cannot be rebuilt)'}; "
                                   f"got {m['normals']!r}")
            changes["normals"] = m["normals"]
        source = source.changed(**changes)
        return target, source, self.template.library.get(source)

    def _mesh(self, m):
        target, source, mesh = self._mesh_source(m)
        target.source, target.mesh = source, mesh

    def _light(self, m):
        index = m["light"]
        if index >= len(self.lights):
            raise MessageError(f"light.light: there is no light {index}; the scene has {len(self.lights)}"
                               + (f" (0 to {len(self.lights) - 1})" if self.lights else ""))
        target = self.lights[index]
        changes = {name: m[name] for name in LIGHT_FIELDS if name in m}
        light = target.light
        if "space" in m and m["space"] != light.space and "position" not in m:
            # The light stays where it is now; from here on it moves with the camera, or stays in the world.
            view_from_world = self.camera.view_from_world()
            matrix = view_from_world if m["space"] == "camera" else np.linalg.inv(view_from_world)
            position = matrix @ light.position
            position[3] = light.position[3]
            changes["position"] = position
        target.light = raster.Light(**(light_fields(light) | changes))
        if "enabled" in m:
            target.enabled = m["enabled"]

    def _display(self, m):
        if "samples" in m and m["samples"] not in self.samples_available:
            raise MessageError(f"display.samples: {m['samples']} is not available; this renderer offers "
                               f"{', '.join(map(str, self.samples_available))}")
        self.aov = m.get("aov", self.aov)
        self.samples = m.get("samples", self.samples)

    # ---------------------------------------------------------------- reading

    @property
    def triangles(self):
        return sum(len(o.mesh.faces) for o in self.objects)

    def frame_spec(self, scale=1.0):
        """The FrameSpec of the view now, at `scale` times the full size."""
        width, height = max(1, round(self.width * scale)), max(1, round(self.height * scale))
        return FrameSpec(
            camera=self.camera.camera(width, height),
            lights=tuple(state.light for state in self.lights if state.enabled),
            meshes=tuple(o.mesh for o in self.objects),
            materials=tuple(o.material for o in self.objects),
            transforms=tuple(o.transform for o in self.objects),
            background=self.background, width=width, height=height, aov=self.aov, samples=self.samples,
            triangles=self.triangles, input_time=self.input_time)

    def describe(self):
        """The state as the page shows it (a JSON-able "state" message)."""
        objects = []
        for o in self.objects:
            editable = o.source.editable()
            objects.append(dict(
                name=o.mesh.name or (o.source.name if o.source.kind == "primitive" else "mesh"),
                source=o.source.kind, triangles=len(o.mesh.faces),
                material={k: _plain(v) for k, v in material_fields(o.material).items()},
                subdivisions=editable.get("subdivisions"), normals=editable.get("normals"),
                normal_modes=list(o.source.normal_modes()), max_subdivisions=MAX_SUBDIVISIONS))
        lights = [dict(enabled=s.enabled, **{k: _plain(v) for k, v in light_fields(s.light).items()})
                  for s in self.lights]
        return dict(type="state", version=self.version, name=self.template.name, width=self.width, height=self.height,
                    fixed_size=self.fixed_size is not None, triangles=self.triangles,
                    camera=self.camera.describe(), objects=objects, lights=lights,
                    aov=self.aov, aovs=list(AOVS), samples=self.samples,
                    samples_available=list(self.samples_available), shadings=list(SHADINGS), models=list(MODELS),
                    savable=all(o.source.kind != "python" for o in self.objects))
