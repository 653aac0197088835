# The Blender add-on as a user gets it (tests/dcc/run.sh runs it):
#   blender -b --factory-startup --python tests/dcc/addon_check.py -- P SKELMORPH SCENE TMP
# P: an install prefix (cmake --install build --prefix P): the add-on is enabled from
# P/share/skelmorph/blender (Preferences > File Paths > Scripts) and finds the module in
# P/lib/python3/dist-packages by itself (no PYTHONPATH). SKELMORPH: the command line, for
# `skelmorph blend`; SCENE: tests/dcc/scene.toml; TMP: a scratch folder. Geometry is
# checked against skelmorph's own files and module; any failure exits 1.
import math
import os
import subprocess
import sys
import time

import addon_utils
import bpy
import mathutils
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import curves  # noqa: E402  tests/dcc/curves.py

args = sys.argv[sys.argv.index("--") + 1:]
prefix, binary, scene_src, tmp = args[:4]
failures = []
started = time.time()


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def read_v(path):
    """The v lines of a skelmorph OBJ, in file order (float64)."""
    with open(path) as f:
        return np.array([[float(x) for x in ln.split()[1:4]] for ln in f if ln.startswith("v ")])


def evaluated_vertices(obj, world=False):
    dg = bpy.context.evaluated_depsgraph_get()
    ev = obj.evaluated_get(dg)
    me = ev.to_mesh()
    co = np.empty(3 * len(me.vertices), dtype=np.float32)
    me.vertices.foreach_get("co", co)
    ev.to_mesh_clear()
    co = co.reshape(-1, 3).astype(np.float64)
    if world:
        m = np.array(obj.matrix_world)
        co = co @ m[:3, :3].T + m[:3, 3]
    return co


def mesh_vertices(me):
    co = np.empty(3 * len(me.vertices), dtype=np.float32)
    me.vertices.foreach_get("co", co)
    return co.reshape(-1, 3).astype(np.float64)


def is_loop_mesh(me, ref, tol=1e-5):
    """A closed curve's edge mesh (docs/dcc.md): one vertex a point (the repeated last
    one left out), as many edges, the last closing the loop, every vertex in two edges."""
    n = len(ref) - 1
    edges = sorted(tuple(sorted(e.vertices)) for e in me.edges)
    return (maxdiff(ref[0], ref[-1]) < 1e-12 and len(me.vertices) == n
            and maxdiff(mesh_vertices(me), ref[:-1]) < tol
            and edges == sorted([(i, i + 1) for i in range(n - 1)] + [(0, n - 1)]))


