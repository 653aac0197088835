# The one place that re-evaluates: on every frame change (frame_change_post), on a
# property change (props.py's update callbacks), on an edit of a key curve (live keys:
# depsgraph_update_post) and after undo and redo, refresh(obj) dispatches to the live blend
# (live.py), blend shapes (shapes.py) or a deformed mesh (deform.py), and keeps a failure in
# the object's `error` (shown in the panel) instead of raising into Blender. live, shapes and
# deform import none of each other's refresh, nor this.
import bpy
from bpy.app.handlers import persistent

from . import curves, deform, live, shapes, state
from .module import AddonError


def _settings(obj):
    """(the module that re-evaluates obj, the settings holding its error), or None."""
    if obj is None or obj.type != "MESH":
        return None
    if obj.skelmorph.is_shapes:
        return shapes, obj.skelmorph
    if obj.skelmorph.is_live:
        return live, obj.skelmorph
    if obj.skelmorph_deform.blend is not None:
        return deform, obj.skelmorph_deform
    return None


def _check_keys(obj):
    """A key curve that cannot be read (curves.read_live) stops the object (and a mesh
    following it) at its last good shape until it reads again."""
    src = obj.skelmorph_deform.blend if not (obj.skelmorph.is_live or obj.skelmorph.is_shapes) else obj
    if src is not None:
        e = curves.read_error(curves.key_items(src))
        if e:
            raise AddonError("%s: %s" % (src.name, e))


def refresh(obj, scene):
    """Re-evaluates obj at the scene's frame; never raises (a failure is kept in `error`,
    the meshes keep their last good shape)."""
    what = _settings(obj)
    if what is None:
        return
    evaluator, s = what
    try:
        _check_keys(obj)
        evaluator.refresh(obj, scene)
        if s.error:
            s.error = ""
    except Exception as e:  # called from handlers and property updates: must not raise
        _keep_error(s, e)


def _keep_error(s, e):
    msg = str(e) if isinstance(e, (AddonError, ValueError, OSError)) else "%s: %s" % (type(e).__name__, e)
    if s.error != msg:
        s.error = msg


def _read_keys(obj, changed=None, depsgraph=None):
    """curves.read_live of obj's keys (all when `changed` is None): (read, changed); never
    raises (what is not a reading error is kept in the object's `error`)."""
    try:
        return curves.read_live(bpy.context, curves.key_items(obj), changed, depsgraph)
    except Exception as e:  # a handler must not raise into Blender
        _keep_error(obj.skelmorph, e)
        return 0, False


@persistent
def on_frame_change(scene, depsgraph=None):
    # the live blends and blend shapes first, then the meshes that follow them
    objs = [o for o in scene.objects if o.type == "MESH"]
    for obj in objs:
        if obj.skelmorph.is_live or obj.skelmorph.is_shapes:
            refresh(obj, scene)
    for obj in objs:
        if obj.skelmorph_deform.blend is not None:
            refresh(obj, scene)


def changed_curves(depsgraph):
    """The ID pointers of the curve objects whose shape or place changed in this update,
    and of the curve data changed (depsgraph.updates holds evaluated copies: their
    originals)."""
    changed = set()
    for u in depsgraph.updates:
        i = u.id
        if isinstance(i, bpy.types.Object):
            if i.type == "CURVE" and (u.is_updated_geometry or u.is_updated_transform):
                changed.add(i.original.as_pointer())
        elif isinstance(i, bpy.types.Curve) and u.is_updated_geometry:
            changed.add(i.original.as_pointer())
    return changed


def _users(scene):
    """The scene's live blends and blend-shapes objects."""
    return [o for o in scene.objects if o.type == "MESH" and (o.skelmorph.is_live or o.skelmorph.is_shapes)]


def _refresh_with_followers(scene, objs):
    """objs re-evaluated, then the meshes deformed along one of them."""
    names = {o.name for o in objs}
    for obj in objs:
        refresh(obj, scene)
    for obj in scene.objects:
        b = obj.skelmorph_deform.blend if obj.type == "MESH" else None
        if b is not None and b.name in names:
            refresh(obj, scene)
    state.counts["refreshed"] += len(objs)


@persistent
def on_depsgraph_update(scene, depsgraph):
    """Live keys: the keys whose curve object or curve data changed (a point, a handle, the
    object moved) read again, and the live objects using them re-evaluated at the scene's
    frame. Nothing else is looked at unless a curve changed; the meshes this writes are no
    curves, so its own writes never bring it back."""
    if state.reading():
        return
    state.counts["updates"] += 1
    changed = changed_curves(depsgraph)
    if not changed:
        return
    redo = []
    with state.read_keys():
        for obj in _users(scene):
            read, moved = _read_keys(obj, changed, depsgraph)
            state.counts["keys_read"] += read
            if moved:
                redo.append(obj)
        if redo:
            _refresh_with_followers(scene, redo)


@persistent
def on_load(*args):
    """Loading a file brings back meshes whatever was written last, and objects whose cached
    values (by name and versions) may be another file's: write all, build all again."""
    state.clear()


@persistent
def on_undo_redo(scene, *args):
    """Undo and redo bring back a step's curves, stored keys and meshes, each as it was when
    the step was pushed (a key edit's re-read comes after its push): every key read again
    from its curve as it is now, the caches dropped (versions go back with the step), every
    live object and the meshes following them evaluated again."""
    state.clear()
    with state.read_keys():
        objs = _users(scene)
        for obj in objs:
            _read_keys(obj)
        _refresh_with_followers(scene, objs)


_HANDLERS = (("frame_change_post", on_frame_change), ("depsgraph_update_post", on_depsgraph_update),
             ("undo_post", on_undo_redo), ("redo_post", on_undo_redo), ("load_post", on_load))


def register():
    for where, h in _HANDLERS:
        if h not in getattr(bpy.app.handlers, where):
            getattr(bpy.app.handlers, where).append(h)


def unregister():
    for where, h in _HANDLERS:
        if h in getattr(bpy.app.handlers, where):
            getattr(bpy.app.handlers, where).remove(h)
    state.clear()
