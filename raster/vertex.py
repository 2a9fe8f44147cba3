"""Vertex stage: object space to clip and eye space, and per-vertex lighting.

Inputs (scene.py layouts): positions and normals (V, 3) float64 in object
space, vertex_object (V,) int32, the per-object matrices clip_from_object and
view_from_object (O, 4, 4), normal_from_object (O, 3, 3) (the inverse
transpose of the model-view's 3x3, so that normals stay perpendicular under
non-uniform scale), materials (O, 10), object_modes (O, 3), lights (L, 16),
ambient (O, 3) and products (O, L, 6).

Outputs, written in place:
  clip       (V, 4) float64  clip-space position
  eye_pos    (V, 3) float64  eye-space position
  eye_nrm    (V, 3) float64  eye-space unit normal
  vertex_rgb (V, 6) float64  lit colour of the front and back side, for
                             kernels listed in shading.VERTEX_LIT (else untouched)
"""

from numba import njit, prange

from .shading import VERTEX_LIT, _light, _normalize


@njit(cache=True, parallel=True)
def _vertex_stage(positions, normals, vertex_object, clip_from_object, view_from_object, normal_from_object,
                  materials, object_modes, lights, ambient, products, clip, eye_pos, eye_nrm, vertex_rgb):
    for v in prange(positions.shape[0]):
        o = vertex_object[v]
        x = positions[v, 0]
        y = positions[v, 1]
        z = positions[v, 2]
        # matrices are indexed, not sliced: a slice costs an atomic reference count update
        c = clip_from_object
        for r in range(4):
            clip[v, r] = c[o, r, 0] * x + c[o, r, 1] * y + c[o, r, 2] * z + c[o, r, 3]
        m = view_from_object
        for r in range(3):
            eye_pos[v, r] = m[o, r, 0] * x + m[o, r, 1] * y + m[o, r, 2] * z + m[o, r, 3]
        n = normal_from_object
        nx = normals[v, 0]
        ny = normals[v, 1]
        nz = normals[v, 2]
        ex, ey, ez = _normalize(n[o, 0, 0] * nx + n[o, 0, 1] * ny + n[o, 0, 2] * nz,
                                n[o, 1, 0] * nx + n[o, 1, 1] * ny + n[o, 1, 2] * nz,
                                n[o, 2, 0] * nx + n[o, 2, 1] * ny + n[o, 2, 2] * nz)
        eye_nrm[v, 0] = ex
        eye_nrm[v, 1] = ey
        eye_nrm[v, 2] = ez
        kernel = object_modes[o, 0]
        lit = False
        for k in VERTEX_LIT:
            lit = lit or kernel == k
        if lit:
            px = eye_pos[v, 0]
            py = eye_pos[v, 1]
            pz = eye_pos[v, 2]
            model = object_modes[o, 1]
            r, g, b = _light(px, py, pz, ex, ey, ez, o, model, materials[o, 9], lights, ambient, products)
            vertex_rgb[v, 0] = r
            vertex_rgb[v, 1] = g
            vertex_rgb[v, 2] = b
            if object_modes[o, 2]:
                r, g, b = _light(px, py, pz, -ex, -ey, -ez, o, model, materials[o, 9], lights, ambient, products)
                vertex_rgb[v, 3] = r
                vertex_rgb[v, 4] = g
                vertex_rgb[v, 5] = b
