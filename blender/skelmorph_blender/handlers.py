# The one place that re-evaluates: on every frame change (frame_change_post) and on a
# property change (props.py's update callbacks), refresh(obj) dispatches to the live blend
# (live.py), blend shapes (shapes.py) or a deformed mesh (deform.py), and keeps a failure in
# the object's `error` (shown in the panel) instead of raising into Blender. live, shapes and
# deform import none of each other's refresh, nor this.
import bpy
from bpy.app.handlers import persistent

from . import deform, live, shapes, state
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


def refresh(obj, scene):
    """Re-evaluates obj at the scene's frame; never raises (a failure is kept in `error`,
    the meshes keep their last good shape)."""
    what = _settings(obj)
    if what is None:
        return
    evaluator, s = what
    try:
        evaluator.refresh(obj, scene)
        if s.error:
            s.error = ""
    except Exception as e:  # called from handlers and property updates: must not raise
        msg = str(e) if isinstance(e, (AddonError, ValueError, OSError)) else "%s: %s" % (type(e).__name__, e)
        if s.error != msg:
            s.error = msg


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


@persistent
def forget_written(*args):
    """Undo, redo and loading a file bring back meshes whatever was written last: write all."""
    state.written.clear()


_RESET = ("undo_post", "redo_post", "load_post")


def register():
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
    state.clear()
