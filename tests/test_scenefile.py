"""raster.load_scene: TOML scene files mirror the API, and every mistake is a line naming file and key."""

import textwrap

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import raster
import raster.cli
from raster import Camera, Light, Material, SceneFileError, load_scene

SPHERE = 'mesh = { primitive = "tetra_sphere", subdivisions = 1 }\n'

# A small OBJ with an MTL material, written as text so the test does not depend on an exporter.
OBJ = """mtllib tri.mtl
usemtl red
v 0 0 0
v 1 0 0
v 0 1 0
v 0 0 1
f 1 3 2
f 1 2 4
f 1 4 3
f 2 3 4
"""
MTL = "newmtl red\nKa 0.2 0 0\nKd 0.8 0.1 0.1\nKs 0.5 0.5 0.5\nNs 10\n"


def write(folder, text, name="scene.toml"):
    path = folder / name
    path.write_text(textwrap.dedent(text))
    return path


def failures(folder, text):
    """The errors load_scene reports for `text`, each a line starting with the file's path, without it."""
    path = write(folder, text)
    with pytest.raises(SceneFileError) as caught:
        load_scene(path)
    lines = str(caught.value).split("\n")
    assert list(caught.value.errors) == lines
    assert all(line.startswith(f"{path}: ") for line in lines), lines
    return [line.removeprefix(f"{path}: ") for line in lines]


def failure(folder, text):
    """The first error load_scene reports for `text` (see failures)."""
    return failures(folder, text)[0]


def test_load_scene_is_exported():
    assert raster.load_scene is load_scene
    assert "load_scene" in raster.__all__


def test_an_empty_file_takes_the_api_defaults(tmp_path):
    scene, width, height = load_scene(write(tmp_path, ""))
    default = Camera.perspective()
    assert (width, height) == (512, 512)
    assert scene.camera.projection == "perspective" and scene.camera.params == default.params
    assert np.array_equal(scene.camera.eye, default.eye) and scene.camera.aspect is None
    assert np.array_equal(scene.background, raster.Scene().background)
    assert len(scene.lights) == 0 and len(scene.objects) == 0


def test_every_key_reaches_the_api(tmp_path):
    loaded = load_scene(write(tmp_path, """
        [render]
        width = 64
        height = 32
        background = [0.1, 0.2, 0.3]

        [camera]
        projection = "perspective"
        fovy = 30
        aspect = 1.5
        near = 0.5
        far = 50
        eye = [1, 2, 3]
        target = [0, 1, 0]
        up = [0, 0, 1]

        [[lights]]
        position = [1.0, 2.0, 3.0, 1.0]
        ambient = [0.1, 0.1, 0.1]
        diffuse = [0.5, 0.6, 0.7]
        specular = [0.2, 0.3, 0.4]
        attenuation = [1.0, 0.5, 0.25]
        space = "camera"

        [[lights]]

        [[objects]]
        mesh = { primitive = "tetra_sphere", subdivisions = 2, normals = "face" }
        [objects.material]
        ambient = [1, 0, 1]
        diffuse = [1, 0.8, 0]
        specular = [1, 1, 1]
        shininess = 20
        shading = "gouraud"
        model = "phong"
        double_sided = true
        """))
    scene = loaded.scene
    assert (loaded.width, loaded.height) == (64, 32)
    assert np.allclose(scene.background, (0.1, 0.2, 0.3))
    camera = scene.camera
    assert camera.params == dict(fovy=30.0, near=0.5, far=50.0) and camera.aspect == 1.5
    assert np.array_equal(camera.eye, (1, 2, 3)) and np.array_equal(camera.target, (0, 1, 0))
    assert np.array_equal(camera.up, (0, 0, 1))
    first, second = scene.lights
    assert np.array_equal(first.position, (1, 2, 3, 1)) and first.space == "camera"
    assert np.allclose(first.diffuse, (0.5, 0.6, 0.7)) and np.allclose(first.specular, (0.2, 0.3, 0.4))
    assert np.allclose(first.ambient, 0.1) and np.allclose(first.attenuation, (1, 0.5, 0.25))
    default = Light()
    assert np.array_equal(second.position, default.position) and second.space == default.space
    (obj,) = scene.objects
    assert len(obj.mesh.faces) == 4 * 4 ** 2 and len(obj.mesh.positions) == 3 * len(obj.mesh.faces)
    m = obj.material
    assert (m.shading, m.model, m.double_sided, m.shininess) == ("gouraud", "phong", True, 20.0)
    assert np.array_equal(m.ambient, (1, 0, 1)) and np.array_equal(m.diffuse, (1, 0.8, 0))
    assert np.array_equal(obj.transform, np.eye(4))


