# The add-on's "Deform selected mesh along the live blend" in headless Blender (run.sh runs it):
#   blender -b --factory-startup --python tests/dcc/deform_check.py -- P TMP
# P: an install prefix (the add-on enabled from P/share/skelmorph/blender, the module found
# by the add-on in P/lib/python3/dist-packages); TMP: a scratch folder. The snake of
# scripts/make_snake_mesh.py follows a live blend of scenes/fig5.toml's keys; its vertices
# are checked against skelmorph.AxialBinding(...).deform(...) of skelmorph.Blender's
# in-between and frames, and its stretch and flipped faces against Blender's Curve modifier
# on the same mesh and curve (docs/deform.md). Any failure exits 1.
import os
import sys

import addon_utils
import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import snake  # noqa: E402  tests/dcc/snake.py

prefix, tmp = sys.argv[sys.argv.index("--") + 1:][:2]
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def local_vertices(obj):
    co = np.empty(3 * len(obj.data.vertices), dtype=np.float32)
    obj.data.vertices.foreach_get("co", co)
    return co.reshape(-1, 3).astype(np.float64)


def state():
    """What a refused operator must leave as it was: the data counts, every mesh's vertices,
    attributes, modifiers and materials, and every object's deform settings."""
    objs = []
    for o in bpy.data.objects:
        d = o.skelmorph_deform
        me = o.data if o.type == "MESH" else None
        objs.append((o.name, d.blend.name if d.blend else None, d.zone, d.falloff, d.version,
                     tuple((m.name, m.type) for m in o.modifiers),
                     tuple(s.material.name if s.material else None for s in o.material_slots),
                     local_vertices(o).tobytes() if me else None,
                     tuple(sorted(a.name for a in me.attributes)) if me else None))
    return (len(bpy.data.objects), len(bpy.data.meshes), len(bpy.data.materials), objs)


def expect_error(call, words, what):
    before = state()
    try:
        call()
        check(False, "%s: refused (it ran)" % what)
    except RuntimeError as e:
        msg = str(e)
        after = state()
        check(all(w in msg for w in words) and "Traceback" not in msg and after == before,
              "%s: refused with %r, nothing changed" % (what, msg.strip()[:110]))


def select(objs, active):
    for o in bpy.context.selected_objects:
        o.select_set(False)
    for o in objs:
        o.select_set(True)
    bpy.context.view_layer.objects.active = active


bpy.context.preferences.filepaths.script_directory = os.path.join(prefix, "share", "skelmorph", "blender")
bpy.utils.refresh_script_paths()
addon_utils.enable("skelmorph_blender", default_set=True, handle_error=None)
import skelmorph_blender.module as addon_module  # noqa: E402
sm = addon_module.get()
check(hasattr(bpy.ops.skelmorph, "deform_selected") and hasattr(sm, "AxialBinding"),
      "deform_selected registered; the module has AxialBinding")

bpy.ops.wm.read_homefile(use_empty=True)
sc = bpy.context.scene
col = sc.collection
sc.frame_start, sc.frame_end = 1, 48
keys = snake.fig5_keys(sm)
k0 = snake.poly_curve(col, "a_key", keys[0][1])
k1 = snake.poly_curve(col, "b_key", keys[1][1])
pos, uvs, faces, normals = snake.snake_geometry()
# The snake's object is moved and turned; its mesh holds the snake seen from the object, so
# that in world space it lies along the first key (z from 0 to 6).
snake_obj = snake.mesh_object(col, "snake", pos, faces, uvs, normals)
snake_obj.location, snake_obj.rotation_euler = (0.3, -0.2, 0.5), (0.4, -0.3, 1.1)
bpy.context.view_layer.update()
M = np.array(snake_obj.matrix_world, dtype=np.float64)
Minv = np.linalg.inv(M)
local_rest = pos @ Minv[:3, :3].T + Minv[:3, 3]
snake_obj.data.vertices.foreach_set("co", local_rest.astype(np.float32).ravel())
snake_obj.data.update()
snake_obj.data.normals_split_custom_set_from_vertices((normals @ M[:3, :3]).astype(np.float32))
snake_obj.data.update()
mat = bpy.data.materials.new("scales")
snake_obj.data.materials.append(mat)
snake_obj.modifiers.new("Subdivision", "SUBSURF").levels = 1
snake_obj.modifiers.new("Bevel", "BEVEL")
rest_local = local_vertices(snake_obj)  # float32 in the mesh
snake_obj.data.calc_normals_split()
rest_loop_normals = np.empty(3 * len(snake_obj.data.loops), dtype=np.float32)
snake_obj.data.loops.foreach_get("normal", rest_loop_normals)  # what Blender shows
rest_loop_normals = rest_loop_normals.reshape(-1, 3).astype(np.float64) @ M[:3, :3].T  # world
rest_world = rest_local @ M[:3, :3].T + M[:3, 3]
a_cube = bpy.data.objects.new("an_empty", None)
col.objects.link(a_cube)

