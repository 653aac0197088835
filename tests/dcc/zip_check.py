# The add-on installed from skelmorph_blender-VERSION.zip as a user installs it (Preferences >
# Add-ons > Install), in a fresh user profile (tests/dcc/run.sh runs it):
#   BLENDER_USER_CONFIG=T/config BLENDER_USER_SCRIPTS=T/scripts env -u PYTHONPATH \
#     blender -b --factory-startup --python-exit-code 1 --python tests/dcc/zip_check.py -- ZIP SCENE TMP
# ZIP: the zip (build/skelmorph_blender-VERSION.zip); SCENE: tests/dcc/scene.toml; TMP: a
# scratch folder. Installs and enables it, imports the scene and blends two curve objects
# (the module found inside the add-on's own folder, nothing set), then disables, removes,
# installs and enables it again and blends again. With --no-module after TMP: ZIP is a zip
# without the module, and the add-on must enable and refuse import_scene with a message naming
# where it looked (no traceback). Any failure exits 1.
import os
import sys
import time

import addon_utils
import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import curves  # noqa: E402  tests/dcc/curves.py

args = sys.argv[sys.argv.index("--") + 1:]
zip_path, scene_src, tmp = args[:3]
no_module = "--no-module" in args[3:]
ADDON = "skelmorph_blender"
failures = []
started = time.time()


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def real(p):
    return os.path.realpath(p)


def under(path, folder):
    return real(path).startswith(real(folder) + os.sep)


def read_v(path):
    with open(path) as f:
        return np.array([[float(x) for x in ln.split()[1:4]] for ln in f if ln.startswith("v ")])


def mesh_vertices(me):
    co = np.empty(3 * len(me.vertices), dtype=np.float32)
    me.vertices.foreach_get("co", co)
    return co.reshape(-1, 3).astype(np.float64)


def evaluated_vertices(obj, world=False):
    ev = obj.evaluated_get(bpy.context.evaluated_depsgraph_get())
    me = ev.to_mesh()
    co = mesh_vertices(me)
    ev.to_mesh_clear()
    if world:
        m = np.array(obj.matrix_world)
        co = co @ m[:3, :3].T + m[:3, 3]
    return co


