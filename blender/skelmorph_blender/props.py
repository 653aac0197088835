# The add-on's properties: the options of a scene's [[skeleton]] and [[tube]] as one mixin
# (OptionsMixin for the operators that make a live object, LiveOptionsMixin, the same with
# re-evaluation on change, for the live object's settings), and the property groups stored
# on objects. The enum options offer the names skelmorph.option_names gives (the libraries'
# tables) with the scene's defaults: the add-on spells none of them.
import bpy

from . import convolution, handlers, module, state
from .scene_text import OPTIONS


def _changed(self, context):
    if not state.suspended() and context is not None and context.scene is not None:
        handlers.refresh(self.id_data, context.scene)


# Tooltips of the enum options' names (by the scene key); a name the module adds and this
# does not know is offered with its name.
_HELP = {
    "method": {"q": ("Q (slerp)", "Slerp of the frame progressions: linear angular velocity"),
               "a": ("A (angles)", "Lerp of the turning and binormal angles: curvature and torsion")},
    "frame": {"rpaf": ("RPAF", "Rotation-minimising adapted frame (rpaf)"),
              "frenet": ("Frenet", "Frenet frame")},
    "roll": {"frenet": ("Frenet", "Each key starts with the Frenet frame at its first bend"),
             "minimal": ("Minimal", "Keys rolled to minimise the deformation")},
    "interpolation": {"linear": ("Linear", "The paper's pairwise blend between neighbouring keys"),
                      "smooth": ("Smooth", "C1 in time across the keys")},
    "twist_mode": {"separate": ("Separate", "Twist apart, geometry unchanged"),
                   "global": ("Global", "Twist blended with the frames")},
    "self_intersection": {"error": ("Error", "Refuse the scene"),
                          "avoid": ("Avoid", "Pick the options whose animation keeps clear")},
    "uv": {"world": ("World", "Texture units in world units"),
           "normalized": ("Normalized", "u and v in [0, 1]")},
}


def _tables():
    """skelmorph.option_names(), or None when the module is not found (the add-on still
    enables; its operators refuse, naming where the module was looked for)."""
    try:
        return module.get().option_names()
    except module.AddonError:
        return None


_TABLES = _tables()


def _enum(key, name, update):
    if _TABLES is None:
        return bpy.props.EnumProperty(name=name, items=[("-", "(no skelmorph module)", "")], **update)
    t = _TABLES[key]
    items = [(n,) + _HELP.get(key, {}).get(n, (n.capitalize(), "")) for n in t["names"]]
    return bpy.props.EnumProperty(name=name, default=t["default"], items=items, **update)


def option_annotations(update=None):
    """The options of a scene's [[skeleton]] and [[tube]] (docs/scene-format.md), as
    annotations: scene_text.OPTIONS, each the scene key scene_text.scene_toml writes."""
    u = {"update": update} if update else {}
    I, F, B = bpy.props.IntProperty, bpy.props.FloatProperty, bpy.props.BoolProperty
    return {
        "method": _enum("method", "Method", u),
        "frame_type": _enum("frame", "Frame", u),
        "roll": _enum("roll", "Roll", u),
        "interpolation": _enum("interpolation", "Interpolation", u),
        "twist_mode": _enum("twist_mode", "Twist", u),
        "samples": I(name="Samples", default=64, min=0, soft_max=1000,
                     description="Resample every key to this many points by arc length "
                                 "(0: keep the points; then every key needs the same count)", **u),
        "speed": F(name="Speed", default=1.0, min=1e-3, soft_max=10.0,
                   description="The paper's speed a: f(t) = a t / (a t + 1 - t); 1 uniform "
                               "(linear interpolation only)", **u),
        "self_intersection": _enum("self_intersection", "Self-intersection", u),
        "use_tube": B(name="Tube", default=True, description="Sweep a tube along the blend", **u),
        "radius_start": F(name="Radius start", default=0.1, min=1e-6, soft_max=10.0,
                          subtype="DISTANCE", **u),
        "radius_end": F(name="Radius end", default=0.1, min=1e-6, soft_max=10.0,
                        subtype="DISTANCE", **u),
        "sides": I(name="Sides", default=16, min=3, soft_max=128, **u),
        "profile": _enum("profile", "Profile", u),
        "rotation": F(name="Rotation", default=0.0, subtype="ANGLE", **u),
        "caps": _enum("caps", "Caps", u),
        "cap_rings": I(name="Cap rings", default=8, min=1, soft_max=64, **u),
        "uv": _enum("uv", "UV", u),
        "limit_radius": B(name="Limit radius", default=False,
                          description="Shrink the radius where the tube would fold", **u),
    }


class OptionsMixin:
    """The options, for an operator's settings (no re-evaluation: nothing is live yet)."""
    __annotations__ = option_annotations()


class LiveOptionsMixin:
    """The options of a live object: a change re-evaluates it."""
    __annotations__ = option_annotations(_changed)


def copy_options(dst, src):
    """The options of `src` (an operator, an object's settings) set on `dst`, without
    re-evaluating on each (the caller refreshes once)."""
    with state.suspend():
        for o in OPTIONS:
            setattr(dst, o, getattr(src, o))


