"""Lights: point and directional sources of the lighting contract.

position (x, y, z, w): w = 0 is a directional light shining from direction
(x, y, z) (l = normalize(xyz)); w = 1 is a point light at (x, y, z). Each
light has ambient, diffuse and specular RGB intensities (I_a, I_d, I_s) and
distance attenuation (a, b, c): f = min(1, 1 / (a + b d + c d^2)), applied to
point lights only. `space` says where the position lives: "world" (moved into
eye space by the view matrix every frame) or "camera" (already in eye space,
moving with the camera like a headlight).
"""

from .errors import LightError
from .validate import checked, choice, rgb, vector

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


class Light:
    """A point (w = 1) or directional (w = 0) light; every attribute is checked when set."""

    position = checked("position", _position)
    ambient = checked("ambient", lambda v: rgb("Light.ambient", v, LightError))
    diffuse = checked("diffuse", lambda v: rgb("Light.diffuse", v, LightError))
    specular = checked("specular", lambda v: rgb("Light.specular", v, LightError))
    attenuation = checked("attenuation", _attenuation)
    space = checked("space", lambda v: choice("Light.space", v, SPACES, LightError))

    def __init__(self, position=(1.0, 1.0, 1.0, 0.0), ambient=(0.0, 0.0, 0.0), diffuse=(1.0, 1.0, 1.0),
                 specular=(1.0, 1.0, 1.0), attenuation=(1.0, 0.0, 0.0), space="world"):
        self.position = position
        self.ambient = ambient
        self.diffuse = diffuse
        self.specular = specular
        self.attenuation = attenuation
        self.space = space

    @property
    def kind(self):
        """The light's kind, a name of lighting.LIGHT_KINDS: "directional" (w = 0) or "point" (w = 1)."""
        return "directional" if self.position[3] == 0.0 else "point"

    def __repr__(self):
        return (f"Light(position={self.position.tolist()}, ambient={self.ambient.tolist()}, "
                f"diffuse={self.diffuse.tolist()}, specular={self.specular.tolist()}, "
                f"attenuation={self.attenuation.tolist()}, space={self.space!r})")
