#!/usr/bin/env python3
"""Measures a deformed bar (tests/deform_tests.sh): `measure.py rest IN OUT` prints the largest
distance between their vertices; `measure.py rigid IN OUT` the largest distance between OUT
and IN moved by make_cases.rigid; `measure.py arc OUT` the largest change of a vertex's
distance to the arc's circle (radius L / pi about (0, L / pi, 0), in z = 0), relative to R;
`measure.py same IN OUT` exits 1 unless every line but the v and vn lines is the input's."""
import math
import sys

sys.path.insert(0, __import__("os").path.dirname(__file__))
from make_cases import R, L, rigid  # noqa: E402


def verts(path):
    return [[float(x) for x in l.split()[1:4]] for l in open(path) if l.startswith("v ")]


mode = sys.argv[1]
if mode == "rest":
    a, b = verts(sys.argv[2]), verts(sys.argv[3])
    print(max(math.dist(p, q) for p, q in zip(a, b)) if len(a) == len(b) else 1e300)
elif mode == "rigid":
    a, b = verts(sys.argv[2]), verts(sys.argv[3])
    print(max(math.dist(rigid(p), q) for p, q in zip(a, b)) if len(a) == len(b) else 1e300)
elif mode == "arc":
    rad = L / math.pi
    worst = 0.0
    for x, y, z in verts(sys.argv[2]):
        d = math.hypot(math.hypot(x, y - rad) - rad, z)
        worst = max(worst, abs(d - R) / R)
    print(worst)
elif mode == "same":
    a = [l for l in open(sys.argv[2]) if not l.startswith(("v ", "vn "))]
    b = [l for l in open(sys.argv[3]) if not l.startswith(("v ", "vn "))]
    sys.exit(0 if a == b and len(verts(sys.argv[2])) == len(verts(sys.argv[3])) else 1)
elif mode == "normals":  # the largest |n . (p - c)| / |p - c| - 1 on the arc: normals radial
    rad = L / math.pi
    ps = verts(sys.argv[2])
    ns = [[float(x) for x in l.split()[1:4]] for l in open(sys.argv[2]) if l.startswith("vn ")]
    worst = 0.0
    for (x, y, z), n in zip(ps, ns):
        r = math.hypot(x, y - rad)
        c = (x * rad / r, rad + (y - rad) * rad / r, 0.0)  # the nearest point of the circle
        d = [x - c[0], y - c[1], z - c[2]]
        worst = max(worst, abs(sum(a * b for a, b in zip(n, d)) / math.hypot(*d) - 1))
    print(worst)
