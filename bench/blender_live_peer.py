# The add-on's live tube against Blender's Geometry Nodes Curve to Mesh, in one headless
# Blender run (make bench-blender-live; docs/performance.md "Live in Blender"):
#   PYTHONPATH=build/python blender -b --factory-startup --python bench/blender_live_peer.py
# blend_selected of a poly segment and a helix, both with N points, samples = N, a 16-sided
# tube (flat caps): scene.frame_set(f) over 38 frames, the median per frame change (with the
# live option normals "blender", then "module"). The peer:
# a poly curve set to the same in-betweens (the same N points) with a Geometry Nodes
# modifier, Curve to Mesh with a 16-sided Curve Circle of the same radius, caps filled; each
# step writes the curve's points and updates the depsgraph (median over the same frames).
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

N = int(os.environ.get("N", "10000"))
SIDES, RADIUS, FIRST, LAST = 16, 0.1, 1, 40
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
inbetween = {f: live.evaluate(blend, f, 24)[0] for f in FRAMES}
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
print("N = %d points, samples = N, %d-sided tube, median of %d frame changes" % (N, SIDES, len(FRAMES)))
print("  %-52s %9s %8s %10s" % ("", "vertices", "ms", "frames/s"))
print("  %-52s %9d %8.1f %10.0f" % ("skelmorph live tube, scene.frame_set", nv, 1e3 * ours, 1 / ours))
if module_normals is not None:
    print("  %-52s %9d %8.1f %10.0f" % ("  the same, normals 'module' (custom split normals)", nv,
                                        1e3 * module_normals, 1 / module_normals))
print("  %-52s %9d %8.1f %10.0f" % ("  of which skelmorph.tube of the in-between (module)", nv, 1e3 * module_tube,
                                    1 / module_tube))
print("  %-52s %9d %8.1f %10.0f" % ("Geometry Nodes Curve to Mesh, points + depsgraph", pv, 1e3 * theirs,
                                    1 / theirs))
print("  Curve to Mesh / skelmorph live tube: %.2fx" % (theirs / ours))
