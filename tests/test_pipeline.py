"""The pipeline's structure: one kernel table, explicit light kinds, named data, no import circles.

These check the promises the code's layout makes to whoever extends it: a new
kernel or light kind is one id and one branch; every stage is fed named data;
a packed scene is never stale.
"""

import ast
import importlib
import json
import os
import pathlib
import re

import imageio.v3 as iio
import numpy as np
import pytest

import background

import raster
from raster import Camera, Light, Material, Renderer, Scene, aovs, primitives
from raster.io.output import IMAGE_FORMATS
from raster.pipeline import light_kinds
from raster.pipeline.light_kinds import LIGHT_KIND_TABLE, LIGHT_KINDS
from raster.model.material import MODELS as MATERIAL_MODELS, SHADINGS
from raster.pipeline.kernels import KERNEL_TABLE, KERNELS, MODELS, MODULATED_KERNELS, PBR, PIXEL_LIT, VERTEX_LIT

PACKAGE = pathlib.Path(raster.__file__).parent
# "no kernel over about 10 arguments" (the review of issue 8)
MAX_KERNEL_ARGUMENTS = 11


def _lit_sphere_scene(shading):
    scene = Scene(camera=Camera.perspective(40.0, eye=(0, 0, 3.5)), background=(0.1, 0.2, 0.3),
                  lights=[Light(position=(1, 1, 1, 0), ambient=(0.2, 0.2, 0.2)),
                          Light(position=(-2, 0.5, 2, 1), diffuse=(0.5, 0.3, 0.2), attenuation=(1, 0.2, 0))])
    scene.add(primitives.icosphere(2), Material(ambient=(0.3, 0.1, 0.1), diffuse=(0.8, 0.5, 0.2),
                                                specular=(0.7, 0.7, 0.7), shininess=30.0, shading=shading))
    return scene


def test_every_name_list_is_derived_from_the_one_kernel_table():
    assert SHADINGS == tuple(dict.fromkeys(kernel.name for kernel in KERNEL_TABLE
                                           if kernel.material == "Material")) == tuple(KERNELS)[:-1]
    assert [kernel.name for kernel in KERNEL_TABLE if kernel.material == "PBRMaterial"] == ["pbr"]
    assert KERNELS["pbr"] == PBR and raster.PBRMaterial().shading == "pbr"
    assert sorted(list(KERNELS.values()) + list(MODULATED_KERNELS.values())) == list(range(len(KERNEL_TABLE)))
    assert set(MODULATED_KERNELS) <= set(KERNELS)  # a modulated kernel is a variant of a Material.shading
    assert set(VERTEX_LIT) | set(PIXEL_LIT) <= set(range(len(KERNEL_TABLE)))
    assert not set(VERTEX_LIT) & set(PIXEL_LIT)
    assert MATERIAL_MODELS == tuple(MODELS)


def test_the_sample_counts_the_renderer_takes_are_the_sample_patterns_rows():
    # raster/settings.py checks samples without loading the engine; rasterize holds the patterns
    from raster import settings
    from raster.pipeline import rasterize

    assert settings.SAMPLE_COUNTS == tuple(sorted(rasterize.SAMPLE_POSITIONS))
    assert all(len(rasterize.SAMPLE_POSITIONS[n]) == n for n in settings.SAMPLE_COUNTS)


def test_every_kernel_of_the_table_has_a_branch_of_its_own():
    # a kernel without a branch would fall through to another's: no two kernels may draw the same image
    # (the modulated ones drawn on a sphere with vertex colours, which only they apply)
    images = {}
    for name, colored in [(name, False) for name in KERNELS] + [(name, True) for name in MODULATED_KERNELS]:
        scene = _lit_sphere_scene("phong" if name == "pbr" else name)
        if name == "pbr":
            scene.objects[0].material = raster.PBRMaterial(base_color=(0.8, 0.5, 0.2), metallic=0.5, roughness=0.3)
        if colored:
            mesh = scene.objects[0].mesh
            scene.objects[0].mesh = raster.Mesh(mesh.positions, mesh.faces, mesh.normals,
                                                colors=0.5 + 0.5 * np.abs(mesh.normals))
        key = name + (" modulated" if colored else "")
        images[key] = Renderer(48, 48).render(scene).color
        assert scene.pack_frame(48, 48).materials.kernel[0] == (MODULATED_KERNELS if colored else KERNELS)[name]
        assert (images[key] != images[key][0, 0]).any(), f"{key} draws a flat image"
    for a in images:
        for b in images:
            if a < b:
                assert not np.array_equal(images[a], images[b]), f"kernels {a} and {b} draw the same image"


def test_light_kinds_are_named_and_packed_as_ids():
    directional = Light(position=(0, 0, 2, 0))
    point = Light(position=(0, 0, 2, 1))
    assert (directional.kind, point.kind) == ("directional", "point")
    scene = _lit_sphere_scene("phong")
    scene.lights = [directional, point]
    lights = scene.pack_frame(32, 32).lights
    assert lights.kind.tolist() == [LIGHT_KINDS["directional"], LIGHT_KINDS["point"]]
    np.testing.assert_allclose(lights.position[0], [0, 0, 1])  # a direction, normalised


def test_a_replaced_mesh_is_drawn_even_when_python_reuses_its_id():
    # the packed-geometry cache once keyed on id(mesh): a freed mesh's id came back and the old one was drawn
    scene = _lit_sphere_scene("unlit")
    renderer = Renderer(40, 40)
    renderer.render(scene)
    for k in range(30):
        scene.objects[0].mesh = primitives.box() if k % 2 else primitives.icosphere(1)
        scene.objects[0].mesh = primitives.icosphere(k % 3) if k % 2 else primitives.box(size=(1.5, 0.5, 1))
        expected = Scene(camera=scene.camera, lights=scene.lights, background=scene.background)
        expected.add(scene.objects[0].mesh, scene.objects[0].material)
        assert np.array_equal(renderer.render(scene).object_id, Renderer(40, 40).render(expected).object_id), k
        assert len(scene.pack_geometry().positions) == len(scene.objects[0].mesh.positions)


def _modules():
    """Every module of the package by its dotted name under raster ("pipeline.shading"), parsed."""
    modules = {}
    for path in PACKAGE.rglob("*.py"):
        parts = path.relative_to(PACKAGE).with_suffix("").parts
        modules[".".join(parts)] = ast.parse(path.read_text())
    return modules


