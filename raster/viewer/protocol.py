"""The viewer's WebSocket protocol: every message from the browser is checked here, before it touches state.

Browser -> server: one JSON object per text message, at most MAX_MESSAGE bytes,
with a "type" and that type's fields (MESSAGES below). Every message may also
carry "t" (the browser's performance.now() in ms when the input happened,
echoed in the next frame's header to measure latency), "preview" (true while
the user drags: the server may answer with faster, coarser frames and refines
once the motion stops) and "input" (the page's count of the messages it has
sent: echoed in every "state" message, so the page, and a test, can tell the
state, and the frames of its version, that follow all of its input).

  resize     width, height              the canvas size in pixels (ignored with --width/--height)
  orbit      yaw, pitch                 degrees about the up axis and across it (the eye moves up for pitch > 0)
  pan        x, y                       fractions of the view's height (the scene follows the pointer)
  zoom       factor                     > 1 moves away from the target, < 1 toward it
  reset                                 the camera of the input again
  material   object, shading?, model?, shininess?, ambient?, diffuse?, specular?, double_sided?,
             base_color?, metallic?, roughness?, emissive? (a PBRMaterial's: shading "pbr")
  mesh       object, subdivisions?, normals?     rebuild a primitive or reload a mesh file's normals
  light      light, enabled?, kind?, position?, space?, ambient?, diffuse?, specular?, attenuation?, shadows?
             (kind: a row of light_kinds.py; a position's w alone, as the lecture writes it, may change it)
  display    aov?, samples?             what is shown: an AOV the viewer displays (raster/aovs.py: color,
                                        depth, normals, object_id; or an alias); anti-aliasing samples
  ack        seq                        the frame numbered seq is on screen: the next may be sent
  save_image                            answered with a PNG of the current view at full size
  save_scene                            answered with a scene file raster render reproduces

`parse(text)` returns the message as a dict of checked Python values (floats,
ints, bools, str, lists of floats), with the optional common fields filled in;
anything else raises MessageError naming the field and what was expected: an
integer too large for a float (10**400, valid JSON) or out of range in any
field, at any depth, gets the same error as any other value out of range.
Whether an object or light index exists, and the ranges raster itself enforces
(a shininess, an attenuation), are checked by the state, against the scene.

Server -> browser: text messages {"type": "state" | "error" | "file", ...} and
binary frames: a 4-byte big-endian header length, a UTF-8 JSON header, then
the payload: a frame's header says its "format", "jpeg" (a JPEG image, while the view moves) or
"raw" (width x height RGBA8 pixels, rows top first, once it is still); a saved image is a PNG.
`pack_binary(header, payload)` builds one.
A "state" carries "version" (the count of changes applied) and "input" (the
newest "input" handled, or null); a frame's header its "version".
"""

import json
import math
import struct
import sys

from .. import aovs
from ..model.mesh import NORMAL_MODES
from ..model.primitives import SPHERE_NORMALS
from ..pipeline import kernels, light_kinds

# what the "Show" menu lists, and every spelling a display message may use
AOVS = aovs.SHOWN
AOV_SPELLINGS = tuple(name for name, aov in aovs.AOVS.items() if aov.name in AOVS)
LIGHT_KINDS = light_kinds.NAMES
NORMALS = tuple(dict.fromkeys((*SPHERE_NORMALS, *NORMAL_MODES)))  # a primitive's, a mesh file's (the state checks which)
SPACES = ("world", "camera")
# a Material's shadings, and "pbr": back to an object's own glTF material (state.py checks it has one)
SHADINGS = (*kernels.SHADINGS, "pbr")
MODELS = tuple(kernels.MODELS)
MAX_MESSAGE = 64 * 1024
MIN_SIZE, MAX_SIZE = 16, 4096  # canvas pixels per side
MAX_SUBDIVISIONS = 7  # tetra_sphere: 65,536 triangles; icosphere: 327,680
MAX_COORDINATE = 1e12  # light positions, colours and attenuation: finite, and far beyond any useful value


