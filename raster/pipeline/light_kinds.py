"""Light kinds: the table of the kinds of light, the one list of them.

A Light's `kind` names a row of LIGHT_KIND_TABLE; the row's index is the kind id packed per light
(layout.Lights.kind, by Scene.pack_frame), which lighting.py's `light_terms` branches on. A row says:
  name         Light.kind
  w            the w of the light's homogeneous position, Light.position = (x, y, z, w): 0, (x, y, z) is the
               direction toward the light (packed unit length); 1, the light's position. A Light given
               no kind takes the first row with its position's w, as the lecture writes a light: w = 0
               directional, w = 1 point.
  shadow_maps  how many depth maps its shadows take (shadows.py; the renderer's memory check counts them)
  fit          the function of shadows.py that places them: fit(light, where, bounds, view_from_world,
               clip_from_view) -> [(view_from_world, clip_from_view)], `shadow_maps` of them, `where` the
               light's world-space (x, y, z) (a direction for w = 0)
  contract     its l and f in the lighting contract (lighting.py's module docstring)

Everything else derives its names from here: Light's choices, the scene's packing, the lighting and
shadow branches, the renderer's memory check, scene files (Light's keyword arguments), the command
line's `raster info`, the viewer's light panel and the float64 reference of the tests. A new kind is a
row below and its id, its branch in lighting.light_terms and its branch in tests/reference.py's
`lighting` (the float64 twin the engine is tested against); a fit function in shadows.py if none of
those there places its maps; and for parameters of its own (a spot light's axis and cone), their
attributes in model/light.py and their packing in model/scene.py and layout.Lights.
"""

from typing import NamedTuple


class LightKind(NamedTuple):
    name: str         # Light.kind
    w: float          # its position's w: 0 a direction toward the light, 1 a point
    shadow_maps: int  # depth maps of its shadows
    fit: str          # the function of shadows.py placing them
    contract: str     # l and f (lighting.py)


LIGHT_KIND_TABLE = (
    LightKind("directional", 0.0, 1, "directional_map", "l = its direction, f = 1"),
    LightKind("point", 1.0, 6, "cube_maps",
              "l = normalize(position - P), d = |position - P|, f = min(1, 1 / (a + b d + c d^2))"),
)
# Light.kind -> kind id, and -> its row
LIGHT_KINDS = {kind.name: i for i, kind in enumerate(LIGHT_KIND_TABLE)}
KINDS = {kind.name: kind for kind in LIGHT_KIND_TABLE}
NAMES = tuple(KINDS)
DIRECTIONAL, POINT = (LIGHT_KINDS[name] for name in ("directional", "point"))
# A position's w -> the kind of a Light given none: the first row with that w
KIND_OF_W = {kind.w: kind.name for kind in reversed(LIGHT_KIND_TABLE)}
