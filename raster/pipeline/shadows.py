"""Shadows: shadow maps drawn by raster's own tile rasterizer, depth only, and each light's visibility.

For every light with shadows=True (light.py), the nearest surface seen from the light is drawn into a
shadow map: every face, front or back and whatever its material, casts. A light's kind
(light_kinds.py) says how many maps it has and names the function here that fits them (`fit`): a
directional light has one orthographic map looking along its direction (`directional_map`); a point
light a cube of six square 90-degree perspective maps, one along each world axis (`cube_maps`). Each map is R x R float32, the nearest surface's distance along the map's view
axis (inf where nothing is), drawn by the Renderer stages (Renderer.depth_map) in the same frame, and kept for the next frame
while the light, the geometry and the map's fit stay as they were: a camera turning about a scene it
sees whole re-renders no map, nor does a point light's cube for any camera.

The directional map's fit: in the light's view (x, y across its direction, z along it), the map spans
the part of the scene's bounds the camera can see, found as the intersection, across the light, of the
scene's world bounding box and the camera's frustum cut to the depths the box spans in front of the
camera, widened to the next sixteenth of the box's extent; along the light it spans the whole box, so that every caster between the light and a visible
receiver is drawn. A point light's cube spans from near the light to the farthest corner of the box.

Visibility (`shadow_batch`, layout.Shadows): a point P with normal n is moved along n by one texel
(its world size there), projected into the map, and compared with the map's nearest depths: lit where
the receiver's distance from the light, less a slope-scaled bias of (softness + 1) texels times
tan(angle between n and the light, clamped), is at most the map's. Percentage-closer filtering
averages the comparisons over a box of 2 softness + 1 texels about the point, each texel weighted by
its overlap with the box, so shadow edges are soft over that many texels; softness 0 is a bilinear
filter of the comparisons. Outside a map's square the point is lit. The bias keeps a lit convex
surface free of self-shadowing (acne) and starts a shadow within about softness + 1 texels of its
caster's contact with the receiver.
"""

import math

import numpy as np

from ._jit import njit
from ..matrices import look_at, orthographic, perspective
from .layout import Shadows, Transforms
from .light_kinds import KINDS, LIGHT_KIND_TABLE

# cube faces of a point light: looking along +x, -x, +y, -y, +z, -z (world), each with an up across it
CUBE = ((1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1))
CUBE_UP = ((0, 1, 0), (0, 1, 0), (0, 0, -1), (0, 0, 1), (0, 1, 0), (0, 1, 0))
ORTHOGRAPHIC, PERSPECTIVE = 0, 1
# the slope-scaled bias's angle is clamped: tan(87 degrees), so a grazing receiver is not pushed off
MAX_SLOPE = 19.0
# a directional map's square is widened by this many texels (and the filter's radius) beyond its fit
MARGIN_TEXELS = 2.0
FIT_STEPS = 16


def world_bounds(scene):
    """(2, 3) world-space bounding box of every object's vertices (transformed bounds' corners), or None."""
    corners = []
    for o in scene.objects:
        if len(o.mesh.positions) == 0:
            continue
        low, high = o.mesh.bounds
        box = np.array([[x, y, z, 1.0] for x in (low[0], high[0]) for y in (low[1], high[1])
                        for z in (low[2], high[2])])
        corners.append((box @ o.transform.T)[:, :3])
    if not corners:
        return None
    corners = np.concatenate(corners)
    return np.array([corners.min(axis=0), corners.max(axis=0)])


def _box_corners(bounds):
    return np.array([[x, y, z] for x in bounds[:, 0] for y in bounds[:, 1] for z in bounds[:, 2]])


def _apply(matrix, points):
    homogeneous = np.column_stack([points, np.ones(len(points))]) @ matrix.T
    return homogeneous[:, :3] / homogeneous[:, 3:4]


