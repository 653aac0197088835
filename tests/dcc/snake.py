"""The Blender side of docs/deform.md's checks, benchmark and pictures: the keys of
scenes/fig5.toml as curve objects, scripts/make_snake_mesh.py's snake as a mesh object, a
Curve-modifier copy of a mesh on a curve object (Blender's own axial deformation, the peer),
and the measures both are compared by (edge stretch, flipped faces); and Blender's own tube
of a curve (Geometry Nodes Curve to Mesh), the live tube's peer."""
import importlib.util
import os
import statistics
import time

import bpy
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))


def median_of(step, frames):
    """The median wall time (s) of step(f) over `frames`, after one warm call (the benchmarks'
    one way of timing a frame change or a part of one)."""
    step(frames[-1])
    ts = []
    for f in frames:
        t = time.perf_counter()
        step(f)
        ts.append(time.perf_counter() - t)
    return statistics.median(ts)


def evaluation_median(me, positions, frames):
    """The median time (s) of Blender's depsgraph evaluating mesh `me` (view_layer.update())
    after positions[f] were written into it (foreach_set("co") and update(), not timed)."""
    def evaluate(f):
        me.vertices.foreach_set("co", positions[f])
        me.update()
        t = time.perf_counter()
        bpy.context.view_layer.update()
        return time.perf_counter() - t

    evaluate(frames[-1])
    return statistics.median(evaluate(f) for f in frames)


def fig5_keys(sm):
    """scenes/fig5.toml's two keys (a segment along z, a spiral) as the scene evaluates them
    (40 points each) and their frames (1, 48)."""
    sc = sm.Scene.load(os.path.join(ROOT, "scenes", "fig5.toml"))
    return [(sc.first, sc.frame(sc.first).curves["fig5"]), (sc.last, sc.frame(sc.last).curves["fig5"])]


def fig5_live_blend(sm, name="key", **options):
    """The demo's curves blended live in a new empty file: fig5_keys as poly curves NAME0,
    NAME1, the frame range theirs, blend_selected of them (samples 40, radius 0.12, `options`
    besides). Returns (the operator's result, the live blend, the key objects)."""
    bpy.ops.wm.read_homefile(use_empty=True)
    sc = bpy.context.scene
    keys = fig5_keys(sm)
    sc.frame_start, sc.frame_end = keys[0][0], keys[-1][0]
    sc.frame_set(keys[0][0])
    objs = [poly_curve(sc.collection, "%s%d" % (name, i), p) for i, (f, p) in enumerate(keys)]
    for o in objs:
        o.select_set(True)
    bpy.context.view_layer.objects.active = objs[0]
    r = bpy.ops.skelmorph.blend_selected(frames="%d, %d" % (keys[0][0], keys[1][0]), samples=40,
                                         radius_start=0.12, radius_end=0.12, **options)
    return r, bpy.context.active_object, objs


def curve_to_mesh(obj, sides, radius):
    """A Geometry Nodes modifier on curve object `obj`: Curve to Mesh with a Curve Circle of
    `sides` and `radius` as its profile, caps filled (Blender's own tube of a curve)."""
    ng = bpy.data.node_groups.new("curve_to_mesh", "GeometryNodeTree")
    ng.inputs.new("NodeSocketGeometry", "Geometry")
    ng.outputs.new("NodeSocketGeometry", "Geometry")
    gin, gout = ng.nodes.new("NodeGroupInput"), ng.nodes.new("NodeGroupOutput")
    c2m = ng.nodes.new("GeometryNodeCurveToMesh")
    circle = ng.nodes.new("GeometryNodeCurvePrimitiveCircle")
    circle.inputs["Resolution"].default_value = sides
    circle.inputs["Radius"].default_value = radius
    c2m.inputs["Fill Caps"].default_value = True
    ng.links.new(gin.outputs[0], c2m.inputs["Curve"])
    ng.links.new(circle.outputs["Curve"], c2m.inputs["Profile Curve"])
    ng.links.new(c2m.outputs["Mesh"], gout.inputs[0])
    mod = obj.modifiers.new("curve_to_mesh", "NODES")
    mod.node_group = ng
    return mod


