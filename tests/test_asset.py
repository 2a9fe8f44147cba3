"""raster.load_asset and Scene.add_asset: each part of a file in its place, with its material, uv, colours
and texture, and its own object id; load_mesh's merged mesh; bad files and what is dropped said once.

The files are written by tests/assets.py from the formats' specifications, with
the expected placements and values worked out there by hand.
"""

import bz2
import warnings
import zipfile

import numpy as np
import pytest
import trimesh

import assets
import raster
from raster.model.material import texture_maps
import raster.io.inputs
import reference
from compare import compare_to_reference
from raster import AssetPart, Material, Mesh, MeshFileError, RasterTypeError, Scene, load_asset


def quiet(function, *args, **kwargs):
    """function(...) with its warnings recorded; returns (result, [warning messages])."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = function(*args, **kwargs)
    return result, [str(w.message) for w in caught]


def world_bounds(part):
    p = part.mesh.positions @ part.world_from_object[:3, :3].T + part.world_from_object[:3, 3]
    return np.array([p.min(axis=0), p.max(axis=0)])


def colour_at(part, corner, inward=0.1):
    """The texture's colour (nearest) at the uv of a mesh vertex, moved toward the uv centre to stay in its texel."""
    uv = part.mesh.uv[corner]
    uv = uv + inward * (part.mesh.uv.mean(axis=0) - uv)
    colour_map = texture_maps(part.material)[0][1]  # an OBJ's diffuse texture, a glTF's base colour texture
    nearest = raster.Texture(colour_map, filter="nearest")
    return tuple(int(c) for c in np.round(reference.sample_texture(nearest, [uv[0]], [uv[1]])[0, :3] * 255))


RED, GREEN, BLUE, WHITE = (255, 0, 0), (0, 255, 0), (0, 0, 255), (255, 255, 255)


@pytest.fixture
def glb(tmp_path):
    path = tmp_path / "three.glb"
    assets.write_three_meshes_glb(path)
    return path


# ---- glTF ----

def test_glb_parts_land_where_their_node_transforms_put_them(glb):
    parts, messages = quiet(load_asset, glb)
    by_name = {part.name: part for part in parts}
    assert set(by_name) == {"tile", "colored", "box"} and all(isinstance(p, AssetPart) for p in parts)
    assert np.allclose(by_name["tile"].world_from_object, assets.TILE, atol=1e-12)
    assert np.allclose(by_name["colored"].world_from_object, assets.COLORED, atol=1e-12)
    assert np.allclose(by_name["box"].world_from_object, assets.BOXED, atol=1e-12)
    # bounds worked out by hand: rotate (x, y, z) -> (z, y, -x), then up 1
    assert np.allclose(world_bounds(by_name["tile"]), [(2, 0, 0), (3, 1, 0)], atol=1e-6)
    assert np.allclose(world_bounds(by_name["colored"]), [(0, 1, -2), (2, 3, 0)], atol=1e-6)
    assert np.allclose(world_bounds(by_name["box"]), [(-3.25, 0.75, -0.25), (-2.75, 1.25, 0.25)], atol=1e-6)
    for part in parts:
        assert not part.world_from_object.flags.writeable
    assert messages == []  # every material of it drawn as the file has it


def test_glb_materials_colours_and_texture(glb):
    parts, _ = quiet(load_asset, glb)
    tile, colored, box = ({p.name: p for p in parts}[n] for n in ("tile", "colored", "box"))
    # glTF's own material, its factors as written (a missing one is 1) and its base colour texture
    assert all(isinstance(p.material, raster.PBRMaterial) for p in parts)
    assert np.array_equal(tile.material.base_color_texture.image[..., :3], assets.QUADRANTS)
    assert np.allclose(tile.material.base_color, 1.0) and tile.material.metallic == 0.0
    assert tile.material.roughness == 0.5 and tile.material.metallic_roughness_texture is None
    assert tile.mesh.colors is None and colored.mesh.uv is None and box.mesh.uv is None
    # COLOR_0 (normalized bytes) beside a material: every copy of a vertex carries its colour
    assert np.allclose(colored.material.base_color, (0.6, 0.6, 0.6, 1.0), atol=0.5 / 255)
    assert colored.material.roughness == 1.0
    corner_colours = colored.mesh.colors[colored.mesh.faces]
    assert np.array_equal(corner_colours, assets.TETRA_COLORS[assets.TETRA_FACES] / 255.0)
    assert np.allclose(box.material.base_color, (0.2, 0.4, 0.6, 1.0), atol=0.5 / 255) and box.material.metallic == 1.0
    assert box.material.double_sided and not tile.material.double_sided
    assert len(box.mesh.positions) == 24  # no normals in the file: crease normals, a sharp box


