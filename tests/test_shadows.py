"""Shadows: shadow-mapped visibility against analytic answers and a ray-cast reference.

A floor under a sphere, lit by one light with no ambient, is black where the light cannot see it: the
shadowed floor pixels are compared with the disc, ellipse or scaled disc the sphere's silhouette casts
(a ray from the floor point toward the light meets the sphere), and, for any scene, with
reference.ray_cast_visibility (is the segment from the point to the light blocked by a triangle?).
"""

import numpy as np
import pytest

import raster
import reference
from test_copies import frozen_arrays  # the arrays reachable through dicts, tuples and lists
from raster import Camera, Light, LightError, Material, PBRMaterial, RasterTypeError, Renderer, Scene, primitives

WIDTH, HEIGHT = 160, 120
RADIUS, CENTRE = 0.7, np.array([0.0, 1.0, 0.0])
CAMERA = Camera.perspective(45.0, 1.0, 30.0, eye=(0.0, 4.5, 5.5), target=(0.0, 0.0, 0.0))


def matte(diffuse, shading, double_sided=False):
    """A Material of k_d `diffuse` and no ambient, or for "pbr" a rough dielectric PBRMaterial of that base colour."""
    if shading == "pbr":
        return PBRMaterial(base_color=diffuse, metallic=0.0, roughness=1.0, double_sided=double_sided)
    return Material(ambient=(0, 0, 0), diffuse=diffuse, double_sided=double_sided, shading=shading)


def floor_scene(light, shading="phong", sphere=True, shadows=True, subdivisions=4):
    light = Light(position=light, ambient=(0, 0, 0), specular=(0, 0, 0), shadows=shadows, shadow_softness=1.0)
    scene = Scene(camera=CAMERA, lights=[light], background=(0.3, 0.3, 0.3))
    scene.add(primitives.plane(size=(12.0, 12.0), divisions=(6, 6)), matte((1, 1, 1), shading))
    if sphere:
        transform = np.diag([RADIUS, RADIUS, RADIUS, 1.0])
        transform[:3, 3] = CENTRE
        scene.add(primitives.icosphere(subdivisions), matte((0.8, 0.2, 0.2), shading), transform)
    return scene


def floor_points(frame, scene):
    """World positions (H, W, 3) of the pixels' centres from the depth AOV, and where the floor is seen."""
    view_from_world = scene.camera.view_from_world
    clip_from_view = scene.camera.clip_from_view(WIDTH, HEIGHT)
    ys, xs = np.mgrid[0:HEIGHT, 0:WIDTH] + 0.5
    ndc_x, ndc_y = xs / WIDTH * 2 - 1, 1 - ys / HEIGHT * 2
    depth = frame.depth.astype(np.float64)
    eye = np.stack([ndc_x * depth / clip_from_view[0, 0], ndc_y * depth / clip_from_view[1, 1], -depth,
                    np.ones_like(depth)], axis=-1)
    world = eye @ np.linalg.inv(view_from_world).T
    return world[..., :3], frame.object_id == 0


def blocked_by_sphere(points, toward_light):
    """Does the ray (segment, for a point light's) from each point toward the light meet the sphere?"""
    to_centre = CENTRE - points
    length = np.linalg.norm(toward_light, axis=-1, keepdims=True)
    direction = toward_light / length
    along = np.sum(to_centre * direction, axis=-1)
    closest = np.linalg.norm(to_centre - along[..., None] * direction, axis=-1)
    return (closest < RADIUS) & (along > 0) & (along < length[..., 0])


def near_a_change(mask, pixels=2):
    """Pixels within `pixels` of where `mask` changes (the rim the test leaves out)."""
    edge = np.zeros_like(mask)
    for dy in range(-pixels, pixels + 1):
        for dx in range(-pixels, pixels + 1):
            edge |= np.roll(np.roll(mask, dy, 0), dx, 1) != mask
    return edge