def _local_imports(name, tree):
    """The raster modules a module imports (relative imports), at module level or inside functions."""
    package = name.split(".")[:-1] if not name.endswith("__init__") else name.split(".")[:-1]
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level >= 1:
            base = package[:len(package) - (node.level - 1)]
            if node.module:
                names.add(".".join(base + node.module.split(".")))
            else:
                names.update(".".join(base + [alias.name]) for alias in node.names)
    return names


def test_no_module_of_raster_imports_itself_through_another():
    modules = _modules()
    # a package imported is its __init__
    graph = {name: {other if other in modules else f"{other}.__init__" for other in _local_imports(name, tree)} - {name}
             for name, tree in modules.items()}
    state = {}

    def visit(name, path):
        if state.get(name) == "open":
            pytest.fail(f"import circle: {' -> '.join(path + [name])}")
        if state.get(name) != "done":
            state[name] = "open"
            for other in sorted(graph.get(name, ())):
                visit(other, path + [name])
            state[name] = "done"
    for name in sorted(graph):
        visit(name, [])


def test_no_compiled_function_takes_more_than_about_ten_arguments():
    for module, tree in _modules().items():
        for node in ast.walk(tree):
            if isinstance(node, ast.FunctionDef) and any(
                    "njit" in ast.unparse(decorator) for decorator in node.decorator_list):
                count = len(node.args.args)
                assert count <= MAX_KERNEL_ARGUMENTS, f"{module}.{node.name} takes {count} arguments"


def test_the_modules_that_moved_are_still_imported_by_their_old_names_with_a_deprecation():
    import json
    import subprocess
    import sys
    # in a fresh process, so that no old name is already in sys.modules
    program = ("import importlib, json, warnings\n"
               "import raster, raster._moved as moved\n"
               "out = {}\n"
               "for old, new in sorted(moved.MOVED.items()):\n"
               "    with warnings.catch_warnings(record=True) as caught:\n"
               "        warnings.simplefilter('always')\n"
               "        module = importlib.import_module(old)\n"
               "    out[old] = [module is importlib.import_module(new), module.__spec__.name,\n"
               "                [str(w.message) for w in caught if w.category is DeprecationWarning]]\n"
               "print(json.dumps(out))\n")
    result = json.loads(subprocess.run([sys.executable, "-c", program], capture_output=True, text=True,
                                       check=True).stdout)
    assert set(result) == set(raster._moved.MOVED)
    for old, (same, spec, messages) in result.items():
        new = raster._moved.MOVED[old]
        assert same and spec == new, old
        if old in raster._moved.PUBLIC:
            assert messages == [], old
        else:
            assert len(messages) == 1 and new in messages[0], (old, messages)
    with pytest.warns(DeprecationWarning, match="raster.pipeline.shading"):
        assert raster.shading is importlib.import_module("raster.pipeline.shading")


def test_the_reference_and_the_glsl_peer_refuse_a_kernel_model_or_light_kind_they_do_not_draw():
    import sys
    import reference
    sys.path.insert(0, str(PACKAGE.parent))
    from bench import peer
    # every row of the tables is drawn by both, but glTF's "pbr", which the reference alone draws
    assert set(peer.GLSL_KERNELS) == set(SHADINGS) and set(peer.GLSL_MODULATED_KERNELS) == set(MODULATED_KERNELS)
    assert set(peer.GLSL_MODELS) == set(MODELS)
    reference.render(_lit_sphere_scene("phong"), 16, 16)
    peer.check_materials(_lit_sphere_scene("phong"))
    scene = _lit_sphere_scene("phong")
    scene.objects[0].material = raster.PBRMaterial()
    reference.render(scene, 16, 16)
    with pytest.raises(peer.PeerCannotDraw, match="'pbr'"):
        peer.check_materials(scene)
    for attribute, name in (("_shading", "toon"), ("_model", "cook-torrance")):
        scene = _lit_sphere_scene("phong")
        # a material naming what no branch draws, as a new row of a table without its branches would
        setattr(scene.objects[0].material, attribute, name)
        with pytest.raises(ValueError, match=name):
            reference.render(scene, 16, 16)
        with pytest.raises(peer.PeerCannotDraw, match=name):
            peer.check_materials(scene)
    # and a light of a kind neither has a branch for, as a new row of light_kinds.py would be
    assert set(peer.GLSL_LIGHT_KINDS) == set(LIGHT_KINDS)
    scene = _lit_sphere_scene("phong")
    scene.lights[1]._kind = "spot"
    with pytest.raises(ValueError, match="no light kind 'spot'"):
        reference.render(scene, 16, 16)
    with pytest.raises(peer.PeerCannotDraw, match="no GLSL for light kind 'spot'"):
        peer.check_materials(scene)


def test_the_renderer_calls_no_other_modules_private_function():
    tree = ast.parse((PACKAGE / "renderer.py").read_text())
    imported = {alias.asname or alias.name for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)
                for alias in node.names}
    assert not [name for name in imported if name.startswith("_")]
    modules = {alias.asname or alias.name for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)
               for alias in node.names if node.module in (None, "pipeline")}
    private = [ast.unparse(node) for node in ast.walk(tree) if isinstance(node, ast.Attribute)
               and isinstance(node.value, ast.Name) and node.value.id in modules and node.attr.startswith("_")]
    assert not private, private


# the review of issue 19: small functions and modules a newcomer can read
MAX_FUNCTION_LINES = 120
MAX_MODULE_LINES = 600


def _docstring_lines(tree):
    """The line numbers of every docstring in a parsed module: documentation, not code to read through
    (the numpydoc of the public API, with its examples, is tens of lines a function)."""
    lines = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)) and node.body:
            first = node.body[0]
            if isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant) and isinstance(
                    first.value.value, str):
                lines.update(range(first.lineno, first.end_lineno + 1))
    return lines


def test_no_function_or_module_of_raster_is_longer_than_a_newcomer_can_read():
    for name, tree in _modules().items():
        documented = _docstring_lines(tree)
        lines = len((PACKAGE / (name.replace(".", "/") + ".py")).read_text().splitlines()) - len(documented)
        assert lines <= MAX_MODULE_LINES, f"{name}.py has {lines} lines besides its docstrings"
        for node in ast.walk(tree):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                length = node.end_lineno - node.lineno + 1 - len(
                    documented & set(range(node.lineno, node.end_lineno + 1)))
                assert length <= MAX_FUNCTION_LINES, f"{name}.{node.name} is {length} lines long"


