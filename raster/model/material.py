"""Materials: reflection coefficients and the choice of shading kernel.

A `Material` carries the Phong coefficients of the lighting contract (ambient,
diffuse and specular RGB reflectances k_a, k_d, k_s and one shininess), where
the model is evaluated (`shading`: "flat" per triangle, "gouraud" per vertex,
"phong" per pixel, or the utility kernels "unlit", "normals", "depth"), and
which reflection model is used (`model`: "blinn-phong" or "phong"), and an
optional `diffuse_texture` (a raster.Texture) whose texel colour multiplies k_a
and k_d at each point (k_s untouched), as a vertex colour does.

A `PBRMaterial` is glTF 2.0's metallic-roughness material instead: base
colour, metallic and roughness factors and maps, occlusion and emission, drawn
by the "pbr" kernel per pixel with the specification's BRDF (docs/lighting.md).
`texture_maps` lists the textures either kind samples.

`material_from_trimesh` maps what a mesh file declared (an OBJ/MTL material, a
glTF metallic-roughness material) to a Material.
"""

import math

import numpy as np

from ..errors import MaterialError, RasterError, RasterTypeError, TextureError
from ..pipeline.limits import MAX_SHININESS
from ..pipeline.kernels import MODELS as MODEL_IDS, SHADINGS
from . import gltf
from .texture import Texture
from ..validate import Checked, checked, choice, real, rgb, show, vector

# the names of kernels.py's reflection models (its KERNEL_TABLE gives SHADINGS)
MODELS = tuple(MODEL_IDS)


def _shininess(value):
    shininess = real("Material.shininess", value, MaterialError)
    if not 0 < shininess <= MAX_SHININESS:
        raise MaterialError(f"Material.shininess must be > 0 and at most {MAX_SHININESS:g}; got {show(value)!r}")
    return shininess


def _texture(name):
    """A check of a texture slot named `name` in messages: a Texture, what Texture takes, or None."""
    def check(value):
        if value is None or isinstance(value, Texture):
            return value
        try:
            return Texture(value)
        except RasterError as exc:
            raise type(exc)(f"{name}: {exc}") from None
    return check


def _double_sided(value):
    if not isinstance(value, (bool, np.bool_)):
        raise RasterTypeError(f"Material.double_sided must be True or False; got {show(value)!r}")
    return bool(value)


class Material(Checked):
    """Surface reflectances and the shading kernel that applies them.

    Every attribute is checked when set, in the constructor or later; a refused assignment leaves the
    material as it was.

    Parameters
    ----------
    ambient, diffuse, specular : sequence of 3 float
        k_a, k_d, k_s of the lighting contract: RGB reflectances, finite and non-negative.
    shininess : float
        The specular exponent, > 0 and at most 10^6.
    shading : {"flat", "gouraud", "phong", "unlit", "normals", "depth"}
        Where the lighting is evaluated: ``"flat"`` once per triangle at its centroid with its
        geometric normal, ``"gouraud"`` at each vertex with the colour interpolated, ``"phong"`` at each
        pixel with the position and normal interpolated; ``"unlit"`` draws k_d, ``"normals"`` the
        eye-space normal as 0.5 n + 0.5, ``"depth"`` the window depth as grey (the names are the rows
        of ``kernels.KERNEL_TABLE``).
    model : {"blinn-phong", "phong"}
        The reflection model's specular term (``kernels.REFLECTION_MODELS``).
    double_sided : bool
        Draw back faces too, lit with the flipped normal (else they are culled).
    diffuse_texture : Texture, optional
        A texture whose texel colour multiplies k_a and k_d at each point (k_s untouched), as a
        vertex colour does; or what `Texture` takes (an image array or a file path). The mesh needs uv.

    Attributes
    ----------
    ambient, diffuse, specular : numpy.ndarray
        (3,) float64, read-only (assign new values).
    shininess : float
        The specular exponent.
    shading, model : str
        The kernel's and the reflection model's names.
    double_sided : bool
        Whether back faces are drawn.
    diffuse_texture : Texture or None
        The texture, made from what was given.

    Raises
    ------
    MaterialError
        A colour that is not three finite non-negative numbers, a shininess out of range, an unknown
        `shading` or `model` (the valid names are listed).
    RasterTypeError
        `double_sided` that is not a bool.
    TextureError
        A `diffuse_texture` that `Texture` refuses.

    Examples
    --------
    >>> import raster
    >>> gold = raster.Material(ambient=(0.25, 0.2, 0.07), diffuse=(0.75, 0.6, 0.23),
    ...                        specular=(0.63, 0.56, 0.37), shininess=51.2, shading="gouraud")
    >>> gold.model
    'blinn-phong'
    >>> gold.shininess = 0
    Traceback (most recent call last):
    ...
    raster.errors.MaterialError: Material.shininess must be > 0 and at most 1e+06; got 0
    >>> gold.shininess
    51.2
    """

    ambient = checked("ambient", lambda v: rgb("Material.ambient", v, MaterialError))
    diffuse = checked("diffuse", lambda v: rgb("Material.diffuse", v, MaterialError))
    specular = checked("specular", lambda v: rgb("Material.specular", v, MaterialError))
    shininess = checked("shininess", _shininess)
    shading = checked("shading", lambda v: choice("Material.shading", v, SHADINGS, MaterialError))
    model = checked("model", lambda v: choice("Material.model", v, MODELS, MaterialError))
    double_sided = checked("double_sided", _double_sided)
    diffuse_texture = checked("diffuse_texture", _texture("Material.diffuse_texture"))

    def __init__(self, ambient=(0.2, 0.2, 0.2), diffuse=(0.8, 0.8, 0.8), specular=(0.0, 0.0, 0.0),
                 shininess=32.0, shading="phong", model="blinn-phong", double_sided=False, diffuse_texture=None):
        self.ambient = ambient
        self.diffuse = diffuse
        self.specular = specular
        self.shininess = shininess
        self.shading = shading
        self.model = model
        self.double_sided = double_sided
        self.diffuse_texture = diffuse_texture

    def __repr__(self):
        return (f"Material(ambient={self.ambient.tolist()}, diffuse={self.diffuse.tolist()}, "
                f"specular={self.specular.tolist()}, shininess={self.shininess}, shading={self.shading!r}, "
                f"model={self.model!r}, double_sided={self.double_sided}"
                + (f", diffuse_texture={self.diffuse_texture!r})" if self.diffuse_texture is not None else ")"))



