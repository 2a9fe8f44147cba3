"""The README's promises that code can check: its API example runs verbatim, and what it says of the package
(supported Python, licence, version) is what pyproject.toml says."""

import re
import tomllib
from pathlib import Path

import numpy as np
import trimesh


REPOSITORY = Path(__file__).resolve().parent.parent
README = (REPOSITORY / "README.md").read_text()
PYPROJECT = tomllib.loads((REPOSITORY / "pyproject.toml").read_text())


def section(title):
    start = README.index(f"\n## {title}\n")
    end = README.find("\n## ", start + 1)
    return README[start:end if end >= 0 else None]


def test_the_api_example_runs_verbatim_next_to_a_10_unit_tall_mesh(tmp_path, monkeypatch):
    # A bunny-sized blob, 10 units tall and standing on y = 0 off the origin, as scanned models often do.
    blob = trimesh.creation.icosphere(subdivisions=3)
    blob.apply_scale((3.0, 5.0, 2.0))
    blob.apply_translation((4.0, 5.0, -1.0))
    blob.export(tmp_path / "bunny.obj")
    example = re.search(r"```python\n(.*?)```", section("Library API"), re.S)[1]
    monkeypatch.chdir(tmp_path)
    namespace = {}
    exec(compile(example, "README.md", "exec"), namespace)
    scene, frame = namespace["scene"], namespace["frame"]
    (placed,) = scene.objects
    world = placed.mesh.positions @ placed.transform[:3, :3].T + placed.transform[:3, 3]
    assert np.ptp(world[:, 1]) > 19.0  # the example stretches it to 20 units
    clip = np.column_stack([world, np.ones(len(world))]) @ (
        scene.camera.clip_from_view(640, 480) @ scene.camera.view_from_world).T
    assert np.all(clip[:, 3] > 0) and np.all(np.abs(clip[:, :3]) <= clip[:, 3:]), "the mesh is not all in view"
    drawn = frame.object_id == 0
    assert 0.1 < drawn.mean() < 0.9
    assert (tmp_path / "out.png").stat().st_size > 0


def test_the_readme_says_what_pyproject_says():
    minimum = re.fullmatch(r">=(\d+\.\d+)", PYPROJECT["project"]["requires-python"])[1]
    assert f"Python {minimum} or newer" in README
    assert PYPROJECT["project"]["license"] == "MIT" and (REPOSITORY / "LICENSE").read_text().startswith("MIT License")
    assert "MIT licence" in README
    assert PYPROJECT["project"]["dynamic"] == ["version"] and "raster --version" in README
