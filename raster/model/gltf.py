"""glTF / GLB files checked before trimesh parses them: what they may make it allocate, and what they lose.

`check(where, path, data, limit, notes)` takes a .gltf or .glb file's bytes (`path` None for an archive's
member: its lost textures are then not looked for) and raises MeshFileError (`where` first in the message)
for:
  buffers      a byteLength longer than the GLB's BIN chunk (the embedded buffer) or than `limit`
  bufferViews  a view that is not inside its buffer (byteOffset + byteLength <= the buffer's byteLength)
  accessors    a count, componentType or type that is not glTF's; an accessor that reads past its view
               (byteOffset + stride x (count - 1) + element size > the view's byteLength); a bufferless
               or sparse accessor (trimesh fills it with zeros: count x element bytes) larger than
               `limit`; accessors decoding to more than `limit` bytes in all. Each is bounded before
               trimesh allocates a byte for it: a 592-byte GLB may declare a 99M-vertex accessor.
  nodes        a child that is not a node; a graph that is not a forest (check_forest)
  extensions   one listed in extensionsRequired that raster does not implement (IMPLEMENTED_EXTENSIONS):
               the file cannot be drawn as its author meant without it (Draco-compressed geometry, say)
and appends to `notes` what raster does not draw as the file has it: scenes beyond the first, animations,
skins, cameras, extensions, a sampler wrapping s and t differently, morph targets, sparse values (trimesh leaves them zero),
and each texture of a material trimesh will not read, and why: a texture or image index that does not exist,
a KTX2 image or one given only by an extension, a uri that is missing, outside the file's folder or not
a regular file (raster.io.references' rule, the loader's), bytes that are not an image Pillow opens.

A file whose JSON cannot be parsed is left to trimesh, which says why.

`tag_materials(data, header)` names each material by its index while trimesh reads the file, and
`gltf_material(material)` gives a material trimesh read back its original name and the JSON object the
file wrote for it: trimesh keeps neither occlusionTexture.strength nor the material extensions.

`select_texture_sets(data, header, notes)` rewrites a file's JSON so that trimesh, which reads TEXCOORD_0
alone, reads the set each material's baseColorTexture names.
"""

import base64
import binascii
import copy
import math
import os

import numpy as np

from ..errors import MeshFileError
from ..io import references
from ..io.inputs import InputError, read_input
from .texture import unreadable

COMPONENT_BYTES = {5120: 1, 5121: 1, 5122: 2, 5123: 2, 5125: 4, 5126: 4}
TYPE_COMPONENTS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
SPARSE_INDEX_TYPES = (5121, 5123, 5125)
REPEAT = 10497
# glTF's sampler constants as raster.Texture's wrap and filter (a Texture has one of each, for both axes
# and for both minification and magnification: wrapS and minFilter decide, magFilter without a minFilter)
WRAPS = {REPEAT: "repeat", 33071: "clamp", 33648: "mirror"}
FILTERS = {9728: "nearest", 9729: "bilinear", 9984: "trilinear", 9985: "trilinear", 9986: "trilinear",
           9987: "trilinear"}
# glTF extensions raster draws as the specification says (material.py reads them, from what
# tag_materials keeps); a file requiring any other is refused, one using any other is told it is ignored
IMPLEMENTED_EXTENSIONS = frozenset({"KHR_materials_emissive_strength", "KHR_materials_unlit", "KHR_texture_transform"})
# The name tag_materials gives material i while trimesh reads the file (a name no file's material needs)
MATERIAL_TAG = "\x00raster-material-"
# A glTF material's texture slots, in the order texture_set prefers them: (where it is, its name)
MAP_SLOTS = (("pbrMetallicRoughness", "baseColorTexture"), ("pbrMetallicRoughness", "metallicRoughnessTexture"),
             (None, "occlusionTexture"), (None, "emissiveTexture"), (None, "normalTexture"))


def _integer(value):
    return isinstance(value, int) and not isinstance(value, bool)


def _list(header, key):
    value = header.get(key, [])
    return value if isinstance(value, list) else []


