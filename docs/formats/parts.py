"""The docs pictures' dataset: three parts, one behind another (a box, a ring behind it to the right, a
ball behind it to the left) in one GLB, 16 orbit views at 320 x 240.

    from parts import render_parts
    out = render_parts('aov = ["mask"]\n')   # the [dataset] table's extra lines; returns OUT
"""

import pathlib
import tempfile

import trimesh

import raster.dataset


def render_parts(extra):
    """Render the parts' dataset with `extra` lines in its [dataset] table, in a new folder; returns OUT."""
    folder = pathlib.Path(tempfile.mkdtemp())
    parts = trimesh.Scene()
    parts.add_geometry(trimesh.creation.box(extents=(1.2, 1.2, 1.2)), node_name="box", geom_name="box")
    parts.add_geometry(trimesh.creation.torus(0.8, 0.25), node_name="ring", geom_name="ring",
                       transform=trimesh.transformations.translation_matrix((0.9, 0.3, -1.0)))
    parts.add_geometry(trimesh.creation.icosphere(3, radius=0.6), node_name="ball", geom_name="ball",
                       transform=trimesh.transformations.translation_matrix((-0.9, -0.2, -0.9)))
    parts.export(folder / "parts.glb")
    (folder / "spec.toml").write_text('[dataset]\ninputs = "parts.glb"\nwidth = 320\nheight = 240\n' + extra
                                      + '[views]\ncount = 16\nelevation = [20.0]\n')
    out = folder / "out"
    raster.dataset.render(folder / "spec.toml", out, client="single-process")
    return out
