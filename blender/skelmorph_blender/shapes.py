# bpy.ops.skelmorph.blend_shapes: the active curve object is the base (Blender's Basis), the
# other selected curve objects are targets; the result is a live edge mesh (and its tube)
# mixed by skelmorph.Mixer in intrinsic space (docs/blend-shapes.md), with one weight per
# target: sliders in the panel, keyable (Object.skelmorph_shapes[i].weight), re-evaluated on
# every frame change and slider change (docs/dcc.md). The options are the live blend's
# (obj.skelmorph, live.py) where they apply to a mix.
import math
from types import SimpleNamespace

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


def _signature(obj):
    s = obj.skelmorph
    return (tuple(getattr(s, o) for o in MIX_OPTIONS), s.keys_version, s.keys[0].get("version", 0),
            tuple((t.name, t.get("version", 0)) for t in obj.skelmorph_shapes))


def make_mixer(sm, keys, s):
    """skelmorph.Mixer over keys [base, target 1, ...] with the mix options of `s`."""
    try:
        return sm.Mixer(keys, method=s.method, frame=s.frame_type, roll=s.roll,
                        twist_mode=s.twist_mode, samples=s.samples or None)
    except (sm.InputError, ValueError) as e:
        raise AddonError(str(e))


def mixer(obj):
    """The object's skelmorph.Mixer over [base, target 1, ...], cached until its keys or
    mix options change."""
    sm = module.get()
    s = obj.skelmorph
    if not len(s.keys):
        raise AddonError("%s has no base curve" % obj.name)
    sig = _signature(obj)
    hit = _cache.get(obj.name)
    if hit is not None and hit[0] == sig:
        return hit[1]
    keys = [_points(s.keys[0], "the base")] + [_points(t, "target %s" % t.name) for t in obj.skelmorph_shapes]
    m = make_mixer(sm, keys, s)
    _cache[obj.name] = (sig, m)
    return m


def weights(obj):
    """[1 - sum(w), w_1, ..., w_K]: the base's weight first (as the sliders hold them)."""
    w = [t.weight for t in obj.skelmorph_shapes]
    return [1.0 - sum(w)] + w


# The targets' weights together: beyond this the base's weight 1 - sum loses its 1 to
# rounding (a slider holds up to 3.4e38) and no mix is meant.
MAX_WEIGHTS = 1e6


def checked_weights(names, values):
    """[1 - sum(w), w_1, ...] of the targets' weights, refused (naming the target) when one
    is not finite or they are too large for the base's weight to be exact."""
    for n, w in zip(names, values):
        if not math.isfinite(w):
            raise AddonError("target %s: its weight %r is not a number" % (n, w))
        if abs(w) > MAX_WEIGHTS:
            raise AddonError("target %s: its weight %.6g is out of range: the weights lie within "
                             "+-%g (the base takes 1 - their sum)" % (n, w, MAX_WEIGHTS))
    if sum(abs(w) for w in values) > MAX_WEIGHTS:
        raise AddonError("the targets' weights %s add up beyond %g in size (the base takes 1 - "
                         "their sum)" % (", ".join("%.6g" % w for w in values), MAX_WEIGHTS))
    return [1.0 - sum(values)] + list(values)


def mix(sm, m, s, w):
    """(points (n, 3) float64, tube skelmorph.Mesh or None) of Mixer m at weights w, the tube
    with the options of `s`; the library's message when it refuses."""
    try:
        pts = m.evaluate(w)
        tube = None
        if s.use_tube:
            r0, r1 = s.radius_start, s.radius_end
            radius = r0 if r0 == r1 else np.array([[0.0, r0], [1.0, r1]])
            tube = sm.tube(pts, radius, sides=s.sides, caps=s.caps, profile=s.profile,
                           cap_rings=s.cap_rings, uv=s.uv, limit_radius=s.limit_radius)
    except (sm.InputError, sm.OutputError, ValueError) as e:
        raise AddonError(str(e))
    return pts, tube


def evaluate(obj, w=None):
    """The mix's (points (n, 3) float64, tube skelmorph.Mesh or None) at weights w (default:
    the sliders')."""
    shapes = obj.skelmorph_shapes
    if w is None:
        w = checked_weights([t.name for t in shapes], [t.weight for t in shapes])
    return mix(module.get(), mixer(obj), obj.skelmorph, w)


