# bpy.ops.skelmorph.deform_selected: the selected mesh objects follow the active live blend
# (live.py) on every frame change, bound once to its curve at its first key with the blend's
# own moving frames (skelmorph.AxialBinding, docs/deform.md "In Blender"). Only the mesh's
# vertex positions change (and its custom split normals, turned when it has them): its
# modifiers, materials, UVs and topology are kept. The rest positions are a mesh attribute,
# so a saved .blend follows again when opened.
import os

import bpy
import numpy as np
from bpy.app.handlers import persistent

from . import files, live, module
from .module import AddonError

REST = "skelmorph_rest"  # POINT FLOAT_VECTOR: the mesh's vertices when bound (object space)
REST_NORMAL = "skelmorph_rest_normal"  # CORNER FLOAT_VECTOR: its custom split normals then
_bindings = {}  # mesh object name -> (signature, binding, normal binding or None, loop map)
_suspend = False


def _changed(self, context):
    if not _suspend and context is not None and context.scene is not None:
        refresh(self.id_data, context.scene)


class SKELMORPH_PG_deform(bpy.types.PropertyGroup):
    blend: bpy.props.PointerProperty(
        name="Live blend", type=bpy.types.Object,
        poll=lambda self, o: o.type == "MESH" and o.skelmorph.is_live)
    zone: bpy.props.FloatProperty(
        name="Zone", default=0.0, min=0.0, soft_max=10.0, subtype="DISTANCE", update=_changed,
        description="Vertices within this distance of the rest curve follow it fully "
                    "(0: every vertex)")
    falloff: bpy.props.FloatProperty(
        name="Falloff", default=0.0, min=0.0, soft_max=10.0, subtype="DISTANCE",
        update=_changed, description="Beyond the zone the weight falls smoothly to 0 over "
                                     "this distance; vertices past zone + falloff stay still")
    turn_normals: bpy.props.BoolProperty(
        name="Turn custom normals", default=True, update=_changed,
        description="Turn the mesh's custom split normals with it on every frame (Blender's "
                    "normals_split_custom_set: about 2 microseconds a face corner); off: the "
                    "bound normals are kept as they are")
    # The object's matrix_world when bound: the binding is in world space (where the
    # blend's curves are), the mesh's vertices in this object space.
    matrix: bpy.props.FloatVectorProperty(size=16)
    version: bpy.props.IntProperty(default=0)
    error: bpy.props.StringProperty()


def _fps(scene):
    return scene.render.fps / scene.render.fps_base


# --- the blend's curve and frames -------------------------------------------------------

def blend_curve(blend, frame, fps=24.0):
    """The live blend's curve at a frame (held outside its keys), as its scene gives it:
    (points (n, 3) float64, frames (n - 1, 3, 3): the blend's own, Scene.frame's curve_frames,
    whatever its interpolation, speed, roll or loops)."""
    fr, name = live.scene_frame(live.live_scene(blend, fps), frame, blend.name)
    return fr.curves[name], fr.curve_frames[name]


def rest_curve(blend, fps=24.0):
    """The rest: the live blend's curve at its first key, with the blend's frames."""
    keys = live.live_keys(blend)
    return blend_curve(blend, keys[0][0], fps)


# --- binding ----------------------------------------------------------------------------

def _array(me, name, domain_len):
    a = np.empty(3 * domain_len, dtype=np.float32)
    me.attributes[name].data.foreach_get("vector", a)
    return a.reshape(-1, 3).astype(np.float64)


def _to_world(m, p):
    return p @ m[:3, :3].T + m[:3, 3]


def _normals_to_world(m, n):
    w = n @ np.linalg.inv(m[:3, :3])  # (M^-T n) as rows
    return w / np.maximum(np.linalg.norm(w, axis=1), 1e-300)[:, None]


def make_binding(sm, rest_local, rest_normals, m, rest, rest_frames, zone, falloff):
    """(vertex binding, normal binding or None, loop -> carrier index) in world space.
    Custom split normals are carried by one copy of a corner's vertex per distinct (vertex,
    normal): each is turned by its vertex's rotation."""
    opts = {"zone": zone if zone > 0 else float("inf"), "falloff": falloff,
            "rest_frames": rest_frames}
    try:
        vb = sm.AxialBinding(_to_world(m, rest_local), rest, **opts)
        nb, inverse = None, None
        if rest_normals is not None:
            loop_v, ln = rest_normals
            key = np.concatenate([loop_v[:, None].astype(np.float64), ln], axis=1)
            uniq, inverse = np.unique(key, axis=0, return_inverse=True)
            cv = uniq[:, 0].astype(np.int64)
            nb = sm.AxialBinding(_to_world(m, rest_local[cv]), rest,
                                 normals=_normals_to_world(m, uniq[:, 1:]), **opts)
    except sm.InputError as e:
        raise AddonError(str(e))
    return vb, nb, inverse