def test_orthographic_camera(tmp_path):
    scene, _, _ = load_scene(write(tmp_path, """
        [camera]
        projection = "orthographic"
        left = -3
        right = 3
        bottom = -2
        top = 2
        near = -10
        far = 10
        """))
    assert scene.camera.projection == "orthographic"
    assert scene.camera.params == dict(left=-3.0, right=3.0, bottom=-2.0, top=2.0, near=-10.0, far=10.0)


def test_scale_rotate_translate_compose_as_t_r_s(tmp_path):
    scene, _, _ = load_scene(write(tmp_path, f"""
        [[objects]]
        {SPHERE}
        scale = [2, 3, 4]
        rotate = [0, 0, 1, 90]
        translate = [1, 2, 3]

        [[objects]]
        {SPHERE}
        scale = 2

        [[objects]]
        {SPHERE}
        transform = [[1, 0, 0, 5], [0, 1, 0, 6], [0, 0, 1, 7], [0, 0, 0, 1]]
        """))
    first, second, third = (o.transform for o in scene.objects)
    # (1, 1, 1) scaled to (2, 3, 4), turned 90 degrees about z to (-3, 2, 4), moved by (1, 2, 3)
    assert np.allclose(first @ (1, 1, 1, 1), (-2, 4, 7, 1))
    assert np.allclose(second, np.diag([2, 2, 2, 1]))
    assert np.array_equal(third[:3, 3], (5, 6, 7))


def test_mesh_paths_are_relative_to_the_scene_file_and_keep_their_material(tmp_path, monkeypatch):
    (tmp_path / "scenes" / "models").mkdir(parents=True)
    (tmp_path / "scenes" / "models" / "tri.obj").write_text(OBJ)
    (tmp_path / "scenes" / "models" / "tri.mtl").write_text(MTL)
    path = write(tmp_path / "scenes", """
        [[objects]]
        mesh = "models/tri.obj"

        [[objects]]
        mesh = { path = "models/tri.obj", normals = "face" }
        [objects.material]
        shininess = 5
        shading = "flat"

        [[objects]]
        mesh = "models/tri.obj"
        """)
    monkeypatch.chdir(tmp_path / "scenes" / "models")  # anywhere but the scene's folder
    scene, _, _ = load_scene(path)
    plain, overridden, again = scene.objects
    assert len(plain.mesh.faces) == 4 and len(overridden.mesh.positions) == 12
    assert np.allclose(plain.material.diffuse, (0.8, 0.1, 0.1), atol=1 / 255)
    # keys written override the file's material; the others keep its values
    assert overridden.material.shininess == 5 and overridden.material.shading == "flat"
    assert np.allclose(overridden.material.diffuse, (0.8, 0.1, 0.1), atol=1 / 255)
    assert np.allclose(overridden.material.specular, (0.5, 0.5, 0.5), atol=1 / 255)
    # the same file is loaded once and shared, so the renderer packs it once
    assert again.mesh is plain.mesh


def test_every_primitive_takes_its_own_arguments(tmp_path):
    scene, _, _ = load_scene(write(tmp_path, """
        [[objects]]
        mesh = { primitive = "box", size = [1, 2, 3] }
        [[objects]]
        mesh = { primitive = "plane", size = [2, 2], divisions = [3, 2] }
        [[objects]]
        mesh = { primitive = "torus", major_radius = 2, minor_radius = 0.5, major_segments = 8, minor_segments = 4 }
        [[objects]]
        mesh = { primitive = "uv_sphere", rings = 4, segments = 6 }
        [[objects]]
        mesh = { primitive = "icosphere", subdivisions = 0 }
        """))
    box, plane, torus, uv, ico = (o.mesh for o in scene.objects)
    assert np.allclose(box.bounds, [(-0.5, -1, -1.5), (0.5, 1, 1.5)])
    assert len(plane.faces) == 2 * 3 * 2
    assert len(torus.faces) == 2 * 8 * 4
    assert len(uv.faces) == 2 * 6 * (4 - 1)
    assert len(ico.faces) == 20