def test_glb_texture_lands_right_side_up(glb):
    """glTF's uv has v = 0 at the image's top; the loaded uv (OpenGL's, v = 0 at the bottom) must sample
    the image's top-left texel at the quad's top-left corner."""
    parts, _ = quiet(load_asset, glb)
    tile = {p.name: p for p in parts}["tile"]
    corner = {tuple(p): i for i, p in enumerate(tile.mesh.positions)}
    assert colour_at(tile, corner[(0, 1, 0)]) == RED  # top-left of the image
    assert colour_at(tile, corner[(1, 1, 0)]) == BLUE  # top-right
    assert colour_at(tile, corner[(0, 0, 0)]) == GREEN  # bottom-left
    assert colour_at(tile, corner[(1, 0, 0)]) == WHITE


def test_a_mesh_drawn_by_two_nodes_is_one_mesh(tmp_path):
    path = tmp_path / "twice.glb"
    nodes = [{"name": "a", "mesh": 0}, {"name": "b", "mesh": 0, "translation": [5.0, 0.0, 0.0]}]
    assets.write_glb(path, [dict(positions=assets.TETRA, indices=assets.TETRA_FACES)], nodes, [0, 1])
    parts, _ = quiet(load_asset, path)
    assert len(parts) == 2 and parts[0].mesh is parts[1].mesh
    assert sorted(p.world_from_object[0, 3] for p in parts) == [0.0, 5.0]


def test_a_mirroring_node_reverses_its_faces_so_they_stay_front_faces(tmp_path):
    path = tmp_path / "mirror.glb"
    nodes = [{"name": "plain", "mesh": 0}, {"name": "mirrored", "mesh": 0, "scale": [-1.0, 1.0, 1.0]}]
    normals = assets.TETRA - assets.TETRA.mean(axis=0)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    assets.write_glb(path, [dict(positions=assets.TETRA, indices=assets.TETRA_FACES, normals=normals)], nodes,
                     [0, 1])
    parts, _ = quiet(load_asset, path)
    for part in parts:
        m = part.world_from_object
        p = part.mesh.positions[part.mesh.faces] @ m[:3, :3].T
        geometric = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
        outward = p.mean(axis=1) - (assets.TETRA.mean(axis=0) @ m[:3, :3].T)
        assert np.all(np.einsum("ij,ij->i", geometric, outward) > 0), part.name


def test_a_zero_scale_node_is_dropped_with_a_warning(tmp_path):
    path = tmp_path / "hidden.glb"
    nodes = [{"name": "shown", "mesh": 0}, {"name": "hidden", "mesh": 0, "scale": [0.0, 0.0, 0.0]}]
    assets.write_glb(path, [dict(positions=assets.TETRA, indices=assets.TETRA_FACES)], nodes, [0, 1])
    parts, messages = quiet(load_asset, path)
    assert [p.name for p in parts] == ["shown"]
    assert len(messages) == 1 and "node 'hidden', whose transform is singular" in messages[0]


@pytest.mark.parametrize("nodes, roots, pattern", [
    ([{"mesh": 0, "children": [1]}, {"children": [0]}], [0],
     r"the node hierarchy has a cycle \(node (0 -> 1 -> 0|1 -> 0 -> 1)\); glTF nodes must form trees"),
    ([{"mesh": 0, "children": [0]}], [0], r"the node hierarchy has a cycle \(node 0 -> 0\)"),
    ([{"children": [2]}, {"children": [2]}, {"mesh": 0}], [0, 1], r"node 2 is a child of both node 0 and node 1"),
    ([{"mesh": 0, "children": [7]}], [0], r"node 0 lists child 7, but the file has 1 nodes"),
])
def test_a_node_graph_that_is_not_a_forest_is_refused(tmp_path, nodes, roots, pattern):
    path = tmp_path / "graph.glb"
    assets.write_glb(path, [dict(positions=assets.TETRA, indices=assets.TETRA_FACES)], nodes, roots)
    with pytest.raises(MeshFileError, match=f"load_asset: .*graph.glb: {pattern}"):
        load_asset(path)


def test_what_a_glb_holds_beyond_raster_is_said_once(tmp_path):
    path = tmp_path / "extra.glb"
    materials = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}, "normalTexture": {"index": 0},
                  "emissiveFactor": [1.0, 0.5, 0.0], "alphaMode": "BLEND"}]
    meshes = [dict(positions=assets.UNIT_QUAD, indices=assets.QUAD_FACES, uv=assets.TILE_UV, material=0)]
    assets.write_glb(path, meshes, [{"mesh": 0}, {"camera": 0}], [0, 1], materials,
                     [assets.png_bytes(assets.QUADRANTS)], samplers=[{"wrapS": 33071, "wrapT": 33071}],
                     extra={"extensionsUsed": ["KHR_materials_clearcoat"],
                            "cameras": [{"type": "perspective", "perspective": {"yfov": 1.0, "znear": 0.1}}]})
    parts, messages = quiet(load_asset, path)
    assert len(parts) == 1 and len(messages) == 1
    for said in ("cameras (dropped)", "glTF extension KHR_materials_clearcoat (ignored)",
                 "normalTexture (not drawn yet: dropped)", "alphaMode BLEND (not drawn yet: drawn opaque)"):
        assert said in messages[0]
    assert "emissive" not in messages[0] and "sampler" not in messages[0]  # drawn now
    assert np.array_equal(parts[0].material.emissive, (1.0, 0.5, 0.0))
    assert parts[0].material.base_color_texture.wrap == "clamp"  # its sampler's CLAMP_TO_EDGE


