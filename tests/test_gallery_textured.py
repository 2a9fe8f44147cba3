"""The gallery's textured scenes show what they are there to show, in the reference (tests/reference.py),
and the engine draws them as the reference does."""

import pathlib

import pytest

import raster
import reference

SCENES = pathlib.Path(__file__).resolve().parent.parent / "scenes"


def load(name):
    return raster.load_scene(SCENES / f"{name}.toml")


def test_the_die_is_drawn_with_its_atlas_one_red_pip_in_front():
    scene, width, height = load("textured_die")
    material = scene.objects[0].material
    assert material.diffuse_texture.image.shape == (256, 384, 4) and scene.objects[0].mesh.uv is not None
    assert len(scene.objects[0].mesh.positions) == 24  # the file's 24 corners, sides kept flat
    frame = reference.render_textured(scene, width // 2, height // 2)
    colour = frame.color[frame.object_id == 0].astype(int)
    red = (colour[:, 0] > 50) & (colour[:, 0] > 3 * colour[:, 1])
    dark = colour.max(axis=1) < 30
    assert red.sum() > 50 and dark.sum() > 50  # the one pip, and the dark pips of 2 and 3


def test_trilinear_fades_the_far_checkerboard_where_nearest_aliases():
    scene, width, height = load("checker_horizon")
    assert [o.material.diffuse_texture.filter for o in scene.objects] == ["nearest", "trilinear"]
    frame = reference.render_textured(scene, width // 2, height // 2)
    ids = frame.object_id
    rows = [r for r in range(ids.shape[0]) if (ids[r] >= 0).any()]
    horizon = rows[0]
    band = slice(horizon + 1, horizon + 6)  # the farthest rows of ground: many texels per pixel
    for o, spread in ((0, "aliased"), (1, "averaged")):
        grey = frame.color[band][ids[band] == o].mean(axis=1)
        if spread == "aliased":
            assert grey.std() > 40, grey.std()  # whole light and dark texels picked, pixel by pixel
        else:
            assert grey.std() < 12, grey.std()  # the mipmap's averages
    near = frame.color[-10:][ids[-10:] >= 0].mean(axis=1)
    assert near.std() > 60  # close by, both show crisp squares


@pytest.mark.parametrize("name", ["textured_die", "checker_horizon"])
def test_the_engine_draws_the_textured_gallery_as_the_reference(name, assert_matches_reference):
    scene, width, height = load(name)
    size = (width // 4, height // 4)
    assert assert_matches_reference(raster.render(scene, *size), reference.render_textured(scene, *size)) > 100
