"""Mesh uv and vertex colours, the normals modes ("auto" crease normals, "vertex", "face") and trimesh input."""

import math
import warnings

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

import assets
import raster
from raster import AssetWarning, Material, Mesh, MeshError, RasterTypeError, Scene, Texture

TRIANGLE = np.array([(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)])


def geometric_normals(mesh):
    p = mesh.positions[mesh.faces]
    n = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    return n / np.linalg.norm(n, axis=1, keepdims=True)


# ---- uv and colours ----

def test_uv_and_colours_are_stored_read_only_as_float64():
    uv = [(0, 0), (1, 0), (0.5, 2)]
    mesh = Mesh(TRIANGLE, [[0, 1, 2]], uv=uv, colors=[(1.0, 0.5, 0.0), (0, 0, 0), (0.25, 0.25, 0.25)])
    assert mesh.uv.dtype == np.float64 and mesh.uv.tolist() == [[0, 0], [1, 0], [0.5, 2]]
    assert mesh.colors.shape == (3, 4) and mesh.colors[0].tolist() == [1.0, 0.5, 0.0, 1.0]  # RGB gets alpha 1
    for array in (mesh.uv, mesh.colors):
        assert not array.flags.writeable
    assert repr(mesh) == "<Mesh: 3 vertices, 1 faces, uv, colors>"
    plain = Mesh(TRIANGLE, [[0, 1, 2]])
    assert plain.uv is None and plain.colors is None


def test_uint8_colours_are_eight_bit_values():
    colors = np.array([(255, 0, 51, 128), (0, 255, 0, 255), (1, 2, 3, 4)], dtype=np.uint8)
    mesh = Mesh(TRIANGLE, [[0, 1, 2]], colors=colors)
    assert np.array_equal(mesh.colors, colors / 255.0)


@pytest.mark.parametrize("uv, error, pattern", [
    (np.zeros((3, 3)), RasterTypeError, r"Mesh uv must have shape \(N, 2\); got \(3, 3\)"),
    (np.zeros((2, 2)), RasterTypeError, r"Mesh uv must have one row per position, shape \(3, 2\); got \(2, 2\)"),
    ([(0, 0), (np.nan, 1), (0, 1)], MeshError, r"Mesh uv\[1\] must be finite; got \[nan, 1.0\]"),
    ([(0, 0), (1, 1), (0, np.inf)], MeshError, r"Mesh uv\[2\] must be finite"),
    ([(0, 0), (1, 1), (0, 1e7)], MeshError, r"Mesh uv\[2\]\[1\] must be at most 1.04858e\+06 in absolute value"),
    ([("a", "b")] * 3, RasterTypeError, r"Mesh uv must be an \(N, 2\) array of real numbers; got dtype <U1"),
])
def test_bad_uv(uv, error, pattern):
    with pytest.raises(error, match=pattern):
        Mesh(TRIANGLE, [[0, 1, 2]], uv=uv)


@pytest.mark.parametrize("colors, error, pattern", [
    (np.zeros((3, 2)), RasterTypeError, r"Mesh colors must have shape \(N, 3\) or \(N, 4\); got \(3, 2\)"),
    (np.zeros((4, 3)), RasterTypeError, r"Mesh colors must have one row per position, shape \(3, 3\) or \(3, 4\); "
                                        r"got \(4, 3\)"),
    ([(0, 0, 0.5), (0, 1.5, 0), (0, 0, 0)], MeshError, r"Mesh colors\[1\]\[1\] = 1.5 is out of range: expected "
                                                       r"floats in \[0, 1\] \(or uint8 0-255\); 1 vertices"),
    ([(0, 0, -0.1)] * 3, MeshError, r"Mesh colors\[0\]\[2\] = -0.1 is out of range.*3 vertices are out of range"),
    ([(0, np.nan, 0)] * 3, MeshError, r"Mesh colors\[0\]\[1\] = nan is out of range"),
    ([(255, 0, 0)] * 3, RasterTypeError, r"Mesh colors must be .* got dtype int64 \(write 8-bit colours as uint8"),
    (np.ones((3, 3), bool), RasterTypeError, r"Mesh colors must be an \(N, 3\) or \(N, 4\) array .* got dtype bool"),
])
def test_bad_colours(colors, error, pattern):
    with pytest.raises(error, match=pattern):
        Mesh(TRIANGLE, [[0, 1, 2]], colors=colors)