@pytest.mark.parametrize("sampler, wrap, filter, said", [
    ({}, "repeat", "trilinear", None),
    ({"wrapS": 33648, "wrapT": 33648, "magFilter": 9728, "minFilter": 9728}, "mirror", "nearest", None),
    ({"wrapS": 33071, "wrapT": 10497, "minFilter": 9729}, "clamp", "bilinear", "wrapping s and t differently"),
    ({"magFilter": 9728}, "repeat", "nearest", None),
    ({"magFilter": 9729, "minFilter": 9987}, "repeat", "trilinear", None),
    ({"wrapS": 12345, "minFilter": 1}, "repeat", "trilinear", None),  # values glTF does not define: defaults
])
def test_a_texture_is_sampled_as_its_gltf_sampler_says(tmp_path, sampler, wrap, filter, said):
    meshes = [dict(positions=assets.UNIT_QUAD, indices=assets.QUAD_FACES, uv=assets.TILE_UV, material=0)]
    material = {"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}, "emissiveTexture": {"index": 0}}
    assets.write_glb(tmp_path / "s.glb", meshes, [{"mesh": 0}], [0], [material], [assets.png_bytes(assets.QUADRANTS)],
                     samplers=[sampler])
    (part,), messages = quiet(load_asset, tmp_path / "s.glb")
    for texture in (part.material.base_color_texture, part.material.emissive_texture):
        assert (texture.wrap, texture.filter) == (wrap, filter)
    assert messages == [] if said is None else (len(messages) == 1 and said in messages[0])



def two_quads_glb(path, nodes, roots, extra=None):
    """Meshes "tile" (textured) and "plain" (unnamed primitives' mesh names) under the given nodes."""
    meshes = [dict(positions=assets.UNIT_QUAD, indices=assets.QUAD_FACES, uv=assets.TILE_UV, name="tile"),
              dict(positions=assets.UNIT_QUAD, indices=assets.QUAD_FACES, name="plain")]
    assets.write_glb(path, meshes, nodes, roots, extra=extra)
    return path


def test_the_warning_points_at_the_caller_s_line_on_every_route(tmp_path):
    glb = two_quads_glb(tmp_path / "noted.glb", [{"mesh": 0}, {"mesh": 1}], [0, 1],
                        extra={"extensionsUsed": ["KHR_materials_sheen"]})  # one note: an extension ignored
    (tmp_path / "scene.toml").write_text(f'[[objects]]\nmesh = {{ path = "{glb.as_posix()}", asset = true }}\n')
    routes = [lambda: load_asset(glb), lambda: raster.load_mesh(glb), lambda: Scene().add_asset(glb),
              lambda: raster.load_scene(tmp_path / "scene.toml")]
    for route in routes:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            route()
        # the line that called raster (the lambda's, in this file), however deep in raster it warned
        assert [(w.filename, w.lineno) for w in caught] == [(__file__, route.__code__.co_firstlineno)]


def test_an_unnamed_node_is_named_after_its_mesh_and_a_named_one_keeps_its_name(tmp_path):
    # trimesh names an unnamed node by its index ("2"); a node literally named "7" keeps that name
    nodes = [{"mesh": 0}, {"mesh": 1, "translation": [2, 0, 0]}, {"mesh": 0, "translation": [4, 0, 0], "name": "7"},
             {"mesh": 1, "translation": [6, 0, 0], "name": "lid"}, {"children": [0, 1, 2, 3], "name": "group"}]
    parts = load_asset(two_quads_glb(tmp_path / "names.glb", nodes, [4]))
    by_x = {round(float(p.world_from_object[0, 3])): p.name for p in parts}
    assert by_x == {0: "tile", 2: "plain", 4: "7", 6: "lid"}


@pytest.mark.parametrize("texcoord", [0, 1, 2])
def test_a_texture_samples_the_uv_set_its_texcoord_names(tmp_path, texcoord):
    # trimesh reads TEXCOORD_0 alone: a baseColorTexture on TEXCOORD_1 was drawn with the wrong set
    second = np.array([(0.25, 0.75), (0.75, 0.75), (0.75, 0.25), (0.25, 0.25)])
    meshes = [dict(positions=assets.UNIT_QUAD, indices=assets.QUAD_FACES, uv=assets.TILE_UV, uv1=second,
                   material=0)]
    material = {"name": "two sets", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0, "texCoord": texcoord},
                                                             "metallicFactor": 0.0}}
    path = tmp_path / "sets.glb"
    assets.write_glb(path, meshes, [{"mesh": 0}], [0], [material], [assets.png_bytes(assets.QUADRANTS)])
    (part,), messages = quiet(load_asset, path)
    if texcoord == 2:  # a set the primitive does not have: drawn untextured, and said
        assert part.material.base_color_texture is None
        assert "texCoord 2 names TEXCOORD_2, which a primitive drawn in it does not have" in messages[0]
        return
    given = assets.TILE_UV if texcoord == 0 else second
    assert part.material.base_color_texture is not None
    np.testing.assert_allclose(part.mesh.uv, np.column_stack([given[:, 0], 1.0 - given[:, 1]]), atol=1e-7)


