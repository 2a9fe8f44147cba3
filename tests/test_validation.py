"""Validation at the API boundary: every bad input raises one documented error that names it.

Each case checks the error class (a RasterError that is also a ValueError or
TypeError) and, with `match=`, that the message names the argument, the
offending index or value, and what was expected.
"""

import re
import warnings

import numpy as np
import pytest
import trimesh

import raster
from raster import (Camera, CameraError, Light, LightError, Material, MaterialError, Mesh, MeshError,
                    MeshFileError, RasterError, RasterTypeError, RasterValueError, Renderer, RenderError, Scene,
                    load_mesh, render)
from raster.model.mesh import MAX_ELEMENTS, MAX_FACES

TRIANGLE = np.array([(-1.0, -1.0, 0.0), (1.0, -1.0, 0.0), (0.0, 1.0, 0.0)])


def raises(error, pattern):
    """pytest.raises(error, match=pattern) that also checks the error is a RasterError and a ValueError or TypeError."""
    base = TypeError if issubclass(error, RasterTypeError) else ValueError
    assert issubclass(error, RasterError) and issubclass(error, base)
    return pytest.raises(error, match=pattern)


def test_the_hierarchy_is_caught_by_the_builtin_classes():
    for error in (raster.MeshError, raster.MeshFileError, raster.MaterialError, raster.LightError,
                  raster.CameraError, raster.RenderError, raster.SceneFileError, RasterValueError):
        assert issubclass(error, RasterError) and issubclass(error, ValueError)
    assert issubclass(RasterTypeError, RasterError) and issubclass(RasterTypeError, TypeError)
    with pytest.raises(ValueError):
        Material(shininess=-1.0)
    with pytest.raises(TypeError):
        Material(shininess="shiny")


# ---- meshes ----

@pytest.mark.parametrize("positions, pattern", [
    (np.zeros((3, 2)), r"Mesh positions must have shape \(N, 3\); got \(3, 2\)"),
    (np.zeros(9), r"Mesh positions must have shape \(N, 3\); got \(9,\)"),
    (np.zeros((3, 3, 1)), r"Mesh positions must have shape \(N, 3\); got \(3, 3, 1\)"),
    ([[0, 0, 0], [1, 0], [0, 1, 0]], r"Mesh positions must be an \(N, 3\) array of real numbers"),
    ([["0", "0", "0"]] * 3, r"Mesh positions must be an \(N, 3\) array of real numbers; got dtype <U1"),
    (np.ones((3, 3), dtype=complex), r"real numbers; got dtype complex128"),
    (np.ones((3, 3), dtype=bool), r"real numbers; got dtype bool"),
])
def test_mesh_positions_of_the_wrong_shape_or_dtype(positions, pattern):
    with raises(RasterTypeError, pattern):
        Mesh(positions, [[0, 1, 2]])


@pytest.mark.parametrize("faces, pattern", [
    (np.array([[0, 1, 2, 0]]), r"Mesh faces must have shape \(M, 3\); got \(1, 4\)"),
    (np.array([0, 1, 2]), r"Mesh faces must have shape \(M, 3\); got \(3,\)"),
    (np.array([[0.0, 1.0, 2.5]]), r"Mesh faces must be an \(M, 3\) array of integers; got dtype float64"),
    (np.array([[True, False, True]]), r"integers; got dtype bool"),
    ([[0, 1, None]], r"integers; got dtype object"),
    ([[0, 1, 2], [0, 1]], r"Mesh faces must be an \(M, 3\) array of integers"),
])
def test_mesh_faces_of_the_wrong_shape_or_dtype(faces, pattern):
    with raises(RasterTypeError, pattern):
        Mesh(TRIANGLE, faces)


@pytest.mark.parametrize("faces, pattern", [
    ([[0, 1, 2], [0, 2, 3]], r"Mesh faces\[1\]\[2\] = 3 is out of range: expected 0 <= index < 3"),
    ([[-1, 1, 2]], r"Mesh faces\[0\]\[0\] = -1 is out of range"),
    (np.array([[0, 1, 2**64 - 1]], dtype=np.uint64), r"faces\[0\]\[2\] = 18446744073709551615 is out of range"),
    # a large int64 must not wrap around into range when stored as int32
    (np.array([[0, 1, 2**32 + 1]], dtype=np.int64), r"faces\[0\]\[2\] = 4294967297 is out of range"),
    # nor a whole-number float far beyond the int64 range
    (np.array([[0.0, 1.0, 1e20]]), r"faces\[0\]\[2\] = 1e\+20 is out of range"),
])
def test_mesh_face_indices_out_of_range(faces, pattern):
    with raises(MeshError, pattern):
        Mesh(TRIANGLE, faces)


def test_whole_number_float_faces_are_accepted_as_indices():
    mesh = Mesh(TRIANGLE, np.array([[0.0, 1.0, 2.0]]))
    assert mesh.faces.dtype == np.int32 and mesh.faces.tolist() == [[0, 1, 2]]


@pytest.mark.parametrize("bad, pattern", [
    (np.nan, r"Mesh positions\[2\] must be finite; got \[0.0, nan, 0.0\] \(1 of 3 vertices are not finite\)"),
    (np.inf, r"Mesh positions\[2\] must be finite; got \[0.0, inf, 0.0\]"),
    (3e30, r"Mesh positions\[2\]\[1\] must be at most 1e\+30 in absolute value; got 3e\+30"),
])
def test_mesh_positions_not_finite_or_too_large_name_the_vertex(bad, pattern):
    positions = TRIANGLE.copy()
    positions[2, 1] = bad
    with raises(MeshError, pattern):
        Mesh(positions, [[0, 1, 2]])


def test_mesh_normals_not_finite_zero_or_misshapen_name_the_vertex():
    normals = np.tile((0.0, 0.0, 1.0), (3, 1))
    nan = normals.copy()
    nan[1, 0] = np.nan
    with raises(MeshError, r"Mesh normals\[1\] must be finite; got \[nan, 0.0, 1.0\]"):
        Mesh(TRIANGLE, [[0, 1, 2]], nan)
    zero = normals.copy()
    zero[2] = 0.0
    with raises(MeshError, r"Mesh normals\[2\] has zero length; every vertex needs a direction"):
        Mesh(TRIANGLE, [[0, 1, 2]], zero)
    with raises(RasterTypeError, r"Mesh normals must have the shape of positions \(3, 3\); got \(2, 3\)"):
        Mesh(TRIANGLE, [[0, 1, 2]], normals[:2])


