# A live blend (docs/dcc.md): curve objects are the keys of a skeleton, the result a live
# edge mesh (and its tube) that the skelmorph module re-evaluates on every frame change, in
# memory. Its options are those of a scene's [[skeleton]] and [[tube]]; its curve is
# evaluated as a scene made from them without the [[tube]] (skelmorph.Scene.from_toml(...)
# .frame(f)), and its tube built from that frame's curve and frames by a skelmorph.TubeBuilder
# the object keeps (the scene's tube of the same options, to the rounding of the frames'
# matrices: docs/performance.md "Live in Blender"), so "Bake" writes that very scene with
# its tube; a key's edit replaces that key's points in it (Scene.with_key_points, the same
# scene bit for bit without its text). The operators are in operators.py, the frame handler
# in handlers.py.
import os

import bpy
import numpy as np

from . import convolution, curves, mesh_data, module, state
from .module import AddonError
from .scene_text import SKELETON_KEYS, TUBE_KEYS, bake_range, key_file, scene_toml, tube_options


def fps_of(bscene):
    return bscene.render.fps / bscene.render.fps_base


def frame_of(bscene):
    """The scene's frame with its sub-frame (frame_set(12, subframe=0.5): 12.5), as motion
    blur and sub-frame simulation step it: live objects move between whole frames too."""
    return bscene.frame_current + bscene.frame_subframe


def key_points(obj, k):
    """A live object's key k (an item of its keys): its stored points, (n, 3) float64."""
    return curves.stored_points(k, "%s: key at frame %d" % (obj.name, k.frame), "Re-read keys")


def live_keys(obj):
    """[(frame, points)] of a live object's keys, sorted by frame."""
    s = obj.skelmorph
    keys = [(k.frame, key_points(obj, k)) for k in s.keys]
    if not keys:
        raise AddonError("%s has no keys" % obj.name)
    keys.sort(key=lambda fk: fk[0])
    for a, b in zip(keys, keys[1:]):
        if a[0] == b[0]:
            raise AddonError("%s: two keys at frame %d" % (obj.name, a[0]))
    return keys


def signature(s):
    """What a live object's scene is made of, but its keys' points (counted by versions): the
    skeleton's options (the tube's are its TubeBuilder's: tube_builder)."""
    return (tuple(getattr(s, o) for o in SKELETON_KEYS), tuple((k.frame, k.get("version", 0)) for k in s.keys),
            s.keys_version, s.skeleton)


class CurveOnly:
    """A live object's options without the tube: the scene of its curve alone (the live
    tube is built by its TubeBuilder, not by the scene)."""

    def __init__(self, s):
        self._s = s

    def __getattr__(self, name):
        return False if name == "use_tube" else getattr(self._s, name)


def live_scene(obj, fps):
    """(skelmorph.Scene, skeleton name, first, last) of a live object, cached: when only keys'
    points changed since (their versions), the cached scene with those keys' points replaced
    (Scene.with_key_points: no scene text, only the skeleton prepared again), else made
    from its scene text."""
    s = obj.skelmorph
    sig = (signature(s), fps)
    hit = state.scenes.get(obj.name)
    if hit is not None and hit[0] == sig:
        return hit[1]
    edited = changed_keys(hit[0], sig) if hit is not None else None
    if edited:
        value = with_points(obj, hit[1], edited)
        state.counts["scenes_edited"] += 1
    else:
        value = scene_of(module.get(), s.skeleton, CurveOnly(s), live_keys(obj), fps, obj.name)
        state.counts["scenes_built"] += 1
    state.scenes[obj.name] = (sig, value)
    return value


def changed_keys(old, new):
    """The positions (in s.keys) of the keys whose points alone changed from the signature
    `old` to `new` (live_scene's), or None when anything else did (options, frames, keys
    added or removed, the fps)."""
    (o_opts, o_keys, *o_rest), o_fps = old
    (n_opts, n_keys, *n_rest), n_fps = new
    if (o_opts, o_rest, o_fps) != (n_opts, n_rest, n_fps) or [f for f, _ in o_keys] != [f for f, _ in n_keys]:
        return None
    return [i for i, (a, b) in enumerate(zip(o_keys, n_keys)) if a[1] != b[1]] or None


def with_points(obj, value, changed):
    """scene_of's `value` with the keys at positions `changed` of obj's keys given their
    stored points (their place in the scene: their rank by frame)."""
    sm = module.get()
    scene, name, first, last = value
    keys = obj.skelmorph.keys
    frames = sorted(k.frame for k in keys)
    for i in changed:
        try:
            scene = scene.with_key_points(name, frames.index(keys[i].frame), key_points(obj, keys[i]))
        except sm.InputError as e:
            raise AddonError(str(e))
    return scene, name, first, last