def test_a_required_extension_raster_does_not_implement_is_refused_naming_it(tmp_path):
    path = two_quads_glb(tmp_path / "draco.glb", [{"mesh": 0}], [0],
                         extra={"extensionsUsed": ["KHR_draco_mesh_compression", "EXT_meshopt_compression"],
                                "extensionsRequired": ["KHR_draco_mesh_compression", "EXT_meshopt_compression"]})
    with pytest.raises(MeshFileError, match=r"draco\.glb: the file requires the glTF extensions "
                                            r"KHR_draco_mesh_compression, EXT_meshopt_compression, which raster "
                                            r"does not implement"):
        load_asset(path)
    with pytest.raises(MeshFileError, match="KHR_draco_mesh_compression"):
        raster.load_mesh(path)


def test_optional_extensions_are_one_short_note(tmp_path):
    path = two_quads_glb(tmp_path / "optional.glb", [{"mesh": 0}], [0],
                         extra={"extensionsUsed": ["KHR_materials_clearcoat", "KHR_materials_sheen",
                                                   "KHR_materials_clearcoat"]})
    parts, messages = quiet(load_asset, path)
    assert len(parts) == 1 and len(messages) == 1
    assert "glTF extensions KHR_materials_clearcoat, KHR_materials_sheen (ignored)" in messages[0]
    assert messages[0].count("KHR_materials_clearcoat") == 1


def maps_glb(path, material, uv1=None):
    """A quad under one glTF material whose four textures are four noise images (textures 0-3); returns
    the images as RGB arrays."""
    rng = np.random.default_rng(11)
    images = [rng.integers(0, 256, (4, 4, 3), dtype=np.uint8) for _ in range(4)]
    meshes = [dict(positions=assets.UNIT_QUAD, indices=assets.QUAD_FACES, uv=assets.TILE_UV, uv1=uv1, material=0)]
    used = sorted(material.get("extensions", {}))
    assets.write_glb(path, meshes, [{"mesh": 0}], [0], [material], [assets.png_bytes(i) for i in images],
                     extra={"extensionsUsed": used} if used else None)
    return images


EVERY_MAP = {"name": "every map",
             "pbrMetallicRoughness": {"baseColorFactor": [0.9, 0.8, 0.7, 1.0], "baseColorTexture": {"index": 0},
                                      "metallicFactor": 0.6, "roughnessFactor": 0.7,
                                      "metallicRoughnessTexture": {"index": 1}},
             "occlusionTexture": {"index": 2, "strength": 0.4}, "emissiveTexture": {"index": 3},
             "emissiveFactor": [0.3, 0.2, 0.1], "extensions": {"KHR_materials_emissive_strength":
                                                               {"emissiveStrength": 2.5}}}


def test_a_glb_material_keeps_every_map_and_strength_and_draws_as_the_reference(tmp_path):
    # trimesh keeps no occlusion strength and no material extension: raster reads them from the file
    images = maps_glb(tmp_path / "maps.glb", EVERY_MAP)
    (part,), messages = quiet(load_asset, tmp_path / "maps.glb")
    assert messages == []  # every map drawn, the extension implemented (not "ignored")
    material = part.material
    assert isinstance(material, raster.PBRMaterial) and part.name == "mesh0"
    for slot, image in zip(("base_color_texture", "metallic_roughness_texture", "occlusion_texture",
                            "emissive_texture"), images):
        assert np.array_equal(getattr(material, slot).image[..., :3], image), slot
    assert np.allclose(material.base_color, (0.9, 0.8, 0.7, 1.0)) and (material.metallic, material.roughness) == (0.6, 0.7)
    assert material.occlusion_strength == 0.4 and material.emissive_strength == 2.5
    assert np.allclose(material.emissive, (0.3, 0.2, 0.1))
    scene = Scene(camera=raster.Camera.perspective(50.0, 0.1, 10.0, eye=(0.5, 0.3, 1.6), target=(0.5, 0.5, 0.0)),
                  lights=[raster.Light(position=(0.3, 0.5, 1.0, 0.0), ambient=(0.2, 0.2, 0.2))])
    scene.add_asset(tmp_path / "maps.glb")
    frame = raster.render(scene, 48, 40)
    assert compare_to_reference(frame, reference.render(scene, 48, 40)) > 600  # of 720 drawn
    assert len(np.unique(frame.color[frame.object_id >= 0], axis=0)) >= 16  # the maps show


