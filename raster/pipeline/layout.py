"""Layout: the named data that flows between the pipeline's stages.

Each stage takes and fills these NamedTuples of arrays (they pass into
compiled code as they are), so a stage's signature says what it reads and
writes, and the shapes and dtypes below are the one statement of every layout.
V vertices, F faces, O objects, L lights, T raster-triangle slots (F, plus a
fan of slots for every clipped face), H x W pixels. Eye space is OpenGL's: the
eye at the origin looking down -z.

A stage's compiled kernel runs on raster's own worker threads (parallel.py, not
Numba's prange): it is `kernel(counter, ...)`, takes work items by
`next_item(counter)` until none are left, and receives these tuples whole, so
that its signature names what it reads and writes and stays short
(tests/test_pipeline.py bounds a compiled function at about ten arguments).
Each work item writes only its own part of the outputs, so the result does not
depend on the number of threads.
"""

from typing import NamedTuple

import numpy as np

from ..aovs import AOV_TABLE


class Geometry(NamedTuple):
    """The scene's meshes concatenated (Scene.pack_geometry), rebuilt only when its meshes change."""
    positions: np.ndarray      # (V, 3) float64  object-space positions
    normals: np.ndarray        # (V, 3) float64  object-space unit normals
    faces: np.ndarray          # (F, 3) int32    indices into positions, offset per object
    vertex_object: np.ndarray  # (V,)   int32    the object each vertex belongs to
    face_object: np.ndarray    # (F,)   int32    the object each face belongs to
    face_on_a_line: np.ndarray  # (F,)  bool     its corners on a line to within rounding (limits.ON_A_LINE):
    #                                            no stage draws it, its only pixels would be rounding's
    uv: np.ndarray             # (V, 2) float64  texture coordinates (0 for a mesh without), or (0, 2) when
    #                                            no object is drawn by a modulated kernel
    colors: np.ndarray         # (V, 3) float64  vertex colours (1 for a mesh without), or (0, 3) likewise


class Textures(NamedTuple):
    """Every diffuse texture of a scene's materials, their mipmap levels concatenated (texture.py's layout)."""
    texels: np.ndarray       # (T, 4)  uint8  RGBA, each level row-major with row 0 at v = 0
    level_offset: np.ndarray  # (L,)   int64  where each level starts in texels
    level_shape: np.ndarray  # (L, 2)  int64  its (height, width)
    first_level: np.ndarray  # (K,)    int64  texture k's levels are first_level[k] onwards
    levels: np.ndarray       # (K,)    int64  how many
    filter: np.ndarray       # (K,)    int32  texture.FILTERS id
    wrap: np.ndarray         # (K,)    int32  texture.WRAPS id


class Transforms(NamedTuple):
    """One frame's matrices per object."""
    clip_from_object: np.ndarray    # (O, 4, 4) float64
    view_from_object: np.ndarray    # (O, 4, 4) float64
    normal_from_object: np.ndarray  # (O, 3, 3) float64  inverse transpose of view_from_object's 3x3


class Materials(NamedTuple):
    """One row per object: its Material, names replaced by the ids of kernels.py's tables (KERNEL_TABLE,
    REFLECTION_MODELS), and its reflectances multiplied by this frame's lights' intensities. A
    PBRMaterial's row has reflectances (1, 1, 1), k_s 0 (lit_ambient and lit_diffuse are then the
    lights' I_a sum and I_d) and its glTF factors and maps in the fields from base_color on (elsewhere 0
    and -1)."""
    ambient: np.ndarray       # (O, 3)    float64  k_a
    diffuse: np.ndarray       # (O, 3)    float64  k_d
    specular: np.ndarray      # (O, 3)    float64  k_s
    shininess: np.ndarray     # (O,)      float64
    kernel: np.ndarray        # (O,)      int32    shading kernel id (kernels.KERNEL_TABLE)
    model: np.ndarray         # (O,)      int32    reflection model id (kernels.REFLECTION_MODELS)
    double_sided: np.ndarray  # (O,)      bool
    texture: np.ndarray       # (O,)      int32    its diffuse (or base colour) texture in Textures, -1 for none
    lit_ambient: np.ndarray   # (O, 3)    float64  k_a * (sum over lights of I_a)
    lit_diffuse: np.ndarray   # (O, L, 3) float64  k_d * I_d per light
    lit_specular: np.ndarray  # (O, L, 3) float64  k_s * I_s per light
    sampled: np.ndarray       # (O,)      bool     it samples some texture (its uv is interpolated)
    base_color: np.ndarray    # (O, 3)    float64  glTF's baseColorFactor, rgb (linear)
    metallic: np.ndarray      # (O,)      float64  metallicFactor
    roughness: np.ndarray     # (O,)      float64  roughnessFactor
    occlusion_strength: np.ndarray  # (O,) float64  occlusionTexture.strength
    emissive: np.ndarray      # (O, 3)    float64  emissiveFactor times emissive_strength
    metallic_roughness_texture: np.ndarray  # (O,) int32  in Textures (metallic in B, roughness in G), -1 for none
    occlusion_texture: np.ndarray  # (O,) int32  (occlusion in R), -1 for none
    emissive_texture: np.ndarray   # (O,) int32  (sRGB), -1 for none