def test_huge_and_tiny_normals_are_normalised_not_lost():
    # |n|^2 overflows (1e200) or underflows (1e-200) in float64; the direction must survive
    normals = np.array([(1e200, 0.0, 0.0), (0.0, 1e-200, 0.0), (0.0, 0.0, -3e-310)])
    assert np.array_equal(Mesh(TRIANGLE, [[0, 1, 2]], normals).normals, [(1, 0, 0), (0, 1, 0), (0, 0, -1)])


@pytest.mark.parametrize("scale", [1e30, 1e-7, 1e-200])
def test_averaged_normals_survive_huge_and_tiny_coordinates(scale):
    # counter-clockwise seen from +y: cross((0, 0, 1), (1, 0, 0)) = (0, 1, 0)
    positions = np.array([(0.0, 0.0, 0.0), (0.0, 0.0, 1.0), (1.0, 0.0, 0.0)]) * scale
    assert np.array_equal(Mesh(positions, [[0, 1, 2]]).normals, np.tile((0.0, 1.0, 0.0), (3, 1)))


def test_empty_mesh_is_allowed_and_draws_nothing():
    for empty in (Mesh([], []), Mesh(np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64))):
        assert empty.positions.shape == (0, 3) and empty.faces.shape == (0, 3)
    scene = Scene(background=(0.2, 0.4, 0.6))
    scene.add(Mesh([], []))
    frame = render(scene, 16, 8)
    assert (frame.object_id == -1).all() and (frame.color == (51, 102, 153)).all() and (frame.depth == 0).all()


def test_degenerate_triangles_draw_nothing_and_break_nothing():
    # zero area three ways: collinear corners, a repeated index, three equal points
    positions = np.vstack([TRIANGLE, [(-1, 0, 0), (0, 0, 0), (1, 0, 0)], [(0.5, 0.5, 0.0)] * 3])
    degenerate = [[3, 4, 5], [0, 0, 1], [6, 7, 8]]
    mesh = Mesh(positions, degenerate + [[0, 1, 2]])
    assert np.allclose(np.linalg.norm(mesh.normals, axis=1), 1.0)
    only_degenerate = Scene()
    only_degenerate.add(Mesh(positions, degenerate), Material(shading="unlit", double_sided=True))
    assert (render(only_degenerate, 32, 32).object_id == -1).all()
    with_triangle, triangle_alone = Scene(), Scene()
    with_triangle.add(mesh, Material(shading="unlit"))
    triangle_alone.add(Mesh(TRIANGLE, [[0, 1, 2]]), Material(shading="unlit"))
    a, b = render(with_triangle, 32, 32), render(triangle_alone, 32, 32)
    assert (b.object_id == 0).sum() > 100
    assert np.array_equal(a.object_id, b.object_id) and np.array_equal(a.color, b.color)


def test_sizes_beyond_the_int32_kernels_are_refused_before_any_copy():
    # broadcast views: the sizes are checked before the data would be copied or read
    with raises(MeshError, rf"Mesh positions: {MAX_ELEMENTS + 1} vertices is more than the {MAX_ELEMENTS}"):
        Mesh(np.broadcast_to(np.zeros(3), (MAX_ELEMENTS + 1, 3)), [])
    with raises(MeshError, rf"Mesh faces: {MAX_FACES + 1} faces is more than the {MAX_FACES} supported"):
        Mesh(TRIANGLE, np.broadcast_to(np.array([0, 1, 2]), (MAX_FACES + 1, 3)))


def test_scene_totals_are_limited_too(monkeypatch):
    monkeypatch.setattr(raster.model.scene, "MAX_FACES", 2)
    scene = Scene()
    scene.add(Mesh(TRIANGLE, [[0, 1, 2]]))
    scene.add(Mesh(TRIANGLE, [[0, 1, 2]]))
    with raises(RasterValueError, r"Scene.add: the scene would hold 3 faces and 9 vertices; at most 2 faces"):
        scene.add(Mesh(TRIANGLE, [[0, 1, 2]]))
    assert len(scene.objects) == 2


def test_mesh_arrays_cannot_be_replaced_or_changed_in_place():
    mesh = Mesh(TRIANGLE, [[0, 1, 2]])
    with pytest.raises(AttributeError):
        mesh.faces = np.array([[0, 1, 99]])
    with pytest.raises(ValueError, match="read-only"):
        mesh.faces[0, 2] = 99
    with pytest.raises(ValueError, match="read-only"):
        mesh.positions[0, 0] = np.nan


# ---- materials and lights ----

@pytest.mark.parametrize("value, error, pattern", [
    ((1.0, np.nan, 0.0), MaterialError, r"Material.diffuse\[1\] must be finite; got nan"),
    ((1.0, 0.0, np.inf), MaterialError, r"Material.diffuse\[2\] must be finite; got inf"),
    ((1.0, -0.5, 0.0), MaterialError, r"Material.diffuse must be three non-negative numbers; got \[1.0, -0.5, 0.0\] "
                                      r"\(Material.diffuse\[1\] = -0.5\)"),
    ((1.0, 2e30, 0.0), MaterialError, r"Material.diffuse\[1\] must be at most 1e\+30 in absolute value"),
    ((1.0, 1.0), RasterTypeError, r"Material.diffuse must be 3 real numbers; got \(1.0, 1.0\)"),
    ((1.0, 1.0, 1.0, 1.0), RasterTypeError, r"Material.diffuse must be 3 real numbers"),
    ("red", RasterTypeError, r"Material.diffuse must be 3 real numbers; got dtype <U3"),
    (("1", "1", "1"), RasterTypeError, r"Material.diffuse must be 3 real numbers; got dtype <U1"),
])
def test_material_colours(value, error, pattern):
    with raises(error, pattern):
        Material(diffuse=value)