@pytest.mark.parametrize("light, expected_shape", [
    ((0.0, 1.0, 0.0, 0.0), "disc"),         # straight down: a disc of the sphere's radius
    ((0.5, 1.0, -0.3, 0.0), "ellipse"),     # tilted: an ellipse
    ((0.4, 3.2, 0.3, 1.0), "scaled disc"),  # a point light above: the disc scaled by similar triangles
])
def test_the_shadow_of_a_sphere_is_its_silhouette_cast_on_the_floor(light, expected_shape):
    scene = floor_scene(light)
    frame = raster.render(scene, WIDTH, HEIGHT)
    points, floor = floor_points(frame, scene)
    position = np.array(light[:3], dtype=float)
    toward = np.broadcast_to(position * 1e6 if light[3] == 0 else position - points, points.shape)
    expected = blocked_by_sphere(points, toward) & floor
    plain = raster.render(floor_scene(light, shadows=False), WIDTH, HEIGHT).color.astype(int)
    # no ambient: shadowed floor is black; lit floor is as bright as without shadows
    shadowed = floor & (frame.color.max(axis=2) == 0) & (plain.max(axis=2) > 20)
    lit = floor & (np.abs(frame.color.astype(int) - plain).max(axis=2) <= 1) & (plain.max(axis=2) > 20)
    sure = floor & ~near_a_change(expected) & (plain.max(axis=2) > 20)
    assert expected[sure].sum() > 100, f"the {expected_shape} must be on screen"
    assert (~expected[sure]).sum() > 1000
    assert np.array_equal(shadowed[sure], expected[sure])
    assert np.array_equal(lit[sure], ~expected[sure])


def test_a_lit_sphere_shows_no_acne():
    light = (0.3, 1.0, 0.6, 0.0)
    on = raster.render(floor_scene(light), WIDTH, HEIGHT, aovs=("normals",))
    off = raster.render(floor_scene(light, shadows=False), WIDTH, HEIGHT, aovs=("normals",))
    # the sphere's pixels facing the light (away from the terminator) are as lit as without shadows
    world_normals = on.normals @ CAMERA.view_from_world[:3, :3]
    direction = np.array(light[:3]) / np.linalg.norm(light[:3])
    facing = (on.object_id == 1) & (world_normals @ direction > 0.2)
    assert facing.sum() > 200
    difference = np.abs(on.color.astype(int) - off.color.astype(int)).max(axis=2)
    assert difference[facing].max() <= 1


@pytest.mark.parametrize("light", [(0.2, 1.0, 0.4, 0.0), (0.3, 2.5, 0.2, 1.0)])
def test_a_floor_with_nothing_above_it_is_lit_everywhere(light):
    on = raster.render(floor_scene(light, sphere=False), WIDTH, HEIGHT)
    off = raster.render(floor_scene(light, sphere=False, shadows=False), WIDTH, HEIGHT)
    assert np.abs(on.color.astype(int) - off.color.astype(int)).max() <= 1


@pytest.mark.slow  # ray casting each pixel against the scene's 1,364 triangles: 4-6 s each
@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong", "pbr"])
@pytest.mark.parametrize("light", [(0.5, 1.0, -0.3, 0.0), (0.4, 3.2, 0.3, 1.0)])
def test_shadow_mapping_agrees_with_ray_casting(shading, light, subdivisions=3):
    scene = floor_scene(light, shading=shading, subdivisions=subdivisions)
    transform = np.eye(4)
    transform[:3, 3] = (1.2, 0.45, 0.9)
    scene.add(primitives.box(size=(0.6, 0.9, 0.6)), matte((0.2, 0.5, 0.9), shading, double_sided=True), transform)
    frame = raster.render(scene, WIDTH, HEIGHT)
    plain = raster.render(_without_shadows(scene), WIDTH, HEIGHT)
    points, _ = floor_points(frame, scene)
    # the pixels the light reaches without shadows: shadowed where they are dark with them
    brightness, brightness_without = frame.color.max(axis=2), plain.color.max(axis=2)
    compared = (frame.object_id >= 0) & (brightness_without > 30)
    blocked = np.zeros_like(compared)
    blocked[compared] = ~reference.ray_cast_visibility(scene, points[compared], light)
    shadowed = compared & (brightness < 0.5 * brightness_without)
    # away from a shadow's rim (2 pixels, where the filter softens it) every pixel agrees, up to the contact
    # of the box with the floor, where a shadow must start within the bias's few texels
    sure = compared & ~near_a_change(blocked)
    assert sure.sum() > 5000 and blocked[sure].sum() > 200
    assert (shadowed == blocked)[compared].mean() > 0.99
    assert np.array_equal(shadowed[sure], blocked[sure]), f"{(shadowed != blocked)[sure].sum()} pixels disagree"


def test_shadow_mapping_of_a_coarse_sphere_under_a_point_light_agrees_with_ray_casting():
    """The fast loop's twin of the test above: one light (six maps) and kernel, the sphere subdivided once."""
    test_shadow_mapping_agrees_with_ray_casting("phong", (0.4, 3.2, 0.3, 1.0), subdivisions=1)


