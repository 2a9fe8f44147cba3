"""Scenes, cameras and input files that several test files build: one definition each.

  GALLERY                     the repository's scenes/ folder (the gallery's TOML files and models)
  pixel_camera(w, h)          orthographic, world units are pixels: world (x, y) lands on screen (x, h - y)
  perspective_camera()        the view of the random soups (tests/test_raster_reference.py, test_texture.py)
  shaded_sphere(...)          the lecture's ShadedSphere (scenes/shaded_sphere1-4.toml) built with the API
  grid_mesh(n)                the square [-1, 1]^2 as 2 n^2 triangles on shared vertices
  BALL, scene_file(...)       the command line's test scene (a faceted sphere, 48 x 40) as a TOML file
  write_box_obj, dataset_spec a turned box as OBJ + MTL, and a `raster dataset` spec over it
  every_kernel_scene()        each kernel and reflection model, textured and vertex-coloured objects, both
                              light kinds with shadows: what conftest's warm-up renders

Each function returns a new object (raster's Scene, Camera, Mesh) or the path of the file it wrote; none
renders. Images drawn from them are compared against independent expectations in the tests, never
against an image stored from an earlier run.
"""

import pathlib
import textwrap

import numpy as np
import trimesh

import raster
from raster.pipeline.kernels import MODELS, MODULATED_KERNELS, SHADINGS

REPOSITORY = pathlib.Path(__file__).resolve().parent.parent
GALLERY = REPOSITORY / "scenes"

# ---------------------------------------------------------------- cameras


def pixel_camera(width, height):
    """Orthographic camera mapping world (x, y) to screen (x, height - y): world units are pixels.

    From the origin looking down -z, z_eye in [-10, 10] visible."""
    return raster.Camera.orthographic(0, width, 0, height, -10, 10, eye=(0, 0, 0), target=(0, 0, -1), up=(0, 1, 0))


def perspective_camera():
    """50 degrees from (0.3, 0.4, 4) toward the origin, near 0.5, far 20: nothing within 2.2 of the origin
    (test_raster_reference.SOUP_RADIUS) is clipped by near or far, so the reference's comparison is exact."""
    return raster.Camera.perspective(50.0, 0.5, 20.0, eye=(0.3, 0.4, 4.0), target=(0, 0, 0), up=(0, 1, 0))


# ---------------------------------------------------------------- the lecture's shaded sphere

def shaded_sphere(normals="true", shading="phong", width=1, height=1, model="blinn-phong", light=None,
                  eye=(0, 0, 1.5), mesh=None, **material):
    """The lecture's ShadedSphere (scenes/shaded_sphere1-4.toml) built with the API.

    The tetrahedron sphere subdivided 3 times with `normals` ("true" or "face") under ortho(-3, 3, -3, 3,
    -10, 10), its horizontal extents widened to width / height as the viewer does (3 width / height, in that
    order of operations); one directional light in camera space, ambient 0.2 (`light` replaces it; False
    leaves the scene unlit); material ambient (1, 0, 1), diffuse (1, 0.8, 0), specular 1, shininess 20
    (keywords in `material` replace them). `mesh` replaces the sphere.
    """
    half = 3.0 * width / height
    camera = raster.Camera.orthographic(-half, half, -3, 3, -10, 10, eye=eye, target=(0, 0, 0), up=(0, 1, 0))
    lights = [light] if light is not None else [raster.Light(position=(1, 1, 1, 0), ambient=(0.2, 0.2, 0.2),
                                                             space="camera")]
    scene = raster.Scene(camera=camera, lights=[x for x in lights if x], background=(1, 1, 1))
    fields = dict(ambient=(1, 0, 1), diffuse=(1, 0.8, 0), specular=(1, 1, 1), shininess=20.0) | material
    scene.add(mesh or raster.primitives.tetra_sphere(3, normals=normals),
              raster.Material(shading=shading, model=model, **fields))
    return scene