@pytest.mark.parametrize("name", ["ambient", "specular"])
def test_every_material_colour_is_checked(name):
    with raises(MaterialError, rf"Material.{name} must be three non-negative numbers"):
        Material(**{name: (0.0, 0.0, -1.0)})


@pytest.mark.parametrize("value, error, pattern", [
    (0.0, MaterialError, r"Material.shininess must be > 0 and at most 1e\+06; got 0.0"),
    (-3, MaterialError, r"Material.shininess must be > 0 and at most 1e\+06; got -3"),
    (2e6, MaterialError, r"Material.shininess must be > 0 and at most 1e\+06; got 2000000.0"),
    (np.nan, MaterialError, r"Material.shininess must be finite; got nan"),
    (np.inf, MaterialError, r"Material.shininess must be finite; got inf"),
    ("32", RasterTypeError, r"Material.shininess must be a real number; got '32' \(str\)"),
    (True, RasterTypeError, r"Material.shininess must be a real number; got True \(bool\)"),
])
def test_material_shininess(value, error, pattern):
    with raises(error, pattern):
        Material(shininess=value)


def test_material_mode_names_list_the_valid_ones():
    with raises(MaterialError, re.escape("Material.shading must be one of 'flat', 'gouraud', 'phong', 'unlit', "
                                         "'normals', 'depth'; got 'toon'")):
        Material(shading="toon")
    with raises(MaterialError, re.escape("Material.model must be one of 'blinn-phong', 'phong'; got 'cook'")):
        Material(model="cook")
    with raises(MaterialError, re.escape("Material.shading must be one of 'flat'")):
        Material(shading=None)
    with raises(RasterTypeError, r"Material.double_sided must be True or False; got 1"):
        Material(double_sided=1)


def test_material_attributes_are_checked_when_changed_later():
    material = Material()
    with raises(MaterialError, r"Material.shininess must be > 0"):
        material.shininess = 0.0
    with raises(MaterialError, r"Material.specular\[0\] must be finite"):
        material.specular = (np.nan, 0.0, 0.0)
    with raises(MaterialError, r"Material.shading must be one of"):
        material.shading = "toon"
    with pytest.raises(ValueError, match="read-only"):
        material.diffuse[0] = np.nan
    assert material.shininess == 32.0 and material.shading == "phong" and material.diffuse.tolist() == [0.8] * 3


@pytest.mark.parametrize("kwargs, error, pattern", [
    (dict(position=(0, 0, 1, 0.5)), LightError,
     r"Light.position w must be 0 \(directional\) or 1 \(point\); got 0.5"),
    (dict(position=(0, 0, 1, -1)), LightError, r"Light.position w must be 0 \(directional\) or 1 \(point\); got -1.0"),
    (dict(position=(0, 0, 0, 0)), LightError, r"a directional light needs a non-zero direction"),
    (dict(position=(0, 0, 1)), RasterTypeError, r"Light.position must be 4 real numbers; got \(0, 0, 1\)"),
    (dict(position=(0, np.nan, 1, 1)), LightError, r"Light.position\[1\] must be finite; got nan"),
    (dict(position=(0, 5e30, 1, 1)), LightError, r"Light.position\[1\] must be at most 1e\+30"),
    (dict(diffuse=(1, 1, -1)), LightError, r"Light.diffuse must be three non-negative numbers"),
    (dict(ambient=(np.inf, 1, 1)), LightError, r"Light.ambient\[0\] must be finite"),
    (dict(specular=(1, 1)), RasterTypeError, r"Light.specular must be 3 real numbers"),
    (dict(attenuation=(1, -0.1, 0)), LightError, r"Light.attenuation must be three non-negative numbers; "
                                                 r"got \[1.0, -0.1, 0.0\] \(Light.attenuation\[1\] = -0.1\)"),
    (dict(attenuation=(0, 1, 1)), LightError,
     r"Light.attenuation a must be > 0 so that a \+ b d \+ c d\^2 never reaches 0; got \(0.0, 1.0, 1.0\)"),
    (dict(attenuation=(np.nan, 0, 0)), LightError, r"Light.attenuation\[0\] must be finite"),
    (dict(space="object"), LightError, re.escape("Light.space must be one of 'world', 'camera'; got 'object'")),
])
def test_light_arguments(kwargs, error, pattern):
    with raises(error, pattern):
        Light(**kwargs)


def test_light_attributes_are_checked_when_changed_later():
    light = Light()
    with raises(LightError, r"Light.position w must be 0"):
        light.position = (1, 1, 1, 2)
    with raises(LightError, r"Light.attenuation a must be > 0"):
        light.attenuation = (0, 0, 1)
    assert light.position.tolist() == [1, 1, 1, 0] and light.attenuation.tolist() == [1, 0, 0]


# ---- cameras ----

