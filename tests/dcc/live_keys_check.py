# Live keys in headless Blender (run.sh runs it; docs/dcc.md, "Live keys"):
#   blender -b --factory-startup --python tests/dcc/live_keys_check.py -- P [nohandler|noundo|bench]
# P: an install prefix (the add-on enabled from P/share/skelmorph/blender, the module found
# by the add-on in P/lib/python3/dist-packages). A live blend of a poly, a Bezier and a poly
# curve and a blend-shapes object: a key curve edited (a point, a handle, the object moved,
# a bevelled key) moves the live edge mesh and tube at once, with no "Re-read keys", to
# skelmorph.blend / skelmorph.tube of the keys as Blender evaluates them now; a non-key edit
# reads and evaluates nothing; a bad key keeps the last mesh and shows the error, fixing it
# clears it; undo and redo (bpy.ops.ed.undo / redo on pushed steps: they work headless) leave
# the live object and its stored keys as the curves are. `nohandler`: the add-on's depsgraph,
# undo and redo handlers removed, `noundo`: its undo and redo handlers (the checks of what
# they do must then fail); `bench`: what live keys cost, printed (docs/dcc.md). Any failure
# exits 1.
import os
import sys
import time

import addon_utils
import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import curves  # noqa: E402  tests/dcc/curves.py
import snake  # noqa: E402  tests/dcc/snake.py

