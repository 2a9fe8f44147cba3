"""The peer: a raster.Scene drawn by Mesa's llvmpipe through moderngl on EGL.

The GLSL below implements raster's lighting contract (raster/pipeline/shading.py) for every shading kernel:
flat (one colour per triangle, lit at the eye-space centroid with the geometric normal), gouraud (lit
per vertex, colour interpolated), phong (position and normal interpolated, the normal renormalised,
lit per fragment), unlit, normals and depth; and the modulated variants that draw an object with a
texture or vertex colours, by tests/reference.py's contract: the texel T and vertex colour C multiply
k_a and k_d, never k_s (phong: C T at the fragment; gouraud: C at the vertices, T at the fragment;
flat: the mean C, T at the fragment; unlit: k_d C T). It reads the scene's public objects and the
matrices, materials and eye-space lights of `Scene.pack_frame`, so both renderers draw the same numbers.

Textures: each distinct Texture is one GL texture, GL_RGBA8 (GL_SRGB8_ALPHA8 for color_space="srgb":
decoded to linear before filtering, as raster does), every mipmap level raster built uploaded with its
own glTexImage2D(level=k) rather than glGenerateMipmap, so that only the sampling is compared. Filters:
nearest GL_NEAREST and bilinear GL_LINEAR (both on level 0 alone: GL_TEXTURE_MAX_LEVEL 0), trilinear
GL_LINEAR_MIPMAP_LINEAR minification and GL_LINEAR magnification; wraps repeat, clamp and mirror
GL_REPEAT, GL_CLAMP_TO_EDGE and GL_MIRRORED_REPEAT. llvmpipe samples its own way within what OpenGL
allows (SAMPLING_DIFFERENCES, SRGB_DIFFERENCES), so textured colours agree less closely than lit ones.

Frames go to an RGBA8 colour buffer (GL_SRGB8_ALPHA8 with GL_FRAMEBUFFER_SRGB for color_space="srgb")
with a 24-bit depth buffer: GL_LESS, back faces culled unless the object is double-sided, round(255
clamp(c, 0, 1)), sRGB-encoded or not. One frame is clear + draw + glReadPixels into a numpy array; with
samples=4 the draw goes to a 4x multisample colour and depth buffer, resolved by glBlitFramebuffer into
a single-sample one (an sRGB resolve averages in linear light) before the read, all inside the frame.
glClipControl(GL_UPPER_LEFT) makes window y run down, as raster's rows do: the image needs no flip, and
llvmpipe's 4x sample positions, the standard ones (checked against rasterize.SAMPLE_POSITIONS), fall
where raster's do (with GL's default lower-left origin they are mirrored top to bottom). The static
buffers and textures are uploaded once by `Peer.prepare`, as a warm Renderer keeps its buffers.

Every object is one draw call, its record bound as a uniform block, by a program compiled for its
kernel, the scene's light count and whether it is textured: values uniform over a draw let llvmpipe
load them once per SIMD batch. (A single program that indexed a storage buffer by a per-vertex object
id and branched on the kernel per fragment drew the standard scenes 2-5x slower.)

Its contract is bench/peers.py's, with colours compared (`compares_colour`): the shading is raster's.
Other peers in the process (pyrender) make their own EGL contexts current, so this one makes its
context current around everything it does on the GPU. The GL entry points moderngl does not wrap
(glClipControl, glTexImage2D of a level, the texture parameters, glBlitFramebuffer of colour alone,
glGetMultisamplefv) are called through ctypes, with addresses from eglGetProcAddress.
"""

import ctypes
import os

import numpy as np

from raster.pipeline.kernels import MODELS
from raster.pipeline.light_kinds import NAMES as LIGHT_KIND_NAMES, POINT
from raster.pipeline.rasterize import SAMPLE_POSITIONS
from raster.pipeline.kernels import KERNEL_TABLE, KERNELS, MODULATED, MODULATED_KERNELS, SHADINGS
from raster.model.texture import FILTERS, WRAPS

# Vertex layout: object-space position, normal (a flat object's vertices carry the face's
# unnormalised geometric normal instead), the face centroid (read by flat objects only) and, in a
# scene with modulated objects, texture coordinates and vertex colour (a flat object's: the mean of its
# face's three; 1 for a mesh without colours).
VERTEX = [("position", "<f4", 3), ("normal", "<f4", 3), ("centroid", "<f4", 3)]
MODULATED_VERTEX = VERTEX + [("uv", "<f4", 2), ("colour", "<f4", 3)]
OBJECT_BYTES = 256
SAMPLE_COUNTS = (1, 4)  # llvmpipe's (GL_MAX_SAMPLES is 4)

