# The live blend's convolution preview in headless Blender (run.sh runs it; docs/dcc.md,
# "Convolution preview"):
#   blender -b --factory-startup --python tests/dcc/convolution_check.py -- P OUT
# P: an install prefix (the add-on enabled from P/share/skelmorph/blender, the module found
# by the add-on); OUT: an empty folder for the bake. A live blend of the demo's keys
# (scenes/fig5.toml) with the preview on: its mesh exists, changes between frames, is
# skelmorph.convolve of the blend's in-between at that frame (whole and fractional) at the
# preview voxel (the same vertex count, positions and triangles), its box is the curve's box
# grown by the radius; a voxel over the preview's budget shows the error and keeps the last
# mesh; Bake writes the [[convolution]] at the bake voxel and its run's mesh is
# skelmorph.convolve at that voxel; the preview off removes the mesh and bakes none. Any
# failure exits 1.
import os
import sys

import addon_utils
import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import snake  # noqa: E402  tests/dcc/snake.py

args = sys.argv[sys.argv.index("--") + 1:]
prefix, out = args[0], args[1]
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def vertices(me):
    co = np.empty(3 * len(me.vertices), dtype=np.float32)
    me.vertices.foreach_get("co", co)
    return co.reshape(-1, 3).astype(np.float64)


def loops(me):
    lv = np.empty(len(me.loops), dtype=np.int32)
    me.loops.foreach_get("vertex_index", lv)
    return lv


def same_mesh(me, mesh):
    """A Blender mesh is the module's triangle mesh: counts, positions (float32), faces."""
    v = vertices(me)
    return (len(v) == len(mesh.vertices) and len(me.polygons) == len(mesh.faces)
            and float(np.abs(v - mesh.vertices).max()) < 1e-5
            and np.array_equal(loops(me), mesh.faces.ravel()))


from panel_probe import FakeLayout  # noqa: E402  tests/dcc/panel_probe.py


bpy.context.preferences.filepaths.script_directory = os.path.join(prefix, "share", "skelmorph", "blender")
bpy.utils.refresh_script_paths()
addon_utils.enable("skelmorph_blender", default_set=True, handle_error=None)
import skelmorph_blender.convolution as convolution  # noqa: E402
import skelmorph_blender.live as live  # noqa: E402
import skelmorph_blender.module as addon_module  # noqa: E402
sm = addon_module.get()

r, blend, _ = snake.fig5_live_blend(sm, "k")
sc = bpy.context.scene
col = sc.collection
c = blend.skelmorph_convolution
check(r == {"FINISHED"} and not blend.skelmorph.error, "blend_selected of the demo's keys")
check(not c.preview and c.object is None, "the preview is off by default, no mesh")

R, VOX = 0.2, 0.06  # the defaults (float32 in Blender: the add-on uses them as typed)
c.radius, c.preview_voxel = R, VOX
c.preview = True  # the option's update makes the mesh at once
obj = c.object
check(obj is not None and obj.name == blend.name + "_convolution" and obj.name in col.objects
      and obj.get("skelmorph_live") == blend.name,
      "the preview on: a mesh object NAME_convolution beside the live blend, pointing at it")
shapes = {}
for f in (5, 20, 31, 12.5):
    sc.frame_set(int(f), subframe=f - int(f))
    pts = live.evaluate(blend, f, live.fps_of(sc))[0]
    mesh = sm.convolve(pts, R, VOX)
    check(not blend.skelmorph.error and same_mesh(obj.data, mesh),
          "frame %s: the preview is skelmorph.convolve of the in-between at the preview voxel "
          "(%d vertices, %d triangles)" % (f, len(mesh.vertices), len(mesh.faces)))
    v = vertices(obj.data)
    lo, hi = pts.min(axis=0) - R, pts.max(axis=0) + R
    grown = max(float(np.abs(v.min(axis=0) - lo).max()), float(np.abs(v.max(axis=0) - hi).max()))
    check(grown < 0.1 * R, "frame %s: its box is the curve's box grown by the radius (off by %.3f, "
          "radius %.3g)" % (f, grown, R))
    shapes[f] = v