def test_khr_materials_unlit_is_the_unlit_kernel_of_the_base_colour(tmp_path):
    unlit = {"name": "flat paint", "pbrMetallicRoughness": {"baseColorFactor": [0.2, 0.4, 0.6, 1.0]},
             "extensions": {"KHR_materials_unlit": {}}}
    maps_glb(tmp_path / "unlit.glb", unlit)
    (part,), messages = quiet(load_asset, tmp_path / "unlit.glb")
    assert messages == [] and isinstance(part.material, Material) and part.material.shading == "unlit"
    scene = Scene(camera=raster.Camera.perspective(50.0, 0.1, 10.0, eye=(0.5, 0.5, 1.6), target=(0.5, 0.5, 0.0)),
                  lights=[raster.Light(position=(0.3, 0.5, 1.0, 0.0), ambient=(0.5, 0.5, 0.5))])
    scene.add_asset(tmp_path / "unlit.glb")
    frame = raster.render(scene, 32, 32)
    drawn = frame.object_id >= 0
    assert drawn.sum() > 300  # lights change nothing: the base colour as it is, 255 x (0.2, 0.4, 0.6)
    assert np.array_equal(np.unique(frame.color[drawn], axis=0), [[51, 102, 153]])


def test_a_map_on_another_uv_set_than_the_others_is_dropped_and_said(tmp_path):
    material = {"name": "split", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0},
                                                          "metallicRoughnessTexture": {"index": 1, "texCoord": 1}},
                "occlusionTexture": {"index": 2}}
    maps_glb(tmp_path / "split.glb", material, uv1=assets.TILE_UV[::-1])
    (part,), messages = quiet(load_asset, tmp_path / "split.glb")
    assert part.material.base_color_texture is not None and part.material.occlusion_texture is not None
    assert part.material.metallic_roughness_texture is None
    assert len(messages) == 1 and "metallicRoughnessTexture on TEXCOORD_1 beside maps on TEXCOORD_0" in messages[0]
    # with no base colour texture, the first map's set is the one drawn (moved to TEXCOORD_0 for trimesh)
    material = {"name": "second set", "pbrMetallicRoughness": {"metallicRoughnessTexture": {"index": 1, "texCoord": 1}}}
    second = np.array([(0.25, 0.75), (0.75, 0.75), (0.75, 0.25), (0.25, 0.25)])
    maps_glb(tmp_path / "second.glb", material, uv1=second)
    (part,), messages = quiet(load_asset, tmp_path / "second.glb")
    assert messages == [] and part.material.metallic_roughness_texture is not None
    np.testing.assert_allclose(part.mesh.uv, np.column_stack([second[:, 0], 1.0 - second[:, 1]]), atol=1e-7)


def test_a_map_on_a_set_that_is_the_same_accessor_as_the_others_is_kept(tmp_path):
    # DamagedHelmet.glb: occlusionTexture on TEXCOORD_1, which its primitive gives by TEXCOORD_0's accessor
    import json
    import struct

    material = {"name": "helmet", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}},
                "occlusionTexture": {"index": 2, "texCoord": 1}}
    maps_glb(tmp_path / "helmet.glb", material, uv1=assets.TILE_UV)
    data = (tmp_path / "helmet.glb").read_bytes()
    header = json.loads(data[20:20 + struct.unpack_from("<I", data, 12)[0]])
    attributes = header["meshes"][0]["primitives"][0]["attributes"]
    attributes["TEXCOORD_1"] = attributes["TEXCOORD_0"]
    (tmp_path / "helmet.glb").write_bytes(raster.io.references.gltf_bytes(data, header))
    (part,), messages = quiet(load_asset, tmp_path / "helmet.glb")
    assert messages == [] and part.material.occlusion_texture is not None


def test_khr_texture_transform_moves_the_uv_as_the_extension_s_example_says(tmp_path):
    # the extension's own example: the lower-left quadrant of the image, rotated clockwise 90 degrees
    transform = {"KHR_texture_transform": {"offset": [0, 1], "rotation": 1.57079632679, "scale": [0.5, 0.5]}}
    material = {"name": "atlas", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0, "extensions": transform},
                                                          "metallicRoughnessTexture": {"index": 1}},
                "occlusionTexture": {"index": 2, "extensions": transform}}
    maps_glb(tmp_path / "atlas.glb", material)
    (part,), messages = quiet(load_asset, tmp_path / "atlas.glb")
    # glTF's uv (v down) of the quad's corners (0, 1), (1, 1), (1, 0), (0, 0) go to (0.5, 1), (0.5, 0.5),
    # (0, 0.5), (0, 1), worked by hand; raster's v is up (1 - v)
    expected = np.array([(0.5, 1.0), (0.5, 0.5), (0.0, 0.5), (0.0, 1.0)])
    np.testing.assert_allclose(part.mesh.uv, np.column_stack([expected[:, 0], 1.0 - expected[:, 1]]), atol=1e-9)
    assert part.material.occlusion_texture is not None and part.material.metallic_roughness_texture is None
    assert len(messages) == 1 and "metallicRoughnessTexture under another KHR_texture_transform" in messages[0]
    assert "(ignored)" not in messages[0]  # the extension is drawn, not ignored
    # its texCoord overrides the texture's
    material = {"name": "moved set", "pbrMetallicRoughness": {"baseColorTexture": {
        "index": 0, "texCoord": 0, "extensions": {"KHR_texture_transform": {"texCoord": 1}}}}}
    second = np.array([(0.25, 0.75), (0.75, 0.75), (0.75, 0.25), (0.25, 0.25)])
    maps_glb(tmp_path / "moved.glb", material, uv1=second)
    (part,), messages = quiet(load_asset, tmp_path / "moved.glb")
    assert messages == []
    np.testing.assert_allclose(part.mesh.uv, np.column_stack([second[:, 0], 1.0 - second[:, 1]]), atol=1e-7)


