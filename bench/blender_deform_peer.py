# skelmorph's axial deformation against Blender's Curve modifier, in one headless Blender run
# (make bench-blender-deform; docs/deform.md "Against Blender's Curve modifier"):
#   PYTHONPATH=build/python blender -b --factory-startup --python bench/blender_deform_peer.py
# 1. the snake (scripts/make_snake_mesh.py) on fig5's in-betweens: edge stretch, jump of
#    stretch along the body, flipped faces, for both (the same figures tests/dcc asserts);
# 2. a 1e6-vertex tube on the in-between of frame 24: AxialBinding.deform (the C++ call into
#    a new array) and deform + writing the mesh + depsgraph update, against the depsgraph
#    evaluation of the Curve modifier on the same mesh and curve (medians).
# A 1e5-vertex mesh following a live blend in the add-on: bench/blender_live_deform.py.
import os
import statistics
import sys
import time

import bpy
import numpy as np

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.join(ROOT, "tests", "dcc"))
sys.path.insert(0, os.path.join(ROOT, "blender"))
import snake  # noqa: E402  tests/dcc/snake.py
import skelmorph  # noqa: E402  (PYTHONPATH=build/python)

REPEATS = int(os.environ.get("REPEATS", "9"))


def median_time(call, repeats=REPEATS):
    call()  # warm
    ts = []
    for _ in range(repeats):
        t = time.perf_counter()
        call()
        ts.append(time.perf_counter() - t)
    return statistics.median(ts)


def fresh():
    bpy.ops.wm.read_homefile(use_empty=True)
    return bpy.context.scene.collection


keys = snake.fig5_keys(skelmorph)
pair = skelmorph.Blender(keys[0][1], keys[1][1], samples=40)
rest, rest_frames = pair.evaluate(0.0, return_frames=True)

# 1. The snake, side by side.
col = fresh()
pos, uvs, faces, normals = snake.snake_geometry()
base = snake.mesh_object(col, "snake", pos, faces)
b = skelmorph.AxialBinding(pos, rest, rest_frames=rest_frames)
print("the snake (%d vertices, %d faces) on fig5's in-betweens (frames of 1-48)" % (len(pos), len(faces)))
print("%-6s %-16s %8s %12s %8s %8s" % ("frame", "deformer", "stretch", "compression", "jump", "flipped"))
for f in (12, 24, 36, 48):
    pts, frames = pair.evaluate((f - 1) / 47, return_frames=True)
    for who, moved in (("skelmorph", b.deform(pts, frames=frames)),
                       ("Curve modifier", snake.curve_modifier_result(col, base, pts, f))):
        m = snake.measures(base, pos, rest, moved, pts)
        print("%-6d %-16s %8.4f %12.4f %8.4f %8d" % (f, who, m["stretch"], m["compression"], m["jump"], m["flipped"]))

# 2. 1e6 vertices: per frame.
col = fresh()
big, quads = snake.tube_grid(1000, 1000)
pts, frames = pair.evaluate(23 / 47, return_frames=True)
pts2, frames2 = pair.evaluate(24 / 47, return_frames=True)
t = time.perf_counter()
bb = skelmorph.AxialBinding(big, rest, rest_frames=rest_frames)
bind_s = time.perf_counter() - t
ours = median_time(lambda: bb.deform(pts, frames=frames))
floor = median_time(lambda: np.copy(big))  # reading and writing the V x 3 doubles once
mine = snake.mesh_object_fast(col, "mine", big, quads)
flip = [0]


def ours_full():
    flip[0] ^= 1
    p, fr = (pts, frames) if flip[0] else (pts2, frames2)
    mine.data.vertices.foreach_set("co", bb.deform(p, frames=fr).astype(np.float32).ravel())
    mine.data.update()
    bpy.context.view_layer.update()


full = median_time(ours_full)
bpy.data.objects.remove(mine)
cobj = snake.poly_curve(col, "inbetween", pts)
peer = snake.curve_modifier_copy(col, "peer", snake.mesh_object_fast(col, "src", big, quads), cobj)
bpy.data.objects.remove(bpy.data.objects["src"])


def theirs_eval():
    flip[0] ^= 1
    snake.set_poly(cobj, pts if flip[0] else pts2)
    bpy.context.view_layer.update()


theirs = median_time(theirs_eval)
# the same update with the modifier off: what the depsgraph costs without it
peer.modifiers[0].show_viewport = False
idle = median_time(theirs_eval)
peer.modifiers[0].show_viewport = True
print()
print("a %d-vertex tube on the in-between of frame 24 (40 points), median of %d" % (len(big), REPEATS))
print("  bind (once)                                        %8.1f ms" % (1e3 * bind_s))
print("  skelmorph AxialBinding.deform                      %8.1f ms" % (1e3 * ours))
print("  copy of the V x 3 doubles (memory floor)           %8.1f ms   deform / floor %.1f" % (1e3 * floor, ours / floor))
print("  skelmorph deform + foreach_set + depsgraph update  %8.1f ms" % (1e3 * full))
print("  Curve modifier, depsgraph update                   %8.1f ms   (%.1f ms with it off)" % (1e3 * theirs, 1e3 * idle))
print("  Curve modifier / skelmorph deform                  %8.1fx" % (theirs / ours))
print("  Curve modifier / skelmorph deform in Blender       %8.1fx" % (theirs / full))
