"""The "pbr" kernel: PBRMaterial drawn by glTF 2.0's metallic-roughness BRDF, against the float64 reference
(tests/reference.py's pbr_colour: the specification's formulas term by term, its textures sampled by the
reference sampler), pixel by pixel, with every factor, map, light kind, vertex colours, back faces,
multisampling and both colour spaces; and what its contract says in closed form (a rough white dielectric
lit head-on is 0.97 of the Lambert term; emission adds once; occlusion scales the ambient alone)."""

import numpy as np
import pytest

import raster
import reference
from compare import assert_colours_match, compare_to_reference
from raster import Camera, Light, Material, Mesh, PBRMaterial, Scene, Texture, primitives
from scenes import grid_mesh

WIDTH, HEIGHT = 96, 72
CAMERA = Camera.perspective(40.0, 0.5, 20.0, eye=(0.0, 0.4, 4.0), target=(0.0, 0.0, 0.0))
LIGHTS = [Light(position=(1.0, 2.0, 3.0, 0.0), ambient=(0.05, 0.05, 0.05), diffuse=(0.9, 0.85, 0.8)),
          Light(position=(-2.0, 1.0, 1.5, 1.0), ambient=(0.02, 0.03, 0.04), diffuse=(0.6, 0.7, 1.0),
                attenuation=(1.0, 0.1, 0.02))]


def spheres(materials, lights=LIGHTS, mesh=None):
    """One sphere per material in a row across the frame."""
    scene = Scene(camera=CAMERA, lights=lights, background=(0.1, 0.1, 0.12))
    mesh = mesh if mesh is not None else primitives.uv_sphere(24, 48)
    for k, material in enumerate(materials):
        transform = np.diag([0.55, 0.55, 0.55, 1.0])
        transform[0, 3] = 1.2 * (k - (len(materials) - 1) / 2)
        scene.add(mesh, material, transform)
    return scene


def noise_texture(seed, shape=(16, 16, 3), low=0, high=256, **sampling):
    rng = np.random.default_rng(seed)
    return Texture(rng.integers(low, high, shape, dtype=np.uint8), **sampling)


@pytest.mark.parametrize("metallic, roughness", [(0.0, 1.0), (0.0, 0.3), (1.0, 0.5), (0.5, 0.08), (1.0, 0.02)])
def test_factors_alone_match_the_reference(metallic, roughness):
    scene = spheres([PBRMaterial(base_color=(0.9, 0.5, 0.2), metallic=metallic, roughness=roughness),
                     PBRMaterial(base_color=(0.2, 0.6, 0.9, 1.0), metallic=metallic, roughness=roughness,
                                 emissive=(0.05, 0.0, 0.1), emissive_strength=2.0),
                     Material(diffuse=(0.7, 0.7, 0.7))])  # beside the lecture's Material in one frame
    frame = raster.render(scene, WIDTH, HEIGHT, aovs=("normals",))
    assert compare_to_reference(frame, reference.render(scene, WIDTH, HEIGHT)) > 1500


def test_every_map_with_vertex_colours_matches_the_reference():
    mesh = grid_mesh(6)
    rng = np.random.default_rng(7)
    mesh = Mesh(mesh.positions, mesh.faces, uv=mesh.positions[:, :2] * 1.7 + 0.2, colors=rng.uniform(0.5, 1.0, (len(mesh.positions), 3)))
    material = PBRMaterial(base_color=(1.0, 0.9, 0.8), metallic=0.8, roughness=0.9,
                           base_color_texture=noise_texture(1, filter="trilinear"),
                           metallic_roughness_texture=noise_texture(2, (8, 8, 3), 40, 256, filter="bilinear"),
                           occlusion_texture=noise_texture(3, (8, 8, 3), filter="nearest", wrap="mirror"),
                           occlusion_strength=0.7, emissive=(0.2, 0.1, 0.0),
                           emissive_texture=noise_texture(4, (4, 4, 3), filter="bilinear", wrap="clamp"))
    scene = Scene(camera=Camera.perspective(50.0, 0.5, 20.0, eye=(0.3, -1.2, 2.4), target=(0.0, 0.0, 0.0)),
                  lights=LIGHTS, background=(0.0, 0.0, 0.0))
    scene.add(mesh, material)
    frame = raster.render(scene, WIDTH, HEIGHT)
    ref = reference.render(scene, WIDTH, HEIGHT)
    assert compare_to_reference(frame, ref) > 2500
    assert len(np.unique(frame.color.reshape(-1, 3), axis=0)) > 1000  # the maps show