class SKELMORPH_PG_key(bpy.types.PropertyGroup):
    # The key's points (world space, float64) are the ID property "points" (flat x y z).
    object: bpy.props.PointerProperty(name="Curve", type=bpy.types.Object,
                                      poll=lambda self, o: o.type == "CURVE")
    frame: bpy.props.IntProperty(name="Frame", update=_changed)


class SKELMORPH_PG_live(LiveOptionsMixin, bpy.types.PropertyGroup):
    is_live: bpy.props.BoolProperty(default=False)
    # a blend-shapes object (shapes.py): keys[0] is its base, Object.skelmorph_shapes its
    # targets and weights
    is_shapes: bpy.props.BoolProperty(default=False)
    skeleton: bpy.props.StringProperty(name="Skeleton name")
    keys: bpy.props.CollectionProperty(type=SKELMORPH_PG_key)
    keys_version: bpy.props.IntProperty(default=0)
    tube_object: bpy.props.PointerProperty(type=bpy.types.Object)
    # how the live tube is shaded (not an option of the scene: Bake writes the module's)
    normals: bpy.props.EnumProperty(name="Normals", default="blender", update=_changed, items=[
        ("blender", "Blender's", "Smooth shading by Blender's vertex normals of the faces: "
                                 "interactive (docs/performance.md, Live in Blender)"),
        ("module", "skelmorph's", "The module's normals as custom split normals (auto smooth): "
                                  "several times slower a frame in Blender 3.4")])
    # the live tube's UV map (not an option of the scene: Bake writes the module's UVs)
    uv_map: bpy.props.EnumProperty(name="UV map", default="rest", update=_changed, items=[
        ("changed", "Follow", "The tube's UVs, rewritten when they change (world v is arc length: "
                              "every frame of a blend that stretches)"),
        ("rest", "First key", "The tube's UVs at the first key's frame, written once: textures "
                              "stay put on the surface, no UV rewrite a frame"),
        ("none", "None", "No UV map in the live mesh: the fastest preview (a UV map costs Blender "
                         "3.4's depsgraph 1.5-2.3x a frame; docs/performance.md)")])
    error: bpy.props.StringProperty()


class SKELMORPH_PG_shape(bpy.types.PropertyGroup):
    # name: the target curve object's name. Its points (world space, float64) are the ID
    # property "points" (flat x y z), as a live blend's keys.
    object: bpy.props.PointerProperty(name="Curve", type=bpy.types.Object,
                                      poll=lambda self, o: o.type == "CURVE")
    weight: bpy.props.FloatProperty(name="Weight", default=0.0, soft_min=-1.0, soft_max=2.0,
                                    description="The target's weight (the base takes 1 - the "
                                                "sum); below 0 or above 1 extrapolates",
                                    update=_changed)


def zone_annotations(update=None):
    """A binding's zone and falloff (world units): the deform operator's and a bound mesh's."""
    u = {"update": update} if update else {}
    return {
        "zone": bpy.props.FloatProperty(
            name="Zone", default=0.0, min=0.0, soft_max=10.0, subtype="DISTANCE",
            description="Vertices within this distance of the rest curve follow it fully "
                        "(0: every vertex)", **u),
        "falloff": bpy.props.FloatProperty(
            name="Falloff", default=0.0, min=0.0, soft_max=10.0, subtype="DISTANCE",
            description="Beyond the zone the weight falls smoothly to 0 over this distance; "
                        "vertices past zone + falloff stay still", **u),
    }


class ZoneMixin:
    """Zone and falloff for the deform operator's settings."""
    __annotations__ = zone_annotations()


class _LiveZoneMixin:
    """Zone and falloff of a bound mesh: a change deforms it again."""
    __annotations__ = zone_annotations(_changed)


class SKELMORPH_PG_deform(_LiveZoneMixin, bpy.types.PropertyGroup):
    blend: bpy.props.PointerProperty(
        name="Live blend", type=bpy.types.Object,
        poll=lambda self, o: o.type == "MESH" and o.skelmorph.is_live)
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


classes = [SKELMORPH_PG_key, SKELMORPH_PG_live, SKELMORPH_PG_shape, SKELMORPH_PG_deform] + convolution.classes


def register():
    O, S = bpy.types.Object, bpy.types.Scene
    O.skelmorph = bpy.props.PointerProperty(type=SKELMORPH_PG_live)
    O.skelmorph_shapes = bpy.props.CollectionProperty(type=SKELMORPH_PG_shape)
    O.skelmorph_deform = bpy.props.PointerProperty(type=SKELMORPH_PG_deform)
    convolution.register()  # Object.skelmorph_convolution: the live blend's preview
    S.skelmorph_last_scene = bpy.props.StringProperty(name="Scene file", subtype="FILE_PATH")
    S.skelmorph_last_out = bpy.props.StringProperty(name="Output folder", subtype="DIR_PATH")
    S.skelmorph_report = bpy.props.StringProperty(name="Report")


def unregister():
    for p in ("skelmorph", "skelmorph_shapes", "skelmorph_deform"):
        delattr(bpy.types.Object, p)
    convolution.unregister()
    for p in ("skelmorph_last_scene", "skelmorph_last_out", "skelmorph_report"):
        delattr(bpy.types.Scene, p)
    state.clear()
