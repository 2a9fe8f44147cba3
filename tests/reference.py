"""A slow, obviously correct reference rasterizer for the engine's contract.

It reads only the Scene's public objects (camera, lights, objects' mesh,
material and transform, background) and computes everything in float64
numpy, one triangle at a time over its pixel bounding box:

  vertex stage   eye = view_from_world @ transform @ p, clip = clip_from_view @ eye,
                 normals by the inverse transpose of the model-view's 3x3
  clipping       near (z >= -w) and far (z <= w) only, Sutherland-Hodgman in clip space
  setup          viewport with row 0 at the top, snapped to 1/256 px, signed area < 0 is
                 the front face, zero area draws nothing
  coverage       exact integer edge functions at pixel centres, top-left rule; a face whose corners
                 lie on a line to within rounding (on_a_line) covers nothing
  depth          window depth linear in screen space from the snapped vertices, float32,
                 GL_LESS against 1.0, ties keep the earlier triangle
  shading        perspective-correct barycentrics of the original triangle, found by
                 solving for the point of the triangle that projects to the pixel centre

The result also says which pixels an exact comparison cannot speak for:
`ambiguous` (two fragments compete and one's float32 depth sits on a rounding
boundary), `clipped` (a clipped triangle was there, whose exact coverage
depends on the engine's clipped vertex positions), `undecided_colour` and
`undecided_normal` (a rounding error's: a face seen edge-on, its plane through
the eye or a sliver with no plane float64 can name, or for the colour a light
in the surface's plane, its n.l within rounding of 0, or a point light at the
point it lights to within float32's rounding, which gives it no direction). A face
seen edge-on still has its coverage decided (snapping is exact), and its
depth may be any within [depth_low, depth_high], its corners' depths clamped
to [near, far]: the ray through a pixel lies in its plane and meets it along
a segment (tests/tolerances.py's EDGE_ON_SLACK).
"""

import math
from dataclasses import dataclass

import numpy as np

from raster.pipeline.kernels import MODULATED_KERNELS
from raster.pipeline.limits import MIN_ALPHA2, ON_A_LINE
from tolerances import EDGE_ON_SLACK, LIGHT_AT_POINT_SLACK, LIGHT_GATE_SLACK, PLANELESS_SLACK, ROUNDING_SLACK

# the kernels drawn with a texture or vertex colours by their modulated variant (raster's kernel table)
MODULATED_SHADINGS = tuple(MODULATED_KERNELS)

SUBPIXEL = 256
HALF = SUBPIXEL // 2


def normalize(v):
    """Rows of v scaled to unit length; zero rows stay zero."""
    v = np.asarray(v, dtype=np.float64)
    # scaled by the largest component first, so that tiny vectors (1e-188) do not underflow to zero
    largest = np.max(np.abs(v), axis=-1, keepdims=True)
    v = np.divide(v, largest, out=np.zeros_like(v), where=largest > 0)
    length = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.divide(v, length, out=np.zeros_like(v), where=length > 0)


def to_unorm8(colour):
    """round(255 * clamp(c, 0, 1)) with halves rounded up."""
    return np.floor(255.0 * np.clip(colour, 0.0, 1.0) + 0.5).astype(np.uint8)


def eye_space_lights(scene):
    """[(eye-space position xyzw, Light)]: world lights moved by the view matrix, camera lights as given."""
    view_from_world = scene.camera.view_from_world
    return [(light.position if light.space == "camera" else view_from_world @ light.position, light)
            for light in scene.lights]


def light_gate_undecided(points, normals, material, lights):
    """(N,) bool: a light's n.l at a point is within rounding of 0 and the material has a specular term,
    which counts only where n.l > 0 (LIGHT_GATE_SLACK)."""
    points = np.atleast_2d(points)
    normals = np.atleast_2d(normals)
    undecided = np.zeros(len(points), dtype=bool)
    if not np.any(np.asarray(material.specular) > 0):
        return undecided
    for position, _ in lights:
        l = normalize(position[:3]) if position[3] == 0.0 else normalize(position[:3] - points)
        undecided |= np.abs(np.sum(l * normals, axis=1)) < LIGHT_GATE_SLACK
    return undecided


def light_at_point_undecided(points, lights):
    """(N,) bool: a point light lies at a point to within float32's rounding (LIGHT_AT_POINT_SLACK), so
    its direction there is no direction."""
    points = np.atleast_2d(points)
    undecided = np.zeros(len(points), dtype=bool)
    for position, _ in lights:
        if position[3] != 0.0:
            size = np.maximum(1.0, np.maximum(np.abs(points).max(axis=1), np.abs(position[:3]).max()))
            undecided |= np.abs(position[:3] - points).max(axis=1) < LIGHT_AT_POINT_SLACK * size
    return undecided


def light_at(points, position, light):
    """(l (N, 3), f (N,)): the unit direction to a light at eye-space `position` from each point, and its
    attenuation there (directional: 1; point: min(1, 1 / (a + b d + c d^2)))."""
    if light.kind == "directional":
        l = np.broadcast_to(normalize(position[:3]), points.shape)
        f = np.ones(len(points))
    elif light.kind == "point":
        to_light = position[:3] - points
        d = np.linalg.norm(to_light, axis=1)
        l = normalize(to_light)
        a, b, c = light.attenuation
        f = np.minimum(1.0, 1.0 / (a + b * d + c * d * d))
    else:
        raise ValueError(f"reference: no light kind {light.kind!r}")
    return l, f