def test_each_map_changes_what_it_should_and_nothing_else():
    """Occlusion scales the ambient term alone; emission adds; the metallic-roughness map's R is unread."""
    grey = Texture(np.full((2, 2, 3), 128, np.uint8), filter="nearest")
    light = [Light(position=(0.0, 0.0, 1.0, 0.0), ambient=(0.3, 0.3, 0.3), diffuse=(0.0, 0.0, 0.0))]
    plain = raster.render(spheres([PBRMaterial(base_color=(0.5, 0.5, 0.5))], light), WIDTH, HEIGHT)
    occluded = raster.render(spheres([PBRMaterial(base_color=(0.5, 0.5, 0.5), occlusion_texture=grey)], light),
                             WIDTH, HEIGHT)
    drawn = plain.object_id >= 0
    # ambient only: 0.3 * 0.5 = 0.15 -> 38; occluded by 128 / 255 at strength 1: 0.0753 -> 19
    assert set(np.unique(plain.color[drawn])) == {38} and set(np.unique(occluded.color[drawn])) == {19}
    red_only = Texture(np.dstack([np.full((2, 2), 255, np.uint8), np.zeros((2, 2), np.uint8),
                                  np.zeros((2, 2), np.uint8)]), filter="nearest")
    # roughness (G) and metallic (B) 0: only R is 255, which glTF leaves unused
    unread = raster.render(spheres([PBRMaterial(base_color=(0.5, 0.5, 0.5), metallic_roughness_texture=red_only)],
                                   LIGHTS), WIDTH, HEIGHT)
    smooth = raster.render(spheres([PBRMaterial(base_color=(0.5, 0.5, 0.5), metallic=0.0, roughness=0.0)], LIGHTS),
                           WIDTH, HEIGHT)
    assert np.array_equal(unread.color, smooth.color)
    glowing = raster.render(spheres([PBRMaterial(base_color=(0.0, 0.0, 0.0), emissive=(1.0, 0.5, 0.25),
                                                 emissive_strength=0.5)], light), WIDTH, HEIGHT)
    # black, rough dielectric: ambient 0; emission (0.5, 0.25, 0.125) in linear light -> 128, 64, 32
    assert np.array_equal(np.unique(glowing.color[drawn], axis=0), [[128, 64, 32]])


def test_a_rough_white_dielectric_head_on_is_0_97_of_lambert():
    scene = Scene(camera=Camera.orthographic(left=-1.0, right=1.0, bottom=-1.0, top=1.0, eye=(0.0, 0.0, 2.0), target=(0.0, 0.0, 0.0)),
                  lights=[Light(position=(0.0, 0.0, 1.0, 0.0), ambient=(0.0, 0.0, 0.0), diffuse=(0.5, 0.5, 0.5))])
    scene.add(primitives.plane(size=(4.0, 4.0)), PBRMaterial(base_color=(1.0, 1.0, 1.0), metallic=0.0,
                                                            roughness=1.0), np.array(
        [[1.0, 0, 0, 0], [0, 0, -1.0, 0], [0, 1.0, 0, 0], [0, 0, 0, 1.0]]))
    frame = raster.render(scene, 16, 16)
    # f pi = 0.97 at n = l = v, times I_d = 0.5: 0.485 -> round(255 * 0.485) = 124 (Lambert's 0.5 is 128)
    assert np.array_equal(np.unique(frame.color.reshape(-1, 3), axis=0), [[124, 124, 124]])


