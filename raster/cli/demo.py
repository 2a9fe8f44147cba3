"""The demo image: the lecture's four ShadedSphere variants side by side (`raster demo`)."""

import numpy as np

from ..model.camera import Camera
from ..model.light import Light
from ..model.material import Material
from ..model.primitives import tetra_sphere
from ..renderer import Renderer
from ..model.scene import Scene


def shaded_spheres(size=256):
    """The lecture's four ShadedSphere variants side by side, as one (size, 4 size, 3) uint8 image.

    1: true normals, Gouraud; 2: true normals, Phong; 3: face normals, Gouraud; 4: face normals, Phong.
    """
    camera = Camera.orthographic(-3, 3, -3, 3, -10, 10, eye=(0, 0, 1.5), target=(0, 0, 0), up=(0, 1, 0))
    light = Light(position=(1, 1, 1, 0), ambient=(0.2, 0.2, 0.2), diffuse=(1, 1, 1), specular=(1, 1, 1),
                  space="camera")
    renderer = Renderer(size, size)
    panels = []
    for normals, shading in (("true", "gouraud"), ("true", "phong"), ("face", "gouraud"), ("face", "phong")):
        scene = Scene(camera=camera, lights=[light], background=(1, 1, 1))
        scene.add(tetra_sphere(3, normals=normals),
                  Material(ambient=(1, 0, 1), diffuse=(1, 0.8, 0), specular=(1, 1, 1), shininess=20, shading=shading))
        panels.append(renderer.render(scene).color)
    return np.concatenate(panels, axis=1)