def _visible_corners(bounds, view_from_world, clip_from_view):
    """Corners of the camera's frustum cut to the depths the scene's box spans in front of it (world), or None."""
    depths = -_apply(view_from_world, _box_corners(bounds))[:, 2]
    near_ndc = []
    for depth in (depths.min(), depths.max()):
        clip = clip_from_view @ np.array([0.0, 0.0, -depth, 1.0])
        if not clip[3] > 0 and clip_from_view[3, 3] == 0:
            return None  # the box is behind a perspective camera
        near_ndc.append(np.clip(clip[2] / clip[3], -1.0, 1.0))
    ndc = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in near_ndc])
    with np.errstate(all="ignore"):
        corners = _apply(np.linalg.inv(view_from_world) @ np.linalg.inv(clip_from_view), ndc)
    return corners if np.all(np.isfinite(corners)) else None


def directional_map(light, direction, bounds, view_from_world, clip_from_view):
    """[(view_from_world, clip_from_view)] of a directional light's one orthographic map (`direction`: world,
    toward the light), fitted to what the camera (view_from_world, clip_from_view) sees of `bounds`."""
    resolution, softness = light.shadow_resolution, light.shadow_softness
    direction = direction / np.linalg.norm(direction)
    centre = bounds.mean(axis=0)
    radius = max(float(np.linalg.norm(bounds[1] - bounds[0])) / 2.0, 1e-30)
    up = (0.0, 1.0, 0.0) if abs(direction[1]) < 0.9 else (1.0, 0.0, 0.0)
    light_view = look_at(centre + 2.0 * radius * direction, centre, np.array(up))
    scene = _apply(light_view, _box_corners(bounds))
    low, high = scene[:, :2].min(axis=0), scene[:, :2].max(axis=0)
    frustum = _visible_corners(bounds, view_from_world, clip_from_view)
    if frustum is not None:
        seen = _apply(light_view, frustum)
        cut_low, cut_high = np.maximum(low, seen[:, :2].min(axis=0)), np.minimum(high, seen[:, :2].max(axis=0))
        if np.all(cut_low < cut_high):
            # snapped outward to a grid of 1/FIT_STEPS of the scene's extent: a moving camera keeps the fit
            # (and the map, and its shadows' edges) until it crosses a step
            step = (high - low) / FIT_STEPS
            low = low + np.floor((cut_low - low) / step) * step
            high = high - np.floor((high - cut_high) / step) * step
    size = float((high - low).max())
    pad = size * (MARGIN_TEXELS + softness) / resolution
    near, far = float(-scene[:, 2].max()), float(-scene[:, 2].min())
    depth_pad = 0.01 * (far - near) + 1e-6 * radius
    return [(light_view, orthographic(low[0] - pad, high[0] + pad, low[1] - pad, high[1] + pad, near - depth_pad,
                                     far + depth_pad))]


def cube_maps(light, position, bounds, view_from_world, clip_from_view):
    """[(view_from_world, clip_from_view)] of a point light's six cube faces (CUBE order) about its world
    `position`, reaching every corner of `bounds` (whatever the camera sees)."""
    corners = _box_corners(bounds)
    far = float(np.linalg.norm(corners - position, axis=1).max()) * 1.01
    nearest = float(np.linalg.norm(np.clip(position, bounds[0], bounds[1]) - position))
    near = max(0.9 * nearest, 1e-4 * far, 1e-30)
    if not far > near:
        far = near * 2.0
    projection = perspective(90.0, 1.0, near, far)
    return [(look_at(position, position + np.array(axis, dtype=float), np.array(up, dtype=float)), projection)
            for axis, up in zip(CUBE, CUBE_UP)]


