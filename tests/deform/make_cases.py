#!/usr/bin/env python3
"""Writes the deform command's test inputs into a folder: a bar mesh (a quad tube of radius R
around the x axis from 0 to L, with vt and vn lines, a material and an object name), the same
bar with its normals shared as Blender's OBJ exporter writes them (bar_shared.obj: one vn a
side, used by every ring), its rest segment, a circular arc of the same length starting at the segment's first point along its
direction, and the arc moved rigidly. Standard library only (tests/deform_tests.sh)."""
import math
import sys

R, L, RINGS, SIDES, N = 0.1, 2.0, 65, 12, 64


def rigid(p):  # a rotation about (1, 2, 3) by 0.7 rad, then a translation
    ax = [1 / math.sqrt(14), 2 / math.sqrt(14), 3 / math.sqrt(14)]
    c, s = math.cos(0.7), math.sin(0.7)
    d = sum(a * b for a, b in zip(ax, p))
    cr = [ax[1] * p[2] - ax[2] * p[1], ax[2] * p[0] - ax[0] * p[2], ax[0] * p[1] - ax[1] * p[0]]
    return [p[k] * c + cr[k] * s + ax[k] * d * (1 - c) + (0.3, -1.2, 2.5)[k] for k in range(3)]


def bar(path, shared):
    """The bar: one vn a vertex, or (shared) one vn a side used by every ring."""
    with open(path, "w") as o:
        o.write("# a bar\nmtllib bar.mtl\no bar\nusemtl skin\n")
        for i in range(RINGS):
            for j in range(SIDES):
                a = 2 * math.pi * j / SIDES
                o.write("v %r %r %r\n" % (L * i / (RINGS - 1), R * math.cos(a), R * math.sin(a)))
        for i in range(RINGS):
            for j in range(SIDES):
                o.write("vt %r %r\n" % (j / SIDES, i / (RINGS - 1)))
        for i in range(1 if shared else RINGS):  # per vertex: each turns with its own vertex
            for j in range(SIDES):
                a = 2 * math.pi * j / SIDES
                o.write("vn 0 %r %r\n" % (math.cos(a), math.sin(a)))
        o.write("s 1\n")
        for i in range(RINGS - 1):
            for j in range(SIDES):
                q = [i * SIDES + j, i * SIDES + (j + 1) % SIDES,
                     (i + 1) * SIDES + (j + 1) % SIDES, (i + 1) * SIDES + j]
                o.write("f " + " ".join("%d/%d/%d" % (k + 1, k + 1, (k % SIDES if shared else k) + 1)
                                        for k in q) + "\n")


def main(out):
    bar(f"{out}/bar.obj", False)
    bar(f"{out}/bar_shared.obj", True)
    rest = [(L * i / (N - 1), 0.0, 0.0) for i in range(N)]
    rad = L / math.pi
    arc = [(rad * math.sin(math.pi * i / (N - 1)), rad * (1 - math.cos(math.pi * i / (N - 1))), 0.0)
           for i in range(N)]
    for name, pts in (("rest", rest), ("arc", arc), ("moved", [rigid(p) for p in arc])):
        with open(f"{out}/{name}.xyz", "w") as o:
            o.writelines("%r %r %r\n" % tuple(p) for p in pts)


if __name__ == "__main__":
    main(sys.argv[1])