def lighting(points, normals, material, lights):
    """The reflection model at eye-space points (N, 3) with unit normals (N, 3): linear RGB (N, 3)."""
    points = np.atleast_2d(points)
    normals = np.atleast_2d(normals)
    v = normalize(-points)
    colour = np.zeros(points.shape)
    for position, light in lights:
        l, f = light_at(points, position, light)
        ln = np.sum(l * normals, axis=1)
        if material.model == "blinn-phong":
            base = np.sum(normals * normalize(l + v), axis=1)
        elif material.model == "phong":
            r = 2.0 * ln[:, None] * normals - l
            base = np.sum(r * v, axis=1)
        else:
            raise ValueError(f"reference: no reflection model {material.model!r}")
        s = np.where(ln < 0.0, 0.0, np.maximum(base, 0.0) ** material.shininess)
        colour += (material.ambient * light.ambient
                   + f[:, None] * (material.diffuse * light.diffuse * np.maximum(ln, 0.0)[:, None]
                                   + material.specular * light.specular * s[:, None]))
    return colour



def gltf_brdf(normals, l, v, base, metallic, roughness):
    """glTF 2.0's metallic-roughness BRDF f (its specification's Appendix B sample implementation), (N, 3).

    normals, l, v: (N, 3) unit vectors (the normal, to the light, to the eye); base: (N, 3) or (3,) linear
    base colour; metallic, roughness: scalars or (N,). In float64, term by term as the specification writes
    them: c_diff = lerp(base, 0, metallic), f0 = lerp(0.04, base, metallic), alpha = roughness^2,
    F = f0 + (1 - f0)(1 - |v.h|)^5, D = alpha^2 chi(n.h) / (pi ((n.h)^2 (alpha^2 - 1) + 1)^2),
    V = 1 / ((|n.l| + sqrt(alpha^2 + (1 - alpha^2)(n.l)^2)) (|n.v| + sqrt(alpha^2 + (1 - alpha^2)(n.v)^2))),
    f = (1 - F) c_diff / pi + F D V; alpha^2 at least MIN_ALPHA2, as the engine's (lighting.py: at roughness 0
    D would be 0 / 0 where n = h)."""
    base = np.broadcast_to(np.asarray(base, dtype=np.float64), np.shape(normals))
    metallic = np.asarray(metallic, dtype=np.float64)[..., None] * np.ones((len(normals), 1))
    alpha2 = np.maximum((np.asarray(roughness, dtype=np.float64) ** 2) ** 2, MIN_ALPHA2) * np.ones(len(normals))
    h = normalize(l + v)
    nl, nv, nh, vh = (np.sum(a * b, axis=1) for a, b in ((normals, l), (normals, v), (normals, h), (v, h)))
    c_diff = base * (1.0 - metallic)
    f0 = 0.04 * (1.0 - metallic) + base * metallic
    fresnel = f0 + (1.0 - f0) * ((1.0 - np.abs(vh)) ** 5)[:, None]
    d = np.where(nh > 0.0, alpha2 / (math.pi * (nh * nh * (alpha2 - 1.0) + 1.0) ** 2), 0.0)
    visibility = 1.0 / ((np.abs(nl) + np.sqrt(alpha2 + (1.0 - alpha2) * nl * nl))
                        * (np.abs(nv) + np.sqrt(alpha2 + (1.0 - alpha2) * nv * nv)))
    return (1.0 - fresnel) * c_diff / math.pi + fresnel * (d * visibility)[:, None]


def pbr_lighting(points, normals, base, metallic, roughness, lights, occlusion=1.0, emissive=(0.0, 0.0, 0.0)):
    """raster's PBR lighting contract at eye-space points (N, 3) with unit normals: linear RGB (N, 3).

    Each light (as `lighting` places and attenuates it) adds f pi I_d att max(n.l, 0) and I_a base
    occlusion; emissive is added once. The factor pi makes a white rough dielectric lit head-on by I_d = 1
    about as bright as the lecture's Lambert term (0.97 of it: glTF's 4% Fresnel reflection at normal
    incidence takes 0.04 of the diffuse and gives back a quarter of that)."""
    points = np.atleast_2d(points)
    normals = np.atleast_2d(normals)
    v = normalize(-points)
    colour = np.broadcast_to(np.asarray(emissive, dtype=np.float64), points.shape).copy()
    for position, light in lights:
        l, f = light_at(points, position, light)
        nl = np.maximum(np.sum(l * normals, axis=1), 0.0)
        colour += (np.asarray(light.ambient) * base * np.reshape(occlusion, (-1, 1))
                   + gltf_brdf(normals, l, v, base, metallic, roughness) * math.pi * np.asarray(light.diffuse)
                   * (f * nl)[:, None])
    return colour

@dataclass
class ObjectVertices:
    """One object's vertices after the vertex stage."""
    clip: np.ndarray  # (N, 4)
    eye: np.ndarray  # (N, 3)
    normals: np.ndarray  # (N, 3) unit, eye space


def vertex_stage(scene, width, height):
    view_from_world = scene.camera.view_from_world
    clip_from_view = scene.camera.clip_from_view(width, height)
    result = []
    for obj in scene.objects:
        view_from_object = view_from_world @ obj.transform
        homogeneous = np.column_stack([obj.mesh.positions, np.ones(len(obj.mesh.positions))])
        eye = homogeneous @ view_from_object.T
        clip = eye @ clip_from_view.T
        normal_matrix = np.linalg.inv(view_from_object[:3, :3]).T
        result.append(ObjectVertices(clip, eye[:, :3], normalize(obj.mesh.normals @ normal_matrix.T)))
    return result


def clip_polygon(polygon, distances):
    """Sutherland-Hodgman clip of a polygon (a list of points) by planes given as signed distances (>= 0 inside).

    Each crossing is interpolated from the corner inside the plane: from the
    outside one, 1e30 - 1e30 would cancel to 0 for a corner far beyond it.
    """
    for distance in distances:
        out = []
        for a, b in zip(polygon, polygon[1:] + polygon[:1]):
            da, db = distance(a), distance(b)
            if da >= 0:
                out.append(a)
            if (da >= 0) != (db >= 0):
                inside, outside, d_in, d_out = (a, b, da, db) if da >= 0 else (b, a, db, da)
                out.append(inside + d_in / (d_in - d_out) * (outside - inside))
        polygon = out
        if len(polygon) < 3:
            return []
    return polygon