def check(where, path, data, limit, notes):
    """Check a glTF / GLB file's bytes (see the module docstring); returns its JSON header (a dict), or None
    when that cannot be read."""
    parsed = references.gltf_header(data)
    if parsed is None:
        return None
    header, binary = parsed
    missing = [name for name in _list(header, "extensionsRequired") if name not in IMPLEMENTED_EXTENSIONS]
    if missing:
        names = ", ".join(str(name) for name in dict.fromkeys(missing))
        raise MeshFileError(f"{where}: the file requires the glTF extension{'s' if len(missing) > 1 else ''} "
                            f"{names}, which raster does not implement (it cannot be drawn without "
                            f"{'them' if len(missing) > 1 else 'it'}); implemented: "
                            f"{', '.join(sorted(IMPLEMENTED_EXTENSIONS)) or 'none'}")
    sizes = _check_buffers(where, header, binary, limit)
    views = _check_views(where, header, sizes)
    _check_accessors(where, header, views, limit, notes)
    nodes = header.get("nodes", [])
    if isinstance(nodes, list):
        edges = []
        for i, node in enumerate(nodes):
            children = node.get("children", []) if isinstance(node, dict) else []
            for child in children if isinstance(children, list) else []:
                if not (_integer(child) and 0 <= child < len(nodes)):
                    raise MeshFileError(f"{where}: node {i} lists child {child!r}, but the file has "
                                        f"{len(nodes)} nodes")
                edges.append((i, child))
        check_forest(where, edges, "glTF nodes")
    _note_dropped(header, notes)
    if path is not None:  # None: an archive's member, whose references are in the archive, not beside it
        _note_lost_textures(path, header, binary, limit, notes)
    return header


def _check_buffers(where, header, binary, limit):
    """{buffer index: declared byteLength} of the buffers whose length is an integer, each within its bound."""
    sizes = {}
    for i, buffer in enumerate(_list(header, "buffers")):
        size = buffer.get("byteLength") if isinstance(buffer, dict) else None
        if not _integer(size):
            continue  # trimesh reports a malformed buffer
        embedded = binary is not None and i == 0 and "uri" not in buffer
        bound, what = (len(binary), "the file's BIN chunk holds") if embedded else (limit, "a buffer may have here")
        if not 0 <= size <= bound:
            raise MeshFileError(f"{where}: buffers[{i}].byteLength must be at most {bound:,} ({what}); "
                                f"got {size:,}")
        sizes[i] = size
    return sizes


def _check_views(where, header, sizes):
    """{view index: (byteLength, byteStride or None)} of the buffer views, each inside its buffer."""
    views = {}
    for i, view in enumerate(_list(header, "bufferViews")):
        if not isinstance(view, dict):
            raise MeshFileError(f"{where}: bufferViews[{i}] must be an object; got {view!r:.40}")
        buffer, length, offset = view.get("buffer"), view.get("byteLength"), view.get("byteOffset", 0)
        if not (_integer(buffer) and buffer in sizes):
            raise MeshFileError(f"{where}: bufferViews[{i}].buffer must be the index of a buffer with a byteLength "
                                f"(the file has {len(_list(header, 'buffers'))}); got {buffer!r:.40}")
        if not (_integer(length) and length >= 1 and _integer(offset) and offset >= 0):
            raise MeshFileError(f"{where}: bufferViews[{i}] needs a byteLength >= 1 and a byteOffset >= 0; got "
                                f"{length!r:.40} and {offset!r:.40}")
        if offset + length > sizes[buffer]:
            raise MeshFileError(f"{where}: bufferViews[{i}] spans bytes {offset:,} to {offset + length:,} of "
                                f"buffers[{buffer}], which has {sizes[buffer]:,}")
        stride = view.get("byteStride")
        if stride is not None and not (_integer(stride) and 4 <= stride <= 252):
            raise MeshFileError(f"{where}: bufferViews[{i}].byteStride must be 4 to 252 bytes; got {stride!r:.40}")
        views[i] = (length, stride)
    return views