# ---- OBJ / MTL ----

def test_obj_gives_one_part_per_material(tmp_path):
    path = assets.write_two_material_obj(tmp_path)
    parts, messages = quiet(load_asset, path)
    assert messages == []
    by_name = {part.name: part for part in parts}
    assert set(by_name) == {"painted", "plain"}
    painted, plain = by_name["painted"], by_name["plain"]
    assert np.allclose(world_bounds(painted), [(0, 0, 0), (1, 1, 0)]) and len(painted.mesh.faces) == 2
    assert np.allclose(world_bounds(plain), [(2, 0, 0), (3, 1, 0)]) and len(plain.mesh.faces) == 1
    m = painted.material  # the MTL's own numbers, not trimesh's 8-bit copies
    assert (m.ambient.tolist(), m.diffuse.tolist(), m.specular.tolist(), m.shininess) == (
        [0.1, 0.1, 0.1], [0.9, 0.8, 0.7], [0.25, 0.25, 0.25], 64.0)
    assert np.array_equal(m.diffuse_texture.image[..., :3], assets.QUADRANTS)
    m = plain.material  # only Kd: Ka 0.2 Kd, no highlight
    assert np.allclose(m.diffuse, (0.3, 0.6, 0.1)) and np.allclose(m.ambient, (0.06, 0.12, 0.02))
    assert m.specular.tolist() == [0, 0, 0] and m.diffuse_texture is None and plain.mesh.uv is None
    # OBJ's vt is OpenGL's: (0, 0) is the image's bottom-left (green in QUADRANTS)
    corner = {tuple(p): i for i, p in enumerate(painted.mesh.positions)}
    assert colour_at(painted, corner[(0, 0, 0)]) == GREEN and colour_at(painted, corner[(0, 1, 0)]) == RED
    assert colour_at(painted, corner[(1, 1, 0)]) == BLUE


def test_mtl_statements_raster_does_not_draw_are_said(tmp_path):
    path = assets.write_two_material_obj(tmp_path)
    (tmp_path / "two.mtl").write_text(assets.MTL_TWO_MATERIALS.replace("d 1", "d 0.5\nmap_Bump bump.png\n"
                                                                              "map_Ks shine.png"))
    _, messages = quiet(load_asset, path)
    assert len(messages) == 1
    for said in ("transparency (d 0.5; drawn opaque)", "map_bump texture (unsupported texture slot, dropped)",
                 "map_ks texture (unsupported texture slot, dropped)"):
        assert said in messages[0]


def test_a_texture_file_that_cannot_be_read_is_said_and_the_part_drawn_untextured(tmp_path):
    path = assets.write_two_material_obj(tmp_path)
    (tmp_path / "quadrants.png").unlink()
    parts, messages = quiet(load_asset, path)
    assert {p.name: p for p in parts}["painted"].material.diffuse_texture is None
    assert len(messages) == 1 and "map_Kd quadrants.png of material 'painted': cannot be read" in messages[0]
    (tmp_path / "two.mtl").unlink()
    parts, messages = quiet(load_asset, path)
    assert len(parts) == 2 and "mtllib two.mtl: no such file (materials dropped)" in messages[0]
    assert all(p.material.diffuse.tolist() == Material().diffuse.tolist() for p in parts)


# ---- PLY ----

def test_ply_vertex_colours(tmp_path):
    parts, messages = quiet(load_asset, assets.write_colored_ply(tmp_path / "c.ply"))
    assert messages == [] and len(parts) == 1 and parts[0].name == "c"
    mesh = parts[0].mesh
    assert np.array_equal(mesh.colors[mesh.faces], assets.TETRA_COLORS[assets.TETRA_FACES] / 255.0)
    assert parts[0].material.diffuse.tolist() == [1, 1, 1] and parts[0].material.ambient.tolist() == [1, 1, 1]
    assert np.allclose(world_bounds(parts[0]), [(0, 0, 0), (1, 1, 1)])


