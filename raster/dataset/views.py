"""Views: the camera, lights and materials of each image, drawn from the seed.

Every random number of an image comes from its own generator, seeded by (the dataset's seed, the input's
key, the view, what is drawn), so an image is the same whichever worker renders it, in whatever chunk and
order, and a rerun redraws nothing differently.

  camera(recipe, key, view, points)       -> Camera, perspective, fitted to `points` (the input's world-space
                                             vertices) as [views] says
  lights(recipe, key, view)               -> [Light] of [lighting], or None for the input's own
  materials(recipe, key, view, base)      -> [Material] of [materials] over the objects' `base` materials

Angles: azimuth 0 looks at the input from +z (its front), growing towards +x; elevation above the x-z
plane, +y up. A camera's up is the direction of growing elevation, so views straight from above or below
are as well defined as any other. With [dataset] up = "z" (framing.world_from_y_up) the same views are
turned so that +z is up: azimuth 0 then looks from -y, elevation is above the x-y plane.
"""

import hashlib
import math

import numpy as np

from ..model.camera import Camera
from ..model.framing import world_from_y_up
from ..model.light import Light
from ..model.material import Material, PBRMaterial, phong_from_pbr

STREAMS = {"view": 0, "lighting": 1, "materials": 2}
WHOLE_INPUT = 2 ** 32  # the "view" a per-input draw is made for
# The fill light of `raster render`'s mesh scenes, camera space
FILL_DIRECTION = (0.5, -0.2, 1.0)
KEY_SPECULAR = 0.7  # the key light's specular, relative to its diffuse intensity
NEAR_MARGIN, FAR_MARGIN = 0.9, 1.1  # near and far around the bounding sphere, as Camera.framing
MAX_DEPTH_RATIO = 1e4  # far / near when the eye is inside the bounding sphere


def generator(seed, key, view, stream):
    """The random generator of one draw: numpy's PCG64 seeded by (seed, key, view, stream)."""
    digest = hashlib.sha256(key.encode("utf-8")).digest()
    words = [int.from_bytes(digest[i:i + 4], "little") for i in (0, 4)]
    sequence = np.random.SeedSequence(seed, spawn_key=(*words, STREAMS[stream], view))
    return np.random.Generator(np.random.PCG64(sequence))


def direction(azimuth, elevation):
    """(toward the eye, up) for a camera at `azimuth`, `elevation` degrees, as unit vectors."""
    a, e = math.radians(azimuth), math.radians(elevation)
    toward = np.array([math.cos(e) * math.sin(a), math.sin(e), math.cos(e) * math.cos(a)])
    up = np.array([-math.sin(e) * math.sin(a), math.cos(e), -math.sin(e) * math.cos(a)])
    return toward, up


def angles(views, seed, key, view):
    """(azimuth, elevation) in degrees of an orbit or random view."""
    if views.kind == "orbit":
        per_ring = views.count // len(views.elevations)
        return 360.0 * (view % per_ring) / per_ring, views.elevations[view // per_ring]
    rng = generator(seed, key, view, "view")
    low, high = (math.sin(math.radians(e)) for e in views.elevations)
    z, azimuth = rng.uniform(0.0, 1.0, size=2)
    # uniform on the sphere's band: the height (sin elevation) is uniform
    return 360.0 * azimuth, math.degrees(math.asin(min(1.0, max(-1.0, low + (high - low) * z))))


def sphere(points):
    """The bounding sphere Camera.framing fits: centre the middle of the bounding box, radius to the farthest point."""
    centre = (points.min(axis=0) + points.max(axis=0)) / 2.0
    radius = float(np.sqrt(((points - centre) ** 2).sum(axis=1).max()))
    return centre, radius or 1.0


def _near_far(eye, centre, radius):
    distance = float(np.linalg.norm(eye - centre))
    far = (distance + radius) * FAR_MARGIN
    return max((distance - radius) * NEAR_MARGIN, far / MAX_DEPTH_RATIO), far


def camera(recipe, key, view, points):
    views = recipe.views
    aspect = recipe.width / recipe.height
    if views.kind == "poses":
        pose = np.array(views.poses[view])
        near, far = _near_far(pose[:3, 3], *sphere(points))
        return Camera.from_pose(pose, fovy=views.fovy, near=near, far=far, aspect=aspect)
    toward, up = direction(*angles(views, recipe.seed, key, view))
    world_from_view = world_from_y_up(recipe.up)
    toward, up = world_from_view @ toward, world_from_view @ up
    if views.distance == "fit":
        return Camera.framing(points, fovy=views.fovy, direction=toward, aspect=aspect, up=up)
    centre, radius = sphere(points)
    eye = centre + views.distance * toward
    near, far = _near_far(eye, centre, radius)
    return Camera.perspective(fovy=views.fovy, near=near, far=far, eye=eye, target=centre, up=up, aspect=aspect)


def _drawn(rng, values):
    """Each (name, number or (low, high)) as a number, one uniform draw per name whether fixed or not."""
    draws = rng.uniform(0.0, 1.0, size=len(values))
    return {name: value if not isinstance(value, tuple) else value[0] + (value[1] - value[0]) * u
            for (name, value), u in zip(values, draws)}


def lights(recipe, key, view):
    if recipe.lighting is None:
        return None
    drawn = _drawn(generator(recipe.seed, key, view, "lighting"), recipe.lighting)
    toward, _ = direction(drawn["key_azimuth"], drawn["key_elevation"])
    key_light = Light(position=(*toward, 0.0), ambient=(drawn["ambient"],) * 3, diffuse=(drawn["key_intensity"],) * 3,
                      specular=(KEY_SPECULAR * drawn["key_intensity"],) * 3, space="camera")
    fill = Light(position=(*FILL_DIRECTION, 0.0), ambient=(0.0,) * 3, diffuse=(drawn["fill_intensity"],) * 3,
                 specular=(0.0,) * 3, space="camera")
    return [key_light, fill]


def materials(recipe, key, view, base):
    if recipe.materials is None:
        return list(base)
    ranges = dict(recipe.materials)
    rng = generator(recipe.seed, key, view if recipe.material_per == "image" else WHOLE_INPUT, "materials")
    result = []
    for material in base:
        # five draws per object whatever is jittered, so that each part keeps its draws
        draws = rng.uniform(0.0, 1.0, size=5)
        if isinstance(material, PBRMaterial):  # the jitter's keys are the lecture's: its nearest Material
            material = phong_from_pbr(material)

        def value(name, u):
            low, high = ranges[name]
            return low + (high - low) * u
        diffuse = tuple(value("diffuse", u) for u in draws[:3]) if "diffuse" in ranges else material.diffuse
        result.append(Material(
            ambient=diffuse if "diffuse" in ranges else material.ambient, diffuse=diffuse,
            specular=(value("specular", draws[3]),) * 3 if "specular" in ranges else material.specular,
            shininess=value("shininess", draws[4]) if "shininess" in ranges else material.shininess,
            shading=material.shading, model=material.model, double_sided=material.double_sided,
            diffuse_texture=material.diffuse_texture))
    return result
