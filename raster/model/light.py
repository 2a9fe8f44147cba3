"""Lights: point and directional sources of the lighting contract.

A light's kind is a row of pipeline/light_kinds.py: "directional" shines from
direction (x, y, z) (l = normalize(xyz)), "point" from its position (x, y, z).
Its position is homogeneous, (x, y, z, w), w the kind's: 0 for a direction, 1
for a point, so that the lecture's form, position alone with its w, says the
kind; Light(kind=..., position=(x, y, z)) says it outright, and a kind that
contradicts a w given with it is an error naming both. Each light has
ambient, diffuse and specular RGB intensities (I_a, I_d, I_s) and distance
attenuation (a, b, c): f = min(1, 1 / (a + b d + c d^2)), applied to point
lights only. `space` says where the position lives: "world" (moved into eye
space by the view matrix every frame) or "camera" (already in eye space,
moving with the camera like a headlight).
"""

import numpy as np

from ..errors import LightError, RasterTypeError
from ..pipeline.light_kinds import KIND_OF_W, KINDS, NAMES
from ..pipeline.limits import MAX_SHADOW_RESOLUTION, MAX_SHADOW_SOFTNESS, MIN_SHADOW_RESOLUTION
from ..validate import Checked, checked, choice, frozen, real, rgb, show, vector

SPACES = ("world", "camera")


def _position(value, kind):
    """(x, y, z, w) of a Light of `kind` (None: the kind its w gives); returns (position, kind)."""
    if kind is not None and isinstance(value, (list, tuple, np.ndarray)) and len(value) == 3:
        xyz = vector("Light.position", value, 3, LightError)
        position = np.append(xyz, KINDS[kind].w)
    else:
        try:
            position = vector("Light.position", value, 4, LightError)
        except RasterTypeError as exc:
            if kind is not None:
                raise RasterTypeError(f"Light.position must be 3 real numbers (x, y, z), or 4 (x, y, z, w); got "
                                      f"{show(value)!r}") from None
            raise RasterTypeError(f"{exc} (or 3, (x, y, z), given the light's kind: "
                                  f"Light(kind=..., position=(x, y, z)))") from None
    w = float(position[3])
    if w not in KIND_OF_W:
        raise LightError(f"Light.position w must be "
                         f"{' or '.join(f'{w:g} ({name})' for w, name in sorted(KIND_OF_W.items()))}; got {w!r}")
    if kind is None:
        kind = KIND_OF_W[w]
    elif w != KINDS[kind].w:
        raise LightError(f"Light: kind {kind!r} has w = {KINDS[kind].w:g}, but position {show(position)} has "
                         f"w = {w:g} ({KIND_OF_W[w]!r}); give the position's (x, y, z) alone, or the w of its kind (to "
                         f"change a light's kind, set Light.kind)")
    if w == 0.0 and not position[:3].any():
        raise LightError(f"Light.position: a {kind} light needs a non-zero direction (x, y, z); "
                         f"got {position.tolist()}")
    return position, kind


def _checked_pair(name):
    """Light.position or Light.kind, checked together: the kind decides the position's w (see the module
    docstring). Setting the kind later keeps (x, y, z) and takes the new kind's w."""
    def get(self):
        return getattr(self, "_" + name)

    def set_value(self, value):
        kind = getattr(self, "_kind", None)
        position = getattr(self, "_position", None)
        if name == "kind":
            kind = choice("Light.kind", value, NAMES, LightError)
            if position is None:
                self._kind = kind
                return
            value = position[:3]
        position, kind = _position(value, kind)
        self._position, self._kind = frozen(position), kind
    set_value.checks = True  # restored by Checked as the other checked attributes are
    return property(get, set_value)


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
    """A light of a kind of light_kinds.py: "directional" (position w = 0) or "point" (w = 1), given by
    `kind` or by the position's w; every attribute is checked when set.

    shadows=True: the light's diffuse and specular terms are zero where it cannot see the point
    (shadows.py: a shadow map of shadow_resolution texels a side, a cube of six for a point light,
    filtered over shadow_softness texels); its ambient term stays.

    Parameters
    ----------
    position : sequence of 4 float, or of 3 given `kind`
        (x, y, z, w): w = 0 is a directional light shining from direction (x, y, z), which must not be
        zero; w = 1 is a point light at (x, y, z). With `kind`, (x, y, z) alone takes the kind's w.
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
    kind : {"directional", "point"}, optional
        A row of ``raster.pipeline.light_kinds.LIGHT_KIND_TABLE``; None: the kind of the position's w.

    Attributes
    ----------
    kind : str
        ``"directional"`` or ``"point"``. Set later, it keeps (x, y, z) and takes the kind's w.
    position : numpy.ndarray
        (4,) float64, read-only; the other colours and attenuation likewise (3,).

    Raises
    ------
    LightError
        w other than 0 or 1, a `kind` that is no row or whose w contradicts the position's, a
        directional light with no direction, a colour or attenuation that is not three finite
        non-negative numbers, a = 0, an unknown `space`, a shadow resolution or softness out of range.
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
    >>> raster.Light(kind="point", position=(0, 2, 1)).position.tolist()
    [0.0, 2.0, 1.0, 1.0]
    >>> raster.Light(position=(0, 0, 1, 0.5))
    Traceback (most recent call last):
    ...
    raster.errors.LightError: Light.position w must be 0 (directional) or 1 (point); got 0.5
    """

    position = _checked_pair("position")
    kind = _checked_pair("kind")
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
                 shadow_resolution=2048, shadow_softness=1.0, kind=None):
        if kind is not None:
            self.kind = kind
        self.position = position
        self.ambient = ambient
        self.diffuse = diffuse
        self.specular = specular
        self.attenuation = attenuation
        self.space = space
        self.shadows = shadows
        self.shadow_resolution = shadow_resolution
        self.shadow_softness = shadow_softness

    def __repr__(self):
        shadows = (f", shadows=True, shadow_resolution={self.shadow_resolution}, "
                   f"shadow_softness={self.shadow_softness}" if self.shadows else "")
        return (f"Light(kind={self.kind!r}, position={self.position.tolist()}, ambient={self.ambient.tolist()}, "
                f"diffuse={self.diffuse.tolist()}, specular={self.specular.tolist()}, "
                f"attenuation={self.attenuation.tolist()}, space={self.space!r}{shadows})")
