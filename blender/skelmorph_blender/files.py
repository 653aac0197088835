# Small readers and writers of skelmorph's files that Blender has no stock importer for.
import os
import struct

import numpy as np


class FileError(Exception):
    pass


PC2_HEADER = struct.Struct("<12siiffi")  # magic, version, points, start frame, rate, samples


def read_curve(path):
    """A skeleton curve file: (points (n, 3) float64, edges (e, 2) int) from an OBJ's v and
    l lines (one l per edge, or a polyline), or an .xyz file's 'x y z' lines (a chain)."""
    pts, edges = [], []
    try:
        with open(path, "r", encoding="utf-8") as f:
            obj = path.endswith(".obj")
            for ln, line in enumerate(f, 1):
                w = line.split()
                if not w or w[0].startswith("#"):
                    continue
                if obj and w[0] == "v":
                    pts.append([float(x) for x in w[1:4]])
                elif obj and w[0] == "l":
                    idx = [int(x.split("/")[0]) - 1 for x in w[1:]]
                    edges.extend(zip(idx, idx[1:]))
                elif not obj:
                    pts.append([float(x) for x in w[:3]])
    except (OSError, ValueError, IndexError) as e:
        raise FileError("%s: %s" % (path, e))
    if len(pts) < 2:
        raise FileError("%s: fewer than 2 points" % path)
    if not edges:
        edges = [(i, i + 1) for i in range(len(pts) - 1)]
    return np.asarray(pts, dtype=np.float64), np.asarray(edges, dtype=np.int64)


def read_off(path):
    """An OFF mesh (skelmorph's meshes = "off", NOFF with normals): (vertices (V, 3), faces)."""
    try:
        with open(path, "r", encoding="utf-8") as f:
            lines = [ln.split("#")[0].split() for ln in f]
        lines = [w for w in lines if w]
        if not lines or not lines[0][0].endswith("OFF"):
            raise FileError("%s: not an OFF file" % path)
        head = lines[0][1:] or lines[1]
        rest = lines[1:] if lines[0][1:] else lines[2:]
        nv, nf = int(head[0]), int(head[1])
        verts = np.asarray([w[:3] for w in rest[:nv]], dtype=np.float64).reshape(nv, 3)
        faces = [[int(x) for x in w[1:1 + int(w[0])]] for w in rest[nv:nv + nf]]
        if len(faces) != nf:
            raise FileError("%s: %d faces of %d" % (path, len(faces), nf))
        return verts, faces
    except (OSError, ValueError, IndexError) as e:
        raise FileError("%s: %s" % (path, e))


def write_pc2(path, samples, start_frame):
    """A PC2 point cache (the format Blender's Mesh Cache reads): samples (S, n, 3)."""
    samples = np.ascontiguousarray(samples, dtype="<f4")
    s, n = samples.shape[0], samples.shape[1]
    tmp = path + ".tmp"
    with open(tmp, "wb") as f:
        f.write(PC2_HEADER.pack(b"POINTCACHE2\0", 1, n, float(start_frame), 1.0, s))
        f.write(samples.tobytes())
    os.replace(tmp, path)


def check_pc2(path, points, start, samples):
    """Raises FileError unless `path` is a whole PC2 file of `samples` samples of `points`
    points (one a frame, rate 1) from frame `start`: what the Mesh Cache modifier is given."""
    try:
        size = os.path.getsize(path)
        with open(path, "rb") as f:
            head = f.read(PC2_HEADER.size)
    except OSError as e:
        raise FileError("%s: %s" % (path, e.strerror or e))
    if len(head) < PC2_HEADER.size:
        raise FileError("%s: %d bytes, shorter than a PC2 header (%d)" % (path, len(head), PC2_HEADER.size))
    magic, version, n, first, rate, s = PC2_HEADER.unpack(head)
    if magic != b"POINTCACHE2\0" or version != 1:
        raise FileError("%s: not a PC2 file (no POINTCACHE2 version 1 header)" % path)
    if n != points:
        raise FileError("%s: %d points a frame, its mesh has %d" % (path, n, points))
    if s != samples or first != start or rate != 1.0:
        raise FileError("%s: %d samples from frame %g (rate %g); the scene's frames %d-%d need %d "
                        "from %d (rate 1)" % (path, s, first, rate, start, start + samples - 1,
                                              samples, start))
    want = PC2_HEADER.size + 12 * samples * points
    if size != want:
        raise FileError("%s: %d bytes, a PC2 of %d samples of %d points has %d (%s)"
                        % (path, size, samples, points, want,
                           "truncated" if size < want else "extra bytes"))


def loop_edges(points, closed):
    """A curve's edge mesh: (vertices, edges). A closed curve (last point = first, as files
    and scenes spell it) is a loop: its vertices once, an edge back to vertex 0."""
    n = len(points)
    if closed:
        return points[:-1], [(i, (i + 1) % (n - 1)) for i in range(n - 1)]
    return points, [(i, i + 1) for i in range(n - 1)]


def read_pc2(path):
    """(samples (S, n, 3) float32, start frame)."""
    with open(path, "rb") as f:
        head = f.read(32)
        magic, version, n, start, rate, s = PC2_HEADER.unpack(head)
        if magic != b"POINTCACHE2\0":
            raise FileError("%s: not a PC2 file" % path)
        data = np.frombuffer(f.read(), dtype="<f4")
    return data.reshape(s, n, 3), start
