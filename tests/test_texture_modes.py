"""Texture files and PIL images of every Pillow mode: converted to RGBA8 texels by raster.model.texture's rules
(its module docstring), or refused naming the mode. The files are written here with Pillow; each expected
texel is worked out by hand from the values written (Pillow's CMYK and YCbCr conversions, round(255 v / 65535)
for 16-bit values, round(255 v) for floats)."""

import io
import warnings

import numpy as np
import PIL.Image
import pytest

import assets
from raster import Texture, TextureError, load_asset


def saved(tmp_path, image, name, **options):
    path = tmp_path / name
    image.save(path, **options)
    return path


def palette_image():
    image = PIL.Image.fromarray(np.array([[0, 1], [1, 0]], np.uint8), mode="P")
    image.putpalette([10, 200, 30, 250, 5, 60] + [0] * 762)
    return image


def one_bit_image():
    image = PIL.Image.new("1", (2, 2), 0)
    image.putpixel((0, 0), 1)
    image.putpixel((1, 1), 1)
    return image


def cmyk_image():
    image = PIL.Image.new("CMYK", (2, 2))
    for (x, y), value in {(0, 0): (0, 255, 255, 0), (1, 0): (0, 0, 0, 128), (0, 1): (51, 102, 0, 0),
                          (1, 1): (0, 0, 0, 0)}.items():
        image.putpixel((x, y), value)
    return image


# (what, make the file in tmp_path, expected 2 x 2 RGBA texels, row 0 at the top)
FILES = [
    ("1-bit PNG", lambda d: saved(d, one_bit_image(), "bits.png"),
     [[(255, 255, 255, 255), (0, 0, 0, 255)], [(0, 0, 0, 255), (255, 255, 255, 255)]]),
    ("L PNG", lambda d: saved(d, PIL.Image.new("L", (2, 2), 77), "grey.png"), [[(77, 77, 77, 255)] * 2] * 2),
    ("LA PNG", lambda d: saved(d, PIL.Image.new("LA", (2, 2), (100, 50)), "grey_alpha.png"),
     [[(100, 100, 100, 50)] * 2] * 2),
    ("P PNG", lambda d: saved(d, palette_image(), "palette.png"),
     [[(10, 200, 30, 255), (250, 5, 60, 255)], [(250, 5, 60, 255), (10, 200, 30, 255)]]),
    ("P PNG, index 1 transparent", lambda d: saved(d, palette_image(), "clear.png", transparency=1),
     [[(10, 200, 30, 255), (250, 5, 60, 0)], [(250, 5, 60, 0), (10, 200, 30, 255)]]),
    ("I;16 PNG", lambda d: saved(d, PIL.Image.fromarray(np.array([[0, 65535], [32768, 1000]], np.uint16)), "w.png"),
     [[(0, 0, 0, 255), (255, 255, 255, 255)], [(128, 128, 128, 255), (4, 4, 4, 255)]]),
    ("I TIFF", lambda d: saved(d, PIL.Image.fromarray(np.array([[257, 65535], [0, 32767]], np.int32), mode="I"),
                               "i.tiff"),
     [[(1, 1, 1, 255), (255, 255, 255, 255)], [(0, 0, 0, 255), (127, 127, 127, 255)]]),
    ("F TIFF", lambda d: saved(d, PIL.Image.fromarray(np.array([[0.5, 0.25], [1.0, 0.0]], np.float32)), "f.tiff"),
     [[(128, 128, 128, 255), (64, 64, 64, 255)], [(255, 255, 255, 255), (0, 0, 0, 255)]]),
    ("RGB PNG", lambda d: saved(d, PIL.Image.new("RGB", (2, 2), (1, 2, 3)), "rgb.png"), [[(1, 2, 3, 255)] * 2] * 2),
    ("RGBA PNG", lambda d: saved(d, PIL.Image.new("RGBA", (2, 2), (1, 2, 3, 4)), "rgba.png"), [[(1, 2, 3, 4)] * 2] * 2),
    # R = (255 - C)(255 - K) / 255: red, grey 127, (204, 153, 255), white
    ("CMYK TIFF", lambda d: saved(d, cmyk_image(), "cmyk.tiff"),
     [[(255, 0, 0, 255), (127, 127, 127, 255)], [(204, 153, 255, 255), (255, 255, 255, 255)]]),
]


@pytest.mark.parametrize("what, make, expected", FILES, ids=[f[0] for f in FILES])
def test_an_image_file_of_each_mode_gives_the_documented_texels(tmp_path, what, make, expected):
    path = make(tmp_path)
    assert Texture(path).image.tolist() == [[list(t) for t in row] for row in expected]


@pytest.mark.parametrize("colour, cmyk", [((255, 0, 0), (0, 255, 255, 0)), ((255, 255, 0), (0, 0, 255, 0)),
                                          ((0, 0, 255), (255, 255, 0, 0))])
def test_a_cmyk_jpeg_comes_out_in_its_colour_not_its_inks(tmp_path, colour, cmyk):
    path = saved(tmp_path, PIL.Image.new("CMYK", (8, 8), cmyk), "inks.jpg", quality=95)
    assert PIL.Image.open(path).mode == "CMYK"
    image = Texture(path).image.astype(int)
    assert np.abs(image[..., :3] - colour).max() <= 2 and (image[..., 3] == 255).all()