# ---- normals modes ----

def test_auto_normals_keep_a_box_sharp():
    mesh = Mesh.from_trimesh(trimesh.creation.box())
    assert len(mesh.positions) == 24 and len(mesh.faces) == 12  # each corner split three ways
    # every corner of every face carries that face's own normal
    assert np.allclose(mesh.normals[mesh.faces], geometric_normals(mesh)[:, None, :], atol=1e-12)
    assert np.allclose(np.abs(mesh.normals).max(axis=1), 1.0)  # axis-aligned


def test_auto_normals_keep_a_sphere_smooth_and_equal_to_averaged_ones():
    sphere = trimesh.creation.icosphere(subdivisions=3)
    auto, vertex = Mesh.from_trimesh(sphere), Mesh.from_trimesh(sphere, normals="vertex")
    assert np.array_equal(auto.positions, vertex.positions) and np.array_equal(auto.faces, vertex.faces)
    assert np.allclose(auto.normals, vertex.normals, atol=1e-12)


def test_auto_normals_of_a_cylinder_are_smooth_round_the_side_and_sharp_at_the_caps():
    mesh = Mesh.from_trimesh(trimesh.creation.cylinder(radius=1.0, height=2.0, sections=24))
    geometric = geometric_normals(mesh)
    cap = np.abs(geometric[:, 2]) > 0.99
    corners = mesh.normals[mesh.faces]
    assert np.allclose(corners[cap], geometric[cap][:, None, :], atol=1e-12)
    side = corners[~cap]
    assert np.allclose(side[..., 2], 0.0, atol=1e-12)  # horizontal: not bent toward the caps
    radial = mesh.positions[mesh.faces[~cap]][..., :2]
    radial /= np.linalg.norm(radial, axis=-1, keepdims=True)
    # an area-weighted mean of the side faces beside the vertex (two of one quad, one of the next):
    # outward, within half a section (7.5 degrees) of the radial direction
    assert np.all(np.einsum("...i,...i->...", side[..., :2], radial) > math.cos(math.radians(7.5)))


def hinge(degrees):
    """Two triangles sharing the edge (0, 0, 0)-(0, 1, 0), their normals `degrees` apart."""
    a = math.radians(degrees)
    positions = [(0, 0, 0), (0, 1, 0), (-1, 0, 0), (math.cos(a), 0, math.sin(a))]
    return trimesh.Trimesh(positions, [[0, 1, 2], [0, 3, 1]], process=False)


@pytest.mark.parametrize("degrees, crease, vertices", [(29.0, 30.0, 4), (31.0, 30.0, 6), (60.0, 61.0, 4),
                                                       (60.0, 59.0, 6), (120.0, 180.0, 4)])
def test_the_crease_angle_decides_where_vertices_split(degrees, crease, vertices):
    mesh = Mesh.from_trimesh(hinge(degrees), crease_angle=crease)
    assert len(mesh.positions) == vertices
    if vertices == 4:  # shared: the normal on the hinge halves the angle
        half = math.radians(degrees / 2)
        assert np.allclose(mesh.normals[0], (-math.sin(half), 0, math.cos(half)), atol=1e-12)


def test_crease_angle_must_be_degrees_in_range():
    with pytest.raises(MeshError, match=r"crease_angle must be in \[0, 180\] degrees; got 200"):
        Mesh.from_trimesh(hinge(10.0), crease_angle=200)
    with pytest.raises(RasterTypeError, match=r"crease_angle must be a real number"):
        Mesh.from_trimesh(hinge(10.0), crease_angle="sharp")


