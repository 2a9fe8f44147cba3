"""Comparisons the tests share: an engine Frame against the float64 reference (tests/reference.py), the
masks those comparisons loosen along edges, and files left on disk.

  compare_to_reference(frame, ref)  coverage and object ids pixel for pixel, colour, depth and normals
                                    within tests/tolerances.py; returns the number of pixels compared
  assert_colours_match(frame, ref)  colours alone, everywhere (reference.render_samples has no ids)
  id_boundary(ids), dilate(mask)    the edge pixels of every region of an id image; a mask grown by one
  tree(folder), assert_same_tree    every file under a folder, byte for byte
  leftovers(folder)                 temporaries an interrupted or failed write might have left

Each takes numpy arrays (or a Frame and a reference frame) and raises AssertionError with a few of the
differing pixels named (row, col).
"""

import pathlib

import numpy as np

from tolerances import COLOUR_TOL, DEPTH_ATOL, DEPTH_RTOL, MAX_AMBIGUOUS_FRACTION, NORMAL_ATOL


def id_boundary(ids):
    """Pixels with an 8-neighbour of a different id (edge pixels of every region)."""
    padded = np.pad(ids, 1, mode="edge")
    height, width = ids.shape
    edge = np.zeros(ids.shape, dtype=bool)
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            edge |= padded[1 + dy:1 + dy + height, 1 + dx:1 + dx + width] != ids
    return edge


def dilate(mask):
    """mask grown by one pixel in all 8 directions."""
    return id_boundary(mask.astype(np.int8)) | mask


def _where(mask, limit=5):
    return [tuple(int(v) for v in p) for p in np.argwhere(mask)[:limit]]


def compare_to_reference(frame, ref):
    """Assert `frame` (engine) matches `ref` (reference.render) and return the number of pixels compared.

    Coverage and object ids must agree pixel for pixel, except where the
    reference says an exact answer is undecidable (a rounding-boundary depth
    tie) and, for clipped triangles, on the edge pixels of the visible faces
    next to a clipped one. Where both drew the same object, colour, depth and
    (when rendered) normals must agree within the tolerances of tests/tolerances.py, except
    where the reference says the colour and normal are undecided (a face seen
    edge-on, a light in the surface's plane); a face seen edge-on may write
    any depth within its corners' (reference.render's depth_low, depth_high).
    """
    assert frame.color.shape == ref.color.shape
    ref_drawn = ref.object_id >= 0
    assert ref_drawn.any(), "the scene draws nothing: the comparison would prove nothing"
    assert ref.ambiguous.mean() <= MAX_AMBIGUOUS_FRACTION, f"{ref.ambiguous.sum()} ambiguous pixels"
    face_key = np.where(ref_drawn, ref.object_id.astype(np.int64) * (1 << 32) + ref.face_id, -1)
    loose = ref.ambiguous | (dilate(ref.clipped) & id_boundary(face_key))
    strict = ~loose

    wrong_id = strict & (frame.object_id != ref.object_id)
    assert not wrong_id.any(), (
        f"{wrong_id.sum()} pixels differ in coverage or object id, e.g. (row, col) {_where(wrong_id)}: "
        f"engine {[int(frame.object_id[p]) for p in _where(wrong_id)]}, "
        f"reference {[int(ref.object_id[p]) for p in _where(wrong_id)]}")

    same = (frame.object_id == ref.object_id) & ~ref.ambiguous
    colour_error = np.abs(frame.color.astype(int) - ref.color.astype(int)).max(axis=2)
    bad = same & ~ref.undecided_colour & (colour_error > np.where(ref_drawn, COLOUR_TOL, 0))
    assert not bad.any(), (
        f"{bad.sum()} pixels differ in colour by more than {COLOUR_TOL}, e.g. (row, col) {_where(bad)}: "
        f"engine {[frame.color[p].tolist() for p in _where(bad)]}, "
        f"reference {[ref.color[p].tolist() for p in _where(bad)]}")

    both = same & ref_drawn
    depth_ok = (np.isclose(frame.depth, ref.depth, rtol=DEPTH_RTOL, atol=DEPTH_ATOL)
                | ((frame.depth >= ref.depth_low * (1 - DEPTH_RTOL) - DEPTH_ATOL)
                   & (frame.depth <= ref.depth_high * (1 + DEPTH_RTOL) + DEPTH_ATOL)))
    bad = (both & ~depth_ok) | (~ref_drawn & same & (frame.depth != 0))
    assert not bad.any(), (
        f"{bad.sum()} pixels differ in depth, e.g. {_where(bad)}: engine {[float(frame.depth[p]) for p in _where(bad)]}, "
        f"reference {[float(ref.depth[p]) for p in _where(bad)]}")

    if frame.normals is not None:
        normal_error = np.abs(frame.normals - ref.normals).max(axis=2)
        bad = same & ~ref.undecided_normal & (normal_error > NORMAL_ATOL)
        assert not bad.any(), (
            f"{bad.sum()} pixels differ in normal, e.g. {_where(bad)}: "
            f"engine {[frame.normals[p].tolist() for p in _where(bad)]}, "
            f"reference {[ref.normals[p].tolist() for p in _where(bad)]}")
    return int(both.sum())


def assert_colours_match(frame, ref):
    """Every pixel's colour within COLOUR_TOL of the reference's (reference.render_samples: no ids to match)."""
    assert frame.color.shape == ref.color.shape
    error = np.abs(frame.color.astype(int) - ref.color.astype(int)).max(axis=2)
    bad = error > COLOUR_TOL
    assert not bad.any(), (f"{bad.sum()} pixels differ by more than {COLOUR_TOL}, e.g. {np.argwhere(bad)[:3].tolist()}:"
                           f" engine {frame.color[bad][:3].tolist()}, reference {ref.color[bad][:3].tolist()}")


def tree(folder):
    """{relative path: bytes} of every file under `folder`."""
    folder = pathlib.Path(folder)
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def assert_same_tree(actual, expected):
    """The folders hold the same files with the same bytes."""
    got, want = tree(actual), tree(expected)
    assert sorted(got) == sorted(want), (f"files differ: extra {sorted(set(got) - set(want))[:5]}, "
                                         f"missing {sorted(set(want) - set(got))[:5]}")
    differ = [name for name in want if got[name] != want[name]]
    assert not differ, f"{len(differ)} files differ in content, e.g. {differ[:5]}"


def leftovers(folder):
    """Temporary files an interrupted or failed write might have left."""
    return [p.name for p in pathlib.Path(folder).rglob("*") if ".tmp" in p.name]
