"""One browser tab's view of the scene: the camera, materials, meshes, lights and what is shown.

`ViewState(template)` starts from the Template's scene (inputs.py) and changes
only through `apply(message)`, a message checked by protocol.py; it raises
MessageError or a RasterError (from raster's own constructors) and then leaves
the state as it was. Every change bumps `version`. Materials, lights and meshes
are replaced, never changed in place, so `frame_spec()` can hand the render
thread a consistent FrameSpec without copying. The render settings (samples,
color_space, alpha) start as the input's.

The camera is an OrbitCamera: the input's raster.Camera, of any projection
(perspective, with or without a fixed aspect; orthographic; frustum, as
Camera.from_intrinsics makes for pinhole intrinsics; placed by eye, target and
up or by a pose), turned about its target (yaw about its up axis, pitch across
it, kept 1 degree off the poles), zoomed (perspective and frustum: the eye
dollied, near, far and the frustum's near-plane window scaled together, so the
angles and depth precision stay the input's; orthographic: the extents scaled)
and panned in the view plane. At the input's own size and before any move, the
camera is the input's, parameter for parameter, so the frame is `raster
render`'s. For a frame of another aspect the vertical extent stays and the
horizontal one follows the frame: a perspective camera without aspect uses the
frame's width / height; a fixed aspect, an orthographic or a frustum window's
width is scaled by (frame aspect) / (input aspect) about its centre.
"""

import copy
import inspect
import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

import raster

from ..aovs import AOVS as AOV_ROWS
from ..pipeline.light_kinds import KIND_OF_W, KINDS, LIGHT_KIND_TABLE
from .protocol import AOVS, MODELS, MAX_SUBDIVISIONS, SHADINGS, MessageError
from ..model.material import phong_from_pbr

POLE_MARGIN = math.radians(1.0)  # the eye stays this far from the up axis, so up never meets the view direction
ZOOM_RANGE = (1e-3, 1e3)  # the eye distance (or orthographic extent) as a multiple of the input's
MATERIAL_FIELDS = ("ambient", "diffuse", "specular", "shininess", "shading", "model", "double_sided")
PBR_FIELDS = ("base_color", "metallic", "roughness", "emissive", "double_sided")  # a PBRMaterial's, edited
# a Light is remade from its keyword arguments, every one
LIGHT_FIELDS = tuple(inspect.signature(raster.Light).parameters)


def _unit(v):
    return v / np.linalg.norm(v)


def _scaled(low, high, factor):
    """The interval [low, high] scaled by `factor` about its centre; exactly itself for a factor of 1."""
    if factor == 1.0:
        return low, high
    centre, half = (low + high) / 2.0, (high - low) / 2.0
    return centre - half * factor, centre + half * factor