def maxdiff(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return float(np.abs(a - b).max()) if a.shape == b.shape and a.size else float("inf")


def run_op(call):
    """An operator's result, or its error report (bpy.ops raises it as a RuntimeError)."""
    try:
        return call(), ""
    except RuntimeError as e:
        print("     report: %s" % str(e).strip()[:300])
        return {"ERROR"}, str(e)


# The profile is the temporary one run.sh made, empty, and nothing points at a module.
scripts = os.environ.get("BLENDER_USER_SCRIPTS", "")
addons_dir = os.path.join(scripts, "addons")
check(scripts and real(bpy.utils.user_resource("SCRIPTS")) == real(scripts)
      and not os.path.exists(os.path.join(addons_dir, ADDON)) and "PYTHONPATH" not in os.environ
      and "skelmorph" not in sys.modules,
      "a fresh user profile: scripts in %s, no PYTHONPATH, no skelmorph loaded" % scripts)


def install_enable(what):
    r, _ = run_op(lambda: bpy.ops.preferences.addon_install(filepath=zip_path))
    vendored = os.path.isfile(os.path.join(addons_dir, ADDON, "_vendor", "skelmorph", "__init__.py"))
    check(r == {"FINISHED"} and os.path.isfile(os.path.join(addons_dir, ADDON, "__init__.py"))
          and vendored != no_module,
          "%s: addon_install of %s into %s (module inside: %s)"
          % (what, os.path.basename(zip_path), addons_dir, vendored))
    r, _ = run_op(lambda: bpy.ops.preferences.addon_enable(module=ADDON))
    check(r == {"FINISHED"} and ADDON in bpy.context.preferences.addons
          and addon_utils.check(ADDON)[1] and hasattr(bpy.types.Object, "skelmorph"),
          "%s: addon_enable" % what)


def import_scene(what):
    """import_scene of the DCC scene: it runs the scene through the module; the tube at
    frames 4 and 12 equals the frame OBJ the run wrote."""
    bpy.ops.wm.read_homefile(use_empty=True)
    scene = os.path.join(tmp, "scene.toml")
    with open(scene_src) as f, open(scene, "w") as g:
        g.write(f.read())
    out = os.path.join(tmp, "z")
    r, _ = run_op(lambda: bpy.ops.skelmorph.import_scene(filepath=scene, out=out, contacts=False))
    objs = {o.get("skelmorph_id"): o for o in bpy.data.objects if o.get("skelmorph_id")}
    ok = r == {"FINISHED"} and "tube:spine_tube" in objs and "skeleton:spine" in objs
    errs = []
    for f in (4, 12) if ok else ():
        bpy.context.scene.frame_set(f)
        errs.append(maxdiff(evaluated_vertices(objs["tube:spine_tube"]),
                            read_v(os.path.join(out, "spine_tube.%04d.obj" % f))))
    check(ok and max(errs) < 1e-5, "%s: import_scene ran the scene, objects %s, tube frames 4 and 12 "
          "= the run's OBJ (max %.2g)" % (what, sorted(objs), max(errs) if errs else float("nan")))


def blend_selected(what):
    """blend_selected of a poly curve and a Bezier curve at frames 1 and 10: frame 5 is
    skelmorph.blend of the two curves as Blender evaluates them at t = 4/9."""
    bpy.ops.wm.read_homefile(use_empty=True)
    coll = bpy.context.scene.collection
    a = curves.add_curve(coll, "k0", "POLY", [(0.25 * i, 0.0, 0.02 * i * i) for i in range(13)])
    b = curves.add_curve(coll, "k1", "BEZIER",
                         [((0, 0, 0), (-0.4, 0, 0), (0.4, 0.6, 0)),
                          ((1.5, 1.0, 0.5), (1.0, 1.2, 0.3), (2.0, 0.8, 0.7)),
                          ((3.0, 0.0, 1.0), (2.7, -0.3, 0.9), (3.3, 0.3, 1.1))], rot=(0.3, 0, 0.5))
    keys = [evaluated_vertices(o, True) for o in (a, b)]
    for o in (a, b):
        o.select_set(True)
    bpy.context.view_layer.objects.active = a
    r, _ = run_op(lambda: bpy.ops.skelmorph.blend_selected(frames="1, 10", name="blend", samples=32,
                                                           sides=8, caps="flat", radius_start=0.1,
                                                           radius_end=0.05))
    obj = bpy.data.objects.get("blend")
    ok = r == {"FINISHED"} and obj is not None and obj.skelmorph.is_live
    err = terr = float("nan")
    if ok:
        bpy.context.scene.frame_set(5)
        sm = sys.modules["skelmorph"]
        ref = sm.blend(keys[0], keys[1], 4 / 9, samples=32)
        err = maxdiff(mesh_vertices(obj.data), ref)
        tube = obj.skelmorph.tube_object
        tref = sm.tube(ref, np.array([[0, 0.1], [1, 0.05]]), sides=8, caps="flat").vertices
        terr = maxdiff(mesh_vertices(tube.data), tref) if tube is not None else float("inf")
        ok = err < 1e-5 and terr < 1e-5
    check(ok, "%s: blend_selected of two curves: frame 5 = skelmorph.blend(t = 4/9) (%.2g), its tube "
          "= skelmorph.tube (%.2g)" % (what, err, terr))


def module_inside(what):
    from skelmorph_blender import module as loader
    try:
        sm = loader.get()
    except loader.AddonError as e:
        check(False, "%s: the module: %s" % (what, e))
        return
    vendor = os.path.join(addons_dir, ADDON, "_vendor")
    check(under(sm.__file__, vendor) and os.path.isfile(sm.__file__)
          and sm is sys.modules["skelmorph"]
          and not any(real(p) == real(vendor) for p in sys.path if p),
          "%s: the add-on loaded the module from its own folder: %s (sys.path left as it was)"
          % (what, sm.__file__))


if no_module:
    install_enable("zip without the module")
    bpy.ops.wm.read_homefile(use_empty=True)
    scene = os.path.join(tmp, "scene.toml")
    with open(scene_src) as f, open(scene, "w") as g:
        g.write(f.read())
    n = len(bpy.data.objects)
    r, msg = run_op(lambda: bpy.ops.skelmorph.import_scene(filepath=scene, out=os.path.join(tmp, "z")))
    check(r == {"ERROR"} and "skelmorph Python module is not found (or does not load)" in msg
          and "_vendor" in msg
          and "Traceback" not in msg and len(bpy.data.objects) == n,
          "zip without the module: import_scene refused, naming where the add-on looked, nothing made")
else:
    install_enable("first install")
    module_inside("first install")
    import_scene("first install")
    blend_selected("first install")

    r, _ = run_op(lambda: bpy.ops.preferences.addon_disable(module=ADDON))
    check(r == {"FINISHED"} and ADDON not in bpy.context.preferences.addons
          and not hasattr(bpy.types.Object, "skelmorph") and not hasattr(bpy.types, "SKELMORPH_PT_main"),
          "addon_disable: its properties and panel gone")
    # Blender's operator redraws the Preferences area it was clicked in: headless, give it
    # an area of the (background) window (it removes the files before it redraws).
    win = bpy.context.window_manager.windows[0]
    with bpy.context.temp_override(window=win, area=win.screen.areas[0]):
        r, _ = run_op(lambda: bpy.ops.preferences.addon_remove(module=ADDON))
    check(r == {"FINISHED"} and not os.path.exists(os.path.join(addons_dir, ADDON))
          and ADDON not in {m.__name__ for m in addon_utils.modules(refresh=True)},
          "addon_remove: %s gone from %s" % (ADDON, addons_dir))

    install_enable("installed again")
    module_inside("installed again")
    blend_selected("installed again")
    import_scene("installed again")

print("zip check: %d failure(s), %.1f s" % (len(failures), time.time() - started))
sys.exit(1 if failures else 0)
