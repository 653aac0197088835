# Writing the module's results into Blender meshes, straight from numpy buffers with
# foreach_set: a live curve's edge mesh, a live tube (its faces and UVs only when they
# changed, state.written), a deformed mesh's positions and custom normals, a mesh from a
# file's arrays.
import bpy
import numpy as np

from . import module, state
from .scene_text import loop_edges


def set_curve(me, pts):
    """The edge mesh of a curve: a chain, or a loop (one vertex a point, an edge closing it).
    Returns whether the curve is closed."""
    closed = module.get().is_closed(pts)
    n = len(pts) - 1  # edges; vertices: one fewer for a loop
    if len(me.vertices) != n + (not closed) or len(me.edges) != n or len(me.polygons):
        verts, edges = loop_edges(pts, closed)  # the edges only when they change
        me.clear_geometry()
        me.from_pydata(verts.tolist(), edges, [])
    else:
        me.vertices.foreach_set("co", np.asarray(pts[:n + (not closed)], dtype=np.float32).ravel())
    me.update()
    return closed


def _topology(mesh, s, closed):
    """What fixes a tube's faces (libskin's tubeSize): the point and face counts, whether
    its skeleton is a loop (no caps) and the options that shape them; equal keys: the faces
    are the same, only positions (and normals, UVs) move."""
    return (len(mesh.vertices), len(mesh.faces), closed, s.sides, s.caps, s.cap_rings,
            s.profile, s.normals)


def polygons(f):
    """The polygons of triangles f (F, 3): each aligned pair (a, b, c), (a, c, d) one quad
    a b c d (Blender splits a quad along 0-2: the same two triangles), the others as they are.
    (loops, loop_start, loop_total) int32; half the faces of a tube's sides for the depsgraph."""
    f = f.astype(np.int32)
    m = len(f) // 2 * 2
    a, b = f[0:m:2], f[1:m:2]
    quad = np.zeros(len(f), dtype=bool)
    quad[0:m:2] = (a[:, 0] == b[:, 0]) & (a[:, 2] == b[:, 1])
    drop = np.zeros(len(f), dtype=bool)
    drop[1:m:2] = quad[0:m:2]
    keep = ~drop
    total = np.where(quad, 4, 3)[keep].astype(np.int32)
    start = np.zeros(len(total), dtype=np.int32)
    np.cumsum(total[:-1], out=start[1:])
    loops = np.empty(int(total.sum()), dtype=np.int32)
    kept, q = f[keep], quad[keep]
    loops[start[:, None] + np.arange(3)] = kept
    nxt = np.flatnonzero(quad) + 1
    loops[start[q] + 3] = f[nxt, 2]
    return loops, start, total


def set_polygons(me, vertices, loops, start, total, smooth=False):
    """`me` remade with these vertices (V, 3) and polygons (loops, loop_start, loop_total)."""
    me.clear_geometry()  # custom normals go with the loops
    me.vertices.add(len(vertices))
    me.loops.add(len(loops))
    me.polygons.add(len(total))
    me.loops.foreach_set("vertex_index", np.asarray(loops, dtype=np.uint32))  # Blender's type: fast
    me.polygons.foreach_set("loop_start", np.asarray(start, dtype=np.int32))
    me.polygons.foreach_set("loop_total", np.asarray(total, dtype=np.int32))
    if smooth:
        me.polygons.foreach_set("use_smooth", np.ones(len(total), dtype=bool))
    me.vertices.foreach_set("co", np.asarray(vertices, dtype=np.float32).ravel())
    me.update(calc_edges=True)


def set_tube(me, tube, s, closed, faces=False, uv=False):
    """Writes a tube into `me`: a skelmorph.Mesh, or a skelmorph.TubeBuilder after its build
    (faces: that the build wrote its faces). The faces only when they changed or the topology
    key of `s`'s options did (or the mesh was changed by hand); positions by one foreach_set
    from the module's float32 buffer (and, with s.normals "module", custom normals). uv:
    False: the tube's UVs, written when their values changed; None: no UV map; (UVs (V, 2),
    changed, what they are): written when `changed` or the map holds other UVs (live.build_tube)."""
    v = tube.vertices32 if hasattr(tube, "vertices32") else np.asarray(tube.vertices, dtype=np.float32)
    key = _topology(tube, s, closed)
    last = state.written.get(me.name)
    if faces or last is None or last[0] != key or len(me.vertices) != len(v) \
            or len(me.loops) != len(last[2].index) or len(me.polygons) != last[3]:
        loops, start, total = polygons(tube.faces)
        set_polygons(me, v, loops, start, total, smooth=True)
        me.use_auto_smooth = s.normals == "module"
        corners, held = CornerUVs(loops), None  # what the UV map holds: nothing known
    else:
        corners, held = last[2], last[1]
        me.vertices.foreach_set("co", v.reshape(-1))
    held = _set_uv(me, tube, corners, held, uv)
    state.written[me.name] = (key, held, corners, len(me.polygons))
    if s.normals == "module":
        me.normals_split_custom_set_from_vertices(np.asarray(tube.normals, dtype=np.float32))
    me.update()