class OrbitCamera:
    """The input's camera, turned, zoomed and panned about its target (see the module docstring).

    camera: the input's raster.Camera; width, height: the size the input is drawn at (its aspect is the
    one the camera's window was made for).
    """

    def __init__(self, camera, width, height):
        self._home = camera
        self._home_size = (int(width), int(height))
        self.reset()

    def reset(self):
        home = self._home
        self.projection = home.projection
        # the input's own vectors (up not normalised): at home the view matrix is the input's, bit for bit
        self.eye, self.target, self.up = home.eye.copy(), home.target.copy(), home.up.copy()
        self.window = dict(home.params)  # the input's parameters: fovy, or left, right, bottom, top
        self.near, self.far = self.window.pop("near"), self.window.pop("far")
        self.aspect = home.aspect
        self.scale = 1.0  # orthographic and frustum: the window as a multiple of the input's
        self._home_distance = self.distance

    @property
    def distance(self):
        return float(np.linalg.norm(self.eye - self.target))

    def camera(self, width, height):
        """The raster.Camera for a width x height frame."""
        home_width, home_height = self._home_size
        same_aspect = width * home_height == height * home_width
        stretch = 1.0 if same_aspect else (width / height) / (home_width / home_height)
        placement = dict(near=self.near, far=self.far, eye=self.eye, target=self.target, up=self.up)
        if self.projection == "perspective":
            aspect = None if self.aspect is None else self.aspect * stretch
            return raster.Camera.perspective(fovy=self.window["fovy"], aspect=aspect, **placement)
        w = self.window
        left, right = _scaled(w["left"], w["right"], self.scale * stretch)
        bottom, top = _scaled(w["bottom"], w["top"], self.scale)
        make = raster.Camera.orthographic if self.projection == "orthographic" else raster.Camera.frustum
        return make(left=left, right=right, bottom=bottom, top=top, **placement)

    def view_from_world(self):
        return self.camera(*self._home_size).view_from_world

    def orbit(self, yaw, pitch):
        if yaw:
            # Camera.orbited's rotation (only eye, target and up matter to it)
            self.eye = raster.Camera.perspective(eye=self.eye, target=self.target, up=self.up).orbited(yaw).eye
        if pitch:
            up = _unit(self.up)
            offset = self.eye - self.target
            distance = np.linalg.norm(offset)
            height = offset @ up
            across = offset - height * up
            if not np.linalg.norm(across) > 1e-12 * distance:
                across = np.cross(up, np.eye(3)[np.argmin(np.abs(up))])
            across = _unit(across)
            polar = math.acos(max(-1.0, min(1.0, height / distance)))
            polar = min(max(polar - math.radians(pitch), POLE_MARGIN), math.pi - POLE_MARGIN)
            self.eye = self.target + distance * (math.cos(polar) * up + math.sin(polar) * across)

    def zoom(self, factor):
        if self.projection == "orthographic":
            self.scale = min(max(self.scale * factor, ZOOM_RANGE[0]), ZOOM_RANGE[1])
            return
        low, high = (self._home_distance * z for z in ZOOM_RANGE)
        factor = min(max(self.distance * factor, low), high) / self.distance
        self.eye = self.target + (self.eye - self.target) * factor
        self.near, self.far = self.near * factor, self.far * factor
        self.scale *= factor  # a frustum's window is on the near plane: it moves, and grows, with it

    def pan(self, x, y):
        """Move eye and target so the scene follows the pointer: x, y in fractions of the view's height."""
        up = _unit(self.up)
        forward = _unit(self.target - self.eye)
        side = _unit(np.cross(forward, up))
        true_up = np.cross(side, forward)
        w = self.window
        if self.projection == "perspective":
            view_height = 2.0 * self.distance * math.tan(math.radians(w["fovy"]) / 2.0)
        elif self.projection == "frustum":  # the window's height at the target's distance
            view_height = self.distance * abs(w["top"] - w["bottom"]) * self.scale / self.near
        else:
            view_height = abs(w["top"] - w["bottom"]) * self.scale
        shift = (-x * side + y * true_up) * view_height
        self.eye, self.target = self.eye + shift, self.target + shift

    def describe(self, width, height):
        """The camera of a width x height frame, as the page and tests read it."""
        camera = self.camera(width, height)
        described = dict(projection=self.projection, eye=self.eye.tolist(), target=self.target.tolist(),
                         up=self.up.tolist(), **camera.params)
        if camera.aspect is not None:
            described["aspect"] = camera.aspect
        return described


@dataclass
class ObjectState:
    source: object  # inputs.MeshSource
    mesh: raster.Mesh
    material: raster.Material
    transform: np.ndarray  # world_from_object
    group: int  # the index of its inputs.ObjectGroup (an asset's parts change their normals together)
    initial: raster.Material  # the input's material (a saved scene writes what changed from it)
    name: str = ""  # the scene object's (an asset part's node name, else its mesh's)
    pbr: object = None  # its PBRMaterial as last edited, while it is drawn by a Material (shading "pbr" restores it)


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
    color_space: str
    alpha: bool
    triangles: int
    input_time: float  # the browser's timestamp of the newest input this frame shows, or None