def refresh(obj, scene):
    """Mixes at the sliders' weights; a failure (an extrapolation that is refused, say) is
    kept in `error` (shown in the panel), the meshes keep their last good shape."""
    s = obj.skelmorph
    try:
        pts, tube = evaluate(obj)
        live._set_curve(obj.data, pts)
        t = s.tube_object
        if tube is not None and t is not None and t.type == "MESH":
            live._set_tube(t.data, tube, s)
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

    def _checked(self, context):
        """(base, targets, their points, the existing object or None, the options and
        weights it will have), the mix at them evaluated: refused before anything changes."""
        base = context.active_object
        sel = context.selected_objects
        if base is None or base.type != "CURVE" or base not in sel:
            raise AddonError("the active object must be a selected curve object (the base)")
        others = [o.name for o in sel if o.type != "CURVE"
                  and not o.skelmorph.is_live and not o.skelmorph.is_shapes]
        if others:
            raise AddonError("not curve objects: %s (select curve objects only)" % ", ".join(others))
        targets = sorted((o for o in sel if o.type == "CURVE" and o != base), key=lambda o: o.name)
        if not targets:
            raise AddonError("select one or more target curves besides the active base")
        pts = [live.curve_points(context, o) for o in [base] + targets]
        sm = module.get()
        ident = "shapes:" + base.name
        obj = next((o for o in bpy.data.objects if o.type == "MESH" and o.skelmorph.is_shapes
                    and o.get("skelmorph_id") == ident), None)
        # a new object takes every option; an update the ones given
        opts = SimpleNamespace(**{o: getattr(self, o) if obj is None or self.properties.is_property_set(o)
                                  else getattr(obj.skelmorph, o) for o in live.OPTIONS})
        kept = {t.name: t.weight for t in obj.skelmorph_shapes} if obj is not None else {}
        w = [kept.get(o.name, 0.0) for o in targets]
        m = make_mixer(sm, pts, opts)
        mix(sm, m, opts, checked_weights([o.name for o in targets], w))
        return base, targets, pts, obj, opts, w, m

    def _make(self, context, base, targets, pts, obj, opts, w, m, made):
        if obj is None:
            name = live.safe_name(self.name or base.name + "_shapes")
            me = bpy.data.meshes.new(name)
            made.append(me)
            obj = bpy.data.objects.new(name, me)
            made.append(obj)
            context.collection.objects.link(obj)
            obj["skelmorph_id"] = "shapes:" + base.name
        s = obj.skelmorph
        old = [t.name for t in obj.skelmorph_shapes]
        live._suspend = True
        try:
            for o in live.OPTIONS:
                setattr(s, o, getattr(opts, o))
            s.keys.clear()
            k = s.keys.add()
            k.object = base
            live._store_points(k, pts[0])
            obj.skelmorph_shapes.clear()
            for o, p, weight in zip(targets, pts[1:], w):
                t = obj.skelmorph_shapes.add()
                t.name, t.object, t.weight = o.name, o, weight
                live._store_points(t, p)
            s.keys_version += 1
            _remap_fcurves(obj, old)
            if s.use_tube and s.tube_object is None:
                tname = obj.name + "_tube"
                tme = bpy.data.meshes.new(tname)
                made.append(tme)
                tube = bpy.data.objects.new(tname, tme)
                made.append(tube)
                context.collection.objects.link(tube)
                tube["skelmorph_live"] = obj.name
                s.tube_object = tube
            s.is_shapes = True
        finally:
            live._suspend = False
        _cache[obj.name] = (_signature(obj), m)  # the mixer checked above
        refresh(obj, context.scene)
        if s.error:
            raise AddonError(s.error)
        return obj

    def execute(self, context):
        made = []
        try:
            checked = self._checked(context)
            obj = self._make(context, *checked, made)
        except Exception as e:  # a report, never a traceback; nothing made is left
            for d in made:
                if isinstance(d, bpy.types.Object):
                    _cache.pop(d.name, None)
            live.remove_made(made)
            self.report({"ERROR"}, str(e) if isinstance(e, AddonError) else "%s: %s" % (type(e).__name__, e))
            return {"CANCELLED"}
        base, targets = checked[0], checked[1]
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
        try:  # every curve read before any is stored: a failure changes none
            read = []
            for item, what in [(obj.skelmorph.keys[0], "the base")] + \
                    [(t, "target " + t.name) for t in obj.skelmorph_shapes]:
                if item.object is None:
                    raise AddonError("%s has lost its curve object" % what)
                read.append((item, live.curve_points(context, item.object)))
        except AddonError as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        for item, pts in read:
            live._store_points(item, pts)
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
