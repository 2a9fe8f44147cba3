"""Scene files: cameras by pose or intrinsics, diffuse textures and their sampling, and assets (asset = true)."""

import textwrap
import warnings

import imageio.v3 as iio
import numpy as np
import pytest

import assets
import raster
from raster import SceneFileError, load_scene

POSE = [[0.0, 0.0, 1.0, 4.0], [0.0, 1.0, 0.0, 1.0], [-1.0, 0.0, 0.0, 0.5], [0.0, 0.0, 0.0, 1.0]]
QUAD = 'mesh = "quad.obj"\n'


def load(folder, text):
    path = folder / "scene.toml"
    path.write_text(textwrap.dedent(text))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # what a file holds that raster does not draw: test_asset.py
        return load_scene(path)


def failure(folder, text):
    path = folder / "scene.toml"
    path.write_text(textwrap.dedent(text))
    with pytest.raises(SceneFileError) as caught, warnings.catch_warnings():
        warnings.simplefilter("ignore")
        load_scene(path)
    message = str(caught.value)
    assert "\n" not in message and message.startswith(f"{path}: ")
    return message.removeprefix(f"{path}: ")


def toml_matrix(matrix):
    return "[" + ", ".join("[" + ", ".join(repr(float(v)) for v in row) + "]" for row in matrix) + "]"


@pytest.fixture
def folder(tmp_path):
    (tmp_path / "quad.obj").write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
                                       "f 1/1 2/2 3/3\nf 1/1 3/3 4/4\n")
    (tmp_path / "textures").mkdir()
    iio.imwrite(tmp_path / "textures" / "q.png", assets.QUADRANTS)
    assets.write_three_meshes_glb(tmp_path / "three.glb")
    assets.write_two_material_obj(tmp_path)
    return tmp_path


# ---- cameras ----

def test_a_camera_placed_by_its_pose(folder):
    scene, _, _ = load(folder, f"""
        [camera]
        pose = {toml_matrix(POSE)}
        fovy = 35.0
        far = 50.0
        [[objects]]
        {QUAD}""")
    assert np.allclose(scene.camera.world_from_camera, POSE, atol=1e-12)
    assert scene.camera.params["fovy"] == 35.0 and scene.camera.far == 50.0


def test_a_camera_from_intrinsics_takes_the_render_size(folder):
    scene, width, height = load(folder, f"""
        [render]
        width = 320
        height = 240
        [camera]
        intrinsics = {{ fx = 300, fy = 310.5, cx = 150.25, cy = 130 }}
        pose = {toml_matrix(POSE)}
        convention = "opencv"
        near = 0.2
        [[objects]]
        {QUAD}""")
    assert np.allclose(scene.camera.intrinsics(width, height), [[300, 0, 150.25], [0, 310.5, 130], [0, 0, 1]])
    assert np.allclose(scene.camera.world_from_camera @ np.diag([1, -1, -1, 1]), POSE, atol=1e-12)
    assert scene.camera.near == 0.2


@pytest.mark.parametrize("camera, expected", [
    ("intrinsics = { fx = 300, fy = 300, cy = 10 }", "camera.intrinsics: needs fx, fy, cx and cy (pixels); cx missing"),
    ("intrinsics = { fx = 0, fy = 300, cx = 5, cy = 10 }", "camera.intrinsics.fx: must be > 0 (pixels); got 0.0"),
    ("intrinsics = { fx = 3, fy = 3, cx = 5, cy = 10, width = 0 }", "camera.intrinsics.width: must be a positive "
                                                                     "integer; got 0"),
    ("intrinsics = { fx = 3, fy = 3, cx = 5, cy = 10, skew = 0 }", "camera.intrinsics.skew: unknown key; expected "
                                                                    "one of fx, fy, cx, cy, width, height"),
    ("intrinsics = { fx = 3, fy = 3, cx = 5, cy = 10 }\nconvention = 'ros'", "camera.convention: must be one of "
                                                                             "'opencv', 'opengl'; got 'ros'"),
    ("intrinsics = { fx = 3, fy = 3, cx = 5, cy = 10 }\nfovy = 30.0", "camera.fovy: unknown key; expected one of "
                                                                      "intrinsics, pose, convention, near, far"),
    ("pose = [[2.0, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]", "camera.pose: must be a rigid transform"),
    ("pose = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]", "camera.pose: must be a 4x4 matrix; got shape (3, 3)"),
    ("pose = [[1.0, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]\neye = [0, 0, 3]",
     "camera.eye: unknown key; expected one of pose, fovy, aspect, near, far"),
    ("pose = [[1.0, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]\nfovy = 190.0",
     "camera.fovy: must be in (0, 180) degrees; got 190.0"),
])
def test_camera_mistakes_name_their_key(folder, camera, expected):
    message = failure(folder, f"[camera]\n{camera}\n[[objects]]\n{QUAD}")
    assert message.startswith(expected), message


def test_a_frustum_projection(folder):
    scene, _, _ = load(folder, f"""
        [camera]
        projection = "frustum"
        left = -0.1
        right = 0.2
        [[objects]]
        {QUAD}""")
    assert scene.camera.projection == "frustum" and scene.camera.params["right"] == 0.2