def test_ply_face_colours(tmp_path):
    parts, _ = quiet(load_asset, assets.write_face_colored_ply(tmp_path / "f.ply"))
    mesh = parts[0].mesh
    expected = np.repeat(assets.TETRA_COLORS[:, None, :], 3, axis=1) / 255.0
    assert np.array_equal(mesh.colors[mesh.faces], expected)


# ---- trimesh objects, errors ----

def test_trimesh_scenes_and_meshes_are_assets():
    scene = trimesh.Scene()
    moved = np.eye(4)
    moved[:3, 3] = (0, 0, 4)
    scene.add_geometry(trimesh.creation.box(), node_name="crate", transform=moved)
    parts, _ = quiet(load_asset, scene)
    assert [p.name for p in parts] == ["crate"] and np.array_equal(parts[0].world_from_object, moved)
    parts, _ = quiet(load_asset, trimesh.creation.box())
    assert len(parts) == 1 and np.array_equal(parts[0].world_from_object, np.eye(4))
    with pytest.raises(RasterTypeError, match=r"load_asset expects a file path, a trimesh.Scene or a "
                                              r"trimesh.Trimesh; got int"):
        load_asset(3)


@pytest.mark.parametrize("name, content, pattern", [
    ("empty.obj", b"", r"load_asset: .*empty.obj holds no triangles"),
    ("points.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\n", r"load_asset: .*points.obj holds a PointCloud, not triangles"),
    ("noise.glb", b"glTF" + bytes(range(256)), r"load_asset: cannot read .*noise.glb: "),
    ("mesh.foo", b"v 0 0 0\n", r"load_asset: .*mesh.foo is not in a supported mesh format"),
])
def test_bad_files(tmp_path, name, content, pattern):
    path = tmp_path / name
    path.write_bytes(content)
    with pytest.raises(MeshFileError, match=pattern):
        load_asset(path)
    with pytest.raises(MeshFileError, match=r"load_asset: no such file: .*nowhere.glb"):
        load_asset(tmp_path / "nowhere.glb")


# ---- load_mesh: the same file as one mesh ----

def test_load_mesh_merges_the_parts_in_world_space(glb):
    mesh, messages = quiet(raster.load_mesh, glb)
    parts, _ = quiet(load_asset, glb)
    assert len(mesh.faces) == sum(len(p.mesh.faces) for p in parts) and mesh.name == "three"
    expected = np.concatenate([p.mesh.positions @ p.world_from_object[:3, :3].T + p.world_from_object[:3, 3]
                               for p in parts])
    assert np.allclose(mesh.positions, expected)
    assert mesh.uv is None and mesh.colors is not None  # uv only on one part; colours white elsewhere
    assert len(messages) == 1 and "3 parts in 3 materials merged into the first part's (raster.load_asset keeps " \
                                  "them apart)" in messages[0]
    assert "texture coordinates of some parts (dropped" in messages[0]


def test_load_mesh_of_a_single_part_file_keeps_everything(tmp_path):
    mesh, messages = quiet(raster.load_mesh, assets.write_colored_ply(tmp_path / "c.ply"))
    assert messages == [] and mesh.colors is not None and mesh.material.diffuse.tolist() == [1, 1, 1]


# ---- Scene.add_asset ----

def test_add_asset_adds_every_part_as_its_own_object(glb):
    scene = Scene()
    lift = np.eye(4)
    lift[:3, 3] = (0, 10, 0)
    indices, _ = quiet(scene.add_asset, glb, transform=lift)
    parts, _ = quiet(load_asset, glb)
    assert indices == [0, 1, 2]
    for index, part in zip(indices, parts):
        assert np.allclose(scene.objects[index].transform, lift @ part.world_from_object)
        assert scene.objects[index].material.base_color.tolist() == part.material.base_color.tolist()
    more, _ = quiet(scene.add_asset, parts)  # the parts load_asset returned, added again
    assert more == [3, 4, 5] and scene.objects[3].mesh is parts[0].mesh
    assert quiet(scene.add_asset, parts[1])[0] == [6]  # or one of them


def test_add_asset_adds_all_parts_or_none():
    scene = Scene()
    scene.add(Mesh(assets.TETRA, assets.TETRA_FACES))
    good = AssetPart(Mesh(assets.TETRA, assets.TETRA_FACES), Material(), np.eye(4), "good")
    textured = AssetPart(Mesh(assets.TETRA, assets.TETRA_FACES), Material(diffuse_texture=assets.QUADRANTS),
                         np.eye(4), "no uv")
    with pytest.raises(raster.RasterValueError, match=r"has no uv"):
        scene.add_asset([good, textured])
    assert len(scene.objects) == 1
    with pytest.raises(RasterTypeError, match=r"Scene.add_asset parts\[1\] must be a raster.AssetPart; got str"):
        scene.add_asset([good, "part"])
    with pytest.raises(raster.RasterValueError, match=r"transform must be affine"):
        scene.add_asset([good], transform=np.ones((4, 4)))
    assert len(scene.objects) == 1