SCENE_ERRORS = [
    # TOML syntax: the line (and column) of the mistake
    ("[render]\nwidth = \n", "line 2, column 9", "TOML syntax error"),
    ('[render]\nwidth = 3\nname = "unterminated\n', "line 3, column 21", "TOML syntax error"),
    ("[render]\nwidth = [1, 2\n", "line 2 (end of file)", "TOML syntax error"),
    # unknown keys name the valid ones
    ("[ligths]\n", "ligths", "unknown key; expected one of render, camera, lights, objects"),
    ("[render]\nwidht = 5\n", "render.widht", "expected one of width, height, background"),
    ("[camera]\nfov = 5\n", "camera.fov", "unknown key; expected one of projection, fovy"),
    ('[camera]\nprojection = "orthographic"\nfovy = 30\n', "camera.fovy",
     "expected one of projection, left, right, bottom, top, near, far, eye, target, up"),
    ("[[lights]]\ncolour = [1, 1, 1]\n", "lights[0].colour",
     "expected one of position, ambient, diffuse, specular, attenuation, space"),
    (f"[[objects]]\n{SPHERE}colour = 1\n", "objects[0].colour",
     "expected one of mesh, material, transform, scale, rotate, translate"),
    (f"[[objects]]\n{SPHERE}[objects.material]\nshine = 3\n", "objects[0].material.shine",
     "expected one of ambient, diffuse, specular, shininess, shading, model, double_sided"),
    ('[[objects]]\nmesh = { primitive = "tetra_sphere", radius = 2 }\n', "objects[0].mesh.radius",
     "expected one of primitive, subdivisions, normals"),
    ('[[objects]]\nmesh = { path = "a.obj", smooth = true }\n', "objects[0].mesh.smooth",
     "expected one of path, normals"),
    ('[[objects]]\nmesh = { primitive = "teapot" }\n', "objects[0].mesh.primitive",
     "expected one of box, icosphere, plane, tetra_sphere, torus, uv_sphere"),
    # wrong types
    ('[render]\nwidth = "big"\n', "render.width", "positive integer"),
    ("[render]\nheight = 1.5\n", "render.height", "positive integer"),
    ('[render]\nbackground = "white"\n', "render.background", "must be"),
    ("camera = 3\n", "camera", "must be a table"),
    ("lights = 3\n", "lights", "must be an array of tables"),
    ("[lights]\nposition = [1, 1, 1, 0]\n", "lights", "[[lights]]"),
    ('[camera]\nfovy = "wide"\n', "camera.fovy", "real number"),
    ('[camera]\nprojection = "fisheye"\n', "camera.projection", "'perspective', 'orthographic'"),
    ("[camera]\nprojection = [1]\n", "camera.projection", "got [1] (array)"),
    ("[[objects]]\nmesh = { primitive = [1] }\n", "objects[0].mesh.primitive", "unknown primitive [1] (array)"),
    ("[[objects]]\nmesh = 3\n", "objects[0].mesh", "must be a file path or a table"),
    ("[[objects]]\nmesh = { path = 3 }\n", "objects[0].mesh.path", "must be a string"),
    ('[[objects]]\nmesh = { path = "a.obj", normals = "smooth" }\n', "objects[0].mesh.normals", "'vertex', 'face'"),
    ('[[objects]]\nmesh = { primitive = "tetra_sphere", normals = 3 }\n', "objects[0].mesh.normals", "got 3"),
    (f'[[objects]]\n{SPHERE}[objects.material]\ndiffuse = "red"\n', "objects[0].material.diffuse", "must be"),
    (f'[[objects]]\n{SPHERE}[objects.material]\ndouble_sided = "yes"\n', "objects[0].material.double_sided",
     "'yes'"),
    (f'[[objects]]\n{SPHERE}scale = "big"\n', "objects[0].scale", "a number or 3 numbers"),
    (f"[[objects]]\n{SPHERE}rotate = [0, 1, 0]\n", "objects[0].rotate", "4 numbers"),
    (f"[[objects]]\n{SPHERE}translate = [0, true, 0]\n", "objects[0].translate", "3 numbers"),
    (f"[[objects]]\n{SPHERE}transform = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n", "objects[0].transform",
     "4 rows of 4 numbers"),
    ("[[objects]]\n", "objects[0]", "needs a mesh"),
    ('[[objects]]\nmesh = { path = "a.obj", primitive = "box" }\n', "objects[0].mesh", "exactly one of path"),
    # out-of-range values, reported at the key with the API's reason
    ("[render]\nwidth = 0\n", "render.width", "got 0"),
    ("[camera]\nfovy = 200\n", "camera.fovy", "got 200"),
    ("[camera]\neye = [0, 0, 0]\n", "camera.eye", "differ"),
    ('[camera]\nprojection = "orthographic"\nnear = 5\nfar = 1\n', "camera", "near"),
    ("[[lights]]\nposition = [1, 1, 1, 0.5]\n", "lights[0].position", "0.5"),
    ("[[lights]]\nattenuation = [0, 1, 0]\n", "lights[0].attenuation", "a"),
    ('[[lights]]\nspace = "object"\n', "lights[0].space", "'world', 'camera'"),
    (f"[[objects]]\n{SPHERE}[objects.material]\nshininess = -1\n", "objects[0].material.shininess",
     "must be > 0"),
    (f'[[objects]]\n{SPHERE}[objects.material]\nshading = "toon"\n', "objects[0].material.shading", "'toon'"),
    ('[[objects]]\nmesh = { primitive = "tetra_sphere", subdivisions = 11 }\n', "objects[0].mesh.subdivisions",
     "11"),
    (f"[[objects]]\n{SPHERE}scale = [1, 0, 1]\n", "objects[0].scale", "scale of 0"),
    (f"[[objects]]\n{SPHERE}rotate = [0, 0, 0, 45]\n", "objects[0].rotate", "axis must be non-zero"),
    (f"[[objects]]\n{SPHERE}transform = [[1,0,0,0], [0,1,0,0], [0,0,1,0], [0,0,1,1]]\n", "objects[0].transform",
     "affine"),
    (f"[[objects]]\n{SPHERE}transform = [[1,0,0,0], [0,1,0,0], [0,0,1,0], [0,0,0,1]]\nscale = 2\n", "objects[0]",
     "either transform or scale"),
]