@pytest.mark.parametrize("make, pattern", [
    (lambda: Camera.perspective(eye=(1, 2, 3), target=(1, 2, 3)),
     re.escape("Camera eye and target must differ; both are [1.0, 2.0, 3.0]")),
    (lambda: Camera.perspective(eye=(0, 0, 3), up=(0, 0, 2)),
     re.escape("Camera up [0.0, 0.0, 2.0] is parallel to the view direction [0.0, 0.0, -3.0]")),
    (lambda: Camera.perspective(eye=(0, 0, 3), up=(0, 0, -1)), r"Camera up .* is parallel to the view direction"),
    # 1e-7 rad off the view direction is parallel for float64's purposes
    (lambda: Camera.perspective(eye=(0, 0, 3), up=(1e-7, 0, 1)), r"Camera up .* is parallel"),
    (lambda: Camera.perspective(up=(0, 0, 0)), r"Camera up must be a non-zero vector"),
    (lambda: Camera.perspective(fovy=0), r"Camera.perspective fovy must be in \(0, 180\) degrees; got 0.0"),
    (lambda: Camera.perspective(fovy=180), r"fovy must be in \(0, 180\) degrees; got 180.0"),
    (lambda: Camera.perspective(fovy=-30), r"fovy must be in \(0, 180\) degrees; got -30.0"),
    (lambda: Camera.perspective(fovy=np.nan), r"Camera.perspective fovy must be finite; got nan"),
    (lambda: Camera.perspective(near=5, far=5), r"Camera.perspective near must be < far; got near=5.0, far=5.0"),
    (lambda: Camera.perspective(near=6, far=5), r"near must be < far; got near=6.0, far=5.0"),
    (lambda: Camera.perspective(near=0), r"Camera.perspective near must be > 0; got 0.0"),
    (lambda: Camera.perspective(near=-1), r"Camera.perspective near must be > 0; got -1.0"),
    (lambda: Camera.perspective(aspect=0), r"Camera aspect must be > 0 \(or None for width/height\); got 0.0"),
    (lambda: Camera.orthographic(left=1, right=1), r"Camera.orthographic left and right must differ; both are 1.0"),
    (lambda: Camera.orthographic(bottom=-2, top=-2),
     r"Camera.orthographic bottom and top must differ; both are -2.0"),
    (lambda: Camera.orthographic(near=1, far=-1), r"Camera.orthographic near must be < far; got near=1.0, far=-1.0"),
    (lambda: Camera.orthographic(left=np.inf), r"Camera.orthographic left must be finite; got inf"),
    (lambda: Camera.perspective(eye=(0, 0, 2e30)), r"Camera eye\[2\] must be at most 1e\+30"),
    (lambda: Camera.perspective(target=(np.nan, 0, 0)), r"Camera target\[0\] must be finite"),
    (lambda: Camera("fisheye", {}, (0, 0, 1), (0, 0, 0), (0, 1, 0)),
     re.escape("Camera projection must be one of 'perspective', 'orthographic', 'frustum'; got 'fisheye'")),
])
def test_camera_arguments(make, pattern):
    with raises(CameraError, pattern):
        make()


def test_camera_argument_types():
    with raises(RasterTypeError, r"Camera.perspective fovy must be a real number; got '45' \(str\)"):
        Camera.perspective(fovy="45")
    with raises(RasterTypeError, r"Camera eye must be 3 real numbers; got \[0, 0\]"):
        Camera.perspective(eye=[0, 0])


def test_legal_but_unusual_cameras_are_accepted():
    # orthographic near may be negative (glOrtho), a mirrored frustum is allowed, and an up vector
    # barely off the view direction (1e-4 rad) still defines a basis
    Camera.orthographic(left=1, right=-1, near=-5, far=5)
    camera = Camera.perspective(eye=(0, 0, 3), up=(1e-4, 0, 1), fovy=1e-3, near=1e-9, far=1e9)
    assert np.all(np.isfinite(camera.view_from_world))


# ---- renders ----

@pytest.mark.parametrize("width, height, error, pattern", [
    (0, 10, RenderError, r"width must be a positive integer; got 0"),
    (10, -3, RenderError, r"height must be a positive integer; got -3"),
    (10.0, 10, RasterTypeError, r"width must be a positive integer; got 10.0 \(float\)"),
    (10, "10", RasterTypeError, r"height must be a positive integer; got '10' \(str\)"),
    (True, 10, RasterTypeError, r"width must be a positive integer; got True \(bool\)"),
    (None, 10, RasterTypeError, r"width must be a positive integer; got None \(NoneType\)"),
    (32769, 10, RenderError, r"width must be at most 32768 pixels \(the fixed-point range of the rasterizer\); "
                             r"got 32769"),
])
def test_render_sizes(width, height, error, pattern):
    with raises(error, pattern):
        Renderer(width, height)
    with raises(error, pattern):
        render(Scene(), width, height)


def test_numpy_integer_sizes_are_accepted():
    assert Renderer(np.int64(8), np.uint16(4)).render(Scene()).color.shape == (4, 8, 3)


def test_a_render_larger_than_memory_says_how_many_bytes_before_allocating(monkeypatch):
    allocations = []
    monkeypatch.setattr(raster.pipeline.memory, "available_memory", lambda: 10**6)
    monkeypatch.setattr(raster.pipeline.framebuffer.np, "empty", lambda *a, **k: allocations.append(a))
    # 12 bytes per pixel: color 3 x uint8, depth float32, object_id int32, alpha uint8
    with raises(RenderError, r"a 1000x500 render needs 6,000,000 bytes, but only 1,000,000 bytes of memory are "
                             r"available"):
        Renderer(1000, 500)
    assert allocations == []


def test_render_arguments_are_checked():
    renderer = Renderer(8, 8)
    with raises(RasterTypeError, r"Renderer.render scene must be a raster.Scene; got list"):
        renderer.render([])
    with raises(RasterTypeError, r"Renderer.render normals must be True or False; got 'yes'"):
        renderer.render(Scene(), normals="yes")


# ---- scenes ----

def test_scene_arguments():
    with raises(RasterTypeError, r"Scene camera must be a raster.Camera; got dict"):
        Scene(camera={})
    with raises(RasterTypeError, r"Scene lights\[1\] must be a raster.Light; got tuple"):
        Scene(lights=[Light(), (1, 1, 1, 0)])
    with raises(RasterTypeError, r"Scene lights must be a sequence of raster.Light; got Light"):
        Scene(lights=Light())
    with pytest.raises(AttributeError):
        Scene(lights=[Light()]).lights.append("lamp")
    with raises(RasterValueError, r"Scene background must be three non-negative numbers"):
        Scene(background=(0, 0, -1))
    scene = Scene()
    with raises(RasterTypeError, r"Scene.add mesh must be a raster.Mesh or a trimesh.Trimesh; got ndarray"):
        scene.add(TRIANGLE)
    with raises(RasterTypeError, r"Scene.add material must be a raster.Material or raster.PBRMaterial; got str"):
        scene.add(Mesh(TRIANGLE, [[0, 1, 2]]), "red")
    assert scene.objects == ()
    with pytest.raises(AttributeError):
        scene.objects.append(None)