# OpenGL enums moderngl does not name
GL_TEXTURE_2D, GL_TEXTURE0 = 0x0DE1, 0x84C0
GL_RGBA, GL_UNSIGNED_BYTE, GL_RGBA8, GL_SRGB8_ALPHA8 = 0x1908, 0x1401, 0x8058, 0x8C43
GL_TEXTURE_MIN_FILTER, GL_TEXTURE_MAG_FILTER, GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T = 0x2801, 0x2800, 0x2802, 0x2803
GL_TEXTURE_BASE_LEVEL, GL_TEXTURE_MAX_LEVEL = 0x813C, 0x813D
GL_NEAREST, GL_LINEAR, GL_LINEAR_MIPMAP_LINEAR = 0x2600, 0x2601, 0x2703
GL_REPEAT, GL_CLAMP_TO_EDGE, GL_MIRRORED_REPEAT = 0x2901, 0x812F, 0x8370
GL_FRAMEBUFFER_SRGB, GL_READ_FRAMEBUFFER, GL_DRAW_FRAMEBUFFER, GL_COLOR_BUFFER_BIT = 0x8DB9, 0x8CA8, 0x8CA9, 0x4000
GL_UPPER_LEFT, GL_NEGATIVE_ONE_TO_ONE, GL_SAMPLE_POSITION, GL_SAMPLES = 0x8CA2, 0x935E, 0x8E50, 0x80A9

# raster's texture filters and wraps (raster/model/texture.py) as OpenGL's: (min filter, mag filter, mipmapped)
GL_FILTERS = {"nearest": (GL_NEAREST, GL_NEAREST, False), "bilinear": (GL_LINEAR, GL_LINEAR, False),
              "trilinear": (GL_LINEAR_MIPMAP_LINEAR, GL_LINEAR, True)}
GL_WRAPS = {"repeat": GL_REPEAT, "clamp": GL_CLAMP_TO_EDGE, "mirror": GL_MIRRORED_REPEAT}
assert set(GL_FILTERS) == set(FILTERS) and set(GL_WRAPS) == set(WRAPS), "a filter or wrap mode without GL's"

_DEFINES = "".join(f"#define {name.upper()} {value}\n" for name, value in KERNELS.items())
_DEFINES += "".join(f"#define {name.upper()}_MODULATED {value}\n" for name, value in MODULATED_KERNELS.items())
_DEFINES += "".join(f"#define MODEL_{name.upper().replace('-', '_')} {value}\n" for name, value in MODELS.items())

# std140 blocks. Object: ambient.w holds the shininess, specular.w the sign of the determinant of
# view_from_object's 3x3 (a mirrored object's geometric normal flips), mode is (kernel, model,
# double-sided, object index).
_BUFFERS = """
layout(std140, binding = 0) uniform Object {
    mat4 clip_from_object;
    mat4 view_from_object;
    mat4 normal_from_object;
    vec4 ambient;
    vec4 diffuse;
    vec4 specular;
    ivec4 mode;
};
struct Light {
    vec4 position;
    vec4 ambient;
    vec4 diffuse;
    vec4 specular;
    vec4 attenuation;
};
layout(std140, binding = 1) uniform Lights { Light lights[max(LIGHTS, 1)]; };
"""

# lit_parts: the k_a, k_d part of the lighting (ad) and its k_s part (sp) apart, for the modulated kernels
_LIGHTING = """
void lit_parts(vec3 p, vec3 n, out vec3 ad, out vec3 sp) {
    vec3 v = normalize(-p);
    ad = vec3(0.0);
    sp = vec3(0.0);
    for (int i = 0; i < LIGHTS; ++i) {
        vec4 position = lights[i].position;
        vec3 l;
        float f = 1.0;
        if (position.w == 0.0) {  // light kind directional
            l = normalize(position.xyz);
        } else {  // light kind point
            vec3 to_light = position.xyz - p;
            float d = length(to_light);
            l = to_light / d;
            vec3 a = lights[i].attenuation.xyz;
            f = min(1.0, 1.0 / (a.x + a.y * d + a.z * d * d));
        }
        float ln = dot(l, n);
        float s = 0.0;
        if (ln >= 0.0) {
            float base = 0.0;
            if (mode.y == MODEL_BLINN_PHONG) {
                base = dot(n, normalize(l + v));
            } else if (mode.y == MODEL_PHONG) {
                base = dot(2.0 * ln * n - l, v);
            }
            if (base > 0.0) {
                s = pow(base, ambient.w);
            }
        }
        ad += ambient.rgb * lights[i].ambient.rgb + f * diffuse.rgb * lights[i].diffuse.rgb * max(ln, 0.0);
        sp += f * specular.rgb * lights[i].specular.rgb * s;
    }
}
vec3 lit(vec3 p, vec3 n) {
    vec3 ad, sp;
    lit_parts(p, n, ad, sp);
    return ad + sp;
}
"""