@pytest.mark.parametrize("text, key, reason", SCENE_ERRORS, ids=[e[1] + ":" + e[2][:20] for e in SCENE_ERRORS])
def test_errors_name_the_file_the_key_and_the_reason(tmp_path, text, key, reason):
    message = failure(tmp_path, text)
    assert message.startswith(f"{key}: "), message
    assert reason in message.removeprefix(f"{key}: "), message


def test_every_error_in_a_file_is_reported_each_on_its_line(tmp_path):
    errors = failures(tmp_path, f"""
        colour = 3

        [render]
        width = 0
        background = [1, 1]

        [camera]
        fovy = 500
        near = -1

        [[lights]]
        space = "object"

        [[lights]]

        [[lights]]
        position = [1, 1, 1, 0.5]
        diffuse = "white"

        [[objects]]
        mesh = "missing.obj"
        scale = [1, 0, 1]
        [objects.material]
        shininess = -1

        [[objects]]
        {SPHERE}
        [objects.material]
        shine = 3
        diffuse = [1, 2]

        [[objects]]
        mesh = "missing.obj"

        [[objects]]
        {SPHERE}
        rotate = [0, 0, 0, 45]
        translate = [0, "up", 0]
        """)
    keys = [error.split(": ")[0] for error in errors]
    assert keys == ["colour", "render.width", "render.background", "camera.fovy", "camera.near", "lights[0].space",
                    "lights[2].position", "lights[2].diffuse", "objects[0].mesh", "objects[0].material.shininess",
                    "objects[0].scale", "objects[1].material.shine", "objects[1].material.diffuse",
                    "objects[3].translate"], errors
    # objects[2] uses the missing mesh again: said once, at its first use; objects[3].rotate is not checked
    # once its translate is wrong (the rotation is made from all three)
    assert "missing.obj" in errors[8] and "no such file" in errors[8]
    assert errors[10].startswith("objects[0].scale: ") and "scale of 0" in errors[10]


def test_a_file_with_very_many_errors_stops_at_the_cap(tmp_path):
    errors = failures(tmp_path, "[[lights]]\nspace = 1\n" * 30)
    cap = raster.io.scenefile.MAX_ERRORS
    assert len(errors) == cap + 1
    assert errors[:cap] == [f"lights[{i}].space: must be one of 'world', 'camera'; got 1" for i in range(cap)]
    assert errors[cap] == f"stopped after {cap} errors"


def test_a_syntax_error_is_the_only_error(tmp_path):
    assert failures(tmp_path, "[render]\nwidth = 0\n[camera\n") == [
        "line 3, column 8: TOML syntax error: Expected ']' at the end of a table declaration"]