# ---- textures ----

def test_a_diffuse_texture_is_read_relative_to_the_scene_file_with_its_sampling(folder):
    scene, _, _ = load(folder, f"""
        [[objects]]
        {QUAD}
        [objects.material]
        diffuse_texture = "textures/q.png"
        [objects.material.texture]
        filter = "nearest"
        wrap = "mirror"
        """)
    texture = scene.objects[0].material.diffuse_texture
    assert np.array_equal(texture.image[..., :3], assets.QUADRANTS)
    assert (texture.filter, texture.wrap) == ("nearest", "mirror")
    assert texture.source == str(folder / "textures" / "q.png")


def test_a_mesh_files_texture_is_kept_under_the_keys_written_and_resampled(folder):
    scene, _, _ = load(folder, """
        [[objects]]
        mesh = { path = "two.obj", asset = true }
        [objects.material]
        diffuse = [0.5, 0.5, 0.5]
        [objects.material.texture]
        filter = "bilinear"
        """.replace('[objects.material.texture]\n        filter = "bilinear"\n', ""))
    painted = [o for o in scene.objects if o.mesh.name == "painted"][0]
    assert painted.material.diffuse.tolist() == [0.5, 0.5, 0.5] and painted.material.shininess == 64.0
    assert np.array_equal(painted.material.diffuse_texture.image[..., :3], assets.QUADRANTS)
    message = failure(folder, """
        [[objects]]
        mesh = { path = "two.obj", asset = true }
        [objects.material.texture]
        filter = "bilinear"
        """)
    # the texture table applies to every part: the untextured one has no texture to sample
    assert message == ("objects[0].material.texture: no texture to sample: give diffuse_texture (or a mesh file "
                       "with one)")


@pytest.mark.parametrize("material, expected", [
    ('diffuse_texture = "textures/missing.png"', "objects[0].material.diffuse_texture: no such file: "),
    ('diffuse_texture = "quad.obj"', "objects[0].material.diffuse_texture: cannot read "),
    ("diffuse_texture = 3", "objects[0].material.diffuse_texture: must be an image file path; got 3 (integer)"),
    ('diffuse_texture = "textures/q.png"\n[objects.material.texture]\nfilter = "linear"',
     "objects[0].material.texture.filter: must be one of 'nearest', 'bilinear', 'trilinear'; got 'linear' (string)"),
    ('diffuse_texture = "textures/q.png"\n[objects.material.texture]\nclamp = true',
     "objects[0].material.texture.clamp: unknown key; expected one of filter, wrap"),
    ('[objects.material.texture]\nwrap = "clamp"', "objects[0].material.texture: no texture to sample"),
])
def test_texture_mistakes_name_their_key(folder, material, expected):
    message = failure(folder, f"[[objects]]\n{QUAD}[objects.material]\n{material}\n")
    assert message.startswith(expected), message


def test_a_texture_needs_a_mesh_with_uv(folder):
    message = failure(folder, """
        [[objects]]
        mesh = { primitive = "tetra_sphere" }
        [objects.material]
        diffuse_texture = "textures/q.png"
        """)
    assert message == ("objects[0].material.diffuse_texture: the mesh tetra_sphere has no uv (texture coordinates) "
                       "to sample a texture by")



@pytest.mark.parametrize("primitive", ["box", "plane", "uv_sphere", "torus"])
def test_a_texture_goes_on_the_primitives_that_carry_uv(folder, primitive):
    scene, _, _ = load(folder, f"""
        [[objects]]
        mesh = {{ primitive = "{primitive}" }}
        [objects.material]
        diffuse_texture = "textures/q.png"
        """)
    (o,) = scene.objects
    assert o.mesh.uv is not None and o.material.diffuse_texture is not None


# ---- assets ----

def test_asset_true_adds_every_part_under_the_objects_transform(folder):
    scene, _, _ = load(folder, """
        [[objects]]
        mesh = { path = "three.glb", asset = true, normals = "face" }
        translate = [0.0, 0.0, -10.0]
        [[objects]]
        mesh = "three.glb"
        """)
    assert len(scene.objects) == 4  # three parts, then the same file merged into one mesh
    by_name = {o.mesh.name: o for o in scene.objects[:3]}
    assert set(by_name) == {"quad", "tetra", "cube"}
    lift = np.eye(4)
    lift[2, 3] = -10.0
    assert np.allclose(by_name["cube"].transform, lift @ assets.BOXED)
    assert len(by_name["tetra"].mesh.positions) == 12  # normals = "face" passed on
    assert len(scene.objects[3].mesh.faces) == 2 + 4 + 12


def test_the_material_table_overrides_each_parts_material(folder):
    scene, _, _ = load(folder, """
        [[objects]]
        mesh = { path = "three.glb", asset = true }
        [objects.material]
        shininess = 7.0
        shading = "gouraud"
        """)
    assert [o.material.shininess for o in scene.objects] == [7.0] * 3
    assert all(o.material.shading == "gouraud" for o in scene.objects)
    tile = [o for o in scene.objects if o.mesh.name == "quad"][0]
    assert tile.material.diffuse_texture is not None and tile.material.diffuse.tolist() == [1, 1, 1]


