# Axial deformation in Blender (docs/deform.md "In Blender"): mesh objects follow a live blend
# (live.py) on every frame change, bound once to its curve at its first key with the blend's
# own moving frames (skelmorph.AxialBinding). Only the mesh's vertex positions change (and
# its custom split normals, turned when it has them): its modifiers, materials, UVs and
# topology are kept. The rest positions are a mesh attribute, so a saved .blend follows again
# when opened. The operators are in operators.py, the frame handler in handlers.py.
import os

import bpy
import numpy as np

from . import live, mesh_data, module, state
from .module import AddonError
from .scene_text import OPTIONS, bake_range, deform_table, safe_name, scene_toml

REST = "skelmorph_rest"  # POINT FLOAT_VECTOR: the mesh's vertices when bound (object space)
REST_NORMAL = "skelmorph_rest_normal"  # CORNER FLOAT_VECTOR: its custom split normals then


# --- the blend's curve and frames -------------------------------------------------------

def curve_at(value, frame, what):
    """(points (n, 3) float64, frames (n - 1, 3, 3)) of scene_of's `value` at a frame: the
    blend's own, Scene.frame's curve_frames, whatever its interpolation, speed, roll or loops."""
    fr, name = live.scene_frame(value, frame, what)
    return fr.curves[name], fr.curve_frames[name]


def blend_curve(blend, frame, fps=24.0):
    """The live blend's curve at a frame (held outside its keys), as its live scene gives it
    (the one live.py keeps: the curve alone; its tube is the live object's TubeBuilder's)."""
    return curve_at(live.live_scene(blend, fps), frame, blend.name)


def rest_curve(blend, fps=24.0):
    """The rest: the live blend's curve at its first key, with the blend's frames."""
    keys = live.live_keys(blend)
    return blend_curve(blend, keys[0][0], fps)


# --- binding ----------------------------------------------------------------------------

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


class Kept:
    """What a bound mesh keeps from frame to frame, so that a frame change computes only what
    it changes (the blend's curve, the positions) and allocates no positions: the world ->
    object transform as (rows R^T, t) or None when it is the identity, and the float64 world
    and float32 object-space positions (V, 3)."""

    def __init__(self, m, count):
        minv = np.linalg.inv(m)
        same = np.array_equal(m, np.eye(4))
        self.to_local = None if same else (minv[:3, :3].T, minv[:3, 3].copy())
        self.world = None if same else np.empty((count, 3), dtype=np.float64)
        self.moved = None if same else np.empty((count, 3), dtype=np.float64)
        self.local = np.empty((count, 3), dtype=np.float32)


def _stored_rest(me):
    """(rest positions, (loop vertices, loop normals) or None) stored when bound, or None."""
    if REST not in me.attributes or len(me.attributes[REST].data) != len(me.vertices):
        return None
    normals = None
    if REST_NORMAL in me.attributes:
        normals = (mesh_data.loop_vertices(me), mesh_data.vectors(me, REST_NORMAL, len(me.loops)))
    return mesh_data.vectors(me, REST, len(me.vertices)), normals


def binding_of(obj, fps):
    """The object's cached (binding, normal binding, loop map, Kept) (bound again when its
    blend, keys, zone or falloff change, or after a .blend is opened)."""
    d = obj.skelmorph_deform
    me = obj.data
    bs = d.blend.skelmorph
    sig = (me.name, len(me.vertices), d.version, d.zone, d.falloff, d.blend.name,
           tuple(getattr(bs, o) for o in OPTIONS),
           tuple((k.frame, k.get("version", 0)) for k in bs.keys), bs.keys_version, fps)
    hit = state.bindings.get(obj.name)
    if hit is not None and hit[0] == sig:
        return hit[1:]
    stored = _stored_rest(me)
    if stored is None:
        raise AddonError("%s: its rest positions are missing (bind it again)" % obj.name)
    m = np.array(d.matrix, dtype=np.float64).reshape(4, 4)
    rest, rest_frames = rest_curve(d.blend, fps)
    bound = make_binding(module.get(), stored[0], stored[1], m, rest, rest_frames, d.zone, d.falloff)
    bound += (Kept(m, len(me.vertices)),)
    state.bindings[obj.name] = (sig,) + bound
    return bound


# --- every frame ------------------------------------------------------------------------

def deformed(obj, frame, fps):
    """(object-space positions (V, 3) float64, loop normals (L, 3) or None) at a frame."""
    d = obj.skelmorph_deform
    vb, nb, inverse, kept = binding_of(obj, fps)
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


def positions32(obj, frame, fps):
    """The object-space positions at a frame, float32 (V, 3): the binding's kept array,
    written in place (AxialBinding.deform(out=)), overwritten by the next frame."""
    d = obj.skelmorph_deform
    vb, _, _, kept = binding_of(obj, fps)
    pts, frames = blend_curve(d.blend, frame, fps)
    try:
        if kept.to_local is None:
            return vb.deform(pts, frames=frames, out=kept.local)
        vb.deform(pts, frames=frames, out=kept.world)
    except module.get().InputError as e:
        raise AddonError(str(e))
    rt, t = kept.to_local
    np.matmul(kept.world, rt, out=kept.moved)
    return np.add(kept.moved, t, out=kept.local)  # computed in float64, rounded once


