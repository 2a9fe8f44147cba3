"""Vertex stage: object space to clip and eye space, and per-vertex lighting.

Inputs (layout.py): the Geometry (object-space positions and normals, the
object of each vertex) and this frame's Transforms: per object
clip_from_object and view_from_object (O, 4, 4) and normal_from_object
(O, 3, 3), the inverse transpose of the model-view's 3x3, so that normals stay
perpendicular under non-uniform scale; its Materials and Lights for the
vertex-lit kernels.

Output, written in place: layout.Vertices (clip, eye_position, eye_normal and,
for vertices of a kernel in kernels.VERTEX_LIT, the lit colour of both sides).
"""


from ._jit import njit
from .lighting import UNSHADOWED, light_batch, new_batch, normalize
from .parallel import next_item, run
from .kernels import GOURAUD_MOD, VERTEX_LIT

# Vertices per parallel work item; a run of one object within it is lit as a batch
VERTEX_BLOCK = 1024


@njit(cache=True, error_model="numpy")
def _light_run(first, n, o, colors, materials, lights, vertices, batch):
    """Light vertices first .. first + n - 1, all of object o: the front side, and the back if double-sided.

    For a modulated kernel (shading.MODULATED) the k_a, k_d part, times the
    vertex colour when there are colours (`colors` not empty), goes to lit and
    the k_s part to lit_specular. A shadow-casting light's terms are kept
    apart, in lit_shadow (and lit_shadow_specular), so that the shading can
    multiply exactly them by the light's visibility at each pixel.
    """
    for j in range(n):
        v = first + j
        batch.px[j] = vertices.eye_position[v, 0]
        batch.py[j] = vertices.eye_position[v, 1]
        batch.pz[j] = vertices.eye_position[v, 2]
        batch.nx[j] = vertices.eye_normal[v, 0]
        batch.ny[j] = vertices.eye_normal[v, 1]
        batch.nz[j] = vertices.eye_normal[v, 2]
    sides = 2 if materials.double_sided[o] else 1
    for side in range(sides):
        if side == 1:
            for j in range(n):
                batch.nx[j] = -batch.nx[j]
                batch.ny[j] = -batch.ny[j]
                batch.nz[j] = -batch.nz[j]
        modulated = materials.kernel[o] == GOURAUD_MOD
        # the ambient and the lights casting no shadows; then each shadow-casting light on its own
        for part in range(-1, lights.kind.shape[0]):
            shadow = -1 if part < 0 else lights.shadow[part]
            if part >= 0 and shadow < 0:
                continue
            light_batch(n, batch, o, materials, lights, modulated, UNSHADOWED if part < 0 else part)
            if modulated and colors.shape[0] > 0:
                for j in range(n):
                    batch.r[j] *= colors[first + j, 0]
                    batch.g[j] *= colors[first + j, 1]
                    batch.b[j] *= colors[first + j, 2]
            lit = vertices.lit[:, side] if part < 0 else vertices.lit_shadow[:, side, shadow]
            for j in range(n):
                lit[first + j, 0] = batch.r[j]
                lit[first + j, 1] = batch.g[j]
                lit[first + j, 2] = batch.b[j]
            if modulated:
                specular = vertices.lit_specular[:, side] if part < 0 else vertices.lit_shadow_specular[:, side, shadow]
                for j in range(n):
                    specular[first + j, 0] = batch.sr[j]
                    specular[first + j, 1] = batch.sg[j]
                    specular[first + j, 2] = batch.sb[j]


@njit(cache=True, error_model="numpy")
def _vertex_block(block, geometry, transforms, vertices):
    """Transform vertices block * VERTEX_BLOCK onwards (one work item)."""
    positions = geometry.positions
    normals = geometry.normals
    first = block * VERTEX_BLOCK
    last = min(positions.shape[0], first + VERTEX_BLOCK)
    c = transforms.clip_from_object
    m = transforms.view_from_object
    n = transforms.normal_from_object
    for v in range(first, last):
        o = geometry.vertex_object[v]
        x = positions[v, 0]
        y = positions[v, 1]
        z = positions[v, 2]
        # matrices are indexed, not sliced: a slice costs an atomic reference count update
        for r in range(4):
            vertices.clip[v, r] = c[o, r, 0] * x + c[o, r, 1] * y + c[o, r, 2] * z + c[o, r, 3]
        for r in range(3):
            vertices.eye_position[v, r] = m[o, r, 0] * x + m[o, r, 1] * y + m[o, r, 2] * z + m[o, r, 3]
        nx = normals[v, 0]
        ny = normals[v, 1]
        nz = normals[v, 2]
        ex, ey, ez = normalize(n[o, 0, 0] * nx + n[o, 0, 1] * ny + n[o, 0, 2] * nz,
                               n[o, 1, 0] * nx + n[o, 1, 1] * ny + n[o, 1, 2] * nz,
                               n[o, 2, 0] * nx + n[o, 2, 1] * ny + n[o, 2, 2] * nz)
        vertices.eye_normal[v, 0] = ex
        vertices.eye_normal[v, 1] = ey
        vertices.eye_normal[v, 2] = ez


@njit(cache=True, error_model="numpy")
def _light_block(block, geometry, materials, lights, vertices, batch):
    """Light the vertex-lit vertices of block `block`, one run of a single object at a time."""
    first = block * VERTEX_BLOCK
    last = min(geometry.positions.shape[0], first + VERTEX_BLOCK)
    v = first
    while v < last:
        o = geometry.vertex_object[v]
        end = v + 1
        while end < last and geometry.vertex_object[end] == o:
            end += 1
        lit = False
        for k in VERTEX_LIT:
            lit = lit or materials.kernel[o] == k
        if lit:
            _light_run(v, end - v, o, geometry.colors, materials, lights, vertices, batch)
        v = end


@njit(cache=True, nogil=True)
def _vertex_stage(counter, geometry, transforms, vertices):
    """Every vertex block transformed, taken in turn from `counter` by each thread (parallel.run)."""
    blocks = (geometry.positions.shape[0] + VERTEX_BLOCK - 1) // VERTEX_BLOCK
    while True:
        block = next_item(counter)
        if block >= blocks:
            break
        _vertex_block(block, geometry, transforms, vertices)


@njit(cache=True, nogil=True)
def _light_vertices(counter, geometry, materials, lights, vertices):
    """Every vertex block's vertex-lit vertices lit; run only for a frame with vertex-lit objects, so that a
    scene without them never compiles it."""
    blocks = (geometry.positions.shape[0] + VERTEX_BLOCK - 1) // VERTEX_BLOCK
    batch = new_batch(VERTEX_BLOCK, 0)
    while True:
        block = next_item(counter)
        if block >= blocks:
            break
        _light_block(block, geometry, materials, lights, vertices, batch)


def transform(geometry, transforms, vertices):
    """Every vertex of `geometry` to clip and eye space by this frame's `transforms`: fills `vertices`'s
    clip, eye_position and eye_normal (a layout.Vertices of len(geometry.positions) rows)."""
    run(_vertex_stage, -(-len(geometry.positions) // VERTEX_BLOCK), geometry, transforms, vertices)


def light(geometry, materials, lights, vertices):
    """The vertex-lit objects' vertices (kernels.VERTEX_LIT) lit: fills `vertices`'s lit, lit_specular,
    lit_shadow and lit_shadow_specular for them. A frame without such objects need not call it (and
    never compiles it)."""
    run(_light_vertices, -(-len(geometry.positions) // VERTEX_BLOCK), geometry, materials, lights, vertices)