# The recipe "add a kernel" (docs, Architecture): its row in kernels.py, its branch in shading.py
KERNEL_RECIPE = {
    "pipeline/kernels.py": [('    Kernel("unlit", "none", True),       # k_d C T\n',
                             '    Kernel("unlit", "none", True),       # k_d C T\n'
                             '    Kernel("half", "none", False),       # a toy: half the diffuse colour\n')],
    "pipeline/shading.py": [("# Pixels lit together at most", 'HALF = KERNELS["half"]\n\n# Pixels lit together at most'),
                            ("from .kernels import ", "from .kernels import KERNELS, "),
                            ("    if kernel == UNLIT:\n",
                             "    if kernel == HALF:\n        diffuse = frame.materials.diffuse\n"
                             "        return 0.5 * diffuse[o, 0], 0.5 * diffuse[o, 1], 0.5 * diffuse[o, 2]\n"
                             "    if kernel == UNLIT:\n")],
}


def _add_half_kernel(root):
    """The kernel recipe (KERNEL_RECIPE): its text edits made in the copy of the package at root/raster,
    each anchor found exactly once."""
    for name, edits in KERNEL_RECIPE.items():
        path = root / "raster" / name
        text = path.read_text()
        for anchor, replacement in edits:
            assert text.count(anchor) == 1, (name, anchor)
            text = text.replace(anchor, replacement)
        path.write_text(text)
    return {f"raster/{name}" for name in KERNEL_RECIPE}


@pytest.mark.slow
def test_a_new_kernel_is_a_row_of_the_table_and_a_branch_of_the_shading(toy_package):
    # the recipe's toy kernel, in the toy package with the other recipes (one compile for all of them)
    claimed, changed = toy_package[1]["kernel"]
    assert changed == claimed == set(f"raster/{name}" for name in KERNEL_RECIPE)
    _checks(toy_package, "kernel:")


# ---------------------------------------------------------------- the registries: AOVs, light kinds, formats

def _scene_file(folder, text):
    """A scene file of the sphere test scene plus `text` (more [[lights]] or keys)."""
    path = folder / "scene.toml"
    path.write_text('[render]\nwidth = 24\nheight = 16\n[camera]\neye = [0, 0, 3.5]\nfovy = 40\n'
                    '[[objects]]\nmesh = { primitive = "icosphere", subdivisions = 2 }\n' + text)
    return path


def test_every_name_list_of_the_aov_table_is_derived_from_it():
    from raster.cli.command import _aov_list
    from raster.dataset.index import COLUMNS
    from raster.io import output
    from raster.pipeline.layout import Outputs
    from raster.viewer import protocol
    rows = aovs.AOV_TABLE
    spellings = [spelling for aov in rows for spelling in (aov.name,) + aov.aliases]
    assert len(spellings) == len(set(spellings)) == len(aovs.AOVS)
    assert aovs.NAMES == tuple(aov.name for aov in rows)
    # the engine's outputs are the table's, field for field, after the packed colour and alpha (a per-object
    # row is the renderer's, made after the tiles); the Frame has an attribute for each
    assert Outputs._fields == ("rgba",) + tuple(aov.attribute for aov in rows if aov.drawn)
    assert all("{id}" in file.suffix for aov in rows if aov.per_object for file in aov.files)
    frame = Renderer(8, 8).render(_lit_sphere_scene("phong"))
    assert all(hasattr(frame, aov.attribute) for aov in rows)
    # files: a stem of its own, suffixes IMAGE.STEM.*, each a .npy or an image format's, a column each
    stems = [aov.stem for aov in rows if aov.files]
    assert len(stems) == len(set(stems)) and all((aov.stem is None) == (not aov.files) for aov in rows)
    for aov in rows:
        for file in aov.files:
            assert file.suffix.startswith((f".{aov.stem}.", f".{aov.stem}_")), file
            assert file.suffix.endswith(".npy") or pathlib.Path(file.suffix).suffix in output.IMAGE_SUFFIXES, file
    assert len(set(aovs.FILE_COLUMNS)) == len(aovs.FILE_COLUMNS)
    assert COLUMNS[COLUMNS.index("image") + 1:][:len(aovs.FILE_COLUMNS)] == aovs.FILE_COLUMNS
    # every spelling is taken by every reader, as its canonical name
    for spelling in spellings:
        name = aovs.AOVS[spelling].name
        if aovs.AOVS[spelling].views:  # made from two views (raster.flow, raster dataset): no one render makes it
            with pytest.raises(raster.RenderError, match="is made from two views"):
                Renderer(8, 8).render(_lit_sphere_scene("phong"), aovs=(spelling,))
        else:
            assert Renderer(8, 8).render(_lit_sphere_scene("phong"), aovs=(spelling,)) is not None
        if name in aovs.FILE_AOVS:
            assert _aov_list(f"{spelling}") == (name,)
        if name in aovs.SHOWN:
            assert protocol.parse(json.dumps({"type": "display", "aov": spelling}))["aov"] == spelling
    assert protocol.AOVS == tuple(aov.name for aov in rows if aov.display is not None)
    assert _aov_list(",".join(reversed(aovs.FILE_AOVS))) == aovs.FILE_AOVS  # in the table's order