def test_a_shadow_starts_where_its_caster_meets_the_floor():
    # close up on a card standing on the floor, lit from 45 degrees: a pixel is about four map texels wide, so
    # a bias or offset of more than the few texels the module promises shows as a gap the ray caster has not
    # (a card, since a solid's shadow starts at its side toward the light, hiding any gap)
    light = (1.0, 1.0, 0.3, 0.0)
    scene = Scene(camera=Camera.perspective(45.0, 0.1, 10.0, eye=(-1.0, 0.9, 0.9), target=(-0.3, 0.0, 0.0)),
                  lights=[Light(position=light, ambient=(0, 0, 0), specular=(0, 0, 0), shadows=True)])
    scene.add(primitives.plane(size=(4.0, 4.0)), Material(ambient=(0, 0, 0), diffuse=(1, 1, 1)))
    card = np.array([[0.0, -1.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.2], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]])
    scene.add(primitives.plane(size=(0.4, 0.4)), Material(ambient=(0, 0, 0), diffuse=(0.2, 0.5, 0.9),
                                                          double_sided=True), card)
    frame = raster.render(scene, WIDTH, HEIGHT)
    points, floor = floor_points(frame, scene)
    blocked = np.zeros_like(floor)
    blocked[floor] = ~reference.ray_cast_visibility(scene, points[floor], light)
    shadowed = floor & (frame.color.max(axis=2) == 0)
    sure = floor & ~near_a_change(blocked, pixels=1)
    assert blocked[sure].sum() > 500 and (~blocked[sure]).sum() > 1000
    assert np.array_equal(shadowed[sure], blocked[sure]), f"{(shadowed != blocked)[sure].sum()} pixels disagree"


def _without_shadows(scene):
    copy = Scene(camera=scene.camera, background=scene.background,
                 lights=[Light(position=l.position, ambient=l.ambient, diffuse=l.diffuse, specular=l.specular,
                               attenuation=l.attenuation, space=l.space) for l in scene.lights])
    for o in scene.objects:
        copy.add(o.mesh, o.material, o.transform)
    return copy


@pytest.mark.parametrize("light", [(0.3, 1.0, 0.2, 0.0), (0.4, 3.2, 0.3, 1.0)])
def test_a_turning_camera_renders_no_shadow_map_again(light):
    # a scene the camera sees whole: the directional map's fit is its bounds whatever the view
    scene = floor_scene(light)
    scene.objects[0].transform = np.diag([0.25, 1.0, 0.25, 1.0])
    renderer = Renderer(WIDTH, HEIGHT)
    first = renderer.render(scene)
    drawn = []
    original = Renderer.depth_map
    try:
        Renderer.depth_map = lambda self, *a: (drawn.append(1), original(self, *a))[1]
        for degrees in (20, 40, 60):
            scene.camera = CAMERA.orbited(degrees)
            renderer.render(scene)
        assert drawn == []
        scene.camera = CAMERA
        assert np.array_equal(renderer.render(scene).color, first.color)
        moved = np.diag([RADIUS, RADIUS, RADIUS, 1.0])
        moved[:3, 3] = CENTRE + (0.3, 0.0, 0.0)
        scene.objects[1].transform = moved
        renderer.render(scene)
        assert len(drawn) == (1 if light[3] == 0 else 6)  # the sphere moved: its light's maps are drawn again
    finally:
        Renderer.depth_map = original