def scene_of(sm, name, s, keys, fps, what):
    """(skelmorph.Scene, skeleton name, first, last) of a skeleton `name` with keys
    [(frame, points)] sorted by frame and the options of `s`; the scene's rules (frames,
    names, options) refuse what it cannot be, with `what` in the message."""
    first, last = keys[0][0], keys[-1][0]
    if first == last:
        last = first + 1
    text = scene_toml(name, s, keys, fps, first, last)
    try:
        scene = sm.Scene.from_toml(text, name="<%s>" % what)
    except sm.InputError as e:
        raise AddonError(str(e))
    return scene, name, first, last


def scene_frame(value, frame, what=""):
    """scene_of's scene at a frame (held outside its keys): (skelmorph.Frame, skeleton name).
    A refusal is an AddonError, its message prefixed by `what` when given."""
    sm = module.get()
    scene, name, first, last = value
    f = min(max(frame, first), last)  # whole or fractional (Scene.frame takes both)
    try:
        return scene.frame(f), name
    except (sm.InputError, sm.OutputError) as e:
        raise AddonError("%s: %s" % (what, e) if what else str(e))


def evaluate_scene(value, frame):
    """scene_of's scene at a frame (held outside its keys): (points, tube Mesh or None)."""
    fr, name = scene_frame(value, frame)
    return fr.curves[name], fr.tubes.get(name + "_tube")


def skeleton_closed(obj, value):
    """Whether the live object's skeleton is a loop: every key closed (scene::withKeyPoints'
    rule), for its scene `value` (live_scene's, cached with it). Its tube is a loop then, and
    open (capped) otherwise, even at the frame of a key that closes, as the scene's tube."""
    hit = state.closed.get(obj.name)
    if hit is not None and hit[0] is value:
        return hit[1]
    sm = module.get()
    closed = all(sm.is_closed(p) for _, p in live_keys(obj))
    state.closed[obj.name] = (value, closed)
    return closed


def tube_builder(obj, mix=False, closed=None):
    """The live (or blend-shapes: `mix`) object's skelmorph.TubeBuilder of its tube options
    (kept while they stay: its buffers and faces are reused frame after frame), with its rest
    UVs when made; `closed`: the skeleton's (skeleton_closed; None: each curve's own). With
    UV map "none" and Blender's normals it writes positions and faces alone (positions_only:
    the mesh takes neither its normals nor its UVs)."""
    s = obj.skelmorph
    positions_only = getattr(s, "uv_map", "rest") == "none" and s.normals != "module"
    sig = tuple(getattr(s, o) for o in TUBE_KEYS) + (positions_only, mix, closed)
    hit = state.builders.get(obj.name)
    if hit is not None and hit[0] == sig:
        return hit[1]
    sm = module.get()
    try:  # Bake's [[tube]] options, the same rule
        b = sm.TubeBuilder(positions_only=positions_only, closed=closed, **tube_options(s, mix))
    except (sm.InputError, ValueError) as e:
        raise AddonError("%s: tube: %s" % (obj.name, e))
    state.builders[obj.name] = (sig, {"builder": b})
    return state.builders[obj.name][1]


def rest_uvs(kept, b, value, name):
    """The UVs of the tube at the first key (UV map "rest") of the scene `value` into
    kept["rest"], built again only when that curve or its frames changed (an edit of another
    key leaves them), and kept as the same array when the build gives the same values (so
    that the mesh's UV map is not written again). Returns whether the build wrote faces."""
    first = scene_frame(value, value[2])[0]
    curve, frames = first.curves[name], first.curve_frames[name]
    had = kept.get("rest_curve")
    if had is not None and np.array_equal(had[0], curve) and np.array_equal(had[1], frames):
        kept["rest_of"] = value
        return False
    faces = b.build(curve, frames=frames)
    if not (isinstance(kept.get("rest"), np.ndarray) and np.array_equal(kept["rest"], b.uv)):
        kept["rest"] = b.uv.copy()
    kept["rest_curve"], kept["rest_of"] = (curve, frames), value  # once built: a failure retries
    return faces


