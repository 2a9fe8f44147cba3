"""Writes the gallery's mesh files: python scenes/models/generate.py (numpy only; the output is committed).

knot.obj + knot.mtl: a (2, 3) torus knot swept by a circular tube, counter-clockwise
faces seen from outside, with an MTL material (Ka, Kd, Ks, Ns) so that loading it
exercises the OBJ/MTL material path.
"""

import os

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))


def torus_knot(p=2, q=3, segments=96, sides=8, tube=0.28):
    """Vertices (segments * sides, 3) and faces of a tube around the (p, q) torus knot."""
    t = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    radius = 2.0 + np.cos(q * t)
    centre = np.stack([radius * np.cos(p * t), np.sin(q * t), radius * np.sin(p * t)], axis=1)
    tangent = np.roll(centre, -1, axis=0) - np.roll(centre, 1, axis=0)
    tangent /= np.linalg.norm(tangent, axis=1)[:, None]
    # The curve lies on a torus, so the torus's surface normal is across the tangent and never
    # vanishes: a frame without twists (made exactly orthogonal to the finite-difference tangent).
    normal = np.stack([np.cos(q * t) * np.cos(p * t), np.sin(q * t), np.cos(q * t) * np.sin(p * t)], axis=1)
    normal -= np.einsum("ij,ij->i", normal, tangent)[:, None] * tangent
    normal /= np.linalg.norm(normal, axis=1)[:, None]
    binormal = np.cross(tangent, normal)
    angle = np.linspace(0.0, 2.0 * np.pi, sides, endpoint=False)
    ring = np.cos(angle)[None, :, None] * normal[:, None, :] + np.sin(angle)[None, :, None] * binormal[:, None, :]
    vertices = (centre[:, None, :] + tube * ring).reshape(-1, 3) / 3.0
    i = np.arange(segments)[:, None]
    j = np.arange(sides)[None, :]
    a = i * sides + j
    b = ((i + 1) % segments) * sides + j
    c = ((i + 1) % segments) * sides + (j + 1) % sides
    d = i * sides + (j + 1) % sides
    faces = np.stack([np.stack([a, b, c], -1), np.stack([a, c, d], -1)], axis=2).reshape(-1, 3)
    # Orient every face against its ring direction, so that it faces out of the tube.
    centres = vertices[faces].mean(axis=1)
    outward = centres - (centre / 3.0)[faces[:, 0] // sides]
    area = np.cross(vertices[faces[:, 1]] - vertices[faces[:, 0]], vertices[faces[:, 2]] - vertices[faces[:, 0]])
    inward = np.einsum("ij,ij->i", area, outward) < 0
    faces[inward] = faces[inward][:, ::-1]
    return vertices, faces


def write_obj(name, vertices, faces, material):
    with open(os.path.join(HERE, f"{name}.mtl"), "w") as mtl:
        mtl.write(f"newmtl {name}\n")
        for key in ("Ka", "Kd", "Ks"):
            mtl.write(f"{key} {' '.join(f'{c:g}' for c in material[key])}\n")
        mtl.write(f"Ns {material['Ns']:g}\n")
    with open(os.path.join(HERE, f"{name}.obj"), "w") as obj:
        obj.write(f"# written by scenes/models/generate.py\nmtllib {name}.mtl\nusemtl {name}\n")
        obj.writelines(f"v {x:.4f} {y:.4f} {z:.4f}\n" for x, y, z in vertices)
        obj.writelines(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in faces)


if __name__ == "__main__":
    write_obj("knot", *torus_knot(), {"Ka": (0.05, 0.1, 0.15), "Kd": (0.2, 0.5, 0.8), "Ks": (0.6, 0.6, 0.6), "Ns": 40})