ALPHA_MODES = ("opaque", "mask", "blend")  # glTF's OPAQUE, MASK and BLEND


def _unit_interval(name):
    """A check of a real number in [0, 1]."""
    def check(value):
        number = real(name, value, MaterialError)
        if not 0.0 <= number <= 1.0:
            raise MaterialError(f"{name} must be in [0, 1]; got {show(value)!r}")
        return number
    return check


def _non_negative(name):
    def check(value):
        number = real(name, value, MaterialError)
        if number < 0.0:
            raise MaterialError(f"{name} must be >= 0; got {show(value)!r}")
        return number
    return check


def _base_color(value):
    """RGBA in [0, 1], linear; three values are RGB with alpha 1."""
    if isinstance(value, (list, tuple, np.ndarray)) and len(value) == 3:
        value = tuple(value) + (1.0,)
    array = vector("PBRMaterial.base_color", value, 4, MaterialError)
    outside = np.flatnonzero((array < 0.0) | (array > 1.0))
    if len(outside):
        i = int(outside[0])
        raise MaterialError(f"PBRMaterial.base_color must be four numbers in [0, 1] (RGBA, linear); got "
                            f"{array.tolist()} (base_color[{i}] = {float(array[i])!r})")
    return array


class PBRMaterial(Checked):
    """glTF 2.0's metallic-roughness material, shaded per pixel by its BRDF (docs/lighting.md's PBR contract).

    Beside the lecture's `Material` (the default, unchanged): base colour, metallic and roughness factors,
    each multiplied by its texture where one is given, a normal map, an occlusion map and emission, as a
    glTF file's material holds them.

    Parameters
    ----------
    base_color : sequence of 4 float
        Linear RGBA in [0, 1] (three values: RGB, alpha 1); glTF's baseColorFactor.
    metallic, roughness : float
        In [0, 1]: glTF's metallicFactor and roughnessFactor.
    emissive : sequence of 3 float
        Linear RGB, non-negative: glTF's emissiveFactor, added once (times `emissive_strength`).
    base_color_texture, metallic_roughness_texture, normal_texture, occlusion_texture, emissive_texture : Texture, optional
        glTF's maps, or what `Texture` takes: base colour and emissive hold sRGB colour, the
        metallic-roughness map metallic in B and roughness in G (linear), occlusion in R.
        A render refuses a `normal_texture` for now (normal maps are not drawn yet).
    normal_scale, occlusion_strength, emissive_strength : float
        glTF's normalTexture.scale (any finite), occlusionTexture.strength (in [0, 1]) and
        KHR_materials_emissive_strength (>= 0).
    alpha_mode : {"opaque", "mask", "blend"}
        glTF's alphaMode. A render refuses "mask" and "blend" for now (only opaque materials are drawn
        yet).
    alpha_cutoff : float
        MASK's threshold (>= 0): glTF's alphaCutoff.
    double_sided : bool
        Draw back faces too, with the normal flipped.

    Raises
    ------
    MaterialError
        A factor out of its range, an unknown `alpha_mode`.
    RasterTypeError
        A value of the wrong type (`double_sided` not a bool, a factor not a number).
    TextureError
        A map that `Texture` refuses.

    Examples
    --------
    >>> import raster
    >>> brushed = raster.PBRMaterial(base_color=(0.9, 0.6, 0.3), metallic=1.0, roughness=0.4)
    >>> brushed.base_color.tolist(), brushed.shading
    ([0.9, 0.6, 0.3, 1.0], 'pbr')
    >>> brushed.roughness = 1.5
    Traceback (most recent call last):
    ...
    raster.errors.MaterialError: PBRMaterial.roughness must be in [0, 1]; got 1.5
    """

    base_color = checked("base_color", _base_color)
    metallic = checked("metallic", _unit_interval("PBRMaterial.metallic"))
    roughness = checked("roughness", _unit_interval("PBRMaterial.roughness"))
    emissive = checked("emissive", lambda v: rgb("PBRMaterial.emissive", v, MaterialError))
    base_color_texture = checked("base_color_texture", _texture("PBRMaterial.base_color_texture"))
    metallic_roughness_texture = checked("metallic_roughness_texture",
                                         _texture("PBRMaterial.metallic_roughness_texture"))
    normal_texture = checked("normal_texture", _texture("PBRMaterial.normal_texture"))
    normal_scale = checked("normal_scale", lambda v: real("PBRMaterial.normal_scale", v, MaterialError))
    occlusion_texture = checked("occlusion_texture", _texture("PBRMaterial.occlusion_texture"))
    occlusion_strength = checked("occlusion_strength", _unit_interval("PBRMaterial.occlusion_strength"))
    emissive_texture = checked("emissive_texture", _texture("PBRMaterial.emissive_texture"))
    emissive_strength = checked("emissive_strength", _non_negative("PBRMaterial.emissive_strength"))
    alpha_mode = checked("alpha_mode", lambda v: choice("PBRMaterial.alpha_mode", v, ALPHA_MODES, MaterialError))
    alpha_cutoff = checked("alpha_cutoff", _non_negative("PBRMaterial.alpha_cutoff"))
    double_sided = checked("double_sided", _double_sided)
    shading = property(lambda self: "pbr", doc="'pbr': the kernel that draws it (kernels.KERNEL_TABLE)")

    def __init__(self, base_color=(1.0, 1.0, 1.0, 1.0), metallic=1.0, roughness=1.0, emissive=(0.0, 0.0, 0.0),
                 base_color_texture=None, metallic_roughness_texture=None, normal_texture=None, normal_scale=1.0,
                 occlusion_texture=None, occlusion_strength=1.0, emissive_texture=None, emissive_strength=1.0,
                 alpha_mode="opaque", alpha_cutoff=0.5, double_sided=False):
        self.base_color = base_color
        self.metallic = metallic
        self.roughness = roughness
        self.emissive = emissive
        self.base_color_texture = base_color_texture
        self.metallic_roughness_texture = metallic_roughness_texture
        self.normal_texture = normal_texture
        self.normal_scale = normal_scale
        self.occlusion_texture = occlusion_texture
        self.occlusion_strength = occlusion_strength
        self.emissive_texture = emissive_texture
        self.emissive_strength = emissive_strength
        self.alpha_mode = alpha_mode
        self.alpha_cutoff = alpha_cutoff
        self.double_sided = double_sided

    MAPS = ("base_color_texture", "metallic_roughness_texture", "normal_texture", "occlusion_texture",
            "emissive_texture")

    def __repr__(self):
        maps = "".join(f", {slot}={getattr(self, slot)!r}" for slot in self.MAPS if getattr(self, slot) is not None)
        return (f"PBRMaterial(base_color={self.base_color.tolist()}, metallic={self.metallic}, "
                f"roughness={self.roughness}, emissive={self.emissive.tolist()}{maps}, "
                f"alpha_mode={self.alpha_mode!r}, double_sided={self.double_sided})")

