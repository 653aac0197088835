# bpy.ops.skelmorph.blend_shapes: the active curve object is the base (Blender's Basis), the
# other selected curve objects are targets; the result is a live edge mesh (and its tube)
# mixed by skelmorph.Mixer in intrinsic space (docs/blend-shapes.md), with one weight per
# target: sliders in the panel, keyable (Object.skelmorph_shapes[i].weight), re-evaluated on
# every frame change and slider change (docs/dcc.md). The options are the live blend's
# (obj.skelmorph, live.py) where they apply to a mix.
import bpy
import numpy as np

from . import live, module
from .module import AddonError

_cache = {}  # shapes object name -> (signature, skelmorph.Mixer)

# The live options a mix takes (interpolation, speed, self-intersection and the tube's
# rotation are a scene's over time: not here).
SKELETON_ROWS = [r for r in live.SKELETON_ROWS if r[0] in ("method", "frame_type", "roll", "twist_mode", "samples")]
TUBE_ROWS = [r for r in live.TUBE_ROWS if r[0] != "rotation"]
MIX_OPTIONS = ["method", "frame_type", "roll", "twist_mode", "samples"]


def _weight_changed(self, context):
    if not live._suspend and context is not None and context.scene is not None:
        refresh(self.id_data, context.scene)


class SKELMORPH_PG_shape(bpy.types.PropertyGroup):
    # name: the target curve object's name. Its points (world space, float64) are the ID
    # property "points" (flat x y z), as a live blend's keys.
    object: bpy.props.PointerProperty(name="Curve", type=bpy.types.Object,
                                      poll=lambda self, o: o.type == "CURVE")
    weight: bpy.props.FloatProperty(name="Weight", default=0.0, soft_min=-1.0, soft_max=2.0,
                                    description="The target's weight (the base takes 1 - the "
                                                "sum); below 0 or above 1 extrapolates",
                                    update=_weight_changed)


def _points(item, what):
    pts = item.get("points")
    if pts is None or len(pts) < 6:
        raise AddonError("%s has no points (Re-read)" % what)
    return np.asarray(pts.to_list(), dtype=np.float64).reshape(-1, 3)


def mixer(obj):
    """The object's skelmorph.Mixer over [base, target 1, ...], cached until its keys or
    mix options change."""
    sm = module.get()
    s = obj.skelmorph
    if not len(s.keys):
        raise AddonError("%s has no base curve" % obj.name)
    shapes = obj.skelmorph_shapes
    sig = (tuple(getattr(s, o) for o in MIX_OPTIONS), s.keys_version, s.keys[0].get("version", 0),
           tuple((t.name, t.get("version", 0)) for t in shapes))
    hit = _cache.get(obj.name)
    if hit is not None and hit[0] == sig:
        return hit[1]
    keys = [_points(s.keys[0], "the base")] + [_points(t, "target %s" % t.name) for t in shapes]
    try:
        m = sm.Mixer(keys, method=s.method, frame=s.frame_type, roll=s.roll, twist_mode=s.twist_mode,
                     samples=s.samples or None)
    except (sm.InputError, ValueError) as e:
        raise AddonError(str(e))
    _cache[obj.name] = (sig, m)
    return m


def weights(obj):
    """[1 - sum(w), w_1, ..., w_K]: the base's weight first."""
    w = [t.weight for t in obj.skelmorph_shapes]
    return [1.0 - sum(w)] + w


def evaluate(obj, w=None):
    """The mix's (points (n, 3) float64, tube skelmorph.Mesh or None) at weights w (default:
    the sliders')."""
    sm = module.get()
    s = obj.skelmorph
    try:
        pts = mixer(obj).evaluate(weights(obj) if w is None else w)
        tube = None
        if s.use_tube:
            r0, r1 = s.radius_start, s.radius_end
            radius = r0 if r0 == r1 else np.array([[0.0, r0], [1.0, r1]])
            tube = sm.tube(pts, radius, sides=s.sides, caps=s.caps, profile=s.profile,
                           cap_rings=s.cap_rings, uv=s.uv, limit_radius=s.limit_radius)
    except (sm.InputError, sm.OutputError, ValueError) as e:
        raise AddonError(str(e))
    return pts, tube


def refresh(obj, scene):
    """Mixes at the sliders' weights; a failure (an extrapolation that is refused, say) is
    kept in `error` (shown in the panel), the meshes keep their last good shape."""
    s = obj.skelmorph
    try:
        pts, tube = evaluate(obj)
        live._set_curve(obj.data, pts)
        t = s.tube_object
        if tube is not None and t is not None and t.type == "MESH":
            live._set_tube(t.data, tube)
        if s.error:
            s.error = ""
    except Exception as e:  # called from handlers and property updates: must not raise
        msg = str(e) if isinstance(e, (AddonError, ValueError, OSError)) else "%s: %s" % (type(e).__name__, e)
        if s.error != msg:
            s.error = msg


def active_shapes(context):
    obj = context.active_object
    owner = obj.get("skelmorph_live") if obj is not None else None
    if isinstance(owner, str) and owner in bpy.data.objects:
        obj = bpy.data.objects[owner]
    return obj if obj is not None and obj.type == "MESH" and obj.skelmorph.is_shapes else None