@pytest.mark.parametrize("transform, error, pattern", [
    (np.eye(3), RasterTypeError, r"transform must be a 4x4 matrix; got shape \(3, 3\)"),
    ("identity", RasterTypeError, r"transform must be a 4x4 matrix of real numbers"),
    (np.where(np.eye(4) == 1, 1.0, np.nan), RasterValueError, r"transform\[0\]\[1\] must be finite; got nan"),
    (np.diag([1.0, 1.0, 1.0, 2.0]), RasterValueError,
     re.escape("transform must be affine (last row 0, 0, 0, 1); got [0.0, 0.0, 0.0, 2.0]")),
    (np.diag([1.0, 0.0, 1.0, 1.0]), RasterValueError,
     r"transform's upper 3x3 must be invertible, with a condition number at most 1e\+12 .* singular values are "
     r"\[1.0, 1.0, 0.0\]"),
    (np.diag([1e7, 1e-7, 1.0, 1.0]), RasterValueError, r"condition number at most 1e\+12"),
    (np.diag([1e-31, 1e-31, 1e-31, 1.0]), RasterValueError, r"and a scale in \[1e-30, 1e\+30\]"),
])
def test_scene_transforms(transform, error, pattern):
    scene = Scene()
    with raises(error, pattern):
        scene.add(Mesh(TRIANGLE, [[0, 1, 2]]), transform=transform)
    assert scene.objects == ()


def test_scene_objects_are_checked_when_changed_later():
    scene = Scene()
    scene.add(Mesh(TRIANGLE, [[0, 1, 2]]))
    item = scene.objects[0]
    with raises(RasterTypeError, r"Scene object mesh must be a raster.Mesh; got NoneType"):
        item.mesh = None
    with raises(RasterTypeError, r"Scene object material must be a raster.Material or raster.PBRMaterial; got str"):
        item.material = "red"
    with raises(RasterValueError, r"transform must be affine"):
        item.transform = np.ones((4, 4))


def test_coordinates_beyond_the_transformed_range_are_refused_at_render():
    # positions and scale each legal (1e30), but together beyond 1e60 in eye space
    scene = Scene(camera=Camera.perspective(eye=(0, 0, 3)))
    scene.add(Mesh(TRIANGLE * 1e30, [[0, 1, 2]]))
    c = 0.9e30 * np.sqrt(0.5)  # 0.9e30 times a rotation by 45 degrees about z: rows of absolute sum 1.27e30
    scene.add(Mesh(TRIANGLE * 1e30, [[0, 1, 2]]), transform=[[c, -c, 0, 0], [c, c, 0, 0], [0, 0, 0.9e30, 0], [0, 0, 0, 1]])
    with raises(RasterValueError, r"Scene object 1: its mesh \(positions up to 1e\+30\), transform and the camera "
                                  r"reach coordinates of 1.27279e\+60 in eye space; at most 1e\+60 are supported"):
        render(scene, 8, 8)


def test_an_extreme_orthographic_box_is_refused_at_render():
    # 2 / (right - left) = 2e59 scales clip x; a 100-unit mesh reaches 2e61
    scene = Scene(camera=Camera.orthographic(left=0, right=1e-59))
    scene.add(Mesh(TRIANGLE * 100, [[0, 1, 2]]))
    with raises(RasterValueError, r"Scene object 0: .* in clip space; at most 1e\+60"):
        render(scene, 8, 8)


# ---- Python's big integers, anywhere a number is taken ----

BIG = 10**400
HUGE = 10**5000  # beyond the 4,300 digits Python will convert to a string