def _loop_vertices(me):
    lv = np.empty(len(me.loops), dtype=np.int32)
    me.loops.foreach_get("vertex_index", lv)
    return lv


def binding_of(obj, fps):
    """The object's cached binding (bound again when its blend, keys, zone or falloff
    change, or after a .blend is opened)."""
    d = obj.skelmorph_deform
    me = obj.data
    bs = d.blend.skelmorph
    sig = (me.name, len(me.vertices), d.version, d.zone, d.falloff, d.blend.name,
           tuple(getattr(bs, o) for o in live.OPTIONS),
           tuple((k.frame, k.get("version", 0)) for k in bs.keys), bs.keys_version, fps)
    hit = _bindings.get(obj.name)
    if hit is not None and hit[0] == sig:
        return hit[1:]
    if REST not in me.attributes or len(me.attributes[REST].data) != len(me.vertices):
        raise AddonError("%s: its rest positions are missing (bind it again)" % obj.name)
    rest_local = _array(me, REST, len(me.vertices))
    normals = None
    if REST_NORMAL in me.attributes:
        normals = (_loop_vertices(me), _array(me, REST_NORMAL, len(me.loops)))
    m = np.array(d.matrix, dtype=np.float64).reshape(4, 4)
    rest, rest_frames = rest_curve(d.blend, fps)
    value = make_binding(module.get(), rest_local, normals, m, rest, rest_frames, d.zone, d.falloff)
    _bindings[obj.name] = (sig,) + value
    return value


# --- every frame ------------------------------------------------------------------------

def deformed(obj, frame, fps):
    """(object-space positions (V, 3) float64, loop normals (L, 3) or None) at a frame."""
    d = obj.skelmorph_deform
    vb, nb, inverse = binding_of(obj, fps)
    pts, frames = blend_curve(d.blend, frame, fps)
    try:
        world = vb.deform(pts, frames=frames)
        turned = nb.deform(pts, frames=frames)[1] if nb is not None and d.turn_normals else None
    except module.get().InputError as e:
        raise AddonError(str(e))
    m = np.array(d.matrix, dtype=np.float64).reshape(4, 4)
    minv = np.linalg.inv(m)
    local = world @ minv[:3, :3].T + minv[:3, 3]
    loop_normals = None
    if turned is not None:
        n = turned @ m[:3, :3]  # back to object space: M^T n
        n /= np.maximum(np.linalg.norm(n, axis=1), 1e-300)[:, None]
        loop_normals = n[inverse]
    return local, loop_normals


def _write(me, local, loop_normals):
    me.vertices.foreach_set("co", local.astype(np.float32).ravel())
    if loop_normals is not None:
        # The custom normals are stored relative to the face corners' spaces: those of the
        # new positions (update first: foreach_set leaves the old vertex normals cached).
        me.update()
        me.normals_split_custom_set(loop_normals.astype(np.float32))
    me.update()


def refresh(obj, scene):
    """Deforms a bound mesh at the scene's frame; a failure is kept in its `error` (shown in
    the panel), never raised."""
    d = obj.skelmorph_deform
    if d.blend is None or obj.type != "MESH":
        return
    try:
        fps = _fps(scene)
        _write(obj.data, *deformed(obj, scene.frame_current, fps))
        if d.error:
            d.error = ""
    except Exception as e:  # a handler must not raise into Blender
        msg = str(e) if isinstance(e, (AddonError, ValueError, OSError)) else "%s: %s" % (type(e).__name__, e)
        if d.error != msg:
            d.error = msg


@persistent
def on_frame_change(scene, depsgraph=None):
    for obj in scene.objects:
        if obj.type == "MESH" and obj.skelmorph_deform.blend is not None:
            refresh(obj, scene)


def deformed_objects(blend):
    return [o for o in bpy.data.objects if o.type == "MESH" and o.skelmorph_deform.blend == blend]


def active_deformed(context):
    obj = context.active_object
    return obj if obj is not None and obj.type == "MESH" and obj.skelmorph_deform.blend is not None else None


# --- operators --------------------------------------------------------------------------