class Lights(NamedTuple):
    """One row per light, in eye space for this frame."""
    kind: np.ndarray         # (L,)   int32    light kind id (light_kinds.LIGHT_KINDS)
    position: np.ndarray     # (L, 3) float64  a point light's position; a directional light's unit direction
    ambient: np.ndarray      # (L, 3) float64  I_a
    diffuse: np.ndarray      # (L, 3) float64  I_d
    specular: np.ndarray     # (L, 3) float64  I_s
    attenuation: np.ndarray  # (L, 3) float64  a, b, c of f = min(1, 1 / (a + b d + c d^2)); point lights only
    shadow: np.ndarray       # (L,)   int32    its index in Shadows when it casts shadows, else -1


class Shadows(NamedTuple):
    """The shadow maps of this frame's shadow-casting lights (shadows.py): M maps of S lights."""
    depth: np.ndarray         # (M, R, R) float32  the nearest surface's distance along the map's view axis,
    #                                              inf for none; a map of size r < R fills [:r, :r]
    map_from_eye: np.ndarray  # (M, 4, 4) float64  eye space to the map's clip space
    kind: np.ndarray          # (M,)      int32    shadows.ORTHOGRAPHIC or PERSPECTIVE
    near: np.ndarray          # (M,)      float64  the map's near and far distances
    far: np.ndarray           # (M,)      float64
    size: np.ndarray          # (M,)      int64    texels a side
    softness: np.ndarray      # (M,)      float64  the filter's radius in texels
    first: np.ndarray         # (S,)      int64    light s's maps: first[s] on (1 directional, 6 point: CUBE order)
    world_from_eye: np.ndarray  # (3, 3)  float64  the camera's rotation, to find a point light's cube face
    eye_light: np.ndarray     # (S, 3)    float64  a point light's eye-space position


class FrameData(NamedTuple):
    """Everything of one frame but the geometry (Scene.pack_frame); its parts pass into kernels one by one."""
    transforms: Transforms
    materials: Materials
    lights: Lights


class Vertices(NamedTuple):
    """The vertex stage's output (vertex.py)."""
    clip: np.ndarray          # (V, 4)    float64  clip-space position
    eye_position: np.ndarray  # (V, 3)    float64
    eye_normal: np.ndarray    # (V, 3)    float64  unit
    lit: np.ndarray           # (V, 2, 3) float64  linear colour of the front [0] and back [1] side, for
    #                                              vertex-lit kernels (kernels.VERTEX_LIT); else untouched.
    #                                              A modulated kernel's: its k_a, k_d part only, times the
    #                                              vertex colour
    lit_specular: np.ndarray  # (V, 2, 3) float64  a modulated vertex-lit kernel's k_s part; else untouched
    lit_shadow: np.ndarray    # (V, 2, S, 3) float64  as lit, each shadow-casting light's terms alone (lit
    #                                                 has the others' and the ambient)
    lit_shadow_specular: np.ndarray  # (V, 2, S, 3) float64  as lit_specular, likewise


