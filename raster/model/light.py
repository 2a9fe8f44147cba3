"""Lights: point and directional sources of the lighting contract.

position (x, y, z, w): w = 0 is a directional light shining from direction
(x, y, z) (l = normalize(xyz)); w = 1 is a point light at (x, y, z). Each
light has ambient, diffuse and specular RGB intensities (I_a, I_d, I_s) and
distance attenuation (a, b, c): f = min(1, 1 / (a + b d + c d^2)), applied to
point lights only. `space` says where the position lives: "world" (moved into
eye space by the view matrix every frame) or "camera" (already in eye space,
moving with the camera like a headlight).
"""

import numpy as np

from ..errors import LightError, RasterTypeError
from ..pipeline.limits import MAX_SHADOW_RESOLUTION, MAX_SHADOW_SOFTNESS, MIN_SHADOW_RESOLUTION
from ..validate import Checked, checked, choice, real, rgb, show, vector

SPACES = ("world", "camera")


def _position(value):
    position = vector("Light.position", value, 4, LightError)
    w = float(position[3])
    if w not in (0.0, 1.0):
        raise LightError(f"Light.position w must be 0 (directional) or 1 (point); got {w!r}")
    if w == 0.0 and not position[:3].any():
        raise LightError("Light.position: a directional light needs a non-zero direction (x, y, z); "
                         f"got {position.tolist()}")
    return position


def _attenuation(value):
    attenuation = rgb("Light.attenuation", value, LightError)
    # With a, b, c >= 0 the denominator a + b d + c d^2 is smallest at d = 0,
    # where it is a; a = 0 would divide by zero for a point at the light.
    if attenuation[0] <= 0:
        raise LightError(f"Light.attenuation a must be > 0 so that a + b d + c d^2 never reaches 0; "
                         f"got {tuple(attenuation.tolist())}")
    return attenuation


def _shadows(value):
    if not isinstance(value, (bool, np.bool_)):
        raise RasterTypeError(f"Light.shadows must be True or False; got {show(value)!r}")
    return bool(value)


def _resolution(value):
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise RasterTypeError(f"Light.shadow_resolution must be an integer; got {show(value)!r}")
    value = int(value)
    if not (MIN_SHADOW_RESOLUTION <= value <= MAX_SHADOW_RESOLUTION and value & (value - 1) == 0):
        raise LightError(f"Light.shadow_resolution must be a power of two from {MIN_SHADOW_RESOLUTION} to "
                         f"{MAX_SHADOW_RESOLUTION} (texels a side); got {show(value)}")
    return value


def _softness(value):
    softness = real("Light.shadow_softness", value, LightError)
    if not 0.0 <= softness <= MAX_SHADOW_SOFTNESS:
        raise LightError(f"Light.shadow_softness must be from 0 to {MAX_SHADOW_SOFTNESS:g} texels; got {softness!r}")
    return softness


class Light(Checked):
    """A point (w = 1) or directional (w = 0) light; every attribute is checked when set.

    shadows=True: the light's diffuse and specular terms are zero where it cannot see the point
    (shadows.py: a shadow map of shadow_resolution texels a side, a cube of six for a point light,
    filtered over shadow_softness texels); its ambient term stays.

    Parameters
    ----------
    position : sequence of 4 float
        (x, y, z, w): w = 0 is a directional light shining from direction (x, y, z), which must not be
        zero; w = 1 is a point light at (x, y, z).
    ambient, diffuse, specular : sequence of 3 float
        I_a, I_d, I_s: RGB intensities, finite and non-negative.
    attenuation : sequence of 3 float
        (a, b, c) of f = min(1, 1 / (a + b d + c d^2)) at distance d, point lights only; a > 0.
    space : {"world", "camera"}
        Where `position` lives: ``"world"`` (moved into eye space by the camera every frame) or
        ``"camera"`` (eye space already: the light turns with the camera, like a headlight).
    shadows : bool
        Whether the light is blocked by the scene's faces (shadow maps); False is the lecture's local
        lighting.
    shadow_resolution : int
        Texels a side of each shadow map, a power of two from 16 to 8192.
    shadow_softness : float
        The percentage-closer filter's radius in texels, 0 to 8 (0: a bilinear filter of the
        comparisons).

    Attributes
    ----------
    kind : str
        ``"directional"`` or ``"point"``, from w.
    position : numpy.ndarray
        (4,) float64, read-only; the other colours and attenuation likewise (3,).

    Raises
    ------
    LightError
        w other than 0 or 1, a directional light with no direction, a colour or attenuation that is
        not three finite non-negative numbers, a = 0, an unknown `space`, a shadow resolution or
        softness out of range.
    RasterTypeError
        `shadows` that is not a bool, a resolution that is not an integer.

    Examples
    --------
    >>> import raster
    >>> sun = raster.Light(position=(-1, 0.9, -0.45, 0), shadows=True)
    >>> sun.kind
    'directional'
    >>> lamp = raster.Light(position=(1.6, 3.2, 1.6, 1), diffuse=(1.0, 0.9, 0.7), attenuation=(1, 0.05, 0.01))
    >>> lamp.kind
    'point'
    >>> raster.Light(position=(0, 0, 1, 0.5))
    Traceback (most recent call last):
    ...
    raster.errors.LightError: Light.position w must be 0 (directional) or 1 (point); got 0.5
    """

    position = checked("position", _position)
    ambient = checked("ambient", lambda v: rgb("Light.ambient", v, LightError))
    diffuse = checked("diffuse", lambda v: rgb("Light.diffuse", v, LightError))
    specular = checked("specular", lambda v: rgb("Light.specular", v, LightError))
    attenuation = checked("attenuation", _attenuation)
    space = checked("space", lambda v: choice("Light.space", v, SPACES, LightError))
    shadows = checked("shadows", _shadows)
    shadow_resolution = checked("shadow_resolution", _resolution)
    shadow_softness = checked("shadow_softness", _softness)

    def __init__(self, position=(1.0, 1.0, 1.0, 0.0), ambient=(0.0, 0.0, 0.0), diffuse=(1.0, 1.0, 1.0),
                 specular=(1.0, 1.0, 1.0), attenuation=(1.0, 0.0, 0.0), space="world", shadows=False,
                 shadow_resolution=2048, shadow_softness=1.0):
        self.position = position
        self.ambient = ambient
        self.diffuse = diffuse
        self.specular = specular
        self.attenuation = attenuation
        self.space = space
        self.shadows = shadows
        self.shadow_resolution = shadow_resolution
        self.shadow_softness = shadow_softness

    @property
    def kind(self):
        """The light's kind, a name of lighting.LIGHT_KINDS: "directional" (w = 0) or "point" (w = 1)."""
        return "directional" if self.position[3] == 0.0 else "point"

    def __repr__(self):
        shadows = (f", shadows=True, shadow_resolution={self.shadow_resolution}, "
                   f"shadow_softness={self.shadow_softness}" if self.shadows else "")
        return (f"Light(position={self.position.tolist()}, ambient={self.ambient.tolist()}, "
                f"diffuse={self.diffuse.tolist()}, specular={self.specular.tolist()}, "
                f"attenuation={self.attenuation.tolist()}, space={self.space!r}{shadows})")