def _check_accessors(where, header, views, limit, notes):
    """Bound each accessor by what it reads and what trimesh allocates for it (see the module docstring)."""
    total = 0
    for i, accessor in enumerate(_list(header, "accessors")):
        name = f"accessors[{i}]"
        if not isinstance(accessor, dict):
            raise MeshFileError(f"{where}: {name} must be an object; got {accessor!r:.40}")
        count, component, kind = accessor.get("count"), accessor.get("componentType"), accessor.get("type")
        if not (_integer(count) and count >= 0):
            raise MeshFileError(f"{where}: {name}.count must be an integer >= 0; got {count!r:.40}")
        if component not in COMPONENT_BYTES or isinstance(component, bool):
            raise MeshFileError(f"{where}: {name}.componentType must be one of "
                                f"{', '.join(map(str, COMPONENT_BYTES))}; got {component!r:.40}")
        if kind not in TYPE_COMPONENTS:
            raise MeshFileError(f"{where}: {name}.type must be one of {', '.join(TYPE_COMPONENTS)}; "
                                f"got {kind!r:.40}")
        element = COMPONENT_BYTES[component] * TYPE_COMPONENTS[kind]
        decoded = count * element
        if "bufferView" in accessor:
            view, offset = accessor["bufferView"], accessor.get("byteOffset", 0)
            if not (_integer(view) and view in views):
                raise MeshFileError(f"{where}: {name}.bufferView must be the index of a buffer view (the file has "
                                    f"{len(views)}); got {view!r:.40}")
            if not (_integer(offset) and offset >= 0):
                raise MeshFileError(f"{where}: {name}.byteOffset must be an integer >= 0; got {offset!r:.40}")
            length, stride = views[view]
            stride = stride or element
            reads = offset + stride * (count - 1) + element if count else 0
            if reads > length:
                raise MeshFileError(f"{where}: {name} reads {reads:,} bytes of bufferViews[{view}] ({count:,} "
                                    f"{kind} of {element} bytes, {stride} apart, from byte {offset:,}), which "
                                    f"holds {length:,}")
        elif decoded > limit:  # trimesh allocates count x element bytes of zeros for it
            raise MeshFileError(f"{where}: {name} has no bufferView and a count of {count:,} {kind}: "
                                f"{decoded:,} bytes of zeros to allocate; an accessor may decode to at most "
                                f"{limit:,} bytes here (the memory available to parse it)")
        if "sparse" in accessor:
            _check_sparse(where, name, accessor["sparse"], count, element, views)
            notes.append(f"sparse accessors (their values are not applied: {name} is drawn as its base values)")
        total += decoded
    if total > limit:
        raise MeshFileError(f"{where}: its accessors decode to {total:,} bytes in all; at most {limit:,} here "
                            f"(the memory available to parse them)")


def _check_sparse(where, name, sparse, count, element, views):
    """A sparse accessor's indices and values within its count and their views."""
    given = sparse.get("count") if isinstance(sparse, dict) else None
    if not (_integer(given) and 1 <= given <= count):
        raise MeshFileError(f"{where}: {name}.sparse.count must be 1 to the accessor's count {count:,}; "
                            f"got {given!r:.40}")
    for part, size in (("indices", None), ("values", element)):
        spec = sparse.get(part)
        if not isinstance(spec, dict):
            raise MeshFileError(f"{where}: {name}.sparse.{part} must be an object")
        if size is None:
            component = spec.get("componentType")
            if component not in SPARSE_INDEX_TYPES or isinstance(component, bool):
                raise MeshFileError(f"{where}: {name}.sparse.indices.componentType must be one of "
                                    f"{', '.join(map(str, SPARSE_INDEX_TYPES))}; got {component!r:.40}")
            size = COMPONENT_BYTES[component]
        view, offset = spec.get("bufferView"), spec.get("byteOffset", 0)
        if not (_integer(view) and view in views and _integer(offset) and offset >= 0):
            raise MeshFileError(f"{where}: {name}.sparse.{part} needs a bufferView of the file and a byteOffset "
                                f">= 0; got {view!r:.40} and {offset!r:.40}")
        if offset + given * size > views[view][0]:
            raise MeshFileError(f"{where}: {name}.sparse.{part} reads {offset + given * size:,} bytes of "
                                f"bufferViews[{view}], which holds {views[view][0]:,}")


def check_forest(where, edges, what):
    """Refuse a graph of (parent, child) edges that is not a forest: a node with two parents, or a cycle."""
    parent = {}
    for above, child in edges:
        if child in parent:
            raise MeshFileError(f"{where}: node {child} is a child of both node {parent[child]} and node {above}; "
                                f"{what} must form trees")
        parent[child] = above
    for start in parent:
        seen, node = [], start
        while node in parent and node not in seen:
            seen.append(node)
            node = parent[node]
        if node in seen:
            cycle = seen[seen.index(node):] + [node]
            raise MeshFileError(f"{where}: the node hierarchy has a cycle (node "
                                f"{' -> '.join(str(n) for n in reversed(cycle))}); {what} must form trees")


