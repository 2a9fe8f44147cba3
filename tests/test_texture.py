"""raster.Texture (packing, mipmaps, validation) and the reference's texture sampler against hand-computed values.

The sampler in tests/reference.py is what the engine's texture kernels will be
compared with, so it is itself checked here against values worked out by hand
from the OpenGL rules (texel centres at (i + 0.5) / size, v = 0 at the bottom
row, the wrap equations, the level of detail).
"""

import fractions
import itertools
import warnings

import imageio.v3 as iio

import numpy as np
import PIL.Image
import pytest

import raster
import reference
from raster import Material, Mesh, RasterTypeError, Texture, TextureError
from raster.model.texture import MAX_TEXTURE_SIZE
from scenes import perspective_camera

A, B, C, D = (np.array(c, dtype=np.float64) for c in ((1, 0, 0, 1), (0, 1, 0, 1), (0, 0, 1, 1), (1, 1, 1, 1)))
# 2 x 2, row 0 at the top: A B over C D. In texture space C D is the row at v = 0.
TWO_BY_TWO = (np.array([[A, B], [C, D]]) * 255).astype(np.uint8)


def quadrants(size=4):
    """size x size: red top-left, green top-right, blue bottom-left, white bottom-right."""
    image = np.zeros((size, size, 3), dtype=np.uint8)
    half = size // 2
    image[:half, :half] = (255, 0, 0)
    image[:half, half:] = (0, 255, 0)
    image[half:, :half] = (0, 0, 255)
    image[half:, half:] = (255, 255, 255)
    return image


# ---- Texture: packing and mipmaps ----

def test_texture_is_exported():
    assert raster.Texture is Texture and "Texture" in raster.__all__ and "TextureError" in raster.__all__


def test_levels_are_packed_bottom_row_first_with_their_offsets_and_shapes():
    image = np.arange(6 * 8 * 3, dtype=np.uint8).reshape(6, 8, 3)
    texture = Texture(image)
    assert texture.level_shape.tolist() == [[6, 8], [3, 4], [1, 2], [1, 1]]
    assert texture.level_offsets.tolist() == [0, 48, 60, 62]
    assert texture.texels.shape == (63, 4) and texture.texels.dtype == np.uint8
    # texel (column i, row j from the bottom) of level 0 is texels[j * width + i]
    for i, j in [(0, 0), (7, 0), (3, 5), (0, 5)]:
        assert texture.texels[j * 8 + i, :3].tolist() == image[5 - j, i].tolist()
    assert np.all(texture.texels[:, 3] == 255)  # RGB gets alpha 255
    assert np.array_equal(texture.image[..., :3], image)
    for array in (texture.texels, texture.level_offsets, texture.level_shape):
        assert not array.flags.writeable