def _selected_meshes(context, blend):
    tube = blend.skelmorph.tube_object
    chosen, others = [], []
    for o in sorted(context.selected_objects, key=lambda o: o.name):
        if o == blend or o == tube:
            continue
        if o.type != "MESH":
            others.append("%s (a %s)" % (o.name, o.type.lower()))
        elif o.skelmorph.is_live or o.skelmorph.is_shapes or o.get("skelmorph_live"):
            others.append("%s (a live skelmorph object)" % o.name)
        else:
            chosen.append(o)
    if others:
        raise AddonError("not meshes that can follow: %s (select mesh objects and the live "
                         "blend, the blend active)" % ", ".join(others))
    if not chosen:
        raise AddonError("select the mesh objects to deform, and the live blend last (active)")
    for o in chosen:
        me = o.data
        if len(me.vertices) == 0:
            raise AddonError("%s has no vertices" % o.name)
        if me.shape_keys is not None:
            raise AddonError("%s has shape keys: its vertex positions are not what Blender "
                             "shows (apply or remove the shape keys first)" % o.name)
        if me.users > 1:
            raise AddonError("%s's mesh %s is used by %d objects (make it single-user first)"
                             % (o.name, me.name, me.users))
    return chosen


def _rest_of(obj):
    """(object-space rest positions, (loop vertices, loop normals) or None): the stored rest
    of a bound mesh, or the mesh as it is."""
    me = obj.data
    if REST in me.attributes and len(me.attributes[REST].data) == len(me.vertices):
        rest = _array(me, REST, len(me.vertices))
        normals = None
        if REST_NORMAL in me.attributes:
            normals = (_loop_vertices(me), _array(me, REST_NORMAL, len(me.loops)))
        return rest, normals
    co = np.empty(3 * len(me.vertices), dtype=np.float32)
    me.vertices.foreach_get("co", co)
    normals = None
    if me.has_custom_normals:
        me.calc_normals_split()
        ln = np.empty(3 * len(me.loops), dtype=np.float32)
        me.loops.foreach_get("normal", ln)
        normals = (_loop_vertices(me), ln.reshape(-1, 3).astype(np.float64))
    return co.reshape(-1, 3).astype(np.float64), normals


def _store(me, name, domain, values):
    if name in me.attributes:
        me.attributes.remove(me.attributes[name])
    a = me.attributes.new(name, "FLOAT_VECTOR", domain)
    a.data.foreach_set("vector", np.ascontiguousarray(values, dtype=np.float32).ravel())


class SKELMORPH_OT_deform_selected(bpy.types.Operator):
    """The selected mesh objects follow the active live blend on every frame change, bound
    to its curve at its first key (modifiers, materials, UVs kept)"""
    bl_idname = "skelmorph.deform_selected"
    bl_label = "Deform selected mesh along the live blend"
    bl_options = {"REGISTER", "UNDO"}

    zone: bpy.props.FloatProperty(
        name="Zone", default=0.0, min=0.0, soft_max=10.0, subtype="DISTANCE",
        description="Vertices within this distance of the rest curve follow it fully (0: every vertex)")
    falloff: bpy.props.FloatProperty(
        name="Falloff", default=0.0, min=0.0, soft_max=10.0, subtype="DISTANCE",
        description="Beyond the zone the weight falls smoothly to 0 over this distance")

    @classmethod
    def poll(cls, context):
        return context.mode == "OBJECT"

    def _checked(self, context):
        """Everything bound and the first frame deformed before any Blender data changes."""
        blend = live.active_live(context)
        if blend is None:
            raise AddonError("the active object is not a live skelmorph blend (make one with "
                             "Blend selected curves, and make it active)")
        sm = module.get()
        fps = _fps(context.scene)
        meshes = _selected_meshes(context, blend)
        rest, rest_frames = rest_curve(blend, fps)
        done = []
        for o in meshes:
            rest_local, normals = _rest_of(o)
            m = np.array(o.matrix_world, dtype=np.float64)
            if abs(np.linalg.det(m[:3, :3])) < 1e-12:
                raise AddonError("%s: its transform is singular (a zero scale)" % o.name)
            value = make_binding(sm, rest_local, normals, m, rest, rest_frames, self.zone, self.falloff)
            pts, frames = blend_curve(blend, context.scene.frame_current, fps)
            try:
                value[0].deform(pts, frames=frames)
            except sm.InputError as e:
                raise AddonError("%s: %s" % (o.name, e))
            done.append((o, rest_local, normals, m, value))
        return blend, done

    def execute(self, context):
        global _suspend
        try:
            blend, done = self._checked(context)
        except Exception as e:  # a report, never a traceback; nothing was changed
            self.report({"ERROR"}, str(e) if isinstance(e, AddonError) else "%s: %s" % (type(e).__name__, e))
            return {"CANCELLED"}
        fps = _fps(context.scene)
        for o, rest_local, normals, m, value in done:
            me = o.data
            _store(me, REST, "POINT", rest_local)
            if normals is not None:
                _store(me, REST_NORMAL, "CORNER", normals[1])
            elif REST_NORMAL in me.attributes:
                me.attributes.remove(me.attributes[REST_NORMAL])
            d = o.skelmorph_deform
            _suspend = True
            try:
                d.matrix = m.ravel().tolist()
                d.zone, d.falloff = self.zone, self.falloff
                d.blend = blend
                d.version += 1
            finally:
                _suspend = False
            refresh(o, context.scene)
        names = ", ".join(o.name for o, *_ in done)
        self.report({"INFO"}, "%s follow%s %s" % (names, "s" if len(done) == 1 else "", blend.name))
        return {"FINISHED"}