def _note_dropped(header, notes):
    scenes = header.get("scenes", [])
    if isinstance(scenes, list) and len(scenes) > 1:
        notes.append(f"{len(scenes)} scenes (only scene {header.get('scene', 0)} is loaded)")
    for key, what in (("animations", "animations (drawn in the rest pose)"), ("skins", "skins (drawn unskinned)"),
                      ("cameras", "cameras (dropped)")):
        if header.get(key):
            notes.append(what)
    optional = list(dict.fromkeys(str(name) for name in _list(header, "extensionsUsed")
                                  if name not in IMPLEMENTED_EXTENSIONS))
    if optional:
        notes.append(f"glTF extension{'s' if len(optional) > 1 else ''} {', '.join(optional)} (ignored)")
    for sampler in _list(header, "samplers"):
        if isinstance(sampler, dict) and WRAPS.get(sampler.get("wrapS"), "repeat") != WRAPS.get(sampler.get("wrapT"),
                                                                                              "repeat"):
            notes.append("a sampler wrapping s and t differently (sampled with its wrapS in both)")
            break
    for mesh in _list(header, "meshes"):
        for primitive in (mesh.get("primitives", []) if isinstance(mesh, dict) else []):
            if isinstance(primitive, dict) and primitive.get("targets"):
                notes.append("morph targets (dropped)")


def _note_lost_textures(path, header, binary, limit, notes):
    """Note each material's texture (any of MAP_SLOTS) that trimesh will not read, and why (see the module
    docstring)."""
    folder = os.path.dirname(path)
    buffers = {}

    def buffer_bytes(i):  # a buffer's bytes, read as the loader reads them, or a reason it has none
        if i not in buffers:
            items = _list(header, "buffers")
            item = items[i] if _integer(i) and 0 <= i < len(items) and isinstance(items[i], dict) else {}
            uri = item.get("uri")
            if uri is None:
                buffers[i] = binary if binary is not None and i == 0 else f"buffers[{i}] has no data"
            else:
                buffers[i] = _uri_bytes(folder, f"buffers[{i}]", uri, limit)
        return buffers[i]

    textures, images = _list(header, "textures"), _list(header, "images")
    for m, material in enumerate(_list(header, "materials")):
        if not isinstance(material, dict):
            continue
        for where, slot in MAP_SLOTS:
            holder = material.get(where) if where else material
            info = holder.get(slot) if isinstance(holder, dict) else None
            if not isinstance(info, dict):
                continue
            reason = _texture_reason(info.get("index"), textures, images, header, buffer_bytes, folder, limit)
            if reason:
                label = repr(material["name"]) if isinstance(material.get("name"), str) else str(m)
                lost = "drawn untextured" if slot == "baseColorTexture" else "dropped"
                notes.append(f"{slot} of material {label}: {reason} ({lost})")


def _texture_reason(index, textures, images, header, buffer_bytes, folder, limit):
    """Why trimesh will not read texture `index`'s image, or None when it will."""
    if not (_integer(index) and 0 <= index < len(textures) and isinstance(textures[index], dict)):
        return f"texture {index!r:.40} does not exist (the file has {len(textures)} textures)"
    texture = textures[index]
    source = texture.get("source")
    if source is None:
        extensions = [name for name, value in (texture.get("extensions") or {}).items()
                      if isinstance(value, dict) and "source" in value] if isinstance(texture.get("extensions"),
                                                                                     dict) else []
        return (f"texture {index}'s image is given only by {', '.join(extensions)} (not read)" if extensions
                else f"texture {index} has no image")
    if not (_integer(source) and 0 <= source < len(images) and isinstance(images[source], dict)):
        return f"texture {index}'s image {source!r:.40} does not exist (the file has {len(images)} images)"
    image = images[source]
    what = f"images[{source}]"
    if image.get("mimeType") == "image/ktx2":
        return f"{what} is a KTX2 image (not read)"
    if "bufferView" in image:
        views = _list(header, "bufferViews")
        view = image["bufferView"]
        if not (_integer(view) and 0 <= view < len(views) and isinstance(views[view], dict)):
            return f"{what}.bufferView {view!r:.40} does not exist"
        data = buffer_bytes(views[view].get("buffer"))
        if isinstance(data, str):
            return f"{what}: {data}"
        start = views[view].get("byteOffset", 0)
        data = data[start:start + views[view].get("byteLength", 0)]
        what += f" (bufferViews[{view}])"
    elif isinstance(image.get("uri"), str):
        data = _uri_bytes(folder, what, image["uri"], limit)
        if isinstance(data, str):
            return data
        what += f" ({image['uri'][:60]!r})" if "base64," not in image["uri"] else " (a data uri)"
    else:
        return f"{what} has neither a uri nor a bufferView"
    reason = unreadable(data)
    if reason:
        return f"{what} is {reason}"
    return None