def test_every_aov_is_made_with_its_rows_dtype_shape_and_background(tmp_path):
    from raster.io.output import write_aovs
    from raster.viewer.frames import shown
    scene = _lit_sphere_scene("phong")
    scene.objects[0].mesh = primitives.uv_sphere()  # with uv, for the uv AOV
    frame = Renderer(40, 30).render(scene, aovs=[aov.name for aov in aovs.AOV_TABLE if not aov.views])
    for aov in aovs.AOV_TABLE:  # a two-view AOV, as raster dataset makes it: to a turned view and back
        if aov.views:
            turned = _lit_sphere_scene("phong")
            turned.objects[0].mesh = scene.objects[0].mesh
            turned.objects[0].transform = turned.objects[0].transform @ np.diag([1.1, 1.0, 1.0, 1.0])
            setattr(frame, aov.attribute, np.stack([raster.flow(frame, scene, turned), raster.flow(frame, scene, scene)]))
    background = frame.object_id < 0
    assert background.any() and not background.all()
    for aov in aovs.AOV_TABLE:
        image = getattr(frame, aov.attribute)
        if aov.per_object:  # an image per object, each as the row says: the background is every one's
            assert image.dtype == aov.dtype and image.shape == (len(scene.objects), 30, 40) + aov.shape, aov.name
            assert all((each[background] == aov.background).all() and not (each[~background] == aov.background)
                       .all() for each in image), aov.name
            continue
        if aov.views:  # (2, H, W) + shape: to the next view and the previous one
            image = image[0]
        if isinstance(aov.background, float) and np.isnan(aov.background):  # NaN where no face is seen
            assert image.dtype == aov.dtype and image.shape[:2] == (30, 40), aov.name
            assert np.isnan(image[background]).all() and not np.isnan(image[~background]).any(), aov.name
            continue
        assert image.dtype == aov.dtype and image.shape == (30, 40) + aov.shape, aov.name
        # the scene's background colour, round(255 c) (tests/reference.py's to_unorm8)
        expected = aov.background if aov.background is not None else np.floor(
            255 * np.array(scene.background) + 0.5)
        assert (image[background] == expected).all(), aov.name
        assert not (image[~background] == expected).all(), f"{aov.name}: the sphere is drawn as background"
        if aov.display is not None:
            picture = shown(frame, aov.name)
            assert picture.dtype == np.uint8 and picture.shape == (30, 40, 3), aov.name
    # asked for or not: those not always made are None in a frame that did not ask for them
    plain = Renderer(40, 30).render(scene)
    for aov in aovs.AOV_TABLE:
        image = getattr(plain, aov.attribute)
        assert (image is None) == (not aov.always), aov.name
        if image is not None:
            assert np.array_equal(image, getattr(frame, aov.attribute)), aov.name
    # each file holds what its row's content gives, a .npy as the array, a .png as the image
    write_aovs(str(tmp_path / "a.png"), frame, aovs.FILE_AOVS)
    written = sorted(path.name for path in tmp_path.iterdir())
    ids = range(len(scene.objects))
    assert written == sorted("a" + file.suffix.format(id=k) for aov in aovs.AOV_TABLE for file in aov.files
                             for k in (ids if aov.per_object else [0]))
    for aov in aovs.AOV_TABLE:
        for file in aov.files:
            contents = file.content(frame) if aov.per_object else [file.content(frame)]
            for k, content in enumerate(contents):
                path = tmp_path / ("a" + file.suffix.format(id=k))
                back = np.load(path) if file.suffix.endswith(".npy") else iio.imread(path)
                assert back.dtype == content.dtype and np.array_equal(back, content, equal_nan=True), file


def test_normals_true_is_the_deprecated_spelling_of_aovs_normals():
    scene = _lit_sphere_scene("gouraud")
    renderer = Renderer(32, 24)
    expected = renderer.render(scene, aovs=("normals",))
    assert expected.normals is not None
    for spelled in (lambda: renderer.render(scene, normals=True), lambda: renderer.render(scene, True),
                    lambda: raster.render(scene, 32, 24, normals=True),
                    lambda: [stage() for _, stage in renderer.stages(scene, normals=True)][-1]):
        with pytest.warns(DeprecationWarning, match=r'normals=True is deprecated; ask for aovs=\("normals",\)') \
                as caught:
            frame = spelled()
        assert [w.filename for w in caught] == [__file__]  # it points at the caller
        for name in ("color", "depth", "object_id", "normals", "alpha"):
            assert np.array_equal(getattr(frame, name), getattr(expected, name)), name
    with pytest.warns(DeprecationWarning, match="normals=False"):
        assert renderer.render(scene, normals=False).normals is None
    # the short names of the files are other spellings
    aliased = renderer.render(scene, aovs=["normal", "id"])
    assert np.array_equal(aliased.normals, expected.normals)
    with pytest.raises(raster.RasterTypeError, match=r"Renderer.render aovs must be a sequence of AOV names, e.g. "
                                                     r"\('depth', 'normals'\); got 'normals'"):
        renderer.render(scene, aovs="normals")
    with pytest.raises(raster.RenderError, match=r"Renderer.render aovs: 'albedo' is not an AOV; expected any of "
                                                 r"color, alpha, depth, normals \(or normal\), object_id \(or id\)"):
        renderer.render(scene, aovs=("depth", "albedo"))
    with pytest.raises(raster.RasterTypeError, match="Renderer.render normals must be True or False; got 'yes'"):
        renderer.render(scene, normals="yes")


def test_every_name_list_of_the_light_kind_table_is_derived_from_it(tmp_path):
    from raster.pipeline import lighting, shadows
    from raster.viewer import protocol
    names = [kind.name for kind in LIGHT_KIND_TABLE]
    assert len(names) == len(set(names)) and light_kinds.NAMES == tuple(names)
    assert list(LIGHT_KINDS.values()) == list(range(len(names)))
    assert (lighting.DIRECTIONAL, lighting.POINT) == (LIGHT_KINDS["directional"], LIGHT_KINDS["point"])
    # the lecture's w says the kind: the first row with it
    assert light_kinds.KIND_OF_W == {0.0: "directional", 1.0: "point"}
    for kind in LIGHT_KIND_TABLE:
        assert kind.w in (0.0, 1.0) and light_kinds.KIND_OF_W[kind.w] == next(
            k.name for k in LIGHT_KIND_TABLE if k.w == kind.w)
        assert shadows.FITS[kind.name] is getattr(shadows, kind.fit)
        light = Light(kind=kind.name, position=(0.5, 2.0, 1.0))
        assert light.kind == kind.name and light.position.tolist() == [0.5, 2.0, 1.0, kind.w]
        assert protocol.parse(json.dumps({"type": "light", "light": 0, "kind": kind.name}))["kind"] == kind.name
        loaded = raster.load_scene(_scene_file(tmp_path, f'[[lights]]\nkind = "{kind.name}"\nposition = [0.5, 2, 1]\n'))
        assert loaded.scene.lights[0].kind == kind.name
    assert protocol.LIGHT_KINDS == light_kinds.NAMES


