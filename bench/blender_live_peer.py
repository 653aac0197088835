# The add-on's live tube against Blender's Geometry Nodes Curve to Mesh, in one headless
# Blender run (make bench-blender-live; docs/performance.md "Live in Blender"):
#   PYTHONPATH=build/python blender -b --factory-startup --python bench/blender_live_peer.py
# blend_selected of a poly segment and a helix, both with N points, samples = N, a 16-sided
# tube (flat caps): scene.frame_set(f) over 38 frames, the median per frame change (with the
# live option normals "blender", then "module"). The peer:
# a poly curve set to the same in-betweens (the same N points) with a Geometry Nodes
# modifier, Curve to Mesh with a 16-sided Curve Circle of the same radius, caps filled; each
# step writes the curve's points and updates the depsgraph (median over the same frames).
# Then where a live frame's time goes (each part alone, medians over the same frames), the
# floor no add-on can beat (foreach_set("co") of the same positions into a bare mesh of the
# same faces + update() + the depsgraph's evaluation: no skelmorph at all), and the live tube
# as the add-on should drive it: the scene's frame of the curve alone, skelmorph.TubeBuilder
# into its kept float32 buffer, foreach_set("co") once, update() (UVs written when they
# changed), the depsgraph's evaluation.
# N (default 10000) and ADDON (the add-on's parent folder, default blender/ of this checkout:
# another checkout's add-on for a before/after) from the environment.
import os
import statistics
import sys
import time

import bpy
import numpy as np

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.join(ROOT, "tests", "dcc"))
sys.path.insert(0, os.environ.get("ADDON") or os.path.join(ROOT, "blender"))
import snake  # noqa: E402  tests/dcc/snake.py
import skelmorph  # noqa: E402  (PYTHONPATH=build/python)
import skelmorph_blender  # noqa: E402
import skelmorph_blender.live as live  # noqa: E402
import skelmorph_blender.mesh_data as mesh_data  # noqa: E402

N = int(os.environ.get("N", "10000"))
SIDES, RADIUS, FIRST, LAST, FPS = 16, 0.1, 1, 40, 24.0
FRAMES = list(range(FIRST + 1, FIRST + 39))  # 38 frame changes


def curves(n):
    t = np.linspace(0.0, 1.0, n)
    segment = np.stack([4.0 * t, np.zeros(n), np.zeros(n)], axis=1)
    a = 6.0 * np.pi * t
    helix = np.stack([4.0 * t, np.cos(a), np.sin(a)], axis=1)
    return segment, helix


def median_of(step, frames):
    step(frames[-1])  # warm
    ts = []
    for f in frames:
        t = time.perf_counter()
        step(f)
        ts.append(time.perf_counter() - t)
    return statistics.median(ts)


def curve_to_mesh(obj):
    ng = bpy.data.node_groups.new("curve_to_mesh", "GeometryNodeTree")
    ng.inputs.new("NodeSocketGeometry", "Geometry")
    ng.outputs.new("NodeSocketGeometry", "Geometry")
    gin, gout = ng.nodes.new("NodeGroupInput"), ng.nodes.new("NodeGroupOutput")
    c2m = ng.nodes.new("GeometryNodeCurveToMesh")
    circle = ng.nodes.new("GeometryNodeCurvePrimitiveCircle")
    circle.inputs["Resolution"].default_value = SIDES
    circle.inputs["Radius"].default_value = RADIUS
    c2m.inputs["Fill Caps"].default_value = True
    ng.links.new(gin.outputs[0], c2m.inputs["Curve"])
    ng.links.new(circle.outputs["Curve"], c2m.inputs["Profile Curve"])
    ng.links.new(c2m.outputs["Mesh"], gout.inputs[0])
    mod = obj.modifiers.new("curve_to_mesh", "NODES")
    mod.node_group = ng
    return mod