def test_the_command_line_prints_each_error_on_its_line(tmp_path, capsys):
    path = write(tmp_path, "[render]\nwidth = 0\n[camera]\nfovy = 500\n")
    status = raster.cli.main(["info", str(path)])
    _, err = capsys.readouterr()
    assert status == 1
    assert err.splitlines() == [f"raster info: {path}: render.width: must be a positive integer; got 0",
                                f"raster info: {path}: camera.fovy: must be in (0, 180) degrees; got 500.0"]
    status = raster.cli.main(["render", str(path), "-o", str(tmp_path / "x.png")])
    _, err = capsys.readouterr()
    assert status == 1 and [line.split(": ")[2] for line in err.splitlines()] == ["render.width", "camera.fovy"]
    assert not (tmp_path / "x.png").exists()


def test_an_api_error_reads_as_the_key_then_the_reason(tmp_path):
    spheres = f"[[objects]]\n{SPHERE}" * 2
    message = failure(tmp_path, f"{spheres}[[objects]]\n{SPHERE}[objects.material]\nshininess = -1\n")
    assert message.startswith("objects[2].material.shininess: must be > 0") and message.endswith("got -1")


def test_a_missing_scene_file(tmp_path):
    path = tmp_path / "nowhere.toml"
    with pytest.raises(SceneFileError, match=f"^{path}: no such scene file$"):
        load_scene(path)


def test_a_folder_is_not_a_scene_file(tmp_path):
    with pytest.raises(SceneFileError, match="is a folder"):
        load_scene(tmp_path)


def test_a_missing_mesh_file_names_the_scene_the_key_and_the_mesh(tmp_path):
    message = failure(tmp_path, '[[objects]]\nmesh = "models/missing.obj"\n')
    assert message.startswith("objects[0].mesh: ") and "no such file" in message
    assert str(tmp_path / "models" / "missing.obj") in message


def test_an_unreadable_mesh_file(tmp_path):
    (tmp_path / "broken.ply").write_text("this is not a PLY file\n")
    message = failure(tmp_path, '[[objects]]\nmesh = "broken.ply"\n')
    assert message.startswith("objects[0].mesh: ") and "broken.ply" in message


def test_a_file_that_is_not_utf8(tmp_path):
    path = tmp_path / "latin1.toml"
    path.write_bytes(b"[render]\n# caf\xe9\nwidth = 5\n")
    with pytest.raises(SceneFileError, match=r"latin1\.toml: line 2: not UTF-8"):
        load_scene(path)


def test_material_and_light_defaults_are_the_apis(tmp_path):
    scene, _, _ = load_scene(write(tmp_path, f"[[objects]]\n{SPHERE}[objects.material]\n[[lights]]\n"))
    material, default = scene.objects[0].material, Material()
    for key in ("ambient", "diffuse", "specular"):
        assert np.array_equal(getattr(material, key), getattr(default, key))
    assert (material.shininess, material.shading, material.model) == (default.shininess, default.shading,
                                                                       default.model)
    assert np.array_equal(scene.lights[0].attenuation, Light().attenuation)


VALUES = ["1", "0", "-1", "1.5", "1e400", "nan", "-inf", '"x"', '"face"', '"phong"', '"world"', "true", "[]", "[1]",
          "[1, 2, 3]", "[1, 2, 3, 4]", "[0, 0, 0]", '[1, "a", 3]', "[[1, 0], [0, 1]]", "{}", "{ a = 1 }",
          "1979-05-27", "1" + "0" * 400, "9223372036854775807", "-9223372036854775809", "[9223372036854775807, 1]",
          "[[[[[[1]]]]]]"]