def asset_scene(glb):
    camera = raster.Camera.perspective(40.0, 1.0, 30.0, eye=(0.5, 6.0, 7.0), target=(-0.5, 1.0, -1.0))
    scene = Scene(camera=camera, lights=[raster.Light(position=(1, 2, 3, 0), ambient=(0.3, 0.3, 0.3))])
    quiet(scene.add_asset, glb)
    for o in scene.objects:
        o.material.double_sided = True
    return scene


def test_each_part_is_drawn_where_the_reference_draws_it_with_its_own_id(glb):
    scene = asset_scene(glb)
    frame, ref = raster.render(scene, 120, 90), reference.render(scene, 120, 90)
    assert (ref.object_id >= 0).sum() > 500
    assert np.array_equal(frame.object_id, ref.object_id)
    assert set(np.unique(frame.object_id)) == {-1, 0, 1, 2}


def test_each_part_is_drawn_in_its_texture_and_colours_as_the_reference(glb, assert_matches_reference):
    scene = asset_scene(glb)
    assert assert_matches_reference(raster.render(scene, 120, 90), reference.render_textured(scene, 120, 90)) > 500


# ---- graphs and sizes checked on every route ----

def cyclic_scene():
    scene = trimesh.Scene()
    scene.add_geometry(trimesh.creation.box(), node_name="a")
    scene.add_geometry(trimesh.creation.box(), node_name="b", parent_node_name="a")
    scene.graph.update(frame_from="b", frame_to="a")  # b becomes a's parent as well as its child
    return scene


def test_a_cyclic_graph_is_refused_on_every_route(tmp_path):
    glb = tmp_path / "cycle.glb"
    assets.write_glb(glb, [dict(positions=assets.TETRA, indices=assets.TETRA_FACES)],
                     [{"mesh": 0, "children": [1]}, {"mesh": 0, "children": [0]}], [0])
    with zipfile.ZipFile(tmp_path / "cycle.zip", "w") as archive:  # a zip's glTF is checked as the file itself
        archive.write(glb, "cycle.glb")
    with pytest.raises(MeshFileError, match=r"load_mesh: .*cycle.zip: cycle.glb: the node hierarchy has a cycle "
                                            r"\(node 1 -> 0 -> 1\); glTF nodes must form trees"):
        quiet(raster.load_mesh, tmp_path / "cycle.zip")
    with pytest.raises(MeshFileError, match=r"load_asset\(Scene\): node a is a child of both node world and node b"):
        load_asset(cyclic_scene())


def bounded_memory(monkeypatch, available):
    """The memory raster.inputs sees, so that its file bound is available / 20 bytes."""
    monkeypatch.setattr(raster.io.inputs, "available_memory", lambda: available)
    return available // 20


def test_archives_are_refused_before_decompressing_beyond_the_bound(tmp_path, monkeypatch):
    obj = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n" + b"# padding\n" * 100000  # 1 MB, deflates to ~3 KB
    with zipfile.ZipFile(tmp_path / "bomb.zip", "w", zipfile.ZIP_DEFLATED) as archive:
        for i in range(3):
            archive.writestr(f"part{i}.obj", obj)
    (tmp_path / "bomb.obj.bz2").write_bytes(bz2.compress(obj))
    limit = bounded_memory(monkeypatch, 20 * 2 * len(obj))
    with pytest.raises(MeshFileError, match=f"bomb.zip: its directory declares {3 * len(obj):,} bytes of contents; "
                                            f"an archive may hold at most {limit:,} bytes here"):
        raster.load_mesh(tmp_path / "bomb.zip")
    bounded_memory(monkeypatch, 20 * (len(obj) - 1))
    with pytest.raises(MeshFileError, match="bomb.obj.bz2: it decompresses to more than"):
        raster.load_mesh(tmp_path / "bomb.obj.bz2")
    bounded_memory(monkeypatch, 20 * 4 * len(obj))  # within the bound: both load
    assert len(raster.load_mesh(tmp_path / "bomb.obj.bz2").faces) == 1
    assert len(quiet(raster.load_mesh, tmp_path / "bomb.zip")[0].faces) == 3


def test_files_and_glb_buffers_larger_than_the_bound_are_refused_before_reading(tmp_path, monkeypatch):
    path = tmp_path / "big.glb"
    assets.write_glb(path, [dict(positions=assets.TETRA, indices=assets.TETRA_FACES)], [{"mesh": 0}], [0],
                     extra={"buffers": [{"byteLength": 10**12}]})
    with pytest.raises(MeshFileError, match=r"big.glb: buffers\[0\].byteLength must be at most \d+ \(the file's BIN "
                                            r"chunk holds\); got 1,000,000,000,000"):
        load_asset(path)
    size = path.stat().st_size
    limit = bounded_memory(monkeypatch, 20 * (size - 1))
    with pytest.raises(MeshFileError, match=f"big.glb is {size:,} bytes; a mesh file may be at most {limit:,} bytes"):
        load_asset(path)