select([k0, k1], k0)
bpy.ops.skelmorph.blend_selected(frames="1, 48", samples=40, use_tube=False)
blend = bpy.context.active_object
check(blend.skelmorph.is_live, "a live blend of fig5's keys")

# Refused, nothing changed: no live blend active, a non-mesh selected, nothing to deform.
select([snake_obj], snake_obj)
expect_error(lambda: bpy.ops.skelmorph.deform_selected(), ["not a live skelmorph blend"],
             "deform with no live blend active")
select([snake_obj, a_cube, k1, blend], blend)
expect_error(lambda: bpy.ops.skelmorph.deform_selected(), ["an_empty", "b_key", "not meshes"],
             "deform with an empty and a curve selected")
select([blend], blend)
expect_error(lambda: bpy.ops.skelmorph.deform_selected(), ["select the mesh"],
             "deform with only the live blend selected")

select([snake_obj, blend], blend)
sc.frame_set(1)
check(bpy.ops.skelmorph.deform_selected() == {"FINISHED"} and snake_obj.skelmorph_deform.blend == blend,
      "deform_selected: the snake follows the live blend")
check(snake_obj.data.has_custom_normals and "skelmorph_rest" in snake_obj.data.attributes,
      "the rest is stored in the mesh (attribute skelmorph_rest, and its custom normals)")

# The oracle, without the add-on: the module's blend of the same keys and its frames.
stored = [(k.frame, np.asarray(k["points"].to_list()).reshape(-1, 3)) for k in blend.skelmorph.keys]
pair = sm.Blender(stored[0][1], stored[1][1], samples=40)
rest_pts, rest_frames = pair.evaluate(0.0, return_frames=True)
oracle = sm.AxialBinding(rest_world, rest_pts, rest_frames=rest_frames)
lv = np.empty(len(snake_obj.data.loops), dtype=np.int32)
snake_obj.data.loops.foreach_get("vertex_index", lv)
# One carrier a face corner (the add-on binds one a distinct vertex and normal).
carriers = sm.AxialBinding(rest_world[lv], rest_pts, rest_frames=rest_frames, normals=rest_loop_normals)
check(np.abs(local_vertices(snake_obj) - rest_local).max() <= 1e-6,
      "frame 1 (the first key): the snake is its input (%.1e)"
      % np.abs(local_vertices(snake_obj) - rest_local).max())
for f in (10, 31):
    sc.frame_set(f)
    pts, frames = pair.evaluate((f - 1) / 47, return_frames=True)
    live_mesh = np.empty(3 * len(blend.data.vertices), dtype=np.float32)
    blend.data.vertices.foreach_get("co", live_mesh)
    want = oracle.deform(pts, frames=frames)
    want_local = want @ Minv[:3, :3].T + Minv[:3, 3]
    err = np.abs(local_vertices(snake_obj) - want_local).max()
    check(np.abs(live_mesh.reshape(-1, 3) - pts).max() <= 1e-5 and err <= 1e-6
          and not snake_obj.skelmorph_deform.error,
          "frame %d: the snake's vertices equal AxialBinding.deform of the blend and its frames "
          "(%.1e; the live edge mesh is that curve)" % (f, err))
    turned = carriers.deform(pts, frames=frames)[1] @ M[:3, :3]
    turned /= np.linalg.norm(turned, axis=1)[:, None]
    me = snake_obj.data
    me.calc_normals_split()
    ln = np.empty(3 * len(me.loops), dtype=np.float32)
    me.loops.foreach_get("normal", ln)
    nerr = np.abs(ln.reshape(-1, 3) - turned).max()
    check(nerr <= 2e-3, "frame %d: the custom split normals are the bound ones turned (%.1e; "
          "Blender stores them compressed)" % (f, nerr))
# The positions alone (Turn custom normals off: the kept float32 array, AxialBinding.deform
# (out=)), and a live blend with a tube (the mesh follows a scene of the curve alone): the
# same vertices at every frame.
d = snake_obj.skelmorph_deform
for use_tube in (False, True):
    blend.skelmorph.use_tube = use_tube
    d.turn_normals = False
    for f in (10, 17, 31):
        sc.frame_set(f)
        pts, frames = pair.evaluate((f - 1) / 47, return_frames=True)
        want_local = oracle.deform(pts, frames=frames) @ Minv[:3, :3].T + Minv[:3, 3]
        err = np.abs(local_vertices(snake_obj) - want_local).max()
        check(err <= 1e-6 and not d.error and snake_obj.data.has_custom_normals,
              "%s, normals not turned, frame %d: the snake's vertices equal AxialBinding.deform "
              "(%.1e)" % ("a blend with a tube" if use_tube else "positions alone", f, err))
    d.turn_normals = True
