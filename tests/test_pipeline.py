"""The pipeline's structure: one kernel table, explicit light kinds, named data, no import circles.

These check the promises the code's layout makes to whoever extends it: a new
kernel or light kind is one id and one branch; every stage is fed named data;
a packed scene is never stale.
"""

import ast
import importlib
import os
import pathlib

import numpy as np
import pytest

import raster
from raster import Camera, Light, Material, Renderer, Scene, primitives
from raster.pipeline.lighting import LIGHT_KINDS
from raster.model.material import MODELS as MATERIAL_MODELS, SHADINGS
from raster.pipeline.kernels import KERNEL_TABLE, KERNELS, MODELS, MODULATED_KERNELS, PIXEL_LIT, VERTEX_LIT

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
    assert SHADINGS == tuple(dict.fromkeys(kernel.name for kernel in KERNEL_TABLE)) == tuple(KERNELS)
    assert sorted(list(KERNELS.values()) + list(MODULATED_KERNELS.values())) == list(range(len(KERNEL_TABLE)))
    assert set(MODULATED_KERNELS) <= set(KERNELS)  # a modulated kernel is a variant of a Material.shading
    assert set(VERTEX_LIT) | set(PIXEL_LIT) <= set(range(len(KERNEL_TABLE)))
    assert not set(VERTEX_LIT) & set(PIXEL_LIT)
    assert MATERIAL_MODELS == tuple(MODELS)


def test_every_kernel_of_the_table_has_a_branch_of_its_own():
    # a kernel without a branch would fall through to another's: no two kernels may draw the same image
    # (the modulated ones drawn on a sphere with vertex colours, which only they apply)
    images = {}
    for name, colored in [(name, False) for name in KERNELS] + [(name, True) for name in MODULATED_KERNELS]:
        scene = _lit_sphere_scene(name)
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


def test_the_reference_and_the_glsl_peer_refuse_a_kernel_or_model_they_do_not_draw():
    import sys
    import reference
    sys.path.insert(0, str(PACKAGE.parent))
    from bench import peer
    # every row of the tables is drawn by both
    assert set(peer.GLSL_KERNELS) == set(KERNELS) and set(peer.GLSL_MODULATED_KERNELS) == set(MODULATED_KERNELS)
    assert set(peer.GLSL_MODELS) == set(MODELS)
    reference.render(_lit_sphere_scene("phong"), 16, 16)
    peer.check_materials(_lit_sphere_scene("phong"))
    for attribute, name in (("_shading", "toon"), ("_model", "cook-torrance")):
        scene = _lit_sphere_scene("phong")
        # a material naming what no branch draws, as a new row of a table without its branches would
        setattr(scene.objects[0].material, attribute, name)
        with pytest.raises(ValueError, match=name):
            reference.render(scene, 16, 16)
        with pytest.raises(peer.PeerCannotDraw, match=name):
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


def test_no_function_or_module_of_raster_is_longer_than_a_newcomer_can_read():
    for name, tree in _modules().items():
        lines = len((PACKAGE / (name.replace(".", "/") + ".py")).read_text().splitlines())
        assert lines <= MAX_MODULE_LINES, f"{name}.py has {lines} lines"
        for node in ast.walk(tree):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                length = node.end_lineno - node.lineno + 1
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


def _with_recipe(tmp_path, recipe):
    """A copy of the package with the recipe's text edits made (each anchor found exactly once)."""
    import shutil
    copy = tmp_path / "raster"
    shutil.copytree(PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__"))
    for name, edits in recipe.items():
        path = copy / name
        text = path.read_text()
        for anchor, replacement in edits:
            assert text.count(anchor) == 1, (name, anchor)
            text = text.replace(anchor, replacement)
        path.write_text(text)
    changed = sorted(str(p.relative_to(copy)) for p in copy.rglob("*.py")
                     if p.read_bytes() != (PACKAGE / p.relative_to(copy)).read_bytes())
    assert changed == sorted(recipe)
    return copy.parent


@pytest.mark.slow
def test_a_new_kernel_is_a_row_of_the_table_and_a_branch_of_the_shading(tmp_path):
    import subprocess
    import sys
    root = _with_recipe(tmp_path, KERNEL_RECIPE)
    program = ("import numpy as np, raster\n"
               "s = raster.Scene(camera=raster.Camera.perspective(40.0, eye=(0, 0, 3.5)))\n"
               "s.add(raster.primitives.icosphere(2), raster.Material(diffuse=(0.2, 0.6, 1.0), shading='half'))\n"
               "f = raster.render(s, 32, 32)\n"
               "drawn = f.object_id >= 0\n"
               "print(int(drawn.sum()), sorted({tuple(c) for c in f.color[drawn].tolist()}))\n")
    env = dict(os.environ, PYTHONPATH=str(root), XDG_CACHE_HOME=str(tmp_path / "cache"))
    out = subprocess.run([sys.executable, "-c", program], capture_output=True, text=True, env=env, check=True,
                         cwd=tmp_path).stdout.split(" ", 1)
    assert int(out[0]) > 200
    assert out[1].strip() == "[(26, 77, 128)]"  # round(255 * 0.5 * k_d)