def refresh(obj, scene):
    """Deforms a bound mesh at the scene's frame (handlers.refresh keeps a failure): its
    positions alone (foreach_set of the kept float32 array, update()) unless its custom
    normals turn too."""
    frame, fps = live.frame_of(scene), live.fps_of(scene)
    d = obj.skelmorph_deform
    if d.turn_normals and binding_of(obj, fps)[1] is not None:
        mesh_data.set_positions(obj.data, *deformed(obj, frame, fps))
    else:
        mesh_data.set_positions(obj.data, positions32(obj, frame, fps))


def is_bound(obj):
    return obj is not None and obj.type == "MESH" and obj.skelmorph_deform.blend is not None


def active_deformed(context):
    obj = context.active_object
    return obj if is_bound(obj) else None


# --- binding and unbinding --------------------------------------------------------------

def rest_of(obj):
    """(object-space rest positions, (loop vertices, loop normals) or None): the stored rest
    of a bound mesh, or the mesh as it is."""
    me = obj.data
    stored = _stored_rest(me)
    if stored is not None:
        return stored
    co = np.empty(3 * len(me.vertices), dtype=np.float32)
    me.vertices.foreach_get("co", co)
    normals = None
    if me.has_custom_normals:
        me.calc_normals_split()
        ln = np.empty(3 * len(me.loops), dtype=np.float32)
        me.loops.foreach_get("normal", ln)
        normals = (mesh_data.loop_vertices(me), ln.reshape(-1, 3).astype(np.float64))
    return co.reshape(-1, 3).astype(np.float64), normals


def bind(obj, blend, rest_local, normals, m, zone, falloff):
    """Stores a checked binding on the mesh: its rest, matrix, zone and falloff."""
    me = obj.data
    mesh_data.store_vectors(me, REST, "POINT", rest_local)
    if normals is not None:
        mesh_data.store_vectors(me, REST_NORMAL, "CORNER", normals[1])
    elif REST_NORMAL in me.attributes:
        me.attributes.remove(me.attributes[REST_NORMAL])
    d = obj.skelmorph_deform
    with state.suspend():
        d.matrix = m.ravel().tolist()
        d.zone, d.falloff = zone, falloff
        d.blend = blend
        d.version += 1


def unbind(obj):
    """The mesh back at its rest (positions and custom normals), the binding removed."""
    me = obj.data
    rest, normals = rest_of(obj)
    d = obj.skelmorph_deform
    d.blend = None
    d.error = ""
    state.bindings.pop(obj.name, None)
    mesh_data.set_positions(me, rest, normals[1] if normals is not None else None)
    for name in (REST, REST_NORMAL):
        if name in me.attributes:
            me.attributes.remove(me.attributes[name])


# --- bake -------------------------------------------------------------------------------

def _obj_text(me, world):
    """An OBJ of the mesh's faces at positions `world` (v, vt of the active UV map, f)."""
    lines = ["# written by skelmorph's Blender add-on", "o " + me.name]
    lines += ["v %r %r %r" % tuple(p) for p in world.tolist()]
    lv = mesh_data.loop_vertices(me) + 1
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


def bake(context, obj, directory):
    """Writes DIR/NAME.toml (the live blend's scene and the mesh's [[deform]]), DIR/keys,
    DIR/meshes/MESH.obj (the rest, world space) and runs it into DIR/out: the mesh's frames
    MESH.####.obj and its point cache MESH.pc2, written by skelmorph run.
    Returns (scene path, output folder, how)."""
    sm = module.get()
    d = live.bake_folder(directory)
    dd = obj.skelmorph_deform
    s = dd.blend.skelmorph
    keys = live.live_keys(dd.blend)
    bscene = context.scene
    fps = live.fps_of(bscene)
    first, last = bake_range(keys, bscene.frame_start, bscene.frame_end)
    name, mname = s.skeleton, safe_name(obj.name)
    rest_local, _ = rest_of(obj)
    m = np.array(dd.matrix, dtype=np.float64).reshape(4, 4)
    for f in range(first, last + 1):  # every frame deforms: refused before anything is written
        deformed(obj, f, fps)
    try:
        for sub in ("meshes", "out"):
            os.makedirs(os.path.join(d, sub), exist_ok=True)
        rel = live.write_keys(d, name, keys)
        mesh_rel = "meshes/%s.obj" % mname
        with open(os.path.join(d, mesh_rel), "w", encoding="utf-8") as f:
            f.write(_obj_text(obj.data, _to_world(m, rest_local)))
        text = scene_toml(name, s, keys, fps, first, last, key_files=rel)
        path = os.path.join(d, name + ".toml")
        text += deform_table(mname, name, mesh_rel, dd.zone, dd.falloff)
        sm.Scene.from_toml(text, name=path, base_dir=d)  # refused before anything is run
        with open(path, "w", encoding="utf-8") as f:
            f.write(text)
    except (OSError, sm.OutputError) as e:
        raise AddonError("bake: %s" % e)
    except sm.InputError as e:
        raise AddonError(str(e))
    out = os.path.join(d, "out")
    live.run_baked(sm, path, out)
    return path, out, "[[deform]]"