def texture_maps(material):
    """The (slot, Texture) pairs a Material or PBRMaterial samples, in its slots' order (none: empty)."""
    slots = PBRMaterial.MAPS if isinstance(material, PBRMaterial) else ("diffuse_texture",)
    return tuple((slot, getattr(material, slot)) for slot in slots if getattr(material, slot) is not None)


def gltf_uv(tm, uv):
    """`uv` (trimesh's of a glTF primitive: v up) under its material's KHR_texture_transform (gltf.
    texture_transforms, on glTF's v-down coordinates); `uv` itself without one."""
    material = getattr(getattr(tm, "visual", None), "material", None)
    material = (getattr(material, "materials", None) or [material])[0]  # a multi-material primitive's first
    written = getattr(material, "raster_gltf", None)
    transforms = gltf.texture_transforms(written)[0] if isinstance(written, dict) else {}
    matrix = next(iter(transforms.values()), None)
    if uv is None or matrix is None or np.array_equal(matrix, np.eye(3)):
        return uv
    u, v = matrix[:2, :2] @ np.stack([uv[:, 0], 1.0 - uv[:, 1]]) + matrix[:2, 2:]
    return np.column_stack([u, 1.0 - v])


def phong_from_pbr(material, **changes):
    """The lecture's Material nearest a PBRMaterial, for what asks for one over a glTF material (a scene
    file's or the viewer's Material keys, a dataset's material jitter): k_a = base colour, k_d = base
    colour (1 - metallic), k_s = 0.04 + (base colour - 0.04) metallic, shininess = 2 / roughness^4 - 2
    (within [1, 10^4]), its base colour texture as the diffuse texture, its double_sided; `changes` (Material's
    keywords) override."""
    base = material.base_color[:3]
    metallic = material.metallic
    shininess = float(np.clip(2.0 / max(material.roughness, 1e-3) ** 4 - 2.0, 1.0, 1e4))
    fields = dict(ambient=base, diffuse=base * (1.0 - metallic), specular=0.04 + (base - 0.04) * metallic,
                  shininess=shininess, double_sided=material.double_sided, diffuse_texture=material.base_color_texture)
    return Material(**(fields | changes))