def unbind(obj):
    """The mesh back at its rest (positions and custom normals), the binding removed."""
    me = obj.data
    rest, normals = _rest_of(obj)
    d = obj.skelmorph_deform
    d.blend = None
    d.error = ""
    _bindings.pop(obj.name, None)
    _write(me, rest, normals[1] if normals is not None else None)
    for name in (REST, REST_NORMAL):
        if name in me.attributes:
            me.attributes.remove(me.attributes[name])


class SKELMORPH_OT_deform_unbind(bpy.types.Operator):
    """The active deformed mesh back at its rest shape, no longer following its blend"""
    bl_idname = "skelmorph.deform_unbind"
    bl_label = "Unbind"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        obj = active_deformed(context)
        if obj is None:
            self.report({"ERROR"}, "the active object is not a mesh following a live blend")
            return {"CANCELLED"}
        unbind(obj)
        return {"FINISHED"}


# --- bake -------------------------------------------------------------------------------

def _obj_text(me, world):
    """An OBJ of the mesh's faces at positions `world` (v, vt of the active UV map, f)."""
    lines = ["# written by skelmorph's Blender add-on", "o " + me.name]
    lines += ["v %r %r %r" % tuple(p) for p in world.tolist()]
    lv = _loop_vertices(me) + 1
    uv = me.uv_layers.active
    if uv is not None:
        t = np.empty(2 * len(me.loops), dtype=np.float32)
        uv.data.foreach_get("uv", t)
        lines += ["vt %r %r" % tuple(q) for q in t.reshape(-1, 2).astype(np.float64).tolist()]
    starts = np.empty(len(me.polygons), dtype=np.int32)
    totals = np.empty(len(me.polygons), dtype=np.int32)
    me.polygons.foreach_get("loop_start", starts)
    me.polygons.foreach_get("loop_total", totals)
    for s, n in zip(starts.tolist(), totals.tolist()):
        if uv is not None:
            lines.append("f " + " ".join("%d/%d" % (lv[k], k + 1) for k in range(s, s + n)))
        else:
            lines.append("f " + " ".join(str(lv[k]) for k in range(s, s + n)))
    return "\n".join(lines) + "\n"


def deform_table(name, skeleton, mesh_file, zone, falloff):
    """The scene's [[deform]] table (docs/scene-format.md)."""
    lines = ["", "[[deform]]", 'name = "%s"' % name, 'skeleton = "%s"' % skeleton,
             'mesh = "%s"' % mesh_file, "rest = 0"]
    if zone > 0:
        lines.append("zone = %r" % float(zone))
        if falloff > 0:
            lines.append("falloff = %r" % float(falloff))
    return "\n".join(lines) + "\n"


