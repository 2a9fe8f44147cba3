"""The user's model of a scene: meshes (mesh.py) and the primitives that make them (primitives.py),
materials (material.py) and textures (texture.py), lights (light.py), cameras (camera.py), the scene that
holds them and packs them for the pipeline (scene.py), and assets read from files (asset.py).

Everything here is plain Python and NumPy: each class checks what it is given when it is given, so that
nothing reaches the compiled pipeline (raster.pipeline) unchecked.
"""