args = sys.argv[sys.argv.index("--") + 1:]
prefix = args[0]
without = "nohandler" in args[1:]
without_undo = "noundo" in args[1:]
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def maxdiff(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return float(np.abs(a - b).max()) if a.shape == b.shape and a.size else float("inf")


def mesh_vertices(me):
    co = np.empty(3 * len(me.vertices), dtype=np.float32)
    me.vertices.foreach_get("co", co)
    return co.reshape(-1, 3).astype(np.float64)


def blender_key(o):
    """The curve as Blender evaluates it now (world space, float64): the reference key,
    read without the add-on (a bevelled curve: its centre line, from a copy without it)."""
    tmp = None
    if o.data.bevel_depth > 0:
        tmp = o.copy()
        tmp.data = o.data.copy()
        tmp.data.bevel_depth = 0.0
        bpy.context.scene.collection.objects.link(tmp)
    src = tmp or o
    ev = src.evaluated_get(bpy.context.evaluated_depsgraph_get())
    me = ev.to_mesh()
    co = mesh_vertices(me)
    m = np.array(ev.matrix_world)
    ev.to_mesh_clear()
    if tmp is not None:
        d = tmp.data
        bpy.data.objects.remove(tmp)
        bpy.data.curves.remove(d)
    return co @ m[:3, :3].T + m[:3, 3]


bpy.context.preferences.filepaths.script_directory = os.path.join(prefix, "share", "skelmorph", "blender")
bpy.utils.refresh_script_paths()
addon_utils.enable("skelmorph_blender", default_set=True, handle_error=None)
import skelmorph_blender.curves as addon_curves  # noqa: E402
import skelmorph_blender.handlers as handlers  # noqa: E402
import skelmorph_blender.scene_text as scene_text  # noqa: E402
import skelmorph_blender.live as live  # noqa: E402
import skelmorph_blender.module as addon_module  # noqa: E402
import skelmorph_blender.state as addon_state  # noqa: E402
sm = addon_module.get()
check(handlers.on_depsgraph_update in bpy.app.handlers.depsgraph_update_post
      and handlers.on_undo_redo in bpy.app.handlers.undo_post
      and handlers.on_undo_redo in bpy.app.handlers.redo_post,
      "the add-on's depsgraph, undo and redo handlers are registered")
if without or without_undo:
    print("note: without the %s handlers (the checks of what they do should fail)"
          % ("undo and redo" if without_undo else "depsgraph, undo and redo"))
    if without:
        bpy.app.handlers.depsgraph_update_post.remove(handlers.on_depsgraph_update)
    bpy.app.handlers.undo_post.remove(handlers.on_undo_redo)
    bpy.app.handlers.redo_post.remove(handlers.on_undo_redo)

bpy.ops.wm.read_homefile(use_empty=True)
bscene = bpy.context.scene
bscene.frame_start, bscene.frame_end = 1, 25
col = bscene.collection
k0 = curves.add_curve(col, "k0_poly", "POLY", [(0.25 * i, 0.0, 0.02 * i * i) for i in range(17)], loc=(0.5, 0, 0))
k1 = curves.add_curve(col, "k1_bezier", "BEZIER",
                      [((0, 0, 0), (-0.4, 0, 0), (0.4, 0.6, 0)), ((1.5, 1.0, 0.5), (1.0, 1.2, 0.3), (2.0, 0.8, 0.7)),
                       ((3.0, 0.0, 1.0), (2.7, -0.3, 0.9), (3.3, 0.3, 1.1))], rot=(0.3, 0, 0.5))
k2 = curves.add_curve(col, "k2_poly", "POLY", [(0.2 * i, 0.3 * np.sin(0.5 * i), 0.1 * i) for i in range(12)])
other = curves.add_curve(col, "z_other", "POLY", [(0, 0, 0), (1, 0, 0), (2, 1, 0)])  # not a key
cube = bpy.data.objects.new("z_cube", bpy.data.meshes.new("z_cube"))
col.objects.link(cube)

SAMPLES, SIDES, R0, R1, KEYF = 48, 10, 0.12, 0.05, (1, 10, 20)
for o in (k0, k1, k2):
    o.select_set(True)
r = bpy.ops.skelmorph.blend_selected(frames="1, 10, 20", name="blend", samples=SAMPLES, sides=SIDES,
                                     radius_start=R0, radius_end=R1, caps="round", cap_rings=3)
blend = bpy.data.objects["blend"]
radius = np.array([[0.0, R0], [1.0, R1]])
# a blend-shapes object sharing key 0 (its base) and key 2 (its target)
for o in bpy.context.selected_objects:
    o.select_set(False)
k0.select_set(True)
k2.select_set(True)
bpy.context.view_layer.objects.active = k0
r2 = bpy.ops.skelmorph.blend_shapes(samples=SAMPLES, sides=SIDES)
shp = bpy.data.objects["k0_poly_shapes"]
shp.skelmorph_shapes[0].weight = 0.4
check(r == {"FINISHED"} and r2 == {"FINISHED"} and blend.skelmorph.is_live and shp.skelmorph.is_shapes,
      "blend_selected and blend_shapes made the live blend and the blend-shapes object")
F = 5  # between key 0 (frame 1) and key 1 (frame 10)
bscene.frame_set(F)
bpy.context.view_layer.update()


def objects():
    """The objects by name (undo replaces every Python reference)."""
    d = bpy.data.objects
    return d["blend"], d["k0_poly_shapes"], d["k0_poly"], d["k1_bezier"], d["k2_poly"]


def blend_matches(what, frame=F):
    """The live blend's edge mesh and tube = skelmorph.blend / skelmorph.tube of the keys as
    Blender evaluates them now, at `frame`; its stored keys = those curves; no error."""
    blend, _, *keys = objects()
    now = [blender_key(o) for o in keys]
    f = min(max(frame, KEYF[0]), KEYF[-1])
    i = 0 if f < KEYF[1] else 1
    t = (f - KEYF[i]) / (KEYF[i + 1] - KEYF[i])
    ref = sm.blend(now[i], now[i + 1], t, samples=SAMPLES)
    tref = sm.tube(ref, radius, sides=SIDES, caps="round", cap_rings=3)
    # UV map "rest" (the default): the UVs of the tube at the first key, as that key is now
    rest = sm.tube(sm.blend(now[0], now[1], 0.0, samples=SAMPLES), radius, sides=SIDES, caps="round",
                   cap_rings=3)
    tme = blend.skelmorph.tube_object.data
    stored = [np.array(k["points"].to_list()).reshape(-1, 3) for k in blend.skelmorph.keys]
    merr = maxdiff(mesh_vertices(blend.data), ref)
    terr = maxdiff(mesh_vertices(tme), tref.vertices)
    lv, luv = loop_uv(tme)
    uerr = maxdiff(luv, rest.uv[lv])
    serr = max(maxdiff(a, b) for a, b in zip(stored, now))
    ok = merr < 1e-5 and terr < 1e-5 and uerr < 1e-5 and serr < 1e-12 and not blend.skelmorph.error
    check(ok, "%s: live mesh = skelmorph.blend of the keys now (%.2g), tube = skelmorph.tube (%.2g), "
          "its UVs the first key's tube's (%.2g), stored keys = the curves (%.2g), error %r"
          % (what, merr, terr, uerr, serr, blend.skelmorph.error))
    return ok


def loop_uv(tme):
    """A mesh's corners' vertex indices and UVs (L, 2)."""
    lv, luv = np.empty(len(tme.loops), dtype=np.int32), np.empty(2 * len(tme.loops), dtype=np.float32)
    tme.loops.foreach_get("vertex_index", lv)
    tme.uv_layers["UVMap"].data.foreach_get("uv", luv)
    return lv, luv.reshape(-1, 2)


def shapes_matches(what):
    _, shp, k0, _, k2 = objects()
    ref = sm.blend_weighted([blender_key(k0), blender_key(k2)], [0.6, 0.4], samples=SAMPLES)
    err = maxdiff(mesh_vertices(shp.data), ref)
    check(err < 1e-5 and not shp.skelmorph.error,
          "%s: blend-shapes mesh = blend_weighted of its curves now (%.2g)" % (what, err))


def snapshot():
    blend, shp = objects()[:2]
    return (mesh_vertices(blend.data), mesh_vertices(blend.skelmorph.tube_object.data), mesh_vertices(shp.data),
            dict(addon_state.counts), addon_state.scenes.get("blend"))


blend_matches("made, frame %d" % F)
# a mesh deformed along the live blend (bound at its first key): it follows a key's edit
rest = blender_key(k0)[::3] + np.array([0.0, 0.05, 0.02])
fme = bpy.data.meshes.new("z_follow")
fme.from_pydata(rest.tolist(), [(i, i + 1) for i in range(len(rest) - 1)], [])
follow = bpy.data.objects.new("z_follow", fme)
col.objects.link(follow)
for o in bpy.context.selected_objects:
    o.select_set(False)
follow.select_set(True)
blend.select_set(True)
bpy.context.view_layer.objects.active = blend
r3 = bpy.ops.skelmorph.deform_selected()
bscene.frame_set(F)
bpy.context.view_layer.update()


def followed():
    return mesh_vertices(bpy.data.objects["z_follow"].data)


def follows(what, prior):
    """The deformed mesh after an edit moved from `prior` (before the edit) to what a frame
    change away and back gives it (with the keys the edit stored)."""
    now = followed()
    bscene.frame_set(F + 1)
    bscene.frame_set(F)
    again = followed()
    check(maxdiff(now, prior) > 1e-3 and maxdiff(now, again) < 1e-6,
          "%s: the mesh deformed along the blend followed (moved %.2g, %.2g from its frame's "
          "evaluation)" % (what, maxdiff(now, prior), maxdiff(now, again)))


check(r3 == {"FINISHED"} and bpy.data.objects["z_follow"].skelmorph_deform.blend == blend,
      "deform_selected bound a mesh to the live blend")
before = snapshot()
prior = followed()
# 1. A point of the poly key 0, the Bezier key 1's point and handle, key 1 moved: at once.
k0.data.splines[0].points[5].co = (1.25, 0.4, 0.3, 1.0)
bpy.context.view_layer.update()
blend_matches("poly key 0's point 5 moved")
shapes_matches("poly key 0's point 5 moved (the base)")
follows("poly key 0's point 5 moved", prior)
c = addon_state.counts
check(c["keys_read"] - before[3]["keys_read"] == 2 and c["refreshed"] - before[3]["refreshed"] == 2,
      "only key 0 was read again, for both objects using it (%d reads, %d objects re-evaluated)"
      % (c["keys_read"] - before[3]["keys_read"], c["refreshed"] - before[3]["refreshed"]))
check(c["scenes_edited"] - before[3]["scenes_edited"] == 1 and c["scenes_built"] == before[3]["scenes_built"],
      "the live scene had key 0's points replaced (Scene.with_key_points), not made from text "
      "again (%d edited, %d built)" % (c["scenes_edited"] - before[3]["scenes_edited"],
                                      c["scenes_built"] - before[3]["scenes_built"]))


def same_as_text(what):
    """The live blend's cached scene (edited by with_key_points) = the scene made from the
    text of its keys now, bit for bit, at whole and fractional frames."""
    blend = objects()[0]
    cached = addon_state.scenes["blend"][1]
    # the live scene is the curve's alone (the live tube is its TubeBuilder's, built from
    # these points and frames: checked against skelmorph.tube by same_as_blend)
    fresh = live.scene_of(sm, blend.skelmorph.skeleton, live.CurveOnly(blend.skelmorph),
                          live.live_keys(blend), live.fps_of(bscene), "check")
    name = cached[1]
    same = cached[1:] == fresh[1:] and not cached[0].frame(F).tubes
    for f in (F, F + 0.5, 15):
        a, b = cached[0].frame(f), fresh[0].frame(f)
        same = same and np.array_equal(a.curves[name], b.curves[name]) and np.array_equal(
            a.curve_frames[name], b.curve_frames[name])
    check(same, "%s: the edited live scene = the scene made from its text, bit for bit "
          "(frames %d, %g, 15)" % (what, F, F + 0.5))


same_as_text("poly key 0's point 5 moved")
bp = k1.data.splines[0].bezier_points[1]
bp.co = (1.6, 1.3, 0.2)
uvs = objects()[0].skelmorph.tube_object.data.uv_layers["UVMap"].data
was = tuple(uvs[0].uv)
uvs[0].uv = (7.0, 7.0)  # a probe: kept unless the UVs are written
bpy.context.view_layer.update()
probe = tuple(uvs[0].uv)
uvs[0].uv = was
check(probe == (7.0, 7.0), "Bezier key 1's point 1 moved: no UVs written (UV map 'rest': the first key's "
      "tube is as it was)")
blend_matches("Bezier key 1's point 1 moved")
bp.handle_right = (2.4, 0.5, 1.0)
bpy.context.view_layer.update()
blend_matches("Bezier key 1's handle moved")
prior = followed()
k1.location = (0.3, -0.2, 0.4)
bpy.context.view_layer.update()
blend_matches("Bezier key 1's object moved")
follows("Bezier key 1's object moved", prior)
k2.data.splines[0].points[3].co = (0.6, 0.5, 0.4, 1.0)
bpy.context.view_layer.update()
blend_matches("poly key 2's point 3 moved (frame 5 uses keys 0 and 1: the mesh as it was)")
same_as_text("then key 1 and key 2 edited")
shapes_matches("poly key 2's point 3 moved (the target)")
bscene.frame_set(15)
blend_matches("then frame 15 (keys 1 and 2)", 15)
bscene.frame_set(F)
bpy.context.view_layer.update()
# The add-on's own writes bring it back to nothing: updates after an edit read no key.
before = snapshot()
for _ in range(3):
    objects()[0].skelmorph.radius_start = R0  # an option set (to its value): the meshes written
    bpy.context.view_layer.update()
bscene.frame_set(F + 1)
bscene.frame_set(F)
bpy.context.view_layer.update()
after = snapshot()
check(after[3]["updates"] > before[3]["updates"] and after[3]["keys_read"] == before[3]["keys_read"]
      and after[3]["refreshed"] == before[3]["refreshed"],
      "updates after an edit (its own mesh writes, a frame change) read no key again (%d handler calls)"
      % (after[3]["updates"] - before[3]["updates"]))

# 2. A non-key edit: nothing read, nothing evaluated, the scene not built again.
before = snapshot()
cube.location = (3, 0, 0)
bpy.context.view_layer.update()
other.data.splines[0].points[1].co = (1, 1, 1, 1)
other.location = (0, 0, 1)
bpy.context.view_layer.update()
after = snapshot()
check(after[3]["updates"] > before[3]["updates"] and after[3]["keys_read"] == before[3]["keys_read"]
      and after[3]["refreshed"] == before[3]["refreshed"] and after[4] is before[4]
      and all(maxdiff(a, b) == 0 for a, b in zip(after[:3], before[:3])),
      "a mesh and a non-key curve edited: %d updates seen, no key read, nothing evaluated, the "
      "live scene the same object" % (after[3]["updates"] - before[3]["updates"]))

# A key curve disabled in viewports (Blender evaluates it no more): kept as it was, no error;
# enabled again, read again (an edit made while disabled included).
k2.hide_viewport = True
bpy.context.view_layer.update()
k2.data.splines[0].points[4].co = (0.9, 0.6, 0.3, 1.0)
bpy.context.view_layer.update()
hid = snapshot()
check(objects()[0].skelmorph.error == "" and objects()[1].skelmorph.error == ""
      and maxdiff(hid[2], after[2]) == 0,
      "key 2 disabled in viewports and edited: no error, the blend-shapes mesh as it was")
k2.hide_viewport = False
bpy.context.view_layer.update()
blend_matches("key 2 enabled again")
shapes_matches("key 2 enabled again (its edit read)")

# 3. A bevelled key edited: its centre line (read in the handler from a copy without bevel).
k1.data.bevel_depth = 0.1
bpy.context.view_layer.update()
k1.data.splines[0].bezier_points[0].co = (0.1, -0.2, 0.1)
bpy.context.view_layer.update()
check(len(bpy.data.curves) == 4, "no temporary curve left (%d curves)" % len(bpy.data.curves))
blend_matches("bevelled Bezier key 1's point 0 moved")
k1.data.bevel_depth = 0.0
bpy.context.view_layer.update()

# Edit Mode: key 0's points moved by the transform operator, as a user moves them.
for o in bpy.context.selected_objects:
    o.select_set(False)
bpy.context.view_layer.objects.active = k0
k0.select_set(True)
bpy.ops.object.mode_set(mode="EDIT")
bpy.ops.curve.select_all(action="DESELECT")
k0.data.splines[0].points[2].select = True
k0.data.splines[0].points[3].select = True
bpy.ops.transform.translate(value=(0.0, 0.3, -0.2))
bpy.context.view_layer.update()
blend_matches("in Edit Mode, key 0's points 2 and 3 moved by transform.translate")
bpy.ops.object.mode_set(mode="OBJECT")
bpy.context.view_layer.update()
blend_matches("back in Object Mode")

# 4. A bad key: the last good mesh kept, the error shown, on frame changes too; fixed, cleared.
good = snapshot()
sp2 = k1.data.splines.new("POLY")
sp2.points.add(1)
sp2.points[0].co, sp2.points[1].co = (5, 5, 5, 1), (6, 5, 5, 1)
bpy.context.view_layer.update()
err = objects()[0].skelmorph.error
bad = snapshot()
check("k1_bezier" in err and "spline" in err and maxdiff(bad[0], good[0]) == 0 and maxdiff(bad[1], good[1]) == 0,
      "key 1 given a second spline: the error %r, the last good mesh and tube kept" % err)
bscene.frame_set(F + 3)
err2 = objects()[0].skelmorph.error
check(err2 == err and maxdiff(mesh_vertices(objects()[0].data), good[0]) == 0,
      "a frame change keeps the error and the last good mesh")
bscene.frame_set(F)
k1.data.splines.remove(sp2)
bpy.context.view_layer.update()
blend_matches("the second spline removed: the error cleared")
# a key that reads but that the blend refuses: a blend of samples 0 needs equal point counts
for o in bpy.context.selected_objects:
    o.select_set(False)
pa = curves.add_curve(col, "p0", "POLY", [(0.3 * i, 0, 0) for i in range(8)])
pb = curves.add_curve(col, "p1", "POLY", [(0.3 * i, 0.1 * i, 0.2) for i in range(8)])
pa.select_set(True)
pb.select_set(True)
bpy.ops.skelmorph.blend_selected(frames="1, 10", name="even", samples=0, use_tube=False)
even = bpy.data.objects["even"]
last = mesh_vertices(even.data)
pb.data.splines[0].points.add(1)
pb.data.splines[0].points[-1].co = (2.4, 0.8, 0.2, 1)
bpy.context.view_layer.update()
check(even.skelmorph.error != "" and maxdiff(mesh_vertices(even.data), last) == 0,
      "samples 0, key 1 given a 9th point: the error %r, the last mesh kept" % even.skelmorph.error[:90])
cu = pb.data
cu.splines.remove(cu.splines[0])
sp = cu.splines.new("POLY")
sp.points.add(7)
for i, p in enumerate(sp.points):
    p.co = (0.3 * i, 0.1 * i, 0.5, 1)
bpy.context.view_layer.update()
ref = sm.blend(blender_key(pa), blender_key(pb), (F - 1) / 9)
check(even.skelmorph.error == "" and maxdiff(mesh_vertices(even.data), ref) < 1e-5,
      "8 points again: the error cleared, the mesh = skelmorph.blend of the keys now (%.2g)"
      % maxdiff(mesh_vertices(even.data), ref))

# 5. Undo and redo. As in Blender, a step is pushed when the edit is done and the handler
# reads the key after it: the step holds the moved curve and the keys stored before.
bpy.context.view_layer.update()
bpy.ops.ed.undo_push(message="before")
k0 = objects()[2]
k0.data.splines[0].points[8].co = (2.0, -0.5, 0.6, 1.0)
bpy.ops.ed.undo_push(message="move k0 point 8")
bpy.context.view_layer.update()
blend_matches("key 0's point 8 moved (before undo)")
moved = blender_key(objects()[2])
bpy.ops.ed.undo()
bpy.context.view_layer.update()
check(maxdiff(blender_key(objects()[2]), moved) > 1e-3, "undo brought key 0's point 8 back")
blend_matches("after undo")
shapes_matches("after undo")
bpy.ops.ed.redo()
bpy.context.view_layer.update()
check(maxdiff(blender_key(objects()[2]), moved) == 0, "redo moved key 0's point 8 again")
blend_matches("after redo")
shapes_matches("after redo")
bpy.ops.ed.undo()
bpy.context.view_layer.update()
# an edit after the undo: the keys' versions went back with the step, the edit counts one
# up again, and must not find the scene built before the undo
k0 = objects()[2]
k0.data.splines[0].points[8].co = (2.0, 0.7, -0.2, 1.0)
bpy.context.view_layer.update()
blend_matches("undo, then key 0's point 8 moved elsewhere")
shapes_matches("undo, then key 0's point 8 moved elsewhere")


# 6. Reading a key curve (every edit reads one): a 3D poly spline that nothing moves after
# its animation is read from its evaluated spline points, without to_mesh; that reading must
# be the mesh's, bit for bit, and every curve where it would not be (a hook, a shape key) or
# might not be (2D, a deforming parent, other spline types, not evaluated) must go by to_mesh.
def reads(o):
    """(read as spline points, curve_points, the mesh's reading, spline points read anyway)."""
    dg = bpy.context.evaluated_depsgraph_get()
    ev = o.evaluated_get(dg)
    fast = addon_curves._points_as_evaluated(o, ev)
    got = addon_curves.curve_points(bpy.context, o, dg)
    return fast, got, addon_curves._mesh_points(o, ev), addon_curves._poly_points(ev)


col, bscene = bpy.context.scene.collection, bpy.context.scene  # undo made new ones
rd = [(0.3 * i, 0.1 * i * i, 0.05 * i) for i in range(9)]
r_open = curves.add_curve(col, "r_open", "POLY", rd, loc=(1, 2, 3), rot=(0.3, 0.2, 0.1), scale=(1, 2, 0.5))
r_loop = curves.add_curve(col, "r_loop", "POLY", [(np.cos(a), np.sin(a), 0.1 * a) for a in np.arange(7)])
r_loop.data.splines[0].use_cyclic_u = True
r_anim = curves.add_curve(col, "r_anim", "POLY", rd)
pt = r_anim.data.splines[0].points[4]
pt.co = (1, 1, 1, 1)
pt.keyframe_insert("co", frame=1)
pt.co = (2, -1, 0.5, 1)
pt.keyframe_insert("co", frame=11)
r_child = curves.add_curve(col, "r_child", "POLY", rd)
empty = bpy.data.objects.new("r_empty", None)
col.objects.link(empty)
r_child.parent, empty.location, empty.rotation_euler = empty, (0.5, -1, 2), (0.4, 0, 0.9)
bscene.frame_set(4)
for o, what in ((r_open, "an open poly curve, moved, turned and scaled"), (r_loop, "a cyclic poly curve"),
                (r_anim, "a poly curve with an animated point, between its keys"),
                (r_child, "a poly curve parented to a moved empty")):
    fast, got, mesh, _ = reads(o)
    check(fast and got.shape == mesh.shape and np.array_equal(got, mesh),
          "reading %s: its spline points, the mesh's reading bit for bit (%s points)" % (what, len(got)))
check(np.array_equal(reads(r_loop)[1][-1], reads(r_loop)[1][0]), "the cyclic one read closed, as a loop key")
bpy.context.view_layer.objects.active = r_open  # in edit mode the points are the edit curve's
bpy.ops.object.mode_set(mode="EDIT")
r_open.data.splines[0].points[4].co = (1.5, -0.5, 2.0, 1.0)
bpy.context.view_layer.update()
fast, got, mesh, _ = reads(r_open)
moved_to = (np.array(r_open.matrix_world) @ np.array([1.5, -0.5, 2.0, 1.0]))[:3]
check(r_open.mode == "EDIT" and fast and np.array_equal(got, mesh) and np.abs(got[4] - moved_to).max() < 1e-6,
      "reading a poly curve in edit mode, a point moved: its spline points, the mesh's reading bit for bit")
bpy.ops.object.mode_set(mode="OBJECT")
r_hook = curves.add_curve(col, "r_hook", "POLY", rd)
hook_to = bpy.data.objects.new("r_hook_to", None)
col.objects.link(hook_to)
hm = r_hook.modifiers.new("hook", "HOOK")
hm.object = hook_to
hook_to.location = (0, 0, 1.5)
hm.vertex_indices_set([3])
r_shape = curves.add_curve(col, "r_shape", "POLY", rd)
r_shape.shape_key_add(name="Basis")
sk = r_shape.shape_key_add(name="up")
sk.data[2].co = (0.6, 0.4, 2.0)
sk.value = 0.5
bpy.context.view_layer.update()
# a curve parented as an armature's deform, then given a path curve for parent (what a file's
# legacy Curve Deform parent is): Blender bends it along that curve, and parent_type reads ''
arm = bpy.data.objects.new("r_arm", bpy.data.armatures.new("r_arm"))
col.objects.link(arm)
path = curves.add_curve(col, "r_path", "POLY", [(0, 0, 0), (1, 2, 0), (3, 2, 1), (4, 0, 2)])
path.data.use_path = True
r_bent = curves.add_curve(col, "r_bent", "POLY", rd)
r_bent.parent, r_bent.parent_type = arm, "ARMATURE"
r_bent.parent = path
bpy.context.view_layer.update()
for o, what in ((r_hook, "a hook modifier"), (r_shape, "a shape key"), (r_bent, "a Curve Deform parent")):
    fast, got, mesh, spline = reads(o)
    check(not fast and np.array_equal(got, mesh) and not np.array_equal(spline, mesh),
          "a poly curve with %s: read from its mesh (its spline points are not what Blender shows)" % what)
r_2d = curves.add_curve(col, "r_2d", "POLY", rd)
r_2d.data.dimensions = "2D"
r_nurbs = curves.add_curve(col, "r_nurbs", "NURBS", rd)
lat = bpy.data.objects.new("r_lattice", bpy.data.lattices.new("r_lattice"))
col.objects.link(lat)
r_lat = curves.add_curve(col, "r_lat", "POLY", rd)
r_lat.parent, r_lat.parent_type = lat, "LATTICE"
r_hidden = curves.add_curve(col, "r_hidden", "POLY", rd)
r_hidden.hide_viewport = True
r_eye = curves.add_curve(col, "r_eye", "POLY", rd)
bpy.context.view_layer.update()
r_eye.hide_set(True)  # hidden (H): still evaluated, but not visible
for o, what in ((r_2d, "a 2D poly curve"), (r_nurbs, "a NURBS curve"), (r_lat, "a lattice-parented poly curve"),
                (r_hidden, "a poly curve disabled in viewports"), (r_eye, "a hidden poly curve")):
    dg = bpy.context.evaluated_depsgraph_get()
    check(not addon_curves._points_as_evaluated(o, o.evaluated_get(dg)), "%s: read from its mesh" % what)
for o in (r_open, r_loop, r_anim, r_child, empty, r_hook, hook_to, r_shape, r_2d, r_nurbs, r_lat, lat, r_hidden, r_eye, arm, path, r_bent):
    bpy.data.objects.remove(o)


def median_ms(step, reps=15):
    ts = []
    for i in range(reps):
        t0 = time.perf_counter()
        step(i)
        ts.append(time.perf_counter() - t0)
    return 1e3 * float(np.median(ts))


def bench(n, sides=16):
    """What live keys cost (docs/dcc.md, "Live keys"), printed: a live blend of a poly segment
    and a helix of n points each (samples n, a tube of `sides`), 200 other objects; medians
    of a non-key edit's update with and without the handler, a key point's edit, a frame
    change."""
    bpy.ops.wm.read_homefile(use_empty=True)
    col = bpy.context.scene.collection
    u = np.linspace(0, 1, n)
    a = curves.add_curve(col, "b0", "POLY", [(4 * x, 0, 0) for x in u])
    b = curves.add_curve(col, "b1", "POLY", [(np.cos(12 * x), np.sin(12 * x), 4 * x) for x in u])
    cubes = []
    for i in range(200):
        c = bpy.data.objects.new("c%d" % i, bpy.data.meshes.new("c%d" % i))
        col.objects.link(c)
        cubes.append(c)
    a.select_set(True)
    b.select_set(True)
    bpy.ops.skelmorph.blend_selected(frames="1, 20", name="bench", samples=n, sides=sides)
    bpy.context.scene.frame_set(7)
    bpy.context.view_layer.update()
    vl = bpy.context.view_layer

    def other(i):
        cubes[i % 200].location.x += 0.01
        vl.update()

    def key(i):
        a.data.splines[0].points[n // 2].co = (2, 0.01 * (i % 7 + 1), 0, 1)
        vl.update()

    dg = bpy.app.handlers.depsgraph_update_post
    with_h = median_ms(other, 41)
    dg.remove(handlers.on_depsgraph_update)
    without_h = median_ms(other, 41)
    dg.append(handlers.on_depsgraph_update)
    # a key point's edit, the live scene made from its text (the key-points path turned off)
    # and with the key's points replaced, alternately; then a frame change
    fast = live.changed_keys
    text, edit = [], []
    for r in range(3):
        live.changed_keys = lambda old, new: None
        text.append(median_ms(key, 5))
        live.changed_keys = fast
        edit.append(median_ms(key, 5))
    frame = median_ms(lambda i: bpy.context.scene.frame_set(5 + i % 9))
    live_obj = bpy.data.objects["bench"]
    live_obj.skelmorph.uv_map = "none"  # the 60-frames-a-second setting (docs/performance.md)
    edit_none = median_ms(key, 15)
    frame_none = median_ms(lambda i: bpy.context.scene.frame_set(5 + i % 9))
    live_obj.skelmorph.uv_map = "rest"
    # Blender's own tool for the same job: a curve of the same n points with a Geometry Nodes
    # Curve to Mesh of a `sides`-sided circle, one of its points edited (the live objects
    # hidden: the depsgraph evaluates the peer alone)
    peer = curves.add_curve(col, "peer", "POLY", [(4 * x, 0, 0) for x in u])
    snake.curve_to_mesh(peer, sides, 0.1)
    for o in (bpy.data.objects["bench"], bpy.data.objects["bench"].skelmorph.tube_object):
        o.hide_viewport = True
    vl.update()

    def peer_edit(i):
        peer.data.splines[0].points[n // 2].co = (2, 0.01 * (i % 7 + 1), 0, 1)
        vl.update()

    gn = median_ms(peer_edit, 15)
    print("note: n = %d, %d sides: a non-key edit's update %.3f ms with the handler, %.3f ms "
          "without; a key point's edit %.1f ms (%.1f ms with the scene made from text); a frame "
          "change %.1f ms; with UV map 'none' a key point's edit %.1f ms, a frame change %.1f ms; "
          "Geometry Nodes Curve to Mesh, a point of its curve edited: %.1f ms"
          % (n, sides, with_h, without_h, float(np.median(edit)), float(np.median(text)), frame,
             edit_none, frame_none, gn))
    print("note: n = %d, where a key edit goes (each part alone, medians of 15, ms): %s"
          % (n, "; ".join("%s %.1f" % p for p in edit_parts(a, live_obj, key))))
    print("note: n = %d, the issue's targets for a key edit, UV map 'none' (as the live tube's): "
          "%.1f ms, 60 a second %s; %.2f times a frame change (%.1f ms), the same budget %s; "
          "%.2fx Curve to Mesh's edit, 2x %s"
          % (n, edit_none, "met" if edit_none <= 1e3 / 60 else "NOT met", edit_none / frame_none,
             frame_none, "met" if edit_none <= 1.1 * frame_none else "NOT met", gn / edit_none,
             "met" if gn >= 2 * edit_none else "NOT met"))


def edit_parts(a, obj, key):
    """The parts of an edit of key curve `a` of live object `obj` (UV map "rest"), each timed
    alone: [(what, ms)]."""
    sm = addon_module.get()
    dg = bpy.app.handlers.depsgraph_update_post
    dg.remove(handlers.on_depsgraph_update)
    parts = [("Blender's update of the edited curve (no handler)", median_ms(key))]
    dg.append(handlers.on_depsgraph_update)
    item = next(k for k in obj.skelmorph.keys if k.object == a)
    pts = addon_curves.curve_points(bpy.context, a)
    parts.append(("reading the curve", median_ms(lambda i: addon_curves.curve_points(bpy.context, a))))
    parts.append(("storing its points and reading them back", median_ms(
        lambda i: (addon_curves.store_points(item, pts), live.key_points(obj, item)))))
    scene, name = live.live_scene(obj, live.fps_of(bpy.context.scene))[:2]
    moved = [pts.copy() for _ in range(7)]  # key 0 edited: its points differ from the scene's
    for j, m in enumerate(moved):
        m[len(m) // 2, 1] += 1e-3 * (j + 1)
    parts.append(("Scene.with_key_points of a moved point and the frame", median_ms(
        lambda i: scene.with_key_points(name, 0, moved[i % 7]).frame(7))))
    rest = sm.TubeBuilder(**scene_text.tube_options(obj.skelmorph))
    first = scene.frame(1)
    rest.build(first.curves[name], frames=first.curve_frames[name])
    parts.append(("the first key's tube for UV map 'rest' (TubeBuilder.build)", median_ms(
        lambda i: rest.build(first.curves[name], frames=first.curve_frames[name]))))
    me = obj.skelmorph.tube_object.data
    corners, layer = addon_state.written[me.name][2], me.uv_layers["UVMap"]
    parts.append(("its UVs gathered and written (CornerUVs, foreach_set('uv'))", median_ms(
        lambda i: layer.data.foreach_set("uv", corners(rest.uv)))))
    return parts


if "bench" in args[1:]:
    for n in (1000, 10000):
        bench(n)
print("live keys check: %d failure(s)" % len(failures))
sys.exit(1 if failures else 0)
