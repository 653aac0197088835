# A 1e5-vertex mesh following a live blend in the add-on ("Deform selected mesh along the
# live blend"), timed as the user feels it, against Blender's Curve modifier doing the same
# job, in one headless Blender run (make bench-blender-live; docs/deform.md "Time per frame"):
#   PYTHONPATH=build/python blender -b --factory-startup --python bench/blender_live_deform.py
# fig5's keys blended live (40 samples, no tube), a closed tube of 250 x 400 vertices along z
# bound to it; scene.frame_set(f) over FRAMES (46 frame changes), the median per frame change.
# Then where that frame goes (its parts timed inside the same frame changes: the live blend's
# refresh, the mesh's, Blender's rest; then each part alone, medians over the same frames; a
# part alone can be faster than inside a frame: memory freed by Blender in between comes back
# as fresh pages, and on this machine a fresh MB costs about 4 ms of page faults), the floor no
# add-on can beat (frame_set with a handler writing the same positions into a bare mesh of the
# same faces: foreach_set("co") + update() + the depsgraph; no skelmorph at all), and the peer:
# a copy of the mesh with a Curve modifier on a poly curve that a frame handler sets to the
# same in-between (deform axis +Z, Stretch and Bounds Clamp on), frame_set timed the same way.
# ADDON (the add-on's parent folder, default blender/ of this checkout: another checkout's
# add-on for a before/after) from the environment; OLD_DEFORM=PATH (another version's
# deform.py, e.g. `git show REV:blender/skelmorph_blender/deform.py > /tmp/deform_old.py`):
# that deform and this one in turn, frame change after frame change in the same run (the
# load of a shared machine falls on both alike), the medians and their ratio.
import os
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
import skelmorph_blender.deform as deform  # noqa: E402
import skelmorph_blender.handlers as handlers  # noqa: E402
import skelmorph_blender.live as live  # noqa: E402
import skelmorph_blender.mesh_data as mesh_data  # noqa: E402

FIRST, LAST, FPS = 1, 48, 24.0
FRAMES = list(range(FIRST + 1, LAST))  # 46 frame changes, none at a key
RINGS, AROUND = 250, 400


def median_of(step, frames=FRAMES):
    return snake.median_of(step, frames)


def timed(module, name, into):
    """module.name wrapped: each call's time appended to `into` (a handler calls it)."""
    inner = getattr(module, name)

    def call(*args):
        t = time.perf_counter()
        try:
            return inner(*args)
        finally:
            into.append(time.perf_counter() - t)

    setattr(module, name, call)
    return inner


def timed_call(call, *args):
    t = time.perf_counter()
    call(*args)
    return time.perf_counter() - t


load0 = os.getloadavg()[0]
skelmorph_blender.register()
bpy.ops.wm.read_homefile(use_empty=True)
sc = bpy.context.scene
col = sc.collection
sc.frame_start, sc.frame_end = FIRST, LAST
sc.frame_set(FIRST)
keys = snake.fig5_keys(skelmorph)
k0, k1 = snake.poly_curve(col, "a_key", keys[0][1]), snake.poly_curve(col, "b_key", keys[1][1])
pos, quads = snake.tube_grid(RINGS, AROUND)
obj = snake.mesh_object_fast(col, "tube_1e5", pos, quads)
# moved and turned, its mesh holding the tube seen from the object (as a user's object is): the
# add-on deforms in world space and writes object space (AT_ORIGIN=1: left at the origin)
if not os.environ.get("AT_ORIGIN"):
    obj.location, obj.rotation_euler = (0.3, -0.2, 0.5), (0.4, -0.3, 1.1)
bpy.context.view_layer.update()
M = np.array(obj.matrix_world, dtype=np.float64)
Minv = np.linalg.inv(M)
obj.data.vertices.foreach_set("co", (pos @ Minv[:3, :3].T + Minv[:3, 3]).astype(np.float32).ravel())
obj.data.update()
local_rest = np.empty(3 * len(pos), dtype=np.float32)
obj.data.vertices.foreach_get("co", local_rest)
world_rest = local_rest.reshape(-1, 3).astype(np.float64) @ M[:3, :3].T + M[:3, 3]
for o in (k0, k1):
    o.select_set(True)
bpy.context.view_layer.objects.active = k0
bpy.ops.skelmorph.blend_selected(frames="%d, %d" % (FIRST, LAST), samples=40, use_tube=False)
blend = bpy.context.active_object
obj.select_set(True)
bpy.ops.skelmorph.deform_selected()
assert obj.skelmorph_deform.blend == blend and not obj.skelmorph_deform.error, obj.skelmorph_deform.error
me, nv = obj.data, len(obj.data.vertices)

# 1. The add-on, as the user feels it; the handlers' own parts timed inside the same calls.
ours = median_of(lambda f: sc.frame_set(f))
assert not obj.skelmorph_deform.error, obj.skelmorph_deform.error
inside = {k: [] for k in ("frame_set", "live", "deform", "positions", "write")}
wrapped = [(deform, "refresh", "deform"), (live, "refresh", "live"), (mesh_data, "set_positions", "write"),
           (deform, "positions32" if hasattr(deform, "positions32") else "deformed", "positions")]