BRACED_SPHERE = SPHERE.replace("{", "{{").replace("}", "}}")
PLACES = {  # a TOML template with {key} = {value} where the value goes
    "[render]\n{key} = {value}\n": ["width", "height", "background"],
    '[camera]\nprojection = "orthographic"\n{key} = {value}\n': ["left", "right", "bottom", "top", "near", "far",
                                                                  "eye", "target", "up"],
    "[camera]\n{key} = {value}\n": ["projection", "fovy", "aspect", "near", "far", "eye"],
    "[[lights]]\n{key} = {value}\n": ["position", "ambient", "diffuse", "specular", "attenuation", "space"],
    "[[objects]]\n" + BRACED_SPHERE + "{key} = {value}\n": ["transform", "scale", "rotate", "translate"],
    "[[objects]]\n{key} = {value}\n": ["mesh"],
    "[[objects]]\n" + BRACED_SPHERE + "[objects.material]\n{key} = {value}\n": [
        "ambient", "diffuse", "specular", "shininess", "shading", "model", "double_sided"],
    '[[objects]]\nmesh = {{ primitive = "uv_sphere", {key} = {value} }}\n': ["rings", "segments", "normals"],
    '[[objects]]\nmesh = {{ primitive = "torus", {key} = {value} }}\n': [
        "major_radius", "minor_radius", "major_segments"],
    '[[objects]]\nmesh = {{ primitive = "plane", {key} = {value} }}\n': ["size", "divisions"],
    '[[objects]]\nmesh = {{ path = "m.obj", {key} = {value} }}\n': ["normals"],
}


@pytest.mark.slow  # 300 scene files written and loaded: 2-3 s
@given(st.sampled_from([(template, key) for template, keys in PLACES.items() for key in keys]),
       st.sampled_from(VALUES))
@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
def test_any_value_for_any_key_loads_or_fails_with_one_line(tmp_path, place, value):
    template, key = place
    path = write(tmp_path, template.format(key=key, value=value))
    try:
        load_scene(path)
    except SceneFileError as exc:  # and nothing else: no TypeError, KeyError, ... from a bad value
        assert all(line.startswith(f"{path}: ") for line in str(exc).split("\n"))
        assert len(exc.errors) == 1 or ("m.obj" in template and len(exc.errors) == 2)  # m.obj does not exist


@pytest.mark.parametrize("text, key", [
    ("[camera]\nfovy = 1" + "0" * 400 + "\n", "camera.fovy"),
    ("[render]\nwidth = 9223372036854775808\n", "render.width"),
    ("[[lights]]\nposition = [0, -1" + "0" * 30 + ", 0, 1]\n", "lights[0].position[1]"),
    (f"[[objects]]\n{SPHERE}scale = 1" + "0" * 400 + "\n", "objects[0].scale"),
    ('[[objects]]\nmesh = { primitive = "torus", major_radius = 1' + "0" * 400 + " }\n",
     "objects[0].mesh.major_radius"),
])
def test_integers_beyond_tomls_64_bits_are_errors_at_their_key(tmp_path, text, key):
    message = failure(tmp_path, text)
    assert message.startswith(f"{key}: ") and "digits is not a TOML integer (TOML integers are 64-bit" in message


def test_an_integer_python_cannot_convert_is_an_error_of_the_file(tmp_path):
    assert "holds an integer of more than 4,300 digits" in failure(tmp_path, "[camera]\nfovy = 1" + "0" * 5000)


@pytest.mark.parametrize("text, key, reason", [
    ('mesh = { primitive = "plane", divisions = [9223372036854775807, 1] }', "objects[0].mesh.divisions",
     "must be at most"),
    ('mesh = { primitive = "plane", divisions = [100000, 100000] }', "objects[0].mesh.divisions",
     "make 20,000,000,000 faces; at most 195,225,786 are supported"),
    # slow: to find the argument at fault the loader builds the torus with each alone, 100000 x 24 and 48 x
    # 100000 quads (load_scene's call): 7-12 s
    pytest.param('mesh = { primitive = "torus", major_segments = 100000, minor_segments = 100000 }',
                 "objects[0].mesh", "make 20,000,000,000 faces", marks=pytest.mark.slow),
    ('mesh = { primitive = "uv_sphere", rings = -9223372036854775808 }', "objects[0].mesh.rings",
     "must be a positive integer"),
])
def test_64_bit_extremes_reach_the_api_and_are_refused_there(tmp_path, text, key, reason):
    message = failure(tmp_path, f"[[objects]]\n{text}\n")
    assert message.startswith(f"{key}: ") and reason in message, message


@pytest.mark.parametrize("value", ["[" * 5000 + "]" * 5000, "{ a = " * 2000 + "1" + " }" * 2000,
                                   "[" * 100000 + "]" * 100000])
def test_values_nested_too_deeply_are_an_error_of_the_file(tmp_path, value):
    assert failure(tmp_path, f"x = {value}\n") == "TOML arrays or tables nested too deeply to read"


def test_values_nested_within_reach_are_read_and_checked(tmp_path):
    message = failure(tmp_path, "x = " + "[" * 100 + "]" * 100 + "\n")
    assert message.startswith("x: unknown key")
