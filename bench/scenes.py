"""The standard benchmark scenes: each function returns (raster.Scene, width, height).

  sphere     icosphere, 5 subdivisions (20,480 triangles), one directional light, Blinn-Phong per fragment, 1280x720
  dense      one icosphere of 7 subdivisions (327,680 triangles), 1280x720
  many       98 objects of 2,304-4,096 triangles (flat, Gouraud and Phong; Phong and Blinn-Phong),
             4 attenuated point lights, 1920x1080
  overdraw   20 large overlapping layers drawn back to front, 1280x720
  sphere_4k  sphere at 3840x2160
  sphere_4x  sphere with 4x multisample anti-aliasing (Renderer(samples=4))
  sphere_srgb  sphere with sRGB output (Renderer(color_space="srgb"))
  checker    a ground plane to the horizon (640 triangles) under a 256 x 192 texture repeated 40 x 100
             times, trilinear, Phong, a directional and a point light, 1280x720
  textured   16 uv spheres of 2,208 triangles: the modulated flat, Gouraud, Phong and unlit kernels with
             nearest, bilinear and trilinear textures in the repeat, clamp and mirror wraps, half of them
             with vertex colours too, and a column with vertex colours alone, 1280x720
  textured_srgb  textured with 4x multisampling and color_space="srgb" (the textures sRGB-decoded)
  shadows    scenes/shadows.toml (a sphere, a torus and a box on a floor, 7,828 triangles) under a directional
             and a point light casting shadows (2048-texel maps: one, and a cube of six), 1280x720

OPTIONS holds the Renderer keyword arguments a scene is drawn with beside its size (samples,
color_space), which the peers are given too: `options(name)`.

small=True gives the same scene built from fewer triangles at a thumbnail size: the same code paths in a
fraction of the time, for CI's single run of the suite.

The plots sweep `triangle_sweep` (the sphere scene with a UV sphere of about N triangles) and
`resolution_sweep` (the sphere scene at each size in RESOLUTIONS).
"""

import math
import pathlib

import numpy as np

from raster import Camera, Light, Material, Mesh, Scene, Texture, load_scene, primitives

GALLERY = pathlib.Path(__file__).resolve().parent.parent / "scenes"

TRIANGLE_COUNTS = (1_000, 3_000, 10_000, 30_000, 100_000, 300_000, 1_000_000)
RESOLUTIONS = ((256, 256), (640, 480), (1280, 720), (1920, 1080), (2560, 1440), (3840, 2160))
FOVY = 45.0


def _translate(x, y, z):
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m


def _scale(x, y, z):
    return np.diag([x, y, z, 1.0])


def _rotate(axis, degrees):
    """Rotation about coordinate axis 0, 1 or 2 (x, y, z)."""
    c, s = math.cos(math.radians(degrees)), math.sin(math.radians(degrees))
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    m = np.eye(4)
    m[i, i], m[i, j], m[j, i], m[j, j] = c, -s, s, c
    return m


def _sphere_scene(mesh, width, height):
    """A unit sphere seen from 3 units away, filling about 85% of the frame's height."""
    light = Light(position=(1.0, 1.0, 1.0, 0.0), ambient=(0.1, 0.1, 0.1), diffuse=(1.0, 1.0, 1.0),
                  specular=(1.0, 1.0, 1.0))
    scene = Scene(camera=Camera.perspective(FOVY, near=1.0, far=10.0, eye=(0, 0, 3)), lights=[light],
                  background=(0.1, 0.1, 0.15))
    scene.add(mesh, Material(ambient=(0.8, 0.3, 0.2), diffuse=(0.8, 0.3, 0.2), specular=(0.6, 0.6, 0.6),
                             shininess=40.0, shading="phong", model="blinn-phong"))
    return scene, width, height


def sphere(small=False):
    return _sphere_scene(primitives.icosphere(2 if small else 5), *((160, 90) if small else (1280, 720)))


def sphere_4k(small=False):
    return _sphere_scene(primitives.icosphere(2 if small else 5), *((384, 216) if small else (3840, 2160)))


def dense(small=False):
    return _sphere_scene(primitives.icosphere(4 if small else 7), *((160, 90) if small else (1280, 720)))