# Every program computes gl_Position with this same invariant expression, so the object-id pass
# covers exactly the pixels the colour pass does.
_POSITION = """
in vec3 in_position;
invariant gl_Position;
void place() {
    gl_Position = clip_from_object * vec4(in_position, 1.0);
}
"""

# A modulated kernel's vertex_front/back and face_front/back carry the k_a, k_d part times the vertex
# colour, and specular_front/back the k_s part; an unmodulated one's the whole colour.
_VERTEX = """
in vec3 in_normal;
in vec3 in_centroid;
in vec2 in_uv;
in vec3 in_colour;
out vec3 eye_position;
out vec3 eye_normal;
out vec2 uv;
out vec3 vertex_colour;
out vec3 vertex_front;
out vec3 vertex_back;
out vec3 specular_front;
out vec3 specular_back;
flat out vec3 face_front;
flat out vec3 face_back;
flat out vec3 face_specular_front;
flat out vec3 face_specular_back;
void main() {
    place();
    eye_position = (view_from_object * vec4(in_position, 1.0)).xyz;
    eye_normal = normalize(mat3(normal_from_object) * in_normal);
#if MODULATED
    uv = in_uv;
    vertex_colour = in_colour;
#endif
#if KERNEL == GOURAUD
    vertex_front = lit(eye_position, eye_normal);
    vertex_back = mode.z != 0 ? lit(eye_position, -eye_normal) : vec3(0.0);
#elif KERNEL == GOURAUD_MODULATED
    lit_parts(eye_position, eye_normal, vertex_front, specular_front);
    vertex_front *= in_colour;
    vertex_back = specular_back = vec3(0.0);
    if (mode.z != 0) {
        lit_parts(eye_position, -eye_normal, vertex_back, specular_back);
        vertex_back *= in_colour;
    }
#elif KERNEL == FLAT || KERNEL == FLAT_MODULATED
    vec3 centre = (view_from_object * vec4(in_centroid, 1.0)).xyz;
    vec3 normal = eye_normal * specular.w;
#if KERNEL == FLAT
    face_front = lit(centre, normal);
    face_back = mode.z != 0 ? lit(centre, -normal) : vec3(0.0);
#else
    lit_parts(centre, normal, face_front, face_specular_front);
    face_front *= in_colour;
    face_back = face_specular_back = vec3(0.0);
    if (mode.z != 0) {
        lit_parts(centre, -normal, face_back, face_specular_back);
        face_back *= in_colour;
    }
#endif
#endif
}
"""

_FRAGMENT = """
in vec3 eye_position;
in vec3 eye_normal;
in vec2 uv;
in vec3 vertex_colour;
in vec3 vertex_front;
in vec3 vertex_back;
in vec3 specular_front;
in vec3 specular_back;
flat in vec3 face_front;
flat in vec3 face_back;
flat in vec3 face_specular_front;
flat in vec3 face_specular_back;
#if TEXTURED
layout(binding = 0) uniform sampler2D diffuse_map;
#endif
layout(location = 0) out vec4 out_colour;
void main() {
    float facing = gl_FrontFacing ? 1.0 : -1.0;
#if TEXTURED
    vec3 texel = texture(diffuse_map, uv).rgb;
#else
    vec3 texel = vec3(1.0);
#endif
#if KERNEL == PHONG
    vec3 colour = lit(eye_position, normalize(eye_normal) * facing);
#elif KERNEL == PHONG_MODULATED
    vec3 ad, sp;
    lit_parts(eye_position, normalize(eye_normal) * facing, ad, sp);
    vec3 colour = texel * vertex_colour * ad + sp;
#elif KERNEL == GOURAUD
    vec3 colour = gl_FrontFacing ? vertex_front : vertex_back;
#elif KERNEL == GOURAUD_MODULATED
    vec3 colour = gl_FrontFacing ? texel * vertex_front + specular_front : texel * vertex_back + specular_back;
#elif KERNEL == FLAT
    vec3 colour = gl_FrontFacing ? face_front : face_back;
#elif KERNEL == FLAT_MODULATED
    vec3 colour = gl_FrontFacing ? texel * face_front + face_specular_front : texel * face_back + face_specular_back;
#elif KERNEL == UNLIT
    vec3 colour = diffuse.rgb;
#elif KERNEL == UNLIT_MODULATED
    vec3 colour = diffuse.rgb * vertex_colour * texel;
#elif KERNEL == NORMALS
    vec3 colour = 0.5 * normalize(eye_normal) * facing + 0.5;
#elif KERNEL == DEPTH
    vec3 colour = vec3(gl_FragCoord.z);
#else
#error a kernel of raster's KERNEL_TABLE that the llvmpipe peer does not draw
#endif
    out_colour = vec4(colour, 1.0);
}
"""