class ShadowCache:
    """Each shadow-casting light's maps, kept while nothing they depend on changes.

    The maps live in one array, Shadows.depth (M, R, R) float32 with R the largest resolution (inf outside
    a smaller map's square), drawn into in place: a map is never held twice. When the lights' layout
    changes (one added, removed or of another resolution), the maps still valid are moved into the new
    array and the old one is dropped.
    """

    def __init__(self):
        self._maps = {}  # a light's maps' key (what they depend on) -> its first map's index in the array
        self._renderers = {}  # resolution -> Renderer drawing maps of that size
        self._packed = (None, None)  # the lights' layout ((index, maps, resolution), ...) and Shadows.depth
        self._none = None  # the Shadows of a frame without shadow-casting lights

    def pack(self, scene, geometry, view_from_world, clip_from_view, make_renderer):
        """layout.Shadows for this frame (Lights.shadow gives each light's index in it)."""
        if not any(light.shadows for light in scene.lights):
            # nothing to draw or look up: a frame without shadows pays for none of this
            self._maps.clear()
            self._packed = (None, None)
            if self._none is None:
                self._none = Shadows(
                    depth=np.full((0, 1, 1), np.inf, dtype=np.float32), map_from_eye=np.zeros((0, 4, 4)),
                    kind=np.zeros(0, dtype=np.int32), near=np.zeros(0), far=np.zeros(0),
                    size=np.zeros(0, dtype=np.int64), softness=np.zeros(0), first=np.zeros(0, dtype=np.int64),
                    world_from_eye=np.eye(3), eye_light=np.zeros((0, 3)))
            return self._none, {}
        bounds = world_bounds(scene)
        world_from_eye = np.linalg.inv(view_from_world)
        world_from_object = np.array([o.transform for o in scene.objects]).reshape(-1, 4, 4)
        shadowing = []  # (light index, resolution, views, key) of each light that casts
        for i, light in enumerate(scene.lights):
            if not light.shadows or bounds is None:
                continue
            resolution = light.shadow_resolution
            views = FITS[light.kind](light, _world_xyz(light, world_from_eye), bounds, view_from_world,
                                     clip_from_view)
            key = (resolution, geometry.positions.ctypes.data, len(geometry.positions), world_from_object.tobytes(),
                   b"".join(v.tobytes() + p.tobytes() for v, p in views))
            shadowing.append((i, resolution, views, key))
        layout = tuple((i, len(views), resolution) for i, resolution, views, _ in shadowing)
        firsts = np.cumsum([0] + [len(views) for _, _, views, _ in shadowing]).tolist()
        # by what the maps depend on, not by the light's place in the list: a light removed before it
        # leaves the others' maps valid
        valid = {key for _, _, _, key in shadowing if key in self._maps}
        old_layout, depth = self._packed
        in_place = layout == old_layout and all(self._maps[key] == first for (_, _, _, key), first
                                                in zip(shadowing, firsts) if key in valid)
        if not in_place:
            largest = max((resolution for _, resolution, _, _ in shadowing), default=1)
            packed = np.full((firsts[-1], largest, largest), np.inf, dtype=np.float32)
            for (_, resolution, views, key), first in zip(shadowing, firsts):
                if key in valid:  # moved, not drawn again
                    old = self._maps[key]
                    packed[first:first + len(views), :resolution, :resolution] = \
                        depth[old:old + len(views), :resolution, :resolution]
            depth = packed
        else:
            # maps are about to be drawn over in place: forget any but the valid ones first, so that a draw
            # cut short (an interrupt) cannot leave a half-drawn map under a key a later frame takes as kept
            self._maps = {key: self._maps[key] for key in valid}
        maps = {}
        for (_, resolution, views, key), first in zip(shadowing, firsts):
            if key in valid or key in maps:  # kept, or drawn already for an identical light
                if key in maps:
                    depth[first:first + len(views)] = depth[maps[key]:maps[key] + len(views)]
                maps.setdefault(key, first)
                continue
            maps[key] = first
            renderer = self._renderers.get(resolution)
            if renderer is None:
                renderer = self._renderers[resolution] = make_renderer(resolution)
            for k, (light_view, projection) in enumerate(views):
                view_from_object = light_view @ world_from_object
                transforms = Transforms(projection @ view_from_object, view_from_object,
                                        np.transpose(np.linalg.inv(view_from_object[:, :3, :3]), (0, 2, 1)))
                # a map as large as the array's squares is drawn in place; a smaller one (its square's
                # rows are strided) into a buffer of its own size, then copied
                out = depth[first + k] if resolution == depth.shape[1] else np.empty((resolution,) * 2, np.float32)
                renderer.depth_map(geometry, transforms, out, (projection[3, 3] == 0.0,) + _near_far(projection))
                if out.base is not depth:
                    depth[first + k, :resolution, :resolution] = out
        self._maps, self._packed = maps, (layout, depth)
        map_from_eye, kinds, nears, fars, sizes, softness = [], [], [], [], [], []
        for i, resolution, views, _ in shadowing:
            for light_view, projection in views:
                map_from_eye.append(projection @ light_view @ world_from_eye)
                kinds.append(ORTHOGRAPHIC if projection[3, 3] == 1.0 else PERSPECTIVE)
                nears.append(_near_far(projection)[0])
                fars.append(_near_far(projection)[1])
                sizes.append(resolution)
                softness.append(scene.lights[i].shadow_softness)
        lights = [i for i, _, _, _ in shadowing]
        world_rotation = world_from_eye[:3, :3]
        return Shadows(depth=depth, map_from_eye=np.array(map_from_eye).reshape(-1, 4, 4),
                       kind=np.array(kinds, dtype=np.int32), near=np.array(nears), far=np.array(fars),
                       size=np.array(sizes, dtype=np.int64), softness=np.array(softness),
                       first=np.array(firsts[:-1], dtype=np.int64),
                       world_from_eye=np.ascontiguousarray(world_rotation),
                       eye_light=np.array([_eye_position(scene.lights[i], view_from_world) for i in lights]
                                          ).reshape(-1, 3)), {light: s for s, light in enumerate(lights)}


