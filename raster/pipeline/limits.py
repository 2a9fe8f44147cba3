"""Limits: every size, range and fixed-point constant the pipeline relies on, each with its reason.

Every stage reads its limits from here, so that no stage imports another for a
constant (and a compiled kernel, which freezes globals at compile time, sees
the same value as the Python code that validated its input).
"""

# Tiles: binning sorts triangles into TILE x TILE pixel tiles, as llvmpipe does;
# a tile is the unit of parallel work of the tile raster and the shading.
TILE_SHIFT = 6
TILE = 1 << TILE_SHIFT
# Binning splits the faces into this many contiguous chunks, binned in parallel and
# merged in chunk order, so that the bins do not depend on the number of threads.
BIN_CHUNKS = 64

# Fixed point: screen positions are snapped to 1/256 px (8 sub-pixel bits, as in GL
# implementations), so that edge functions are exact integers.
SUBPIXEL_BITS = 8
SUBPIXEL = 1 << SUBPIXEL_BITS
# Screen coordinates stay within GUARD_PIXELS + MAX_SIZE = 2^16 px of the origin:
# 2^24 in fixed point, so a vertex fits int32 and an edge function, a product of two
# differences of at most 2^25, stays below 2^51 in int64.
GUARD_PIXELS = 32768
MAX_SIZE = 32768
# A triangle clipped by the six clip planes (near, far, four guard-band sides) is a
# polygon of at most 3 + 6 vertices; 12 leaves room for ties at the planes.
MAX_POLYGON = 12

# Vertices are addressed with int32 inside the kernels, and a face's id is stored
# per pixel in an int32 visibility buffer.
MAX_ELEMENTS = 2**31 - 1
# A clipped face becomes a fan of up to MAX_POLYGON - 2 raster triangles, stored
# after the F per-face slots and addressed with int32 in the bins: F + 10 F slots.
MAX_FACES = MAX_ELEMENTS // (MAX_POLYGON - 1)

# Magnitudes are bounded as well as finite, so that no product the pipeline forms
# can overflow to inf (and inf - inf or 0 * inf to NaN, a silently wrong pixel):
# input coordinates and colours at most MAX_VALUE, coordinates after the object,
# view and projection transforms at most MAX_TRANSFORMED (checked per frame).
MAX_VALUE = 1e30
MAX_TRANSFORMED = 1e60
# A transform's 3x3 must be invertible well enough for its inverse transpose to
# carry the normals: condition number and scale (largest singular value) bounds.
MAX_CONDITION = 1e12
SCALE_RANGE = (1.0 / MAX_VALUE, MAX_VALUE)
# Texture coordinates are at most this in size, so that texel coordinates (u times a size up to
# 16384) stay below 2^35: exact in float64 and far inside int64 when a kernel converts them.
MAX_UV = 2.0**20
# max(n.h, 0) can exceed 1 by a few ulps; raised to a larger power it would overflow to inf.
MAX_SHININESS = 1e6
# Shadow maps: square, a power of two texels a side (the map's texel grid then divides evenly among
# tiles), from 16 to 8192 (a point light's six float32 8192^2 maps are 1.5 GiB); PCF over at most 8
# texels about a point (the filter's (2 r + 1)^2 taps stay cheap).
MIN_SHADOW_RESOLUTION = 16
MAX_SHADOW_RESOLUTION = 8192
MAX_SHADOW_SOFTNESS = 8.0
# Input files (raster.inputs): a scene file is hand-written TOML, a few kilobytes; 4 MiB leaves room for
# inline matrices and many objects while a wrong path (a log, a video) is refused at once. A mesh file's
# parse by trimesh takes up to ~18 times its size at its peak (measured: OFF 18.4, OBJ 7.5, STL 4.1,
# PLY 3.2, GLB 3.0, an icosphere of 327,680 faces), so a mesh file (or an archive member, a referenced
# buffer) may be at most the available memory divided by this.
MAX_SCENE_FILE_BYTES = 4 * 2**20
PARSE_BYTES_PER_FILE_BYTE = 20
# Building a procedural mesh peaks at this many bytes per face, a vertex per two faces included
# (measured with tracemalloc at 2,000,000 faces, uv included: plane 192, torus 272, uv_sphere 352).
PRIMITIVE_BYTES_PER_FACE = 400

# A face whose edges' cross product, its corners scaled to at most 1 in size, is at most this times the
# edges' lengths lies on a line to within rounding (float64's 1e-16, with a wide margin: such a face is at
# most 1e-9 of its length across). It is drawn by no stage (clip.py): the pixels its snapped or clipped
# corners' rounding would give it have no point of it to shade, its barycentric planes being the rounding's.
ON_A_LINE = 1e-9

# A PBRMaterial's alpha^2 (roughness^4) is at least this: at roughness 0, glTF's D would be 0 / 0 where
# n = h (a mirror's highlight has no width); 1e-12 is a roughness of 1e-3, whose highlight is far below a
# pixel at any distance. The float64 reference (tests/reference.py) clamps the same.
MIN_ALPHA2 = 1e-12
