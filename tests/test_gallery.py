"""scenes/: every scene loads and renders what it is there to show, so the gallery cannot rot."""

import pathlib

import numpy as np
import pytest

import raster
from raster.cli.demo import shaded_spheres
from raster.cli import main

SCENES = pathlib.Path(__file__).resolve().parent.parent / "scenes"
GALLERY = sorted(SCENES.glob("*.toml"))
REQUIRED = ["shaded_sphere1", "shaded_sphere2", "shaded_sphere3", "shaded_sphere4", "mach_bands",
            "phong_vs_blinn_phong", "point_lights", "nonuniform_scale", "inside_room"]


def render_small(name, aovs=()):
    """The scene at a quarter of its size in each direction (the gallery's are 256 to 768 pixels wide)."""
    scene, width, height = raster.load_scene(SCENES / f"{name}.toml")
    return scene, raster.Renderer(width // 4, height // 4).render(scene, aovs=aovs)


def test_the_gallery_has_every_required_scene():
    assert set(REQUIRED) <= {path.stem for path in GALLERY}


@pytest.mark.parametrize("path", GALLERY, ids=[path.stem for path in GALLERY])
def test_every_scene_draws_every_object_lit(path):
    scene, frame = render_small(path.stem)
    assert len(scene.objects) > 0
    assert set(np.unique(frame.object_id)) >= set(range(len(scene.objects))), "an object is not visible"
    drawn = frame.color[frame.object_id >= 0]
    assert drawn.max() > 100, "nothing is lit"
    assert len(np.unique(drawn.reshape(-1, 3), axis=0)) > 20, "the shading has no variation"


@pytest.mark.parametrize("number", [1, 2, 3, 4])
def test_shaded_spheres_reproduce_the_lecture(number):
    """The files render exactly what the lecture's parameters give through the API (raster.__main__)."""
    scene, width, height = raster.load_scene(SCENES / f"shaded_sphere{number}.toml")
    assert (width, height) == (512, 512)
    size = 128
    expected = shaded_spheres(size)[:, (number - 1) * size:number * size]
    assert np.array_equal(raster.render(scene, size, size).color, expected)


def test_mach_bands_flat_gouraud_phong():
    _, frame = render_small("mach_bands")
    colours = [len(np.unique(frame.color[frame.object_id == i], axis=0)) for i in range(3)]
    flat, gouraud, phong = colours
    # flat: one colour per visible facet (at most the 64 faces); the interpolating kernels many more
    assert flat <= 64 < min(gouraud, phong)


def test_blinn_phong_highlight_is_wider_than_phong_at_one_shininess():
    _, frame = render_small("phong_vs_blinn_phong")
    bright = frame.color.min(axis=2) > 200  # near-white: the specular highlight on a blue sphere
    phong, blinn = (np.count_nonzero(bright & (frame.object_id == i)) for i in range(2))
    assert blinn > 1.5 * phong > 0


def test_point_lights_pool_in_their_own_colours():
    _, frame = render_small("point_lights")
    floor = frame.color[frame.object_id == 0].astype(int)
    for channel in range(3):
        others = [c for c in range(3) if c != channel]
        dominated = floor[:, channel] > 1.5 * floor[:, others].max(axis=1) + 10
        assert np.count_nonzero(dominated) > 0.02 * len(floor), f"no pool of light of channel {channel} on the floor"


def test_pbr_spheres_match_the_reference_and_roughness_spreads_the_highlight():
    """The metal/roughness grid against the float64 reference; the smoothest metal's highlight is small and
    bright, the roughest metal's is spread so wide that its brightest pixel is far below the smooth one's."""
    import reference
    from compare import assert_colours_match

    scene, width, height = raster.load_scene(SCENES / "pbr_spheres.toml")
    assert all(isinstance(o.material, raster.PBRMaterial) for o in scene.objects) and len(scene.objects) == 15
    size = (width // 5, height // 5)
    frame = raster.Renderer(*size, color_space="srgb").render(scene)
    assert_colours_match(frame, reference.render_samples(scene, *size, color_space="srgb"))
    smooth, rough = (frame.color[frame.object_id == i].astype(int).sum(axis=1) for i in (0, 4))
    assert smooth.max() > rough.max() + 150  # (sums of the three channels)
    assert np.count_nonzero(smooth > rough.max()) < 0.1 * len(smooth)


def test_nonuniform_scale_stretches_the_mesh_file():
    scene, frame = render_small("nonuniform_scale")
    assert scene.objects[0].mesh is scene.objects[1].mesh  # the one file, loaded once
    extents = []
    for i in range(2):
        rows, columns = np.nonzero(frame.object_id == i)
        extents.append((np.ptp(columns) + 1) / (np.ptp(rows) + 1))
    assert extents[1] > 1.5 * extents[0]  # scaled (1.6, 0.6, 1): much wider for its height


def test_camera_inside_the_room_sees_walls_everywhere():
    _, frame = render_small("inside_room")
    assert np.all(frame.object_id >= 0), "background shows through the room"
    # the pillar beside the eye crosses the near plane and is clipped, not dropped
    assert np.count_nonzero(frame.object_id == 5) > 0.05 * frame.object_id.size


def test_the_gallery_renders_through_the_cli(tmp_path, capsys):
    status = main(["render", str(SCENES), "--width", "40", "--height", "32", "--quiet",
                   "-o", str(tmp_path / "{name}.png")])
    assert status == 0, capsys.readouterr().err
    assert sorted(path.stem for path in tmp_path.glob("*.png")) == [path.stem for path in GALLERY]
