# bpy.ops.skelmorph.blend_selected: selected curve objects become the keys of a skeleton;
# the result is a live edge mesh (and its tube) that the skelmorph module re-evaluates on
# every frame change, in memory (docs/dcc.md). The live object's options are those of a
# scene's [[skeleton]] and [[tube]]; it is evaluated as a scene made from them
# (skelmorph.Scene.from_toml(...).frame(f)), so "Bake" writes that very scene.
import os
import re

import bpy
import numpy as np
from bpy.app.handlers import persistent

from . import files, module, scene_import
from .module import AddonError

_suspend = False  # no re-evaluation while an operator fills in the settings
_cache = {}  # live object name -> (signature, skelmorph.Scene)


def _changed(self, context):
    if not _suspend and context is not None and context.scene is not None:
        refresh(self.id_data, context.scene)


def option_props(update=None):
    """The options of a scene's [[skeleton]] and [[tube]] (docs/scene-format.md), shared by
    blend_selected and the live object's settings."""
    u = {"update": update} if update else {}
    E, I, F, B = bpy.props.EnumProperty, bpy.props.IntProperty, bpy.props.FloatProperty, bpy.props.BoolProperty
    return {
        "method": E(name="Method", default="q", items=[
            ("q", "Q (slerp)", "Slerp of the frame progressions: linear angular velocity"),
            ("a", "A (angles)", "Lerp of the turning and binormal angles: curvature and torsion")], **u),
        "frame_type": E(name="Frame", default="rpaf", items=[
            ("rpaf", "RPAF", "Rotation-minimising adapted frame (rpaf)"),
            ("frenet", "Frenet", "Frenet frame")], **u),
        "roll": E(name="Roll", default="frenet", items=[
            ("frenet", "Frenet", "Each key starts with the Frenet frame at its first bend"),
            ("minimal", "Minimal", "Keys rolled to minimise the deformation")], **u),
        "interpolation": E(name="Interpolation", default="linear", items=[
            ("linear", "Linear", "The paper's pairwise blend between neighbouring keys"),
            ("smooth", "Smooth", "C1 in time across the keys")], **u),
        "twist_mode": E(name="Twist", default="separate", items=[
            ("separate", "Separate", "Twist apart, geometry unchanged"),
            ("global", "Global", "Twist blended with the frames")], **u),
        "samples": I(name="Samples", default=64, min=0, soft_max=1000,
                     description="Resample every key to this many points by arc length "
                                 "(0: keep the points; then every key needs the same count)", **u),
        "speed": F(name="Speed", default=1.0, min=1e-3, soft_max=10.0,
                   description="The paper's speed a: f(t) = a t / (a t + 1 - t); 1 uniform "
                               "(linear interpolation only)", **u),
        "self_intersection": E(name="Self-intersection", default="warn", items=[
            ("ignore", "Ignore", ""), ("warn", "Warn", ""), ("error", "Error", "Refuse the scene"),
            ("avoid", "Avoid", "Pick the options whose animation keeps clear")], **u),
        "use_tube": B(name="Tube", default=True, description="Sweep a tube along the blend", **u),
        "radius_start": F(name="Radius start", default=0.1, min=1e-6, soft_max=10.0,
                          subtype="DISTANCE", **u),
        "radius_end": F(name="Radius end", default=0.1, min=1e-6, soft_max=10.0,
                        subtype="DISTANCE", **u),
        "sides": I(name="Sides", default=16, min=3, soft_max=128, **u),
        "profile": E(name="Profile", default="circle", items=[
            ("circle", "Circle", ""), ("square", "Square", "")], **u),
        "rotation": F(name="Rotation", default=0.0, subtype="ANGLE", **u),
        "caps": E(name="Caps", default="flat", items=[
            ("none", "None", ""), ("flat", "Flat", ""), ("round", "Round", "")], **u),
        "cap_rings": I(name="Cap rings", default=8, min=1, soft_max=64, **u),
        "uv": E(name="UV", default="world", items=[
            ("world", "World", "Texture units in world units"),
            ("normalized", "Normalized", "u and v in [0, 1]")], **u),
        "limit_radius": B(name="Limit radius", default=False,
                          description="Shrink the radius where the tube would fold", **u),
    }


