"""Multisample anti-aliasing, alpha and sRGB output, against the float64 reference (tests/reference.py).

The reference counts coverage at each of the standard sample positions by its own copy of them, shades
each face once per pixel at the centre and averages in linear light, then encodes (render_samples).
"""

import numpy as np
import pytest

import raster
import reference
from compare import assert_colours_match
from raster import Camera, Light, Material, Mesh, Renderer, RasterTypeError, RenderError, Scene, Texture, primitives

WIDTH, HEIGHT = 96, 72


def mixed_scene():
    """Every kernel, textured and vertex-coloured objects, double-sided and mirrored ones, at distinct depths
    (no depth ties, which would leave a sample's winner to rounding)."""
    rng = np.random.default_rng(7)
    scene = Scene(camera=Camera.perspective(40.0, 0.5, 20.0, eye=(0.4, 0.6, 6.0), target=(0, 0, 0)),
                  lights=[Light(position=(1, 2, 3, 0), ambient=(0.2, 0.2, 0.2), specular=(0.6, 0.6, 0.6)),
                          Light(position=(-2, 1, 2, 1), diffuse=(0.4, 0.3, 0.2), attenuation=(1, 0.1, 0.0))],
                  background=(0.1, 0.3, 0.6))
    placed = [
        (primitives.tetra_sphere(3), Material(diffuse=(0.9, 0.5, 0.2), specular=(1, 1, 1), shininess=40.0),
         (-1.5, 0.8, 0.0)),
        (primitives.icosphere(1), Material(diffuse=(0.3, 0.8, 0.3), shading="gouraud"), (0.0, 0.8, -0.5)),
        (primitives.box(), Material(diffuse=(0.6, 0.6, 0.9), shading="flat"), (1.5, 0.8, 0.3)),
        (primitives.torus(), Material(shading="normals"), (-1.5, -0.9, 0.2)),
        (primitives.uv_sphere(), Material(diffuse=(0.8, 0.2, 0.6), shading="unlit"), (0.0, -0.9, -0.3)),
        (primitives.icosphere(2), Material(shading="depth"), (1.5, -0.9, 0.0)),
    ]
    for mesh, material, (x, y, z) in placed:
        transform = np.diag([0.6, 0.6, 0.6, 1.0])
        transform[:3, 3] = (x, y, z)
        scene.add(mesh, material, transform)
    # a textured, vertex-coloured quad behind, seen through the gaps
    positions = np.array([[-3, -2, -2], [3, -2, -2], [3, 2, -2], [-3, 2, -2]], dtype=float)
    quad = Mesh(positions, [[0, 1, 2], [0, 2, 3]], uv=[[0, 0], [2, 0], [2, 1.5], [0, 1.5]],
                colors=rng.uniform(0.4, 1.0, (4, 3)))
    texture = Texture(rng.integers(0, 256, (8, 8, 3), dtype=np.uint8), filter="trilinear")
    scene.add(quad, Material(diffuse=(1, 1, 1), specular=(0.2, 0.2, 0.2), diffuse_texture=texture))
    return scene


@pytest.mark.slow  # the float64 reference at 96 x 72: 1.5 s (1 sample) to 7.5 s (16)
@pytest.mark.parametrize("samples", [1, 2, 4, 8, 16])
def test_multisampled_frames_match_the_reference_sample_for_sample(samples, width=WIDTH, height=HEIGHT):
    scene = mixed_scene()
    frame = raster.render(scene, width, height, samples=samples)
    ref = reference.render_samples(scene, width, height, samples)
    # coverage per sample: the count of covered samples, and the colours they average to
    assert np.array_equal(frame.alpha, ref.alpha)
    assert_colours_match(frame, ref)
    if samples > 1:
        assert len(np.unique(frame.alpha)) > 2, "no edge pixel: the comparison would prove little"


