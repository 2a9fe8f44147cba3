"""Test assets written byte by byte from their formats' specifications, independently of trimesh's exporters.

Each writer puts what the tests then expect the loader to find: the glTF writer
follows glTF 2.0 (uv with v = 0 at the image's TOP row, node transforms T * R * S
or a column-major matrix), OBJ/MTL and PLY their text formats.
"""

import io
import json
import struct

import imageio.v3 as iio
import numpy as np

# A 4 x 4 RGB image, row 0 at the top: red over green on the left, blue over white on the right,
# so that an upside-down or mirrored texture cannot pass for the right one.
QUADRANTS = np.zeros((4, 4, 3), dtype=np.uint8)
QUADRANTS[:2, :2] = (255, 0, 0)
QUADRANTS[2:, :2] = (0, 255, 0)
QUADRANTS[:2, 2:] = (0, 0, 255)
QUADRANTS[2:, 2:] = (255, 255, 255)

UNIT_QUAD = np.array([(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)], dtype=np.float64)
QUAD_FACES = np.array([(0, 1, 2), (0, 2, 3)])
BOX = np.array([(x, y, z) for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)], dtype=np.float64)
BOX_FACES = np.array([(0, 1, 3), (0, 3, 2), (4, 6, 7), (4, 7, 5), (0, 4, 5), (0, 5, 1),
                      (2, 3, 7), (2, 7, 6), (0, 2, 6), (0, 6, 4), (1, 5, 7), (1, 7, 3)])
TETRA = np.array([(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)], dtype=np.float64)
TETRA_FACES = np.array([(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)])


def png_bytes(image):
    return iio.imwrite("<bytes>", image, extension=".png")


# ---- glTF 2.0 binary (GLB) ----

def write_glb(path, meshes, nodes, roots, materials=(), images=(), samplers=None, extra=None):
    """A GLB file. meshes: dicts of positions, indices, and optional uv (TEXCOORD_0), uv1 (TEXCOORD_1), colors,
    normals, material.

    colors of dtype uint8 are written as normalized UNSIGNED_BYTE, others as FLOAT. Each image
    (PNG bytes) becomes one texture, numbered as images are. `extra` entries update the JSON.
    """
    blob = io.BytesIO()
    views, accessors = [], []

    def add(array, kind, component, target=None, normalized=False, bounds=False):
        data = np.ascontiguousarray(array).tobytes()
        while blob.tell() % 4:
            blob.write(b"\0")
        view = {"buffer": 0, "byteOffset": blob.tell(), "byteLength": len(data)}
        if target:
            view["target"] = target
        blob.write(data)
        views.append(view)
        accessor = {"bufferView": len(views) - 1, "componentType": component, "count": len(array), "type": kind}
        if normalized:
            accessor["normalized"] = True
        if bounds:
            accessor["min"] = np.asarray(array).min(axis=0).tolist()
            accessor["max"] = np.asarray(array).max(axis=0).tolist()
        accessors.append(accessor)
        return len(accessors) - 1

    json_meshes = []
    for mesh in meshes:
        attributes = {"POSITION": add(np.asarray(mesh["positions"], np.float32), "VEC3", 5126, 34962, bounds=True)}
        if mesh.get("normals") is not None:
            attributes["NORMAL"] = add(np.asarray(mesh["normals"], np.float32), "VEC3", 5126, 34962)
        if mesh.get("uv") is not None:
            attributes["TEXCOORD_0"] = add(np.asarray(mesh["uv"], np.float32), "VEC2", 5126, 34962)
        if mesh.get("uv1") is not None:  # a second set
            attributes["TEXCOORD_1"] = add(np.asarray(mesh["uv1"], np.float32), "VEC2", 5126, 34962)
        if mesh.get("colors") is not None:
            colors = np.asarray(mesh["colors"])
            kind = "VEC4" if colors.shape[1] == 4 else "VEC3"
            if colors.dtype == np.uint8:
                attributes["COLOR_0"] = add(colors, kind, 5121, 34962, normalized=True)
            else:
                attributes["COLOR_0"] = add(colors.astype(np.float32), kind, 5126, 34962)
        primitive = {"attributes": attributes,
                     "indices": add(np.asarray(mesh["indices"], np.uint32).reshape(-1), "SCALAR", 5125, 34963)}
        if mesh.get("material") is not None:
            primitive["material"] = mesh["material"]
        json_meshes.append({"name": mesh.get("name", f"mesh{len(json_meshes)}"), "primitives": [primitive]})
    json_images = []
    for image in images:
        while blob.tell() % 4:
            blob.write(b"\0")
        views.append({"buffer": 0, "byteOffset": blob.tell(), "byteLength": len(image)})
        blob.write(image)
        json_images.append({"bufferView": len(views) - 1, "mimeType": "image/png"})
    while blob.tell() % 4:
        blob.write(b"\0")
    document = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": list(roots)}], "nodes": list(nodes),
                "meshes": json_meshes, "accessors": accessors, "bufferViews": views,
                "buffers": [{"byteLength": blob.tell()}]}
    if materials:
        document["materials"] = list(materials)
    if images:
        document["images"] = json_images
        document["textures"] = [{"source": i, **({"sampler": 0} if samplers else {})} for i in range(len(images))]
    if samplers:
        document["samplers"] = samplers
    document.update(extra or {})
    text = json.dumps(document).encode()
    text += b" " * (-len(text) % 4)
    binary = blob.getvalue()
    with open(path, "wb") as file:
        file.write(struct.pack("<4sII", b"glTF", 2, 12 + 8 + len(text) + 8 + len(binary)))
        file.write(struct.pack("<I4s", len(text), b"JSON") + text)
        file.write(struct.pack("<I4s", len(binary), b"BIN\0") + binary)