OPTIONS = list(option_props().keys())


class SKELMORPH_PG_key(bpy.types.PropertyGroup):
    # The key's points (world space, float64) are the ID property "points" (flat x y z).
    object: bpy.props.PointerProperty(name="Curve", type=bpy.types.Object,
                                      poll=lambda self, o: o.type == "CURVE")
    frame: bpy.props.IntProperty(name="Frame", update=_changed)


class SKELMORPH_PG_live(bpy.types.PropertyGroup):
    __annotations__ = {
        **option_props(_changed),
        "is_live": bpy.props.BoolProperty(default=False),
        # a blend-shapes object (shapes.py): keys[0] is its base, Object.skelmorph_shapes
        # its targets and weights
        "is_shapes": bpy.props.BoolProperty(default=False),
        "skeleton": bpy.props.StringProperty(name="Skeleton name"),
        "keys": bpy.props.CollectionProperty(type=SKELMORPH_PG_key),
        "keys_version": bpy.props.IntProperty(default=0),
        "tube_object": bpy.props.PointerProperty(type=bpy.types.Object),
        # how the live tube is shaded (not an option of the scene: Bake writes the module's)
        "normals": bpy.props.EnumProperty(name="Normals", default="blender", update=_changed, items=[
            ("blender", "Blender's", "Smooth shading by Blender's vertex normals of the faces: "
                                     "interactive (docs/performance.md, Live in Blender)"),
            ("module", "skelmorph's", "The module's normals as custom split normals (auto smooth): "
                                      "several times slower a frame in Blender 3.4")]),
        "error": bpy.props.StringProperty(),
    }


# --- keys from curve objects ------------------------------------------------------------

def _ordered_path(n, edges, name):
    """Vertex order of a mesh that is one chain or one loop (loops end on their start)."""
    adj = [[] for _ in range(n)]
    for a, b in edges:
        adj[a].append(b)
        adj[b].append(a)
    if any(len(a) > 2 for a in adj):
        raise AddonError("%s: its evaluated curve branches (a key is one spline)" % name)
    ends = [i for i in range(n) if len(adj[i]) == 1]
    if any(len(a) == 0 for a in adj) or len(ends) not in (0, 2):
        raise AddonError("%s: has several splines or loose points (a key is one spline)" % name)
    start = ends[0] if ends else 0
    order, prev, cur = [start], -1, start
    nxt = min(adj[start]) if adj[start] else -1
    while nxt != -1 and nxt != start:
        order.append(nxt)
        prev, cur = cur, nxt
        nxt = next((v for v in adj[cur] if v != prev), -1)
    if len(order) != n:
        raise AddonError("%s: has several splines (a key is one spline)" % name)
    if not ends:
        order.append(start)  # a cyclic spline: closed key (last point = first)
    return order


def curve_points(context, obj):
    """The curve as Blender shows it (evaluated depsgraph: resolution, modifiers, shape
    keys, animation), in world space: an (n, 3) float64 array. Bevel, extrusion and 2D
    fill are left out (the key is the centre line)."""
    if obj.type != "CURVE":
        raise AddonError("%s is a %s, not a curve object" % (obj.name, obj.type.lower()))
    data = obj.data
    src = obj
    tmp = None
    if data.bevel_depth > 0 or data.extrude > 0 or data.bevel_object is not None \
            or (data.dimensions == "2D" and data.fill_mode != "NONE"):
        tmp_data = data.copy()
        tmp_data.bevel_depth, tmp_data.extrude, tmp_data.bevel_object = 0.0, 0.0, None
        if tmp_data.dimensions == "2D":
            tmp_data.fill_mode = "NONE"
        tmp = obj.copy()
        tmp.data = tmp_data
        context.scene.collection.objects.link(tmp)
        src = tmp
    try:
        dg = context.evaluated_depsgraph_get()
        ev = src.evaluated_get(dg)
        me = ev.to_mesh()
        try:
            if me is None or len(me.vertices) < 2:
                raise AddonError("%s: its evaluated curve has fewer than 2 points" % obj.name)
            if len(me.polygons):
                raise AddonError("%s: evaluates to a surface (%d faces)" % (obj.name, len(me.polygons)))
            n = len(me.vertices)
            co = np.empty(3 * n, dtype=np.float32)
            me.vertices.foreach_get("co", co)
            ed = np.empty(2 * len(me.edges), dtype=np.int32)
            me.edges.foreach_get("vertices", ed)
            m = np.array(ev.matrix_world, dtype=np.float64)
        finally:
            ev.to_mesh_clear()
    finally:
        if tmp is not None:
            d = tmp.data
            bpy.data.objects.remove(tmp)
            bpy.data.curves.remove(d)
    order = _ordered_path(n, ed.reshape(-1, 2).tolist(), obj.name)
    local = co.reshape(-1, 3).astype(np.float64)[order]
    return local @ m[:3, :3].T + m[:3, 3]


