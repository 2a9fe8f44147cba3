"""docs/gltf_NAME.png: a glTF file drawn by raster (left) and by pyrender (right), run by hand.

    python docs/gltf_picture.py CesiumMilkTruck.glb    # writes docs/gltf_CesiumMilkTruck.png

Both draw the file as `raster render FILE` frames and lights it: raster's own mesh-file camera (Camera.framing,
a three-quarter view), its key light (world space) and camera-space fill light, each given to pyrender as a
DirectionalLight of intensity pi I_d (pyrender's Lambert term divides by pi, raster's contract multiplies the
BRDF by pi), the lights' ambient as pyrender's ambient light, 512 x 512, sRGB out (pyrender encodes with
gamma 2.2, raster with the sRGB curve). pyrender draws the normal map, which raster does not yet; neither
has image-based lighting. Needs the peers extra (pyrender on Mesa's EGL llvmpipe: docs/performance.md).
Prints the mean and median absolute difference (8-bit levels) over the pixels either draws.
"""

import math
import os
import sys

import numpy as np
from PIL import Image

SIZE = 512


def raster_image(path):
    import raster
    from raster.cli.jobs import mesh_scene

    scene = mesh_scene(raster.load_asset(path), SIZE, SIZE)
    return scene, raster.Renderer(SIZE, SIZE, color_space="srgb").render(scene).color


def pyrender_image(path, scene):
    os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
    import pyrender
    import trimesh

    world = pyrender.Scene.from_trimesh_scene(trimesh.load(path), ambient_light=np.zeros(3))
    camera = scene.camera
    world_from_camera = np.linalg.inv(camera.view_from_world)
    world.add(pyrender.PerspectiveCamera(yfov=math.radians(camera.params["fovy"]), znear=camera.near, zfar=camera.far,
                                         aspectRatio=1.0), pose=world_from_camera)
    ambient = np.zeros(3)
    for light in scene.lights:
        direction = np.array(light.position[:3], dtype=np.float64)
        if light.space == "camera":
            direction = world_from_camera[:3, :3] @ direction
        direction /= np.linalg.norm(direction)
        # a DirectionalLight shines down its pose's -z: the pose's z axis points toward the light
        z = direction
        x = np.cross([0.0, 1.0, 0.0] if abs(z[1]) < 0.99 else [1.0, 0.0, 0.0], z)
        x /= np.linalg.norm(x)
        pose = np.eye(4)
        pose[:3, :3] = np.column_stack([x, np.cross(z, x), z])
        diffuse = np.asarray(light.diffuse, dtype=np.float64)
        world.add(pyrender.DirectionalLight(color=diffuse / diffuse.max(), intensity=math.pi * diffuse.max()),
                  pose=pose)
        ambient += np.asarray(light.ambient, dtype=np.float64)
    world.ambient_light = ambient
    world.bg_color = np.append(scene.background, 1.0)
    renderer = pyrender.OffscreenRenderer(SIZE, SIZE)
    colour, _ = renderer.render(world)
    renderer.delete()
    return colour[..., :3]


def main(path):
    scene, ours = raster_image(path)
    theirs = pyrender_image(path, scene)
    picture = np.concatenate([ours, theirs], axis=1)
    name = os.path.splitext(os.path.basename(path))[0]
    target = os.path.join(os.path.dirname(os.path.abspath(__file__)), f"gltf_{name}.png")
    Image.fromarray(picture).save(target, optimize=True)
    background = np.all(ours == ours[0, 0], axis=2) & np.all(theirs == ours[0, 0], axis=2)
    apart = np.abs(ours.astype(int) - theirs.astype(int))[~background]
    print(f"{target}: {np.count_nonzero(~background)} pixels drawn; mean |raster - pyrender| {apart.mean():.2f}, "
          f"median {np.median(apart):.0f} levels")


if __name__ == "__main__":
    main(sys.argv[1])
