"""The peer: a raster.Scene drawn by Mesa's llvmpipe through moderngl on EGL.

The GLSL below implements raster's lighting contract (raster/shading.py) for every shading kernel:
flat (one colour per triangle, lit at the eye-space centroid with the geometric normal), gouraud (lit
per vertex, colour interpolated), phong (position and normal interpolated, the normal renormalised,
lit per fragment), unlit, normals and depth. It reads the scene's public objects and the matrices,
materials and eye-space lights of `Scene.pack_frame`, so both renderers draw the same numbers.

Frames go to an RGBA8 renderbuffer with a 24-bit depth buffer: GL_LESS, back faces culled unless
the object is double-sided, round(255 clamp(c, 0, 1)) with no gamma. One frame is clear + draw +
glReadPixels into a numpy array; the static buffers are uploaded once by `Peer.prepare`, as a warm
Renderer keeps its buffers.

Every object is one draw call, its record bound as a uniform block, by a program compiled for its
kernel and the scene's light count: values uniform over a draw let llvmpipe load them once per SIMD
batch. (A single program that indexed a storage buffer by a per-vertex object id and branched on the
kernel per fragment drew the standard scenes 2-5x slower.)

Its contract is bench/peers.py's, with colours compared (`compares_colour`): the shading is raster's.
Other peers in the process (pyrender) make their own EGL contexts current, so this one makes its
context current around everything it does on the GPU.
"""

import os

import numpy as np

from raster.lighting import MODELS, POINT
from raster.shading import KERNELS

# Vertex layout: object-space position, normal (a flat object's vertices carry the face's
# unnormalised geometric normal instead) and the face centroid (read by flat objects only).
VERTEX = np.dtype([("position", "<f4", 3), ("normal", "<f4", 3), ("centroid", "<f4", 3)])
ATTRIBUTES = ("in_position", "in_normal", "in_centroid")
OBJECT_BYTES = 256

_DEFINES = "".join(f"#define {name.upper()} {value}\n" for name, value in KERNELS.items())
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