skelmorph_blender.register()
bpy.ops.wm.read_homefile(use_empty=True)
col = bpy.context.scene.collection
sc = bpy.context.scene
sc.frame_start, sc.frame_end = FIRST, LAST
sc.frame_set(FIRST)
segment, helix = curves(N)
keys = [snake.poly_curve(col, "a_segment", segment), snake.poly_curve(col, "b_helix", helix)]
for o in keys:
    o.select_set(True)
bpy.context.view_layer.objects.active = keys[0]
r = bpy.ops.skelmorph.blend_selected(frames="%d, %d" % (FIRST, LAST), samples=N, sides=SIDES,
                                     radius_start=RADIUS, radius_end=RADIUS, caps="flat")
blend = bpy.context.active_object
assert r == {"FINISHED"} and not blend.skelmorph.error, blend.skelmorph.error
tube = blend.skelmorph.tube_object
ours = median_of(lambda f: sc.frame_set(f), FRAMES)
assert not blend.skelmorph.error, blend.skelmorph.error
nv = len(tube.data.vertices)
module_normals = None
if "normals" in blend.skelmorph.bl_rna.properties:  # the live option (an older add-on has none)
    blend.skelmorph.normals = "module"
    module_normals = median_of(lambda f: sc.frame_set(f), FRAMES)
    blend.skelmorph.normals = "blender"
inbetween = {f: live.evaluate(blend, f, FPS)[0] for f in FRAMES}
module_tube = median_of(lambda f: skelmorph.tube(inbetween[f], RADIUS, sides=SIDES, caps="flat"), FRAMES)
for o in (blend, tube):  # the peer's steps change no frame: the live objects stay as they are
    o.hide_viewport = True

peer = snake.poly_curve(col, "peer", inbetween[FRAMES[0]])
curve_to_mesh(peer)


def peer_step(f):
    snake.set_poly(peer, inbetween[f])
    bpy.context.view_layer.update()


theirs = median_of(peer_step, FRAMES)
dg = bpy.context.evaluated_depsgraph_get()
ev = peer.evaluated_get(dg)
pv = len(ev.to_mesh().vertices)
ev.to_mesh_clear()
peer.hide_viewport = True


class NoTube:
    """The live object's options without the tube: its scene is the curve's alone."""

    def __init__(self, s):
        self._s = s

    def __getattr__(self, name):
        return False if name == "use_tube" else getattr(self._s, name)


def only(obj):
    """Shows `obj` alone among the bench's objects: the depsgraph evaluates it alone."""
    for o in (blend, tube, peer, floor_obj):  # noqa: F821 (floor_obj: made before the first call)
        o.hide_viewport = o is not obj
    bpy.context.view_layer.update()


def write_faces(me, faces, uv):
    """The add-on's first write of a tube (mesh_data.set_tube's faces branch): quads, loops, UVs."""
    loops, start, total = mesh_data.polygons(faces)
    me.clear_geometry()
    me.vertices.add(len(uv))
    me.loops.add(len(loops))
    me.polygons.add(len(total))
    me.loops.foreach_set("vertex_index", loops)
    me.polygons.foreach_set("loop_start", start)
    me.polygons.foreach_set("loop_total", total)
    me.polygons.foreach_set("use_smooth", np.ones(len(total), dtype=bool))
    me.update(calc_edges=True)
    layer = me.uv_layers.get("UVMap") or me.uv_layers.new(name="UVMap")
    return loops, layer


