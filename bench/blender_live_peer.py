# The add-on's live tube against Blender's Geometry Nodes Curve to Mesh, in one headless
# Blender run (make bench-blender-live; docs/performance.md "Live in Blender"):
#   PYTHONPATH=build/python blender -b --factory-startup --python bench/blender_live_peer.py
# blend_selected of a poly segment and a helix, both with N points, samples = N, a 16-sided
# tube (flat caps): scene.frame_set(f) over 38 frames, the median per frame change: the
# add-on's own path (its TubeBuilder, live.py), with the live option UV map "changed" (the
# default), "rest" and "none", and normals "module". The peer: a poly curve set to the same
# in-betweens (the same N points) with a Geometry Nodes modifier, Curve to Mesh with a
# 16-sided Curve Circle of the same radius, caps filled; each step writes the curve's points
# and updates the depsgraph (median over the same frames). Then where a live frame's time
# goes (each part alone, medians over the same frames), and the floor no add-on can beat
# (foreach_set("co") of the same positions into a bare mesh of the same faces + update() +
# the depsgraph's evaluation: no skelmorph at all).
# N (default 10000) and ADDON (the add-on's parent folder, default blender/ of this checkout:
# another checkout's add-on for a before/after; an add-on without the UV map option or the
# TubeBuilder prints the rows it has) from the environment.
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


median_of = snake.median_of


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
module_normals, uv_maps = None, {}
props = blend.skelmorph.bl_rna.properties
if "uv_map" in props:  # the live option (an older add-on has none)
    for mode in ("rest", "none"):
        blend.skelmorph.uv_map = mode
        uv_maps[mode] = median_of(lambda f: sc.frame_set(f), FRAMES)
        assert not blend.skelmorph.error, blend.skelmorph.error
    blend.skelmorph.uv_map = "changed"
if "normals" in props:  # the live option (an older add-on has none)
    blend.skelmorph.normals = "module"
    module_normals = median_of(lambda f: sc.frame_set(f), FRAMES)
    blend.skelmorph.normals = "blender"
sc.frame_set(FRAMES[3])
got = np.empty(3 * nv, dtype=np.float32)
tube.data.vertices.foreach_get("co", got)
full = live.scene_of(skelmorph, blend.skelmorph.skeleton, blend.skelmorph, live.live_keys(blend), FPS, "bench")
want = live.scene_frame(full, FRAMES[3])[0].tubes[blend.skelmorph.skeleton + "_tube"].vertices
assert np.abs(got.reshape(-1, 3) - want).max() < 1e-5, "the live tube is not the scene's"
inbetween = {f: live.evaluate(blend, f, FPS)[0] for f in FRAMES}
module_tube = median_of(lambda f: skelmorph.tube(inbetween[f], RADIUS, sides=SIDES, caps="flat"), FRAMES)
for o in (blend, tube):  # the peer's steps change no frame: the live objects stay as they are
    o.hide_viewport = True

peer = snake.poly_curve(col, "peer", inbetween[FRAMES[0]])
snake.curve_to_mesh(peer, SIDES, RADIUS)


def peer_step(f):
    snake.set_poly(peer, inbetween[f])
    bpy.context.view_layer.update()


theirs = median_of(peer_step, FRAMES)
dg = bpy.context.evaluated_depsgraph_get()
ev = peer.evaluated_get(dg)
pv = len(ev.to_mesh().vertices)
ev.to_mesh_clear()
peer.hide_viewport = True
paired = None
if hasattr(live, "evaluate_frame"):  # this add-on: its path and the way before, frame by frame
    split = {"before": [], "addon": []}

    def before_step(f):
        """The way before (the scene's tube from Scene.frame, written by mesh_data.set_tube)."""
        t = [time.perf_counter()]
        fr, name = live.scene_frame(full, f)
        t.append(time.perf_counter())
        live.write(blend, fr.curves[name], fr.tubes[name + "_tube"])
        t.append(time.perf_counter())
        bpy.context.view_layer.update()
        t.append(time.perf_counter())
        split["before"].append(np.diff(t))

    def addon_step(f):
        """The add-on's refresh (live.refresh less the frame handler): TubeBuilder."""
        t = [time.perf_counter()]
        got = live.evaluate_frame(blend, f, FPS)
        t.append(time.perf_counter())
        live.write(blend, *got)
        t.append(time.perf_counter())
        bpy.context.view_layer.update()
        t.append(time.perf_counter())
        split["addon"].append(np.diff(t))

    for o in (blend, tube, peer):
        o.hide_viewport = False
    steps = {"before": before_step, "addon": addon_step, "peer": peer_step}
    for step in steps.values():
        step(FRAMES[-1])  # warm
    times = {k: [] for k in steps}
    for f in FRAMES:  # each frame: the three steps, one after another (a load's drift is shared)
        for k, step in steps.items():
            t = time.perf_counter()
            step(f)
            times[k].append(time.perf_counter() - t)
    paired = {k: statistics.median(v) for k, v in times.items()}
    for o in (blend, tube, peer):
        o.hide_viewport = True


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