def test_a_texture_seam_does_not_crease():
    """Files split vertices where texture coordinates jump: the normals must stay smooth across."""
    sphere = trimesh.creation.icosphere(subdivisions=2)
    faces = sphere.faces.copy()
    positions = list(sphere.vertices)
    uv = [(0.0, 0.0)] * len(positions)
    copies = {}
    for f in range(0, len(faces), 2):  # every other face gets its own copies of its vertices
        for k in range(3):
            v = faces[f, k]
            if v not in copies:
                copies[v] = len(positions)
                positions.append(sphere.vertices[v])
                uv.append((1.0, 1.0))
            faces[f, k] = copies[v]
    seamed = trimesh.Trimesh(positions, faces, process=False,
                             visual=trimesh.visual.TextureVisuals(uv=np.array(uv)))
    mesh = Mesh.from_trimesh(seamed)
    smooth = Mesh.from_trimesh(sphere)
    assert len(mesh.positions) == len(np.unique(faces))  # the seam's copies stay (their uv differ)...
    # ...and each carries the smooth sphere's normal at its position
    lookup = {tuple(p): n for p, n in zip(smooth.positions, smooth.normals)}
    assert all(np.allclose(n, lookup[tuple(p)], atol=1e-12) for p, n in zip(mesh.positions, mesh.normals))
    assert set(map(tuple, mesh.uv)) == {(0.0, 0.0), (1.0, 1.0)}
    creased = Mesh.from_trimesh(seamed, normals="vertex")  # averaged per vertex index: the seam shows
    assert max(np.abs(n - lookup[tuple(p)]).max() for p, n in zip(creased.positions, creased.normals)) > 0.05


def test_splitting_carries_uv_and_colours_to_every_copy():
    box = trimesh.creation.box()
    uv = np.random.default_rng(0).uniform(size=(8, 2))
    colors = np.random.default_rng(1).integers(0, 256, (8, 4), dtype=np.uint8)
    box.visual = trimesh.visual.TextureVisuals(uv=uv)
    box.visual.vertex_attributes["color"] = colors
    for mode in ("auto", "face"):
        mesh = Mesh.from_trimesh(box, normals=mode)
        # corner by corner, the same triangle with the same attributes
        assert np.array_equal(mesh.positions[mesh.faces], box.vertices[box.faces])
        assert np.array_equal(mesh.uv[mesh.faces], uv[box.faces])
        assert np.array_equal(mesh.colors[mesh.faces], colors[box.faces] / 255.0)
    assert len(Mesh.from_trimesh(box, normals="face").positions) == 36


def test_face_colours_become_vertex_colours_split_where_they_differ():
    box = trimesh.Trimesh(assets.BOX, assets.BOX_FACES, process=False)  # faces 2k, 2k + 1: one side
    face_colors = np.zeros((12, 4), dtype=np.uint8) + 255
    face_colors[::2, :3] = (200, 10, 10)  # one triangle of each side red, the other white
    box.visual = trimesh.visual.ColorVisuals(face_colors=face_colors)
    mesh = Mesh.from_trimesh(box)
    assert np.array_equal(mesh.colors[mesh.faces], np.repeat(face_colors[:, None, :], 3, axis=1) / 255.0)
    assert len(mesh.positions) == 36  # the two colours of a side split its diagonal's vertices too...
    uniform = box.copy()
    uniform.visual = trimesh.visual.ColorVisuals(face_colors=np.tile([(10, 20, 30, 255)], (12, 1)))
    assert len(Mesh.from_trimesh(uniform).positions) == 24  # ...where one colour leaves the box's 24


def test_auto_uses_the_normals_a_trimesh_comes_with():
    box = trimesh.creation.box()
    rounded = box.vertices / np.linalg.norm(box.vertices, axis=1, keepdims=True)
    given = trimesh.Trimesh(box.vertices, box.faces, vertex_normals=rounded, process=False)
    mesh = Mesh.from_trimesh(given)
    assert len(mesh.positions) == 8 and np.allclose(mesh.normals, rounded)
    assert len(Mesh.from_trimesh(given, normals="face").positions) == 36


def test_unusable_normals_fall_back_to_crease_normals_with_a_warning():
    box = trimesh.creation.box()
    normals = np.zeros((8, 3))
    normals[:, 2] = 1.0
    normals[3] = 0.0
    given = trimesh.Trimesh(box.vertices, box.faces, vertex_normals=normals, process=False)
    with pytest.warns(AssetWarning, match=r"Mesh.from_trimesh: not drawn as given: vertex normals that are not "
                                          r"finite and non-zero everywhere \(crease normals used\)"):
        mesh = Mesh.from_trimesh(given)
    assert len(mesh.positions) == 24


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from(["auto", "vertex", "face"]), st.floats(0.0, 180.0))
def test_every_mode_draws_the_same_triangles_with_the_same_attributes(seed, mode, crease):
    rng = np.random.default_rng(seed)
    count = int(rng.integers(1, 12))
    positions = rng.integers(-2, 3, (count, 3)).astype(float)  # on a grid: shared edges and coincident points
    faces = rng.integers(0, count, (int(rng.integers(1, 20)), 3))
    uv = rng.uniform(-1, 1, (count, 2))
    tm = trimesh.Trimesh(positions, faces, process=False, visual=trimesh.visual.TextureVisuals(uv=uv))
    mesh = Mesh.from_trimesh(tm, normals=mode, crease_angle=crease)
    assert np.array_equal(mesh.positions[mesh.faces], positions[faces])
    assert np.array_equal(mesh.uv[mesh.faces], uv[faces])
    assert np.allclose(np.linalg.norm(mesh.normals, axis=1), 1.0)