def slow_level(level):
    """The next mipmap level by the definition: each texel the area-weighted mean of the texels under it,
    computed with exact fractions, then rounded half up."""
    h, w = level.shape[:2]
    h2, w2 = max(1, h // 2), max(1, w // 2)
    out = np.zeros((h2, w2, 4), dtype=np.uint8)
    for r in range(h2):
        for c in range(w2):
            total = [fractions.Fraction(0)] * 4
            for y in range(h):
                wy = max(fractions.Fraction(0), min(fractions.Fraction((r + 1) * h, h2), y + 1)
                         - max(fractions.Fraction(r * h, h2), y))
                for x in range(w):
                    wx = max(fractions.Fraction(0), min(fractions.Fraction((c + 1) * w, w2), x + 1)
                             - max(fractions.Fraction(c * w, w2), x))
                    for k in range(4):
                        total[k] += wy * wx * int(level[y, x, k])
            area = fractions.Fraction(h, h2) * fractions.Fraction(w, w2)
            out[r, c] = [int(v / area + fractions.Fraction(1, 2)) for v in total]
    return out


@pytest.mark.parametrize("shape", [(8, 8), (4, 16), (5, 3), (7, 2), (1, 5), (9, 9), (6, 1)])
def test_mipmap_levels_are_area_weighted_box_filters(shape):
    rng = np.random.default_rng(sum(shape))
    image = rng.integers(0, 256, shape + (4,), dtype=np.uint8)
    texture = Texture(image)
    expected = image
    for k in range(1, texture.level_count):
        expected = slow_level(expected)
        assert np.array_equal(texture.level(k), expected), f"level {k} of {shape}"
    assert texture.level_shape[-1].tolist() == [1, 1]


def test_a_power_of_two_mipmap_averages_two_by_two_blocks_as_glgeneratemipmap():
    texture = Texture(quadrants(4))
    assert np.array_equal(texture.level(1)[..., :3], [[(255, 0, 0), (0, 255, 0)], [(0, 0, 255), (255, 255, 255)]])
    # (255 + 0 + 0 + 255) / 4 = 127.5 rounds up; (0 + 255 + 0 + 255) / 4 likewise
    assert texture.level(2)[0, 0].tolist() == [128, 128, 128, 255]


def test_channels_and_dtypes_are_converted_to_rgba8():
    grey = np.array([[0, 128], [255, 7]], dtype=np.uint8)
    assert Texture(grey).image[1, 1].tolist() == [7, 7, 7, 255]
    assert Texture(grey[:, :, None]).image[0, 1].tolist() == [128, 128, 128, 255]
    grey_alpha = np.stack([grey, 255 - grey], axis=2)
    assert Texture(grey_alpha).image[0, 1].tolist() == [128, 128, 128, 127]
    rgba = np.array([[[1, 2, 3, 4]]], dtype=np.uint8)
    assert Texture(rgba).image[0, 0].tolist() == [1, 2, 3, 4]
    floats = np.array([[[0.0, 0.5, 1.0], [0.2, 1 / 510, 0.999]]])  # round(255 v), halves up
    assert Texture(floats).image[0].tolist() == [[0, 128, 255, 255], [51, 1, 255, 255]]
    wide = np.array([[[0, 65535, 32768]]], dtype=np.uint16)  # round(255 v / 65535)
    assert Texture(wide).image[0, 0].tolist() == [0, 255, 128, 255]


def test_files_and_pil_images_are_read(tmp_path):
    path = tmp_path / "q.png"
    iio.imwrite(path, quadrants(4))
    from_file = Texture(path, filter="nearest", wrap="clamp")
    assert np.array_equal(from_file.image[..., :3], quadrants(4)) and from_file.source == str(path)
    assert repr(from_file) == f"Texture({str(path)!r}, filter='nearest', wrap='clamp')"
    assert np.array_equal(Texture(PIL.Image.fromarray(quadrants(4))).image[..., :3], quadrants(4))
    palette = PIL.Image.fromarray(quadrants(4)).convert("P")
    assert np.array_equal(Texture(palette).image[..., :3], quadrants(4))


def test_a_texture_of_a_texture_shares_its_levels_with_its_own_sampling():
    texture = Texture(quadrants(8))
    other = Texture(texture, filter="nearest", wrap="mirror")
    assert other.texels is texture.texels and other.level_shape is texture.level_shape
    assert (other.filter, other.wrap, other.filter_id, other.wrap_id) == ("nearest", "mirror", 0, 2)
    assert (texture.filter, texture.wrap) == ("trilinear", "repeat")
    with pytest.raises(AttributeError):
        texture.filter = "nearest"  # read-only: make another Texture to sample differently


@pytest.mark.parametrize("image, error, pattern", [
    (np.zeros((4, 4, 5), np.uint8), RasterTypeError, r"Texture image must have shape \(H, W\), \(H, W, 3\) or "
                                                     r"\(H, W, 4\).*got \(4, 4, 5\)"),
    (np.zeros(4, np.uint8), RasterTypeError, r"got \(4,\)"),
    (np.zeros((0, 4, 3), np.uint8), TextureError, r"Texture image must be 1 to 16384 texels high and wide; got 0 x 4"),
    (np.broadcast_to(np.uint8(0), (MAX_TEXTURE_SIZE + 1, 1, 3)), TextureError, r"got 16385 x 1"),
    (np.zeros((2, 2, 3), np.int64), RasterTypeError, r"must be uint8 \(0-255\), uint16 or floats in \[0, 1\]; "
                                                     r"got dtype int64"),
    (np.zeros((2, 2, 3), bool), RasterTypeError, r"got dtype bool"),
    (np.array([[[0.0, 0.5, 1.5]]]), TextureError, r"Texture image\[0\]\[0\]\[2\] = 1.5 is out of range: float "
                                                  r"images must be finite and in \[0, 1\]"),
    (np.array([[0.0, np.nan]]), TextureError, r"Texture image\[0\]\[1\] = nan is out of range"),
    ([[1, 2], [3]], RasterTypeError, r"Texture image must be an \(H, W, 3 or 4\) image array or a file path"),
    (None, RasterTypeError, r"image array of uint8, uint16 or floats.*got dtype object"),
])
def test_bad_images_raise_naming_what_was_expected(image, error, pattern):
    with pytest.raises(error, match=pattern):
        Texture(image)


def test_bad_files_raise_naming_the_file(tmp_path):
    with pytest.raises(TextureError, match=r"Texture: no such file: .*missing.png"):
        Texture(tmp_path / "missing.png")
    with pytest.raises(TextureError, match=r"Texture: .* is a folder, not an image file"):
        Texture(tmp_path)
    (tmp_path / "text.png").write_text("not an image at all")
    with pytest.raises(TextureError, match=r"Texture: cannot read .*text.png as an image: "):
        Texture(tmp_path / "text.png")
    iio.imwrite(tmp_path / "four.png", np.zeros((2, 2, 3), np.uint8))
    with pytest.raises(TextureError, match=r"Texture filter must be one of 'nearest', 'bilinear', 'trilinear'; "
                                           r"got 'linear'"):
        Texture(tmp_path / "four.png", filter="linear")
    with pytest.raises(TextureError, match=r"Texture wrap must be one of 'repeat', 'clamp', 'mirror'; got 'edge'"):
        Texture(tmp_path / "four.png", wrap="edge")


def test_material_takes_a_texture_a_path_or_an_array(tmp_path):
    iio.imwrite(tmp_path / "q.png", quadrants(4))
    texture = Texture(quadrants(4))
    assert Material(diffuse_texture=texture).diffuse_texture is texture
    assert np.array_equal(Material(diffuse_texture=tmp_path / "q.png").diffuse_texture.image[..., :3], quadrants(4))
    assert Material(diffuse_texture=quadrants(4)).diffuse_texture.filter == "trilinear"
    material = Material(diffuse_texture=texture)
    material.diffuse_texture = None
    assert material.diffuse_texture is None and "diffuse_texture" not in repr(material)
    assert "diffuse_texture=Texture(4 x 4 image" in repr(Material(diffuse_texture=texture))
    with pytest.raises(TextureError, match=r"Material.diffuse_texture: Texture: no such file: .*nope.png"):
        Material(diffuse_texture=tmp_path / "nope.png")
    with pytest.raises(RasterTypeError, match=r"Material.diffuse_texture: Texture image must have shape"):
        material.diffuse_texture = np.zeros((2, 2, 7))


def test_a_textured_material_needs_texture_coordinates():
    scene = raster.Scene()
    plain = Mesh(reference_quad(), [[0, 1, 2], [0, 2, 3]])
    with pytest.raises(raster.RasterValueError, match=r"Scene.add: the material has a diffuse_texture, but the "
                                                      r"mesh <Mesh: 4 vertices, 2 faces> has no uv"):
        scene.add(plain, Material(diffuse_texture=quadrants(4)))
    assert len(scene.objects) == 0


# ---- the reference's sampler, against hand-computed values ----

def sample(texture, u, v, **derivatives):
    return reference.sample_texture(texture, [u], [v], **derivatives)[0]


@pytest.mark.parametrize("u, v, expected", [
    (0.25, 0.25, C), (0.75, 0.25, D), (0.25, 0.75, A), (0.75, 0.75, B),  # v = 0 is the bottom row
    (0.0, 0.0, C), (0.4999, 0.4999, C), (0.5, 0.5, B),  # each texel's square is [i, i + 1) / size
])
def test_nearest_picks_the_texel_whose_square_holds_the_point(u, v, expected):
    assert np.array_equal(sample(Texture(TWO_BY_TWO, filter="nearest"), u, v), expected)


@pytest.mark.parametrize("wrap, u, v, expected", [
    ("repeat", 1.25, 0.25, C), ("repeat", -0.25, 0.25, D), ("repeat", 0.25, -0.25, A), ("repeat", 7.75, 3.75, B),
    ("clamp", -3.0, 0.25, C), ("clamp", 5.0, 0.75, B), ("clamp", 0.75, -2.0, D), ("clamp", 0.25, 9.0, A),
    # mirrored repeat: [1, 2) reads [0, 1) backwards, [-1, 0) too
    ("mirror", 1.25, 0.25, D), ("mirror", 1.75, 0.25, C), ("mirror", -0.25, 0.25, C), ("mirror", -0.75, 0.25, D),
    ("mirror", 2.25, 0.25, C), ("mirror", 0.25, 1.25, A), ("mirror", 0.25, 1.75, C),
])
def test_wrap_modes_with_nearest(wrap, u, v, expected):
    assert np.array_equal(sample(Texture(TWO_BY_TWO, filter="nearest", wrap=wrap), u, v), expected)


@pytest.mark.parametrize("wrap, u, v, expected", [
    ("repeat", 0.25, 0.25, C),  # a texel centre is that texel
    ("repeat", 0.5, 0.5, (A + B + C + D) / 4),
    ("repeat", 0.5, 0.25, (C + D) / 2),
    ("repeat", 0.375, 0.25, 0.75 * C + 0.25 * D),  # a quarter of a texel from C's centre toward D
    ("repeat", 0.0, 0.25, (C + D) / 2),  # the left edge blends with the right column
    ("clamp", 0.0, 0.25, C),  # ...unless clamped
    ("clamp", 0.0, 0.0, C),
    ("repeat", 0.0, 0.0, (A + B + C + D) / 4),
    ("mirror", 0.0, 0.25, C),  # mirrored at the edge: texel -1 is texel 0
    ("mirror", 1.0, 0.75, B),
])
def test_bilinear_weights_the_four_nearest_texel_centres(wrap, u, v, expected):
    assert np.allclose(sample(Texture(TWO_BY_TWO, filter="bilinear", wrap=wrap), u, v), expected, atol=1e-12)


def test_level_of_detail_is_log2_of_the_longer_derivative_in_texels():
    texture = Texture(np.zeros((8, 16, 3), np.uint8))  # 16 wide, 8 high
    assert reference.level_of_detail(texture, 1 / 16, 0, 0, 1 / 8) == 0.0  # one texel per pixel both ways
    assert reference.level_of_detail(texture, 1 / 16, 0, 0, 4 / 8) == 2.0  # the larger of the two
    assert reference.level_of_detail(texture, 3 / 16, 4 / 8, 0, 0) == np.log2(5.0)  # |(3, 4)| = 5 texels
    assert reference.level_of_detail(texture, 0, 0, 0, 0) == -np.inf


def test_trilinear_blends_the_two_levels_around_the_level_of_detail():
    texture = Texture(quadrants(4))
    red, green, blue, white = (np.array([*c, 255]) / 255 for c in ((255, 0, 0), (0, 255, 0), (0, 0, 255),
                                                                   (255, 255, 255)))
    mean = np.array([128, 128, 128, 255]) / 255  # level 2, 1 x 1
    # at the centre of the bottom-left quadrant (blue), one texel per pixel: level 0 bilinear
    assert np.allclose(sample(texture, 0.25, 0.25, du_dx=1 / 4, dv_dy=1 / 4), blue)
    # magnified (a tenth of a texel per pixel): level 0 bilinear too, between quadrants
    assert np.allclose(sample(texture, 0.5, 0.25, du_dx=0.025), (blue + white) / 2)
    # two texels per pixel: lambda = 1, level 1 (2 x 2) alone, at its texel centre
    assert np.allclose(sample(texture, 0.25, 0.75, du_dx=2 / 4), red)
    # lambda = 1.5: half level 1, half level 2
    assert np.allclose(sample(texture, 0.75, 0.75, du_dx=2 ** 1.5 / 4), 0.5 * green + 0.5 * mean)
    # lambda = 0.25 at (0.375, 0.25): level 0 gives blue (texels 1 of rows 0 and 1); level 1 (blue, white
    # in its bottom row) gives 0.75 blue + 0.25 white at x = 0.375 * 2 - 0.5 = 0.25; mixed 3 : 1
    assert np.allclose(sample(texture, 0.375, 0.25, du_dx=2 ** 0.25 / 4),
                       0.75 * blue + 0.25 * (0.75 * blue + 0.25 * white))
    # beyond the last level: the 1 x 1 level
    assert np.allclose(sample(texture, 0.1, 0.9, du_dx=100.0), mean)


def test_nearest_and_bilinear_ignore_the_level_of_detail():
    for name in ("nearest", "bilinear"):
        texture = Texture(quadrants(4), filter=name)
        assert np.allclose(sample(texture, 0.125, 0.125, du_dx=100.0), np.array([0, 0, 255, 255]) / 255)


def test_interpolation_is_perspective_correct_with_exact_derivatives():
    clip = np.array([[-0.5, -0.5, 0.0, 1.0], [2.0, -1.0, 1.0, 4.0], [0.0, 1.5, 0.5, 2.0]])
    values = np.array([[0.0, 1.0], [1.0, 3.0], [0.5, -2.0]])
    px, py = np.array([10.5, 20.25]), np.array([12.5, 7.75])
    value, d_dx, d_dy = reference.interpolate(clip, values, 32, 24, px, py)
    lam = reference.perspective_barycentrics(clip, 32, 24, px, py)
    assert np.allclose(value, lam @ values, atol=1e-12)
    step = 1e-5
    ahead = reference.interpolate(clip, values, 32, 24, px + step, py)[0]
    behind = reference.interpolate(clip, values, 32, 24, px - step, py)[0]
    assert np.allclose(d_dx, (ahead - behind) / (2 * step), atol=1e-7)
    ahead = reference.interpolate(clip, values, 32, 24, px, py + step)[0]
    behind = reference.interpolate(clip, values, 32, 24, px, py - step)[0]
    assert np.allclose(d_dy, (ahead - behind) / (2 * step), atol=1e-7)


# ---- the reference renders textures and vertex colours ----

def reference_quad():
    return np.array([(-1.0, -1.0, 0.0), (1.0, -1.0, 0.0), (1.0, 1.0, 0.0), (-1.0, 1.0, 0.0)])


def facing_quad_scene(material, uv=((0, 0), (1, 0), (1, 1), (0, 1)), colors=None):
    """A quad filling an orthographic view exactly: 8 x 8 pixels for [-1, 1]^2."""
    camera = raster.Camera.orthographic(-1, 1, -1, 1, 0.1, 10, eye=(0, 0, 2))
    scene = raster.Scene(camera=camera, lights=[raster.Light(position=(0, 0, 1, 0), ambient=(0.25, 0.25, 0.25),
                                                             diffuse=(0.5, 0.5, 0.5), specular=(1, 1, 1))])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the engine does not draw textures yet; the reference does
        scene.add(Mesh(reference_quad(), [[0, 1, 2], [0, 2, 3]], uv=uv, colors=colors), material)
    return scene


def test_a_texture_one_texel_per_pixel_lands_right_side_up():
    image = np.random.default_rng(3).integers(0, 256, (8, 8, 3), dtype=np.uint8)
    material = Material(diffuse=(1, 1, 1), shading="unlit", diffuse_texture=Texture(image, filter="nearest"))
    frame = reference.render_textured(facing_quad_scene(material), 8, 8)
    assert np.array_equal(frame.color, image)  # row 0 of the render is row 0 of the image


def test_texel_and_vertex_colours_multiply_ambient_and_diffuse_not_specular():
    grey = np.full((2, 2, 3), 0.5)
    material = Material(ambient=(1, 1, 1), diffuse=(1, 1, 1), specular=(0.2, 0.2, 0.2), shininess=1.0,
                        shading="phong", diffuse_texture=Texture(grey, filter="nearest"))
    colors = np.array([(1.0, 0.5, 0.0)] * 4)
    frame = reference.render_textured(facing_quad_scene(material, colors=colors), 8, 8)
    # eye space: n = l = (0, 0, 1), l.n = 1; the pixel's point P = (x, y, -2), v = -P / |P|, s = n.h
    x = -1.0 + (np.arange(8) + 0.5) / 4
    point = np.stack(np.broadcast_arrays(x[None, :], -x[:, None], -2.0), axis=-1)
    v = -point / np.linalg.norm(point, axis=-1, keepdims=True)
    h = v + (0, 0, 1)
    s = (h / np.linalg.norm(h, axis=-1, keepdims=True))[..., 2:]
    texel = 128 / 255
    expected = texel * colors[0] * (0.25 + 0.5) + 0.2 * s
    assert np.allclose(frame.linear, expected, atol=1e-12)


def test_vertex_colours_are_interpolated_perspective_correctly():
    camera = raster.Camera.perspective(60.0, 0.5, 20.0, eye=(0, 2, 3), target=(0, 0, 0))
    scene = raster.Scene(camera=camera)
    colors = np.array([(1.0, 0, 0), (0, 1.0, 0), (0, 0, 1.0), (1.0, 1.0, 1.0)])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        scene.add(Mesh(np.array([(-1, 0, 1), (1, 0, 1), (1, 0, -1), (-1, 0, -1)], float), [[0, 1, 2], [0, 2, 3]],
                       colors=colors), Material(diffuse=(1, 1, 1), shading="unlit"))
    frame = reference.render_textured(scene, 40, 30)
    rows, cols = np.nonzero(frame.object_id == 0)
    assert len(rows) > 100
    for r, c in zip(rows[::13], cols[::13]):
        face = frame.face_id[r, c]
        clip = reference.vertex_stage(scene, 40, 30)[0].clip[scene.objects[0].mesh.faces[face]]
        lam = reference.perspective_barycentrics(clip, 40, 30, np.array([c + 0.5]), np.array([r + 0.5]))
        assert np.allclose(frame.linear[r, c], lam @ colors[scene.objects[0].mesh.faces[face]], atol=1e-12)


def test_gouraud_applies_vertex_colours_at_the_vertices_and_the_texel_at_the_pixel():
    material = Material(ambient=(0.5, 0.5, 0.5), diffuse=(1, 1, 1), shading="gouraud",
                        diffuse_texture=Texture(np.full((1, 1, 3), 0.8)))
    colors = np.array([(1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0), (1.0, 1.0, 1.0)])
    scene = facing_quad_scene(material, colors=colors)
    frame = reference.render_textured(scene, 8, 8)
    texel = round(0.8 * 255) / 255
    lit = 0.5 * 0.25 + 1.0 * 0.5  # k_a I_a + k_d I_d (l.n = 1) per vertex, the same at every vertex here
    # interpolating C_k * lit then multiplying by the texel: the colour's interpolation times lit times texel
    lam = reference.perspective_barycentrics(reference.vertex_stage(scene, 8, 8)[0].clip[[0, 1, 2]], 8, 8,
                                             np.array([6.5]), np.array([6.5]))
    assert np.allclose(frame.linear[6, 6], texel * lit * (lam @ colors[[0, 1, 2]])[0], atol=1e-12)


def random_textured_scene(seed):
    """A soup of textured, vertex-coloured triangles in the lit and unlit kernels, for the engine comparison."""
    rng = np.random.default_rng(seed)
    scene = raster.Scene(camera=perspective_camera(), lights=[raster.Light(position=(1, 2, 3, 0), ambient=(0.2, 0.2, 0.2),
                                                             specular=(0.5, 0.5, 0.5))])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        # each kernel with a texture and colours, colours alone and a texture alone, their triangles
        # mixed on screen so that batches of all of them follow each other in a row
        for k, (shading, parts) in enumerate(itertools.product(("flat", "gouraud", "phong", "unlit"),
                                                                (("uv", "colors"), ("colors",), ("uv",)))):
            count = 3
            positions = rng.uniform(-1.6, 1.6, (3 * count, 3))
            uv = rng.uniform(-1.5, 2.5, (3 * count, 2)) if "uv" in parts else None
            colors = rng.uniform(0.2, 1.0, (3 * count, 3)) if "colors" in parts else None
            image = rng.integers(0, 256, (16, 8, 3), dtype=np.uint8)
            texture = Texture(image, filter=("nearest", "bilinear", "trilinear")[k % 3],
                              wrap=("repeat", "clamp", "mirror")[(seed + k) % 3]) if "uv" in parts else None
            scene.add(Mesh(positions, np.arange(3 * count).reshape(-1, 3), uv=uv, colors=colors),
                      Material(specular=(0.3, 0.3, 0.3), shading=shading, double_sided=True,
                               diffuse_texture=texture))
    return scene


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_engine_draws_textured_soups_as_the_reference(seed, assert_matches_reference):
    scene = random_textured_scene(seed)
    ref = reference.render_textured(scene, 97, 75)
    assert assert_matches_reference(raster.render(scene, 97, 75), ref) > 500


def test_the_textured_reference_differs_from_the_untextured_one():
    """So that the comparison above cannot pass by ignoring the textures."""
    scene = random_textured_scene(0)
    textured, plain = reference.render_textured(scene, 97, 75), reference.render(scene, 97, 75)
    differ = np.abs(textured.color.astype(int) - plain.color.astype(int)).max(axis=2) > 1
    assert differ.sum() > 0.8 * (plain.object_id >= 0).sum()