def parts(value, curve_value):
    """Where a live frame's time goes, each part alone (ms): [(what, ms)]."""
    me, out = tube.data, []
    # Scene.frame with its tube alone, then while 38 tubes are held (the bench's way before
    # this: a tube's fresh buffers cost what the allocator makes them cost)
    out.append(("Scene.frame: the blend and the tube (module), nothing held",
                median_of(lambda f: live.scene_frame(value, f), FRAMES)))
    meshes = {f: live.evaluate_scene(value, f)[1] for f in FRAMES}
    co = {f: np.asarray(meshes[f].vertices, dtype=np.float32).ravel() for f in FRAMES}
    loops = mesh_data.polygons(meshes[FRAMES[0]].faces)[0]
    layer = me.uv_layers.get("UVMap")
    out.append(("  the same, while 38 tubes are held", median_of(lambda f: live.scene_frame(value, f), FRAMES)))
    out.append(("  skelmorph.tube of the in-between, while 38 tubes are held", median_of(
        lambda f: skelmorph.tube(inbetween[f], RADIUS, sides=SIDES, caps="flat"), FRAMES)))
    out.append(("  of which the blend (the scene of the curve alone)",
                median_of(lambda f: live.scene_frame(curve_value, f), FRAMES)))
    out.append(("skelmorph.tube of the in-between (module), nothing held", module_tube))
    out.append(("the tube's vertices into float32 (numpy astype)",
                median_of(lambda f: np.asarray(meshes[f].vertices, dtype=np.float32).ravel(), FRAMES)))
    out.append(("mesh_data._topology (the faces' key)", median_of(lambda f: mesh_data._topology(meshes[f], blend.skelmorph, False), FRAMES)))
    out.append(("the UVs compared with the last ones", median_of(lambda f: np.array_equal(meshes[f].uv, meshes[FRAMES[0]].uv), FRAMES)))
    corners = mesh_data.CornerUVs(loops)
    out.append(("the UVs gathered per loop, numpy's row gather (the way before)",
                median_of(lambda f: meshes[f].uv[loops].ravel(), FRAMES)))
    out.append(("the UVs gathered per loop, mesh_data.CornerUVs (the add-on's)",
                median_of(lambda f: corners(meshes[f].uv), FRAMES)))
    out.append(("  the same and foreach_set('uv')",
                median_of(lambda f: layer.data.foreach_set("uv", corners(meshes[f].uv)), FRAMES)))
    out.append(("foreach_set('co') of float32", median_of(lambda f: me.vertices.foreach_set("co", co[f]), FRAMES)))
    out.append(("mesh.update()", median_of(lambda f: me.update(), FRAMES)))
    only(tube)

    out.append(("the depsgraph's evaluation of the tube (positions changed)",
                snake.evaluation_median(me, co, FRAMES)))
    return out, co


value = full  # the scene with its [[tube]]: Scene.frame builds the tube (the add-on's way before)
curve_value = live.scene_of(skelmorph, blend.skelmorph.skeleton, NoTube(blend.skelmorph), live.live_keys(blend),
                            FPS, "bench")
floor_me = tube.data.copy()
while floor_me.uv_layers:
    floor_me.uv_layers.remove(floor_me.uv_layers[0])