def many(small=False):
    """A grid of objects under four point lights, every shading kernel with both reflection models."""
    if small:
        meshes = [primitives.tetra_sphere(2), primitives.tetra_sphere(2, normals="face"),
                  primitives.torus(1.0, 0.35, 12, 8), primitives.uv_sphere(8, 16)]
        columns, rows, width, height = 3, 2, 192, 108
    else:
        # 4,096, 4,096, 2,304 and 2,944 triangles
        meshes = [primitives.tetra_sphere(5), primitives.tetra_sphere(5, normals="face"),
                  primitives.torus(1.0, 0.35, 48, 24), primitives.uv_sphere(24, 64)]
        columns, rows, width, height = 14, 7, 1920, 1080
    spacing = 2.4
    aspect = width / height
    # far enough back for every column to fit across the frame, with a little margin
    distance = 1.05 * columns * spacing / (2.0 * aspect * math.tan(math.radians(FOVY) / 2.0))
    half_x, half_y = columns * spacing / 2.0, rows * spacing / 2.0
    lights = [Light(position=(sx * half_x, sy * half_y, 0.4 * distance, 1.0), ambient=(0.03, 0.03, 0.03),
                    diffuse=colour, specular=(0.6, 0.6, 0.6), attenuation=(1.0, 0.5 / distance, 0.5 / distance ** 2))
              for (sx, sy), colour in zip(((-1, 1), (1, 1), (-1, -1), (1, -1)),
                                          ((1.0, 0.9, 0.8), (0.8, 0.9, 1.0), (0.9, 1.0, 0.8), (1.0, 0.8, 0.9)))]
    scene = Scene(camera=Camera.perspective(FOVY, near=0.5 * distance, far=1.5 * distance, eye=(0, 0, distance)),
                  lights=lights, background=(0.05, 0.05, 0.05))
    rng = np.random.default_rng(4)
    for i in range(columns * rows):
        row, column = divmod(i, columns)
        colour = rng.uniform(0.2, 1.0, 3)
        material = Material(ambient=colour, diffuse=colour, specular=(0.5, 0.5, 0.5), shininess=float(rng.uniform(8, 64)),
                            shading=("flat", "gouraud", "phong")[i % 3], model=("blinn-phong", "phong")[(i // 3) % 2])
        place = _translate((column + 0.5) * spacing - half_x, (row + 0.5) * spacing - half_y, rng.uniform(-1.0, 1.0))
        scene.add(meshes[i % len(meshes)], material,
                  place @ _rotate(1, rng.uniform(0, 360)) @ _rotate(0, rng.uniform(0, 360)) @ _scale(0.9, 0.9, 0.9))
    return scene, width, height


def overdraw(small=False):
    """Layers facing the camera, each covering about 85% x 85% of the frame, drawn farthest first.

    Drawn back to front every layer passes the depth test, so a renderer that shades each fragment it
    draws shades every pixel of the middle of the frame once per layer.
    """
    layers, (width, height) = (4, (160, 90)) if small else (20, (1280, 720))
    eye = 4.0
    gap = 0.25
    scene = Scene(camera=Camera.perspective(FOVY, near=1.0, far=eye + layers * gap + 1.0, eye=(0, 0, eye)),
                  lights=[Light(position=(0.3, 0.5, 1.0, 0.0), ambient=(0.1, 0.1, 0.1), diffuse=(0.6, 0.6, 0.6),
                                specular=(0.3, 0.3, 0.3)),
                          Light(position=(0.0, 0.0, 2.0, 1.0), diffuse=(0.6, 0.6, 0.6), specular=(0.6, 0.6, 0.6),
                                attenuation=(1.0, 0.1, 0.02))],
                  background=(0.0, 0.0, 0.0))
    # a 1 x 1 square grid in the xy-plane facing +z (the plane primitive lies in xz facing +y)
    square = primitives.plane(size=(1.0, 1.0), divisions=(4, 4))
    facing_camera = _rotate(0, 90.0)
    half_y = math.tan(math.radians(FOVY) / 2.0)
    half_x = half_y * width / height
    for i in reversed(range(layers)):
        distance = eye + i * gap
        hue = 2.0 * math.pi * i / layers
        colour = 0.55 + 0.4 * np.array([math.cos(hue), math.cos(hue + 2.1), math.cos(hue + 4.2)])
        shift = 0.15 * distance
        place = _translate(shift * half_x * math.cos(3 * hue), shift * half_y * math.sin(3 * hue), -i * gap)
        scene.add(square, Material(ambient=colour, diffuse=colour, specular=(0.4, 0.4, 0.4), shininess=16.0),
                  place @ _scale(1.7 * half_x * distance, 1.7 * half_y * distance, 1.0) @ facing_camera)
    return scene, width, height


def texture_image():
    """A (192, 256, 3) uint8 test card: squares of 32 texels in eight hues, each with a darker 2-texel rim.

    Non-power-of-two in height (192 = 3 x 64: its mipmap reaches a 3 x 4 level, then an odd 1 x 2), coloured
    so that the channels differ, and with edges at every scale of the mipmap.
    """
    y, x = np.mgrid[0:192, 0:256]
    hue = 2.0 * math.pi * ((x // 32 + 3 * (y // 32)) % 8) / 8.0
    colour = 0.55 + 0.4 * np.stack([np.cos(hue), np.cos(hue + 2.1), np.cos(hue + 4.2)], axis=-1)
    rim = ((x % 32) < 2) | ((y % 32) < 2)
    colour = np.where(rim[..., None], 0.35 * colour, colour)
    return np.round(255.0 * colour).astype(np.uint8)


def textured_sphere(rings, segments, colors=False):
    """A unit sphere with texture coordinates (u = longitude / 360 degrees, v = 0 at the south pole), its seam
    and poles split so each vertex has one uv; with colors=True, vertex colours that vary over it."""
    theta = np.linspace(0.0, math.pi, rings + 1)
    phi = np.linspace(0.0, 2.0 * math.pi, segments + 1)
    t, p = np.meshgrid(theta, phi, indexing="ij")
    positions = np.stack([np.sin(t) * np.cos(p), np.cos(t), -np.sin(t) * np.sin(p)], axis=-1).reshape(-1, 3)
    uv = np.stack([p / (2.0 * math.pi), 1.0 - t / math.pi], axis=-1).reshape(-1, 2)
    i = np.arange(rings)[:, None] * (segments + 1) + np.arange(segments)[None, :]
    a, b, c, d = i, i + 1, i + segments + 1, i + segments + 2
    # no triangle of zero area at the poles: a and b of the first row are the north pole, c and d of the last
    # the south pole
    faces = np.concatenate([np.stack([a, c, d], -1)[:-1].reshape(-1, 3), np.stack([a, d, b], -1)[1:].reshape(-1, 3)])
    corners = positions[faces]
    inward = np.einsum("ij,ij->i", np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]),
                       corners.sum(axis=1)) < 0
    faces[inward] = faces[inward][:, ::-1]
    colours = 0.55 + 0.45 * (0.5 + 0.5 * positions[:, [1, 2, 0]]) if colors else None
    return Mesh(positions, faces, positions, uv=uv, colors=colours)


# checker's ground lies in y = 0 with uv = GROUND_UV * (x, z): the card repeats every 2 units
GROUND_UV = np.array([0.5, -0.5])


def checker(small=False):
    """A textured ground plane seen from 1.5 units above it, to the horizon: the texture minified ever more."""
    width, height = (160, 90) if small else (1280, 720)
    # x in [-40, 40], z in [-200, 5]
    grid = primitives.plane(size=(80.0, 205.0), divisions=(8, 40))
    positions = grid.positions + (0.0, 0.0, -97.5)
    ground = Mesh(positions, grid.faces, grid.normals, uv=positions[:, [0, 2]] * GROUND_UV)
    lights = [Light(position=(0.0, 1.0, 0.3, 0.0), ambient=(0.35, 0.35, 0.35), diffuse=(0.6, 0.6, 0.6),
                    specular=(0.3, 0.3, 0.3)),
              Light(position=(0.0, 3.0, -2.0, 1.0), diffuse=(0.5, 0.5, 0.4), specular=(0.6, 0.6, 0.5),
                    attenuation=(1.0, 0.0, 0.1))]
    scene = Scene(camera=Camera.perspective(40.0, near=0.2, far=300.0, eye=(0.0, 1.5, 4.0), target=(0.0, 0.2, -20.0)),
                  lights=lights, background=(0.75, 0.85, 1.0))
    scene.add(ground, Material(ambient=(1.0, 1.0, 1.0), diffuse=(1.0, 1.0, 1.0), specular=(0.5, 0.5, 0.5),
                               shininess=30.0, diffuse_texture=Texture(texture_image(), filter="trilinear")))
    return scene, width, height


def textured(small=False):
    """A 4 x 4 grid of textured and vertex-coloured spheres: a row per lit or unlit kernel (phong, gouraud,
    flat, unlit), a column per filter (nearest, bilinear, trilinear) and one of vertex colours alone.

    The wrap mode cycles along the diagonals, so every filter meets every wrap; the uv is scaled about the
    texture's centre (u by 3, v by 2), so clamp and mirror show beyond [0, 1].
    """
    width, height = (160, 90) if small else (1280, 720)
    rings, segments = (6, 12) if small else (24, 48)
    plain, coloured = textured_sphere(rings, segments), textured_sphere(rings, segments, colors=True)
    scale = np.array([3.0, 2.0])
    card = texture_image()
    textures = {(f, w): Texture(card, filter=f, wrap=w) for f in ("nearest", "bilinear", "trilinear")
                for w in ("repeat", "clamp", "mirror")}
    lights = [Light(position=(-0.4, 0.6, 1.0, 0.0), ambient=(0.25, 0.25, 0.25), diffuse=(0.75, 0.75, 0.75),
                    specular=(0.6, 0.6, 0.6)),
              Light(position=(3.0, 2.0, 2.0, 1.0), diffuse=(0.4, 0.35, 0.3), specular=(0.5, 0.5, 0.5),
                    attenuation=(1.0, 0.05, 0.01))]
    scene = Scene(camera=Camera.perspective(FOVY, near=5.0, far=20.0, eye=(0.0, 0.0, 11.0)), lights=lights,
                  background=(0.12, 0.12, 0.14))
    for row, shading in enumerate(("phong", "gouraud", "flat", "unlit")):
        for column, filter_name in enumerate(("nearest", "bilinear", "trilinear", None)):
            mesh = coloured if filter_name is None or (row + column) % 2 == 0 else plain
            if filter_name is not None:
                mesh = Mesh(mesh.positions, mesh.faces, mesh.normals, uv=(mesh.uv - 0.5) * scale + 0.5,
                            colors=mesh.colors)
            wrap = ("repeat", "clamp", "mirror")[(row + column) % 3]
            texture = None if filter_name is None else textures[filter_name, wrap]
            material = Material(ambient=(0.9, 0.9, 0.9), diffuse=(0.9, 0.9, 0.9), specular=(0.4, 0.4, 0.4),
                                shininess=24.0, shading=shading, diffuse_texture=texture)
            place = _translate(2.3 * (column - 1.5), 2.3 * (1.5 - row), 0.0)
            scene.add(mesh, material, place @ _rotate(1, 35.0 * column - 50.0) @ _rotate(0, 20.0 * row - 30.0))
    return scene, width, height


def shadows(small=False):
    """The gallery's shadow scene; small: 192x120 with 256-texel maps."""
    scene, _, _ = load_scene(GALLERY / "shadows.toml")
    if small:
        for light in scene.lights:
            light.shadow_resolution = 256
    return (scene, 192, 120) if small else (scene, 1280, 720)


def copy(scene, shadows=True):
    """A copy of `scene` with lights of its own, which cast no shadows unless `shadows` (and theirs do)."""
    copy = Scene(camera=scene.camera, background=scene.background,
                 lights=[Light(position=light.position, ambient=light.ambient, diffuse=light.diffuse,
                               specular=light.specular, attenuation=light.attenuation, space=light.space,
                               shadows=shadows and light.shadows, shadow_resolution=light.shadow_resolution,
                               shadow_softness=light.shadow_softness)
                         for light in scene.lights])
    for o in scene.objects:
        copy.add(o.mesh, o.material, o.transform)
    return copy


SCENES = {"sphere": sphere, "dense": dense, "many": many, "overdraw": overdraw, "sphere_4k": sphere_4k,
          "sphere_4x": sphere, "sphere_srgb": sphere, "checker": checker, "textured": textured,
          "textured_srgb": textured, "shadows": shadows}
# the five scenes of the speed table in docs/performance.md (the thread sweep's)
STANDARD = ("sphere", "dense", "many", "overdraw", "sphere_4k")
OPTIONS = {"sphere_4x": {"samples": 4}, "sphere_srgb": {"color_space": "srgb"},
           "textured_srgb": {"samples": 4, "color_space": "srgb"}}


def options(name):
    """The Renderer keyword arguments scene `name` is drawn with besides its size (samples, color_space)."""
    return dict(OPTIONS.get(name, {}))


def triangle_sweep(count, width=1280, height=720):
    """The sphere scene with a UV sphere of about `count` triangles: rings r, segments 2r, 4 r (r - 1) faces."""
    rings = max(2, round((1.0 + math.sqrt(1.0 + count)) / 2.0))
    return _sphere_scene(primitives.uv_sphere(rings, 2 * rings), width, height)


def resolution_sweep(width, height):
    """The sphere scene (icosphere, 5 subdivisions) at width x height."""
    return _sphere_scene(primitives.icosphere(5), width, height)