# glTF's material slots trimesh reads, as PBRMaterial's: (trimesh's attribute, ours); normalTexture is not drawn
PBR_TEXTURE_SLOTS = (("baseColorTexture", "base_color_texture"),
                     ("metallicRoughnessTexture", "metallic_roughness_texture"),
                     ("occlusionTexture", "occlusion_texture"), ("emissiveTexture", "emissive_texture"))
# What trimesh's SimpleMaterial reports for a colour or Ns it was not given
TRIMESH_DEFAULT_COLOUR = (102, 102, 102, 255)
TRIMESH_DEFAULT_GLOSSINESS = 1.0
# MTL statements that name a texture raster does not draw (map_Kd is drawn)
MTL_TEXTURE_SLOTS = ("map_ka", "map_ks", "map_ns", "map_d", "map_bump", "bump", "disp", "decal", "norm", "refl",
                     "map_ke", "map_pr", "map_pm")


def material_from_trimesh(tm, notes):
    """The Material or PBRMaterial a trimesh geometry's file declared, or None; what it drops is appended
    to `notes`.

    OBJ/MTL (trimesh's SimpleMaterial): a Material of Ka, Kd, Ks, Ns and map_Kd as the diffuse texture; a
    missing Kd is 0.8 (1 with a texture, which then shows as it is), Ka 0.2 Kd, Ks 0, Ns 32. glTF
    (trimesh's PBRMaterial): a PBRMaterial of its factors, its base colour, metallic-roughness, occlusion
    and emissive textures and doubleSided (its normal texture and alpha modes are not drawn yet: dropped,
    drawn opaque). A texture needs texture coordinates: without them it is dropped.
    """
    import trimesh

    visual = getattr(tm, "visual", None)
    source = getattr(visual, "material", None)
    if isinstance(source, trimesh.visual.material.MultiMaterial):
        notes.append("a multi-material primitive drawn in its first material")
        source = source.materials[0] if source.materials else None
    if isinstance(source, trimesh.visual.material.PBRMaterial):
        material, images = _from_pbr(source, notes)
    elif isinstance(source, trimesh.visual.material.SimpleMaterial):
        material, image = _from_simple(source, notes)
        images = {"diffuse_texture": image} if image is not None else {}
    else:
        material = None
    if material is None:
        return None
    if images and getattr(visual, "uv", None) is None:
        notes.append("a texture on a mesh without texture coordinates (dropped)")
        return material
    sampling = {ours: getattr(source, "raster_sampling", {}).get(theirs, {}) for theirs, ours in PBR_TEXTURE_SLOTS}
    sampling["diffuse_texture"] = sampling["base_color_texture"]  # an unlit glTF material's
    for slot, image in images.items():
        try:
            setattr(material, slot, Texture(image, **sampling.get(slot, {})))
        except TextureError as exc:  # trimesh opens an image's header only: its pixels may still be bad
            label = f" of material {source.name!r}" if getattr(source, "name", None) else ""
            if slot in ("diffuse_texture", "base_color_texture"):
                notes.append(f"the texture{label}: {exc} (drawn untextured)")
            else:
                notes.append(f"the {slot.replace('_', ' ')}{label}: {exc} (dropped)")
    return material