def test_each_light_kind_packs_its_id_and_casts_its_rows_number_of_shadow_maps():
    from raster.pipeline.shadows import ShadowCache
    scene = _lit_sphere_scene("phong")
    floor = np.eye(4)
    floor[1, 3] = -1.2
    scene.add(primitives.box(size=(4, 0.2, 4)), Material(), floor)
    scene.lights = [Light(kind=kind.name, position=(0.5, 2.0, 1.5), shadows=True, shadow_resolution=16)
                    for kind in LIGHT_KIND_TABLE]
    packed = scene.pack_frame(32, 24).lights
    assert packed.kind.tolist() == list(range(len(LIGHT_KIND_TABLE)))
    for i, kind in enumerate(LIGHT_KIND_TABLE):
        if kind.w == 0.0:
            np.testing.assert_allclose(np.linalg.norm(packed.position[i]), 1.0)  # a direction, unit length
    camera = scene.camera
    maps, index = ShadowCache().pack(scene, scene.pack_geometry(), camera.view_from_world, camera.clip_from_view(32, 24),
                                     lambda size: Renderer(size, size))
    counts = np.diff(np.append(maps.first, len(maps.kind))).tolist()
    assert counts == [kind.shadow_maps for kind in LIGHT_KIND_TABLE] and index == {i: i for i in range(len(counts))}
    assert Renderer(32, 24).render(scene).color.any()


def test_a_light_kind_is_explicit_and_a_contradicting_w_names_both():
    assert Light(position=(0, 2, 0, 1)).kind == "point" and Light(position=(0, 2, 0, 0)).kind == "directional"
    assert Light().kind == "directional"
    with pytest.raises(raster.LightError, match=r"Light: kind 'directional' has w = 0, but position \[0.0, 2.0, 0.0, "
                                                r"1.0\] has w = 1 \('point'\)"):
        Light(kind="directional", position=(0, 2, 0, 1))
    with pytest.raises(raster.LightError, match=r"Light.kind must be one of 'directional', 'point'; got 'spot'"):
        Light(kind="spot")
    with pytest.raises(raster.RasterTypeError, match=r"Light.position must be 3 real numbers \(x, y, z\), or 4"):
        Light(kind="point", position=(1, 2))
    with pytest.raises(raster.RasterTypeError, match=r"Light.position must be 4 real numbers; got \(0, 0, 1\) \(or 3"):
        Light(position=(0, 0, 1))
    with pytest.raises(raster.LightError, match="a directional light needs a non-zero direction"):
        Light(kind="directional", position=(0, 0, 0))
    # the kind decides w: set later, it keeps (x, y, z); a position whose w contradicts it is refused
    light = Light(position=(1, 2, 3, 0), ambient=(0.1, 0.2, 0.3))
    light.kind = "point"
    assert light.position.tolist() == [1, 2, 3, 1] and light.kind == "point"
    with pytest.raises(raster.LightError, match=r"kind 'point' has w = 1, but position .* has w = 0 .* set Light.kind"):
        light.position = (1, 2, 3, 0)
    light.position = (4, 5, 6)
    assert light.position.tolist() == [4, 5, 6, 1] and light.kind == "point"
    import copy
    import pickle
    for again in (copy.deepcopy(light), pickle.loads(pickle.dumps(light))):
        assert again.kind == "point" and again.position.tolist() == [4, 5, 6, 1]
        assert again.ambient.tolist() == [0.1, 0.2, 0.3]


def test_a_scene_file_and_the_viewer_take_a_lights_kind(tmp_path):
    from raster.viewer.inputs import open_input
    from raster.viewer.state import ViewState
    loaded = raster.load_scene(_scene_file(tmp_path, '[[lights]]\nkind = "point"\nposition = [0, 2, 1]\n'))
    assert loaded.scene.lights[0].kind == "point" and loaded.scene.lights[0].position.tolist() == [0, 2, 1, 1]
    with pytest.raises(raster.SceneFileError, match=r"lights\[0\]: Light: kind 'directional' has w = 0, but .* "
                                                    r"has w = 1 \('point'\)"):
        raster.load_scene(_scene_file(tmp_path, '[[lights]]\nkind = "directional"\nposition = [0, 2, 1, 1]\n'))
    state = ViewState(open_input(str(_scene_file(tmp_path, '[[lights]]\nposition = [0, 2, 1, 0]\n'))))
    assert [k["name"] for k in state.describe()["light_kinds"]] == list(light_kinds.NAMES)
    state.apply({"type": "light", "light": 0, "kind": "point", "t": None, "preview": False})
    light = state.lights[0].light
    assert light.kind == "point" and light.position.tolist() == [0, 2, 1, 1]
    # the lecture's form, a position whose w says the kind
    state.apply({"type": "light", "light": 0, "position": [1.0, 1.0, 1.0, 0.0], "t": None, "preview": False})
    assert state.lights[0].light.kind == "directional"
    assert state.describe()["lights"][0]["kind"] == "directional"


def test_every_image_format_of_the_table_is_written_as_its_row_says(tmp_path, capsys):
    from raster.cli import main
    from raster.io import output
    suffixes = [suffix for row in output.IMAGE_FORMATS for suffix in row.suffixes]
    assert len(suffixes) == len(set(suffixes)) and all(s == s.lower() and s.startswith(".") for s in suffixes)
    assert raster.image.SAVE_SUFFIXES == output.IMAGE_SUFFIXES == tuple(
        s for row in output.IMAGE_FORMATS if not row.animation for s in row.suffixes)
    scene = _scene_file(tmp_path, '[[lights]]\nposition = [1, 1, 1, 0]\n')
    frame = raster.load_scene(scene).renderer().render(raster.load_scene(scene).scene)
    for row in output.IMAGE_FORMATS:
        assert bool(row.fps) == row.animation and row.encoder in ("pillow", "imageio", "ffmpeg")
        for suffix in row.suffixes:
            path = tmp_path / f"save{suffix}"
            argv = ["render", str(scene), "-o", str(tmp_path / f"cli{{frame}}{suffix}" if not row.animation
                                                     else tmp_path / f"cli{suffix}"), "--frames", "2", "--quiet"]
            if row.animation:
                with pytest.raises(raster.RasterValueError, match="an animation of many frames; expected one of"):
                    frame.save(path)
                assert main(argv) == 0
                assert iio.imread(tmp_path / f"cli{suffix}", index=None).shape[1:3] == (16, 24)
                assert main(argv + ["--alpha", "--overwrite"]) == (0 if row.alpha else 2)
                continue
            frame.save(path)
            back = iio.imread(path)
            assert back.shape == (16, 24, 3)
            assert main(argv) == 0
            same = np.array_equal(iio.imread(tmp_path / f"cli0{suffix}"), back)
            assert same, f"raster render -o x{suffix} and Frame.save write the same file"
            if row.alpha:
                frame.save(path, alpha=True)
                assert np.array_equal(iio.imread(path), frame.rgba)
                assert main(argv + ["--alpha", "--overwrite"]) == 0
                assert iio.imread(tmp_path / f"cli0{suffix}").shape == (16, 24, 4)
            else:
                with pytest.raises(raster.RasterValueError, match=f"alpha=True needs a .png \\({row.name} has no alpha"):
                    frame.save(path, alpha=True)
                assert main(argv + ["--alpha", "--overwrite"]) == 2
            assert main(["demo", "-o", str(tmp_path / f"demo{suffix}"), "--size", "16"]) == 0
    capsys.readouterr()