blend.skelmorph.use_tube = False
sc.frame_set(31)
check([(m.name, m.type) for m in snake_obj.modifiers] == [("Subdivision", "SUBSURF"), ("Bevel", "BEVEL")]
      and snake_obj.material_slots[0].material == mat and len(snake_obj.data.uv_layers) == 1
      and len(snake.evaluated(snake_obj)) > 4 * len(pos),
      "modifiers (Subdivision, Bevel), the material and the UV map are kept; the stack "
      "evaluates on the deformed mesh")

# Zone and falloff re-bind at once; vertices beyond zone + falloff do not move.
d = snake_obj.skelmorph_deform
d.zone, d.falloff = 0.1, 0.05
far = np.linalg.norm(rest_world - snake._nearest_on(rest_pts, rest_world), axis=1) > 0.15 + 1e-9
check(far.any() and np.abs(local_vertices(snake_obj)[far] - rest_local[far]).max() == 0.0,
      "zone 0.1, falloff 0.05: the %d vertices farther than 0.15 from the rest curve stay still"
      % int(far.sum()))
d.zone, d.falloff = 0.0, 0.0

# Saved and opened again: it still follows (the rest is in the mesh).
path = os.path.join(tmp, "deform.blend")
bpy.ops.wm.save_as_mainfile(filepath=path)
bpy.ops.wm.open_mainfile(filepath=path)
sc = bpy.context.scene
snake_obj, blend = bpy.data.objects["snake"], bpy.data.objects["blend"]
sc.frame_set(31)
pts, frames = pair.evaluate(30 / 47, return_frames=True)
want_local = oracle.deform(pts, frames=frames) @ Minv[:3, :3].T + Minv[:3, 3]
check(np.abs(local_vertices(snake_obj) - want_local).max() <= 1e-6,
      "saved and opened again: frame 31 follows as before")

# Bake: the scene with its [[deform]] (a module that reads it), else the mesh's frames as OBJ + .pc2.
select([snake_obj], snake_obj)
bake_dir = os.path.join(tmp, "bake")
check(bpy.ops.skelmorph.deform_bake(directory=bake_dir) == {"FINISHED"}, "deform_bake ran")
toml = open(os.path.join(bake_dir, "blend.toml")).read()
pc2 = os.path.join(bake_dir, "out", "snake.pc2")
if "[[deform]]" in toml:
    frame_obj = os.path.join(bake_dir, "out", sm.frame_path("", "snake", 31, "obj"))
    got = np.array([[float(x) for x in ln.split()[1:4]] for ln in open(frame_obj) if ln.startswith("v ")])
    check(np.abs(got - (want_local @ M[:3, :3].T + M[:3, 3])).max() <= 1e-6,
          "bake: the scene's [[deform]] frame 31 equals the live mesh")
    caches = sm.scene_files(os.path.join(bake_dir, "blend.toml"), os.path.join(bake_dir, "out")).caches
    mine = [{k: c[k] for k in ("kind", "name", "tube", "format", "path")} for c in caches]
    check({"kind": "deform", "name": "snake", "tube": None, "format": "pc2", "path": pc2} in mine
          and any(c["path"] == pc2 and c["mesh"] and os.path.isfile(c["mesh"]) for c in caches)
          and all(c["kind"] == "tube" and c["tube"] == c["name"] for c in caches if c["path"] != pc2),
          "scene_files lists the deform's cache under its own name: %s"
          % [(c["kind"], c["name"]) for c in caches])
    # Imported back (scene_import.py's deform kind): the first frame's mesh with the stock
    # Mesh Cache on snake.pc2, at frame 31 the baked frame.
    r = bpy.ops.skelmorph.import_scene(filepath=os.path.join(bake_dir, "blend.toml"),
                                       out=os.path.join(bake_dir, "out"), run=False, contacts=False)
    imp = next((o for o in bpy.data.objects if o.get("skelmorph_id") == "deform:snake"), None)
    mods = [m for m in imp.modifiers if m.type == "MESH_CACHE"] if imp is not None else []
    sc.frame_set(31)
    ev = imp.evaluated_get(bpy.context.evaluated_depsgraph_get()).to_mesh() if imp is not None else None
    evv = np.array([v.co[:] for v in ev.vertices]) if ev is not None else np.zeros((0, 3))
    check(r == {"FINISHED"} and len(mods) == 1 and mods[0].filepath == pc2 and evv.shape == got.shape
          and np.abs(evv - got).max() <= 1e-5,
          "import_scene of the baked scene: deform snake a mesh with Mesh Cache on snake.pc2, frame 31 "
          "the baked frame")
    if ev is not None:
        imp.evaluated_get(bpy.context.evaluated_depsgraph_get()).to_mesh_clear()
    # The cache alone (formats = ["pc2"]): no frame file, the deform's own mesh file is the
    # base of the Mesh Cache, its vertices in the cache's order; frame 31 the same positions.
    alone = os.path.join(bake_dir, "alone.toml")
    with open(alone, "w") as f:
        f.write(toml.replace("[[deform]]\n", '[[deform]]\nformats = ["pc2"]\n', 1))
    out2 = os.path.join(bake_dir, "out_alone")
    for o in [o for o in bpy.data.objects if o.get("skelmorph_id")]:
        bpy.data.objects.remove(o)
    r = bpy.ops.skelmorph.import_scene(filepath=alone, out=out2, run=True, contacts=False)
    frames_written = [n for n in os.listdir(out2) if n.startswith("snake.") and not n.endswith(".pc2")]
    imp = next((o for o in bpy.data.objects if o.get("skelmorph_id") == "deform:snake"), None)
    mods = [m for m in imp.modifiers if m.type == "MESH_CACHE"] if imp is not None else []
    sc.frame_set(31)
    dg = bpy.context.evaluated_depsgraph_get()
    ev = imp.evaluated_get(dg).to_mesh() if imp is not None else None
    evv = np.array([v.co[:] for v in ev.vertices]) if ev is not None else np.zeros((0, 3))
    check(r == {"FINISHED"} and not frames_written and len(mods) == 1
          and mods[0].filepath == os.path.join(out2, "snake.pc2") and evv.shape == got.shape
          and np.abs(evv - got).max() <= 1e-5 and len(imp.data.uv_layers) == len(snake_obj.data.uv_layers),
          "formats = [\"pc2\"]: no frame file (%s), imported as the deform's own mesh with Mesh Cache on "
          "its snake.pc2, frame 31 the frame file's positions" % frames_written)
    if ev is not None:
        imp.evaluated_get(dg).to_mesh_clear()