# --- the scene a live object is --------------------------------------------------------

def safe_name(name):
    s = re.sub(r"[^A-Za-z0-9_-]", "_", name) or "blend"
    return s


def _num(x):
    return repr(float(x))


def _points_toml(p):
    return "[" + ", ".join("[%s, %s, %s]" % (_num(a), _num(b), _num(c)) for a, b, c in p) + "]"


def scene_toml(name, s, keys, fps, first, last, key_files=None):
    """The scene text of a skeleton `name` with keys [(frame, points)] and the options of
    `s` (an object with the OPTIONS attributes); with key_files [path], keys are files."""
    lines = ["# written by skelmorph's Blender add-on", "version = 1", "",
             "[timeline]", "fps = %s" % _num(fps), "frames = [%d, %d]" % (first, last), "",
             "[[skeleton]]", 'name = "%s"' % name]
    if s.samples:
        lines.append("samples = %d" % s.samples)
    lines += ['method = "%s"' % s.method, 'frame = "%s"' % s.frame_type, 'roll = "%s"' % s.roll,
              'interpolation = "%s"' % s.interpolation, 'twist_mode = "%s"' % s.twist_mode,
              'self_intersection = "%s"' % s.self_intersection]
    if abs(s.speed - 1.0) > 1e-12:
        lines.append("speed = %s" % _num(s.speed))
    for i, (frame, pts) in enumerate(keys):
        lines += ["  [[skeleton.key]]", "  frame = %d" % frame]
        lines.append('  file = "%s"' % key_files[i] if key_files else "  points = " + _points_toml(pts))
    if s.use_tube:
        r0, r1 = s.radius_start, s.radius_end
        radius = _num(r0) if r0 == r1 else "{ positions = [0, 1], values = [%s, %s] }" % (_num(r0), _num(r1))
        lines += ["", "[[tube]]", 'name = "%s_tube"' % name, 'skeleton = "%s"' % name,
                  "radius = " + radius, "sides = %d" % s.sides, 'profile = "%s"' % s.profile,
                  "rotation = %s" % _num(s.rotation), 'caps = "%s"' % s.caps,
                  "cap_rings = %d" % s.cap_rings, 'uv = "%s"' % s.uv,
                  "limit_radius = %s" % ("true" if s.limit_radius else "false")]
    return "\n".join(lines) + "\n"


def live_keys(obj):
    s = obj.skelmorph
    keys = []
    for k in s.keys:
        pts = k.get("points")
        if pts is None or len(pts) < 6:
            raise AddonError("%s: key at frame %d has no points (Re-read keys)" % (obj.name, k.frame))
        keys.append((k.frame, np.asarray(pts.to_list(), dtype=np.float64).reshape(-1, 3)))
    if not keys:
        raise AddonError("%s has no keys" % obj.name)
    keys.sort(key=lambda fk: fk[0])
    for a, b in zip(keys, keys[1:]):
        if a[0] == b[0]:
            raise AddonError("%s: two keys at frame %d" % (obj.name, a[0]))
    return keys