def every_kernel_scene():
    """Each shading kernel in each reflection model, the modulated kernels on a textured, vertex-coloured
    quad, under a directional and a point light that both cast shadows (small maps): small, so that
    rendering it costs little beyond loading (or compiling) the kernels."""
    lights = [raster.Light(position=(1, 2, 3, 0), ambient=(0.2, 0.2, 0.2), specular=(0.5, 0.5, 0.5), shadows=True,
                           shadow_resolution=64),
              raster.Light(position=(-2, 1, 2, 1), attenuation=(1, 0.1, 0.0), shadows=True, shadow_resolution=64)]
    scene = raster.Scene(camera=raster.Camera.perspective(40.0, 0.5, 20.0, eye=(0, 0, 6), target=(0, 0, 0)),
                         lights=lights)
    sphere = raster.primitives.icosphere(0)
    for i, shading in enumerate(SHADINGS):
        for j, model in enumerate(MODELS):
            transform = np.diag([0.4, 0.4, 0.4, 1.0])
            transform[:3, 3] = (i - 2.5, j - 0.5, 0.0)
            scene.add(sphere, raster.Material(shading=shading, model=model), transform)
    quad = raster.Mesh([[-3, -2, -1], [3, -2, -1], [3, 2, -1], [-3, 2, -1]], [[0, 1, 2], [0, 2, 3]],
                       uv=[[0, 0], [1, 0], [1, 1], [0, 1]], colors=np.full((4, 3), 0.8))
    texture = raster.Texture(np.full((4, 4, 3), 200, np.uint8), filter="trilinear")
    for shading in MODULATED_KERNELS:
        scene.add(quad, raster.Material(shading=shading, diffuse_texture=texture))
    return scene


# ---------------------------------------------------------------- meshes

def grid_mesh(quads_per_side):
    """The square [-1, 1]^2 at z = 0 as 2 n^2 triangles on (n + 1)^2 shared vertices, facing +z."""
    n = quads_per_side
    xs = np.linspace(-1.0, 1.0, n + 1)
    gx, gy = np.meshgrid(xs, xs)
    positions = np.column_stack([gx.ravel(), gy.ravel(), np.zeros(gx.size)])
    i = (np.arange(n)[:, None] * (n + 1) + np.arange(n)[None, :]).ravel()
    faces = np.concatenate([np.column_stack([i, i + 1, i + n + 2]), np.column_stack([i, i + n + 2, i + n + 1])])
    return raster.Mesh(positions, faces, np.broadcast_to((0.0, 0.0, 1.0), positions.shape))


# ---------------------------------------------------------------- scene files for the command line

# An off-centre faceted sphere: every turn of the camera changes the image.
BALL = """
[render]
width = 48
height = 40
background = [1.0, 1.0, 1.0]

[camera]
fovy = 50.0
eye = [0.0, 0.5, 3.0]

[[lights]]
position = [1.0, 1.0, 1.0, 0.0]
ambient = [0.2, 0.2, 0.2]
space = "camera"

[[objects]]
mesh = { primitive = "tetra_sphere", subdivisions = 1, normals = "face" }
translate = [0.5, 0.0, 0.0]
[objects.material]
diffuse = [1.0, 0.5, 0.2]
specular = [0.5, 0.5, 0.5]
"""


def scene_file(folder, name="ball", text=BALL):
    """`text` (dedented) written to folder/name.toml, the folder made if need be; returns the path."""
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{name}.toml"
    path.write_text(textwrap.dedent(text))
    return path


# ---------------------------------------------------------------- inputs of raster dataset

BOX_EXTENTS = (1.0, 1.5, 0.8)
# The box stands turned and tilted, so that no orbit view sees it face on
BOX_ROTATION = (trimesh.transformations.rotation_matrix(np.radians(20), (1, 0, 0))
                @ trimesh.transformations.rotation_matrix(np.radians(30), (0, 1, 0)))[:3, :3]
MTL = "newmtl red\nKa 0.2 0.05 0.05\nKd 0.9 0.2 0.1\nKs 0.3 0.3 0.3\nNs 40\n"


def write_box_obj(path):
    """A box of BOX_EXTENTS turned by BOX_ROTATION as OBJ at `path`, with its red.mtl beside it."""
    box = trimesh.creation.box(extents=BOX_EXTENTS)
    positions = box.vertices @ BOX_ROTATION.T
    lines = ["mtllib red.mtl", "usemtl red"] + [f"v {x!r} {y!r} {z!r}" for x, y, z in positions.tolist()]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in box.faces.tolist()]
    path.write_text("\n".join(lines) + "\n")
    (path.parent / "red.mtl").write_text(MTL)


def dataset_spec(folder, text):
    """folder/meshes/box.obj (write_box_obj) and `text` (dedented) as folder/spec.toml; returns the spec's path."""
    (folder / "meshes").mkdir(exist_ok=True)
    write_box_obj(folder / "meshes" / "box.obj")
    path = folder / "spec.toml"
    path.write_text(textwrap.dedent(text))
    return path