def _colour(value, default=None):
    """An RGB reflectance in [0, 1] from an MTL statement (floats) or trimesh (uint8 0-255), or `default`."""
    if value is None:
        return default
    array = np.asarray(value)
    if array.dtype == np.uint8:
        array = array / 255.0
    try:
        array = np.array(array, dtype=np.float64).ravel()
    except (TypeError, ValueError):
        return default
    if array.size == 1:
        array = np.repeat(array, 3)
    if array.size < 3 or not np.all(np.isfinite(array[:3])):
        return default
    return np.clip(array[:3], 0.0, 1.0)


def _from_simple(source, notes):
    """(Material, texture image or None) of a SimpleMaterial: its MTL statements' values where it has them,
    else the values set on it, where they are not trimesh's defaults (which stand for "not given")."""
    mtl = {key.lower(): value for key, value in (getattr(source, "kwargs", None) or {}).items()}
    image = getattr(source, "image", None)

    def given(attribute, key):
        if key in mtl:
            return _colour(mtl[key])
        value = getattr(source, attribute, None)
        if value is None or np.array_equal(value, TRIMESH_DEFAULT_COLOUR):
            return None
        return _colour(value)
    diffuse = given("diffuse", "kd")
    if not mtl and diffuse is None and given("ambient", "ka") is None and given("specular", "ks") is None and (
            image is None or _is_placeholder(image)):
        return None, None  # trimesh's placeholder (uv without a material, an OBJ without its MTL)
    if diffuse is None:
        diffuse = np.ones(3) if image is not None else np.full(3, 0.8)  # a texture shows as it is
    ambient = given("ambient", "ka")
    ambient = 0.2 * diffuse if ambient is None else ambient
    specular = given("specular", "ks")
    specular = np.zeros(3) if specular is None else specular
    shininess = mtl.get("ns", None if source.glossiness == TRIMESH_DEFAULT_GLOSSINESS else source.glossiness)
    try:
        shininess = float(np.ravel(shininess)[0]) if shininess is not None else 32.0
    except (TypeError, ValueError, IndexError):
        shininess = None
    if shininess is None or not (math.isfinite(shininess) and 0 < shininess <= MAX_SHININESS):
        if specular.any():
            notes.append(f"Ns {mtl.get('ns')} (not in (0, {MAX_SHININESS:g}]: shininess 32 used)")
        shininess = 32.0
    for key, opaque in (("d", 1.0), ("tr", 0.0)):
        try:
            value = float(np.ravel(mtl[key])[0]) if key in mtl else opaque
        except (TypeError, ValueError):
            value = opaque
        if value != opaque:
            notes.append(f"transparency ({key} {value:g}; drawn opaque)")
    emission = _colour(mtl.get("ke"), np.zeros(3))
    if emission.any():
        notes.append("Ke emission (dropped)")
    for key in MTL_TEXTURE_SLOTS:
        if key in mtl:
            notes.append(f"{key} texture (unsupported texture slot, dropped)")
    material = Material(ambient=ambient, diffuse=diffuse, specular=specular, shininess=shininess)
    return material, image