def _near_far(clip_from_view):
    """near and far distances of an orthographic or perspective projection matrix."""
    a, b = clip_from_view[2, 2], clip_from_view[2, 3]
    if clip_from_view[3, 3] == 1.0:  # orthographic: z_ndc = a z + b, z = -d
        return (b + 1.0) / a, (b - 1.0) / a
    return b / (a - 1.0), b / (a + 1.0)


def _world_xyz(light, world_from_eye):
    """The light's world-space (x, y, z): its position, or for w = 0 its direction toward the light."""
    if light.space == "world":
        return light.position[:3]
    if KINDS[light.kind].w == 0.0:
        return world_from_eye[:3, :3] @ light.position[:3]
    return (world_from_eye @ light.position)[:3]


def _eye_position(light, view_from_world):
    """A light's eye-space position (zeros for a direction, w = 0)."""
    if KINDS[light.kind].w == 0.0:
        return np.zeros(3)
    return (light.position if light.space == "camera" else view_from_world @ light.position)[:3]


@njit(cache=True, inline="always", error_model="numpy")
def _row4(a, m, r, x, y, z):
    """Row r of matrix a[m] applied to (x, y, z, 1)."""
    return a[m, r, 0] * x + a[m, r, 1] * y + a[m, r, 2] * z + a[m, r, 3]


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True, no_cfunc_wrapper=True)
def shadow_batch(n, positions, normals, shadows, visibility):
    """Each shadowing light's visibility (0..1) of the first n points into visibility (S, >= n).

    positions (3 arrays, eye space, float64) and normals (3 arrays, unit, eye space): where each point is
    and which way its surface faces (see the module docstring for the test and the filter).
    """
    px, py, pz = positions
    nx, ny, nz = normals
    depth, mm, kinds, sizes = shadows.depth, shadows.map_from_eye, shadows.kind, shadows.size
    rotation, eye_light, softnesses = shadows.world_from_eye, shadows.eye_light, shadows.softness
    nears, fars = shadows.near, shadows.far
    lights = shadows.first.shape[0]
    for s in range(lights):
        first = shadows.first[s]
        # seen through a perspective map: from the light's position, not along a direction
        point_light = kinds[first] == PERSPECTIVE
        # six maps are a cube about the light: the one facing the point is looked up
        cube = (shadows.first[s + 1] if s + 1 < lights else kinds.shape[0]) - first == len(CUBE)
        lx, ly, lz = eye_light[s, 0], eye_light[s, 1], eye_light[s, 2]
        for j in range(n):
            m = first
            if cube:
                # the cube face the point lies in: the dominant world axis from the light to it
                dx, dy, dz = px[j] - lx, py[j] - ly, pz[j] - lz
                wx = rotation[0, 0] * dx + rotation[0, 1] * dy + rotation[0, 2] * dz
                wy = rotation[1, 0] * dx + rotation[1, 1] * dy + rotation[1, 2] * dz
                wz = rotation[2, 0] * dx + rotation[2, 1] * dy + rotation[2, 2] * dz
                if abs(wx) >= abs(wy) and abs(wx) >= abs(wz):
                    m = first + (0 if wx > 0 else 1)
                elif abs(wy) >= abs(wz):
                    m = first + (2 if wy > 0 else 3)
                else:
                    m = first + (4 if wz > 0 else 5)
            size = sizes[m]
            # the world size of a texel at the receiver, and the direction to the light
            if point_light:
                texel = 2.0 * _row4(mm, m, 3, px[j], py[j], pz[j]) / size
                tx, ty, tz = lx - px[j], ly - py[j], lz - pz[j]
            else:
                texel = 2.0 / (size * math.sqrt(mm[m, 0, 0] ** 2 + mm[m, 0, 1] ** 2 + mm[m, 0, 2] ** 2))
                tx, ty, tz = -mm[m, 2, 0], -mm[m, 2, 1], -mm[m, 2, 2]
            cosine = abs(nx[j] * tx + ny[j] * ty + nz[j] * tz) / math.sqrt(tx * tx + ty * ty + tz * tz)
            slope = min(math.sqrt(max(1.0 - cosine * cosine, 0.0)) / max(cosine, 1e-12), MAX_SLOPE)
            softness = softnesses[m]
            # moved one texel along its normal
            qx, qy, qz = px[j] + nx[j] * texel, py[j] + ny[j] * texel, pz[j] + nz[j] * texel
            cw = _row4(mm, m, 3, qx, qy, qz)
            if not cw > 0.0:
                visibility[s, j] = 1.0
                continue
            u = (_row4(mm, m, 0, qx, qy, qz) / cw * 0.5 + 0.5) * size
            v = (0.5 - _row4(mm, m, 1, qx, qy, qz) / cw * 0.5) * size
            near, far = nears[m], fars[m]
            # the receiver's distance along the map's view axis, as the map holds its occluders'
            receiver = cw if point_light else 0.5 * (_row4(mm, m, 2, qx, qy, qz) / cw + 1.0) * (far - near) + near
            bias = (softness + 1.0) * texel * slope + 1e-6 * (abs(near) + abs(far))
            threshold = receiver - bias
            # the box [u0, u1] x [v0, v1]: texels inside it weigh 1, those it cuts their overlap
            half = softness + 0.5
            if not (-half - 1.0 < u < size + half + 1.0 and -half - 1.0 < v < size + half + 1.0):
                visibility[s, j] = 1.0  # beyond the map (or not a number): nothing is known to cast
                continue
            u0, u1, v0, v1 = u - half, u + half, v - half, v + half
            left, right = int(math.floor(u0)), int(math.floor(u1))
            left_weight, right_weight = left + 1.0 - u0, u1 - right
            lit = 0.0
            for row in range(int(math.floor(v0)), int(math.floor(v1)) + 1):
                row_weight = min(row + 1.0, v1) - max(float(row), v0)
                if not 0 <= row < size:
                    lit += row_weight * (u1 - u0)  # beyond the map nothing is known to cast
                    continue
                line = 0.0
                for column in range(left, right + 1):
                    if not 0 <= column < size or threshold <= depth[m, row, column]:
                        line += left_weight if column == left else right_weight if column == right else 1.0
                lit += row_weight * line
            visibility[s, j] = lit / ((u1 - u0) * (v1 - v0))


# Light.kind -> the function fitting its maps, named by its row of light_kinds.py
FITS = {kind.name: globals()[kind.fit] for kind in LIGHT_KIND_TABLE}