check(all(len(shapes[a]) != len(shapes[b]) or np.abs(shapes[a] - shapes[b]).max() > 0.01
          for a, b in ((5, 20), (20, 31), (5, 31))), "the preview changes between frames")
lo_, hi_ = [live.evaluate(blend, f, live.fps_of(sc))[0] for f in (12, 13)]
mid = shapes[12.5].mean(axis=0)
check(np.all(np.minimum(lo_.mean(axis=0), hi_.mean(axis=0)) - 0.05 <= mid)
      and np.all(mid <= np.maximum(lo_.mean(axis=0), hi_.mean(axis=0)) + 0.05),
      "frame 12.5: the preview lies between frames 12 and 13")

shown = []
PT = bpy.types.SKELMORPH_PT_live
PT.draw(type("P", (), {"layout": FakeLayout(shown), "find": staticmethod(PT.find),
                       "draw_object": staticmethod(PT.draw_object)})(), bpy.context)
check([n for d, n, *_ in shown if d == c] == ["preview", "radius", "preview_voxel", "voxel"],
      "the live blend's panel shows the preview's settings")

# Saved and opened again: still previewed live.
blend_name = blend.name
bpy.ops.wm.save_as_mainfile(filepath=os.path.join(out, "preview.blend"))
bpy.ops.wm.open_mainfile(filepath=os.path.join(out, "preview.blend"))
sc = bpy.context.scene
blend = bpy.data.objects[blend_name]
c = blend.skelmorph_convolution
obj = c.object
sc.frame_set(27)
check(c.preview and obj is not None and not blend.skelmorph.error and same_mesh(
    obj.data, sm.convolve(live.evaluate(blend, 27, live.fps_of(sc))[0], R, VOX)),
      "saved and opened again: frame 27's preview is skelmorph.convolve of its in-between")
os.remove(os.path.join(out, "preview.blend"))

# A voxel over the preview's budget: refused at once, shown, the last mesh kept.
sc.frame_set(20)
before = vertices(obj.data)
c.preview_voxel = 0.002
e = blend.skelmorph.error
check("convolution preview" in e and "use a larger voxel" in e,
      "a voxel too small for the budget: the error is the live blend's (%r)" % e[:90])
sc.frame_set(21)
check("use a larger voxel" in blend.skelmorph.error and vertices(obj.data).shape == before.shape
      and np.array_equal(vertices(obj.data), before), "... and the mesh keeps its last good shape")
c.preview_voxel = VOX
check(not blend.skelmorph.error, "a good voxel again clears the error")

# Bake: the scene's [[convolution]] at the bake voxel, its run's mesh at that voxel.
c.voxel = 0.05
r = bpy.ops.skelmorph.bake(directory=out, import_result=False)
name = blend.skelmorph.skeleton
text = open(os.path.join(out, name + ".toml"), encoding="utf-8").read()
check(r == {"FINISHED"} and "[[convolution]]" in text and 'name = "%s_convolution"' % name in text
      and "voxel = 0.05\n" in text and "radius = %r\n" % float(R) in text,
      "Bake writes the [[convolution]] with the bake voxel and the radius")
baked = sm.Scene.load(os.path.join(out, name + ".toml"))
f = 20
path = os.path.join(out, "out", "%s_convolution.%04d.obj" % (name, f))
mesh = sm.convolve(baked.frame(f).curves[name], R, 0.05)
got = sm.read_mesh(path) if os.path.exists(path) else None
check(got is not None and len(got.vertices) == len(mesh.vertices)
      and float(np.abs(got.vertices - mesh.vertices).max()) < 1e-9,
      "the baked frame %d is skelmorph.convolve at the bake voxel (%d vertices)" % (f, len(mesh.vertices)))
check(len(mesh.vertices) > len(sm.convolve(baked.frame(f).curves[name], R, VOX).vertices),
      "... finer than the preview")

c.preview = False
check(c.object is None and blend.name + "_convolution" not in bpy.data.objects
      and convolution.scene_table(blend, name) == "", "the preview off: its mesh removed, no bake table")

print("convolution check: %d failure(s)" % len(failures))
sys.exit(1 if failures else 0)