@pytest.mark.parametrize("make, error, pattern", [
    (lambda: Material(shininess=BIG), MaterialError, r"Material.shininess must be finite; got 1.000e\+400 \(an "
                                                     r"integer of 401 digits\), beyond the range of a float"),
    (lambda: Material(diffuse=(0, BIG, 0)), MaterialError, r"Material.diffuse\[1\] must be finite; got 1.000e\+400"),
    (lambda: Material(ambient=np.array([HUGE, 0, 0], dtype=object)), MaterialError,
     r"Material.ambient\[0\] must be finite; got 1.000e\+5000 \(an integer of 5001 digits\)"),
    (lambda: Material(specular=(0.5, -BIG, 0)), MaterialError, r"Material.specular\[1\] must be finite; got "
                                                               r"-1.000e\+400"),
    (lambda: Material(shading=HUGE), MaterialError, r"Material.shading must be one of .*; got 1.000e\+5000"),
    (lambda: Camera.perspective(fovy=BIG), CameraError, r"Camera.perspective fovy must be finite; got 1.000e\+400"),
    (lambda: Camera.perspective(far=HUGE), CameraError, r"Camera.perspective far must be finite; got 1.000e\+5000"),
    (lambda: Camera.perspective(aspect=BIG), CameraError, r"Camera aspect must be finite; got 1.000e\+400"),
    (lambda: Camera.perspective(eye=(0, BIG, 0.5)), CameraError, r"Camera eye\[1\] must be finite; got 1.000e\+400"),
    (lambda: Camera.orthographic(left=-BIG), CameraError, r"Camera.orthographic left must be finite"),
    (lambda: Camera.frustum(top=BIG), CameraError, r"Camera.frustum top must be finite"),
    (lambda: Camera.from_intrinsics(100, 100, 50, 50, BIG, 100), CameraError,
     r"Camera.from_intrinsics width must be at most 2147483647; got 1.000e\+400"),
    (lambda: Camera.perspective().intrinsics(64, HUGE), CameraError,
     r"Camera.intrinsics height must be at most 2147483647; got 1.000e\+5000"),
    (lambda: Camera.from_pose(np.array([[1, 0, 0, BIG], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], dtype=object)),
     CameraError, r"world_from_camera\[0\]\[3\] must be finite; got 1.000e\+400"),
    (lambda: Renderer(BIG, 1), RenderError, r"width must be at most 32768 pixels \(the fixed-point range of the "
                                            r"rasterizer\); got 1.000e\+400 \(an integer of 401 digits\)"),
    (lambda: Renderer(1, -HUGE), RenderError, r"height must be a positive integer; got -1.000e\+5000"),
    (lambda: Renderer(8, 8, samples=HUGE), RenderError, r"Renderer samples must be one of 1, 2, 4, 8, 16; got "
                                                        r"1.000e\+5000"),
    (lambda: render(Scene(), 2**70, 8), RenderError, r"width must be at most 32768 .*; got 1180591620717411303424"),
    (lambda: Light((BIG, 0, 0, 1)), LightError, r"Light.position\[0\] must be finite; got 1.000e\+400"),
    (lambda: Light((BIG, 0.5, 0, 1)), LightError, r"Light.position\[0\] must be finite"),  # beside a float
    (lambda: Light(diffuse=[0, 0, HUGE]), LightError, r"Light.diffuse\[2\] must be finite"),
    (lambda: Light(attenuation=(1, BIG, 0)), LightError, r"Light.attenuation\[1\] must be finite"),
    (lambda: Light(shadow_resolution=HUGE), LightError, r"Light.shadow_resolution must be a power of two from 16 "
                                                        r"to 8192 \(texels a side\); got 1.000e\+5000"),
    (lambda: Light(shadow_softness=BIG), LightError, r"Light.shadow_softness must be finite"),
    (lambda: Scene(background=(BIG, 0, 0)), RasterValueError, r"Scene background\[0\] must be finite"),
    (lambda: Scene().add(Mesh(TRIANGLE, [[0, 1, 2]]), transform=[[1, 0, 0, BIG], [0, 1, 0, 0], [0, 0, 1, 0],
                                                                 [0, 0, 0, 1]]),
     RasterValueError, r"transform\[0\]\[3\] must be finite; got 1.000e\+400"),
    (lambda: Scene().add(Mesh(TRIANGLE, [[0, 1, 2]]), transform=np.array(
        [[HUGE, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], dtype=object)),
     RasterValueError, r"transform\[0\]\[0\] must be finite; got 1.000e\+5000"),
    (lambda: Mesh([[0, 0, 0], [1, 0, 0], [0, BIG, 0]], [[0, 1, 2]]), MeshError,
     r"Mesh positions\[2\]\[1\] must be finite; got 1.000e\+400"),
    (lambda: Mesh([[0, 0, 0.5], [1, 0, 0], [0, BIG, 0]], [[0, 1, 2]]), MeshError, r"Mesh positions\[2\]\[1\]"),
    (lambda: Mesh(TRIANGLE, [[0, 1, 2]], normals=[[0, 0, 1], [0, 0, 1], [0, 0, HUGE]]), MeshError,
     r"Mesh normals\[2\]\[2\] must be finite"),
    (lambda: Mesh(TRIANGLE, [[0, 1, 2]], uv=[[0, 0], [1, 0], [BIG, 1]]), MeshError, r"Mesh uv\[2\]\[0\] must be finite"),
    (lambda: Mesh(TRIANGLE, [[0, 1, 2]], colors=[[0, 0, 1], [0, 0, 1], [0, BIG, 1]]), MeshError,
     r"Mesh colors\[2\]\[1\] must be finite"),
    (lambda: Mesh(TRIANGLE, [[0, 1, 2**70]]), MeshError,
     r"Mesh faces\[0\]\[2\] = 1180591620717411303424 is out of range: expected 0 <= index < 3"),
    (lambda: Mesh(TRIANGLE, np.array([[0, -HUGE, 2]], dtype=object)), MeshError,
     r"Mesh faces\[0\]\[1\] = -1.000e\+5000 \(an integer of 5001 digits\) is out of range"),
])
def test_big_integers_give_the_documented_error(make, error, pattern):
    with raises(error, pattern):
        make()


def test_python_integers_in_object_arrays_are_numbers():
    object_faces = np.array([[0, 1, 2]], dtype=object)
    mesh = Mesh(np.array(TRIANGLE.tolist(), dtype=object), object_faces)
    assert mesh.faces.dtype == np.int32 and mesh.positions.dtype == np.float64
    assert np.array_equal(Light(np.array([2**64, 0, 0, 1], dtype=object)).position, [2.0**64, 0, 0, 1])
    with raises(RasterTypeError, r"Material.diffuse must be 3 real numbers; got dtype object"):
        Material(diffuse=np.array(["a", 1, 2], dtype=object))


# ---- attributes set after construction: checked as the constructor checks them, atomically ----

def _camera_state(camera):
    return (camera.projection, dict(camera.params), camera.eye.tolist(), camera.target.tolist(), camera.up.tolist(),
            camera.aspect)


@pytest.mark.parametrize("attribute, value, error, pattern", [
    ("aspect", 0, CameraError, r"Camera aspect must be > 0 \(or None for width/height\); got 0.0"),
    ("aspect", -1, CameraError, r"Camera aspect must be > 0 .*; got -1.0"),
    ("aspect", np.nan, CameraError, r"Camera aspect must be finite; got nan"),
    ("aspect", "wide", RasterTypeError, r"Camera aspect must be a real number; got 'wide'"),
    ("eye", [0, 0], RasterTypeError, r"Camera eye must be 3 real numbers; got \[0, 0\]"),
    ("eye", (0, 0, 0), CameraError, r"Camera eye and target must differ; both are \[0.0, 0.0, 0.0\]"),
    ("eye", (0, 0, np.inf), CameraError, r"Camera eye\[2\] must be finite; got inf"),
    ("eye", (0, 0, 3e30), CameraError, r"Camera eye\[2\] must be at most 1e\+30 in absolute value"),
    ("target", (0, 0, 3), CameraError, r"Camera eye and target must differ"),
    ("target", None, RasterTypeError, r"Camera target must be 3 real numbers"),
    ("up", (0, 0, 0), CameraError, r"Camera up must be a non-zero vector"),
    ("up", (0, 0, 1), CameraError, r"Camera up \[0.0, 0.0, 1.0\] is parallel to the view direction"),
    ("projection", "fisheye", CameraError, r"Camera projection must be one of 'perspective', 'orthographic', "
                                           r"'frustum'; got 'fisheye'"),
    ("projection", "orthographic", CameraError, r"Camera params \(orthographic\) must be exactly left, right, "
                                                r"bottom, top, near, far; got fovy, near, far"),
    ("params", dict(fovy=0, near=0.1, far=10), CameraError, r"Camera.perspective fovy must be in \(0, 180\)"),
    ("params", dict(fovy=45, near=0, far=10), CameraError, r"Camera.perspective near must be > 0; got 0.0"),
    ("params", dict(fovy=45, near=2, far=1), CameraError, r"Camera.perspective near must be < far"),
    ("params", dict(fovy=45, near=0.1), CameraError, r"Camera params \(perspective\) must be exactly fovy, near, "
                                                     r"far; got fovy, near"),
    ("params", [45, 0.1, 10], RasterTypeError, r"Camera params must be a mapping of fovy, near, far; got list"),
    ("params", dict(fovy=1e-320, near=0.1, far=10), CameraError, r"projection matrix cannot be finite"),
    ("near", 0, CameraError, r"Camera.perspective near must be > 0; got 0"),
    ("near", 100, CameraError, r"Camera.perspective near must be < far; got near=100.0, far=100.0"),
    ("far", "far", RasterTypeError, r"Camera.perspective far must be a real number; got 'far'"),
    ("far", 10**400, CameraError, r"Camera.perspective far must be finite; got 1.000e\+400"),
])
def test_camera_attributes_set_later_are_checked_as_made_and_a_refusal_changes_nothing(attribute, value, error,
                                                                                        pattern):
    camera = Camera.perspective(eye=(0, 0, 3))
    before = _camera_state(camera)
    with raises(error, pattern):
        setattr(camera, attribute, value)
    assert _camera_state(camera) == before
    scene = Scene(camera=camera)
    scene.add(Mesh(TRIANGLE, [[0, 1, 2]]))
    assert (render(scene, 8, 8).object_id == 0).any()


def test_camera_attributes_of_other_projections_are_checked_too():
    for camera, params, pattern in [
            (Camera.orthographic(), dict(left=1, right=1, bottom=-1, top=1, near=0, far=1),
             r"Camera.orthographic left and right must differ"),
            (Camera.orthographic(), dict(left=-1, right=1, bottom=-1, top=1, near=0.0, far=5e-324),
             r"cannot be finite"),
            (Camera.frustum(), dict(left=0.1, right=-0.1, bottom=-0.1, top=0.1, near=0.1, far=10),
             r"Camera.frustum left must be < right"),
            (Camera.frustum(), dict(left=-0.1, right=0.1, bottom=-0.1, top=0.1, near=-1, far=10),
             r"Camera.frustum near must be > 0")]:
        before = _camera_state(camera)
        with raises(CameraError, pattern):
            camera.params = params
        assert _camera_state(camera) == before


def test_camera_attributes_set_later_draw_as_a_camera_made_with_them():
    changed = Camera.perspective(eye=(0, 0, 3))
    changed.eye, changed.aspect = (1, 1, 4), 2.0
    changed.params = dict(fovy=60, near=0.1, far=30)
    changed.near, changed.far = 0.5, 20
    made = Camera.perspective(60, 0.5, 20, eye=(1, 1, 4), aspect=2.0)
    frames = []
    for camera in (changed, made):
        scene = Scene(camera=camera, lights=[Light()])
        scene.add(raster.primitives.icosphere(2))
        frames.append(render(scene, 24, 16))
    assert (frames[0].object_id == 0).sum() > 20
    assert np.array_equal(frames[0].color, frames[1].color)
    with pytest.raises(TypeError):  # a read-only mapping: assign a new one
        changed.params["fovy"] = 0.0


@pytest.mark.parametrize("make", [
    lambda: Camera.orthographic(near=0.0, far=5e-324),
    lambda: Camera.orthographic(left=0.0, right=5e-324),
    lambda: Camera.orthographic(bottom=-1e-320, top=0.0),
    lambda: Camera.perspective(fovy=1e-320),
    lambda: Camera.perspective(fovy=1e-305),  # finite at aspect 1, not at a 1 x 32768 render's
    lambda: Camera.frustum(left=0.0, right=1e-320),
])
def test_a_camera_whose_matrices_cannot_be_finite_is_refused_when_made_without_a_warning(make):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with raises(CameraError, r"Camera: its view or projection matrix cannot be finite"):
            make()


def test_the_narrowest_finite_camera_renders_at_every_aspect_without_a_warning():
    camera = Camera.perspective(fovy=1e-300, eye=(0, 0, 3))
    scene = Scene(camera=camera)
    scene.add(Mesh(TRIANGLE, [[0, 1, 2]]))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for width, height in ((1, 64), (64, 1), (8, 8)):
            with raises(RasterValueError, r"reach coordinates of"):  # 1e300 scales clip space beyond 1e60
                render(scene, width, height)


@pytest.mark.parametrize("attribute, value", [
    ("width", 64), ("height", 10**6), ("samples", 4), ("color_space", "srgb"), ("alpha", True), ("width", BIG)],
    ids=["width", "height", "samples", "color_space", "alpha", "width-big"])
def test_renderer_settings_are_fixed_when_it_is_made(attribute, value):
    renderer = Renderer(16, 12)
    with raises(RenderError, rf"Renderer {attribute} is fixed when the renderer is made .*make a new Renderer"):
        setattr(renderer, attribute, value)
    assert (renderer.width, renderer.height, renderer.samples, renderer.color_space, renderer.alpha) == \
        (16, 12, 1, "linear", False)
    scene = Scene()
    scene.add(raster.primitives.icosphere(3))
    assert renderer.render(scene).color.shape == (12, 16, 3)


def test_the_depth_output_stays_within_near_and_far():
    # found by a probe of triangles crossing the near and far planes: snapping moves the clipped polygon's
    # coverage a fraction of a pixel past the clipped edge, where depth extrapolates beyond near (by 1.3e-5)
    crossing = [[-1.4415164464991999, 0.4232657692327231, 3.960516567073311],
                [1.4200736041690591, 0.8463742995360453, 2.7176549699311945],
                [-1.7429473346939384, 1.1737486954519647, 3.1036634342945786]]
    cases = [(Camera.orthographic(-2, 2, -2, 2, 0.0, 4.8127, eye=(0, 0, 3)), np.array(crossing), "flat")]
    rng = np.random.default_rng(3)
    for trial in range(120):
        ortho = trial % 2 == 0
        near, far = (0.0, 4.8127) if ortho else (0.5, 4.8127)
        camera = (Camera.orthographic(-2, 2, -2, 2, near, far, eye=(0, 0, 3)) if ortho
                  else Camera.perspective(60, near, far, eye=(0, 0, 3)))
        at = far if trial % 4 < 2 else (near if ortho else 0.6)  # the plane the triangle crosses
        positions = rng.uniform(-2, 2, (3, 3)) * (1 if ortho else 0.3 + at / 3)
        positions[:, 2] = 3 - at + rng.uniform(-1, 1, 3)
        cases.append((camera, positions, ("flat", "phong", "gouraud", "unlit", "depth")[trial % 5]))
    renderer = Renderer(128, 128)
    drawn = 0
    for camera, positions, shading in cases:
        scene = Scene(camera=camera, lights=[Light()])
        scene.add(Mesh(positions, [[0, 1, 2]]), Material(shading=shading, double_sided=True))
        frame = renderer.render(scene)
        depth = frame.depth[frame.object_id == 0]
        drawn += len(depth)
        # the bounds as the float32 output can hold them
        assert np.all(depth >= np.float32(camera.near)) and np.all(depth <= np.float32(camera.far)), \
            (camera, positions.tolist(), shading, depth.min(), depth.max())
    assert drawn > 100_000


def test_a_tiny_light_direction_lights_like_a_unit_one():
    # |xyz|^2 underflows to 0 for 1e-200; the light must still point along +z
    frames = []
    for direction in ((0.0, 0.0, 1e-200, 0.0), (0.0, 0.0, 1.0, 0.0)):
        scene = Scene(camera=Camera.perspective(eye=(0, 0, 3)), lights=[Light(position=direction)])
        scene.add(Mesh(TRIANGLE, [[0, 1, 2]]), Material(ambient=(0, 0, 0), diffuse=(0.5, 0.5, 0.5), shading="flat"))
        frames.append(render(scene, 16, 16))
    drawn = frames[1].object_id == 0
    assert drawn.sum() > 20 and (frames[1].color[drawn] == 128).all()  # round(255 * 0.5 * (l.n = 1))
    assert np.array_equal(frames[0].color, frames[1].color)


# ---- load_mesh ----

def _triangles(mesh):
    """The set of a mesh's triangles as tuples of corner coordinates, rounded against float noise."""
    return {tuple(map(tuple, np.round(mesh.positions[f], 9))) for f in mesh.faces}


def _rotations(triangles):
    return {t[k:] + t[:k] for t in triangles for k in range(3)}


@pytest.mark.parametrize("suffix", ["obj", "ply", "stl", "glb", "off"])
def test_load_mesh_reads_every_format_trimesh_writes(tmp_path, suffix):
    positions = np.array([(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)])
    faces = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]
    path = tmp_path / f"tetra.{suffix}"
    trimesh.Trimesh(positions, faces, process=False).export(path)
    mesh = load_mesh(path)
    expected = _triangles(Mesh(positions, faces))
    # a format may start a triangle at another corner, never reverse it
    assert _triangles(mesh) <= _rotations(expected) and len(mesh.faces) == 4
    assert mesh.name == "tetra"