def _uri_bytes(folder, what, uri, limit):
    """The bytes a uri gives (a data uri's, or the file's by references.resolve), or the reason it gives none."""
    index = uri.find("base64,")
    if index >= 0:
        try:
            return base64.b64decode(uri[index + 7:])
        except (binascii.Error, ValueError) as exc:
            return f"{what}'s data uri is not base64 ({exc})"
    reference = references.resolve(folder, uri)
    if reference.path is None:
        return f"{what} uri {uri[:80]!r}: {reference.reason}"
    try:
        return read_input(reference.path, "a file a mesh file references", limit)
    except InputError as exc:
        return f"{what} uri {uri[:80]!r}: {'no such file' if exc.missing else exc.reason}"


def _texture_infos(material):
    """{slot name: textureInfo} of a glTF material's (JSON object's) textures, in MAP_SLOTS' order."""
    infos = {}
    for where, slot in MAP_SLOTS:
        holder = material.get(where) if where else material
        info = holder.get(slot) if isinstance(holder, dict) else None
        if isinstance(info, dict):
            infos[slot] = info
    return infos


def _transform_of(info):
    """A textureInfo's KHR_texture_transform object, or None."""
    extensions = info.get("extensions")
    transform = extensions.get("KHR_texture_transform") if isinstance(extensions, dict) else None
    return transform if isinstance(transform, dict) else None


def texture_sets(material):
    """{slot name: the texCoord set it samples} of a glTF material's textures (KHR_texture_transform's
    texCoord overrides the texture's, as that extension says)."""
    sets = {}
    for slot, info in _texture_infos(material).items():
        transform = _transform_of(info) or {}
        texcoord = transform.get("texCoord", info.get("texCoord", 0))
        sets[slot] = texcoord if _integer(texcoord) and texcoord >= 0 else 0
    return sets


def texture_transforms(material):
    """{slot name: the 3 x 3 matrix of its KHR_texture_transform (identity without one), acting on glTF's
    (u, v, 1), v down the image} of a glTF material's textures; a transform whose offset, rotation or
    scale is not numbers of the right count is the identity (the key named in the second value's list)."""
    matrices, bad = {}, []
    for slot, info in _texture_infos(material).items():
        transform = _transform_of(info) or {}
        offset, rotation, scale = (transform.get(k, d) for k, d in (("offset", [0.0, 0.0]), ("rotation", 0.0),
                                                                     ("scale", [1.0, 1.0])))
        if not (_pair(offset) and _real(rotation) and _pair(scale)):
            bad.append(slot)
            offset, rotation, scale = [0.0, 0.0], 0.0, [1.0, 1.0]
        c, s = math.cos(rotation), math.sin(rotation)
        # glTF's order: translation x rotation x scale, the rotation counter-clockwise in uv with v down
        matrices[slot] = np.array([[c * scale[0], s * scale[1], offset[0]],
                                   [-s * scale[0], c * scale[1], offset[1]], [0.0, 0.0, 1.0]])
    return matrices, bad