def build_tube(obj, value, fr, name):
    """The live tube at the frame `fr` of `value` (live_scene's): the kept builder built
    from the frame's curve and its own frames. Returns (builder, faces changed, uv): per
    s.uv_map, (UVs, changed, what they are) for mesh_data.set_tube, or None for no UV map."""
    sm = module.get()
    kept = tube_builder(obj, closed=skeleton_closed(obj, value))
    b = kept["builder"]
    mode = getattr(obj.skelmorph, "uv_map", "rest")
    faces = False
    try:
        if mode == "rest" and kept.get("rest_of") is not value:
            faces = rest_uvs(kept, b, value, name)
        faces = b.build(fr.curves[name], frames=fr.curve_frames[name]) or faces
    except (sm.InputError, sm.OutputError, ValueError) as e:
        raise AddonError("%s: tube: %s" % (obj.name, e))
    if mode == "none":
        return b, faces, None
    if mode == "rest":
        return b, faces, (kept["rest"], False, kept["rest"])
    # a build that was not written (evaluate's) leaves the mesh's UVs behind the builder's
    return b, faces, (b.uv, b.uv_changed or kept.pop("unwritten", False), b)


def evaluate(obj, frame, fps=24.0):
    """The live object's (points (n, 3) float64, tube skelmorph.TubeBuilder or None) at a
    frame (held outside its keys); the meshes are not written."""
    pts, tube = evaluate_frame(obj, frame, fps)[:2]
    if tube is not None:
        state.builders[obj.name][1]["unwritten"] = True
    return pts, tube


def evaluate_frame(obj, frame, fps=24.0):
    """(points, tube builder or None, faces changed, uv: build_tube's) at a frame."""
    value = live_scene(obj, fps)
    fr, name = scene_frame(value, frame)
    pts = fr.curves[name]
    if not obj.skelmorph.use_tube:
        return pts, None, False, None
    return (pts,) + build_tube(obj, value, fr, name)


def write(obj, pts, tube, faces=False, uv=False):
    """A live (or blend-shapes) object's meshes: its curve, and its tube when it has one (a
    skelmorph.Mesh, or a TubeBuilder after its build: mesh_data.set_tube)."""
    s = obj.skelmorph
    closed = mesh_data.set_curve(obj.data, pts)
    if uv is False and getattr(s, "uv_map", "") == "none":  # a mix's tube: no UV map either
        uv = None
    t = s.tube_object
    if tube is not None and t is not None and t.type == "MESH":
        mesh_data.set_tube(t.data, tube, s, closed, faces, uv)


def refresh(obj, scene):
    """Re-evaluates a live blend at the scene's frame (handlers.refresh keeps a failure)."""
    pts, *tube = evaluate_frame(obj, frame_of(scene), fps_of(scene))
    write(obj, pts, *tube)
    convolution.refresh(obj, pts)  # the convolution preview, when on (convolution.py)


def owner_of(context):
    """The active object, or the live object whose tube it is."""
    obj = context.active_object
    owner = obj.get("skelmorph_live") if obj is not None else None
    if isinstance(owner, str) and owner in bpy.data.objects:
        obj = bpy.data.objects[owner]
    return obj if obj is not None and obj.type == "MESH" else None


def active_live(context):
    obj = owner_of(context)
    return obj if obj is not None and obj.skelmorph.is_live else None


def write_keys(d, name, keys):
    """Writes the keys as DIR/keys/NAME.keyI.xyz (skelmorph.write_curve); their relative paths."""
    sm = module.get()
    os.makedirs(os.path.join(d, "keys"), exist_ok=True)
    rel = []
    for i, (frame, pts) in enumerate(keys):
        rel.append(key_file(name, i))
        sm.write_curve(os.path.join(d, rel[-1]), pts)
    return rel


def run_baked(sm, path, out):
    try:
        sm.Scene.load(path).run(out)
    except (sm.InputError, sm.OutputError, OSError) as e:
        raise AddonError(str(e))
    except KeyboardInterrupt:
        raise AddonError("bake interrupted")


def bake_folder(directory):
    if not directory:
        raise AddonError("bake: no folder given")
    return os.path.abspath(bpy.path.abspath(directory))


def bake(context, obj, directory):
    """Writes DIR/NAME.toml, DIR/keys/NAME.K.xyz and runs it into DIR/out over the key
    frames and the scene's frame range. Returns (scene path, output folder)."""
    sm = module.get()
    d = bake_folder(directory)
    s = obj.skelmorph
    keys = live_keys(obj)
    bscene = context.scene
    first, last = bake_range(keys, bscene.frame_start, bscene.frame_end)
    name = s.skeleton
    try:
        rel = write_keys(d, name, keys)
        path = os.path.join(d, name + ".toml")
        with open(path, "w", encoding="utf-8") as f:
            f.write(scene_toml(name, s, keys, fps_of(bscene), first, last, key_files=rel)
                    + convolution.scene_table(obj, name))
    except (OSError, sm.OutputError) as e:
        raise AddonError("bake: %s" % e)
    out = os.path.join(d, "out")
    run_baked(sm, path, out)
    return path, out
