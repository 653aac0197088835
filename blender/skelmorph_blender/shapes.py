# Blend shapes (docs/blend-shapes.md): a base curve and targets mixed by skelmorph.Mixer in
# intrinsic space, one weight per target (Object.skelmorph_shapes[i].weight: sliders in the
# panel, keyable), re-evaluated on every frame change and slider change (docs/dcc.md). The
# options are the live blend's (obj.skelmorph) where they apply to a mix (MIX_OPTIONS). The
# operators are in operators.py, the frame handler in handlers.py.

from . import live, module, state
from .curves import stored_points
from .module import AddonError
from .scene_text import MIX_OPTIONS, checked_weights, tube_options


def signature(obj):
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
    s = obj.skelmorph
    if not len(s.keys):
        raise AddonError("%s has no base curve" % obj.name)
    sig = signature(obj)
    hit = state.mixers.get(obj.name)
    if hit is not None and hit[0] == sig:
        return hit[1]
    keys = [stored_points(s.keys[0], "the base")] + \
        [stored_points(t, "target %s" % t.name) for t in obj.skelmorph_shapes]
    m = make_mixer(module.get(), keys, s)
    state.mixers[obj.name] = (sig, m)
    return m


def weights(obj):
    """[1 - sum(w), w_1, ..., w_K]: the base's weight first (as the sliders hold them)."""
    w = [t.weight for t in obj.skelmorph_shapes]
    return [1.0 - sum(w)] + w


def mix(sm, m, s, w):
    """(points (n, 3) float64, tube skelmorph.Mesh or None) of Mixer m at weights w, the tube
    with the options of `s`; the library's message when it refuses."""
    try:
        pts = m.evaluate(w)
        tube = None
        if s.use_tube:
            tube = sm.tube(pts, **tube_options(s, mix=True))
    except (sm.InputError, sm.OutputError, ValueError) as e:
        raise AddonError(str(e))
    return pts, tube


def build_tube(obj, pts):
    """The mix's tube built by the object's kept skelmorph.TubeBuilder (live.tube_builder),
    as the live blend's is: (builder, faces changed, uv for mesh_data.set_tube). UV map
    "rest" is "changed" for a mix (it has no first key): the UVs written when they change."""
    sm = module.get()
    b = live.tube_builder(obj, mix=True)["builder"]
    try:
        faces = b.build(pts)
    except (sm.InputError, sm.OutputError, ValueError) as e:
        raise AddonError(str(e))
    if getattr(obj.skelmorph, "uv_map", "rest") == "none":
        return b, faces, None
    return b, faces, (b.uv, b.uv_changed, b)


def refresh(obj, scene):
    """Mixes at the sliders' weights and writes the meshes, the tube by the object's kept
    builder (handlers.refresh keeps a failure: an extrapolation that is refused, say; the
    meshes keep their last good shape)."""
    sm = module.get()
    shapes = obj.skelmorph_shapes
    w = checked_weights([t.name for t in shapes], [t.weight for t in shapes])
    try:
        pts = mixer(obj).evaluate(w)
    except (sm.InputError, sm.OutputError, ValueError) as e:
        raise AddonError(str(e))
    if obj.skelmorph.use_tube:
        live.write(obj, pts, *build_tube(obj, pts))
    else:
        live.write(obj, pts, None)


def active_shapes(context):
    obj = live.owner_of(context)
    return obj if obj is not None and obj.skelmorph.is_shapes else None