def test_the_maps_are_held_once_and_kept_as_lights_come_and_go():
    # The maps live in one array (Shadows.depth), drawn into in place: no second copy is kept. When a light
    # comes or goes, the maps still valid are moved into the new array, not drawn again; and every frame is
    # the frame a new renderer draws. Three resolutions: a smaller map is drawn into a buffer of its size.
    dark = dict(ambient=(0, 0, 0), specular=(0, 0, 0), shadows=True)
    key = Light(position=(0.3, 1.0, 0.2, 0.0), shadow_resolution=256, **dark)
    fill = Light(position=(-0.5, 1.0, 0.4, 0.0), diffuse=(0.3, 0.3, 0.3), shadow_resolution=128, **dark)
    lamp = Light(position=(0.4, 3.2, 0.3, 1.0), diffuse=(0.4, 0.4, 0.4), shadow_resolution=64, **dark)
    other = Light(position=(0.6, 1.0, -0.3, 0.0), diffuse=(0.5, 0.5, 0.5), shadow_resolution=256, **dark)
    scene = floor_scene((0.3, 1.0, 0.2, 0.0))
    drawn = []
    original = Renderer.depth_map
    try:
        Renderer.depth_map = lambda self, *a: (drawn.append(1), original(self, *a))[1]
        # a light added, removed, kept; two of one resolution swapped (the same layout, each map elsewhere);
        # one light twice (its maps drawn once)
        for steps in ((([key, fill], 2), ([key, fill, lamp], 6), ([fill, lamp], 0), ([fill, lamp], 0),
                       ([key, fill, lamp], 1)),
                      (([key, other], 2), ([other, key], 0), ([key, key], 0)),
                      (([lamp, lamp], 6),)):
            renderer = Renderer(WIDTH, HEIGHT)
            for lights, redrawn in steps:
                scene.lights = lights
                drawn.clear()
                frame = renderer.render(scene)
                assert len(drawn) == redrawn, [light.shadow_resolution for light in lights]
                maps = sum(6 if light.position[3] else 1 for light in lights)
                largest = max(light.shadow_resolution for light in lights)
                held = [a for a in frozen_arrays(vars(renderer._shadows)) if a.dtype == np.float32 and a.size]
                assert [a.shape for a in held] == [(maps, largest, largest)]
                np.testing.assert_array_equal(frame.color, Renderer(WIDTH, HEIGHT).render(scene).color)
    finally:
        Renderer.depth_map = original


def test_a_map_drawn_over_in_place_and_cut_short_is_not_taken_as_kept():
    # The sphere moves, so its light's map is drawn again in place; that draw is interrupted halfway. When
    # the sphere moves back, the map's old key is not taken as kept: it is drawn again, not the half-drawn.
    scene = floor_scene((0.3, 1.0, 0.2, 0.0))
    renderer = Renderer(WIDTH, HEIGHT)
    renderer.render(scene)
    home = scene.objects[1].transform
    moved = home.copy()
    moved[0, 3] += 0.3
    scene.objects[1].transform = moved
    original = Renderer.depth_map

    def cut_short(self, geometry, transforms, out, projection):
        out[: out.shape[0] // 2] = 0.0  # a half-drawn map: everything under half of it in shadow
        raise KeyboardInterrupt

    try:
        Renderer.depth_map = cut_short
        with pytest.raises(KeyboardInterrupt):
            renderer.render(scene)
    finally:
        Renderer.depth_map = original
    scene.objects[1].transform = home
    np.testing.assert_array_equal(renderer.render(scene).color, Renderer(WIDTH, HEIGHT).render(scene).color)


def test_lights_without_shadows_render_as_before():
    light = (0.3, 1.0, 0.2, 0.0)
    scene = floor_scene(light, shadows=False)
    scene.lights = list(scene.lights) + [Light(position=(0, 3, 0, 1), diffuse=(0.3, 0.3, 0.3), shadows=True)]
    frame = raster.render(scene, WIDTH, HEIGHT)
    assert frame.color.shape == (HEIGHT, WIDTH, 3)  # the second light's shadow does not touch the first's terms
    alone = floor_scene(light, shadows=False)
    alone.lights = list(alone.lights) + [Light(position=(0, 3, 0, 1), diffuse=(0.3, 0.3, 0.3))]
    differs = np.abs(frame.color.astype(int) - raster.render(alone, WIDTH, HEIGHT).color.astype(int)).max(axis=2)
    assert 0 < (differs > 1).sum() < 0.2 * WIDTH * HEIGHT


@pytest.mark.parametrize("arguments, error, pattern", [
    (dict(shadows=1), RasterTypeError, r"Light.shadows must be True or False; got 1"),
    (dict(shadows="yes"), RasterTypeError, r"Light.shadows must be True or False"),
    (dict(shadow_resolution=1000), LightError, r"power of two from 16 to 8192 .*; got 1000"),
    (dict(shadow_resolution=8), LightError, r"power of two from 16 to 8192"),
    (dict(shadow_resolution=16384), LightError, r"power of two from 16 to 8192"),
    (dict(shadow_resolution=2048.0), RasterTypeError, r"shadow_resolution must be an integer"),
    (dict(shadow_softness=-1), LightError, r"shadow_softness must be from 0 to 8 texels"),
    (dict(shadow_softness=float("nan")), LightError, r"shadow_softness must be finite"),
])
def test_bad_shadow_settings_are_clear_errors(arguments, error, pattern):
    with pytest.raises(error, match=pattern):
        Light(**arguments)
    light = Light()
    with pytest.raises(error, match=pattern):
        setattr(light, *next(iter(arguments.items())))