class MessageError(ValueError):
    """A message from the browser that cannot be carried out; the reply names the field and the reason.

    `input`: the message's own "input" number when that much of it could be read (else None), so that
    the refusal, too, can be counted as handled."""

    input = None


class _LongInteger:
    """A JSON integer with more digits than Python converts (sys.get_int_max_str_digits): out of every range."""

    def __init__(self, text):
        self.negative, self.digits = text.startswith("-"), len(text.lstrip("-"))

    def __repr__(self):
        return f"{'a negative' if self.negative else 'an'} integer of {self.digits:,} digits"


def _integer_literal(text):
    limit = sys.get_int_max_str_digits()
    return _LongInteger(text) if limit and len(text.lstrip("-")) > limit else int(text)


def _out_of_range(value):
    return isinstance(value, _LongInteger)


def _number(low, high, *, low_open=False):
    def check(name, value):
        interval = f"{'(' if low_open else '['}{low:g}, {high:g}]"
        if _out_of_range(value):
            raise MessageError(f"{name} must be in {interval}; got {_show(value)}")
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise MessageError(f"{name} must be a number; got {_show(value)}")
        # compared before float(): Python compares an int of any size with a float exactly, and float() of
        # one beyond 1.8e308 raises OverflowError
        below = value <= low if low_open else value < low
        if (isinstance(value, float) and not math.isfinite(value)) or below or value > high:
            raise MessageError(f"{name} must be in {interval}; got {_show(value)}")
        return float(value)
    return check


def _integer(low, high):
    def check(name, value):
        if _out_of_range(value) or isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
            raise MessageError(f"{name} must be an integer from {low} to {high}; got {_show(value)}")
        return value
    return check


def _boolean(name, value):
    if not isinstance(value, bool):
        raise MessageError(f"{name} must be true or false; got {_show(value)}")
    return value


def _choice(names):
    def check(name, value):
        if value not in names or not isinstance(value, str):
            raise MessageError(f"{name} must be one of {', '.join(map(repr, names))}; got {_show(value)}")
        return value
    return check


def _numbers(count, element):
    def check(name, value):
        if not isinstance(value, list) or len(value) != count:
            raise MessageError(f"{name} must be a list of {count} numbers; got {_show(value)}")
        return [element(f"{name}[{i}]", v) for i, v in enumerate(value)]
    return check


_index = _integer(0, 1 << 20)
_colour = _numbers(3, _number(0.0, MAX_COORDINATE))
MAX_INPUT = 1 << 53  # the page's message count: an integer a JavaScript number holds exactly
_common = {"t": _number(0.0, 1e15), "preview": _boolean, "input": _integer(0, MAX_INPUT)}

# type -> (required fields, optional fields); each field name -> its check.
MESSAGES = {
    "resize": ({"width": _integer(MIN_SIZE, MAX_SIZE), "height": _integer(MIN_SIZE, MAX_SIZE)}, {}),
    "orbit": ({}, {"yaw": _number(-360.0, 360.0), "pitch": _number(-180.0, 180.0)}),
    "pan": ({}, {"x": _number(-10.0, 10.0), "y": _number(-10.0, 10.0)}),
    "zoom": ({"factor": _number(0.01, 100.0)}, {}),
    "reset": ({}, {}),
    "material": ({"object": _index}, {
        "shading": _choice(SHADINGS), "model": _choice(MODELS), "shininess": _number(0.0, 1e6, low_open=True),
        "ambient": _colour, "diffuse": _colour, "specular": _colour, "double_sided": _boolean,
        "base_color": _numbers(3, _number(0.0, 1.0)), "metallic": _number(0.0, 1.0), "roughness": _number(0.0, 1.0),
        "emissive": _colour}),
    "mesh": ({"object": _index}, {"subdivisions": _integer(0, MAX_SUBDIVISIONS), "normals": _choice(NORMALS)}),
    "light": ({"light": _index}, {
        "enabled": _boolean, "kind": _choice(LIGHT_KINDS),
        "position": _numbers(4, _number(-MAX_COORDINATE, MAX_COORDINATE)),
        "space": _choice(SPACES), "ambient": _colour, "diffuse": _colour, "specular": _colour,
        "attenuation": _colour, "shadows": _boolean}),
    "display": ({}, {"aov": _choice(AOV_SPELLINGS), "samples": _integer(1, 64)}),
    "ack": ({"seq": _integer(0, 1 << 53)}, {}),
    "save_image": ({}, {}),
    "save_scene": ({}, {}),
}
# Messages that change something only when they carry at least one optional field.
NEEDS_A_FIELD = ("orbit", "pan", "material", "mesh", "light", "display")