class Projected(NamedTuple):
    """Every vertex classified against the clip planes and, when inside them all, projected (clip.py)."""
    outcode: np.ndarray   # (V,)   int32    bit k: outside clip plane k; bit 6 + k: outside frustum side 2 + k
    screen: np.ndarray    # (V, 2) int64    snapped X, Y in 1/SUBPIXEL px
    window_z: np.ndarray  # (V,)   float64  window depth z / w * 0.5 + 0.5


class Setup(NamedTuple):
    """The set-up raster triangles and per-face data (clip.py): slot f for an unclipped face f,
    slots F + fan_start[f] + k for the fan of a clipped one."""
    tri_xy: np.ndarray        # (T, 6)    int32    X0 Y0 X1 Y1 X2 Y2 in 1/SUBPIXEL px, positive area
    tri_z: np.ndarray         # (T, 3)    float64  window depth of the three vertices
    tri_bbox: np.ndarray      # (T, 4)    int32    inclusive pixel bounds x0 y0 x1 y1, inside the viewport
    tri_face: np.ndarray      # (T,)      int32    the face drawn, -1 for a slot that draws nothing
    face_count: np.ndarray    # (F,)      int32    raster triangles made (a fan's slots may hold -1)
    face_clipped: np.ndarray  # (F,)      uint8    1 when clipped: its triangles are in the fan slots
    face_back: np.ndarray     # (F,)      uint8    1 when seen from its back
    face_bary: np.ndarray     # (F, 3, 3) float64  perspective-correct barycentric planes: vertex i's
    #                           weight, up to a factor common to the three, is face_bary[f, i] . (x, y, 1)
    #                           at pixel position (x, y), anywhere on the face's visible part
    fan_start: np.ndarray     # (F,)      int64    a clipped face's first fan slot, counted from F


class Bins(NamedTuple):
    """Triangles per TILE x TILE tile, row-major tiles, each bin in draw order (binning.py)."""
    start: np.ndarray  # (tiles + 1,) int64  tile t holds tris[start[t]:start[t + 1]]
    tris: np.ndarray   # (>= start[-1],) int32  raster-triangle slots


# One frame's output images, row 0 at the top (framebuffer.py's pool; image.Frame hands them out): `rgba`,
# the (H, W) uint32 packed colour and alpha the kernels write (framebuffer.pack: a pixel's four bytes R, G,
# B, A in memory order), then a field per row of raster/aovs.py's AOV_TABLE, named by its attribute, (H, W)
# + the row's shape of its dtype, its background value where no face is seen. `color` and `alpha` are
# views of `rgba`'s bytes. An AOV the frame was not asked for (one not `always` made) is a placeholder of
# no pixels, (0, 0) + shape: a kernel writes it only when its size is not 0.
# (A per-object or derived row is the renderer's, made after the tiles: no field here.)
Outputs = NamedTuple("Outputs", [("rgba", np.ndarray)] + [(aov.attribute, np.ndarray) for aov in AOV_TABLE
                                                          if aov.drawn])


class BandBuffers(NamedTuple):
    """One thread's scratch for a band (a row of tiles): its depth and visibility buffers, a layer per
    sample position (layer 0 the pixel centre), which of its tiles are empty (rasterize.py
    fills these three), and the shading's scratch."""
    zbuf: np.ndarray     # (L, TILE, W) float32
    vis: np.ndarray      # (L, TILE, W) int32
    empty: np.ndarray    # (tiles across,) bool: nothing was binned to the tile; zbuf and vis are stale there
    column: np.ndarray   # (BATCH,) int64    a batched pixel's column
    weight: np.ndarray   # (BATCH,) float64  and the share of the pixel's samples its colour counts for
    rgb: np.ndarray      # (W, 3) float64    the row's linear colour, summed over its faces' shares
    covered: np.ndarray  # (W,) int64        the row's pixels' samples covered by some face
    share: np.ndarray    # (W,) float64      the share of the pixel's samples the centre's face has
    segment: np.ndarray  # (W * (L + 1), 3) int64: a row's runs (start, end, face), then its pixels' other faces
    segment_weight: np.ndarray  # (W * (L + 1),) float64: an other face's share (-1: a run, per pixel `share`)