def _remap_fcurves(obj, old_names):
    """Keyframes follow their target's name when the targets' order changes."""
    ad = obj.animation_data
    if ad is None or ad.action is None:
        return
    new = {t.name: i for i, t in enumerate(obj.skelmorph_shapes)}
    for fc in ad.action.fcurves:
        p = fc.data_path
        if p.startswith("skelmorph_shapes[") and p.endswith("].weight"):
            try:
                name = old_names[int(p[len("skelmorph_shapes["):-len("].weight")])]
            except (ValueError, IndexError):
                continue
            if name in new:
                fc.data_path = "skelmorph_shapes[%d].weight" % new[name]


class SKELMORPH_OT_blend_shapes(bpy.types.Operator):
    """Blend shapes: the active curve object is the base, the other selected curves are
    targets mixed in by weights (sliders, keyable); run again to update"""
    bl_idname = "skelmorph.blend_shapes"
    bl_label = "Blend shapes"
    bl_options = {"REGISTER", "UNDO"}

    __annotations__ = {
        "name": bpy.props.StringProperty(name="Name", default="",
                                         description="The object's name (empty: BASE_shapes)"),
        **live.option_props(),
    }

    @classmethod
    def poll(cls, context):
        return context.mode == "OBJECT"

    def invoke(self, context, event):
        return context.window_manager.invoke_props_dialog(self, width=360)

    def draw(self, context):
        self.layout.prop(self, "name")
        live.draw_options(self.layout, self, skeleton_rows=SKELETON_ROWS, tube_rows=TUBE_ROWS)

    def execute(self, context):
        base = context.active_object
        sel = context.selected_objects
        made = []
        try:
            if base is None or base.type != "CURVE" or base not in sel:
                raise AddonError("the active object must be a selected curve object (the base)")
            others = [o.name for o in sel if o.type != "CURVE"
                      and not o.skelmorph.is_live and not o.skelmorph.is_shapes]
            if others:
                raise AddonError("not curve objects: %s (select curve objects only)" % ", ".join(others))
            targets = sorted((o for o in sel if o.type == "CURVE" and o != base), key=lambda o: o.name)
            if not targets:
                raise AddonError("select one or more target curves besides the active base")
            base_pts = live.curve_points(context, base)
            target_pts = [live.curve_points(context, o) for o in targets]
            module.get()
            ident = "shapes:" + base.name
            obj = next((o for o in bpy.data.objects if o.type == "MESH" and o.skelmorph.is_shapes
                        and o.get("skelmorph_id") == ident), None)
            if obj is None:
                name = live.safe_name(self.name or base.name + "_shapes")
                obj = bpy.data.objects.new(name, bpy.data.meshes.new(name))
                made.append(obj)
                context.collection.objects.link(obj)
                obj["skelmorph_id"] = ident
            s = obj.skelmorph
            old = [t.name for t in obj.skelmorph_shapes]
            kept = {t.name: t.weight for t in obj.skelmorph_shapes}
            live._suspend = True
            try:
                for o in live.OPTIONS:  # a new object takes every option; an update the ones given
                    if made or self.properties.is_property_set(o):
                        setattr(s, o, getattr(self, o))
                s.keys.clear()
                k = s.keys.add()
                k.object = base
                live._store_points(k, base_pts)
                obj.skelmorph_shapes.clear()
                for o, pts in zip(targets, target_pts):
                    t = obj.skelmorph_shapes.add()
                    t.name, t.object, t.weight = o.name, o, kept.get(o.name, 0.0)
                    live._store_points(t, pts)
                s.keys_version += 1
                _remap_fcurves(obj, old)
                if s.use_tube and s.tube_object is None:
                    tname = obj.name + "_tube"
                    tube = bpy.data.objects.new(tname, bpy.data.meshes.new(tname))
                    made.append(tube)
                    context.collection.objects.link(tube)
                    tube["skelmorph_live"] = obj.name
                    s.tube_object = tube
                s.is_shapes = True
            finally:
                live._suspend = False
            refresh(obj, context.scene)
            if s.error:
                raise AddonError(s.error)
        except AddonError as e:
            for o in made:
                d = o.data
                _cache.pop(o.name, None)
                bpy.data.objects.remove(o)
                if d is not None and d.users == 0:
                    bpy.data.meshes.remove(d)
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        self.report({"INFO"}, "%s: base %s, %d target(s) %s"
                    % (obj.name, base.name, len(targets), ", ".join(o.name for o in targets)))
        return {"FINISHED"}


class SKELMORPH_OT_update_shapes(bpy.types.Operator):
    """Read the base and target curves again (as Blender shows them now)"""
    bl_idname = "skelmorph.update_shapes"
    bl_label = "Re-read shapes"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        obj = active_shapes(context)
        if obj is None:
            self.report({"ERROR"}, "the active object is not a skelmorph blend-shapes object")
            return {"CANCELLED"}
        try:
            for item, what in [(obj.skelmorph.keys[0], "the base")] + \
                    [(t, "target " + t.name) for t in obj.skelmorph_shapes]:
                if item.object is None:
                    raise AddonError("%s has lost its curve object" % what)
                live._store_points(item, live.curve_points(context, item.object))
        except AddonError as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        obj.skelmorph.keys_version += 1
        refresh(obj, context.scene)
        if obj.skelmorph.error:
            self.report({"ERROR"}, obj.skelmorph.error)
        return {"FINISHED"}


classes = [SKELMORPH_PG_shape, SKELMORPH_OT_blend_shapes, SKELMORPH_OT_update_shapes]


def register():
    bpy.types.Object.skelmorph_shapes = bpy.props.CollectionProperty(type=SKELMORPH_PG_shape)


def unregister():
    del bpy.types.Object.skelmorph_shapes
    _cache.clear()