def _reject_constant(name):
    raise MessageError(f"{name} is not a number JSON allows")


def parse(text):
    """The checked message in `text` (see the module docstring); raises MessageError."""
    if len(text.encode("utf-8", "surrogatepass")) > MAX_MESSAGE:
        raise MessageError(f"message too long: at most {MAX_MESSAGE} bytes")
    try:
        message = json.loads(text, parse_constant=_reject_constant, parse_int=_integer_literal)
    except MessageError:
        raise
    except (ValueError, RecursionError) as exc:
        raise MessageError(f"not valid JSON: {exc}") from None
    if not isinstance(message, dict):
        raise MessageError(f"a message must be a JSON object with a \"type\"; got {_show(message)}")
    try:
        return _checked(message)
    except MessageError as exc:
        try:
            exc.input = _common["input"]("input", message["input"])
        except (KeyError, MessageError):
            pass
        raise


def _checked(message):
    kind = message.get("type")
    if kind not in MESSAGES or not isinstance(kind, str):
        raise MessageError(f"type must be one of {', '.join(MESSAGES)}; got {_show(kind)}")
    required, optional = MESSAGES[kind]
    valid = {"type", *required, *optional, *_common}
    unknown = [name for name in message if name not in valid]
    if unknown:
        raise MessageError(f"{kind}: unknown field {_show(unknown[0])}; expected "
                           f"{', '.join(sorted(valid - {'type'})) or 'no fields'}")
    checked = {"type": kind, "t": None, "preview": False, "input": None}
    for name, check in {**required, **optional, **_common}.items():
        if name in message:
            checked[name] = check(f"{kind}.{name}", message[name])
        elif name in required:
            raise MessageError(f"{kind}: missing field {name!r}")
    if kind in NEEDS_A_FIELD and not any(name in message for name in optional):
        raise MessageError(f"{kind}: give at least one of {', '.join(optional)}")
    return checked


def pack_binary(header, payload):
    """A binary message: 4-byte big-endian length of the JSON header, the header, the payload."""
    encoded = json.dumps(header, separators=(",", ":")).encode("utf-8")
    return struct.pack(">I", len(encoded)) + encoded + payload


def unpack_binary(data):
    """(header dict, payload bytes) of a message built by pack_binary."""
    (length,) = struct.unpack(">I", data[:4])
    return json.loads(data[4:4 + length].decode("utf-8")), data[4 + length:]


def _show(value):
    if isinstance(value, _LongInteger):
        return repr(value)
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) >= 10 ** 20:
        # str() of an int beyond 4,300 digits raises ValueError; the digit count says enough
        return f"{'a negative' if value < 0 else 'an'} integer of {math.floor(math.log10(abs(value))) + 1} digits"
    try:
        text = (json.dumps(value, default=repr) if isinstance(value, (dict, list, str, bool, type(None)))
                else repr(value))
    except (ValueError, RecursionError):  # holding an integer too long to print, or nested too deeply
        text = f"a {'list' if isinstance(value, list) else 'JSON object'} of {len(value)}"
    return text if len(text) <= 80 else text[:77] + "..."