# what the GLSL above draws (its fragment shader's branches); prepare() refuses a scene with another kernel
# or model (a new row of raster's tables, until its branch is written here), rather than drawing Phong
GLSL_KERNELS = tuple(kernel.name for kernel in KERNEL_TABLE
                     if not kernel.modulated and f"KERNEL == {kernel.name.upper()}\n" in _FRAGMENT)
GLSL_MODULATED_KERNELS = tuple(kernel.name for kernel in KERNEL_TABLE
                               if kernel.modulated and f"KERNEL == {kernel.name.upper()}_MODULATED\n" in _FRAGMENT)
GLSL_MODELS = tuple(name for name in MODELS if f"MODEL_{name.upper().replace('-', '_')}" in _LIGHTING)
# the light kinds lit_parts draws, by the marks of its branches (w = 0 directional, else point)
GLSL_LIGHT_KINDS = tuple(name for name in LIGHT_KIND_NAMES if f"// light kind {name}\n" in _LIGHTING)

_ID_VERTEX = """
void main() {
    place();
}
"""

# id_colour(object index) (0: background)
_ID_FRAGMENT = """
layout(location = 0) out vec4 out_colour;
void main() {
    int id = mode.w + 1;
    out_colour = vec4(float(id & 255), float((id >> 8) & 255), float((id >> 16) & 255), 255.0) / 255.0;
}
"""



def casts_shadows(scene):
    """Does a light of `scene` cast shadows (which no peer draws: the frame would not be raster's)?"""
    return any(light.shadows for light in scene.lights)

class PeerUnavailable(RuntimeError):
    """The peer cannot run on this machine; the message says why."""


class PeerCannotDraw(ValueError):
    """The scene is outside what the peer can draw; the message says what of it."""


def id_colour(o):
    """Object o's colour in an object-id pass: o + 1 in the red, green and blue bytes (0: background)."""
    return (o + 1) & 255, ((o + 1) >> 8) & 255, ((o + 1) >> 16) & 255


def object_ids(pixels):
    """The object index each pixel of an id pass's (H, W, 3+) uint8 image shows, (H, W) int32, -1: background."""
    pixels = pixels.astype(np.int32)
    return pixels[:, :, 0] + (pixels[:, :, 1] << 8) + (pixels[:, :, 2] << 16) - 1



# What of the sampling llvmpipe does its own way, within what OpenGL allows: said under the table for a
# textured scene
SAMPLING_DIFFERENCES = (
    "textures sampled as llvmpipe samples them: one level of detail per 2x2 pixel quad, from the "
    "differences of (u, v) across the quad and a piecewise-linear log2 (raster: per pixel, from the exact "
    "derivatives), bilinear weights of 8 bits, (u, v) in float32")
SRGB_DIFFERENCES = (
    "sRGB converted by llvmpipe's approximations: texels decoded within 0.0012 of the exact linear value, "
    "colours encoded within about 0.13 of a level (a level off on 7% of values)")


class _GL:
    """The OpenGL entry points moderngl does not wrap, through ctypes: call them with the context current.

    Their addresses come from eglGetProcAddress, which gives core GL functions too (EGL 1.5), dispatched
    by libglvnd to the current context.
    """

    _u, _i = ctypes.c_uint, ctypes.c_int
    SIGNATURES = {
        "glClipControl": (_u, _u),
        "glActiveTexture": (_u,),
        "glBindTexture": (_u, _u),
        "glTexImage2D": (_u, _i, _i, _i, _i, _i, _u, _u, ctypes.c_void_p),
        "glTexParameteri": (_u, _u, _i),
        "glBindFramebuffer": (_u, _u),
        "glBlitFramebuffer": (_i, _i, _i, _i, _i, _i, _i, _i, _u, _u),
        "glGetIntegerv": (_u, ctypes.POINTER(_i)),
        "glGetMultisamplefv": (_u, _u, ctypes.POINTER(ctypes.c_float)),
    }

    def __init__(self):
        try:
            egl = ctypes.CDLL("libEGL.so.1")
        except OSError as exc:
            raise PeerUnavailable(f"cannot load libEGL.so.1 for the GL calls moderngl does not wrap: {exc}") from None
        egl.eglGetProcAddress.restype = ctypes.c_void_p
        egl.eglGetProcAddress.argtypes = [ctypes.c_char_p]
        for name, arguments in self.SIGNATURES.items():
            address = egl.eglGetProcAddress(name.encode())
            if not address:
                raise PeerUnavailable(f"EGL gives no {name}")
            setattr(self, name, ctypes.CFUNCTYPE(None, *arguments)(address))

    def integer(self, name):
        value = ctypes.c_int()
        self.glGetIntegerv(name, ctypes.byref(value))
        return value.value

    def sample_positions(self):
        """The bound draw framebuffer's sample positions, (samples, 2) in pixels from the window-space origin."""
        position = (ctypes.c_float * 2)()
        positions = []
        for i in range(self.integer(GL_SAMPLES)):
            self.glGetMultisamplefv(GL_SAMPLE_POSITION, i, position)
            positions.append(tuple(position))
        return np.array(positions).reshape(-1, 2)