@pytest.mark.parametrize("double_sided", [True, False])
def test_a_double_sided_material_lights_its_back_faces_with_the_normal_flipped(double_sided):
    # the far half of a sphere seen from the open side: back faces fill the middle, drawn only double-sided
    sphere = primitives.uv_sphere(16, 32)
    keep = sphere.positions[sphere.faces].mean(axis=1)[:, 2] < 0.0
    bowl = Mesh(sphere.positions, sphere.faces[keep], normals=sphere.normals)
    scene = spheres([PBRMaterial(base_color=(0.8, 0.8, 0.3), metallic=0.2, roughness=0.35,
                                 double_sided=double_sided)], mesh=bowl)
    scene.camera = Camera.perspective(40.0, 0.5, 20.0, eye=(0.3, 0.2, 2.5), target=(0.0, 0.0, -0.3))
    frame = raster.render(scene, WIDTH, HEIGHT)
    ref = reference.render(scene, WIDTH, HEIGHT)
    if double_sided:
        assert ref.back.sum() > 800 and compare_to_reference(frame, ref) > 800
    else:  # culled, as glTF's single-sided material is
        assert (ref.object_id < 0).all() and (frame.object_id < 0).all()


@pytest.mark.slow  # the float64 reference at 4 samples a pixel
@pytest.mark.parametrize("samples, color_space", [(1, "srgb"), (4, "linear"), (4, "srgb")])
def test_multisampled_and_srgb_frames_match_the_reference(samples, color_space):
    textured = primitives.uv_sphere(16, 32)
    scene = spheres([PBRMaterial(base_color=(1.0, 1.0, 1.0), metallic=0.3, roughness=0.45,
                                 base_color_texture=noise_texture(5, (8, 16, 3), filter="trilinear")),
                     PBRMaterial(base_color=(0.3, 0.9, 0.4), metallic=1.0, roughness=0.25)], mesh=textured)
    frame = raster.render(scene, WIDTH, HEIGHT, samples=samples, color_space=color_space)
    assert_colours_match(frame, reference.render_samples(scene, WIDTH, HEIGHT, samples, color_space=color_space))


def test_base_colour_and_emission_maps_are_srgb_whatever_the_output():
    """glTF's base colour texture is sRGB-encoded: 188 is 0.5 linear in a linear frame too (an unlit-like
    check: no light, ambient 1, so the colour is the decoded base colour itself)."""
    texel = Texture(np.full((2, 2, 3), 188, np.uint8), filter="nearest")
    light = [Light(position=(0.0, 0.0, 1.0, 0.0), ambient=(1.0, 1.0, 1.0), diffuse=(0.0, 0.0, 0.0))]
    scene = spheres([PBRMaterial(base_color_texture=texel, roughness=1.0, metallic=0.0)], light)
    linear = raster.render(scene, 32, 24, color_space="linear")
    drawn = linear.object_id >= 0
    decoded = reference.srgb_decode(188 / 255.0)
    assert np.unique(linear.color[drawn]).tolist() == [round(255 * float(decoded))]
    srgb = raster.render(scene, 32, 24, color_space="srgb")
    assert np.unique(srgb.color[drawn]).tolist() == [188]


def test_a_textured_pbr_material_needs_uv():
    mesh = primitives.icosphere(1)
    bare = Mesh(mesh.positions, mesh.faces)
    with pytest.raises(raster.RasterValueError, match="metallic_roughness_texture.*no uv"):
        Scene().add(bare, PBRMaterial(metallic_roughness_texture=noise_texture(1)))



@pytest.mark.parametrize("change, pattern", [({"normal_texture": np.full((2, 2, 3), 128, np.uint8)}, "normal_texture"),
                                             ({"alpha_mode": "blend"}, "alpha_mode is 'blend'")])
def test_what_is_not_drawn_yet_is_refused_not_drawn_as_something_else(change, pattern):
    scene = spheres([PBRMaterial()])
    for name, value in change.items():
        setattr(scene.objects[0].material, name, value)
    with pytest.raises(raster.RasterValueError, match=pattern):
        raster.render(scene, 16, 16)
