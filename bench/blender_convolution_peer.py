# The add-on's live convolution preview against Blender's metaballs, in one headless Blender
# run (make bench-blender-live; docs/performance.md "Live convolution preview"):
#   PYTHONPATH=build/python blender -b --factory-startup --python bench/blender_convolution_peer.py
# The demo's curves (scenes/fig5.toml: its two keys, 40 points, as poly curves) blended live
# by blend_selected with the demo's tube (radius 0.12, 16 sides, round caps) and the
# convolution preview (radius 0.2) at VOXEL; `scene.frame_set(f)` over frames 2-47 (46
# changes), the median per frame change, with the preview on and off. The peer: one metaball
# object whose ball elements lie along the same in-between curve, every radius / 2 of arc
# length (they blend into a tube), their radius R_e chosen so that the surface's radius is
# the convolution's (a straight chain of such balls measured: Blender's field reaches R_e,
# its threshold 0.6 sets the surface inside it), resolution and
# render_resolution = VOXEL; each step places the elements on that frame's in-between (as
# many as its length needs) and updates the depsgraph: the median of the whole step and of
# the depsgraph's evaluation alone (view_layer.update()). VOXEL (default the preview's
# default, 0.06) from the environment; the add-on from ADDON (a parent folder; default this
# checkout's blender/).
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
import skelmorph_blender.convolution as convolution  # noqa: E402
import skelmorph_blender.live as live  # noqa: E402

RADIUS = 0.2  # the demo's [[convolution]] radius
VOXEL = float(os.environ.get("VOXEL", "0.06"))
FRAMES = list(range(2, 48))  # 46 frame changes
FPS = 24.0


median_of = snake.median_of


def along(pts, spacing):
    """Points every `spacing` of arc length along a polyline, both ends included."""
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
    u = np.linspace(0.0, s[-1], max(2, int(np.ceil(s[-1] / spacing)) + 1))
    return np.stack([np.interp(u, s, pts[:, k]) for k in range(3)], axis=1)


def place(mb, pts, radius):
    """The metaball's elements: one ball of `radius` at each point (added or removed to the count)."""
    el = mb.elements
    while len(el) > len(pts):
        el.remove(el[-1])
    while len(el) < len(pts):
        e = el.new(type="BALL")
        e.radius = radius
    el.foreach_set("co", np.asarray(pts, dtype=np.float32).ravel())
    mb.update_tag()


def metaball_mesh(obj):
    """(vertices (V, 3), face count) of a metaball object as the depsgraph evaluates it."""
    ev = obj.evaluated_get(bpy.context.evaluated_depsgraph_get())
    me = ev.to_mesh()
    co = np.empty(3 * len(me.vertices), dtype=np.float32)
    me.vertices.foreach_get("co", co)
    nf = len(me.polygons)
    ev.to_mesh_clear()
    return co.reshape(-1, 3).astype(np.float64), nf


def metaball(name, resolution):
    mb = bpy.data.metaballs.new(name)
    mb.resolution = mb.render_resolution = resolution
    mb.update_method = "UPDATE_ALWAYS"
    obj = bpy.data.objects.new(name, mb)
    bpy.context.scene.collection.objects.link(obj)
    return obj