def test_a_ycbcr_tiff_is_converted_by_bt601(tmp_path):
    # R = Y + 1.402 (Cr - 128) = 254.05, G = Y - 0.344 (Cb - 128) - 0.714 (Cr - 128) = 0.1, B = Y + 1.772 (Cb - 128) < 0
    path = saved(tmp_path, PIL.Image.new("YCbCr", (2, 2), (76, 85, 255)), "ycc.tiff")
    assert np.abs(Texture(path).image.astype(int) - (254, 0, 0, 255)).max() <= 1


@pytest.mark.parametrize("image, texel", [
    (PIL.Image.fromarray(np.array([[32768]], np.uint16)), (128, 128, 128, 255)),  # I;16, as trimesh opens a PNG
    (PIL.Image.new("I;16B", (1, 1), 65535), (255, 255, 255, 255)),
    (PIL.Image.fromarray(np.array([[0.25]], np.float32)), (64, 64, 64, 255)),
    (PIL.Image.new("I", (1, 1), 257), (1, 1, 1, 255)),
    (PIL.Image.new("1", (1, 1), 1), (255, 255, 255, 255)),
    (PIL.Image.new("CMYK", (1, 1), (0, 0, 0, 128)), (127, 127, 127, 255)),
])
def test_a_pil_image_of_each_mode_gives_the_documented_texels(image, texel):
    assert Texture(image).image[0, 0].tolist() == list(texel)


@pytest.mark.parametrize("make, pattern", [
    (lambda d: saved(d, PIL.Image.new("LAB", (2, 2), (50, 0, 0)), "lab.tiff"),
     r"Texture .*lab.tiff is an image of Pillow mode 'LAB', which has no conversion to RGBA8 texels"),
    (lambda d: saved(d, PIL.Image.fromarray(np.array([[-5, 70000]], np.int32), mode="I"), "wide.tiff"),
     r"Texture .*wide.tiff is an integer image \(Pillow mode 'I'\) with values -5 to 70000; its values must be 0 to "
     r"65535"),
    (lambda d: saved(d, PIL.Image.fromarray(np.array([[0.5, 1.5]], np.float32)), "bright.tiff"),
     r"Texture .*bright.tiff is a float image \(Pillow mode 'F'\) whose texel \[0\]\[1\] is 1.5; its values must be "
     r"in \[0, 1\]"),
    (lambda d: saved(d, PIL.Image.fromarray(np.array([[np.nan]], np.float32)), "nan.tiff"),
     r"Texture .*nan.tiff is a float image \(Pillow mode 'F'\) whose texel \[0\]\[0\] is nan"),
])
def test_a_mode_or_values_without_texels_are_refused_naming_the_mode(tmp_path, make, pattern):
    with pytest.raises(TextureError, match=pattern):
        Texture(make(tmp_path))


def test_an_image_whose_pixels_are_cut_off_is_a_texture_error_not_an_oserror(tmp_path):
    noise = assets.png_bytes(np.random.default_rng(3).integers(0, 256, (32, 32, 3), dtype=np.uint8))
    (tmp_path / "cut.png").write_bytes(noise[:len(noise) // 2])
    with pytest.raises(TextureError, match=r"Texture .*cut.png: its pixels cannot be decoded \(image file is "
                                           r"truncated"):
        Texture(tmp_path / "cut.png")
    with pytest.raises(TextureError, match=r"Texture image: its pixels cannot be decoded"):
        Texture(PIL.Image.open(io.BytesIO(noise[:len(noise) // 2])))


def test_a_texture_too_large_is_refused_before_its_pixels_are_decoded(tmp_path):
    # a PNG header declaring 16385 x 1: refused by its size alone (decoding its missing rows would fail)
    header = assets.png_bytes(np.zeros((1, 16385), np.uint8))
    (tmp_path / "wide.png").write_bytes(header[:45])  # signature, IHDR, IDAT chunk header, 4 bytes
    with pytest.raises(TextureError, match=r"wide.png must be 1 to 16384 texels high and wide; got 1 x 16385"):
        Texture(tmp_path / "wide.png")


@pytest.mark.parametrize("image, texel", [
    (PIL.Image.fromarray(np.full((2, 2), 32768, np.uint16)), (128, 128, 128, 255)),  # 16-bit grey PNG
    (PIL.Image.new("1", (2, 2), 1), (255, 255, 255, 255)),
    (palette_image(), (10, 200, 30, 255)),
])
def test_a_mesh_files_texture_of_each_mode_gives_the_documented_texels(tmp_path, image, texel):
    data = io.BytesIO()
    image.save(data, "png")
    path = tmp_path / "moded.glb"
    material = {"name": "m", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}, "metallicFactor": 0.0}}
    assets.write_glb(path, [dict(positions=assets.UNIT_QUAD, indices=assets.QUAD_FACES, uv=assets.TILE_UV,
                                 material=0)], [{"mesh": 0}], [0], [material], [data.getvalue()])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        (part,) = load_asset(path)
    assert part.material.base_color_texture.image[0, 0].tolist() == list(texel)


@pytest.mark.parametrize("wrap", ["repeat", "clamp", "mirror"])
def test_a_texel_pair_wraps_as_each_texel_does(wrap):
    """The bilinear lookup wraps texels i and i + 1 together (one division for the two): each as the
    per-texel rule (OpenGL's table 8.20, sampler._wrap) gives it, for every i over three periods."""
    from raster.model.texture import WRAPS
    from raster.pipeline.sampler import _wrap, _wrap_pair
    wrap_id = WRAPS[wrap]
    for size in (1, 2, 3, 8):
        for i in range(-3 * size - 1, 3 * size + 1):
            assert _wrap_pair(i, size, wrap_id) == (_wrap(i, size, wrap_id), _wrap(i + 1, size, wrap_id)), (size, i)
