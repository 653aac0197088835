#!/usr/bin/env python3
"""Measures a deformed bar (tests/deform_tests.sh): `measure.py rest IN OUT` prints the largest
distance between their vertices; `measure.py rigid IN OUT` the largest distance between OUT
and IN moved by make_cases.rigid; `measure.py arc OUT` the largest change of a vertex's
distance to the arc's circle (radius L / pi about (0, L / pi, 0), in z = 0), relative to R;
`measure.py same IN OUT` exits 1 unless every line but the v and vn lines is the input's;
`measure.py normals OUT` the largest departure from radial of a face corner's normal at its
vertex (corners paired through the f lines' v/vt/vn, so shared vn lines are measured at every
vertex that uses them); `measure.py corners IN OUT` exits 1 unless every face corner has the
same vertex and texture coordinate numbers in both and a normal within 1e-12 of the input's,
and every line but the v, vn and f lines is the input's (a file whose shared normals were
split); `measure.py ply IN.obj OUT.ply` the largest distance between IN's vertices and those
of OUT, a binary little-endian PLY as skelmorph writes one (x y z floats or doubles)."""
import math
import sys

sys.path.insert(0, __import__("os").path.dirname(__file__))
from make_cases import R, L, rigid  # noqa: E402


def verts(path):
    return [[float(x) for x in l.split()[1:4]] for l in open(path) if l.startswith("v ")]


def corners(path):
    """Each face corner as (vertex index, vt index, normal (nx, ny, nz)), in file order; OBJ
    indices from 1 or negative from the last line defined so far."""
    nv = nvt = 0
    normals, out = [], []
    for line in open(path):
        tok = line.split("#")[0].split()
        if not tok:
            continue
        if tok[0] == "v":
            nv += 1
        elif tok[0] == "vt":
            nvt += 1
        elif tok[0] == "vn":
            normals.append(tuple(float(x) for x in tok[1:4]))
        elif tok[0] == "f":
            for c in tok[1:]:
                v, t, n = (c.split("/") + ["", ""])[:3]
                ix = [int(x) if x else 0 for x in (v, t, n)]
                ix = [i - 1 if i > 0 else count + i if i < 0 else -1
                      for i, count in zip(ix, (nv, nvt, len(normals)))]
                out.append((ix[0], ix[1], normals[ix[2]] if ix[2] >= 0 else None))
    return out


def ply_verts(path):
    """The x y z of a binary little-endian PLY's vertex element (the first element)."""
    import struct
    data = open(path, "rb").read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    head = data[:end].decode().splitlines()
    assert "format binary_little_endian 1.0" in head
    count, props, in_vertex = 0, [], False
    for line in head:
        tok = line.split()
        if tok[0] == "element":
            in_vertex = tok[1] == "vertex"
            count = int(tok[2]) if in_vertex else count
        elif tok[0] == "property" and in_vertex:
            props.append((tok[2], {"float": "f", "double": "d"}[tok[1]]))
    fmt = "<" + "".join(t for _, t in props)
    size, names = struct.calcsize(fmt), [n for n, _ in props]
    out = []
    for i in range(count):
        rec = dict(zip(names, struct.unpack_from(fmt, data, end + i * size)))
        out.append([rec["x"], rec["y"], rec["z"]])
    return out


def others(path):
    return [l for l in open(path) if not l.startswith(("v ", "vn ", "f "))]


mode = sys.argv[1]
if mode == "rest":
    a, b = verts(sys.argv[2]), verts(sys.argv[3])
    print(max(math.dist(p, q) for p, q in zip(a, b)) if len(a) == len(b) else 1e300)
elif mode == "ply":
    a, b = verts(sys.argv[2]), ply_verts(sys.argv[3])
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
elif mode == "corners":
    a, b = corners(sys.argv[2]), corners(sys.argv[3])
    same = len(a) == len(b) and others(sys.argv[2]) == others(sys.argv[3])
    for (v, t, n), (w, u, m) in zip(a, b):
        same = same and v == w and t == u and (n == m or (n is not None and m is not None and max(abs(x - y) for x, y in zip(n, m)) < 1e-12))
    sys.exit(0 if same and len(verts(sys.argv[2])) == len(verts(sys.argv[3])) else 1)
elif mode == "normals":  # the largest |n . (p - c)| / |p - c| - 1 on the arc: normals radial
    rad = L / math.pi
    ps = verts(sys.argv[2])
    worst = 0.0
    for v, _, n in corners(sys.argv[2]):
        x, y, z = ps[v]
        r = math.hypot(x, y - rad)
        c = (x * rad / r, rad + (y - rad) * rad / r, 0.0)  # the nearest point of the circle
        d = [x - c[0], y - c[1], z - c[2]]
        worst = max(worst, abs(sum(a * b for a, b in zip(n, d)) / math.hypot(*d) - 1))
    print(worst)