def _set_uv(me, tube, corners, held, uv):
    """set_tube's UV map (its `uv`); returns what the map holds now (state.written)."""
    layer = me.uv_layers.get("UVMap")
    if uv is None:  # no UV map in the live mesh
        if layer is not None:
            me.uv_layers.remove(layer)
        return None
    if uv is False:  # a Mesh's UVs: compared with the last ones written
        values = tube.uv
        write = not isinstance(held, np.ndarray) or not np.array_equal(held, values)
        tag = values.copy
    else:  # (values, changed, what they are: the builder, or its rest UVs)
        values, changed, what = uv
        write = changed or held is not what
        tag = lambda: what  # noqa: E731
    if len(values) and (write or layer is None):
        layer = layer or me.uv_layers.new(name="UVMap")
        layer.data.foreach_set("uv", corners(values))
        return tag()
    return held if len(values) else None


class CornerUVs:
    """Per-vertex UVs (V, 2) gathered at a mesh's corners `loops` (their vertex indices) into
    a buffer kept with the mesh's topology (state.written), flat float32 for foreach_set: one
    8-byte item a vertex by np.take into that buffer, an order of magnitude faster in a live
    update than numpy's row gather of (V, 2) into fresh memory (docs/performance.md)."""

    def __init__(self, loops):
        self.index = np.asarray(loops, dtype=np.intp)
        self._out = np.empty(len(self.index), dtype=np.int64)
        self._vertices = int(self.index.max()) + 1 if len(self.index) else 0

    def __call__(self, values):
        if len(values) < self._vertices:  # np.take's "clip" would write other vertices' UVs
            raise module.AddonError("tube: %d UVs for a mesh of %d vertices" % (len(values), self._vertices))
        pairs = np.ascontiguousarray(values, dtype=np.float32).view(np.int64).reshape(-1)
        np.take(pairs, self.index, out=self._out, mode="clip")  # every index is in range now
        return self._out.view(np.float32)


def set_positions(me, local, loop_normals=None):
    """A mesh's vertex positions (V, 3) and, given, its custom split normals (L, 3)."""
    me.vertices.foreach_set("co", np.asarray(local, dtype=np.float32).ravel())
    if loop_normals is not None:
        # The custom normals are stored relative to the face corners' spaces: those of the
        # new positions (update first: foreach_set leaves the old vertex normals cached).
        me.update()
        me.normals_split_custom_set(np.asarray(loop_normals, dtype=np.float32))
    me.update()


def mesh_from_file(path, name, object=None):
    """A new mesh of a mesh file read by the module (skelmorph.read_mesh: positions as
    written, no axis change, the vertices in the file's order; `object`: an OBJ object), with
    its corners' UVs when every corner has one."""
    sm = module.get()
    try:
        m = sm.read_mesh(path, object)
    except (sm.InputError, OSError) as e:
        raise module.AddonError(str(e))
    off = m.face_offsets
    me = bpy.data.meshes.new(name)
    set_polygons(me, m.vertices, m.face_vertices, off[:-1], np.diff(off))
    if m.uv is not None:
        me.uv_layers.new(name="UVMap").data.foreach_set("uv", m.uv.astype(np.float32).ravel())
    me.validate()
    return me


def curve_mesh(name, points, edges):
    me = bpy.data.meshes.new(name)
    me.from_pydata(np.asarray(points).tolist(), [tuple(e) for e in edges], [])
    return me


def vectors(me, name, count):
    """A FLOAT_VECTOR attribute's values (count, 3) float64."""
    a = np.empty(3 * count, dtype=np.float32)
    me.attributes[name].data.foreach_get("vector", a)
    return a.reshape(-1, 3).astype(np.float64)


def store_vectors(me, name, domain, values):
    """A FLOAT_VECTOR attribute `name` on `domain`, made anew with `values`."""
    if name in me.attributes:
        me.attributes.remove(me.attributes[name])
    a = me.attributes.new(name, "FLOAT_VECTOR", domain)
    a.data.foreach_set("vector", np.ascontiguousarray(values, dtype=np.float32).ravel())


def loop_vertices(me):
    lv = np.empty(len(me.loops), dtype=np.uint32)  # Blender's type: read at once
    me.loops.foreach_get("vertex_index", lv)
    return lv.view(np.int32)