def clip_near_far(polygon):
    """Clip a clip-space polygon (points (4,)) against the near (z >= -w) and far (z <= w) planes."""
    return clip_polygon(polygon, (lambda p: p[2] + p[3], lambda p: p[3] - p[2]))


@dataclass
class RasterTriangle:
    """One drawn triangle's fragments within its pixel bounding box."""
    obj: int
    face: int
    back: bool
    clipped: bool
    x0: int
    y0: int
    covered: np.ndarray  # (h, w) bool, bounding box rows and columns
    window_depth: np.ndarray  # (h, w) float64, clamped to [0, 1]


def _snap(vertex, width, height):
    x, y, z, w = vertex
    sx = (x / w * 0.5 + 0.5) * width
    sy = (0.5 - y / w * 0.5) * height
    return math.floor(sx * SUBPIXEL + 0.5), math.floor(sy * SUBPIXEL + 0.5), z / w * 0.5 + 0.5


def _edge_function(a, b, px, py):
    return (b[0] - a[0]) * (py - a[1]) - (b[1] - a[1]) * (px - a[0])


def _is_top_left(a, b):
    return b[1] < a[1] or (b[1] == a[1] and b[0] > a[0])


def _setup(vertices, width, height, double_sided, obj, face, clipped, offset=(HALF, HALF)):
    """Snap, cull and cover one clip-space triangle with w > 0 everywhere; returns a RasterTriangle or None.

    Coverage and depth are at each pixel's sample `offset` (in 1/256 px from its top-left corner):
    the centre unless a multisample position is asked for.
    """
    assert all(v[3] > 0 for v in vertices), "the reference projects only triangles in front of the eye"
    p = [_snap(v, width, height) for v in vertices]
    area = (p[1][0] - p[0][0]) * (p[2][1] - p[0][1]) - (p[1][1] - p[0][1]) * (p[2][0] - p[0][0])
    if area == 0:
        return None
    back = area > 0
    if back and not double_sided:
        return None
    if area < 0:
        p = [p[0], p[2], p[1]]
        area = -area
    xs = [q[0] for q in p]
    ys = [q[1] for q in p]
    ox, oy = offset
    # pixels whose sample 256 i + ox lies within the triangle's extent
    i0 = max(0, -((ox - min(xs)) // SUBPIXEL))
    i1 = min(width - 1, (max(xs) - ox) // SUBPIXEL)
    j0 = max(0, -((oy - min(ys)) // SUBPIXEL))
    j1 = min(height - 1, (max(ys) - oy) // SUBPIXEL)
    if i0 > i1 or j0 > j1:
        return None
    px = (np.arange(i0, i1 + 1, dtype=np.int64) * SUBPIXEL + ox)[None, :]
    py = (np.arange(j0, j1 + 1, dtype=np.int64) * SUBPIXEL + oy)[:, None]
    covered = np.ones((j1 - j0 + 1, i1 - i0 + 1), dtype=bool)
    weights = []
    for k in range(3):
        a, b = p[(k + 1) % 3], p[(k + 2) % 3]  # the edge opposite vertex k
        e = _edge_function(a, b, px, py)
        covered &= (e > 0) | ((e == 0) & _is_top_left(a, b))
        weights.append(e / area)
    depth = np.clip(sum(weights[k] * p[k][2] for k in range(3)), 0.0, 1.0)
    return RasterTriangle(obj, face, bool(back), clipped, i0, j0, covered, depth)


def on_a_line(corners):
    """Are the triangle's corners (3, 3), in its mesh's own coordinates, on a line to within rounding: its
    edges' cross product, the corners scaled to at most 1, at most ON_A_LINE times the edges' lengths? The
    contract draws no such face (raster/pipeline/limits.py)."""
    corners = np.asarray(corners, dtype=np.float64)
    corners = corners / (np.max(np.abs(corners)) or 1.0)
    first, second = corners[1] - corners[0], corners[2] - corners[0]
    return bool(np.linalg.norm(np.cross(first, second)) <= ON_A_LINE * (np.linalg.norm(first) + np.linalg.norm(second)))


def raster_triangles(scene, width, height, vertices=None, offset=(HALF, HALF)):
    """Every drawn triangle in draw order (objects as added, faces in order, a clipped face's fan in place),
    covering the pixels' samples at `offset`."""
    vertices = vertex_stage(scene, width, height) if vertices is None else vertices
    for o, (obj, ov) in enumerate(zip(scene.objects, vertices)):
        for f, face in enumerate(obj.mesh.faces):
            if on_a_line(obj.mesh.positions[face]):
                continue
            corners = [ov.clip[i] for i in face]
            inside = all(-c[3] <= c[2] <= c[3] for c in corners)
            polygon = corners if inside else clip_near_far(corners)
            for k in range(1, len(polygon) - 1):
                tri = _setup([polygon[0], polygon[k], polygon[k + 1]], width, height,
                             obj.material.double_sided, o, f, not inside, offset)
                if tri is not None:
                    yield tri


def centre_of_projection(clip_from_view):
    """The eye-space point (4,) homogeneous, unit length, every pixel's ray passes through: the eye
    (0, 0, 0, 1) of a perspective or frustum camera, the point at infinity down the view axis
    (0, 0, +-1, 0) of an orthographic one (the null vector of the projection's x, y and w rows)."""
    return np.linalg.svd(clip_from_view[[0, 1, 3]])[2][-1]


def planeless(eye):
    """Is the triangle `eye` (3, 3) a sliver whose area is below its corners' rounding (PLANELESS_SLACK)? Its
    plane, and so its geometric normal, is then no direction float64 can name (the cross product is the
    rounding's): a flat kernel's normal and colour there are a rounding error's too."""
    corners = eye / max(np.max(np.abs(eye)), 1e-300)
    first, second = corners[1] - corners[0], corners[2] - corners[0]
    return bool(np.linalg.norm(np.cross(first, second))
                <= PLANELESS_SLACK * (np.linalg.norm(first) + np.linalg.norm(second)))


def edge_on(eye, centre):
    """Is the eye-space triangle `eye` (3, 3) seen edge-on: its plane through the centre of projection
    `centre` to within EDGE_ON_SLACK, relative to its size (a zero-area triangle too)? Then every ray
    through it lies in its plane, and perspective_barycentrics' matrix is singular."""
    scale = np.max(np.abs(eye))
    if scale == 0:
        return True
    corners = eye / scale  # scaled first: tiny coordinates (1e-288) would underflow in the cross product
    if planeless(corners):  # every ray meets it edge-on
        return True
    normal = normalize(np.cross(corners[1] - corners[0], corners[2] - corners[0]))
    plane = np.append(normal, -normal @ corners[0])
    # the centre in the scaled coordinates: (c, w) stands for c / w, which scaled is c / (w scale)
    scaled = normalize(centre * [1.0, 1.0, 1.0, scale])
    return not normal.any() or abs(float(plane @ scaled)) < EDGE_ON_SLACK


def perspective_barycentrics(clip, width, height, px, py):
    """Barycentrics (N, 3) of the point of clip-space triangle `clip` (3, 4) seen at pixel positions px, py.

    The point sum(l_k c_k) projects to (px, py) exactly when sum(l_k h_k) is a
    multiple of (px, py, 1), h_k being vertex k in homogeneous screen coordinates.
    """
    h = np.column_stack([(clip[:, 0] * 0.5 + clip[:, 3] * 0.5) * width,
                         (clip[:, 3] * 0.5 - clip[:, 1] * 0.5) * height,
                         clip[:, 3]])
    rhs = np.vstack([px, py, np.ones_like(px)])
    solution = np.linalg.solve(h.T, rhs).T
    return solution / solution.sum(axis=1, keepdims=True)


@dataclass
class ReferenceFrame:
    color: np.ndarray  # (H, W, 3) uint8
    linear: np.ndarray  # (H, W, 3) float64, before clamping
    depth: np.ndarray  # (H, W) float64, -z_eye, 0 for background
    window_depth: np.ndarray  # (H, W) float32, 1 for background
    object_id: np.ndarray  # (H, W) int32, -1 for background
    face_id: np.ndarray  # (H, W) int32, the face within its object, -1 for background
    normals: np.ndarray  # (H, W, 3) float64, zero for background
    back: np.ndarray  # (H, W) bool, a back face (double-sided material) is seen
    ambiguous: np.ndarray  # (H, W) bool
    clipped: np.ndarray  # (H, W) bool
    undecided_colour: np.ndarray  # (H, W) bool: the colour a rounding error's (edge-on face, n.l ~ 0)
    undecided_normal: np.ndarray  # (H, W) bool: the normal a rounding error's (edge-on face)
    depth_low: np.ndarray  # (H, W) float64: the depth the engine may write, from depth_low
    depth_high: np.ndarray  # (H, W) float64: to depth_high (both `depth` but for a face seen edge-on)


def _fragile(depth):
    return np.float32(depth + ROUNDING_SLACK) != np.float32(depth - ROUNDING_SLACK)


def render(scene, width, height):
    """Draw `scene` at width x height; returns a ReferenceFrame."""
    vertices = vertex_stage(scene, width, height)
    zbuf = np.ones((height, width), dtype=np.float32)
    object_id = np.full((height, width), -1, dtype=np.int32)
    face_id = np.full((height, width), -1, dtype=np.int32)
    back = np.zeros((height, width), dtype=bool)
    fragments = np.zeros((height, width), dtype=np.int32)
    fragile = np.zeros((height, width), dtype=bool)
    clipped = np.zeros((height, width), dtype=bool)
    for tri in raster_triangles(scene, width, height, vertices):
        box = (slice(tri.y0, tri.y0 + tri.covered.shape[0]), slice(tri.x0, tri.x0 + tri.covered.shape[1]))
        depth32 = tri.window_depth.astype(np.float32)
        wins = tri.covered & (depth32 < zbuf[box])
        zbuf[box][wins] = depth32[wins]
        object_id[box][wins] = tri.obj
        face_id[box][wins] = tri.face
        back[box][wins] = tri.back
        fragments[box] += tri.covered
        fragile[box] |= tri.covered & _fragile(tri.window_depth)
        if tri.clipped:
            clipped[box] |= tri.covered

    lights = eye_space_lights(scene)
    linear = np.zeros((height, width, 3))
    linear[:] = scene.background
    depth = np.zeros((height, width))
    depth_low = np.zeros((height, width))
    depth_high = np.zeros((height, width))
    normals = np.zeros((height, width, 3))
    undecided_colour = np.zeros((height, width), dtype=bool)
    undecided_normal = np.zeros((height, width), dtype=bool)
    near, far = scene.camera.near, scene.camera.far
    centre = centre_of_projection(scene.camera.clip_from_view(width, height))
    drawn = np.argwhere(object_id >= 0)
    keys = np.stack([object_id[tuple(drawn.T)], face_id[tuple(drawn.T)], back[tuple(drawn.T)]], axis=1)
    for key in np.unique(keys, axis=0):
        o, f, is_back = int(key[0]), int(key[1]), bool(key[2])
        rows, cols = drawn[np.all(keys == key, axis=1)].T
        obj, ov = scene.objects[o], vertices[o]
        material = obj.material
        index = obj.mesh.faces[f]
        sign = -1.0 if is_back else 1.0
        eye = ov.eye[index]
        seen_edge_on = edge_on(eye, centre)
        # edge-on, the barycentric solve is singular: any point of the face stands for the pixel (centroid)
        lam = (np.full((len(rows), 3), 1.0 / 3.0) if seen_edge_on
               else perspective_barycentrics(ov.clip[index], width, height, cols + 0.5, rows + 0.5))
        points = lam @ eye
        smooth = sign * normalize(lam @ ov.normals[index])
        geometric = sign * normalize(np.cross(eye[1] - eye[0], eye[2] - eye[0]))
        no_plane = planeless(eye)
        if material.shading == "flat":
            colour = np.broadcast_to(lighting(eye.mean(axis=0), geometric, material, lights), points.shape)
            gate = (no_plane or light_gate_undecided(eye.mean(axis=0), geometric, material, lights).any()
                    or light_at_point_undecided(eye.mean(axis=0), lights).any())
        elif material.shading == "gouraud":  # a vertex's light undecided: the colour across the face
            colour = lam @ lighting(eye, sign * ov.normals[index], material, lights)
            gate = (seen_edge_on or light_gate_undecided(eye, sign * ov.normals[index], material, lights).any()
                    or light_at_point_undecided(eye, lights).any())
        elif material.shading == "phong":
            colour = lighting(points, smooth, material, lights)
            gate = (seen_edge_on | light_gate_undecided(points, smooth, material, lights)
                    | light_at_point_undecided(points, lights))
        elif material.shading == "unlit":
            colour, gate = np.broadcast_to(material.diffuse, points.shape), False
        elif material.shading == "pbr":  # continuous in n.l: only a face seen edge-on is undecided
            colour = pbr_colour(scene, o, f, is_back, rows, cols, vertices, width, height, lights)
            gate = seen_edge_on | light_at_point_undecided(points, lights)
        elif material.shading == "normals":
            colour, gate = 0.5 * smooth + 0.5, seen_edge_on
        elif material.shading == "depth":
            colour, gate = np.repeat(zbuf[rows, cols].astype(np.float64)[:, None], 3, axis=1), False
        else:
            raise ValueError(f"reference: no shading kernel {material.shading!r}")
        linear[rows, cols] = colour
        undecided_colour[rows, cols] = gate
        # the interpolated normal of a face seen edge-on is any of the segment's (flat: the face's own)
        undecided_normal[rows, cols] = seen_edge_on and (material.shading != "flat" or no_plane)
        # clamped as the renderer clamps it: a pixel centre just past a clipped edge extrapolates beyond the
        # camera's range; and to the face's corners' depths: the engine's rule, which only edge-on faces (and a pixel's
        # worth of extrapolation past an edge) can meet
        corners = np.clip(-eye[:, 2], near, far)
        depth[rows, cols] = np.clip(-points[:, 2], corners.min(), corners.max())
        depth_low[rows, cols] = corners.min() if seen_edge_on else depth[rows, cols]
        depth_high[rows, cols] = corners.max() if seen_edge_on else depth[rows, cols]
        normals[rows, cols] = geometric if material.shading == "flat" else smooth
    return ReferenceFrame(to_unorm8(linear), linear, depth, zbuf, object_id, face_id, normals, back,
                          fragile & (fragments >= 2), clipped, undecided_colour, undecided_normal, depth_low,
                          depth_high)


# ---- Textures and vertex colours ----
#
# The contract (raster/model/texture.py's module docstring, OpenGL 4.6 section 8.14): a vertex
# colour C and a texel colour T multiply k_a and k_d, never k_s. Since the lighting is linear
# in the reflectances, colour = C T (its k_a, k_d part) + (its k_s part), each part the
# reference's `lighting` of the material with the other coefficients zeroed:
#   phong    C, T, the point and normal at the pixel
#   gouraud  C_k multiplies vertex k's k_a, k_d part before interpolation (glColorMaterial's
#            AMBIENT_AND_DIFFUSE); T at the pixel multiplies the interpolated k_a, k_d part
#   flat     C the mean of the three (the centroid's), lighting at the centroid; T at the pixel
#   unlit    k_d C T
# Texture coordinates and colours are interpolated perspective-correctly; the level of detail
# comes from the analytic screen-space derivatives of the interpolated (u, v).

def wrap_index(i, size, wrap):
    """Texel index i (integers, any range) wrapped into [0, size) as OpenGL's table 8.20 does."""
    i = np.asarray(i, dtype=np.int64)
    if wrap == "repeat":
        return np.mod(i, size)
    if wrap == "clamp":
        return np.clip(i, 0, size - 1)
    a = np.mod(i, 2 * size) - size
    return (size - 1) - np.where(a >= 0, a, -(1 + a))


def texel(texture, level, i, j, decode=None):
    """RGBA in [0, 1] of texel (column i, row j counted from the bottom, v = 0) of a level, indices wrapped;
    decode (e.g. srgb_decode) is applied to its values."""
    image = texture.level(level)  # row 0 at the top
    height, width = image.shape[:2]
    i, j = wrap_index(i, width, texture.wrap), wrap_index(j, height, texture.wrap)
    value = image[height - 1 - j, i] / 255.0
    return value if decode is None else decode(value)


def sample_nearest(texture, level, u, v, decode=None):
    """GL_NEAREST on one level: the texel whose square holds (u, v)."""
    height, width = texture.level(level).shape[:2]
    return texel(texture, level, np.floor(np.asarray(u) * width), np.floor(np.asarray(v) * height), decode)


def sample_linear(texture, level, u, v, decode=None):
    """GL_LINEAR on one level: the four texels whose centres surround (u, v), weighted bilinearly."""
    height, width = texture.level(level).shape[:2]
    x, y = np.asarray(u, dtype=np.float64) * width - 0.5, np.asarray(v, dtype=np.float64) * height - 0.5
    i0, j0 = np.floor(x), np.floor(y)
    a, b = (x - i0)[..., None], (y - j0)[..., None]
    return ((1 - a) * (1 - b) * texel(texture, level, i0, j0, decode)
            + a * (1 - b) * texel(texture, level, i0 + 1, j0, decode)
            + (1 - a) * b * texel(texture, level, i0, j0 + 1, decode)
            + a * b * texel(texture, level, i0 + 1, j0 + 1, decode))


def level_of_detail(texture, du_dx, dv_dx, du_dy, dv_dy):
    """lambda = log2 of the larger screen-space derivative length of (u, v), in level-0 texels (-inf for 0)."""
    height, width = texture.level(0).shape[:2]
    rho = np.maximum(np.hypot(np.asarray(du_dx) * width, np.asarray(dv_dx) * height),
                     np.hypot(np.asarray(du_dy) * width, np.asarray(dv_dy) * height))
    with np.errstate(divide="ignore"):
        return np.log2(rho)


def sample_texture(texture, u, v, du_dx=0.0, dv_dx=0.0, du_dy=0.0, dv_dy=0.0, decode=None):
    """The texture's colour (N, 4) at (u, v) (N,), with its filter; the derivatives matter for "trilinear" only."""
    u, v = np.atleast_1d(np.asarray(u, dtype=np.float64)), np.atleast_1d(np.asarray(v, dtype=np.float64))
    if texture.filter == "nearest":
        return sample_nearest(texture, 0, u, v, decode)
    if texture.filter == "bilinear":
        return sample_linear(texture, 0, u, v, decode)
    lam = np.broadcast_to(level_of_detail(texture, du_dx, dv_dx, du_dy, dv_dy), u.shape)
    last = texture.level_count - 1
    result = np.empty(u.shape + (4,))
    magnified = lam <= 0.0  # GL_LINEAR on level 0
    result[magnified] = sample_linear(texture, 0, u[magnified], v[magnified], decode)
    beyond = lam >= last
    result[beyond] = sample_linear(texture, last, u[beyond], v[beyond], decode)
    between = ~magnified & ~beyond
    levels = np.floor(np.where(between, lam, 0.0)).astype(int)
    for d in np.unique(levels[between]):
        at = between & (levels == d)
        f = (lam[at] - d)[:, None]
        result[at] = ((1 - f) * sample_linear(texture, d, u[at], v[at], decode)
                      + f * sample_linear(texture, d + 1, u[at], v[at], decode))
    return result


def interpolate(clip, values, width, height, px, py):
    """Perspective-correct values (N, C) of vertex `values` (3, C) at pixel positions, and their d/dx, d/dy.

    A vertex attribute a is N / D with N = sum(s_k a_k), D = sum(s_k), where
    s = inverse(H^T) (px, py, 1) is linear in the pixel position (H as in
    perspective_barycentrics), so dA/dx = (dN/dx - A dD/dx) / D exactly.
    """
    h = np.column_stack([(clip[:, 0] * 0.5 + clip[:, 3] * 0.5) * width,
                         (clip[:, 3] * 0.5 - clip[:, 1] * 0.5) * height,
                         clip[:, 3]])
    m = np.linalg.inv(h.T)
    s = m @ np.vstack([px, py, np.ones_like(px)])  # (3, N)
    d = s.sum(axis=0)[:, None]
    value = (s.T @ values) / d
    derivatives = [((m[:, axis] @ values)[None, :] - value * m[:, axis].sum()) / d for axis in (0, 1)]
    return value, derivatives[0], derivatives[1]


def _parts_of(material):
    """The material as two: its k_a, k_d part and its k_s part (the reference's `lighting` of each)."""
    from raster import Material

    kwargs = dict(shininess=material.shininess, shading=material.shading, model=material.model)
    zero = (0.0, 0.0, 0.0)
    return (Material(ambient=material.ambient, diffuse=material.diffuse, specular=zero, **kwargs),
            Material(ambient=zero, diffuse=zero, specular=material.specular, **kwargs))


def _face_at_pixels(scene, o, face, is_back, rows, cols, vertices):
    """(object o's vertices, material, mesh, face's vertex indices, normal sign (-1 for a back face), pixel
    centres x and y, the corners' clip coordinates): what the colour of one face's pixels starts from."""
    obj, ov = scene.objects[o], vertices[o]
    index = obj.mesh.faces[face]
    return ov, obj.material, obj.mesh, index, -1.0 if is_back else 1.0, cols + 0.5, rows + 0.5, ov.clip[index]


def surface_colour(scene, o, face, is_back, rows, cols, vertices, width, height, lights, decode=None):
    """Linear RGB (N, 3) of one face's pixels under the texture and vertex-colour contract above.

    Only for the lit and unlit kernels of an object with a texture or vertex colours.
    """
    ov, material, mesh, index, sign, px, py, clip = _face_at_pixels(scene, o, face, is_back, rows, cols, vertices)
    colours = mesh.colors[index, :3] if mesh.colors is not None else np.ones((3, 3))
    colour_at_pixel = interpolate(clip, colours, width, height, px, py)[0]
    texture = np.ones((len(rows), 3))
    if material.diffuse_texture is not None:
        uv, d_dx, d_dy = interpolate(clip, mesh.uv[index], width, height, px, py)
        texture = sample_texture(material.diffuse_texture, uv[:, 0], uv[:, 1], d_dx[:, 0], d_dx[:, 1],
                                 d_dy[:, 0], d_dy[:, 1], decode)[:, :3]
    if material.shading == "unlit":
        return material.diffuse * colour_at_pixel * texture
    lam = perspective_barycentrics(clip, width, height, px, py)
    eye = ov.eye[index]
    diffuse_part, specular_part = _parts_of(material)
    if material.shading == "flat":
        geometric = sign * normalize(np.cross(eye[1] - eye[0], eye[2] - eye[0]))
        centre = eye.mean(axis=0)
        ad = lighting(centre, geometric, diffuse_part, lights) * colours.mean(axis=0)
        return texture * ad + lighting(centre, geometric, specular_part, lights)
    if material.shading == "gouraud":
        normals = sign * ov.normals[index]
        ad = lam @ (lighting(eye, normals, diffuse_part, lights) * colours)
        return texture * ad + lam @ lighting(eye, normals, specular_part, lights)
    points = lam @ eye
    smooth = sign * normalize(lam @ ov.normals[index])
    return (texture * colour_at_pixel * lighting(points, smooth, diffuse_part, lights)
            + lighting(points, smooth, specular_part, lights))


def pbr_colour(scene, o, face, is_back, rows, cols, vertices, width, height, lights):
    """Linear RGB (N, 3) of a PBRMaterial's face at the centres of pixels (rows, cols): glTF's textures as
    the specification says (base colour and emission sRGB-decoded, metallic in B and roughness in G of a
    linear map, occlusion in R: 1 + strength (R - 1)), the base colour times the vertex colour, all
    perspective-correct at the pixel, lit by pbr_lighting at the interpolated point and normal."""
    ov, material, mesh, index, sign, px, py, clip = _face_at_pixels(scene, o, face, is_back, rows, cols, vertices)

    def sampled(texture, decode):
        if texture is None:
            return np.ones((len(rows), 3))
        uv, d_dx, d_dy = interpolate(clip, mesh.uv[index], width, height, px, py)
        return sample_texture(texture, uv[:, 0], uv[:, 1], d_dx[:, 0], d_dx[:, 1], d_dy[:, 0], d_dy[:, 1],
                              decode)[:, :3]

    colours = mesh.colors[index, :3] if mesh.colors is not None else np.ones((3, 3))
    base = (material.base_color[:3] * interpolate(clip, colours, width, height, px, py)[0]
            * sampled(material.base_color_texture, srgb_decode))
    metallic_roughness = sampled(material.metallic_roughness_texture, None)
    occlusion = 1.0 + material.occlusion_strength * (sampled(material.occlusion_texture, None)[:, 0] - 1.0)
    emissive = material.emissive * material.emissive_strength * sampled(material.emissive_texture, srgb_decode)
    lam = perspective_barycentrics(clip, width, height, px, py)
    points = lam @ ov.eye[index]
    smooth = sign * normalize(lam @ ov.normals[index])
    return pbr_lighting(points, smooth, base, material.metallic * metallic_roughness[:, 2],
                        material.roughness * metallic_roughness[:, 1], lights, occlusion, emissive)


def render_textured(scene, width, height):
    """`render`, with textures and vertex colours drawn by the contract above (a ReferenceFrame).

    Visibility, depth and normals are render's; the colour of every pixel of an
    object with a diffuse texture or vertex colours, shaded by a lit or unlit
    kernel, is recomputed by surface_colour.
    """
    from dataclasses import replace

    frame = render(scene, width, height)
    vertices = vertex_stage(scene, width, height)
    lights = eye_space_lights(scene)
    linear = frame.linear.copy()
    drawn = np.argwhere(frame.object_id >= 0)
    keys = np.stack([frame.object_id[tuple(drawn.T)], frame.face_id[tuple(drawn.T)], frame.back[tuple(drawn.T)]],
                    axis=1)
    for key in np.unique(keys, axis=0):
        o, f, is_back = int(key[0]), int(key[1]), bool(key[2])
        obj = scene.objects[o]
        if obj.material.shading not in MODULATED_SHADINGS or (
                obj.mesh.colors is None and obj.material.diffuse_texture is None):
            continue
        rows, cols = drawn[np.all(keys == key, axis=1)].T
        linear[rows, cols] = surface_colour(scene, o, f, is_back, rows, cols, vertices, width, height, lights)
    return replace(frame, color=to_unorm8(linear), linear=linear)


# ---- Multisampling, alpha and sRGB ----
#
# The contract (raster/renderer.py's Renderer): coverage and depth per sample at the standard
# positions (Direct3D's and Vulkan's, below, in 1/16 px from the pixel's top-left corner, y down),
# with the fill rule and fixed point of one sample; each face covering some sample is shaded once
# per pixel at the pixel centre (its barycentrics extrapolated there, the normal renormalised) and
# counts for the share of the samples it covers; the background for the rest, unless alpha, where
# the colour is that of the covered samples alone. Depth, ids and normals stay the centre's. Colours
# are averaged in linear light and then written as round(255 clamp(c)), sRGB-encoded (IEC
# 61966-2-1) for color_space "srgb", whose diffuse textures are decoded before filtering.

SAMPLE_POSITIONS = {
    2: [(4, 4), (-4, -4)],
    4: [(-2, -6), (6, -2), (-6, 2), (2, 6)],
    8: [(1, -3), (-1, 3), (5, 1), (-3, -5), (-5, 5), (-7, -1), (3, 7), (7, -7)],
    16: [(1, 1), (-1, -3), (-3, 2), (4, -1), (-5, -2), (2, 5), (5, 3), (3, -5), (-2, 6), (0, -7), (-4, -6),
         (-6, 4), (-8, 0), (7, -4), (6, 7), (-7, -8)],
}  # offsets from the pixel centre in 1/16 px, as the Direct3D 11 specification lists them


def srgb_encode(linear):
    c = np.clip(linear, 0.0, 1.0)
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * c ** (1.0 / 2.4) - 0.055)


def srgb_decode(encoded):
    c = np.asarray(encoded, dtype=np.float64)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def _sample_layer(scene, width, height, vertices, offset):
    """(face key per pixel (H, W, 3) int: object, face, back; -1 object for none, window depth) at one sample."""
    zbuf = np.ones((height, width), dtype=np.float32)
    keys = np.full((height, width, 3), -1, dtype=np.int64)
    for tri in raster_triangles(scene, width, height, vertices, offset):
        box = (slice(tri.y0, tri.y0 + tri.covered.shape[0]), slice(tri.x0, tri.x0 + tri.covered.shape[1]))
        depth32 = tri.window_depth.astype(np.float32)
        wins = tri.covered & (depth32 < zbuf[box])
        zbuf[box][wins] = depth32[wins]
        keys[box][wins] = (tri.obj, tri.face, int(tri.back))
    return keys, zbuf


def face_colour(scene, vertices, lights, key, rows, cols, width, height, window_depth, decode=None):
    """Linear RGB (N, 3) of face key = (object, face, back) shaded at the centres of pixels (rows, cols);
    decode: what texels' values in [0, 1] become before filtering (None: themselves)."""
    o, f, is_back = int(key[0]), int(key[1]), bool(key[2])
    obj, ov = scene.objects[o], vertices[o]
    material = obj.material
    if material.shading == "pbr":
        return pbr_colour(scene, o, f, is_back, rows, cols, vertices, width, height, lights)
    modulated = obj.mesh.colors is not None or material.diffuse_texture is not None
    if modulated and material.shading in MODULATED_SHADINGS:
        return surface_colour(scene, o, f, is_back, rows, cols, vertices, width, height, lights, decode)
    index = obj.mesh.faces[f]
    sign = -1.0 if is_back else 1.0
    lam = perspective_barycentrics(ov.clip[index], width, height, cols + 0.5, rows + 0.5)
    eye = ov.eye[index]
    smooth = sign * normalize(lam @ ov.normals[index])
    if material.shading == "flat":
        geometric = sign * normalize(np.cross(eye[1] - eye[0], eye[2] - eye[0]))
        return np.broadcast_to(lighting(eye.mean(axis=0), geometric, material, lights), (len(rows), 3))
    if material.shading == "gouraud":
        return lam @ lighting(eye, sign * ov.normals[index], material, lights)
    if material.shading == "phong":
        return lighting(lam @ eye, smooth, material, lights)
    if material.shading == "unlit":
        return np.broadcast_to(material.diffuse, (len(rows), 3))
    if material.shading == "normals":
        return 0.5 * smooth + 0.5
    if material.shading == "depth":
        return np.repeat(np.asarray(window_depth, dtype=np.float64)[:, None], 3, axis=1)
    raise ValueError(f"reference: no shading kernel {material.shading!r}")


def render_samples(scene, width, height, samples=1, color_space="linear", alpha=False):
    """`render` under the multisample, alpha and colour-space contract above: a ReferenceFrame whose
    color (and linear) are that contract's, with `alpha` (H, W) uint8 and `sample_keys` (S, H, W, 3)
    the face seen at each sample added."""
    from dataclasses import replace

    decode = srgb_decode if color_space == "srgb" else None
    centre = render(scene, width, height)
    vertices = vertex_stage(scene, width, height)
    lights = eye_space_lights(scene)
    if samples == 1:
        offsets = [(HALF, HALF)]
    else:
        offsets = [(HALF + 16 * dx, HALF + 16 * dy) for dx, dy in SAMPLE_POSITIONS[samples]]
    layers = [_sample_layer(scene, width, height, vertices, offset) for offset in offsets]
    linear = np.zeros((height, width, 3))
    covered = np.zeros((height, width), dtype=np.int64)
    for keys, zbuf in layers:
        hit = keys[:, :, 0] >= 0
        covered += hit
        linear[~hit] += 0.0 if alpha else np.asarray(scene.background)
        drawn = np.argwhere(hit)
        pixel_keys = keys[hit]
        for key in np.unique(pixel_keys, axis=0):
            rows, cols = drawn[np.all(pixel_keys == key, axis=1)].T
            # a DEPTH face's colour is its window depth where it was drawn: the centre, or else its sample
            at_centre = np.all(np.stack([centre.object_id[rows, cols], centre.face_id[rows, cols],
                                         centre.back[rows, cols]], axis=1) == key, axis=1)
            depth = np.where(at_centre, centre.window_depth[rows, cols], zbuf[rows, cols])
            # each sample holds its colour clamped to [0, 1], as an 8-bit colour buffer does, before the average
            linear[rows, cols] += np.clip(face_colour(scene, vertices, lights, key, rows, cols, width, height,
                                                      depth, decode), 0.0, 1.0)
    if alpha:
        linear = np.divide(linear, covered[:, :, None], out=np.zeros_like(linear), where=covered[:, :, None] > 0)
    else:
        linear /= len(offsets)
    encoded = srgb_encode(linear) if color_space == "srgb" else linear
    result = replace(centre, color=to_unorm8(encoded), linear=linear)
    result.alpha = np.floor(255.0 * covered / len(offsets) + 0.5).astype(np.uint8)
    result.sample_keys = np.stack([keys for keys, _ in layers])
    return result



# ---- Shadows ----

def ray_cast_visibility(scene, points, light_position, steps=1e-4):
    """Can the light (x, y, z, w: w = 0 directional) see each world point (N, 3)? True where the segment from
    the point toward it (a ray, for a directional light) meets no triangle of the scene (Moller-Trumbore).

    The segment starts a small distance off the point, so that its own surface does not block it.
    """
    triangles = np.concatenate([(np.column_stack([o.mesh.positions, np.ones(len(o.mesh.positions))])
                                 @ o.transform.T)[:, :3][o.mesh.faces] for o in scene.objects])
    light = np.asarray(light_position, dtype=np.float64)
    if light[3] == 0.0:
        direction = np.broadcast_to(light[:3] / np.linalg.norm(light[:3]), points.shape)
        length = np.full(len(points), np.inf)
    else:
        toward = light[:3] - points
        length = np.linalg.norm(toward, axis=1)
        direction = toward / length[:, None]
    scale = np.abs(triangles).max()
    origins = points + direction * (steps * scale)
    visible = np.ones(len(points), dtype=bool)
    a, edge1, edge2 = triangles[:, 0], triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0]
    for start in range(0, len(points), 256):
        o, d = origins[start:start + 256, None, :], direction[start:start + 256, None, :]
        p = np.cross(d, edge2[None])
        det = np.sum(edge1[None] * p, axis=2)
        with np.errstate(divide="ignore", invalid="ignore"):
            inverse = 1.0 / det
            t_vec = o - a[None]
            u = np.sum(t_vec * p, axis=2) * inverse
            q = np.cross(t_vec, edge1[None])
            v = np.sum(d * q, axis=2) * inverse
            t = np.sum(edge2[None] * q, axis=2) * inverse
        hit = (np.abs(det) > 1e-14) & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 0) \
            & (t < length[start:start + 256, None] - steps * scale)
        visible[start:start + 256] = ~hit.any(axis=1)
    return visible
