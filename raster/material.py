"""Materials: reflection coefficients and the choice of shading kernel.

A `Material` carries the Phong coefficients of the lighting contract (ambient,
diffuse and specular RGB reflectances k_a, k_d, k_s and one shininess), where
the model is evaluated (`shading`: "flat" per triangle, "gouraud" per vertex,
"phong" per pixel, or the utility kernels "unlit", "normals", "depth"), and
which reflection model is used (`model`: "blinn-phong" or "phong").
"""

import math

import numpy as np

from .errors import MaterialError, RasterTypeError
from .lighting import MODELS as MODEL_IDS
from .limits import MAX_SHININESS
from .shading import KERNELS
from .validate import checked, choice, real, rgb, show

# the names of shading.py's kernel table and lighting.py's reflection models
SHADINGS = tuple(KERNELS)
MODELS = tuple(MODEL_IDS)


def _shininess(value):
    shininess = real("Material.shininess", value, MaterialError)
    if not 0 < shininess <= MAX_SHININESS:
        raise MaterialError(f"Material.shininess must be > 0 and at most {MAX_SHININESS:g}; got {show(value)!r}")
    return shininess


def _double_sided(value):
    if not isinstance(value, (bool, np.bool_)):
        raise RasterTypeError(f"Material.double_sided must be True or False; got {show(value)!r}")
    return bool(value)


class Material:
    """Surface reflectances and the shading kernel that applies them.

    Every attribute is checked when set, in the constructor or later.
    """

    ambient = checked("ambient", lambda v: rgb("Material.ambient", v, MaterialError))
    diffuse = checked("diffuse", lambda v: rgb("Material.diffuse", v, MaterialError))
    specular = checked("specular", lambda v: rgb("Material.specular", v, MaterialError))
    shininess = checked("shininess", _shininess)
    shading = checked("shading", lambda v: choice("Material.shading", v, SHADINGS, MaterialError))
    model = checked("model", lambda v: choice("Material.model", v, MODELS, MaterialError))
    double_sided = checked("double_sided", _double_sided)

    def __init__(self, ambient=(0.2, 0.2, 0.2), diffuse=(0.8, 0.8, 0.8), specular=(0.0, 0.0, 0.0),
                 shininess=32.0, shading="phong", model="blinn-phong", double_sided=False):
        self.ambient = ambient
        self.diffuse = diffuse
        self.specular = specular
        self.shininess = shininess
        self.shading = shading
        self.model = model
        self.double_sided = double_sided

    def __repr__(self):
        return (f"Material(ambient={self.ambient.tolist()}, diffuse={self.diffuse.tolist()}, "
                f"specular={self.specular.tolist()}, shininess={self.shininess}, shading={self.shading!r}, "
                f"model={self.model!r}, double_sided={self.double_sided})")


def material_from_trimesh(tm):
    """The Material a trimesh geometry's file declared (OBJ/MTL Ka, Kd, Ks, Ns), or None."""
    visual = getattr(tm, "visual", None)
    source = getattr(visual, "material", None)
    if source is None or not hasattr(source, "diffuse"):
        return None

    def colour(attribute):
        value = getattr(source, attribute, None)
        if value is None:
            return None
        value = np.asarray(value, dtype=np.float64).ravel()[:3]
        if value.shape != (3,) or not np.all(np.isfinite(value)):
            return None
        # trimesh stores MTL colours as 0-255 integers; MTL colours are reflectances in [0, 1]
        return np.clip(value / 255.0 if value.max() > 1.0 else value, 0.0, 1.0)
    ambient, diffuse, specular = colour("ambient"), colour("diffuse"), colour("specular")
    if diffuse is None:
        return None
    shininess = getattr(source, "glossiness", None)
    try:
        shininess = float(shininess)
    except (TypeError, ValueError):
        shininess = 32.0
    if not (math.isfinite(shininess) and 0 < shininess <= MAX_SHININESS):
        shininess = 32.0
    return Material(
        ambient=ambient if ambient is not None else 0.2 * diffuse,
        diffuse=diffuse,
        specular=specular if specular is not None else (0.0, 0.0, 0.0),
        shininess=shininess,
    )