_LIGHTING = """
vec3 lit(vec3 p, vec3 n) {
    vec3 v = normalize(-p);
    vec3 colour = vec3(0.0);
    for (int i = 0; i < LIGHTS; ++i) {
        vec4 position = lights[i].position;
        vec3 l;
        float f = 1.0;
        if (position.w == 0.0) {
            l = normalize(position.xyz);
        } else {
            vec3 to_light = position.xyz - p;
            float d = length(to_light);
            l = to_light / d;
            vec3 a = lights[i].attenuation.xyz;
            f = min(1.0, 1.0 / (a.x + a.y * d + a.z * d * d));
        }
        float ln = dot(l, n);
        float s = 0.0;
        if (ln >= 0.0) {
            float base = mode.y == MODEL_BLINN_PHONG ? dot(n, normalize(l + v)) : dot(2.0 * ln * n - l, v);
            if (base > 0.0) {
                s = pow(base, ambient.w);
            }
        }
        colour += ambient.rgb * lights[i].ambient.rgb
                  + f * (diffuse.rgb * lights[i].diffuse.rgb * max(ln, 0.0) + specular.rgb * lights[i].specular.rgb * s);
    }
    return colour;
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

_VERTEX = """
in vec3 in_normal;
in vec3 in_centroid;
out vec3 eye_position;
out vec3 eye_normal;
out vec3 vertex_front;
out vec3 vertex_back;
flat out vec3 face_front;
flat out vec3 face_back;
void main() {
    place();
    eye_position = (view_from_object * vec4(in_position, 1.0)).xyz;
    eye_normal = normalize(mat3(normal_from_object) * in_normal);
#if KERNEL == GOURAUD
    vertex_front = lit(eye_position, eye_normal);
    vertex_back = mode.z != 0 ? lit(eye_position, -eye_normal) : vec3(0.0);
#elif KERNEL == FLAT
    vec3 centre = (view_from_object * vec4(in_centroid, 1.0)).xyz;
    vec3 normal = eye_normal * specular.w;
    face_front = lit(centre, normal);
    face_back = mode.z != 0 ? lit(centre, -normal) : vec3(0.0);
#endif
}
"""

_FRAGMENT = """
in vec3 eye_position;
in vec3 eye_normal;
in vec3 vertex_front;
in vec3 vertex_back;
flat in vec3 face_front;
flat in vec3 face_back;
layout(location = 0) out vec4 out_colour;
void main() {
    float facing = gl_FrontFacing ? 1.0 : -1.0;
#if KERNEL == PHONG
    vec3 colour = lit(eye_position, normalize(eye_normal) * facing);
#elif KERNEL == GOURAUD
    vec3 colour = gl_FrontFacing ? vertex_front : vertex_back;
#elif KERNEL == FLAT
    vec3 colour = gl_FrontFacing ? face_front : face_back;
#elif KERNEL == UNLIT
    vec3 colour = diffuse.rgb;
#elif KERNEL == NORMALS
    vec3 colour = 0.5 * normalize(eye_normal) * facing + 0.5;
#else
    vec3 colour = vec3(gl_FragCoord.z);
#endif
    out_colour = vec4(colour, 1.0);
}
"""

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


def _source(kernel, lights, *parts):
    return f"#version 430\n{_DEFINES}#define KERNEL {kernel}\n#define LIGHTS {lights}\n" + "".join(parts)


class Peer:
    """An llvmpipe context; `prepare(scene, width, height)` gives a PeerScene to draw."""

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
            self.ctx = moderngl.create_standalone_context(backend="egl", require=430)
        except Exception as exc:  # glcontext reports a missing libEGL or driver in many ways
            raise PeerUnavailable(f"no OpenGL 4.3 context through EGL: {exc}") from None
        self.renderer = self.ctx.info["GL_RENDERER"]
        if "llvmpipe" not in self.renderer:
            raise PeerUnavailable(f"EGL gave {self.renderer!r}, not Mesa's llvmpipe")
        self.version = f"{self.renderer}, OpenGL {self.ctx.info['GL_VERSION']}, moderngl {moderngl.__version__}"
        self.threads = f"LP_NUM_THREADS={os.environ['LP_NUM_THREADS']}"
        self.ctx.front_face = "ccw"
        self.ctx.cull_face = "back"
        self.ctx.depth_func = "<"
        self._programs = {}

    def program(self, kernel, lights):
        """The colour program of shading kernel id `kernel` for `lights` lights (compiled once)."""
        key = (kernel, lights)
        if key not in self._programs:
            self._programs[key] = self.ctx.program(
                vertex_shader=_source(kernel, lights, _BUFFERS, _LIGHTING, _POSITION, _VERTEX),
                fragment_shader=_source(kernel, lights, _BUFFERS, _LIGHTING, _FRAGMENT))
        return self._programs[key]

    def id_program(self):
        if "id" not in self._programs:
            self._programs["id"] = self.ctx.program(
                vertex_shader=_source(-1, 0, _BUFFERS, _POSITION, _ID_VERTEX),
                fragment_shader=_source(-1, 0, _BUFFERS, _ID_FRAGMENT))
        return self._programs["id"]

    def prepare(self, scene, width, height):
        with self.ctx:
            try:
                return PeerScene(self, scene, width, height)
            except self.moderngl.Error as exc:
                raise PeerCannotDraw(f"llvmpipe failed on this scene: {exc}") from None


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


def _vertices(scene, frame):
    """(vertices, indices, per-object (first index, index count)) for every object in draw order."""
    vertex_parts, index_parts, spans = [], [], []
    base = first = 0
    for o, item in enumerate(scene.objects):
        mesh = item.mesh
        if frame.materials.kernel[o] == KERNELS["flat"]:
            # three vertices of its own per face, carrying the face's geometric normal and centroid
            corners = mesh.positions[mesh.faces]
            positions = corners.reshape(-1, 3)
            normals = np.repeat(np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]), 3, axis=0)
            centroids = np.repeat(corners.mean(axis=1), 3, axis=0)
            faces = np.arange(len(positions), dtype=np.int64).reshape(-1, 3)
        else:
            positions, normals, centroids, faces = mesh.positions, mesh.normals, mesh.positions, mesh.faces
        part = np.empty(len(positions), dtype=VERTEX)
        part["position"] = positions
        part["normal"] = normals
        part["centroid"] = centroids
        vertex_parts.append(part)
        index_parts.append((faces.astype(np.int64) + base).astype(np.uint32).ravel())
        spans.append((first, faces.size))
        base += len(positions)
        first += faces.size
    return (np.concatenate(vertex_parts + [np.empty(0, VERTEX)]),
            np.concatenate(index_parts + [np.empty(0, np.uint32)]), spans)


class PeerScene:
    """One scene's buffers and draw calls at width x height, uploaded once."""

    def __init__(self, peer, scene, width, height):
        moderngl = peer.moderngl
        ctx = self.ctx = peer.ctx
        self.notes = ()
        self._triangles = moderngl.TRIANGLES
        self.width, self.height = width, height
        frame = scene.pack_frame(width, height)
        vertices, indices, spans = _vertices(scene, frame)
        self._objects = ctx.buffer(_object_records(frame).tobytes())
        self._lights = ctx.buffer(_light_records(frame.lights).tobytes())
        self.fbo = ctx.framebuffer(color_attachments=[ctx.renderbuffer((width, height), components=4)],
                                   depth_attachment=ctx.depth_renderbuffer((width, height)))
        self.background = tuple(float(c) for c in scene.background)
        self._pixels = np.empty((height, width, 4), dtype=np.uint8)
        self.draws, self.id_draws = [], []
        self._gl = [self._objects, self._lights, self.fbo, *self.fbo.color_attachments, self.fbo.depth_attachment]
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
            for draws, program in ((self.draws, peer.program(int(materials.kernel[o]), lights)),
                                   (self.id_draws, peer.id_program())):
                if program.glo not in vaos:
                    vaos[program.glo] = self._vertex_array(program, vbo, ibo)
                draws.append((vaos[program.glo], first, count, flags, o * OBJECT_BYTES))
        self._gl += list(vaos.values()) + [vbo, ibo]

    def _vertex_array(self, program, vbo, ibo):
        """A vertex array binding the attributes `program` uses, the others skipped as padding."""
        layout = [("3f" if name in program else "12x") for name in ATTRIBUTES]
        used = [name for name in ATTRIBUTES if name in program]
        return self.ctx.vertex_array(program, [(vbo, " ".join(layout), *used)], index_buffer=ibo,
                                     index_element_size=4)

    def _draw(self, draws, clear):
        ctx = self.ctx
        with ctx:
            self.fbo.use()
            self._lights.bind_to_uniform_block(1)
            self.fbo.clear(*clear, depth=1.0)
            flags = None
            for vao, first, count, wanted, offset in draws:
                if wanted != flags:
                    ctx.enable_only(wanted)
                    flags = wanted
                self._objects.bind_to_uniform_block(0, offset=offset, size=OBJECT_BYTES)
                vao.render(self._triangles, vertices=count, first=first)
            self.fbo.read_into(self._pixels, components=4)
        # glReadPixels returns the bottom row first
        return self._pixels[::-1]

    def render(self):
        """Draw one frame; returns the colour image (H, W, 3) uint8, row 0 at the top.

        The array is a view of a buffer the next call overwrites.
        """
        return self._draw(self.draws, self.background + (1.0,))[:, :, :3]

    def object_ids(self):
        """Which object each pixel shows, (H, W) int32, -1 for background (an untimed check pass)."""
        return object_ids(self._draw(self.id_draws, (0.0, 0.0, 0.0, 0.0)))

    def release(self):
        """Free the scene's GL objects (moderngl does not free them when collected)."""
        with self.ctx:
            for item in self._gl:
                item.release()
        self._gl = []