def _source(kernel, lights, textured, *parts):
    modulated = int(kernel in MODULATED)
    return (f"#version 430\n{_DEFINES}#define KERNEL {kernel}\n#define LIGHTS {lights}\n"
            f"#define MODULATED {modulated}\n#define TEXTURED {int(textured)}\n" + "".join(parts))


class Peer:
    """An llvmpipe context; `prepare(scene, width, height, samples, color_space)` gives a PeerScene to draw."""

    name = "llvmpipe"
    compares_colour = True

    def __init__(self):
        # llvmpipe reads these when the driver loads, at context creation: software rendering even
        # where EGL would pick a GPU, with the thread count the benchmark fixes for the peer.
        os.environ["LIBGL_ALWAYS_SOFTWARE"] = "1"
        os.environ["LP_NUM_THREADS"] = "2"
        try:
            import moderngl
        except ImportError:
            raise PeerUnavailable("moderngl is not installed (pip install -e '.[peers]')") from None
        self.moderngl = moderngl
        try:
            self.ctx = moderngl.create_standalone_context(backend="egl", require=450)
        except Exception as exc:  # glcontext reports a missing libEGL or driver in many ways
            raise PeerUnavailable(f"no OpenGL 4.5 context through EGL: {exc}") from None
        self.renderer = self.ctx.info["GL_RENDERER"]
        if "llvmpipe" not in self.renderer:
            raise PeerUnavailable(f"EGL gave {self.renderer!r}, not Mesa's llvmpipe")
        self.version = f"{self.renderer}, OpenGL {self.ctx.info['GL_VERSION']}, moderngl {moderngl.__version__}"
        self.threads = f"LP_NUM_THREADS={os.environ['LP_NUM_THREADS']}"
        self.gl = _GL()
        with self.ctx:
            # window y down, as raster's rows (see the module docstring); a triangle's facing is kept
            self.gl.glClipControl(GL_UPPER_LEFT, GL_NEGATIVE_ONE_TO_ONE)
            self.ctx.front_face = "ccw"
            self.ctx.cull_face = "back"
            self.ctx.depth_func = "<"
        self._programs = {}
        self._sample_checks = {}

    def check_samples(self, samples):
        """Why llvmpipe's `samples`-sample frames cannot be compared with raster's, or None when they can:
        its sample positions must be raster's (checked once per count on a small multisample framebuffer)."""
        if samples == 1:
            return None
        if samples not in self._sample_checks:
            with self.ctx:
                fbo = self.ctx.framebuffer(color_attachments=[self.ctx.renderbuffer((8, 8), samples=samples)])
                fbo.use()
                positions = self.gl.sample_positions()
                for item in (fbo, *fbo.color_attachments):
                    item.release()
            expected = np.array(SAMPLE_POSITIONS[samples]) / 16.0
            same = positions.shape == expected.shape and np.allclose(positions, expected)
            self._sample_checks[samples] = None if same else (
                f"llvmpipe's {len(positions)} sample positions {positions.tolist()} are not raster's "
                f"{expected.tolist()}")
        return self._sample_checks[samples]

    def program(self, kernel, lights, textured):
        """The colour program of shading kernel id `kernel` for `lights` lights, sampling a texture or not
        (compiled once)."""
        key = (kernel, lights, textured)
        if key not in self._programs:
            self._programs[key] = self.ctx.program(
                vertex_shader=_source(kernel, lights, textured, _BUFFERS, _LIGHTING, _POSITION, _VERTEX),
                fragment_shader=_source(kernel, lights, textured, _BUFFERS, _LIGHTING, _FRAGMENT))
        return self._programs[key]

    def id_program(self):
        if "id" not in self._programs:
            self._programs["id"] = self.ctx.program(
                vertex_shader=_source(-1, 0, False, _BUFFERS, _POSITION, _ID_VERTEX),
                fragment_shader=_source(-1, 0, False, _BUFFERS, _ID_FRAGMENT))
        return self._programs["id"]

    def prepare(self, scene, width, height, samples=1, color_space="linear"):
        """The scene uploaded for frames of width x height, drawn with `samples` samples per pixel (1 or 4)
        in `color_space` ("linear" or "srgb"), raster.Renderer's options."""
        if samples not in SAMPLE_COUNTS:
            raise PeerCannotDraw(f"llvmpipe multisamples 4x only (GL_MAX_SAMPLES = 4); samples={samples} asked")
        if color_space not in ("linear", "srgb"):
            raise PeerCannotDraw(f"unknown color_space {color_space!r}")
        reason = self.check_samples(samples)
        if reason:
            raise PeerCannotDraw(reason)
        if casts_shadows(scene):
            raise PeerCannotDraw("its lights cast shadows: this peer draws no shadow maps")
        check_materials(scene)
        with self.ctx:
            try:
                return PeerScene(self, scene, width, height, samples, color_space == "srgb")
            except self.moderngl.Error as exc:
                raise PeerCannotDraw(f"llvmpipe failed on this scene: {exc}") from None


