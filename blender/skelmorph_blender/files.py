# Small readers and writers of skelmorph's files that Blender has no stock importer for.
import os
import struct

import numpy as np


class FileError(Exception):
    pass


def frame_path(folder, name, frame, ext):
    """skelmorph's NAME.####.EXT (docs/scene-format.md)."""
    return os.path.join(folder, "%s.%04d.%s" % (name, frame, ext))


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
        f.write(struct.pack("<12siiffi", b"POINTCACHE2\0", 1, n, float(start_frame), 1.0, s))
        f.write(samples.tobytes())
    os.replace(tmp, path)


def read_pc2(path):
    """(samples (S, n, 3) float32, start frame)."""
    with open(path, "rb") as f:
        head = f.read(32)
        magic, version, n, start, rate, s = struct.unpack("<12siiffi", head)
        if magic != b"POINTCACHE2\0":
            raise FileError("%s: not a PC2 file" % path)
        data = np.frombuffer(f.read(), dtype="<f4")
    return data.reshape(s, n, 3), start