# ---------------------------------------------------------------- no module copies a registry's names

# each registry's module and its names (every spelling)
REGISTRIES = {
    "pipeline/kernels.py": set(KERNELS) | set(MODELS),
    "aovs.py": set(aovs.AOVS),
    "pipeline/light_kinds.py": set(light_kinds.NAMES),
    "io/output.py": {suffix for row in IMAGE_FORMATS for suffix in row.suffixes},
}
# the files read besides raster/: the float64 twin, and the viewer's page
TWIN = PACKAGE.parent / "tests" / "reference.py"
VIEWER_SCRIPT = PACKAGE / "viewer" / "static" / "viewer.js"


def copied_name_lists(sources):
    """[(file, line, registry, names)] of each literal list, tuple, set or dict of strings in `sources`
    ({file: Python source}) that holds two or more names of a registry, outside that registry's module. A
    literal is the registry's whose names it holds most of, or of each that ties ("depth" and "normals" are
    both kernels and AOVs)."""
    found = []
    for name, source in sources.items():
        for node in ast.walk(ast.parse(source)):
            if isinstance(node, (ast.Tuple, ast.List, ast.Set, ast.Dict)):
                items = node.keys if isinstance(node, ast.Dict) else node.elts
                strings = {item.value for item in items if isinstance(item, ast.Constant) and isinstance(item.value, str)}
                held = {registry: strings & names for registry, names in REGISTRIES.items()}
                most = max(len(names) for names in held.values())
                owners = [registry for registry, names in held.items() if len(names) == most]
                if most >= 2 and name not in owners:
                    found.append((name, node.lineno, owners[0], sorted(held[owners[0]])))
    return found


def test_no_module_copies_a_registrys_name_list():
    sources = {path.relative_to(PACKAGE).as_posix(): path.read_text() for path in PACKAGE.rglob("*.py")}
    sources["tests/reference.py"] = TWIN.read_text()
    assert copied_name_lists(sources) == []
    # the viewer's page takes its lists from the state message: no array of two names in its script
    script = VIEWER_SCRIPT.read_text()
    for registry, names in REGISTRIES.items():
        for array in re.findall(r"\[([^\[\]]*)\]", script):
            quoted = set(re.findall(r"\"([^\"]*)\"", array)) | set(re.findall(r"'([^']*)'", array))
            assert len(quoted & names) < 2, f"viewer.js copies {registry}'s names: [{array}]"


def test_the_scan_for_copied_name_lists_finds_one():
    # the lists this change replaced, as they were: each is found, and attributed to its registry
    old = {"viewer/protocol.py": 'AOVS = ("color", "depth", "normals", "ids")\n',
           "io/output.py": 'AOV_FILES = {"depth": (".depth.npy", ".depth.png"), "normal": (".normal.png",), '
                           '"id": (".id.npy",)}\n',
           "cli/jobs.py": 'IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg")\n',
           "pipeline/lighting.py": 'LIGHT_KINDS = {"directional": 0, "point": 1}\n',
           "pipeline/kernels.py": 'ALIASES = ("normal", "id")\n'}
    assert [(name, registry) for name, _, registry, _ in copied_name_lists(old)] == [
        ("viewer/protocol.py", "aovs.py"), ("io/output.py", "aovs.py"), ("cli/jobs.py", "io/output.py"),
        ("pipeline/lighting.py", "pipeline/light_kinds.py"), ("pipeline/kernels.py", "aovs.py")]
    # a registry's own list, and a kernels' list that holds two AOV names among more kernel names, are not copies
    assert copied_name_lists({"pipeline/kernels.py": 'X = ("flat", "gouraud", "phong", "normals", "depth")\n',
                              "aovs.py": 'Y = ("depth", "normals")\n'}) == []


# ---------------------------------------------------------------- the recipes, each proved by a toy
#
# A copy of the package gets, as text edits, a new AOV (primitive_id: the packed face seen at each pixel,
# the scene's faces numbered across its objects, as nvdiffrast's triangle ids), a new light kind (lamp: a
# point light without attenuation) and a new image format (TIFF), each in the files its recipe names and
# nowhere else; one process then renders with the copy and checks each toy against an
# answer that does not come from it: the float64 reference's faces, the point light of attenuation
# (1, 0, 0), and the pixels Frame holds.

def _edit(path, pattern, replacement, count=None):
    """Replace `pattern` (a regular expression, multi-line) in the file; the number of matches must be
    `count`, or at least one: a file reorganised so that the anchor is gone fails here, by name."""
    text = path.read_text()
    new, made = re.subn(pattern, replacement, text, flags=re.MULTILINE)
    assert made and (count is None or made == count), f"{path}: {pattern!r} matched {made} times"
    path.write_text(new)


def _add_primitive_id_aov(root):
    """The AOV recipe: a row (and its file and display functions) in aovs.py, its line in framebuffer.py's
    put_aovs and put_background."""
    _edit(root / "raster" / "aovs.py", r"^(# In the order of their files)", '''def primitive_id_array(frame):
    return frame.primitive_id.astype(np.int32)


def show_primitive_id(frame):
    drawn = frame.primitive_id >= 0
    image = np.zeros(frame.primitive_id.shape + (3,), dtype=np.uint8)
    image[drawn] = id_colours(int(frame.primitive_id.max(initial=0)) + 1)[frame.primitive_id[drawn]]
    return image


\\1''', count=1)
    _edit(root / "raster" / "aovs.py", r"^(AOV_TABLE = \((?:\n    .*)*)\n\)$", '''\\1
    Aov("primitive_id", ("primitive",), "primitive_id", np.int32, (), -1, True, "primitive",
        (AovFile(".primitive.npy", "primitive", primitive_id_array),), show_primitive_id),
)''', count=1)
    # its line in each of the framebuffer's AOV writers: the packed face seen at a pixel's centre, -1 for
    # background
    framebuffer = root / "raster" / "pipeline" / "framebuffer.py"
    _edit(framebuffer, r"^(    outputs\.object_id\[y, x\] = o)$", "\\1\n    outputs.primitive_id[y, x] = f", count=1)
    _edit(framebuffer, r"^(        outputs\.object_id\[y, x\] = -1)$", "\\1\n        outputs.primitive_id[y, x] = -1", count=1)
    return {"raster/aovs.py", "raster/pipeline/framebuffer.py"}