def bake(context, obj, directory):
    """Writes DIR/NAME.toml (the live blend's scene and the mesh's [[deform]]), DIR/keys,
    DIR/meshes/MESH.obj (the rest, world space) and runs it into DIR/out: the mesh's frames
    MESH.####.obj and its point cache MESH.pc2, written by skelmorph run.
    Returns (scene path, output folder, how)."""
    sm = module.get()
    if not directory:
        raise AddonError("bake: no folder given")
    d = os.path.abspath(bpy.path.abspath(directory))
    dd = obj.skelmorph_deform
    blend = dd.blend
    s = blend.skelmorph
    keys = live.live_keys(blend)
    bscene = context.scene
    fps = _fps(bscene)
    first = min(keys[0][0], bscene.frame_start)
    last = max(keys[-1][0], bscene.frame_end, first + 1)
    name, mname = s.skeleton, live.safe_name(obj.name)
    rest_local, _ = _rest_of(obj)
    m = np.array(dd.matrix, dtype=np.float64).reshape(4, 4)
    for f in range(first, last + 1):  # every frame deforms: refused before anything is written
        deformed(obj, f, fps)
    try:
        for sub in ("keys", "meshes", "out"):
            os.makedirs(os.path.join(d, sub), exist_ok=True)
        rel = []
        for i, (frame, pts) in enumerate(keys):
            r = "keys/%s.key%d.xyz" % (name, i)
            with open(os.path.join(d, r), "w", encoding="utf-8") as f:
                for p in pts:
                    f.write("%.17g %.17g %.17g\n" % tuple(p))
            rel.append(r)
        mesh_rel = "meshes/%s.obj" % mname
        with open(os.path.join(d, mesh_rel), "w", encoding="utf-8") as f:
            f.write(_obj_text(obj.data, _to_world(m, rest_local)))
        text = live.scene_toml(name, s, keys, fps, first, last, key_files=rel)
        path = os.path.join(d, name + ".toml")
        text += deform_table(mname, name, mesh_rel, dd.zone, dd.falloff)
        sm.Scene.from_toml(text, name=path, base_dir=d)  # refused before anything is run
        with open(path, "w", encoding="utf-8") as f:
            f.write(text)
        out = os.path.join(d, "out")
        sm.Scene.load(path).run(out)
    except OSError as e:
        raise AddonError("bake: %s" % e)
    except (sm.InputError, sm.OutputError) as e:
        raise AddonError(str(e))
    except KeyboardInterrupt:
        raise AddonError("bake interrupted")
    return path, out, "[[deform]]"


class SKELMORPH_OT_deform_bake(bpy.types.Operator):
    """Write the active deformed mesh's blend as a skelmorph scene with its [[deform]] and run
    it into DIRECTORY/out"""
    bl_idname = "skelmorph.deform_bake"
    bl_label = "Bake deform"

    directory: bpy.props.StringProperty(name="Folder", subtype="DIR_PATH")

    def invoke(self, context, event):
        context.window_manager.fileselect_add(self)
        return {"RUNNING_MODAL"}

    def execute(self, context):
        obj = active_deformed(context)
        if obj is None:
            self.report({"ERROR"}, "the active object is not a mesh following a live blend")
            return {"CANCELLED"}
        try:
            path, out, how = bake(context, obj, self.directory)
        except Exception as e:  # a report, never a traceback
            self.report({"ERROR"}, str(e) if isinstance(e, AddonError) else "%s: %s" % (type(e).__name__, e))
            return {"CANCELLED"}
        self.report({"INFO"}, "baked %s into %s (%s)" % (os.path.basename(path), out, how))
        return {"FINISHED"}


def draw_panel(layout, context):
    """The deform box of the main panel: the button, and the active deformed mesh's state."""
    box = layout.box()
    box.label(text="Deform meshes", icon="MOD_SIMPLEDEFORM")
    box.operator("skelmorph.deform_selected", text="Deform selected mesh along the live blend",
                 icon="MOD_CURVE")
    obj = active_deformed(context)
    if obj is None:
        return
    d = obj.skelmorph_deform
    box.label(text="%s follows %s" % (obj.name, d.blend.name), icon="LINKED")
    if d.error:
        box.label(text=d.error[:120], icon="ERROR")
    col = box.column(align=True)
    col.prop(d, "zone")
    col.prop(d, "falloff")
    if REST_NORMAL in obj.data.attributes:
        col.prop(d, "turn_normals")
    row = box.row(align=True)
    row.operator("skelmorph.deform_unbind", icon="UNLINKED")
    row.operator("skelmorph.deform_bake", icon="EXPORT")


classes = [SKELMORPH_PG_deform, SKELMORPH_OT_deform_selected, SKELMORPH_OT_deform_unbind,
           SKELMORPH_OT_deform_bake]


def register():
    bpy.types.Object.skelmorph_deform = bpy.props.PointerProperty(type=SKELMORPH_PG_deform)
    if on_frame_change not in bpy.app.handlers.frame_change_post:
        bpy.app.handlers.frame_change_post.append(on_frame_change)  # after live.py's


def unregister():
    if on_frame_change in bpy.app.handlers.frame_change_post:
        bpy.app.handlers.frame_change_post.remove(on_frame_change)
    del bpy.types.Object.skelmorph_deform
    _bindings.clear()