def quaternion_y(degrees):
    """glTF's (x, y, z, w) unit quaternion for a rotation about +y."""
    half = np.radians(degrees) / 2
    return [0.0, float(np.sin(half)), 0.0, float(np.cos(half))]


# The three-mesh GLB of the loading tests: where each part must land, written out by hand.
ROTATE_Y_90 = np.array([[0.0, 0.0, 1.0, 0.0], [0.0, 1.0, 0.0, 0.0], [-1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]])
GROUP = ROTATE_Y_90.copy()
GROUP[:3, 3] = (0.0, 1.0, 0.0)  # translation (0, 1, 0) after the rotation: T * R
TILE = np.eye(4)
TILE[:3, 3] = (2.0, 0.0, 0.0)
COLORED = GROUP @ np.diag([2.0, 2.0, 2.0, 1.0])
BOX_LOCAL = np.diag([0.5, 0.5, 0.5, 1.0])
BOX_LOCAL[:3, 3] = (0.0, 0.0, -3.0)
BOXED = GROUP @ BOX_LOCAL
# glTF uv: v = 0 at the image's top. The quad's corner (0, 1, 0) is the image's top-left texel.
TILE_UV = np.array([(0.0, 1.0), (1.0, 1.0), (1.0, 0.0), (0.0, 0.0)])
TETRA_COLORS = np.array([(255, 0, 0, 255), (0, 255, 0, 255), (0, 0, 255, 255), (255, 255, 0, 128)], dtype=np.uint8)
MATERIALS = [
    {"name": "tile", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}, "metallicFactor": 0.0,
                                              "roughnessFactor": 0.5}},
    {"name": "tinted", "pbrMetallicRoughness": {"baseColorFactor": [0.6, 0.6, 0.6, 1.0], "metallicFactor": 0.0}},
    {"name": "steel", "pbrMetallicRoughness": {"baseColorFactor": [0.2, 0.4, 0.6, 1.0], "metallicFactor": 1.0,
                                               "roughnessFactor": 0.5}, "doubleSided": True},
]