def live_scene(obj, fps):
    """(skelmorph.Scene, skeleton name, first, last) of a live object, cached."""
    sm = module.get()
    s = obj.skelmorph
    sig = (tuple(getattr(s, o) for o in OPTIONS), tuple((k.frame, k.get("version", 0)) for k in s.keys),
           s.keys_version, s.skeleton, fps)
    hit = _cache.get(obj.name)
    if hit is not None and hit[0] == sig:
        return hit[1]
    value = scene_of(sm, s.skeleton, s, live_keys(obj), fps, obj.name)
    _cache[obj.name] = (sig, value)
    return value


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


def evaluate(obj, frame, fps=24.0):
    """The live object's (points (n, 3) float64, tube skelmorph.Mesh or None) at a frame
    (held outside its keys)."""
    return evaluate_scene(live_scene(obj, fps), frame)


def scene_frame(value, frame, what=""):
    """scene_of's scene at a frame (held outside its keys): (skelmorph.Frame, skeleton name).
    A refusal is an AddonError, its message prefixed by `what` when given."""
    sm = module.get()
    scene, name, first, last = value
    f = min(max(int(frame), first), last)
    try:
        return scene.frame(f), name
    except (sm.InputError, sm.OutputError) as e:
        raise AddonError("%s: %s" % (what, e) if what else str(e))


def evaluate_scene(value, frame):
    """scene_of's scene at a frame (held outside its keys): (points, tube Mesh or None)."""
    fr, name = scene_frame(value, frame)
    return fr.curves[name], fr.tubes.get(name + "_tube")


# --- writing the results into meshes ----------------------------------------------------

def _set_curve(me, pts):
    """The edge mesh of a curve: a chain, or a loop (one vertex a point, an edge closing it)."""
    verts, edges = files.loop_edges(pts, module.get().is_closed(pts))
    if len(me.vertices) != len(verts) or len(me.edges) != len(edges) or len(me.polygons):
        me.clear_geometry()
        me.from_pydata(verts.tolist(), edges, [])
    else:
        me.vertices.foreach_set("co", verts.astype(np.float32).ravel())
    me.update()


_written = {}  # mesh name -> (topology key, the per-vertex UVs last written, loops, polygon count)


