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

import numpy as np
from numba import njit, prange

from .shading import VERTEX_LIT, _light_batch, _normalize

# Vertices per parallel work item; a run of one object within it is lit as a batch
VERTEX_BLOCK = 1024


@njit(cache=True, error_model="numpy")
def _light_run(first, n, o, eye_pos, eye_nrm, object_modes, materials, lights, ambient, products, batch,
               vertex_rgb):
    """Light vertices first .. first + n - 1, all of object o, into vertex_rgb (front; back if double-sided).

    batch (9, >= n) is scratch: the points and normals are copied into its 1-D
    rows so that the lighting loop vectorises.
    """
    px, py, pz, nx, ny, nz, out_r, out_g, out_b = batch[0], batch[1], batch[2], batch[3], batch[4], batch[5], \
        batch[6], batch[7], batch[8]
    for j in range(n):
        v = first + j
        px[j] = eye_pos[v, 0]
        py[j] = eye_pos[v, 1]
        pz[j] = eye_pos[v, 2]
        nx[j] = eye_nrm[v, 0]
        ny[j] = eye_nrm[v, 1]
        nz[j] = eye_nrm[v, 2]
    model = object_modes[o, 1]
    shininess = materials[o, 9]
    sides = 2 if object_modes[o, 2] else 1
    for side in range(sides):
        if side == 1:
            for j in range(n):
                nx[j] = -nx[j]
                ny[j] = -ny[j]
                nz[j] = -nz[j]
        _light_batch(n, px, py, pz, nx, ny, nz, o, model, shininess, lights, ambient, products, out_r, out_g, out_b)
        for j in range(n):
            vertex_rgb[first + j, 3 * side] = out_r[j]
            vertex_rgb[first + j, 3 * side + 1] = out_g[j]
            vertex_rgb[first + j, 3 * side + 2] = out_b[j]


@njit(cache=True, parallel=True)
def _vertex_stage(positions, normals, vertex_object, clip_from_object, view_from_object, normal_from_object,
                  materials, object_modes, lights, ambient, products, clip, eye_pos, eye_nrm, vertex_rgb):
    vertices = positions.shape[0]
    for block in prange((vertices + VERTEX_BLOCK - 1) // VERTEX_BLOCK):
        first = block * VERTEX_BLOCK
        last = min(vertices, first + VERTEX_BLOCK)
        for v in range(first, last):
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
        # light the block's vertex-lit vertices, one run of a single object at a time
        batch = np.empty((0, 0))
        v = first
        while v < last:
            o = vertex_object[v]
            end = v + 1
            while end < last and vertex_object[end] == o:
                end += 1
            lit = False
            for k in VERTEX_LIT:
                lit = lit or object_modes[o, 0] == k
            if lit:
                if batch.shape[0] == 0:
                    batch = np.empty((9, VERTEX_BLOCK))
                _light_run(v, end - v, o, eye_pos, eye_nrm, object_modes, materials, lights, ambient, products,
                           batch, vertex_rgb)
            v = end