def check_materials(scene):
    """Raise PeerCannotDraw for a material whose kernel or reflection model, or a light whose kind, the GLSL
    here does not draw."""
    for light in scene.lights:
        if light.kind not in GLSL_LIGHT_KINDS:
            raise PeerCannotDraw(f"no GLSL for light kind {light.kind!r}")
    for obj in scene.objects:
        if obj.material.shading not in SHADINGS:  # a PBRMaterial's "pbr"
            raise PeerCannotDraw(f"no GLSL for shading {obj.material.shading!r} (glTF's PBR material)")
        modulated = obj.mesh.colors is not None or obj.material.diffuse_texture is not None
        kernels = GLSL_MODULATED_KERNELS if modulated and obj.material.shading in MODULATED_KERNELS else GLSL_KERNELS
        if obj.material.shading not in kernels or obj.material.model not in GLSL_MODELS:
            raise PeerCannotDraw(f"no GLSL for shading {obj.material.shading!r} with model {obj.material.model!r}")


def _object_records(frame):
    """The Object blocks: one OBJECT_BYTES std140 record per object, from a layout.FrameData."""
    transforms, materials = frame.transforms, frame.materials
    count = len(materials.kernel)
    records = np.zeros((count, OBJECT_BYTES // 4), dtype=np.float32)
    # GLSL matrices are column-major: store each transposed
    records[:, 0:16] = transforms.clip_from_object.transpose(0, 2, 1).reshape(count, 16)
    records[:, 16:32] = transforms.view_from_object.transpose(0, 2, 1).reshape(count, 16)
    normal = np.zeros((count, 4, 4))
    normal[:, :3, :3] = transforms.normal_from_object
    records[:, 32:48] = normal.transpose(0, 2, 1).reshape(count, 16)
    records[:, 48:51] = materials.ambient
    records[:, 51] = materials.shininess
    records[:, 52:55] = materials.diffuse
    records[:, 56:59] = materials.specular
    records[:, 59] = np.where(np.linalg.det(transforms.view_from_object[:, :3, :3]) < 0, -1.0, 1.0)
    mode = records[:, 60:64].view(np.int32)
    mode[:, 0] = materials.kernel
    mode[:, 1] = materials.model
    mode[:, 2] = materials.double_sided
    mode[:, 3] = np.arange(count)
    return records


def _light_records(lights):
    """The Lights block from a layout.Lights: position (w = 0 directional, 1 point), ambient, diffuse,
    specular, attenuation as vec4s (one unused record if there are no lights)."""
    count = len(lights.kind)
    records = np.zeros((max(count, 1), 20), dtype=np.float32)
    records[:count, 0:3] = lights.position
    records[:count, 3] = lights.kind == POINT
    for k, values in enumerate((lights.ambient, lights.diffuse, lights.specular, lights.attenuation)):
        records[:count, 4 + 4 * k:7 + 4 * k] = values
    return records


def _vertices(scene, frame, layout):
    """(vertices of `layout`, indices, per-object (first index, index count)) for every object in draw order."""
    vertex_parts, index_parts, spans = [], [], []
    base = first = 0
    fields = [name for name, _, _ in layout]
    for o, item in enumerate(scene.objects):
        mesh = item.mesh
        uv = mesh.uv if mesh.uv is not None else np.zeros((len(mesh.positions), 2))
        colours = mesh.colors[:, :3] if mesh.colors is not None else np.ones((len(mesh.positions), 3))
        if frame.materials.kernel[o] in (KERNELS["flat"], MODULATED_KERNELS["flat"]):
            # three vertices of its own per face, carrying the face's geometric normal, centroid and mean colour
            corners = mesh.positions[mesh.faces]
            positions = corners.reshape(-1, 3)
            normals = np.repeat(np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]), 3, axis=0)
            centroids = np.repeat(corners.mean(axis=1), 3, axis=0)
            uv = uv[mesh.faces].reshape(-1, 2)
            colours = np.repeat(colours[mesh.faces].mean(axis=1), 3, axis=0)
            faces = np.arange(len(positions), dtype=np.int64).reshape(-1, 3)
        else:
            positions, normals, centroids, faces = mesh.positions, mesh.normals, mesh.positions, mesh.faces
        part = np.empty(len(positions), dtype=layout)
        values = {"position": positions, "normal": normals, "centroid": centroids, "uv": uv, "colour": colours}
        for name in fields:
            part[name] = values[name]
        vertex_parts.append(part)
        index_parts.append((faces.astype(np.int64) + base).astype(np.uint32).ravel())
        spans.append((first, faces.size))
        base += len(positions)
        first += faces.size
    return (np.concatenate(vertex_parts + [np.empty(0, layout)]),
            np.concatenate(index_parts + [np.empty(0, np.uint32)]), spans)