def test_a_frame_at_a_quarter_of_the_pixels_matches_the_reference_sample_for_sample():
    """The fast loop's twin of the test above, one sample a pixel (the reference costs 2-3 s at 4 samples
    even at this size: the fast loop checks multisampling by its properties below)."""
    test_multisampled_frames_match_the_reference_sample_for_sample(1, WIDTH // 2, HEIGHT // 2)


@pytest.mark.parametrize("samples", [4, 16])
def test_anti_aliasing_changes_no_aov(samples):
    scene = mixed_scene()
    one = raster.render(scene, WIDTH, HEIGHT, aovs=("normals",))
    many = raster.render(scene, WIDTH, HEIGHT, samples=samples, aovs=("normals",))
    assert np.array_equal(many.object_id, one.object_id)
    assert np.array_equal(many.depth, one.depth)
    assert np.array_equal(many.normals, one.normals)
    assert not np.array_equal(many.color, one.color)


def _per_triangle_coverage(mesh, material, samples, camera, size=48):
    """(sum over triangles of each one's covered samples per pixel, the whole mesh's) at `samples`."""
    renderer = Renderer(size, size, samples=samples)
    total = np.zeros((size, size), dtype=np.int64)
    for face in mesh.faces:
        scene = Scene(camera=camera)
        scene.add(Mesh(mesh.positions, [face], mesh.normals), material)
        total += np.round(renderer.render(scene).alpha.astype(np.int64) * samples / 255).astype(np.int64)
    whole = Scene(camera=camera)
    whole.add(mesh, material)
    union = np.round(renderer.render(whole).alpha.astype(np.int64) * samples / 255).astype(np.int64)
    return total, union


@pytest.mark.parametrize("samples", [4, 16])
def test_a_closed_mesh_covers_every_sample_exactly_once(samples):
    camera = Camera.perspective(40.0, 0.5, 10.0, eye=(0.3, 0.2, 3.0))
    total, union = _per_triangle_coverage(primitives.icosphere(1), Material(shading="unlit"), samples, camera)
    assert (union > 0).sum() > 500
    # front faces alone: each sample inside the silhouette drawn by exactly one of them, none missed
    assert np.array_equal(total, union)
    assert (union[20:28, 20:28] == samples).all()


@pytest.mark.parametrize("samples", [4, 16])
def test_a_finely_cut_plane_covers_every_sample_exactly_once(samples):
    plane = primitives.plane(size=(4.0, 4.0), divisions=(7, 5))  # in the xz-plane, facing +y
    camera = Camera.perspective(40.0, 0.5, 10.0, eye=(0.1, 2.0, 0.2), target=(0, 0, 0), up=(0, 0, -1))
    total, union = _per_triangle_coverage(plane, Material(shading="unlit", double_sided=True), samples, camera)
    assert (total == samples).all(), "the plane fills the view: every sample once, no cracks, no double hits"
    assert np.array_equal(total, union)


def _edge_scene(edge_x):
    """An unlit red square whose left edge is the vertical line x = edge_x px of a 16 x 16 view."""
    camera = Camera.orthographic(0, 16, 0, 16, -1, 1, eye=(0, 0, 0), target=(0, 0, -1))
    scene = Scene(camera=camera, background=(0.0, 0.0, 1.0))
    square = Mesh([[edge_x, 2, 0], [14, 2, 0], [14, 14, 0], [edge_x, 14, 0]], [[0, 1, 2], [0, 2, 3]])
    scene.add(square, Material(diffuse=(1, 0, 0), shading="unlit"))
    return scene


def test_a_half_covered_pixel_is_the_average_of_its_samples():
    # 4x sample x offsets are 0.375, 0.875, 0.125, 0.625: an edge at x = 4.5 covers two of pixel 4's four
    frame = raster.render(_edge_scene(4.5), 16, 16, samples=4)
    assert frame.color[8, 4].tolist() == [128, 0, 128]  # round(255 * 0.5) = 128 (halves round up)
    assert frame.alpha[8, 4] == 128
    assert frame.color[8, 5].tolist() == [255, 0, 0] and frame.color[8, 3].tolist() == [0, 0, 255]


@pytest.mark.parametrize("colour", [(3.0, 0.5, 0.0), (1.5, 1.5, 1.5)])
def test_each_sample_is_clamped_before_the_average(colour):
    # an over-bright colour over black: a half-covered pixel is half the clamped colour,
    # as OpenGL stores each sample in an 8-bit buffer before it resolves them, not the average clamped
    scene = _edge_scene(4.5)
    scene.background = (0.0, 0.0, 0.0)
    scene.objects[0].material = Material(diffuse=colour, shading="unlit")
    frame = raster.render(scene, 16, 16, samples=4)
    expected = np.floor(255 * np.clip(colour, 0, 1) * 0.5 + 0.5).astype(int).tolist()
    assert frame.color[8, 4].tolist() == expected  # two of the four samples
    assert np.array_equal(frame.color, reference.render_samples(scene, 16, 16, 4).color)


def test_with_alpha_an_edge_pixel_keeps_its_own_colour():
    frame = raster.render(_edge_scene(4.5), 16, 16, samples=4, alpha=True)
    assert frame.color[8, 4].tolist() == [255, 0, 0]
    assert frame.alpha[8, 4] == 128
    assert frame.rgba[8, 3].tolist() == [0, 0, 0, 0]  # background: transparent, no colour
    assert frame.rgba.shape == (16, 16, 4)


@pytest.mark.slow  # the float64 reference at 96 x 72, 4 samples: 3 s
def test_alpha_output_matches_the_reference(width=WIDTH, height=HEIGHT):
    scene = mixed_scene()
    frame = raster.render(scene, width, height, samples=4, alpha=True)
    ref = reference.render_samples(scene, width, height, 4, alpha=True)
    assert np.array_equal(frame.alpha, ref.alpha)
    assert_colours_match(frame, ref)


def test_srgb_encodes_the_output():
    scene = Scene(camera=Camera.orthographic(-1, 1, -1, 1, -1, 1, eye=(0, 0, 0), target=(0, 0, -1)))
    quad = Mesh([[-2, -2, 0], [2, -2, 0], [2, 2, 0], [-2, 2, 0]], [[0, 1, 2], [0, 2, 3]])
    scene.add(quad, Material(diffuse=(0.5, 0.2, 0.002), shading="unlit"))
    color = raster.render(scene, 4, 4, color_space="srgb").color
    expected = [round(255 * (1.055 * c ** (1 / 2.4) - 0.055)) if c > 0.0031308 else round(255 * 12.92 * c)
                for c in (0.5, 0.2, 0.002)]
    assert color[1, 1].tolist() == expected == [188, 124, 7]


def test_srgb_textures_are_decoded_before_they_are_filtered():
    # a texel of sRGB 188 is linear 0.5, which encodes back to 188; halfway between 0 and 255 bilinear
    # filtering in linear light gives 0.5 linear, 188 encoded, not the encoded mean 128
    image = np.zeros((1, 2, 3), dtype=np.uint8)
    image[0, 1] = 255
    scene = Scene(camera=Camera.orthographic(0, 1, 0, 1, -1, 1, eye=(0, 0, 0), target=(0, 0, -1)))
    quad = Mesh([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], [[0, 1, 2], [0, 2, 3]],
                uv=[[0, 0], [1, 0], [1, 1], [0, 1]])
    scene.add(quad, Material(diffuse=(1, 1, 1), shading="unlit",
                             diffuse_texture=Texture(image, filter="bilinear", wrap="clamp")))
    srgb = raster.render(scene, 2, 2, color_space="srgb").color
    linear = raster.render(scene, 2, 2).color
    # pixel centres at u = 0.25, 0.75: the texel centres, so no mixing at 2 px wide; at 4 px the middle mixes
    assert srgb[0, 0, 0] == 0 and srgb[0, 1, 0] == 255
    wide = raster.render(scene, 4, 1, color_space="srgb").color[0, :, 0]
    mixed = raster.render(scene, 4, 1).color[0, :, 0]
    assert linear[0, 1, 0] == 255
    assert wide[1] == round(255 * reference.srgb_encode(0.25)) and mixed[1] == round(255 * 0.25)


@pytest.mark.slow  # the float64 reference at 96 x 72: 1.3 s (1 sample), 4 s (4)
@pytest.mark.parametrize("samples", [1, 4])
def test_srgb_frames_match_the_reference(samples, width=WIDTH, height=HEIGHT):
    scene = mixed_scene()
    frame = raster.render(scene, width, height, samples=samples, color_space="srgb")
    assert_colours_match(frame, reference.render_samples(scene, width, height, samples, color_space="srgb"))


def test_srgb_frame_at_a_quarter_of_the_pixels_matches_the_reference():
    """The fast loop's twin of the test above, one sample a pixel."""
    test_srgb_frames_match_the_reference(1, WIDTH // 2, HEIGHT // 2)


@pytest.mark.parametrize("arguments, error, pattern", [
    (dict(samples=3), RenderError, r"samples must be one of 1, 2, 4, 8, 16; got 3"),
    (dict(samples=0), RenderError, r"samples must be one of"),
    (dict(samples=4.0), RasterTypeError, r"samples must be an integer"),
    (dict(samples="4"), RasterTypeError, r"samples must be an integer"),
    (dict(samples=True), RasterTypeError, r"samples must be an integer"),
    (dict(color_space="rgb"), RenderError, r"color_space must be one of 'linear', 'srgb'; got 'rgb'"),
    (dict(color_space=1), RenderError, r"color_space must be one of"),
    (dict(alpha="yes"), RasterTypeError, r"alpha must be True or False; got 'yes'"),
    (dict(alpha=1), RasterTypeError, r"alpha must be True or False"),
])
def test_bad_render_settings_are_clear_errors(arguments, error, pattern):
    with pytest.raises(error, match=pattern):
        Renderer(8, 8, **arguments)


def test_saving_with_alpha_writes_rgba_png_and_refuses_jpeg(tmp_path):
    import imageio.v3 as iio

    frame = raster.render(_edge_scene(4.5), 16, 16, samples=4, alpha=True)
    frame.save(tmp_path / "a.png", alpha=True)
    assert np.array_equal(iio.imread(tmp_path / "a.png"), frame.rgba)
    with pytest.raises(raster.RasterValueError, match="JPEG has no alpha"):
        frame.save(tmp_path / "a.jpg", alpha=True)