def poly_curve(collection, name, pts):
    cu = bpy.data.curves.new(name, "CURVE")
    cu.dimensions = "3D"
    sp = cu.splines.new("POLY")
    sp.points.add(len(pts) - 1)
    co = np.concatenate([np.asarray(pts, dtype=np.float64), np.ones((len(pts), 1))], axis=1)
    sp.points.foreach_set("co", co.astype(np.float32).ravel())
    o = bpy.data.objects.new(name, cu)
    collection.objects.link(o)
    return o


def set_poly(obj, pts):
    co = np.concatenate([np.asarray(pts, dtype=np.float64), np.ones((len(pts), 1))], axis=1)
    obj.data.splines[0].points.foreach_set("co", co.astype(np.float32).ravel())
    obj.data.update_tag()


def snake_geometry():
    """(positions (V, 3), uvs (V, 2), faces [tuple], normals (V, 3)) of scripts/make_snake_mesh.py."""
    spec = importlib.util.spec_from_file_location("make_snake_mesh",
                                                  os.path.join(ROOT, "scripts", "make_snake_mesh.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    positions, uvs, faces = mod.build()
    return (np.array(positions), np.array(uvs), faces, np.array(mod.normals_of(positions, faces)))


def mesh_object(collection, name, positions, faces, uvs=None, normals=None):
    """A mesh object of polygons `faces` (lists of vertex indices), per-vertex UVs and
    custom normals when given, smooth shaded."""
    me = bpy.data.meshes.new(name)
    me.vertices.add(len(positions))
    me.vertices.foreach_set("co", np.asarray(positions, dtype=np.float32).ravel())
    flat = np.array([v for f in faces for v in f], dtype=np.int32)
    totals = np.array([len(f) for f in faces], dtype=np.int32)
    me.loops.add(len(flat))
    me.loops.foreach_set("vertex_index", flat)
    me.polygons.add(len(faces))
    me.polygons.foreach_set("loop_start", (np.cumsum(totals) - totals).astype(np.int32))
    me.polygons.foreach_set("loop_total", totals)
    me.polygons.foreach_set("use_smooth", np.ones(len(faces), dtype=bool))
    me.update(calc_edges=True)
    if uvs is not None:
        me.uv_layers.new(name="UVMap").data.foreach_set("uv", np.asarray(uvs, dtype=np.float32)[flat].ravel())
    if normals is not None:
        me.use_auto_smooth = True
        me.normals_split_custom_set_from_vertices(np.asarray(normals, dtype=np.float32))
    me.validate()
    o = bpy.data.objects.new(name, me)
    collection.objects.link(o)
    return o


def tube_grid(rings, around, length=6.0, radius=0.15):
    """A closed-around tube of rings x around vertices along z from 0 to `length` (quads):
    the big meshes of the benchmark."""
    z = np.repeat(np.linspace(0.0, length, rings), around)
    a = np.tile(2 * np.pi * np.arange(around) / around, rings)
    pos = np.stack([radius * np.cos(a), radius * np.sin(a), z], axis=1)
    i = np.arange(rings - 1)[:, None] * around
    j = np.arange(around)[None, :]
    q = np.stack([i + j, i + (j + 1) % around, i + around + (j + 1) % around, i + around + j], axis=2)
    return pos, q.reshape(-1, 4)


def mesh_object_fast(collection, name, positions, quads):
    me = bpy.data.meshes.new(name)
    me.vertices.add(len(positions))
    me.vertices.foreach_set("co", positions.astype(np.float32).ravel())
    me.loops.add(4 * len(quads))
    me.loops.foreach_set("vertex_index", quads.astype(np.int32).ravel())
    me.polygons.add(len(quads))
    me.polygons.foreach_set("loop_start", np.arange(0, 4 * len(quads), 4, dtype=np.int32))
    me.polygons.foreach_set("loop_total", np.full(len(quads), 4, dtype=np.int32))
    me.update(calc_edges=True)
    o = bpy.data.objects.new(name, me)
    collection.objects.link(o)
    return o


def curve_modifier_copy(collection, name, src, curve_obj):
    """A copy of mesh object `src` (its rest shape, along +z from the curve's origin) bent by
    Blender's Curve modifier onto `curve_obj` (deform axis +Z; the curve's Stretch and
    Bounds Clamp on: the mesh spans the whole curve)."""
    curve_obj.data.use_stretch = True
    curve_obj.data.use_deform_bounds = True
    o = bpy.data.objects.new(name, src.data.copy())
    collection.objects.link(o)
    m = o.modifiers.new("Curve", "CURVE")
    m.object, m.deform_axis = curve_obj, "POS_Z"
    return o


def curve_modifier_result(collection, src, pts, tag):
    """`src` through the Curve modifier on a poly curve object of `pts`: world vertices."""
    cobj = poly_curve(collection, "inbetween_%s" % tag, pts)
    return evaluated(curve_modifier_copy(collection, "curve_modifier_%s" % tag, src, cobj))


def axial_jump(rest, moved, around=49, rings=100):
    """The largest ratio between the stretches of two consecutive edges along the snake's
    body (ring i to i + 1 and i + 1 to i + 2 on one column): 1 where the stretch is smooth."""
    g = moved[:rings * around].reshape(rings, around, 3)
    r = rest[:rings * around].reshape(rings, around, 3)
    s = np.linalg.norm(np.diff(g, axis=0), axis=2) / np.linalg.norm(np.diff(r, axis=0), axis=2)
    q = s[1:] / s[:-1]
    return float(np.maximum(q, 1 / q).max())


def measures(base, rest, rest_curve, moved, curve):
    """The snake's comparison figures for a deformed copy `moved` of `rest`."""
    hi, lo = stretch(rest, moved, edges_of(base.data))
    return {"stretch": hi, "compression": lo, "jump": axial_jump(rest, moved),
            "flipped": flipped(rest, moved, polygons_of(base.data), rest_curve, curve)}


def describe(m):
    return ("edge stretch %.4f, compression %.4f, jump %.4f, %d flipped"
            % (m["stretch"], m["compression"], m["jump"], m["flipped"]))


def evaluated(obj):
    """The evaluated mesh's vertices (world space, float64) and its polygons (lists)."""
    dg = bpy.context.evaluated_depsgraph_get()
    ev = obj.evaluated_get(dg)
    me = ev.to_mesh()
    co = np.empty(3 * len(me.vertices), dtype=np.float32)
    me.vertices.foreach_get("co", co)
    ev.to_mesh_clear()
    m = np.array(obj.matrix_world, dtype=np.float64)
    return co.reshape(-1, 3).astype(np.float64) @ m[:3, :3].T + m[:3, 3]


def edges_of(me):
    e = np.empty(2 * len(me.edges), dtype=np.int32)
    me.edges.foreach_get("vertices", e)
    return e.reshape(-1, 2)


def polygons_of(me):
    lv = np.empty(len(me.loops), dtype=np.int32)
    me.loops.foreach_get("vertex_index", lv)
    return [lv[p.loop_start:p.loop_start + p.loop_total] for p in me.polygons]


def stretch(rest, moved, edges):
    """(largest, smallest) ratio of an edge's length deformed to its length at rest."""
    a = np.linalg.norm(rest[edges[:, 0]] - rest[edges[:, 1]], axis=1)
    b = np.linalg.norm(moved[edges[:, 0]] - moved[edges[:, 1]], axis=1)
    r = b / a
    return float(r.max()), float(r.min())


def _nearest_on(curve, x):
    """The nearest point of the polyline `curve` to each row of x (brute force)."""
    a, b = curve[:-1], curve[1:]
    d = b - a
    t = np.clip(np.einsum("pij,ij->pi", x[:, None, :] - a[None], d) / np.einsum("ij,ij->i", d, d), 0, 1)
    q = a[None] + t[..., None] * d[None]
    k = np.argmin(np.linalg.norm(x[:, None, :] - q, axis=2), axis=1)
    return q[np.arange(len(x)), k]


def outward(points, polygons, curve):
    """Per polygon: the sign of (its Newell normal . (its centre - the nearest curve point)):
    +1 facing away from the skeleton, as the snake's faces do at rest."""
    n = np.zeros((len(polygons), 3))
    c = np.zeros((len(polygons), 3))
    for i, p in enumerate(polygons):
        v = points[p]
        n[i] = np.cross(v, np.roll(v, -1, axis=0)).sum(axis=0)
        c[i] = v.mean(axis=0)
    return np.sign(np.einsum("ij,ij->i", n, c - _nearest_on(curve, c)))


def flipped(rest, moved, polygons, rest_curve, curve):
    """Polygons whose facing (outward) changes from the rest to the deformed mesh."""
    return int(np.count_nonzero(outward(rest, polygons, rest_curve) != outward(moved, polygons, curve)))