def _is_placeholder(image):
    """Whether a PIL image is the 2 x 2 grey (100, 100, 100, 255) trimesh makes when it was given no texture."""
    try:
        return image.size == (2, 2) and np.all(np.asarray(image.convert("RGBA")) == (100, 100, 100, 255))
    except (OSError, ValueError):  # pixels that cannot be decoded: Texture says why
        return False


def _factor(value, default):
    """A glTF factor in [0, 1] as trimesh gives it (None when the file has none)."""
    try:
        number = float(np.ravel(value)[0]) if value is not None else default
    except (TypeError, ValueError, IndexError):
        return default
    return float(np.clip(number, 0.0, 1.0)) if math.isfinite(number) else default


def _non_negative(value, default):
    """A glTF value >= 0 (KHR_materials_emissive_strength's), or `default` for none or a bad one."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return default
    return float(value) if math.isfinite(value) and value >= 0 else default


def _from_pbr(source, notes):
    """(PBRMaterial, {slot: image} of its textures) of a glTF material as trimesh read it, its factors and
    what trimesh drops (strengths, extensions) from the file's own JSON where the loader kept it."""
    written = getattr(source, "raster_gltf", None) or {}  # the file's own JSON (gltf.tag_materials)
    extensions = written.get("extensions") if isinstance(written.get("extensions"), dict) else {}
    factors = written.get("pbrMetallicRoughness") if isinstance(written.get("pbrMetallicRoughness"), dict) else {}
    base = np.ones(4)
    # trimesh rounds baseColorFactor to 8 bits: the file's own value where there is one
    given = factors.get("baseColorFactor", source.baseColorFactor)
    if given is not None:
        try:
            factor = np.asarray(given)
            factor = factor / 255.0 if factor.dtype == np.uint8 else factor.astype(np.float64)
        except (TypeError, ValueError):
            factor = np.ones(4)
        if factor.ndim == 1 and factor.size >= 3 and np.all(np.isfinite(factor)):
            base[:min(4, factor.size)] = np.clip(factor[:4], 0.0, 1.0)
    emissive = _colour(written.get("emissiveFactor", source.emissiveFactor), np.zeros(3))
    images = {ours: getattr(source, theirs) for theirs, ours in PBR_TEXTURE_SLOTS
              if getattr(source, theirs, None) is not None}
    sets = gltf.texture_sets(written)
    drawn_set = gltf.texture_set(written)
    transforms, bad = gltf.texture_transforms(written)
    drawn_transform = next(iter(transforms.values()), None)
    for slot in bad:
        notes.append(f"KHR_texture_transform of {slot}: offset, rotation or scale not numbers (ignored)")
    for theirs, ours in PBR_TEXTURE_SLOTS:
        if ours in images and sets.get(theirs, drawn_set) != drawn_set:
            del images[ours]
            notes.append(f"{theirs} on TEXCOORD_{sets[theirs]} beside maps on TEXCOORD_{drawn_set} (a mesh has one "
                         f"set of texture coordinates: dropped)")
        elif ours in images and theirs in transforms and not np.array_equal(transforms[theirs], drawn_transform):
            del images[ours]
            notes.append(f"{theirs} under another KHR_texture_transform than the material's other maps (a mesh has "
                         f"one set of texture coordinates: dropped)")
    if "KHR_materials_unlit" in extensions:  # glTF's unlit: the base colour as it is, the lecture's unlit kernel
        material = Material(ambient=base[:3], diffuse=base[:3], specular=(0.0, 0.0, 0.0), shading="unlit",
                            double_sided=bool(source.doubleSided))
        return material, {"diffuse_texture": images["base_color_texture"]} if "base_color_texture" in images else {}
    if source.normalTexture is not None:
        notes.append("normalTexture (not drawn yet: dropped)")
    if source.alphaMode in ("BLEND", "MASK"):
        notes.append(f"alphaMode {source.alphaMode} (not drawn yet: drawn opaque)")
    occlusion = written.get("occlusionTexture")
    strength = extensions.get("KHR_materials_emissive_strength")
    material = PBRMaterial(base_color=base, metallic=_factor(source.metallicFactor, 1.0),
                           roughness=_factor(source.roughnessFactor, 1.0), emissive=emissive,
                           occlusion_strength=_factor(occlusion.get("strength") if isinstance(occlusion, dict)
                                                      else None, 1.0),
                           emissive_strength=_non_negative(strength.get("emissiveStrength") if isinstance(
                               strength, dict) else None, 1.0),
                           double_sided=bool(source.doubleSided))
    return material, images