def maxdiff(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return float(np.abs(a - b).max()) if a.shape == b.shape and a.size else float("inf")


def state():
    """What a failed operator must leave as it was: the counts of objects, meshes, volumes,
    collections and materials, the scene's frame range and fps, and every object's data,
    modifiers' files and skelmorph options."""
    sc = bpy.context.scene
    objs = tuple((o.name, o.data.name if o.data else None,
                  tuple(getattr(m, "filepath", "") for m in o.modifiers),
                  tuple(getattr(o.skelmorph, p) for p in addon_text.OPTIONS),
                  tuple(repr(t.weight) for t in o.skelmorph_shapes)) for o in bpy.data.objects)
    return (len(bpy.data.objects), len(bpy.data.meshes), len(bpy.data.volumes),
            len(bpy.data.collections), len(bpy.data.materials), sc.frame_start, sc.frame_end,
            sc.render.fps, sc.render.fps_base, objs)


def run_op(call):
    """An operator's result, or its error report (bpy.ops raises it as a RuntimeError)."""
    try:
        return call()
    except RuntimeError as e:
        print("     report: %s" % str(e).strip()[:200])
        return {"ERROR"}


def expect_error(call, words, what):
    """The operator is cancelled with an error report holding `words` (bpy.ops raises it as
    a RuntimeError), no traceback, and nothing in bpy.data or the scene changed."""
    before = state()
    try:
        call()
        check(False, "%s: refused (it ran)" % what)
    except RuntimeError as e:
        msg = str(e)
        after = state()
        check(all(w in msg for w in words) and "Traceback" not in msg and after == before,
              "%s: refused with %r, nothing changed" % (what, msg.strip()[:110]))
        if after != before:
            print("     changed: %s" % [(a, b) for a, b in zip(before, after) if a != b])


# 0. Enable the add-on from the install tree, the way a user does.
bpy.context.preferences.filepaths.script_directory = os.path.join(prefix, "share", "skelmorph", "blender")
bpy.utils.refresh_script_paths()
addon_utils.enable("skelmorph_blender", default_set=True, handle_error=None)
check(addon_utils.check("skelmorph_blender")[1] and hasattr(bpy.ops.skelmorph, "import_scene"),
      "add-on enabled from %s/share/skelmorph/blender" % prefix)
check(bpy.types.SKELMORPH_PT_main.bl_category == "skelmorph"
      and bpy.types.SKELMORPH_PT_main.bl_region_type == "UI", "sidebar panel registered")
import skelmorph_blender.module as addon_module  # noqa: E402
sm = addon_module.get()
check(os.path.realpath(sm.__file__).startswith(os.path.realpath(prefix)),
      "the add-on found the installed module by itself: %s" % sm.__file__)
import skelmorph_blender.live as live  # noqa: E402
import skelmorph_blender.scene_text as addon_text  # noqa: E402

# The enum options offer the module's names (skelmorph.option_names: the libraries' tables), in
# their order, with the scene's defaults, on the live object and the operators alike; the
# scene text module needs no Blender.
names = sm.option_names()
keys = {**addon_text.SKELETON_KEYS, **addon_text.TUBE_KEYS}
enums = {}
for rna in (bpy.types.Object.bl_rna.properties["skelmorph"].fixed_type, bpy.ops.skelmorph.blend_selected.get_rna_type(),
            bpy.ops.skelmorph.blend_shapes.get_rna_type()):
    for attr, key in keys.items():
        p = rna.properties[attr]
        if p.type == "ENUM":
            enums.setdefault(key, []).append((tuple(i.identifier for i in p.enum_items), p.default))
check(set(enums) == set(names) and all(v == [(names[k]["names"], names[k]["default"])] * 3
                                       for k, v in enums.items()),
      "the enum options are skelmorph.option_names' (%d options, names and defaults)" % len(names))
import ast  # noqa: E402
text_imports = {a.name for n in ast.walk(ast.parse(open(addon_text.__file__).read()))
                if isinstance(n, (ast.Import, ast.ImportFrom)) for a in n.names}
check(text_imports <= {"math", "re"}, "scene_text.py imports no Blender (%s)" % sorted(text_imports))

FIRST, LAST = 1, 12
with open(scene_src) as f:
    scene_text = f.read()
scene_z = os.path.join(tmp, "scene.toml")
scene_y = os.path.join(tmp, "scene_y.toml")
with open(scene_z, "w") as f:
    f.write(scene_text)
with open(scene_y, "w") as f:
    f.write(scene_text.replace("version = 1\n", 'version = 1\n\n[output]\nup_axis = "y"\n', 1))
out_z, out_y = os.path.join(tmp, "z"), os.path.join(tmp, "y")

# 1. import_scene: runs the scene and builds one object per skin.
bpy.ops.wm.read_homefile(use_empty=True)
bscene = bpy.context.scene
r = bpy.ops.skelmorph.import_scene(filepath=scene_z, out=out_z)
check(r == {"FINISHED"} and os.path.isfile(os.path.join(out_z, "spine_tube.pc2")),
      "import_scene ran the scene into %s" % out_z)
objs = {o.get("skelmorph_id"): o for o in bpy.data.objects if o.get("skelmorph_id")}
check(sorted(objs) == ["convolution:spine_blob", "skeleton:spine", "tube:spine_tube"],
      "one object per skin: %s" % sorted(objs))
fps = bscene.render.fps / bscene.render.fps_base
check((bscene.frame_start, bscene.frame_end) == (FIRST, LAST) and fps == 24,
      "frame range %d-%d, %g fps" % (bscene.frame_start, bscene.frame_end, fps))
tube, skel, vobj = objs["tube:spine_tube"], objs["skeleton:spine"], objs["convolution:spine_blob"]
mod = [m for m in tube.modifiers if m.type == "MESH_CACHE"]
check(len(mod) == 1 and mod[0].cache_format == "PC2" and mod[0].filepath.endswith("spine_tube.pc2"),
      "tube: Mesh Cache (PC2) on spine_tube.pc2")
scene_mod = sm.Scene.load(scene_z)
for f in (1, 4, 9, 12):
    bscene.frame_set(f)
    err = maxdiff(evaluated_vertices(tube), read_v(os.path.join(out_z, "spine_tube.%04d.obj" % f)))
    check(err < 1e-5, "tube frame %d: evaluated vertices = the frame OBJ (max %.2g)" % (f, err))
    sk = evaluated_vertices(skel)
    err = maxdiff(sk, read_v(os.path.join(out_z, "spine.%04d.obj" % f)))
    err2 = maxdiff(sk, scene_mod.frame(f).curves["spine"])
    check(err < 1e-5 and err2 < 1e-5,
          "skeleton frame %d: evaluated edge mesh = spine.%04d.obj (%.2g) = Scene.frame (%.2g)"
          % (f, f, err, err2))
    dg = bpy.context.evaluated_depsgraph_get()
    vol = vobj.evaluated_get(dg).data
    vol.grids.load()
    want = os.path.join(out_z, "spine_blob.%04d.vdb" % f)
    names = {g.name: g.data_type for g in vol.grids}
    corners = np.array([list(c) for c in vobj.evaluated_get(dg).bound_box])
    blob = read_v(os.path.join(out_z, "spine_blob.%04d.obj" % f))
    lo, hi = blob.min(0) - corners.min(0), corners.max(0) - blob.max(0)  # >= 0: contains it
    check(os.path.samefile(bpy.path.abspath(vol.grids.frame_filepath), want) and vol.grids.frame == f
          and names.get("velocity") == "VECTOR_FLOAT" and "density" in names and "surface" in names
          and min(lo.min(), hi.min()) > -1e-3 and max(lo.max(), hi.max()) < 0.6,
          "volume frame %d: loads spine_blob.%04d.vdb, grids %s, its bounds hold the frame's mesh "
          "(margins %.2g to %.2g)" % (f, f, sorted(names), min(lo.min(), hi.min()), max(lo.max(), hi.max())))
vd = vobj.data
check(vd.is_sequence and vd.frame_duration == LAST - FIRST + 1 and vd.velocity_grid == "velocity"
      and vd.velocity_unit == "SECOND" and vd.velocity_scale == 1.0,
      "volume: a %d-frame sequence, velocity grid %r in units per second"
      % (vd.frame_duration, vd.velocity_grid))

# Re-import: the same objects, updated; no duplicates, no orphan meshes.
counts = (len(bpy.data.objects), len(bpy.data.meshes), len(bpy.data.volumes), len(bpy.data.collections))
tube.data.materials.append(bpy.data.materials.new("user_material"))
r = bpy.ops.skelmorph.import_scene(filepath=scene_z, out=out_z)
again = {o.get("skelmorph_id"): o for o in bpy.data.objects if o.get("skelmorph_id")}
check(r == {"FINISHED"} and counts == (len(bpy.data.objects), len(bpy.data.meshes),
                                       len(bpy.data.volumes), len(bpy.data.collections))
      and all(again[k] == objs[k] for k in objs)
      and tube.data.materials[:] and tube.data.materials[0].name == "user_material",
      "re-import updates the same %d objects (no duplicates, material kept)" % len(again))
bscene.frame_set(9)
err = maxdiff(evaluated_vertices(tube), read_v(os.path.join(out_z, "spine_tube.0009.obj")))
check(err < 1e-5, "re-imported tube frame 9 still the frame OBJ (%.2g)" % err)

# Up axis: the Y-up run lands where the Z-up one does.
r = bpy.ops.skelmorph.import_scene(filepath=scene_y, out=out_y)
ys = {o.get("skelmorph_id"): o for o in bpy.data.objects
      if o.get("skelmorph_scene") == os.path.abspath(scene_y)}
check(r == {"FINISHED"} and len(ys) == 3, "Y-up scene imported beside (%d objects)" % len(ys))
y_file = read_v(os.path.join(out_y, "spine_tube.0007.obj"))
z_file = read_v(os.path.join(out_z, "spine_tube.0007.obj"))
check(maxdiff(y_file, z_file) > 0.1, "the Y-up files differ from the Z-up files")
bscene.frame_set(7)
for k in ("tube:spine_tube", "skeleton:spine"):
    err = maxdiff(evaluated_vertices(ys[k], True), evaluated_vertices(objs[k], True))
    check(err < 1e-5, "up_axis y: %s in world space = the Z-up import (%.2g)" % (k, err))
dg = bpy.context.evaluated_depsgraph_get()
wb = []
for o in (ys["convolution:spine_blob"], objs["convolution:spine_blob"]):
    ev = o.evaluated_get(dg)
    ev.data.grids.load()
    c = np.array([list(o.matrix_world @ mathutils.Vector(v)) for v in ev.bound_box])
    wb.append(np.concatenate([c.min(0), c.max(0)]))
check(maxdiff(wb[0], wb[1]) < 0.11, "up_axis y: the volume's world bounds = the Z-up one's (%.2g)"
      % maxdiff(wb[0], wb[1]))

# PLY and OFF tube meshes: the base mesh from the frame file, its vertices (PLY: seam copies
# included) moved by the Mesh Cache exactly to the .pc2's samples, on the OBJ's surface.
sys.path.insert(0, os.path.join(prefix, "share", "skelmorph", "blender", "addons"))
for fmt in ("ply", "off"):
    path = os.path.join(tmp, "scene_%s.toml" % fmt)
    with open(path, "w") as f:
        f.write(scene_text.replace("version = 1\n", 'version = 1\n\n[output]\nmeshes = "%s"\n' % fmt, 1))
    out = os.path.join(tmp, fmt)
    r = bpy.ops.skelmorph.import_scene(filepath=path, out=out, contacts=False)
    t = next(o for o in bpy.data.objects if o.get("skelmorph_scene") == os.path.abspath(path)
             and o.get("skelmorph_id") == "tube:spine_tube")
    samples = sm.read_point_cache(os.path.join(out, "spine_tube.pc2")).samples
    for f in (2, 11):
        bscene.frame_set(f)
        ev = evaluated_vertices(t)
        ref = read_v(os.path.join(out_z, "spine_tube.%04d.obj" % f))
        near = np.sqrt(((ev[:, None, :] - ref[None, :, :]) ** 2).sum(-1)).min(1).max()
        check(r == {"FINISHED"} and maxdiff(ev, samples[f - 1]) < 1e-6 and near < 1e-5
              and len(t.data.polygons) > 0,
              "%s tube frame %d: %d vertices = the .pc2 sample (%.2g), on the OBJ's vertices (%.2g)"
              % (fmt.upper(), f, len(ev), maxdiff(ev, samples[f - 1]), near))

# Bad input: a message, CANCELLED, nothing made.
bad = os.path.join(tmp, "bad.toml")
with open(bad, "w") as f:
    f.write("version = 1\n[timeline]\nfps = -3\n")
expect_error(lambda: bpy.ops.skelmorph.import_scene(filepath=bad, out=os.path.join(tmp, "bad")),
             ["bad.toml:3:"], "import_scene of a bad scene")
expect_error(lambda: bpy.ops.skelmorph.import_scene(filepath=os.path.join(tmp, "none.toml")),
             ["no scene file"], "import_scene of a missing file")
expect_error(lambda: bpy.ops.skelmorph.import_scene(filepath=scene_z, out=os.path.join(tmp, "empty"),
                                                    run=False),
             ["no output folder"], "import_scene run=False on a missing folder")

# A truncated or mismatched point cache (docs/reliability.md): refused naming the file, before
# Blender's data changes (Blender itself would only log "Vertex coordinate read failed").
import shutil  # noqa: E402
# The file read by the module (skelmorph.read_point_cache), checked against the mesh and the
# scene's frames by the add-on.
for case, want in (("truncated", "truncated point cache"), ("header", "truncated point cache"),
                   ("points", "points a frame, its mesh has"), ("start", "samples from frame 2")):
    out_bad = os.path.join(tmp, "pc2_" + case)
    shutil.copytree(out_z, out_bad)
    pc2 = os.path.join(out_bad, "spine_tube.pc2")
    good_cache = sm.read_point_cache(pc2).samples
    if case in ("points", "start"):  # whole caches, of another point count or first frame
        sm.write_point_cache(pc2, good_cache[:, 1:] if case == "points" else good_cache,
                             first=2 if case == "start" else FIRST)
    else:
        with open(pc2, "r+b") as f:
            if case == "truncated":
                f.truncate(os.path.getsize(pc2) - 12)
            else:  # a header that says one point more a frame than the file holds
                head = bytearray(f.read(32))
                head[16:20] = (int.from_bytes(head[16:20], "little") + 1).to_bytes(4, "little")
                f.seek(0)
                f.write(head)
    expect_error(lambda: bpy.ops.skelmorph.import_scene(filepath=scene_z, out=out_bad, run=False),
                 ["spine_tube.pc2", want], "import_scene run=False over a .pc2 (%s)" % case)
check(mod[0].filepath.endswith(os.path.join("z", "spine_tube.pc2")),
      "the tube's Mesh Cache still reads the good folder's cache")

# A missing frame file: refused naming it, the frame range and fps not changed (they were
# set before the files were read).
out_gap = os.path.join(tmp, "gap")
shutil.copytree(out_z, out_gap)
os.remove(os.path.join(out_gap, "spine.0012.obj"))
bscene.frame_start, bscene.frame_end, bscene.render.fps = 5, 7, 30
expect_error(lambda: bpy.ops.skelmorph.import_scene(filepath=scene_z, out=out_gap, run=False),
             ["spine.0012.obj"], "import_scene with a frame file missing")

# A scene starting with a UTF-8 byte-order mark (docs/reliability.md): read as the module reads it;
# an error in one names the file.
scene_bom = os.path.join(tmp, "scene_bom.toml")
with open(scene_bom, "wb") as f:
    f.write(b"\xef\xbb\xbf" + scene_text.encode())
r = run_op(lambda: bpy.ops.skelmorph.import_scene(filepath=scene_bom, out=out_z, run=False,
                                                 contacts=False))
bom = {o.get("skelmorph_id") for o in bpy.data.objects if o.get("skelmorph_scene") == scene_bom}
check(r == {"FINISHED"} and len(bom) == 3, "a scene with a byte-order mark imports (%d objects)" % len(bom))
bad_bom = os.path.join(tmp, "bad_bom.toml")
with open(bad_bom, "wb") as f:
    f.write(b"\xef\xbb\xbf" + scene_text.replace("voxel = 0.05", "voxel = -1").encode())
expect_error(lambda: bpy.ops.skelmorph.import_scene(filepath=bad_bom, out=os.path.join(tmp, "bad_bom")),
             ["bad_bom.toml:"], "import_scene of a bad scene with a byte-order mark names the file")

# Negative frames (docs/reliability.md): the writer's NAME.-0003.obj, found through the module
# (skelmorph.frame_path); Blender's range starts at 0, the Mesh Cache at the scene's -3.
check(sm.frame_path(out_z, "spine_tube", -3, "obj") == os.path.join(out_z, "spine_tube.-0003.obj")
      and sm.frame_path(out_z, "a", 12345, "vdb") == os.path.join(out_z, "a.12345.vdb"),
      "skelmorph.frame_path names frame -3 NAME.-0003.obj, frame 12345 NAME.12345.vdb")
scene_neg = os.path.join(tmp, "scene_neg.toml")
with open(scene_neg, "w") as f:
    f.write(scene_text.replace("frames = [1, 12]", "frames = [-3, 4]")
            .replace("  frame = 1\n", "  frame = -3\n").replace("  frame = 12\n", "  frame = 4\n"))
out_neg = os.path.join(tmp, "neg")
bpy.ops.wm.read_homefile(use_empty=True)
bscene = bpy.context.scene
r = run_op(lambda: bpy.ops.skelmorph.import_scene(filepath=scene_neg, out=out_neg, contacts=False))
neg = {o.get("skelmorph_id"): o for o in bpy.data.objects if o.get("skelmorph_scene") == scene_neg}
ok = r == {"FINISHED"} and sorted(neg) == ["skeleton:spine", "tube:spine_tube"]
warned = "Allow Negative Frames" in bscene.skelmorph_report and "volume sequences" in bscene.skelmorph_report
if ok:
    cache = [m for m in neg["tube:spine_tube"].modifiers if m.type == "MESH_CACHE"][0]
    errs = []
    for f in (-3, -1, 0, 4):
        bscene.frame_set(f)
        errs.append(maxdiff(evaluated_vertices(neg["tube:spine_tube"]),
                            read_v(os.path.join(out_neg, "spine_tube.%s.obj" % ("%05d" % f if f < 0 else "%04d" % f)))))
        errs.append(maxdiff(evaluated_vertices(neg["skeleton:spine"]),
                            read_v(os.path.join(out_neg, "spine.%s.obj" % ("%05d" % f if f < 0 else "%04d" % f)))))
    ok = cache.frame_start == -3 and max(errs) < 1e-5 and (bscene.frame_start, bscene.frame_end) == (0, 4)
check(ok and warned, "a scene of frames -3 to 4 imports: frames -3, -1, 0, 4 = NAME.-0003.obj ... NAME.0004.obj "
      "(max %.2g), Blender's range 0-4, warnings for frames below 0 and the volume"
      % (max(errs) if ok else float("nan")))

# 2. blend_selected: poly, Bezier and NURBS curve objects, evaluated as Blender shows them.
bpy.ops.wm.read_homefile(use_empty=True)
bscene = bpy.context.scene
bscene.frame_start, bscene.frame_end = 1, 25


def add_curve(name, kind, pts, loc=(0, 0, 0), rot=(0, 0, 0), scale=(1, 1, 1), res=12):
    return curves.add_curve(bscene.collection, name, kind, pts, loc, rot, scale, res)


poly = add_curve("k0_poly", "POLY", [(0.25 * i, 0.0, 0.02 * i * i) for i in range(17)], loc=(0.5, 0, 0))
bez = add_curve("k1_bezier", "BEZIER",
                [((0, 0, 0), (-0.4, 0, 0), (0.4, 0.6, 0)), ((1.5, 1.0, 0.5), (1.0, 1.2, 0.3), (2.0, 0.8, 0.7)),
                 ((3.0, 0.0, 1.0), (2.7, -0.3, 0.9), (3.3, 0.3, 1.1))], rot=(0.3, 0, 0.5))
nurbs = add_curve("k2_nurbs", "NURBS", [(i, math.sin(i), 0.3 * math.cos(2 * i)) for i in range(7)],
                  scale=(0.7, 0.7, 1.2), res=8)


def blender_key(o):
    """The curve as Blender evaluates it, world space, float64 (the reference)."""
    dg = bpy.context.evaluated_depsgraph_get()
    ev = o.evaluated_get(dg)
    me = ev.to_mesh()
    edges = [tuple(e.vertices) for e in me.edges]
    assert edges == [(i, i + 1) for i in range(len(me.vertices) - 1)], o.name
    ev.to_mesh_clear()
    return evaluated_vertices(o, True)


keys = [blender_key(o) for o in (poly, bez, nurbs)]
# The Bezier key is Blender's Bezier: de Casteljau segments of resolution_u steps.
bp = bez.data.splines[0].bezier_points
seg = []
for a, b in zip(bp, bp[1:]):
    s = mathutils.geometry.interpolate_bezier(a.co, a.handle_right, b.handle_left, b.co, 13)
    seg += s if not seg else s[1:]
m = bez.matrix_world
ref_bez = np.array([list(m @ v) for v in seg])
check(maxdiff(ref_bez, keys[1]) < 1e-5,
      "Bezier key: %d points, the spline's de Casteljau segments in world space (%.2g)"
      % (len(seg), maxdiff(ref_bez, keys[1])))
# The NURBS key (endpoint knots): from the first to the last control point, in world space,
# resolution_u points per control point but the last, as Blender 3.4 shows it.
cps = [nurbs.matrix_world @ mathutils.Vector(p.co[:3]) for p in nurbs.data.splines[0].points]
nerr = max(maxdiff(keys[2][0], list(cps[0])), maxdiff(keys[2][-1], list(cps[-1])))
check(nerr < 1e-5 and len(keys[2]) == 8 * (len(cps) - 1) and maxdiff(keys[2][1], keys[2][0]) > 1e-3,
      "NURBS key: %d evaluated points from the first to the last control point (%.2g)"
      % (len(keys[2]), nerr))

for o in (poly, bez, nurbs):
    o.select_set(True)
expect_error(lambda: bpy.ops.skelmorph.blend_selected(frames="1, x, 20"), ["frames"],
             "blend_selected with a bad frame list")
expect_error(lambda: bpy.ops.skelmorph.blend_selected(frames="1, 20"), ["2 given for 3"],
             "blend_selected with too few frames")
# A frame beyond Blender's int (docs/reliability.md): the scene's frame rule refuses it, no object
# or mesh named blend is left.
expect_error(lambda: bpy.ops.skelmorph.blend_selected(frames="1, 5, 99999999999"), ["frame"],
             "blend_selected with frame 99999999999")
check(bpy.data.objects.get("blend") is None and bpy.data.meshes.get("blend") is None,
      "no object or mesh 'blend' left by the refused blend_selected")
expect_error(lambda: bpy.ops.skelmorph.blend_selected(frames="1, 10, 20", samples=0),
             ["point"], "blend_selected of keys of different point counts without samples")
nurbs.select_set(False)
bez.select_set(False)
expect_error(lambda: bpy.ops.skelmorph.blend_selected(), ["two or more"], "blend_selected of one curve")
cube = bpy.data.objects.new("a_mesh", bpy.data.meshes.new("a_mesh"))
bscene.collection.objects.link(cube)
cube.select_set(True)
bez.select_set(True)
expect_error(lambda: bpy.ops.skelmorph.blend_selected(), ["not curve objects", "a_mesh"],
             "blend_selected with a mesh selected")
bpy.data.objects.remove(cube)
for o in (poly, bez, nurbs):
    o.select_set(True)

SAMPLES, SIDES, R0, R1 = 48, 10, 0.12, 0.05
r = bpy.ops.skelmorph.blend_selected(frames="1, 10, 20", name="blend", samples=SAMPLES, sides=SIDES,
                                     radius_start=R0, radius_end=R1, caps="round", cap_rings=3)
obj = bpy.data.objects.get("blend")
check(r == {"FINISHED"} and obj is not None and obj.skelmorph.is_live
      and obj.skelmorph.tube_object is not None, "blend_selected made the live object and its tube")
stored = [np.array(k["points"].to_list()).reshape(-1, 3) for k in obj.skelmorph.keys]
check(all(maxdiff(a, b) < 1e-12 for a, b in zip(stored, keys)),
      "the keys are the curves as Blender evaluates them, in world space")
radius = np.array([[0.0, R0], [1.0, R1]])
KEYF = (1, 10, 20)


def reference(f, **opts):
    f = min(max(f, KEYF[0]), KEYF[-1])
    i = 0 if f < KEYF[1] else 1  # a key's frame starts the next pair (t = 0)
    t = (f - KEYF[i]) / (KEYF[i + 1] - KEYF[i])
    return sm.blend(keys[i], keys[i + 1], t, samples=SAMPLES, **opts), (i, t)


for f in (1, 4, 10, 15, 20, 25):
    bscene.frame_set(f)  # the handler re-evaluates the live object
    ref, (i, t) = reference(f)
    mesh_err = maxdiff(mesh_vertices(obj.data), ref)
    pts, tube_mesh = live.evaluate(obj, f, 24)
    exact = maxdiff(pts, ref)
    tref = sm.tube(ref, radius, sides=SIDES, caps="round", cap_rings=3)
    terr = maxdiff(mesh_vertices(obj.skelmorph.tube_object.data), tref.vertices)
    check(mesh_err < 1e-5 and exact == 0.0 and terr < 1e-5,
          "live frame %2d = skelmorph.blend(key%d, key%d, t=%.3f): mesh %.2g, float64 %.2g, tube %.2g"
          % (f, i, i + 1, t, mesh_err, exact, terr))

# Sub-frames (motion blur, sub-frame simulation): frame_set(f, subframe=0.5) moves the live
# object to the blend at frame f + 0.5, between its whole frames.
whole = {}
for f in (12, 13):
    bscene.frame_set(f)
    whole[f] = mesh_vertices(obj.data)
for f, sub in ((12, 0.5), (12, 0.25), (4, 0.75)):
    bscene.frame_set(f, subframe=sub)
    ref, (i, t) = reference(f + sub)
    mesh_err = maxdiff(mesh_vertices(obj.data), ref)
    tref = sm.tube(ref, radius, sides=SIDES, caps="round", cap_rings=3)
    terr = maxdiff(mesh_vertices(obj.skelmorph.tube_object.data), tref.vertices)
    check(mesh_err < 1e-5 and terr < 1e-5,
          "live sub-frame %g = skelmorph.blend(key%d, key%d, t=%.4f): mesh %.2g, tube %.2g"
          % (f + sub, i, i + 1, t, mesh_err, terr))
bscene.frame_set(12, subframe=0.5)
mid = mesh_vertices(obj.data)
apart = maxdiff(whole[12], whole[13])
check(apart > 1e-3 and maxdiff(mid, whole[12]) < apart and maxdiff(mid, whole[13]) < apart
      and maxdiff(mid, whole[12]) > 1e-4 and maxdiff(mid, whole[13]) > 1e-4,
      "frame 12.5 lies between frames 12 and 13 (%.3g and %.3g from them, %.3g apart)"
      % (maxdiff(mid, whole[12]), maxdiff(mid, whole[13]), apart))

# The command line's blend of the same keys (as Blender evaluates them).
for i, k in enumerate(keys):
    np.savetxt(os.path.join(tmp, "key%d.xyz" % i), k, fmt="%.17g")
cli_out = os.path.join(tmp, "cli.xyz")
t = 5 / 10
subprocess.run([binary, "blend", os.path.join(tmp, "key1.xyz"), os.path.join(tmp, "key2.xyz"),
                "--t", repr(t), "--samples", str(SAMPLES), "-o", cli_out], check=True)
bscene.frame_set(15)
cli = np.loadtxt(cli_out)
err = maxdiff(mesh_vertices(obj.data), cli)
check(err < 1e-5 and maxdiff(live.evaluate(obj, 15, 24)[0], cli) < 1e-12,
      "live frame 15 = `skelmorph blend key1 key2 --t 0.5` (mesh %.2g)" % err)

# Options are live: method A.
obj.skelmorph.method = "a"
bscene.frame_set(4)
err = maxdiff(mesh_vertices(obj.data), reference(4, method="a")[0])
check(err < 1e-5 and maxdiff(reference(4, method="a")[0], reference(4)[0]) > 1e-4,
      "method A set in the panel: frame 4 = skelmorph.blend(method='a') (%.2g)" % err)
obj.skelmorph.method = "q"
obj.skelmorph.sides = 7
bscene.frame_set(6)
tref = sm.tube(reference(6)[0], radius, sides=7, caps="round", cap_rings=3)
check(maxdiff(mesh_vertices(obj.skelmorph.tube_object.data), tref.vertices) < 1e-5,
      "tube sides 7 set in the panel: the tube remade with %d vertices" % len(tref.vertices))
obj.skelmorph.sides = SIDES


# The live tube's per-frame path (docs/performance.md, "Live in Blender"): the mesh equals skelmorph.tube of the blend at
# that frame (positions, faces, UVs) before and after a frame change that keeps the topology
# and after an option that changes it; a frame change that keeps the faces and UVs does not
# write them (a probe in the UV layer stays); the normals are Blender's or the module's.
def tube_matches(f, sides, uv, what):
    tme = obj.skelmorph.tube_object.data
    tref = sm.tube(reference(f)[0], radius, sides=sides, caps="round", cap_rings=3, uv=uv)
    lv = np.empty(len(tme.loops), dtype=np.int32)
    tme.loops.foreach_get("vertex_index", lv)
    luv = np.empty(2 * len(tme.loops), dtype=np.float32)
    tme.uv_layers["UVMap"].data.foreach_get("uv", luv)
    verr = maxdiff(mesh_vertices(tme), tref.vertices)
    # the polygons split as Blender splits them (a quad along 0-2) are the module's triangles
    tris = [(p.vertices[0], p.vertices[i], p.vertices[i + 1]) for p in tme.polygons
            for i in range(1, len(p.vertices) - 1)]
    faces_ok = np.array_equal(np.array(tris), tref.faces) and sum(p.loop_total == 4 for p in tme.polygons) > 0
    uerr = maxdiff(luv.reshape(-1, 2), tref.uv[lv]) if faces_ok else float("inf")
    check(verr < 1e-6 and faces_ok and uerr < 1e-6,
          "live tube %s, frame %d: = skelmorph.tube (%d vertices %.2g, its triangles the "
          "polygons' (%d), UVs %.2g)" % (what, f, len(tref.vertices), verr, len(tme.polygons), uerr))
    return tref


# the default UV map is the first key's (a texture stays put on the surface, as on an
# imported bake's Mesh Cache); the rows below follow the frame's UVs ("changed")
tme0 = obj.skelmorph.tube_object.data
lv0 = np.empty(len(tme0.loops), dtype=np.int32)
tme0.loops.foreach_get("vertex_index", lv0)
uv0 = np.empty(2 * len(tme0.loops), dtype=np.float32)
tme0.uv_layers["UVMap"].data.foreach_get("uv", uv0)
first_uv = sm.tube(reference(KEYF[0])[0], radius, sides=SIDES, caps="round", cap_rings=3).uv[lv0]
check(obj.skelmorph.uv_map == "rest" and maxdiff(uv0.reshape(-1, 2), first_uv) < 1e-6,
      "live tube UV map by default 'rest': the first key's UVs at frame %d (%.2g)"
      % (bscene.frame_current, maxdiff(uv0.reshape(-1, 2), first_uv)))
obj.skelmorph.uv_map = "changed"
obj.skelmorph.uv = "normalized"
bscene.frame_set(6)
tube_matches(6, SIDES, "normalized", "before a frame change")
bscene.frame_set(7)
tube_matches(7, SIDES, "normalized", "after a frame change keeping the topology")
# past the last key the blend is held: the same UVs (the round caps' v moves with the length)
bscene.frame_set(21)
tme = obj.skelmorph.tube_object.data
good = tuple(tme.uv_layers["UVMap"].data[0].uv)
tme.uv_layers["UVMap"].data[0].uv = (7.0, 7.0)  # a probe: kept unless the UVs are written
bscene.frame_set(22)
check(tuple(tme.uv_layers["UVMap"].data[0].uv) == (7.0, 7.0),
      "a frame change that keeps the topology and the UVs does not rewrite the UV layer")
tme.uv_layers["UVMap"].data[0].uv = good
check(not tme.has_custom_normals and not tme.use_auto_smooth and all(p.use_smooth for p in tme.polygons),
      "live tube normals 'blender': smooth faces, no custom normals")
built = live.state.counts["scenes_built"]
obj.skelmorph.sides = 9
bscene.frame_set(8)
tube_matches(8, 9, "normalized", "after sides 9 (topology changed)")
check(live.state.counts["scenes_built"] == built,
      "a tube option (sides) makes a new TubeBuilder, not the live scene again (%d built)"
      % (live.state.counts["scenes_built"] - built))
obj.skelmorph.normals = "module"
tref = tube_matches(8, 9, "normalized", "normals 'module'")
tme.calc_normals_split()
ln = np.empty(3 * len(tme.loops), dtype=np.float32)
tme.loops.foreach_get("normal", ln)
lv = np.empty(len(tme.loops), dtype=np.int32)
tme.loops.foreach_get("vertex_index", lv)
nerr = maxdiff(ln.reshape(-1, 3), tref.normals[lv])
check(tme.has_custom_normals and nerr < 1e-3,
      "live tube normals 'module': custom normals = skelmorph.tube's normals (%.2g)" % nerr)
obj.skelmorph.normals = "blender"
check(not tme.has_custom_normals, "live tube normals back to 'blender': the custom normals removed")
import bmesh  # noqa: E402  a face removed by hand (same vertices): the next frame writes all again
bm = bmesh.new()
bm.from_mesh(tme)
bm.faces.ensure_lookup_table()
bmesh.ops.delete(bm, geom=[bm.faces[0]], context="FACES_ONLY")
bm.to_mesh(tme)
bm.free()
bscene.frame_set(9)
tube_matches(9, 9, "normalized", "after a face removed by hand")
obj.skelmorph.uv = "world"


# The live tube's UV map (docs/dcc.md): "none" no UV map (the positions still the module's),
# "rest" the UVs of the tube at the first key's frame, written once (a probe stays), "changed"
# the frame's UVs again.
def loop_uv(tme):
    lv, luv = np.empty(len(tme.loops), dtype=np.int32), np.empty(2 * len(tme.loops), dtype=np.float32)
    tme.loops.foreach_get("vertex_index", lv)
    tme.uv_layers["UVMap"].data.foreach_get("uv", luv)
    return lv, luv.reshape(-1, 2)


def tube_of(f):
    return sm.tube(reference(f)[0], radius, sides=9, caps="round", cap_rings=3)


obj.skelmorph.uv_map = "none"
bscene.frame_set(10)
none_ok = "UVMap" not in tme.uv_layers and maxdiff(mesh_vertices(tme), tube_of(10).vertices) < 1e-6
bscene.frame_set(11)
check(none_ok and not tme.uv_layers and maxdiff(mesh_vertices(tme), tube_of(11).vertices) < 1e-6,
      "live tube UV map 'none': no UV map in the mesh over frame changes, positions = skelmorph.tube")
obj.skelmorph.uv_map = "rest"
bscene.frame_set(12)
lv, luv = loop_uv(tme)
rest_uv, now_uv = tube_of(KEYF[0]).uv[lv], tube_of(12).uv[lv]
check(maxdiff(luv, rest_uv) < 1e-6 and maxdiff(now_uv, rest_uv) > 1e-3
      and maxdiff(mesh_vertices(tme), tube_of(12).vertices) < 1e-6,
      "live tube UV map 'rest': the UVs of the first key's tube (%.2g; the frame's differ by %.2g), "
      "positions the frame's" % (maxdiff(luv, rest_uv), maxdiff(now_uv, rest_uv)))
tme.uv_layers["UVMap"].data[0].uv = (7.0, 7.0)  # a probe: kept unless the UVs are written
bscene.frame_set(14)
check(tuple(tme.uv_layers["UVMap"].data[0].uv) == (7.0, 7.0)
      and maxdiff(mesh_vertices(tme), tube_of(14).vertices) < 1e-6,
      "live tube UV map 'rest': a frame change writes no UVs")
obj.skelmorph.uv_map = "changed"
lv, luv = loop_uv(tme)
check(maxdiff(luv, tube_of(14).uv[lv]) < 1e-6, "live tube UV map back to 'changed': the frame's UVs (%.2g)"
      % maxdiff(luv, tube_of(14).uv[lv]))

# frame = "frenet": the in-between's frames are not RPAF of its points; the live tube sweeps
# along them as the scene's tube does (TubeBuilder.build's frames=), at whole and sub-frames.
obj.skelmorph.frame_type = "frenet"
full = live.scene_of(sm, obj.skelmorph.skeleton, obj.skelmorph, live.live_keys(obj), 24, "check")[0]
for f, sub in ((5, 0.0), (12, 0.5), (17, 0.25)):
    bscene.frame_set(f, subframe=sub)
    ref = full.frame(f + sub).tubes[obj.skelmorph.skeleton + "_tube"]
    pts = full.frame(f + sub).curves[obj.skelmorph.skeleton]
    err = maxdiff(mesh_vertices(tme), ref.vertices)
    off = maxdiff(sm.tube(pts, radius, sides=9, caps="round", cap_rings=3).vertices,
                  ref.vertices)
    check(err < 1e-6 and off > 1e-3,
          "live tube frame = 'frenet', frame %g: = the scene's tube of the blend's own frames (%.2g; "
          "skelmorph.tube of its points, RPAF, is %.2g off)" % (f + sub, err, off))
obj.skelmorph.frame_type = "rpaf"
obj.skelmorph.sides = SIDES

# A bevelled key: its centre line, unchanged.
bez.data.bevel_depth = 0.2
bpy.context.view_layer.objects.active = obj
r = bpy.ops.skelmorph.update_keys()
after = np.array(obj.skelmorph.keys[1]["points"].to_list()).reshape(-1, 3)
check(r == {"FINISHED"} and maxdiff(after, keys[1]) < 1e-12 and len(bpy.data.curves) == 3,
      "re-read keys: a bevelled Bezier gives its centre line (%.2g), no temporary left"
      % maxdiff(after, keys[1]))

# Closed keys: two cyclic splines (a Bezier circle and a NURBS ring) blend as a loop.
for o in bpy.context.selected_objects:
    o.select_set(False)
bpy.ops.curve.primitive_bezier_circle_add(radius=1.5, location=(0, 0, 2))
circle = bpy.context.active_object
circle.name = "m0_circle"
ring = add_curve("m1_ring", "NURBS", [(math.cos(a) * (1 + 0.3 * math.cos(3 * a)), math.sin(a) * (1 + 0.3 * math.cos(3 * a)),
                                        0.2 * math.sin(2 * a)) for a in np.linspace(0, 2 * math.pi, 9)[:-1]],
                 loc=(0, 0, 2), res=6)
ring.data.splines[0].use_cyclic_u = True
circle.select_set(True)
ring.select_set(True)
r = bpy.ops.skelmorph.blend_selected(frames="1, 11", name="loop", samples=40, sides=8)
loop = bpy.data.objects.get("loop")
ok = r == {"FINISHED"} and loop is not None
if ok:
    lk = [np.array(k["points"].to_list()).reshape(-1, 3) for k in loop.skelmorph.keys]
    bscene.frame_set(6)
    ref = sm.blend(lk[0], lk[1], 0.5, samples=40)
    pts = live.evaluate(loop, 6, 24)[0]
    # The loop's tube is the one a run of the same scene writes (a scene's tube of a closed
    # skeleton follows the blend's own frames: not skelmorph.tube of the points).
    bpy.context.view_layer.objects.active = loop
    rb = bpy.ops.skelmorph.bake(directory=os.path.join(tmp, "bake_loop"), import_result=False)
    run_tube = read_v(os.path.join(tmp, "bake_loop", "out", "loop_tube.0006.obj"))
    run_curve = read_v(os.path.join(tmp, "bake_loop", "out", "loop.0006.obj"))
    ok = (rb == {"FINISHED"} and all(maxdiff(k[0], k[-1]) == 0 for k in lk) and maxdiff(pts, ref) == 0
          and maxdiff(pts[0], pts[-1]) < 1e-12 and is_loop_mesh(loop.data, ref)
          and maxdiff(mesh_vertices(loop.skelmorph.tube_object.data), run_tube) < 1e-5
          and len(run_tube) == 8 * (len(ref) - 1))
check(ok, "cyclic Bezier and NURBS keys: closed keys, a closed blend = skelmorph.blend (its edge "
          "mesh a loop: one vertex a point, an edge closing it), its tube (no caps) = the run's "
          "loop_tube.0006.obj")

# Saved and opened again: the keys are in the file, the handler comes back.
blend_file = os.path.join(tmp, "live.blend")
bpy.ops.wm.save_as_mainfile(filepath=blend_file)
bpy.ops.wm.open_mainfile(filepath=blend_file)
bscene = bpy.context.scene
obj = bpy.data.objects["blend"]
bscene.frame_set(13)
err = maxdiff(mesh_vertices(obj.data), reference(13)[0])
check(err < 1e-5, "after saving and opening the .blend: live frame 13 = skelmorph.blend (%.2g)" % err)

# Self-intersection report of the live blend.
bpy.context.view_layer.objects.active = obj
r = bpy.ops.skelmorph.contacts()
check(r == {"FINISHED"} and bscene.skelmorph_report.startswith("blend:"),
      "self-intersection report: %r" % bscene.skelmorph_report.split("\n")[0])

# Bake: the scene and its files; from frame 3 (the Mesh Cache's frame start is not 1). The
# live tube's UV map "none" leaves the bake's UVs (the module's) as they are.
obj.skelmorph.uv_map = "none"
obj.skelmorph.keys[0].frame = 3
bscene.frame_start, bscene.frame_end = 3, 20
bake_dir = os.path.join(tmp, "bake")
r = bpy.ops.skelmorph.bake(directory=bake_dir, import_result=True)
check(r == {"FINISHED"} and os.path.isfile(os.path.join(bake_dir, "blend.toml"))
      and os.path.isfile(os.path.join(bake_dir, "out", "blend_tube.pc2")),
      "bake wrote blend.toml, its keys and the run")
baked = {o.get("skelmorph_id"): o for o in bpy.data.objects
         if o.get("skelmorph_scene") == os.path.join(bake_dir, "blend.toml")}
check(sorted(baked) == ["skeleton:blend", "tube:blend_tube"], "bake imported %s" % sorted(baked))
with open(os.path.join(bake_dir, "out", "blend_tube.0008.obj")) as fh:
    vts = sum(line.startswith("vt ") for line in fh)
check(vts > 0 and "uv_map" not in open(os.path.join(bake_dir, "blend.toml")).read(),
      "bake with the live UV map 'none': the baked tube has its UVs (%d vt)" % vts)
for f in (3, 8, 20):
    bscene.frame_set(f)
    pts = live.evaluate(obj, f, 24)[0]
    ferr = maxdiff(read_v(os.path.join(bake_dir, "out", "blend.%04d.obj" % f)), pts)
    terr = maxdiff(evaluated_vertices(baked["tube:blend_tube"]), mesh_vertices(obj.skelmorph.tube_object.data))
    serr = maxdiff(evaluated_vertices(baked["skeleton:blend"]), mesh_vertices(obj.data))
    check(ferr < 1e-12 and terr < 1e-5 and serr < 1e-5,
          "baked frame %d = the live blend: file %.2g, imported tube %.2g, skeleton %.2g"
          % (f, ferr, terr, serr))

# 3. blend_shapes: the poly curve is the base, the Bezier and the NURBS targets (the curves
# as Blender evaluates them: `keys`); weights as sliders, keyed, mixed by skelmorph.Mixer.
poly, bez, nurbs = (bpy.data.objects[n] for n in ("k0_poly", "k1_bezier", "k2_nurbs"))


def select(active, *objs):
    for o in bscene.objects:
        o.select_set(False)
    for o in objs:
        o.select_set(True)
    bpy.context.view_layer.objects.active = active


select(poly, poly)
expect_error(lambda: bpy.ops.skelmorph.blend_shapes(), ["one or more target"], "blend_shapes of the base alone")
select(obj, obj, bez)
expect_error(lambda: bpy.ops.skelmorph.blend_shapes(), ["active object must be a selected curve"],
             "blend_shapes with a mesh active")
select(poly, poly, bez, nurbs)
r = bpy.ops.skelmorph.blend_shapes(samples=SAMPLES, sides=SIDES, radius_start=R0, radius_end=R1,
                                   caps="round", cap_rings=3)
sh = bpy.data.objects.get("k0_poly_shapes")
tg = sh.skelmorph_shapes if sh is not None else []
check(r == {"FINISHED"} and sh.skelmorph.is_shapes and [t.name for t in tg] == ["k1_bezier", "k2_nurbs"]
      and [t.weight for t in tg] == [0.0, 0.0] and sh.skelmorph.tube_object is not None
      and sh.skelmorph.tube_object.name == "k0_poly_shapes_tube",
      "blend_shapes made k0_poly_shapes (+ tube), targets %s at weight 0" % [t.name for t in tg])
stored = [np.array(sh.skelmorph.keys[0]["points"].to_list())] + [np.array(t["points"].to_list()) for t in tg]
check(all(maxdiff(a.reshape(-1, 3), b) < 1e-12 for a, b in zip(stored, keys)),
      "blend_shapes' base and targets are the curves as Blender evaluates them, in world space")


def shape_ref(w1, w2):
    return sm.blend_weighted(keys, [1 - w1 - w2, w1, w2], samples=SAMPLES)


def shape_check(w1, w2, what):
    ref = shape_ref(w1, w2)
    err = maxdiff(mesh_vertices(sh.data), ref)
    tref = sm.tube(ref, radius, sides=SIDES, caps="round", cap_rings=3)
    terr = maxdiff(mesh_vertices(sh.skelmorph.tube_object.data), tref.vertices)
    lv, luv = loop_uv(sh.skelmorph.tube_object.data)  # a mix's UV map "rest" follows the mix
    uerr = maxdiff(luv, tref.uv[lv])
    check(err < 1e-6 and terr < 1e-5 and uerr < 1e-5 and not sh.skelmorph.error,
          "%s: mesh = blend_weighted(w = %.4g, %.4g, %.4g) (%.2g), tube = skelmorph.tube of it (%.2g), "
          "its UVs (%.2g)" % (what, 1 - w1 - w2, w1, w2, err, terr, uerr))
    return ref


shape_check(0.0, 0.0, "weights 0")
tg[0].weight, tg[1].weight = 0.3, 0.5  # a slider's change re-evaluates
ref = shape_check(0.3, 0.5, "sliders 0.3, 0.5")
lerp = 0.2 * sm.blend_weighted(keys, [1, 0, 0], samples=SAMPLES) + 0.3 * sm.blend_weighted(
    keys, [0, 1, 0], samples=SAMPLES) + 0.5 * sm.blend_weighted(keys, [0, 0, 1], samples=SAMPLES)
check(maxdiff(ref, lerp) > 1e-2, "the mix is not the vertex mix of the targets (%.2g apart)"
      % maxdiff(ref, lerp))
tg[0].weight, tg[1].weight = 1.5, -0.4
shape_check(1.5, -0.4, "extrapolating sliders 1.5, -0.4")
tg[1].weight = 0.5

# Keyed: weight 1 is 0 at frame 1 and 1.2 at frame 11; frame 6 takes the fcurve's value.
tg[0].weight = 0.0
ok1 = sh.keyframe_insert("skelmorph_shapes[0].weight", frame=1)
tg[0].weight = 1.2
ok2 = sh.keyframe_insert("skelmorph_shapes[0].weight", frame=11)
fc = sh.animation_data.action.fcurves.find("skelmorph_shapes[0].weight") if ok1 and ok2 else None
check(fc is not None and len(fc.keyframe_points) == 2, "weight 1 keyed at frames 1 and 11")
for f in (6, 11, 3):
    bscene.frame_set(f)
    v = fc.evaluate(f)
    check(abs(tg[0].weight - v) < 1e-6 and (f == 11 or 0.0 < v < 1.2),
          "frame %d: the slider has the fcurve's value %.6g" % (f, v))
    shape_check(v, 0.5, "frame %d (keyed)" % f)

# Refused: a weight giving every edge a negative length keeps the last shape and says why.
lens = [np.linalg.norm(np.diff(sm.blend_weighted(keys, np.eye(3)[i], samples=SAMPLES), axis=0), axis=1).sum()
        for i in range(3)]
v = tg[0].weight
lmix = lens[0] + v * (lens[1] - lens[0])
bad_w2 = -2 * lmix / (lens[2] - lens[0])
try:
    shape_ref(v, bad_w2)
    refused = False
except sm.InputError:
    refused = True
before = mesh_vertices(sh.data)
tbefore = mesh_vertices(sh.skelmorph.tube_object.data)
tg[1].weight = bad_w2
err = sh.skelmorph.error
check(refused and "edge" in err and maxdiff(mesh_vertices(sh.data), before) == 0
      and maxdiff(mesh_vertices(sh.skelmorph.tube_object.data), tbefore) == 0,
      "weight 2 = %.3g refused (as blend_weighted refuses it): the last shape kept, the panel says %r"
      % (bad_w2, err[:90]))
select(poly, poly, bez, nurbs)
counts = (len(bpy.data.objects), len(bpy.data.meshes))
expect_error(lambda: bpy.ops.skelmorph.blend_shapes(sides=5), ["edge"], "blend_shapes at a refused weight")
check(sh.skelmorph.sides == SIDES, "the refused update left the object's options (sides %d)" % sh.skelmorph.sides)
check(bpy.data.objects.get("k0_poly_shapes") == sh and maxdiff(mesh_vertices(sh.data), before) == 0,
      "the refused update keeps the object and its shape")
tg[1].weight = 0.5
shape_check(v, 0.5, "weight 2 back to 0.5: the error is gone")
# A slider at 3.4e38 or NaN (docs/reliability.md): refused by the add-on naming the target (the
# base's 1 - sum would lose the 1: the library saw weights summing to 0), the shape kept.
for bad_w, words in ((3.4e38, ["k2_nurbs", "out of range"]), (float("nan"), ["k2_nurbs", "not a number"])):
    before = mesh_vertices(sh.data)
    tg[1].weight = bad_w
    err = sh.skelmorph.error
    check(all(w in err for w in words) and maxdiff(mesh_vertices(sh.data), before) == 0,
          "slider at %g: the panel says %r, the shape kept" % (bad_w, err[:100]))
    select(poly, poly, bez, nurbs)
    expect_error(lambda: bpy.ops.skelmorph.blend_shapes(), words, "blend_shapes at a slider of %g" % bad_w)
tg[1].weight = 0.5
shape_check(v, 0.5, "weight 2 back to 0.5 again")

# Run again: the same objects, updated (weights and keyframes kept; options given are set).
r = bpy.ops.skelmorph.blend_shapes(sides=7)
fc = sh.animation_data.action.fcurves.find("skelmorph_shapes[0].weight")
check(r == {"FINISHED"} and counts == (len(bpy.data.objects), len(bpy.data.meshes))
      and len(sh.skelmorph_shapes) == 2 and sh.skelmorph_shapes[1].weight == 0.5 and fc is not None
      and sh.skelmorph.samples == SAMPLES and sh.skelmorph.sides == 7,
      "blend_shapes again updates k0_poly_shapes (no duplicate; weights, keys and options kept, sides 7)")
bscene.frame_set(8)
ref = shape_ref(fc.evaluate(8), 0.5)
tref = sm.tube(ref, radius, sides=7, caps="round", cap_rings=3)
check(maxdiff(mesh_vertices(sh.data), ref) < 1e-6
      and maxdiff(mesh_vertices(sh.skelmorph.tube_object.data), tref.vertices) < 1e-5,
      "after the update, frame 8 is still the keyed mix (tube of 7 sides)")

# Blend shapes of loops: the cyclic Bezier circle the base, the cyclic NURBS ring the target:
# the mix is a loop (closed, its tube without caps), = skelmorph.blend_weighted of the loops.
circle, ring = bpy.data.objects["m0_circle"], bpy.data.objects["m1_ring"]
select(circle, circle, ring)
r = bpy.ops.skelmorph.blend_shapes(samples=40, sides=8)
lsh = bpy.data.objects.get("m0_circle_shapes")
ok = r == {"FINISHED"} and lsh is not None and len(lsh.skelmorph_shapes) == 1
if ok:
    lsh.skelmorph_shapes[0].weight = 0.6
    lkeys = [np.array(lsh.skelmorph.keys[0]["points"].to_list()).reshape(-1, 3),
             np.array(lsh.skelmorph_shapes[0]["points"].to_list()).reshape(-1, 3)]
    ref = sm.blend_weighted(lkeys, [0.4, 0.6], samples=40)
    tube = mesh_vertices(lsh.skelmorph.tube_object.data)
    ok = (all(maxdiff(k[0], k[-1]) == 0 for k in lkeys) and maxdiff(ref[0], ref[-1]) == 0
          and is_loop_mesh(lsh.data, ref, 1e-6) and not lsh.skelmorph.error
          and len(tube) == 8 * (len(ref) - 1))
check(ok, "blend_shapes of cyclic curves: a loop = blend_weighted of the loops at 0.4, 0.6 (an edge "
          "loop of %d vertices and edges), its tube closed without caps" % (len(ref) - 1 if ok else -1))



from panel_probe import FakeLayout  # noqa: E402  tests/dcc/panel_probe.py

select(sh, sh)
shown = []
PT = bpy.types.SKELMORPH_PT_shapes
panel = type("P", (), {"layout": FakeLayout(shown), "find": staticmethod(PT.find),
                       "draw_object": staticmethod(PT.draw_object)})()
ok = bpy.types.SKELMORPH_PT_shapes.poll(bpy.context)
bpy.types.SKELMORPH_PT_shapes.draw(panel, bpy.context)
sliders = [(d.name, t) for d, n, t, sl in shown if n == "weight" and sl]
check(ok and sliders == [("k1_bezier", "k1_bezier"), ("k2_nurbs", "k2_nurbs")]
      and any(n == "method" for d, n, t, sl in shown) and not any(n == "rotation" for d, n, t, sl in shown),
      "the Blend shapes panel shows a slider per target %s and the mix's options" % [t for _, t in sliders])

# Saved and opened again: still live and keyed.
bpy.ops.wm.save_as_mainfile(filepath=blend_file)
bpy.ops.wm.open_mainfile(filepath=blend_file)
bscene = bpy.context.scene
sh = bpy.data.objects["k0_poly_shapes"]
bscene.frame_set(9)
fc = sh.animation_data.action.fcurves.find("skelmorph_shapes[0].weight")
err = maxdiff(mesh_vertices(sh.data), shape_ref(fc.evaluate(9), 0.5))
check(err < 1e-6, "after saving and opening the .blend: frame 9 = the keyed mix (%.2g)" % err)

# A first key that closes (a loop) and a second that does not: the skeleton is open, so the
# live tube is open and capped at every frame, the loop key's too, as the scene's tube (the
# builder told the skeleton's closure, live.skeleton_closed), and its UV map "rest" is that
# open tube's (a closed one has fewer vertices: its UVs fitted no frame's mesh).
for o in bpy.context.selected_objects:
    o.select_set(False)
ring = curves.add_curve(bscene.collection, "zz_a_ring", "POLY",
                        [(np.cos(a), np.sin(a), 0.1 * np.sin(2 * a)) for a in np.linspace(0, 2 * np.pi, 17)[:-1]])
ring.data.splines[0].use_cyclic_u = True
arc = curves.add_curve(bscene.collection, "zz_b_arc", "POLY",
                       [(0.2 * i, 0.3 * np.sin(0.4 * i), 0.05 * i) for i in range(16)])
ring.select_set(True)
arc.select_set(True)
bscene.frame_set(1)
r = bpy.ops.skelmorph.blend_selected(frames="1, 12", name="zz_ringblend", samples=24, sides=6, caps="flat")
ro = bpy.data.objects.get("zz_ringblend")
made = r == {"FINISHED"} and ro is not None and ro.skelmorph.tube_object is not None
check(made, "blend_selected of a loop key (frame 1) and an open one (frame 12)")
if made:
    rfull = live.scene_of(sm, ro.skelmorph.skeleton, ro.skelmorph, live.live_keys(ro), 24, "check")[0]
    tname = ro.skelmorph.skeleton + "_tube"
    rest = rfull.frame(1).tubes[tname]
    for f in (1, 6, 1):
        bscene.frame_set(f)
        ref, tm = rfull.frame(f).tubes[tname], ro.skelmorph.tube_object.data
        same = len(tm.vertices) == len(ref.vertices)
        lv, luv = loop_uv(tm) if same else (None, None)
        check(same and not ro.skelmorph.error and maxdiff(mesh_vertices(tm), ref.vertices) < 1e-6
              and maxdiff(luv, rest.uv[lv]) < 1e-6,
              "a loop key and an open one, frame %d: the live tube is the scene's open tube (%d vertices, "
              "the scene's %d), UVs the first key's open tube's, error %r"
              % (f, len(tm.vertices), len(ref.vertices), ro.skelmorph.error))

# Disabled: the handler and the properties go; enabled again, one handler.
addon_utils.disable("skelmorph_blender", default_set=True)
gone = all(getattr(h, "__module__", "").split(".")[0] != "skelmorph_blender"
           for h in bpy.app.handlers.frame_change_post) and not hasattr(bpy.types.Object, "skelmorph")
addon_utils.enable("skelmorph_blender", default_set=True, handle_error=None)
ours = [h for h in bpy.app.handlers.frame_change_post
        if getattr(h, "__module__", "").split(".")[0] == "skelmorph_blender"]
# one handler for the live objects and the meshes following them (handlers.py)
check(gone and len(ours) == 1, "disable removes the frame handler and properties; enable adds "
      "one handler for the live objects and the deformed meshes")

print("addon check: %d failure(s), %.1f s" % (len(failures), time.time() - started))
sys.exit(1 if failures else 0)
