"""The framebuffer's images: colour and alpha one packed RGBA image, and a pool that never hands out an
image something still refers to (pipeline/framebuffer.py)."""

import numpy as np
import pytest

from raster import Renderer, Scene, primitives
from scenes import shaded_sphere


def test_colour_and_alpha_are_views_of_one_rgba_image_byte_for_byte():
    frame = Renderer(40, 30, samples=4).render(shaded_sphere())
    rgba = frame.rgba
    assert rgba.shape == (30, 40, 4) and rgba.dtype == np.uint8
    assert np.shares_memory(rgba, frame.color) and np.shares_memory(rgba, frame.alpha)
    assert (rgba[..., :3] == frame.color).all() and (rgba[..., 3] == frame.alpha).all()
    # a pixel's bytes are R, G, B, A in memory: the sphere's centre is lit (alpha 255), a corner background
    assert frame.alpha[15, 20] == 255 and frame.alpha[0, 0] == 0
    assert rgba.tobytes()[4 * (15 * 40 + 20):][:4] == bytes(frame.color[15, 20].tolist() + [255])
    # and an edge pixel's alpha counts its covered samples of 4
    assert set(np.unique(frame.alpha)) <= {0, 64, 128, 191, 255} and len(np.unique(frame.alpha)) > 2


@pytest.mark.parametrize("kept", ["color", "alpha", "rgba", "depth", "object_id"])
def test_a_view_of_a_frames_image_keeps_it_from_being_drawn_over(kept):
    renderer = Renderer(24, 16)
    first = renderer.render(shaded_sphere())
    view = getattr(first, kept)[2:, 1:]
    before = view.copy()
    del first
    other = Scene(background=(0.2, 0.9, 0.4))
    other.add(primitives.box())
    for _ in range(3):  # past the pool's two sets
        renderer.render(other)
    assert (view == before).all(), f"a later render drew over a view of an earlier frame's {kept}"


def test_a_frame_no_one_refers_to_is_reused():
    renderer = Renderer(24, 16)
    address = renderer.render(shaded_sphere()).rgba.__array_interface__["data"][0]
    seen = {renderer.render(shaded_sphere()).rgba.__array_interface__["data"][0] for _ in range(4)}
    assert address in seen  # the pool's sets come round: no allocation per frame


def test_the_packed_rows_are_four_bytes_a_pixel_made_by_every_frame():
    from raster.aovs import AOV_TABLE
    packed = [aov for aov in AOV_TABLE if aov.packed]
    assert [aov.name for aov in packed] == ["color", "alpha"]
    assert all(aov.always and aov.dtype == np.uint8 for aov in packed)
    assert sum(aov.bytes_per_pixel for aov in packed) == 4
