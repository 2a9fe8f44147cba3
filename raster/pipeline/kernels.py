"""Kernels: the shading-kernel table and the reflection models, the one list of each.

A Material's `shading` names a row of KERNEL_TABLE, and an object with a
diffuse texture or vertex colours is drawn by the row's modulated variant; a
PBRMaterial is drawn by the "pbr" row, textured or not (its `material`);
the row's index is the kernel id packed per object (layout.Materials.kernel,
chosen by Scene.pack_frame). Each row says where the kernel's colour comes from:
  "vertex"  lit per vertex by the vertex stage (vertex.py), the colour interpolated per pixel
  "face"    lit once per face in effect, at its centroid with its geometric normal (lighting.py's
            light_batch lights the face's pixels, each at that point; shadows are looked up per pixel)
  "pixel"   lit per pixel by lighting.py's light_batch (pbr_batch for a PBRMaterial's kernel), at the
            point and normal the shading finds
  "none"    not lit: the colour the shading finds
A material's `model` names a row of REFLECTION_MODELS, whose index is the
model id lighting.py's light_terms branches on (layout.Materials.model).

Everything else derives its names from here: Material's choices, the
viewer's protocol, the GLSL peer of the benchmarks and the float64 reference
of the tests. A new kernel is a row below and its branch in shading.py
(`_pixel_colour` for a kernel coloured pixel by pixel, `_batch_colour` for
one lit or modulated in batches); a new reflection model a row and its
branch in lighting.py (`light_terms`).
"""

from typing import NamedTuple


class Kernel(NamedTuple):
    name: str        # Material.shading
    lit: str         # "vertex", "face", "pixel" or "none" (see the module docstring)
    modulated: bool  # the variant for a textured or vertex-coloured object: texel and vertex colour
    #                  multiply k_a and k_d (tests/reference.py states the contract)
    material: str = "Material"  # the class of the materials it draws: "Material" (the lecture's k_a, k_d,
    #                             k_s and a reflection model) or "PBRMaterial" (glTF's metallic-roughness BRDF,
    #                             its colour from factors, maps and vertex colours at each pixel)


KERNEL_TABLE = (
    Kernel("flat", "face", False),       # once per triangle in effect: its centroid and geometric normal
    Kernel("gouraud", "vertex", False),  # lit at the vertices, the colour interpolated
    Kernel("phong", "pixel", False),     # lit per pixel with the interpolated position and normal
    Kernel("unlit", "none", False),      # the diffuse colour k_d
    Kernel("normals", "none", False),    # the eye-space normal as 0.5 n + 0.5
    Kernel("depth", "none", False),      # the window depth as grey
    Kernel("flat", "face", True),        # T mean(C) AD + S at the centroid
    Kernel("gouraud", "vertex", True),   # T interp(C AD) + interp(S), AD and S lit at the vertices
    Kernel("phong", "pixel", True),      # T C AD + S at the pixel
    Kernel("unlit", "none", True),       # k_d C T
    Kernel("pbr", "pixel", False, "PBRMaterial"),  # glTF's BRDF per pixel (lighting.pbr_batch)
)
# Material.shading -> kernel id, and the modulated variant's id where there is one
KERNELS = {kernel.name: i for i, kernel in enumerate(KERNEL_TABLE) if not kernel.modulated}
MODULATED_KERNELS = {kernel.name: i for i, kernel in enumerate(KERNEL_TABLE) if kernel.modulated}
# Material.shading's choices: the kernels of the lecture's Material (a PBRMaterial's is always "pbr")
SHADINGS = tuple(kernel.name for kernel in KERNEL_TABLE if kernel.material == "Material" and not kernel.modulated)
PBR = KERNELS["pbr"]
FLAT, GOURAUD, PHONG, UNLIT, NORMALS, DEPTH = (KERNELS[name] for name in
                                               ("flat", "gouraud", "phong", "unlit", "normals", "depth"))
FLAT_MOD, GOURAUD_MOD, PHONG_MOD, UNLIT_MOD = (MODULATED_KERNELS[name] for name in
                                               ("flat", "gouraud", "phong", "unlit"))
VERTEX_LIT = tuple(i for i, kernel in enumerate(KERNEL_TABLE) if kernel.lit == "vertex")
PIXEL_LIT = tuple(i for i, kernel in enumerate(KERNEL_TABLE) if kernel.lit in ("face", "pixel"))
MODULATED = tuple(MODULATED_KERNELS.values())
# Each kernel's properties by id, for compiled code (a global tuple indexed by the kernel id): the one
# place its row is read, so that the shading branches on what a kernel is rather than on which it is
IS_MODULATED = tuple(kernel.modulated for kernel in KERNEL_TABLE)
IS_VERTEX_LIT = tuple(kernel.lit == "vertex" for kernel in KERNEL_TABLE)
IS_FACE_LIT = tuple(kernel.lit == "face" for kernel in KERNEL_TABLE)
IS_PIXEL_LIT = tuple(kernel.lit in ("face", "pixel") for kernel in KERNEL_TABLE)
IS_PBR = tuple(kernel.material == "PBRMaterial" for kernel in KERNEL_TABLE)


class ReflectionModel(NamedTuple):
    name: str         # Material.model
    description: str  # its specular term s (the lighting contract, lighting.py)


REFLECTION_MODELS = (
    ReflectionModel("blinn-phong", "s = max(n.h, 0)^shininess, h = normalize(l + v)"),
    ReflectionModel("phong", "s = max(r.v, 0)^shininess, r = 2 (l.n) n - l"),
)
# Material.model -> model id
MODELS = {model.name: i for i, model in enumerate(REFLECTION_MODELS)}
BLINN_PHONG_MODEL, PHONG_MODEL = (MODELS[name] for name in ("blinn-phong", "phong"))
