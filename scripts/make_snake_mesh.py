#!/usr/bin/env python3
"""Writes scenes/meshes/snake.obj: a segmented snake with scales, modeled along the z axis
from z = 0 (the head) to z = 6 (the tip of the tail), the first key of scenes/fig5.toml, so
that scenes/deform_snake.toml bends it along the blend of figure 5 (segment -> spiral).

The body is rings of vertices around z: a flattened head, a neck, a body tapering to the
tail; every ring is offset by the scales, a diamond lattice of bumps (alternate rows shifted
by half a scale), and the belly is flattened into plates. Per-vertex UVs (u around with a
seam column, v along), per-vertex normals from the faces (area-weighted), quads and
triangle fans at the two poles; about 5000 vertices. Numbers are written as the shortest
text that reads back to the same double (Python's repr), as skelmorph writes them.

    python3 scripts/make_snake_mesh.py [OUT.obj]
"""
import math
import os
import sys

LENGTH = 6.0
AROUND = 48  # vertices around a ring (plus the seam copy for UVs)
RINGS = 100  # rings along the body
SCALES_AROUND = 12
SCALE_ROWS = 60


def radius(t):
    """The body's radius at t = z / LENGTH: a head, a neck, the body, a tapering tail."""
    if t < 0.05:  # the head's rounded front
        return 0.2 * math.sqrt(max(0.0, 1 - ((0.05 - t) / 0.05) ** 2))
    if t < 0.09:  # the head narrowing to the neck
        return 0.2 - 0.05 * (t - 0.05) / 0.04
    if t < 0.3:  # the neck swelling to the body
        return 0.15 + 0.04 * math.sin(0.5 * math.pi * (t - 0.09) / 0.21)
    return 0.02 + 0.17 * (1 - (t - 0.3) / 0.7) ** 1.3  # the tail


def scale_bump(theta, z):
    """The scales: 1 at a scale's centre, 0 on its rim, a diamond lattice."""
    b = z / LENGTH * SCALE_ROWS
    row = math.floor(b)
    a = theta / (2 * math.pi) * SCALES_AROUND + (0.5 if row % 2 else 0.0)
    da, db = a - math.floor(a) - 0.5, b - row - 0.5
    d = abs(da) + abs(db)  # a diamond
    return max(0.0, 1 - 2 * d) ** 0.5


def ring_point(i, j):
    t = (i + 0.5) / RINGS
    z = t * LENGTH
    theta = 2 * math.pi * j / AROUND
    r = radius(t)
    r *= 1 + 0.06 * scale_bump(theta, z)
    x, y = r * math.cos(theta), r * math.sin(theta)
    if t < 0.09:
        y *= 0.75  # the head is flat
    if x < -0.6 * r:  # the belly plates: flattened underneath (-x)
        x = -0.6 * r - 0.3 * (-x - 0.6 * r)
    return (x, y, z)


def build():
    positions, uvs, faces = [], [], []
    index = {}
    for i in range(RINGS):
        for j in range(AROUND + 1):  # the seam column twice: its own UVs
            index[(i, j)] = len(positions)
            positions.append(ring_point(i, j % AROUND))
            uvs.append((j / AROUND, (i + 0.5) / RINGS))
    head = len(positions)
    positions.append((0.0, 0.0, 0.0))
    uvs.append((0.5, 0.0))
    tail = len(positions)
    positions.append((0.0, 0.0, LENGTH))
    uvs.append((0.5, 1.0))
    for i in range(RINGS - 1):
        for j in range(AROUND):  # quads, counter-clockwise seen from outside
            faces.append((index[(i, j)], index[(i, j + 1)], index[(i + 1, j + 1)], index[(i + 1, j)]))
    for j in range(AROUND):
        faces.append((head, index[(0, j + 1)], index[(0, j)]))
        faces.append((tail, index[(RINGS - 1, j)], index[(RINGS - 1, j + 1)]))
    return positions, uvs, faces


def normals_of(positions, faces):
    acc = [[0.0, 0.0, 0.0] for _ in positions]
    for f in faces:
        a = positions[f[0]]
        for k in range(1, len(f) - 1):
            b, c = positions[f[k]], positions[f[k + 1]]
            u = [b[m] - a[m] for m in range(3)]
            v = [c[m] - a[m] for m in range(3)]
            n = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
            for w in (f[0], f[k], f[k + 1]):
                for m in range(3):
                    acc[w][m] += n[m]
    out = []
    for n in acc:
        length = math.sqrt(sum(x * x for x in n)) or 1.0
        out.append(tuple(x / length for x in n))
    # The seam's two copies share one normal (the mesh is smooth across the seam).
    for i in range(RINGS):
        a, b = i * (AROUND + 1), i * (AROUND + 1) + AROUND
        out[b] = out[a]
    return out


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    default = os.path.join(here, "..", "scenes", "meshes", "snake.obj")
    path = os.path.normpath(sys.argv[1] if len(sys.argv) > 1 else default)
    positions, uvs, faces = build()
    normals = normals_of(positions, faces)
    lines = ["# a segmented snake with scales along z (scripts/make_snake_mesh.py)", "o snake"]
    lines += ["v %r %r %r" % p for p in positions]
    lines += ["vt %r %r" % t for t in uvs]
    lines += ["vn %r %r %r" % n for n in normals]
    lines.append("s 1")
    for f in faces:
        lines.append("f " + " ".join("%d/%d/%d" % (k + 1, k + 1, k + 1) for k in f))
    with open(path, "w") as out:
        out.write("\n".join(lines) + "\n")
    print("%s: %d vertices, %d faces" % (path, len(positions), len(faces)))


if __name__ == "__main__":
    main()