def material_fields(material):
    """The fields the viewer shows and changes (a texture is kept as it is, never changed). A PBRMaterial
    shows PBR_FIELDS and, as MATERIAL_FIELDS, its nearest Material's (material.phong_from_pbr) with shading
    "pbr": a change of one of those makes the object that Material with the change."""
    if isinstance(material, raster.PBRMaterial):
        fields = {name: getattr(material, name) for name in PBR_FIELDS}
        fields["base_color"] = material.base_color[:3]
        return material_fields(phong_from_pbr(material)) | {"shading": "pbr"} | fields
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
        self.camera = OrbitCamera(scene.camera, template.width, template.height)
        self.background = tuple(scene.background.tolist())
        group_of = {k: g for g, group in enumerate(template.groups) for k in group.objects}
        self.objects = [ObjectState(source, o.mesh, o.material, o.transform, group_of[i], o.material, o.name)
                        for i, (source, o) in enumerate(zip(template.sources, scene.objects))]
        self.lights = [LightState(light) for light in scene.lights]
        self.fixed_size = fixed_size
        self.width, self.height = fixed_size or (template.width, template.height)
        self.aov = "color"
        self.samples_available = tuple(dict.fromkeys((*samples_available, template.samples)))
        self.samples = template.samples
        self.color_space, self.alpha = template.color_space, template.alpha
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
        """Build, off the event loop, the meshes a "mesh" message asks for (apply then finds them built)."""
        if message["type"] == "mesh":
            self._mesh_sources(message)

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
        pbr = target.material if isinstance(target.material, raster.PBRMaterial) else target.pbr
        # the lecture's own fields, which a PBRMaterial has not: a change of one makes the object a Material
        lecture = [name for name in MATERIAL_FIELDS if name in m and name not in ("shading", "double_sided")]
        pbr_changes = {name: m[name] for name in PBR_FIELDS if name in m and name != "double_sided"}
        changes = {name: m[name] for name in MATERIAL_FIELDS if name in m}
        if lecture and pbr_changes:
            raise MessageError(f"material: {lecture[0]} and {next(iter(pbr_changes))} in one message: an object is "
                               f"drawn by the lecture's Material or by a PBRMaterial, not both")
        if m.get("shading") == "pbr":
            if pbr is None:
                raise MessageError(f"material.shading: 'pbr' draws an object's own glTF material; object "
                                   f"{m['object']} has none (its shading is one of {', '.join(SHADINGS[:-1])})")
            if lecture:
                raise MessageError(f"material.{lecture[0]}: a PBR material has no {lecture[0]} (it has "
                                   f"{', '.join(PBR_FIELDS)})")
        drawn_pbr = m.get("shading") == "pbr" or (
            "shading" not in m and isinstance(target.material, raster.PBRMaterial) and not lecture)
        if pbr_changes and not drawn_pbr:
            name = next(iter(pbr_changes))
            raise MessageError(f"material.{name}: object {m['object']} is drawn by the lecture's Material "
                               f"(shading {changes.get('shading', target.material.shading)!r}), which has no "
                               f"{name}" + ("; give shading 'pbr' first" if pbr is not None else ""))
        if drawn_pbr and not pbr_changes and "double_sided" not in changes:
            target.material, target.pbr = pbr, None  # back to it as it was (a material is never changed in place)
            return
        if drawn_pbr:
            changed = copy.copy(pbr)
            if "base_color" in pbr_changes:
                pbr_changes["base_color"] = [*pbr_changes["base_color"], float(pbr.base_color[3])]
            for name, value in (pbr_changes | {k: v for k, v in changes.items() if k == "double_sided"}).items():
                setattr(changed, name, value)
            target.material, target.pbr = changed, None
            return
        if isinstance(target.material, raster.PBRMaterial):
            target.pbr = target.material
            target.material = phong_from_pbr(target.material, **changes)
            return
        target.material = raster.Material(**(material_fields(target.material) | changes),
                                          diffuse_texture=target.material.diffuse_texture)

    def _mesh_sources(self, m):
        """[(object, its new source, its mesh)] for a "mesh" message: the object, or every part of its asset
        (a scene file reads an asset's parts with one normals and crease angle)."""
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
        targets = [o for o in self.objects if o.group == target.group] if source.kind == "asset" else [target]
        rebuilt = []
        for o in targets:
            changed = o.source.changed(**changes)
            rebuilt.append((o, changed, self.template.library.get(changed)))
        return rebuilt

    def _mesh(self, m):
        for target, source, mesh in self._mesh_sources(m):
            target.source, target.mesh = source, mesh

    def _light(self, m):
        index = m["light"]
        if index >= len(self.lights):
            raise MessageError(f"light.light: there is no light {index}; the scene has {len(self.lights)}"
                               + (f" (0 to {len(self.lights) - 1})" if self.lights else ""))
        target = self.lights[index]
        changes = {name: m[name] for name in LIGHT_FIELDS if name in m}
        light = target.light
        if "kind" in changes and "position" not in changes:
            changes["position"] = light.position[:3]  # the same (x, y, z), the new kind's w
        elif "position" in changes and "kind" not in changes and changes["position"][3] != KINDS[light.kind].w:
            changes["kind"] = KIND_OF_W.get(changes["position"][3])  # the lecture's form: its w says the kind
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
        self.aov = AOV_ROWS[m["aov"]].name if "aov" in m else self.aov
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
            color_space=self.color_space, alpha=self.alpha, triangles=self.triangles, input_time=self.input_time)

    def describe(self):
        """The state as the page shows it (a JSON-able "state" message)."""
        objects = []
        for o in self.objects:
            editable = o.source.editable()
            objects.append(dict(
                name=o.name or o.mesh.name or (o.source.name if o.source.kind == "primitive" else "mesh"),
                source=o.source.kind, triangles=len(o.mesh.faces),
                material={k: _plain(v) for k, v in material_fields(o.material).items()},
                shadings=[s for s in SHADINGS if s != "pbr" or isinstance(o.material, raster.PBRMaterial)
                          or o.pbr is not None],
                subdivisions=editable.get("subdivisions"), normals=editable.get("normals"),
                normal_modes=list(o.source.normal_modes()), max_subdivisions=MAX_SUBDIVISIONS))
        lights = [dict(enabled=s.enabled, **{k: _plain(v) for k, v in light_fields(s.light).items()})
                  for s in self.lights]
        return dict(type="state", version=self.version, name=self.template.name, width=self.width, height=self.height,
                    fixed_size=self.fixed_size is not None, triangles=self.triangles,
                    camera=self.camera.describe(self.width, self.height), objects=objects, lights=lights,
                    aov=self.aov, aovs=list(AOVS), samples=self.samples,
                    light_kinds=[dict(name=kind.name, w=kind.w) for kind in LIGHT_KIND_TABLE],
                    samples_available=list(self.samples_available), shadings=list(SHADINGS), models=list(MODELS),
                    savable=all(o.source.kind != "python" for o in self.objects))