def test_a_pbr_table_is_a_pbrmaterial_drawn_as_the_api_draws_it(folder):
    scene, width, height = load(folder, """
        [[lights]]
        position = [1.0, 2.0, 3.0, 0.0]
        [[objects]]
        mesh = { primitive = "uv_sphere" }
        [objects.material]
        kind = "pbr"
        base_color = [0.9, 0.6, 0.3]
        metallic = 0.7
        roughness = 0.35
        emissive = [0.1, 0.0, 0.0]
        emissive_strength = 2.0
        base_color_texture = "textures/q.png"
        metallic_roughness_texture = "textures/q.png"
        [objects.material.texture]
        filter = "nearest"
        """)[:3]
    material = scene.objects[0].material
    assert isinstance(material, raster.PBRMaterial)
    assert (material.metallic, material.roughness, material.emissive_strength) == (0.7, 0.35, 2.0)
    assert material.base_color.tolist() == [0.9, 0.6, 0.3, 1.0] and material.emissive.tolist() == [0.1, 0.0, 0.0]
    for texture in (material.base_color_texture, material.metallic_roughness_texture):
        assert texture.filter == "nearest" and np.array_equal(texture.image[..., :3], assets.QUADRANTS)
    by_hand = raster.Scene(camera=scene.camera, lights=scene.lights, background=scene.background)
    quadrants = raster.Texture(assets.QUADRANTS, filter="nearest")
    by_hand.add(raster.primitives.uv_sphere(), raster.PBRMaterial(
        base_color=(0.9, 0.6, 0.3), metallic=0.7, roughness=0.35, emissive=(0.1, 0.0, 0.0), emissive_strength=2.0,
        base_color_texture=quadrants, metallic_roughness_texture=quadrants))
    assert np.array_equal(raster.render(scene, 48, 48).color, raster.render(by_hand, 48, 48).color)


def test_a_table_over_a_gltf_material_stays_pbr_unless_it_writes_the_lecture_s_keys(folder):
    scene, _, _ = load(folder, """
        [[objects]]
        mesh = { path = "three.glb", asset = true }
        [objects.material]
        roughness = 0.2
        [[objects]]
        mesh = { path = "three.glb", asset = true }
        [objects.material]
        shininess = 9.0
        """)
    pbr, lecture = scene.objects[:3], scene.objects[3:]
    assert all(isinstance(o.material, raster.PBRMaterial) and o.material.roughness == 0.2 for o in pbr)
    steel = [o.material for o in pbr if o.mesh.name == "cube"][0]
    assert steel.metallic == 1.0 and steel.double_sided  # the rest of the file's material kept
    tile = [o.material for o in pbr if o.mesh.name == "quad"][0]
    assert np.array_equal(tile.base_color_texture.image[..., :3], assets.QUADRANTS)
    assert all(type(o.material) is raster.Material and o.material.shininess == 9.0 for o in lecture)


@pytest.mark.parametrize("material, expected", [
    ('kind = "metal"', "objects[0].material.kind: must be one of 'material', 'pbr'; got 'metal' (string)"),
    ('kind = ["pbr"]', "objects[0].material.kind: must be one of 'material', 'pbr'; got "),
    ('kind = "pbr"\nshininess = 3.0', "objects[0].material.shininess: unknown key; expected one of base_color, "
                                      "metallic, roughness"),
    ('kind = "pbr"\nroughness = 2.0', "objects[0].material.roughness: must be in [0, 1]; got 2"),
    ('kind = "pbr"\nemissive_texture = "textures/none.png"', "objects[0].material.emissive_texture: "),
])
def test_pbr_table_mistakes_name_their_key(folder, material, expected):
    message = failure(folder, f'[[objects]]\nmesh = {{ primitive = "uv_sphere" }}\n[objects.material]\n{material}\n')
    assert message.startswith(expected), message


def test_a_pbr_map_needs_a_mesh_with_uv(folder):
    (folder / "tri.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    message = failure(folder, '[[objects]]\nmesh = "tri.obj"\n[objects.material]\nkind = "pbr"\n'
                              'occlusion_texture = "textures/q.png"\n')
    assert message.startswith("objects[0].material.occlusion_texture: the mesh tri has no uv"), message


@pytest.mark.parametrize("mesh, expected", [
    ('{ path = "three.glb", asset = "yes" }', "objects[0].mesh.asset: must be true (each part of the file its own "
                                              "object) or false; got 'yes' (string)"),
    ('{ path = "three.glb", normals = "smooth" }', "objects[0].mesh.normals: must be one of 'auto', 'vertex', "
                                                   "'face'; got 'smooth' (string)"),
    ('{ path = "nowhere.glb", asset = true }', "objects[0].mesh: no such file: "),
    ('{ path = "three.glb", crease_angle = 400 }', "objects[0].mesh: crease_angle must be in [0, 180] degrees"),
])
def test_asset_mistakes_name_their_key(folder, mesh, expected):
    message = failure(folder, f"[[objects]]\nmesh = {mesh}\n")
    assert message.startswith(expected), message