def _topology(mesh, s):
    """What fixes a tube's faces: its vertex and face counts and the options that shape them
    (sides, caps, cap rings, profile, normals), and a sample of the faces (a closed skeleton's
    tube has no caps); equal keys: the faces are the same, only positions (and normals) move."""
    f = mesh.faces
    step = max(1, len(f) // 61)
    return (len(mesh.vertices), len(f), s.sides, s.caps, s.cap_rings, s.profile, s.normals,
            f[::step].tobytes())


def _polygons(f):
    """The polygons of triangles f (F, 3): each aligned pair (a, b, c), (a, c, d) one quad
    a b c d (Blender splits a quad along 0-2: the same two triangles), the others as they are.
    (loops, loop_start, loop_total) int32; half the faces of a tube's sides for the depsgraph."""
    f = f.astype(np.int32)
    m = len(f) // 2 * 2
    a, b = f[0:m:2], f[1:m:2]
    quad = np.zeros(len(f), dtype=bool)
    quad[0:m:2] = (a[:, 0] == b[:, 0]) & (a[:, 2] == b[:, 1])
    drop = np.zeros(len(f), dtype=bool)
    drop[1:m:2] = quad[0:m:2]
    keep = ~drop
    total = np.where(quad, 4, 3)[keep].astype(np.int32)
    start = np.zeros(len(total), dtype=np.int32)
    np.cumsum(total[:-1], out=start[1:])
    loops = np.empty(int(total.sum()), dtype=np.int32)
    kept, q = f[keep], quad[keep]
    loops[start[:, None] + np.arange(3)] = kept
    nxt = np.flatnonzero(quad) + 1
    loops[start[q] + 3] = f[nxt, 2]
    return loops, start, total


def _set_tube(me, mesh, s):
    """Writes a tube into mesh `me`: faces and UVs only when they changed (the topology key of
    `s`'s options, the UV values), positions (and, with s.normals "module", custom normals)
    straight from the module's arrays."""
    v, f = mesh.vertices, mesh.faces
    key = _topology(mesh, s)
    last = _written.get(me.name)
    if last is None or last[0] != key or len(me.vertices) != len(v) or len(me.loops) != len(last[2]) \
            or len(me.polygons) != last[3]:
        loops, start, total = _polygons(f)
        me.clear_geometry()  # custom normals go with the loops
        me.vertices.add(len(v))
        me.loops.add(len(loops))
        me.polygons.add(len(total))
        me.loops.foreach_set("vertex_index", loops)
        me.polygons.foreach_set("loop_start", start)
        me.polygons.foreach_set("loop_total", total)
        me.polygons.foreach_set("use_smooth", np.ones(len(total), dtype=bool))
        me.vertices.foreach_set("co", np.asarray(v, dtype=np.float32).ravel())
        me.update(calc_edges=True)
        me.use_auto_smooth = s.normals == "module"
        uv_last = None
    else:
        loops, uv_last = last[2], last[1]
        me.vertices.foreach_set("co", np.asarray(v, dtype=np.float32).ravel())
    uv = mesh.uv
    if len(uv) and (uv_last is None or not np.array_equal(uv_last, uv)):
        layer = me.uv_layers.get("UVMap") or me.uv_layers.new(name="UVMap")
        layer.data.foreach_set("uv", np.asarray(uv, dtype=np.float32)[loops].ravel())
    _written[me.name] = (key, uv.copy() if len(uv) else None, loops, len(me.polygons))
    if s.normals == "module":
        me.normals_split_custom_set_from_vertices(mesh.normals.astype(np.float32))
    me.update()


def refresh(obj, scene):
    """Re-evaluates a live object at the scene's frame; a failure is kept in its `error`
    (shown in the panel), never raised."""
    s = obj.skelmorph
    if s.is_shapes:
        from . import shapes
        return shapes.refresh(obj, scene)
    if not s.is_live:
        return
    try:
        pts, tube = evaluate(obj, scene.frame_current, scene.render.fps / scene.render.fps_base)
        _set_curve(obj.data, pts)
        t = s.tube_object
        if tube is not None and t is not None and t.type == "MESH":
            _set_tube(t.data, tube, s)
        if s.error:
            s.error = ""
    except Exception as e:  # a handler must not raise into Blender
        msg = str(e) if isinstance(e, (AddonError, ValueError, OSError)) else "%s: %s" % (type(e).__name__, e)
        if s.error != msg:
            s.error = msg


@persistent
def forget_written(*args):
    """Undo, redo and loading a file bring back meshes whatever was written last: write all."""
    _written.clear()


_RESET = ("undo_post", "redo_post", "load_post")


@persistent
def on_frame_change(scene, depsgraph=None):
    for obj in scene.objects:
        if obj.type == "MESH" and (obj.skelmorph.is_live or obj.skelmorph.is_shapes):
            refresh(obj, scene)


# --- operators --------------------------------------------------------------------------

def _parse_frames(text, count, scene):
    if not text.strip():
        a, b = scene.frame_start, scene.frame_end
        if count > 1 and b - a < count - 1:
            raise AddonError("the scene's frame range %d-%d is too short for %d keys" % (a, b, count))
        return [a + round(i * (b - a) / (count - 1)) for i in range(count)]
    try:
        frames = [int(x) for x in re.split(r"[,\s]+", text.strip())]
    except ValueError:
        raise AddonError("frames: expected whole numbers separated by commas, got %r" % text)
    if len(frames) != count:
        raise AddonError("frames: %d given for %d selected curves" % (len(frames), count))
    if any(b <= a for a, b in zip(frames, frames[1:])):
        raise AddonError("frames: must increase (%s)" % text)
    return frames


def _store_points(key, pts):
    key["points"] = [float(x) for x in pts.ravel()]
    key["version"] = key.get("version", 0) + 1


class SKELMORPH_OT_blend_selected(bpy.types.Operator):
    """Blend the selected curve objects (keys, in name order, at the given frames) into a
    live skeleton and tube, re-evaluated by skelmorph on every frame change"""
    bl_idname = "skelmorph.blend_selected"
    bl_label = "Blend selected curves"
    bl_options = {"REGISTER", "UNDO"}

    __annotations__ = {
        "frames": bpy.props.StringProperty(
            name="Frames", description="The keys' frames, in the curves' name order, e.g. "
            "'1, 24, 48'; empty: spread over the scene's frame range"),
        "name": bpy.props.StringProperty(name="Name", default="blend",
                                         description="The live object's (and skeleton's) name"),
        **option_props(),
    }

    @classmethod
    def poll(cls, context):
        return context.mode == "OBJECT"

    def invoke(self, context, event):
        return context.window_manager.invoke_props_dialog(self, width=360)

    def draw(self, context):
        draw_options(self.layout, self, with_frames=True)

    def _checked(self, context):
        """(curves, frames, keys) of the selection, and the live scene they make evaluated
        once: everything refused before any Blender data is made."""
        sm = module.get()
        curves = sorted((o for o in context.selected_objects if o.type == "CURVE"), key=lambda o: o.name)
        others = [o.name for o in context.selected_objects if o.type != "CURVE" and not o.skelmorph.is_live
                  and not o.skelmorph.is_shapes]
        if others:
            raise AddonError("not curve objects: %s (select curve objects only)" % ", ".join(others))
        if len(curves) < 2:
            raise AddonError("select two or more curve objects (%d selected)" % len(curves))
        frames = _parse_frames(self.frames, len(curves), context.scene)
        keys = [curve_points(context, o) for o in curves]
        bscene = context.scene
        value = scene_of(sm, safe_name(self.name), self, list(zip(frames, keys)),
                         bscene.render.fps / bscene.render.fps_base, self.name or "blend")
        evaluate_scene(value, bscene.frame_current)
        return curves, frames, keys

    def _make(self, context, curves, frames, keys, made):
        global _suspend
        name = safe_name(self.name)
        me = bpy.data.meshes.new(name)
        made.append(me)
        obj = bpy.data.objects.new(name, me)
        made.append(obj)
        context.collection.objects.link(obj)
        s = obj.skelmorph
        _suspend = True
        try:
            for o in OPTIONS:
                setattr(s, o, getattr(self, o))
            s.skeleton = safe_name(obj.name)
            for o, f, pts in zip(curves, frames, keys):
                k = s.keys.add()
                k.object, k.frame = o, f
                _store_points(k, pts)
            s.keys_version = 1
            if self.use_tube:
                tme = bpy.data.meshes.new(obj.name + "_tube")
                made.append(tme)
                tube = bpy.data.objects.new(obj.name + "_tube", tme)
                made.append(tube)
                context.collection.objects.link(tube)
                tube["skelmorph_live"] = obj.name
                s.tube_object = tube
            s.is_live = True
        finally:
            _suspend = False
        refresh(obj, context.scene)
        if s.error:
            raise AddonError(s.error)
        return obj

    def execute(self, context):
        made = []
        try:
            curves, frames, keys = self._checked(context)
            obj = self._make(context, curves, frames, keys, made)
        except Exception as e:  # a report, never a traceback; nothing made is left
            remove_made(made)
            msg = str(e) if isinstance(e, AddonError) else "%s: %s" % (type(e).__name__, e)
            self.report({"ERROR"}, msg)
            return {"CANCELLED"}
        for o in context.selected_objects:
            o.select_set(False)
        obj.select_set(True)
        context.view_layer.objects.active = obj
        self.report({"INFO"}, "%s: %d keys at frames %s" % (obj.name, len(keys), ", ".join(map(str, frames))))
        return {"FINISHED"}


def remove_made(made):
    """Removes the objects and meshes an operator made (objects first), and their cache."""
    for d in [d for d in made if isinstance(d, bpy.types.Object)] + \
            [d for d in made if not isinstance(d, bpy.types.Object)]:
        try:
            if isinstance(d, bpy.types.Object):
                _cache.pop(d.name, None)
                bpy.data.objects.remove(d)
            elif d.users == 0:
                bpy.data.meshes.remove(d)
        except ReferenceError:  # removed already
            pass
    made.clear()


def active_live(context):
    obj = context.active_object
    owner = obj.get("skelmorph_live") if obj is not None else None
    if isinstance(owner, str) and owner in bpy.data.objects:
        obj = bpy.data.objects[owner]
    return obj if obj is not None and obj.type == "MESH" and obj.skelmorph.is_live else None


class SKELMORPH_OT_update_keys(bpy.types.Operator):
    """Read the key curves again (as Blender shows them now)"""
    bl_idname = "skelmorph.update_keys"
    bl_label = "Re-read keys"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        obj = active_live(context)
        if obj is None:
            self.report({"ERROR"}, "the active object is not a live skelmorph blend")
            return {"CANCELLED"}
        try:  # every key read before any is stored: a failure changes none
            read = []
            for k in obj.skelmorph.keys:
                if k.object is None:
                    raise AddonError("the key at frame %d has lost its curve object" % k.frame)
                read.append((k, curve_points(context, k.object)))
        except AddonError as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        for k, pts in read:
            _store_points(k, pts)
        obj.skelmorph.keys_version += 1
        refresh(obj, context.scene)
        return {"FINISHED"}


class SKELMORPH_OT_contacts(bpy.types.Operator):
    """Where a skin passes through itself, over every frame (the active live blend, or the
    last imported scene)"""
    bl_idname = "skelmorph.contacts"
    bl_label = "Self-intersection report"

    def execute(self, context):
        bscene = context.scene
        try:
            sm = module.get()
            obj = active_live(context)
            if obj is not None:
                scene = live_scene(obj, bscene.render.fps / bscene.render.fps_base)[0]
                what = obj.name
            elif bscene.skelmorph_last_scene:
                scene = sm.Scene.load(bscene.skelmorph_last_scene)
                what = os.path.basename(bscene.skelmorph_last_scene)
            else:
                raise AddonError("no live blend active and no imported scene")
            found = list(scene.contacts())
        except (AddonError, ValueError, OSError) as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        except KeyboardInterrupt:
            self.report({"ERROR"}, "interrupted")
            return {"CANCELLED"}
        lines = ["%s: %d self-intersection(s)" % (what, len(found))] + found
        bscene.skelmorph_report = "\n".join(lines[:scene_import.MAX_REPORT])
        self.report({"WARNING"} if found else {"INFO"}, lines[0])
        return {"FINISHED"}


class SKELMORPH_OT_bake(bpy.types.Operator):
    """Write the active live blend as a skelmorph scene (keys as .xyz files) and run it
    into DIRECTORY/out; optionally import the result"""
    bl_idname = "skelmorph.bake"
    bl_label = "Bake"
    bl_options = {"REGISTER", "UNDO"}

    directory: bpy.props.StringProperty(name="Folder", subtype="DIR_PATH")
    import_result: bpy.props.BoolProperty(name="Import the result", default=True)

    def invoke(self, context, event):
        context.window_manager.fileselect_add(self)
        return {"RUNNING_MODAL"}

    def execute(self, context):
        obj = active_live(context)
        if obj is None:
            self.report({"ERROR"}, "the active object is not a live skelmorph blend")
            return {"CANCELLED"}
        try:
            path, out = bake(context, obj, self.directory)
            if self.import_result:
                scene_import.import_scene(context, path, out, run=False)
        except Exception as e:  # a report, never a traceback (the import removes what it made)
            self.report({"ERROR"}, str(e) if isinstance(e, AddonError) else "%s: %s" % (type(e).__name__, e))
            return {"CANCELLED"}
        self.report({"INFO"}, "baked %s into %s" % (os.path.basename(path), out))
        return {"FINISHED"}


def bake(context, obj, directory):
    """Writes DIR/NAME.toml, DIR/keys/NAME.K.xyz and runs it into DIR/out over the key
    frames and the scene's frame range. Returns (scene path, output folder)."""
    sm = module.get()
    if not directory:
        raise AddonError("bake: no folder given")
    d = os.path.abspath(bpy.path.abspath(directory))
    s = obj.skelmorph
    keys = live_keys(obj)
    bscene = context.scene
    first = min(keys[0][0], bscene.frame_start)
    last = max(keys[-1][0], bscene.frame_end, first + 1)
    name = s.skeleton
    try:
        os.makedirs(os.path.join(d, "keys"), exist_ok=True)
        rel = []
        for i, (frame, pts) in enumerate(keys):
            r = "keys/%s.key%d.xyz" % (name, i)
            with open(os.path.join(d, r), "w", encoding="utf-8") as f:
                for p in pts:
                    f.write("%.17g %.17g %.17g\n" % tuple(p))
            rel.append(r)
        path = os.path.join(d, name + ".toml")
        with open(path, "w", encoding="utf-8") as f:
            f.write(scene_toml(name, s, keys, bscene.render.fps / bscene.render.fps_base,
                               first, last, key_files=rel))
    except OSError as e:
        raise AddonError("bake: %s" % e)
    out = os.path.join(d, "out")
    try:
        sm.Scene.load(path).run(out)
    except (sm.InputError, sm.OutputError, OSError) as e:
        raise AddonError(str(e))
    except KeyboardInterrupt:
        raise AddonError("bake interrupted")
    return path, out


def _row(col, s, p, label):
    # label | value, so that long option names stay readable in a narrow sidebar
    split = col.split(factor=0.46, align=True)
    split.label(text=label)
    split.prop(s, p, text="")


SKELETON_ROWS = [("method", "Method"), ("frame_type", "Frame"), ("roll", "Roll"),
                 ("interpolation", "Interpolation"), ("twist_mode", "Twist"),
                 ("samples", "Samples"), ("speed", "Speed"), ("self_intersection", "Intersections")]
TUBE_ROWS = [("radius_start", "Radius start"), ("radius_end", "Radius end"), ("sides", "Sides"),
             ("profile", "Profile"), ("rotation", "Rotation"), ("caps", "Caps"),
             ("cap_rings", "Cap rings"), ("uv", "UV"), ("limit_radius", "Limit radius")]


def draw_options(layout, s, with_frames=False, skeleton_rows=SKELETON_ROWS, tube_rows=TUBE_ROWS):
    col = layout.column(align=True)
    if with_frames:
        _row(col, s, "frames", "Frames")
        _row(col, s, "name", "Name")
    col = layout.column(align=True)
    col.label(text="Skeleton", icon="CURVE_PATH")
    for p, label in skeleton_rows:
        _row(col, s, p, label)
    col = layout.column(align=True)
    col.prop(s, "use_tube")
    sub = col.column(align=True)
    sub.active = s.use_tube
    for p, label in tube_rows:
        _row(sub, s, p, label)
    if "normals" in s.bl_rna.properties:  # the live object's, not an operator's option
        _row(sub, s, "normals", "Normals")


classes = [SKELMORPH_PG_key, SKELMORPH_PG_live, SKELMORPH_OT_blend_selected,
           SKELMORPH_OT_update_keys, SKELMORPH_OT_contacts, SKELMORPH_OT_bake]


def register():
    bpy.types.Object.skelmorph = bpy.props.PointerProperty(type=SKELMORPH_PG_live)
    if on_frame_change not in bpy.app.handlers.frame_change_post:
        bpy.app.handlers.frame_change_post.append(on_frame_change)
    for h in _RESET:
        if forget_written not in getattr(bpy.app.handlers, h):
            getattr(bpy.app.handlers, h).append(forget_written)


def unregister():
    if on_frame_change in bpy.app.handlers.frame_change_post:
        bpy.app.handlers.frame_change_post.remove(on_frame_change)
    for h in _RESET:
        if forget_written in getattr(bpy.app.handlers, h):
            getattr(bpy.app.handlers, h).remove(forget_written)
    del bpy.types.Object.skelmorph
    _cache.clear()
    _written.clear()