def test_load_mesh_flattens_a_scene_with_its_node_transforms(tmp_path):
    scene = trimesh.Scene()
    single = trimesh.Trimesh([(0, 0, 0), (1, 0, 0), (0, 1, 0)], [[0, 1, 2]], process=False)
    pair = trimesh.Trimesh([(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)], [[0, 1, 2], [0, 2, 3]], process=False)
    moved = np.eye(4)
    moved[:3, 3] = (10, 0, 0)
    scaled = np.diag([2.0, 2.0, 2.0, 1.0])
    scaled[:3, 3] = (0, 5, 0)
    scene.add_geometry(single, node_name="single", transform=moved)
    scene.add_geometry(pair, node_name="pair", transform=scaled)
    path = tmp_path / "two.glb"
    scene.export(path)
    mesh = load_mesh(path)
    expected = {((10, 0, 0), (11, 0, 0), (10, 1, 0)),  # single, moved by +10 x
                ((0, 5, 0), (2, 5, 0), (0, 7, 0)), ((0, 5, 0), (0, 7, 0), (0, 5, 2))}  # pair, scaled 2 then +5 y
    assert len(mesh.faces) == 3 and _triangles(mesh) <= _rotations(expected)
    assert len(_triangles(mesh)) == 3


@pytest.mark.parametrize("name, content, pattern", [
    ("empty.obj", b"", r"load_mesh: .*empty.obj holds no triangles"),
    ("points.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\n", r"load_mesh: .*points.obj holds a PointCloud, not triangles"),
    ("noise.obj", bytes(range(256)) * 8, r"load_mesh: .*noise.obj holds no triangles"),
    ("noise.stl", bytes(range(256)) * 8, r"load_mesh: .*noise.stl holds no triangles"),
    ("noise.ply", b"ply\nformat nonsense\n" + bytes(range(256)), r"load_mesh: cannot read .*noise.ply: "),
    ("noise.glb", b"glTF" + bytes(range(256)), r"load_mesh: cannot read .*noise.glb: "),
    ("nan.obj", b"v 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n",
     r"load_mesh: .*nan.obj: Mesh positions\[1\] must be finite; got \[1.0, nan, 0.0\]"),
    ("index.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", r"load_mesh: .*index.obj: line 4 \('f 1 2 9'\): position index 9 is out of range: the file has 3 v lines"),
    ("mesh.foo", b"v 0 0 0\n", r"load_mesh: .*mesh.foo is not in a supported mesh format \(its suffix '.foo' is "
                               r"not one\); supported: .*\.obj, .*\.ply, .*\.stl"),
    ("mesh", b"v 0 0 0\n", r"it has no suffix to tell its format by"),
])
def test_load_mesh_bad_files(tmp_path, name, content, pattern):
    path = tmp_path / name
    path.write_bytes(content)
    with raises(MeshFileError, pattern):
        load_mesh(path)


def test_load_mesh_missing_file_folder_and_option(tmp_path):
    with raises(MeshFileError, r"load_mesh: no such file: .*nowhere.obj"):
        load_mesh(tmp_path / "nowhere.obj")
    with raises(MeshFileError, r"load_mesh: .* is a folder, not a mesh file"):
        load_mesh(tmp_path)
    with raises(MeshError, re.escape("load_mesh normals must be one of 'auto', 'vertex', 'face'; got 'smooth'")):
        load_mesh(tmp_path / "nowhere.obj", normals="smooth")