origs = [(m, n, timed(m, n, inside[k])) for m, n, k in wrapped]
ours_again = median_of(lambda f: inside["frame_set"].append(timed_call(sc.frame_set, f)))
for m, n, inner in origs:
    setattr(m, n, inner)
inside = {k: np.array(v[1:]) for k, v in inside.items()}  # without the warm call
inside["blender"] = inside["frame_set"] - inside["live"] - inside["deform"]

# The live mesh is AxialBinding.deform of the blend at that frame (in object space, float32).
value = live.live_scene(blend, FPS)
curve = {f: live.scene_frame(value, f)[0] for f in FRAMES}
name = blend.skelmorph.skeleton
at_rest = live.scene_frame(value, FIRST)[0]
oracle = skelmorph.AxialBinding(world_rest, at_rest.curves[name], rest_frames=at_rest.curve_frames[name])
for f in (FRAMES[0], FRAMES[len(FRAMES) // 2]):
    sc.frame_set(f)
    got = np.empty(3 * nv, dtype=np.float32)
    me.vertices.foreach_get("co", got)
    want = oracle.deform(curve[f].curves[name], frames=curve[f].curve_frames[name])
    want = want @ Minv[:3, :3].T + Minv[:3, 3]
    err = np.abs(got.reshape(-1, 3) - want).max()
    assert err <= 1e-6, "frame %d: the live mesh is not AxialBinding.deform (%.1e)" % (f, err)

# 1b. Before/after: another deform.py in turn with this one, one frame change each.
turns = None
if os.environ.get("OLD_DEFORM"):
    import importlib.util
    import types
    spec = importlib.util.spec_from_file_location("skelmorph_blender.deform_old", os.environ["OLD_DEFORM"])
    old = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(old)  # its live, mesh_data, module: this add-on's
    old.state = types.SimpleNamespace(bindings={})  # its own cache of bindings
    turns = {"old": ([], []), "new": ([], [])}
    for k in range(2 * len(FRAMES)):  # new, old, new, old ...: each frame another frame
        mod, who = (deform, "new") if k % 2 == 0 else (old, "old")
        handlers.deform = mod
        inner = timed(mod, "refresh", turns[who][1])
        turns[who][0].append(timed_call(sc.frame_set, FRAMES[7 * k % len(FRAMES)]))
        mod.refresh = inner
    handlers.deform = deform
    sc.frame_set(FRAMES[0])
    turns = {k: (np.median(a[2:]), np.median(b[2:])) for k, (a, b) in turns.items()}  # not the first

# 2. Each part alone, over the same frames.
pts = {f: curve[f].curves[name] for f in FRAMES}
frs = {f: curve[f].curve_frames[name] for f in FRAMES}
co = {f: (oracle.deform(pts[f], frames=frs[f]) @ Minv[:3, :3].T + Minv[:3, 3]).astype(np.float32).ravel()
      for f in FRAMES}
vb = deform.binding_of(obj, FPS)[0]
parts = [("Scene.frame of the live blend's scene", median_of(lambda f: live.scene_frame(value, f)))]
parts.append(("AxialBinding.deform into a new float64 array",
              median_of(lambda f: vb.deform(pts[f], frames=frs[f]))))
if "out" in (vb.deform.__doc__ or ""):
    buf = np.empty((nv, 3), dtype=np.float32)
    parts.append(("AxialBinding.deform(out=) into a kept float32 array",
                  median_of(lambda f: vb.deform(pts[f], frames=frs[f], out=buf))))
world = {f: vb.deform(pts[f], frames=frs[f]) for f in FRAMES}
rt, tt = Minv[:3, :3].T, Minv[:3, 3]
parts.append(("world to object space, new arrays (world @ R + t, astype float32)",
              median_of(lambda f: (world[f] @ rt + tt).astype(np.float32))))
kept64, kept32 = np.empty((nv, 3)), np.empty((nv, 3), dtype=np.float32)
parts.append(("world to object space into kept arrays (matmul, add out=)",
              median_of(lambda f: np.add(np.matmul(world[f], rt, out=kept64), tt, out=kept32))))
parts.append(("foreach_set('co') of float32", median_of(lambda f: me.vertices.foreach_set("co", co[f]))))
parts.append(("mesh.update()", median_of(lambda f: me.update())))
parts.append(("mesh.update_tag()", median_of(lambda f: me.update_tag())))


parts.append(("the depsgraph's evaluation of the mesh (positions changed)",
              snake.evaluation_median(me, co, FRAMES)))
saved = {w: list(getattr(bpy.app.handlers, w)) for w in ("frame_change_post", "depsgraph_update_post")}
for w in saved:
    getattr(bpy.app.handlers, w).clear()
parts.append(("frame_set with no handler (Blender's frame change alone)",
              median_of(lambda f: sc.frame_set(f))))


# 3. The floor: frame_set with a handler writing the same positions into a bare mesh of the
# same faces (the add-on's objects hidden: the depsgraph evaluates the bare mesh alone).
def only(visible):
    for o in bpy.data.objects:
        o.hide_viewport = o not in visible
    bpy.context.view_layer.update()


floor_obj = snake.mesh_object_fast(col, "floor", pos, quads)


def floor_handler(scene, depsgraph=None):
    floor_obj.data.vertices.foreach_set("co", co[scene.frame_current])
    floor_obj.data.update()


only([floor_obj])
bpy.app.handlers.frame_change_post.append(floor_handler)
floor = median_of(lambda f: sc.frame_set(f))
bpy.app.handlers.frame_change_post.remove(floor_handler)


def floor_tag_handler(scene, depsgraph=None):
    floor_obj.data.vertices.foreach_set("co", co[scene.frame_current])
    floor_obj.data.update_tag()


bpy.app.handlers.frame_change_post.append(floor_tag_handler)
floor_tag = median_of(lambda f: sc.frame_set(f))
bpy.app.handlers.frame_change_post.remove(floor_tag_handler)
floor_view = median_of(lambda f: floor_handler(sc) or bpy.context.view_layer.update())
floor_me2 = floor_obj.data.copy()  # the bound mesh's rest attribute (deform.REST) on the same faces
floor_me2.attributes.new("rest", "FLOAT_VECTOR", "POINT").data.foreach_set("vector", co[FRAMES[0]])
floor_obj.data, floor_me1 = floor_me2, floor_obj.data
bpy.context.view_layer.update()
bpy.app.handlers.frame_change_post.append(floor_handler)
floor_attr = median_of(lambda f: sc.frame_set(f))
bpy.app.handlers.frame_change_post.remove(floor_handler)
floor_obj.data = floor_me1

# 4. The peer: the Curve modifier on a copy of the same mesh, its curve set to the same
# in-between by a frame handler.
cobj = snake.poly_curve(col, "inbetween", pts[FRAMES[0]])
peer = snake.curve_modifier_copy(col, "curve_modifier", floor_obj, cobj)


def peer_handler(scene, depsgraph=None):
    snake.set_poly(cobj, pts[scene.frame_current])


only([peer, cobj])
bpy.app.handlers.frame_change_post.append(peer_handler)
theirs = median_of(lambda f: sc.frame_set(f))
bpy.app.handlers.frame_change_post.remove(peer_handler)
only([cobj])
bpy.app.handlers.frame_change_post.append(peer_handler)
theirs_curve = median_of(lambda f: sc.frame_set(f))
bpy.app.handlers.frame_change_post.remove(peer_handler)
for w, hs in saved.items():
    getattr(bpy.app.handlers, w).extend(hs)

print("a %d-vertex mesh %s following a live blend (fig5's keys, 40 samples), median of %d frame changes; "
      "load average %.2f at the start, %.2f at the end"
      % (nv, "at the origin" if os.environ.get("AT_ORIGIN") else "moved and turned", len(FRAMES), load0,
         os.getloadavg()[0]))
print("  %-64s %8s %10s" % ("", "ms", "frames/s"))


def row(what, seconds):
    print("  %-64s %8.1f %10.0f" % (what, 1e3 * seconds, 1 / seconds))


row("skelmorph add-on, scene.frame_set", ours)
row("  the same again, its parts timed inside it (medians of each):", ours_again)
row("    the live blend's refresh (live.refresh: Scene.frame, edge mesh)", np.median(inside["live"]))
row("    the mesh's deform and write (deform.refresh)", np.median(inside["deform"]))
row("      of which Scene.frame, deform, to object space", np.median(inside["positions"]))
row("      of which foreach_set('co') + update()", np.median(inside["write"]))
row("    Blender's frame change and depsgraph (the rest of frame_set)", np.median(inside["blender"]))
row("Curve modifier on the same mesh, its curve set by a handler", theirs)
row("  the same, the curve alone (no modifier evaluated)", theirs_curve)
row("floor: a handler writing the positions into a bare mesh", floor)
row("  the same, update_tag() in place of update()", floor_tag)
row("  the same, no frame change: view_layer.update()", floor_view)
row("  the same, the mesh with a 1e5 FLOAT_VECTOR point attribute", floor_attr)
print("  Curve modifier / skelmorph: %.2fx; skelmorph / floor: %.2fx; 30 frame changes a second (33.3 ms) "
      "%s" % (theirs / ours, ours / floor, "reached" if ours < 1 / 30 else "NOT reached"))
if turns is not None:
    print("before/after, in turn frame change after frame change (%d each; OLD_DEFORM=%s):"
          % (len(FRAMES) - 2, os.environ["OLD_DEFORM"]))
    for what, i in (("scene.frame_set", 0), ("  of which deform.refresh", 1)):
        print("  %-40s old %6.1f ms  new %6.1f ms  old / new %.2fx"
              % (what, 1e3 * turns["old"][i], 1e3 * turns["new"][i], turns["old"][i] / turns["new"][i]))
print("where a frame goes (each part alone, ms):")
for what, seconds in parts:
    print("  %-64s %8.2f" % (what, 1e3 * seconds))