def _add_lamp_light_kind(root):
    """The light-kind recipe: a row and its id in light_kinds.py, its branch in lighting.py and in the
    float64 reference (its shadow maps are fitted by cube_maps, which shadows.py has)."""
    kinds = root / "raster" / "pipeline" / "light_kinds.py"
    _edit(kinds, r"^(LIGHT_KIND_TABLE = \((?:\n    .*)*)\n\)$", '''\\1
    LightKind("lamp", 1.0, 6, "cube_maps", "l = normalize(position - P), f = 1"),
)''', count=1)
    _edit(kinds, r"^(DIRECTIONAL, POINT = .*)$", '\\1\nLAMP = LIGHT_KINDS["lamp"]', count=1)
    lighting = root / "raster" / "pipeline" / "lighting.py"
    _edit(lighting, r"^from \.light_kinds import DIRECTIONAL, ", "from .light_kinds import DIRECTIONAL, LAMP, ", count=1)
    _edit(lighting, r"^( *)else:  # POINT$", '''\\1elif kind == LAMP:
\\1    lx, ly, lz = normalize(light[0] - px, light[1] - py, light[2] - pz)
\\g<0>''', count=1)
    _edit(root / "tests" / "reference.py", r'^( *)elif light.kind == "point":$', '''\\1elif light.kind == "lamp":
\\1    l = normalize(position[:3] - points)
\\1    f = np.ones(len(points))
\\g<0>''', count=1)
    return {"raster/pipeline/light_kinds.py", "raster/pipeline/lighting.py", "tests/reference.py"}


def _add_tiff_format(root):
    """The format recipe: a row of output.IMAGE_FORMATS (Pillow writes it)."""
    _edit(root / "raster" / "io" / "output.py", r'^(    ImageFormat\("BMP".*)$',
          '\\1\n    ImageFormat("TIFF", (".tif", ".tiff"), "pillow", (), True, False, ()),', count=1)
    return {"raster/io/output.py"}


TOY_PROGRAM = r'''
import json, os, sys
import numpy as np
import imageio.v3 as iio
import raster, reference
from raster import Light, Material, Renderer, Scene, primitives
from raster.cli import main
out = sys.argv[1]
checks = {}

def scene(light=None):
    s = Scene(camera=raster.Camera.perspective(40.0, eye=(0.6, 1.2, 3.6)), background=(0.1, 0.2, 0.3))
    s.lights = [light or Light(position=(1, 1, 1, 0), ambient=(0.2, 0.2, 0.2))]
    s.add(primitives.icosphere(2), Material(diffuse=(0.8, 0.5, 0.2), shininess=20.0))
    floor = np.eye(4)
    floor[1, 3] = -1.1
    s.add(primitives.box(size=(4, 0.2, 4)), Material(diffuse=(0.4, 0.6, 0.7)), floor)
    return s

# the kernel: a row of the table and a branch of the shading, drawn by its name
s = Scene(camera=raster.Camera.perspective(40.0, eye=(0, 0, 3.5)))
s.add(primitives.icosphere(2), Material(diffuse=(0.2, 0.6, 1.0), shading="half"))
f = raster.render(s, 32, 32)
drawn = f.object_id >= 0
checks["kernel: drawn"] = int(drawn.sum()) > 200
checks["kernel: half the diffuse colour"] = sorted({tuple(c) for c in f.color[drawn].tolist()}) == [(26, 77, 128)]

# the AOV: made by every render, its files written by --aov, shown by the viewer, a column of the index
s = scene()
frame = Renderer(64, 48).render(s, aovs=("primitive",))
np.savez(os.path.join(out, "frame.npz"), color=frame.color, depth=frame.depth, object_id=frame.object_id)
ref = reference.render(s, 64, 48)
first = np.cumsum([0] + [len(o.mesh.faces) for o in s.objects])[:-1]
drawn, sure = frame.object_id >= 0, ~ref.ambiguous
local = np.where(drawn, frame.primitive_id - first[np.maximum(frame.object_id, 0)], -1)
checks["aov: dtype, shape"] = frame.primitive_id.dtype == np.int32 and frame.primitive_id.shape == (48, 64)
checks["aov: background -1"] = bool(((frame.primitive_id >= 0) == drawn).all())
checks["aov: the reference's faces"] = bool(np.array_equal(local[sure], ref.face_id[sure])) and len(np.unique(local)) > 20
scene_file = os.path.join(out, "toy.toml")
with open(scene_file, "w") as f:
    f.write('[render]\nwidth = 32\nheight = 24\n[camera]\neye = [0, 0, 3.5]\n[[lights]]\nkind = "lamp"\n'
            'position = [0.5, 2, 1]\nattenuation = [1, 0.5, 0.2]\n'
            '[[objects]]\nmesh = { primitive = "icosphere", subdivisions = 2 }\n')
status = main(["render", scene_file, "-o", os.path.join(out, "cli.png"), "--aov", "primitive,depth", "--quiet"])
again = raster.load_scene(scene_file)
checks["aov: --aov writes its file"] = status == 0 and np.array_equal(
    np.load(os.path.join(out, "cli.primitive.npy")), again.renderer().render(again.scene).primitive_id)
from raster.viewer import protocol
from raster.viewer.frames import shown
checks["aov: the viewer shows it"] = "primitive_id" in protocol.AOVS and shown(frame, "primitive_id").shape == (48, 64, 3)
from raster.dataset.index import COLUMNS
checks["aov: the dataset's index"] = "primitive" in COLUMNS

# the light kind: a point light whose attenuation is ignored draws as a point light of (1, 0, 0)
for shadows in (False, True):
    lamp = Light(kind="lamp", position=(0.5, 2, 1.5), attenuation=(1, 0.5, 0.2), shadows=shadows, shadow_resolution=64)
    point = Light(kind="point", position=(0.5, 2, 1.5), attenuation=(1, 0, 0), shadows=shadows, shadow_resolution=64)
    a, b = Renderer(64, 48).render(scene(lamp)).color, Renderer(64, 48).render(scene(point)).color
    checks[f"light: as a point light, shadows={shadows}"] = bool(np.array_equal(a, b)) and a.std() > 10
ra, rb = reference.render(scene(Light(kind="lamp", position=(0.5, 2, 1.5), attenuation=(1, 0.5, 0.2))), 32, 24), \
    reference.render(scene(Light(kind="point", position=(0.5, 2, 1.5))), 32, 24)
checks["light: the reference's branch"] = bool(np.array_equal(ra.linear, rb.linear))
checks["light: a scene file"] = again.scene.lights[0].kind == "lamp"
checks["light: the viewer's protocol"] = protocol.parse('{"type": "light", "light": 0, "kind": "lamp"}')["kind"] == "lamp"
from raster.cli.command import describe
from raster.cli.jobs import Input
checks["light: raster info"] = any("lamp at (0.5, 2, 1)" in line for line in
                                   describe(Input(scene_file, "scene"), again.scene, 32, 24))

# the format: Frame.save with and without alpha, raster render -o, raster demo
alpha = Renderer(64, 48, alpha=True).render(s)
for suffix in (".tif", ".tiff"):
    alpha.save(os.path.join(out, "save" + suffix), alpha=True)
    alpha.save(os.path.join(out, "rgb" + suffix))
    checks[f"format: Frame.save {suffix}"] = (
        np.array_equal(iio.imread(os.path.join(out, "save" + suffix)), alpha.rgba)
        and np.array_equal(iio.imread(os.path.join(out, "rgb" + suffix)), alpha.color))
    status = main(["render", scene_file, "-o", os.path.join(out, "cli" + suffix), "--alpha", "--quiet"])
    checks[f"format: raster render -o {suffix}"] = status == 0 and iio.imread(os.path.join(out, "cli" + suffix)).shape == (24, 32, 4)
    checks[f"format: raster demo -o {suffix}"] = main(["demo", "-o", os.path.join(out, "demo" + suffix), "--size", "16"]) == 0
print(json.dumps({name: bool(passed) for name, passed in checks.items()}))
'''