class PeerScene:
    """One scene's buffers, textures and draw calls at width x height, uploaded once."""

    def __init__(self, peer, scene, width, height, samples, srgb):
        moderngl = peer.moderngl
        ctx = self.ctx = peer.ctx
        self.gl = peer.gl
        self.notes = ()
        self._triangles = moderngl.TRIANGLES
        self.width, self.height = width, height
        self.srgb = srgb
        frame = scene.pack_frame(width, height)
        modulated = bool(np.isin(frame.materials.kernel, MODULATED).any())
        layout = MODULATED_VERTEX if modulated else VERTEX
        vertices, indices, spans = _vertices(scene, frame, layout)
        self._objects = ctx.buffer(_object_records(frame).tobytes())
        self._lights = ctx.buffer(_light_records(frame.lights).tobytes())
        self.fbo = ctx.framebuffer(color_attachments=[self._colour_buffer(0)],
                                   depth_attachment=ctx.depth_renderbuffer((width, height)))
        self._gl = [self._objects, self._lights, self.fbo, *self.fbo.color_attachments, self.fbo.depth_attachment]
        # the colour pass draws here: the multisample buffers, resolved into fbo, or fbo itself
        self._target = self.fbo
        if samples > 1:
            self._target = ctx.framebuffer(color_attachments=[self._colour_buffer(samples)],
                                           depth_attachment=ctx.depth_renderbuffer((width, height), samples=samples))
            self._gl += [self._target, *self._target.color_attachments, self._target.depth_attachment]
        self.background = tuple(float(c) for c in scene.background)
        self._pixels = np.empty((height, width, 4), dtype=np.uint8)
        self.draws, self.id_draws = [], []
        textures = self._upload_textures(scene)
        self.notes = (((SAMPLING_DIFFERENCES,) if any(t is not None for t in textures) else ())
                      + ((SRGB_DIFFERENCES,) if srgb else ()))
        if not len(indices):
            return
        vbo, ibo = ctx.buffer(vertices.tobytes()), ctx.buffer(indices.tobytes())
        vaos = {}
        lights = len(frame.lights.kind)
        materials = frame.materials
        # one draw per object, its uniform block bound at its record
        for o, (first, count) in enumerate(spans):
            if count == 0:
                continue
            flags = moderngl.DEPTH_TEST | (0 if materials.double_sided[o] else moderngl.CULL_FACE)
            kernel = int(materials.kernel[o])
            texture = textures[o] if kernel in MODULATED else None
            for draws, program, bound in ((self.draws, peer.program(kernel, lights, texture is not None), texture),
                                          (self.id_draws, peer.id_program(), None)):
                if program.glo not in vaos:
                    vaos[program.glo] = self._vertex_array(program, vbo, ibo, layout)
                draws.append((vaos[program.glo], first, count, flags, o * OBJECT_BYTES, bound))
        self._gl += list(vaos.values()) + [vbo, ibo]

    def _colour_buffer(self, samples):
        """A colour attachment: an RGBA8 renderbuffer, or for sRGB output an SRGB8_ALPHA8 texture (moderngl
        gives a renderbuffer no internal format of one's choosing)."""
        size = (self.width, self.height)
        if self.srgb:
            return self.ctx.texture(size, 4, samples=samples, internal_format=GL_SRGB8_ALPHA8)
        return self.ctx.renderbuffer(size, components=4, samples=samples)

    def _upload_textures(self, scene):
        """Each object's GL texture (None for none), one uploaded per distinct Texture."""
        uploaded, textures = {}, []
        for item in scene.objects:
            texture = item.material.diffuse_texture
            if texture is not None and id(texture) not in uploaded:
                uploaded[id(texture)] = self._texture(texture)
                self._gl.append(uploaded[id(texture)])
            textures.append(None if texture is None else uploaded[id(texture)])
        return textures

    def _texture(self, texture):
        """A GL texture holding `texture`'s mipmap as raster built it, sampled by its filter and wrap."""
        gl = self.gl
        internal = GL_SRGB8_ALPHA8 if self.srgb else GL_RGBA8
        minify, magnify, mipmapped = GL_FILTERS[texture.filter]
        levels = texture.level_count if mipmapped else 1
        result = self.ctx.texture((texture.width, texture.height), 4, internal_format=internal)
        gl.glActiveTexture(GL_TEXTURE0)
        gl.glBindTexture(GL_TEXTURE_2D, result.glo)
        for k in range(levels):
            height, width = (int(n) for n in texture.level_shape[k])
            start = int(texture.level_offsets[k])
            # raster's levels are stored as glTexImage2D takes them: rows from the bottom (v = 0)
            texels = np.ascontiguousarray(texture.texels[start:start + width * height])
            gl.glTexImage2D(GL_TEXTURE_2D, k, internal, width, height, 0, GL_RGBA, GL_UNSIGNED_BYTE, texels.ctypes.data)
        for name, value in ((GL_TEXTURE_MIN_FILTER, minify), (GL_TEXTURE_MAG_FILTER, magnify),
                            (GL_TEXTURE_WRAP_S, GL_WRAPS[texture.wrap]), (GL_TEXTURE_WRAP_T, GL_WRAPS[texture.wrap]),
                            (GL_TEXTURE_BASE_LEVEL, 0), (GL_TEXTURE_MAX_LEVEL, levels - 1)):
            gl.glTexParameteri(GL_TEXTURE_2D, name, value)
        return result

    def _vertex_array(self, program, vbo, ibo, layout):
        """A vertex array binding the attributes `program` uses, the others skipped as padding."""
        attributes = [(f"in_{name}", count) for name, _, count in layout]
        used = [name for name, _ in attributes if name in program]
        formats = [f"{count}f" if name in program else f"{4 * count}x" for name, count in attributes]
        return self.ctx.vertex_array(program, [(vbo, " ".join(formats), *used)], index_buffer=ibo,
                                     index_element_size=4)

    def _draw(self, draws, clear, colour_pass):
        ctx, gl = self.ctx, self.gl
        with ctx:
            target = self._target if colour_pass else self.fbo
            # sRGB encoding (and an sRGB resolve) for the colour pass; the id pass writes its bytes as they are
            if self.srgb and colour_pass:
                ctx.enable_direct(GL_FRAMEBUFFER_SRGB)
            else:
                ctx.disable_direct(GL_FRAMEBUFFER_SRGB)
            target.use()
            self._lights.bind_to_uniform_block(1)
            target.clear(*clear, depth=1.0)
            flags = None
            for vao, first, count, wanted, offset, texture in draws:
                if wanted != flags:
                    ctx.enable_only(wanted)
                    flags = wanted
                self._objects.bind_to_uniform_block(0, offset=offset, size=OBJECT_BYTES)
                if texture is not None:
                    texture.use(0)
                vao.render(self._triangles, vertices=count, first=first)
            if target is not self.fbo:
                # the resolve: each pixel the average of its samples
                gl.glBindFramebuffer(GL_READ_FRAMEBUFFER, target.glo)
                gl.glBindFramebuffer(GL_DRAW_FRAMEBUFFER, self.fbo.glo)
                gl.glBlitFramebuffer(0, 0, self.width, self.height, 0, 0, self.width, self.height,
                                     GL_COLOR_BUFFER_BIT, GL_NEAREST)
            # window y runs down (glClipControl): the first row read is the top one
            self.fbo.read_into(self._pixels, components=4)
        return self._pixels

    def render(self):
        """Draw one frame; returns the colour image (H, W, 3) uint8, row 0 at the top.

        The array is a view of a buffer the next call overwrites.
        """
        return self._draw(self.draws, self.background + (0.0,), True)[:, :, :3]

    def alpha(self):
        """The last frame's alpha: the share of each pixel's samples that some object covers, round(255
        share), (H, W) uint8, as raster's Frame.alpha (objects write alpha 1 over a background of 0)."""
        return self._pixels[:, :, 3]

    def object_ids(self):
        """Which object each pixel's centre shows, (H, W) int32, -1 for background (an untimed single-sample
        check pass)."""
        return object_ids(self._draw(self.id_draws, (0.0, 0.0, 0.0, 0.0), False))

    def release(self):
        """Free the scene's GL objects (moderngl does not free them when collected)."""
        with self.ctx:
            for item in self._gl:
                item.release()
        self._gl = []