def parts(value, curve_value):
    """Where a live frame's time goes, each part alone (ms): [(what, ms)]."""
    me, out = tube.data, []
    meshes = {f: live.evaluate_scene(value, f)[1] for f in FRAMES}
    co = {f: np.asarray(meshes[f].vertices, dtype=np.float32).ravel() for f in FRAMES}
    loops = mesh_data.polygons(meshes[FRAMES[0]].faces)[0]
    layer = me.uv_layers.get("UVMap")
    out.append(("Scene.frame: the blend and the tube (module)", median_of(lambda f: live.scene_frame(value, f), FRAMES)))
    out.append(("  of which the blend (the scene of the curve alone)",
                median_of(lambda f: live.scene_frame(curve_value, f), FRAMES)))
    out.append(("skelmorph.tube of the in-between (module)", module_tube))
    out.append(("the tube's vertices into float32 (numpy astype)",
                median_of(lambda f: np.asarray(meshes[f].vertices, dtype=np.float32).ravel(), FRAMES)))
    out.append(("mesh_data._topology (the faces' key)", median_of(lambda f: mesh_data._topology(meshes[f], blend.skelmorph, False), FRAMES)))
    out.append(("the UVs compared with the last ones", median_of(lambda f: np.array_equal(meshes[f].uv, meshes[FRAMES[0]].uv), FRAMES)))
    out.append(("the UVs gathered per loop and foreach_set('uv')",
                median_of(lambda f: layer.data.foreach_set("uv", meshes[f].uv[loops].ravel()), FRAMES)))
    out.append(("foreach_set('co') of float32", median_of(lambda f: me.vertices.foreach_set("co", co[f]), FRAMES)))
    out.append(("mesh.update()", median_of(lambda f: me.update(), FRAMES)))
    only(tube)

    def evaluate(f):
        me.vertices.foreach_set("co", co[f])
        me.update()
        t = time.perf_counter()
        bpy.context.view_layer.update()
        return time.perf_counter() - t

    evaluate(FRAMES[-1])
    out.append(("the depsgraph's evaluation of the tube (positions changed)", statistics.median(evaluate(f) for f in FRAMES)))
    return out, co


value = live.live_scene(blend, FPS)
curve_value = live.scene_of(skelmorph, blend.skelmorph.skeleton, NoTube(blend.skelmorph), live.live_keys(blend),
                            FPS, "bench")
floor_me = tube.data.copy()
while floor_me.uv_layers:
    floor_me.uv_layers.remove(floor_me.uv_layers[0])
floor_obj = bpy.data.objects.new("floor", floor_me)
col.objects.link(floor_obj)
breakdown, co = parts(value, curve_value)


def floor_step(me, f):
    me.vertices.foreach_set("co", co[f])
    me.update()
    bpy.context.view_layer.update()


only(floor_obj)
floor = median_of(lambda f: floor_step(floor_me, f), FRAMES)
only(tube)
floor_uv = median_of(lambda f: floor_step(tube.data, f), FRAMES)
floor_me.attributes.new("UVMap", "FLOAT2", "CORNER")  # what Blender 3.5 makes of a UV map
only(floor_obj)
floor_attr = median_of(lambda f: floor_step(floor_me, f), FRAMES)

builder = skelmorph.TubeBuilder(RADIUS, sides=SIDES, caps="flat")
me, state = tube.data, {}
only(tube)


def builder_step(f, uv=True):
    t = [time.perf_counter()]
    fr, name = live.scene_frame(curve_value, f)
    t.append(time.perf_counter())
    if builder.build(fr.curves[name]):  # the faces changed: written once
        state["loops"], state["layer"] = write_faces(me, builder.faces, builder.uv)
        state["uv"] = np.empty((len(state["loops"]), 2), dtype=np.float32)
    t.append(time.perf_counter())
    me.vertices.foreach_set("co", builder.vertices32.reshape(-1))
    t.append(time.perf_counter())
    if uv and builder.uv_changed:
        np.take(builder.uv, state["loops"], axis=0, out=state["uv"])
        state["layer"].data.foreach_set("uv", state["uv"].reshape(-1))
    me.update()
    t.append(time.perf_counter())
    bpy.context.view_layer.update()
    t.append(time.perf_counter())
    state.setdefault(uv, []).append(np.diff(t))