else:
    cache = sm.read_point_cache(pc2)
    samples, start = cache.samples, cache.first
    check(samples.shape == (48, len(pos), 3) and start == 1
          and np.abs(samples[30] - (want_local @ M[:3, :3].T + M[:3, 3])).max() <= 1e-5,
          "bake (this module has no [[deform]]): snake.pc2's frame 31 is the live mesh (world space)")

# Unbind: the rest back, the binding gone.
select([snake_obj], snake_obj)
bpy.ops.skelmorph.deform_unbind()
check(snake_obj.skelmorph_deform.blend is None and "skelmorph_rest" not in snake_obj.data.attributes
      and np.abs(local_vertices(snake_obj) - rest_local).max() == 0.0,
      "unbind: the snake back at its rest, its attributes removed")

# Against Blender's Curve modifier: the same snake (rest along z from the origin) on a curve
# object holding the same in-between, Stretch and Bounds Clamp on (the mesh spans the whole
# curve, as skelmorph's arc length scaled with the blend's does): the largest edge stretch and
# compression, the largest jump of stretch between consecutive edges along the body (a tear
# or fold at a joint), and the faces that turn inward. bench/blender_deform_peer.py prints the
# same table.
bpy.ops.wm.read_homefile(use_empty=True)
col = bpy.context.scene.collection
base = snake.mesh_object(col, "snake_rest", pos, faces)
free = sm.AxialBinding(pos, rest_pts, rest_frames=rest_frames)
for f in (24, 48):
    pts, frames = pair.evaluate((f - 1) / 47, return_frames=True)
    ours, theirs = free.deform(pts, frames=frames), snake.curve_modifier_result(col, base, pts, f)
    o, p = snake.measures(base, pos, rest_pts, ours, pts), snake.measures(base, pos, rest_pts, theirs, pts)
    print("     frame %d: skelmorph %s; Curve modifier %s" % (f, snake.describe(o), snake.describe(p)))
    check(o["stretch"] <= 1.01 * p["stretch"] and o["compression"] >= p["compression"] / 1.01
          and o["jump"] <= 1.01 * p["jump"] and o["flipped"] <= p["flipped"],
          "frame %d: skelmorph's stretch, compression and jump within 1%% of the Curve "
          "modifier's, its flipped faces no more, on the same bend" % f)

if failures:
    print("deform check: %d FAILED" % len(failures))
    sys.exit(1)
print("deform check: all passed")