floor_obj = bpy.data.objects.new("floor", floor_me)
col.objects.link(floor_obj)
breakdown, co = parts(value, curve_value)
curve_frames = {f: live.scene_frame(curve_value, f)[0] for f in FRAMES}
name = blend.skelmorph.skeleton
builder = skelmorph.TubeBuilder(RADIUS, sides=SIDES, caps="flat")
breakdown.append(("TubeBuilder.build of the curve and its frames (module)", median_of(
    lambda f: builder.build(curve_frames[f].curves[name], frames=curve_frames[f].curve_frames[name]), FRAMES)))
breakdown.append(("  the same, of the points alone (RPAF)", median_of(
    lambda f: builder.build(curve_frames[f].curves[name]), FRAMES)))


def floor_step(me, f):
    me.vertices.foreach_set("co", co[f])
    me.update()
    bpy.context.view_layer.update()


only(floor_obj)
floor = median_of(lambda f: floor_step(floor_me, f), FRAMES)
only(tube)
floor_uv = median_of(lambda f: floor_step(tube.data, f), FRAMES)

print("N = %d points, samples = N, %d-sided tube, median of %d frame changes" % (N, SIDES, len(FRAMES)))
print("  %-62s %9s %8s %10s" % ("", "vertices", "ms", "frames/s"))


def row(what, seconds, vertices=nv):
    print("  %-62s %9d %8.1f %10.0f" % (what, vertices, 1e3 * seconds, 1 / seconds))


row("skelmorph live tube, scene.frame_set (UV map 'changed')", ours)
for mode, what in (("rest", "'rest' (the first key's UVs, written once)"), ("none", "'none' (no UV map)")):
    if mode in uv_maps:
        row("  the same, UV map " + what, uv_maps[mode])
if module_normals is not None:
    row("  the same, normals 'module' (custom split normals)", module_normals)
row("Geometry Nodes Curve to Mesh, points + depsgraph", theirs, pv)
row("floor: foreach_set('co') + update() + depsgraph, bare mesh", floor)
row("  the same, the tube's mesh (its UV map, not rewritten)", floor_uv)
print("  Curve to Mesh / skelmorph live tube: %.2fx%s; / floor: %.2fx"
      % (theirs / ours, "".join(", UV map '%s' %.2fx" % (m, theirs / t) for m, t in uv_maps.items()),
         theirs / floor))
if paired is not None:
    print("paired, frame by frame in one loop (each step writes its object and updates the depsgraph):")
    row("  the live tube, the add-on's refresh (TubeBuilder)", paired["addon"])
    row("  the live tube, the way before (Scene.frame's tube)", paired["before"])
    row("  Geometry Nodes Curve to Mesh", paired["peer"], pv)
    print("  Curve to Mesh / the add-on's refresh: %.2fx; / the way before: %.2fx; before / after: %.2fx"
          % (paired["peer"] / paired["addon"], paired["peer"] / paired["before"],
             paired["before"] / paired["addon"]))
    for k, what in (("addon", "the add-on's refresh"), ("before", "the way before")):
        ms = 1e3 * np.median(np.array(split[k][1:]), axis=0)  # the first: warming
        print("  %s, inside the step (ms): the curve and the tube %.1f, the meshes written %.1f, "
              "depsgraph %.1f" % (what, *ms))
print("  60 frames a second (16.7 ms) is %s on this machine: the floor is %.1f ms"
      % ("reachable" if floor < 1 / 60 else "NOT reachable by any add-on", 1e3 * floor))
if "none" in uv_maps:  # Curve to Mesh makes no UV map: the like-for-like row
    t = uv_maps["none"]
    print("  the issue's targets, UV map 'none' (Curve to Mesh's output has no UV map either): "
          "%.1f ms, 60 frames a second %s; %.2fx Curve to Mesh, 2x %s"
          % (1e3 * t, "met" if t <= 1 / 60 else "NOT met", theirs / t,
             "met" if theirs >= 2 * t else "NOT met"))
print("where the live tube's frame goes (each part alone, ms):")
for what, seconds in breakdown:
    print("  %-62s %8.1f" % (what, 1e3 * seconds))