def _start_toys():
    """The toy package (a copy of raster with each recipe's edits) drawing TOY_PROGRAM in a process of its
    own, with an empty cache of its own: started as soon as the tests are chosen (tests/background.py)."""
    import shutil
    import sys
    import tempfile

    root = pathlib.Path(tempfile.mkdtemp(prefix="raster-test-toys-"))
    shutil.copytree(PACKAGE, root / "raster", ignore=shutil.ignore_patterns("__pycache__"))
    (root / "tests").mkdir()
    for name in ("reference.py", "tolerances.py"):
        shutil.copy(TWIN.parent / name, root / "tests" / name)
    before = {path: path.read_bytes() for path in root.rglob("*.py")}
    recipes = {}
    for recipe, edit in (("aov", _add_primitive_id_aov), ("light kind", _add_lamp_light_kind),
                         ("format", _add_tiff_format), ("kernel", _add_half_kernel)):
        snapshot = {path: path.read_bytes() for path in root.rglob("*.py")}
        claimed = edit(root)
        changed = {path.relative_to(root).as_posix() for path in root.rglob("*.py")
                   if snapshot.get(path) != path.read_bytes()}
        recipes[recipe] = (claimed, changed)
    added = set(root.rglob("*.py")) - set(before)
    out = root / "out"
    out.mkdir()
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(root), str(root / "tests")]),
               XDG_CACHE_HOME=str(root / "cache"))
    job = background.Job([sys.executable, "-c", TOY_PROGRAM, str(out)], str(root), cwd=root, env=env)
    job.recipes, job.added, job.out = recipes, added, out
    return job


background.register("toy_package", _start_toys)


@pytest.fixture(scope="module")
def toy_package():
    """(the checks the toys passed or failed, {recipe: the files its edits changed}, the folder)."""
    with background.waited("toy_package", _start_toys, timeout=1800) as (job, returncode, out, err):
        assert not job.added, f"a recipe added a file: {sorted(map(str, job.added))}"
        assert returncode == 0, err[-3000:]
        yield json.loads(out.strip().splitlines()[-1]), job.recipes, job.out


def _checks(toys, prefix):
    checks = {name: passed for name, passed in toys[0].items() if name.startswith(prefix)}
    assert checks and all(checks.values()), checks


@pytest.mark.slow
def test_a_new_aov_is_a_table_row_and_its_framebuffer_writes(toy_package):
    claimed, changed = toy_package[1]["aov"]
    assert changed == claimed == {"raster/aovs.py", "raster/pipeline/framebuffer.py"}
    _checks(toy_package, "aov:")
    # and the images the package drew before are drawn the same with it
    scene = Scene(camera=Camera.perspective(40.0, eye=(0.6, 1.2, 3.6)), background=(0.1, 0.2, 0.3),
                  lights=[Light(position=(1, 1, 1, 0), ambient=(0.2, 0.2, 0.2))])
    scene.add(primitives.icosphere(2), Material(diffuse=(0.8, 0.5, 0.2), shininess=20.0))
    floor = np.eye(4)
    floor[1, 3] = -1.1
    scene.add(primitives.box(size=(4, 0.2, 4)), Material(diffuse=(0.4, 0.6, 0.7)), floor)
    frame, toy = Renderer(64, 48).render(scene), np.load(toy_package[2] / "frame.npz")
    for name in ("color", "depth", "object_id"):
        assert np.array_equal(toy[name], getattr(frame, name)), name


@pytest.mark.slow
def test_a_new_light_kind_is_a_table_row_and_its_two_lighting_branches(toy_package):
    claimed, changed = toy_package[1]["light kind"]
    assert changed == claimed == {"raster/pipeline/light_kinds.py", "raster/pipeline/lighting.py",
                                  "tests/reference.py"}
    _checks(toy_package, "light:")


@pytest.mark.slow
def test_a_new_image_format_is_a_table_row(toy_package):
    claimed, changed = toy_package[1]["format"]
    assert changed == claimed == {"raster/io/output.py"}
    _checks(toy_package, "format:")