def _real(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _pair(value):
    return isinstance(value, list) and len(value) == 2 and all(_real(v) for v in value)


def texture_set(material):
    """The one texCoord set raster draws a glTF material's textures with (a Mesh has one): its base colour
    texture's, else that of the first of its other maps (MAP_SLOTS' order); 0 without a texture."""
    return next(iter(texture_sets(material).values()), 0)


def select_texture_sets(data, header, notes):
    """`data` (a .gltf or .glb file's bytes, `header` its parsed JSON) with each primitive's TEXCOORD_0 the
    set its material's textures sample (texture_set), since trimesh reads TEXCOORD_0 alone; the same bytes
    when no texture names another set. A set the primitive lacks: the part is drawn untextured, said in
    `notes`. glTF's texCoord is per texture; raster draws a material's maps with one set (a map on another
    set is dropped, material.py says so), unless every primitive drawn in the material gives both sets by one
    accessor (DamagedHelmet's TEXCOORD_1 is its TEXCOORD_0): that map's texCoord is then the others'."""
    materials = _list(header, "materials")
    changed = _merge_equal_sets(header, materials)
    for mesh in _list(header, "meshes"):
        primitives = mesh.get("primitives") if isinstance(mesh, dict) else None
        for primitive in primitives if isinstance(primitives, list) else []:
            attributes = primitive.get("attributes") if isinstance(primitive, dict) else None
            index = primitive.get("material") if isinstance(primitive, dict) else None
            if not (isinstance(attributes, dict) and _integer(index) and 0 <= index < len(materials)
                    and isinstance(materials[index], dict)):
                continue
            texcoord = texture_set(materials[index])
            if texcoord == 0:
                continue
            changed = True
            wanted = f"TEXCOORD_{texcoord}"
            if wanted in attributes:
                attributes["TEXCOORD_0"] = attributes[wanted]
            else:
                attributes.pop("TEXCOORD_0", None)
                name = materials[index].get("name")
                label = repr(name) if isinstance(name, str) else str(index)
                notes.append(f"the textures of material {label}: their texCoord {texcoord} names {wanted}, which "
                             f"a primitive drawn in it does not have (drawn untextured)")
    return references.gltf_bytes(data, header) if changed else data


def _merge_equal_sets(header, materials):
    """Rewrite (in `header`) the texCoord of each map whose set every primitive drawn in its material gives by
    the same accessor as the set texture_set picks; whether any was rewritten."""
    primitives = {}  # material index -> the attributes of the primitives drawn in it
    for mesh in _list(header, "meshes"):
        for primitive in (mesh.get("primitives") if isinstance(mesh, dict) else None) or []:
            if isinstance(primitive, dict) and isinstance(primitive.get("attributes"), dict) and _integer(
                    primitive.get("material")):
                primitives.setdefault(primitive["material"], []).append(primitive["attributes"])
    changed = False
    for index, material in enumerate(materials):
        if not isinstance(material, dict) or index not in primitives:
            continue
        drawn = texture_set(material)
        for slot, texcoord in texture_sets(material).items():
            same = texcoord != drawn and all(
                attributes.get(f"TEXCOORD_{texcoord}") is not None
                and attributes.get(f"TEXCOORD_{texcoord}") == attributes.get(f"TEXCOORD_{drawn}")
                for attributes in primitives[index])
            if same:
                info = _texture_infos(material)[slot]
                info["texCoord"] = drawn
                (_transform_of(info) or {}).pop("texCoord", None)
                changed = True
    return changed


def tag_materials(data, header):
    """(`data` with material i of `header` named MATERIAL_TAG + i, the file's materials as it wrote them)
    for gltf_material to read the tags back; the same bytes for a file without materials."""
    materials = _list(header, "materials")
    originals = copy.deepcopy(materials)
    if not any(isinstance(material, dict) for material in materials):
        return data, originals
    for i, material in enumerate(materials):
        if isinstance(material, dict):
            material["name"] = f"{MATERIAL_TAG}{i}\x00{material.get('name', '')}" if isinstance(
                material.get("name"), str) else f"{MATERIAL_TAG}{i}"
    return references.gltf_bytes(data, header), originals


def gltf_material(material, materials):
    """Untag `material` (trimesh's PBRMaterial, named by tag_materials) and return the JSON object of
    `materials` (the file's, untagged) it was read from; None for a material that was not tagged."""
    name = getattr(material, "name", None)
    if not (isinstance(name, str) and name.startswith(MATERIAL_TAG)):
        return None
    index, _, original = name[len(MATERIAL_TAG):].partition("\x00")
    source = materials[int(index)]
    material.name = source.get("name") if isinstance(source.get("name"), str) else None
    return source


def texture_sampling(material, header):
    """{slot name: Texture's keyword arguments (wrap, filter)} of a glTF material's textures, from their
    samplers (WRAPS, FILTERS; a texture without a sampler, or a value glTF does not define, keeps Texture's
    repeat and trilinear)."""
    textures, samplers, sampling = _list(header, "textures"), _list(header, "samplers"), {}
    for slot, info in _texture_infos(material).items():
        index = info.get("index")
        texture = textures[index] if _integer(index) and 0 <= index < len(textures) else None
        where = texture.get("sampler") if isinstance(texture, dict) else None
        sampler = samplers[where] if _integer(where) and 0 <= where < len(samplers) else None
        if not isinstance(sampler, dict):
            continue
        given = {}
        if sampler.get("wrapS") in WRAPS:
            given["wrap"] = WRAPS[sampler["wrapS"]]
        chosen = sampler.get("minFilter") if "minFilter" in sampler else sampler.get("magFilter")
        if chosen in FILTERS:
            given["filter"] = FILTERS[chosen] if "minFilter" in sampler or chosen == 9728 else "trilinear"
        sampling[slot] = given
    return sampling