# ---- trimesh input ----

@pytest.mark.parametrize("value, pattern", [
    (None, r"Mesh.from_trimesh expects a trimesh.Trimesh; got None"),
    ("bunny.obj", r"got a path \('bunny.obj'\): load a file with raster.load_asset or raster.load_mesh"),
    (trimesh.Scene(), r"got a trimesh.Scene: raster.load_asset\(scene\) gives its parts.*Scene.add_asset"),
    (trimesh.PointCloud(np.zeros((3, 3))), r"got a trimesh.PointCloud, which has no triangles"),
    (np.zeros((3, 3)), r"got a numpy.ndarray"),
])
def test_from_trimesh_names_what_it_expected(value, pattern):
    with pytest.raises(RasterTypeError, match=pattern):
        Mesh.from_trimesh(value)


def test_scene_add_takes_a_trimesh():
    scene = Scene()
    index = scene.add(trimesh.creation.box(), transform=np.diag([2.0, 1.0, 1.0, 1.0]))
    mesh = scene.objects[index].mesh
    assert isinstance(mesh, Mesh) and len(mesh.positions) == 24  # auto normals: a sharp box
    assert scene.objects[index].material.diffuse.tolist() == Material().diffuse.tolist()
    with pytest.raises(RasterTypeError, match=r"Mesh.from_trimesh expects a trimesh.Trimesh; got a trimesh.Scene"):
        scene.add(trimesh.Scene())
    with pytest.raises(RasterTypeError, match=r"Scene.add mesh must be a raster.Mesh or a trimesh.Trimesh; got str"):
        scene.add("box.obj")


def test_a_trimesh_brings_its_texture_and_material():
    quad = trimesh.Trimesh([(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)], [[0, 1, 2], [0, 2, 3]], process=False)
    image = np.zeros((2, 2, 3), np.uint8) + 77
    import PIL.Image
    material = trimesh.visual.material.SimpleMaterial(image=PIL.Image.fromarray(image), diffuse=(255, 128, 0))
    quad.visual = trimesh.visual.TextureVisuals(uv=[(0, 0), (1, 0), (1, 1), (0, 1)], material=material)
    scene = Scene()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the renderer does not draw textures yet
        index = scene.add(quad)
    drawn = scene.objects[index]
    assert isinstance(drawn.material.diffuse_texture, Texture)
    assert drawn.material.diffuse_texture.image[0, 0].tolist() == [77, 77, 77, 255]
    assert np.allclose(drawn.material.diffuse, (1.0, 128 / 255, 0.0))
    assert drawn.mesh.uv.tolist() == [[0, 0], [1, 0], [1, 1], [0, 1]]


def test_vertex_coloured_trimesh_gets_a_white_material():
    tm = trimesh.creation.icosphere(subdivisions=1)
    tm.visual = trimesh.visual.ColorVisuals(vertex_colors=np.tile([(255, 0, 0, 255)], (len(tm.vertices), 1)))
    mesh = Mesh.from_trimesh(tm)
    assert np.array_equal(mesh.colors, np.tile([(1.0, 0, 0, 1.0)], (len(tm.vertices), 1)))
    # the colours are the surface's: k_a = k_d = colour, as glColorMaterial(GL_AMBIENT_AND_DIFFUSE)
    assert mesh.material.ambient.tolist() == [1, 1, 1] and mesh.material.diffuse.tolist() == [1, 1, 1]


def test_the_exports_of_the_assets_api():
    for name in ("load_asset", "AssetPart", "Texture", "AssetWarning", "TextureError"):
        assert name in raster.__all__ and hasattr(raster, name)