def chain_radius(re, spacing, resolution):
    """(median, min, max) distance from the axis of the middle of a straight chain of balls
    of radius `re`, `spacing` apart, at `resolution`."""
    obj = metaball("calibrate", resolution)
    n = int(round(40 * re / spacing))
    line = np.stack([np.arange(n) * spacing, np.zeros(n), np.zeros(n)], axis=1)
    place(obj.data, line, re)
    bpy.context.view_layer.update()
    v, _ = metaball_mesh(obj)
    bpy.data.objects.remove(obj)
    mid = line[n // 2, 0]
    d = np.hypot(*v[np.abs(v[:, 0] - mid) < 5 * re][:, 1:].T)
    return float(np.median(d)), float(d.min()), float(d.max())


def element_radius(radius, spacing, resolution):
    """R_e such that a straight chain of balls `spacing` apart has a surface of `radius`
    (Blender's field reaches R_e; its threshold sets the surface inside): measured, a few
    fixed-point steps (the surface's share of R_e depends a little on spacing / R_e).
    Returns (R_e, the chain's (median, min, max) radius)."""
    re = radius / 0.7
    for _ in range(4):
        r = chain_radius(re, spacing, resolution)
        re *= radius / r[0]
    return re, chain_radius(re, spacing, resolution)


skelmorph_blender.register()
r, blend, curves = snake.fig5_live_blend(skelmorph, "key", sides=16, caps="round")
sc = bpy.context.scene
assert r == {"FINISHED"} and not blend.skelmorph.error, blend.skelmorph.error
c = blend.skelmorph_convolution
c.radius, c.preview_voxel = RADIUS, VOXEL
c.preview = True
assert not blend.skelmorph.error, blend.skelmorph.error
step = lambda f: sc.frame_set(f)  # noqa: E731
on = median_of(step, FRAMES)
assert not blend.skelmorph.error, blend.skelmorph.error
inbetween = {f: live.evaluate(blend, f, FPS)[0] for f in FRAMES}
meshes = {f: skelmorph.convolve(inbetween[f], RADIUS, VOXEL) for f in FRAMES}
ours_v = [len(meshes[f].vertices) for f in FRAMES]
module = median_of(lambda f: skelmorph.convolve(inbetween[f], RADIUS, VOXEL), FRAMES)
written = median_of(lambda f: convolution.write(c.object.data, meshes[f]), FRAMES)
c.preview = False
off = median_of(step, FRAMES)
for o in [blend, blend.skelmorph.tube_object] + curves:  # the peer's steps change no frame
    o.hide_viewport = True

spacing = RADIUS / 2.0
re, chain = element_radius(RADIUS, spacing, VOXEL)
peer = metaball("metaballs", VOXEL)


def peer_place(f):
    place(peer.data, along(inbetween[f], spacing), re)


def peer_step(f):
    peer_place(f)
    bpy.context.view_layer.update()


def peer_eval(f):
    peer_place(f)
    t = time.perf_counter()
    bpy.context.view_layer.update()
    return time.perf_counter() - t


theirs = median_of(peer_step, FRAMES)
peer_eval(FRAMES[-1])
theirs_eval = statistics.median(peer_eval(f) for f in FRAMES)
counts, theirs_v = [], []
for f in (FRAMES[0], FRAMES[len(FRAMES) // 2], FRAMES[-1]):
    peer_step(f)
    v, _ = metaball_mesh(peer)
    counts.append(len(peer.data.elements))
    theirs_v.append(len(v))


def ms(x):
    return "%.1f" % (1e3 * x)


print("live convolution preview, the demo's curves (fig5: 40 points, radius %g), voxel %g, "
      "median of %d frame changes" % (RADIUS, VOXEL, len(FRAMES)))
print("| per frame change (ms) | median | frames a second |")
print("|---|---|---|")
print("| live blend + tube + convolution preview (`frame_set`) | %s | %.0f |" % (ms(on), 1.0 / on))
print("| live blend + tube, preview off (`frame_set`) | %s | %.0f |" % (ms(off), 1.0 / off))
print("| of which `skelmorph.convolve` of the in-between (module) | %s | |" % ms(module))
print("| of which its mesh written (`convolution.write`: vertices, triangles, update) | %s | |"
      % ms(written))
print("| Blender metaballs along the same in-between: elements placed + depsgraph | %s | %.0f |"
      % (ms(theirs), 1.0 / theirs))
print("| of which the depsgraph's evaluation (`view_layer.update()`) | %s | |" % ms(theirs_eval))
print("preview mesh vertices %d-%d (median %d); metaballs: element radius %.4g, %.3g apart "
      "(a straight chain's radius %.3f, %.3f-%.3f), %d-%d elements, %d-%d vertices at frames "
      "%d, %d, %d" % (min(ours_v), max(ours_v), int(np.median(ours_v)), re, spacing, chain[0],
                      chain[1], chain[2], min(counts), max(counts), min(theirs_v), max(theirs_v),
                      FRAMES[0], FRAMES[len(FRAMES) // 2], FRAMES[-1]))