def write_three_meshes_glb(path):
    """A textured quad (node "tile"), a tetrahedron with COLOR_0 ("colored") and a box ("box")
    under a rotated and translated parent node ("group")."""
    meshes = [dict(name="quad", positions=UNIT_QUAD, indices=QUAD_FACES, uv=TILE_UV, material=0),
              dict(name="tetra", positions=TETRA, indices=TETRA_FACES, colors=TETRA_COLORS, material=1),
              dict(name="cube", positions=BOX, indices=BOX_FACES, material=2)]
    nodes = [{"name": "tile", "mesh": 0, "translation": [2.0, 0.0, 0.0]},
             {"name": "group", "rotation": quaternion_y(90.0), "translation": [0.0, 1.0, 0.0],
              "children": [2, 3]},
             {"name": "colored", "mesh": 1, "scale": [2.0, 2.0, 2.0]},
             {"name": "box", "mesh": 2, "matrix": BOX_LOCAL.T.reshape(-1).tolist()}]  # column-major
    write_glb(path, meshes, nodes, [0, 1], MATERIALS, [png_bytes(QUADRANTS)])


# ---- OBJ / MTL ----

OBJ_TWO_MATERIALS = """# two materials, one textured (written by tests/assets.py)
mtllib two.mtl
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 2 0 0
v 3 0 0
v 2 1 0
vt 0 0
vt 1 0
vt 1 1
vt 0 1
usemtl painted
f 1/1 2/2 3/3
f 1/1 3/3 4/4
usemtl plain
f 5 6 7
"""
MTL_TWO_MATERIALS = """newmtl painted
Ka 0.1 0.1 0.1
Kd 0.9 0.8 0.7
Ks 0.25 0.25 0.25
Ns 64
d 1
map_Kd quadrants.png
newmtl plain
Kd 0.3 0.6 0.1
"""


def write_two_material_obj(folder):
    """two.obj + two.mtl + quadrants.png in `folder`; returns the OBJ's path."""
    (folder / "two.mtl").write_text(MTL_TWO_MATERIALS)
    (folder / "quadrants.png").write_bytes(png_bytes(QUADRANTS))
    path = folder / "two.obj"
    path.write_text(OBJ_TWO_MATERIALS)
    return path


# ---- PLY ----

def write_colored_ply(path, positions=TETRA, faces=TETRA_FACES, colors=TETRA_COLORS):
    """An ASCII PLY with RGBA vertex colours (uchar)."""
    lines = ["ply", "format ascii 1.0", f"element vertex {len(positions)}", "property float x", "property float y",
             "property float z", "property uchar red", "property uchar green", "property uchar blue",
             "property uchar alpha", f"element face {len(faces)}", "property list uchar int vertex_indices",
             "end_header"]
    lines += [f"{x:g} {y:g} {z:g} {r} {g} {b} {a}" for (x, y, z), (r, g, b, a) in zip(positions, colors)]
    lines += [f"3 {a} {b} {c}" for a, b, c in faces]
    path.write_text("\n".join(lines) + "\n")
    return path


def write_face_colored_ply(path, positions=TETRA, faces=TETRA_FACES, colors=TETRA_COLORS):
    """An ASCII PLY with one RGBA colour per face."""
    lines = ["ply", "format ascii 1.0", f"element vertex {len(positions)}", "property float x", "property float y",
             "property float z", f"element face {len(faces)}", "property list uchar int vertex_indices",
             "property uchar red", "property uchar green", "property uchar blue", "property uchar alpha",
             "end_header"]
    lines += [f"{x:g} {y:g} {z:g}" for x, y, z in positions]
    lines += [f"3 {a} {b} {c} {r} {g} {bl} {al}" for (a, b, c), (r, g, bl, al) in zip(faces, colors)]
    path.write_text("\n".join(lines) + "\n")
    return path