ours_builder = median_of(builder_step, FRAMES)
assert min(ts[-1] for ts in state[True]) > 0 and len(me.vertices) == nv
ours_builder_no_uv = median_of(lambda f: builder_step(f, uv=False), FRAMES)
attr_builder, attr_state = skelmorph.TubeBuilder(RADIUS, sides=SIDES, caps="flat"), {}


def attr_step(f):
    """TubeBuilder's way into the bare mesh of the same faces, its UVs a FLOAT2 corner attribute."""
    fr, name = live.scene_frame(curve_value, f)
    if attr_builder.build(fr.curves[name]):  # the faces are floor_me's already
        attr_state["loops"] = mesh_data.polygons(attr_builder.faces)[0]
        attr_state["uv"] = np.empty((len(attr_state["loops"]), 2), dtype=np.float32)
    floor_me.vertices.foreach_set("co", attr_builder.vertices32.reshape(-1))
    if attr_builder.uv_changed:
        np.take(attr_builder.uv, attr_state["loops"], axis=0, out=attr_state["uv"])
        floor_me.attributes["UVMap"].data.foreach_set("vector", attr_state["uv"].reshape(-1))
    floor_me.update()
    bpy.context.view_layer.update()


only(floor_obj)
ours_attr = median_of(attr_step, FRAMES)
only(tube)
builder_step(FRAMES[3])
got = np.empty(3 * len(me.vertices), dtype=np.float32)
me.vertices.foreach_get("co", got)
fr, name = live.scene_frame(curve_value, FRAMES[3])
assert np.array_equal(got, skelmorph.tube(fr.curves[name], RADIUS, sides=SIDES).vertices.astype(np.float32).ravel())
build_only = median_of(lambda f: builder.build(inbetween[f]), FRAMES)

print("N = %d points, samples = N, %d-sided tube, median of %d frame changes" % (N, SIDES, len(FRAMES)))
print("  %-62s %9s %8s %10s" % ("", "vertices", "ms", "frames/s"))


def row(what, seconds, vertices=nv):
    print("  %-62s %9d %8.1f %10.0f" % (what, vertices, 1e3 * seconds, 1 / seconds))


row("skelmorph live tube, scene.frame_set", ours)
if module_normals is not None:
    row("  the same, normals 'module' (custom split normals)", module_normals)
row("Geometry Nodes Curve to Mesh, points + depsgraph", theirs, pv)
row("the add-on's way with skelmorph.TubeBuilder (+ UVs that changed)", ours_builder)
row("  the same, UVs not rewritten", ours_builder_no_uv)
row("  the same, UVs (that changed) as a FLOAT2 corner attribute", ours_attr)
row("  of which TubeBuilder.build of the in-between", build_only)
row("floor: foreach_set('co') + update() + depsgraph, bare mesh", floor)
row("  the same, the tube's mesh (its UV layer)", floor_uv)
row("  the same, the bare mesh with a FLOAT2 corner attribute", floor_attr)
print("  Curve to Mesh / skelmorph live tube: %.2fx; / TubeBuilder's way: %.2fx (UVs not rewritten %.2fx, "
      "UVs an attribute %.2fx); / floor: %.2fx"
      % (theirs / ours, theirs / ours_builder, theirs / ours_builder_no_uv, theirs / ours_attr, theirs / floor))
print("  60 frames a second (16.7 ms) is %s on this machine: the floor is %.1f ms"
      % ("reachable" if floor < 1 / 60 else "NOT reachable by any add-on", 1e3 * floor))
print("where the live tube's frame goes (each part alone, ms):")
for what, seconds in breakdown:
    print("  %-62s %8.1f" % (what, 1e3 * seconds))
for uv in (True, False):
    ms = 1e3 * np.median(np.array(state[uv][1:]), axis=0)  # the first: the faces written
    print("TubeBuilder's way, %s, inside the step (ms): Scene.frame of the curve %.1f, build %.1f, "
          "foreach_set('co') %.1f, UVs + update() %.1f, depsgraph %.1f"
          % ("UVs that changed" if uv else "UVs not rewritten", *ms))
