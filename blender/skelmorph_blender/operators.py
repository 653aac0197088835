# The operators of live blends, blend shapes and deformed meshes (docs/dcc.md). Each checks
# everything (and evaluates once) before it changes Blender's data, and reports a failure
# (never a traceback), leaving nothing it made.
import os
from types import SimpleNamespace

import bpy
import numpy as np

from . import curves, deform, handlers, live, module, panel, props, scene_import, shapes, state
from .module import AddonError
from .scene_text import OPTIONS, checked_weights, parse_frames, safe_name


def error_text(e):
    return str(e) if isinstance(e, AddonError) else "%s: %s" % (type(e).__name__, e)


def remove_made(made):
    """Removes the objects and meshes an operator made (objects first), and their cache."""
    for d in [d for d in made if isinstance(d, bpy.types.Object)] + \
            [d for d in made if not isinstance(d, bpy.types.Object)]:
        try:
            if isinstance(d, bpy.types.Object):
                state.forget(d.name)
                bpy.data.objects.remove(d)
            elif d.users == 0:
                bpy.data.meshes.remove(d)
        except ReferenceError:  # removed already
            pass
    made.clear()


def new_mesh_object(context, name, made):
    me = bpy.data.meshes.new(name)
    made.append(me)
    obj = bpy.data.objects.new(name, me)
    made.append(obj)
    context.collection.objects.link(obj)
    return obj


def add_tube_object(context, obj, made):
    """The live object's tube: a mesh object NAME_tube pointing back at it."""
    tube = new_mesh_object(context, obj.name + "_tube", made)
    tube["skelmorph_live"] = obj.name
    obj.skelmorph.tube_object = tube


def finish_made(obj, scene):
    """Evaluates what an operator made; its error is the operator's."""
    handlers.refresh(obj, scene)
    if obj.skelmorph.error:
        raise AddonError(obj.skelmorph.error)
    return obj


def other_selected(context):
    """Selected objects that are neither curves nor skelmorph's live objects."""
    return [o.name for o in context.selected_objects if o.type != "CURVE" and not o.skelmorph.is_live
            and not o.skelmorph.is_shapes]


class _MakeLive(props.OptionsMixin):
    """An operator that makes (or updates) a live object from the selected curves:
    _checked(context) refuses before anything changes, _make(context, *checked, made) makes
    it (what it made in `made`, removed again on a failure), _done(context, obj, checked)
    reports."""
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        return context.mode == "OBJECT"

    def invoke(self, context, event):
        return context.window_manager.invoke_props_dialog(self, width=360)

    def execute(self, context):
        made = []
        try:
            checked = self._checked(context)
            obj = self._make(context, *checked, made)
        except Exception as e:  # a report, never a traceback; nothing made is left
            remove_made(made)
            self.report({"ERROR"}, error_text(e))
            return {"CANCELLED"}
        return self._done(context, obj, checked)


class SKELMORPH_OT_blend_selected(_MakeLive, bpy.types.Operator):
    """Blend the selected curve objects (keys, in name order, at the given frames) into a
    live skeleton and tube, re-evaluated by skelmorph on every frame change"""
    bl_idname = "skelmorph.blend_selected"
    bl_label = "Blend selected curves"

    frames: bpy.props.StringProperty(
        name="Frames", description="The keys' frames, in the curves' name order, e.g. "
        "'1, 24, 48'; empty: spread over the scene's frame range")
    name: bpy.props.StringProperty(name="Name", default="blend",
                                   description="The live object's (and skeleton's) name")

    def draw(self, context):
        panel.draw_options(self.layout, self, with_frames=True)

    def _checked(self, context):
        """(curves, frames, keys) of the selection, and the live scene they make evaluated
        once: everything refused before any Blender data is made."""
        sm = module.get()
        curves_ = sorted((o for o in context.selected_objects if o.type == "CURVE"), key=lambda o: o.name)
        others = other_selected(context)
        if others:
            raise AddonError("not curve objects: %s (select curve objects only)" % ", ".join(others))
        if len(curves_) < 2:
            raise AddonError("select two or more curve objects (%d selected)" % len(curves_))
        bscene = context.scene
        frames = parse_frames(self.frames, len(curves_), bscene.frame_start, bscene.frame_end)
        keys = [curves.curve_points(context, o) for o in curves_]
        value = live.scene_of(sm, safe_name(self.name), self, list(zip(frames, keys)),
                              live.fps_of(bscene), self.name or "blend")
        live.evaluate_scene(value, bscene.frame_current)
        return curves_, frames, keys

    def _make(self, context, curves_, frames, keys, made):
        obj = new_mesh_object(context, safe_name(self.name), made)
        s = obj.skelmorph
        props.copy_options(s, self)
        with state.suspend():
            s.skeleton = safe_name(obj.name)
            for o, f, pts in zip(curves_, frames, keys):
                k = s.keys.add()
                k.object, k.frame = o, f
                curves.store_points(k, pts)
            s.keys_version = 1
            if self.use_tube:
                add_tube_object(context, obj, made)
            s.is_live = True
        return finish_made(obj, context.scene)

    def _done(self, context, obj, checked):
        curves_, frames, keys = checked
        for o in context.selected_objects:
            o.select_set(False)
        obj.select_set(True)
        context.view_layer.objects.active = obj
        self.report({"INFO"}, "%s: %d keys at frames %s" % (obj.name, len(keys), ", ".join(map(str, frames))))
        return {"FINISHED"}


class _ReadAgain:
    """Re-read: the active object's curves read again (as Blender shows them now), stored
    only when all were read, the object refreshed. find(context) is the object, or None;
    curve_items(obj) its (item, what) pairs."""
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        obj = self.find(context)
        if obj is None:
            self.report({"ERROR"}, "the active object is not " + self.what)
            return {"CANCELLED"}
        try:
            curves.read_again(context, self.curve_items(obj))
        except AddonError as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        obj.skelmorph.keys_version += 1
        handlers.refresh(obj, context.scene)
        if obj.skelmorph.error:
            self.report({"ERROR"}, obj.skelmorph.error)
        return {"FINISHED"}


class SKELMORPH_OT_update_keys(_ReadAgain, bpy.types.Operator):
    """Read the key curves again (as Blender shows them now)"""
    bl_idname = "skelmorph.update_keys"
    bl_label = "Re-read keys"
    what = "a live skelmorph blend"
    find = staticmethod(live.active_live)

    curve_items = staticmethod(curves.key_items)


class SKELMORPH_OT_contacts(bpy.types.Operator):
    """Where a skin passes through itself, over every frame (the active live blend, or the
    last imported scene)"""
    bl_idname = "skelmorph.contacts"
    bl_label = "Self-intersection report"

    def execute(self, context):
        bscene = context.scene
        try:
            sm = module.get()
            obj = live.active_live(context)
            if obj is not None:
                scene = live.live_scene(obj, live.fps_of(bscene))[0]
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


class _FolderOperator:
    """An operator that asks for a folder (Bake)."""
    directory: bpy.props.StringProperty(name="Folder", subtype="DIR_PATH")

    def invoke(self, context, event):
        context.window_manager.fileselect_add(self)
        return {"RUNNING_MODAL"}


class SKELMORPH_OT_bake(_FolderOperator, bpy.types.Operator):
    """Write the active live blend as a skelmorph scene (keys as .xyz files) and run it
    into DIRECTORY/out; optionally import the result"""
    bl_idname = "skelmorph.bake"
    bl_label = "Bake"
    bl_options = {"REGISTER", "UNDO"}

    import_result: bpy.props.BoolProperty(name="Import the result", default=True)

    def execute(self, context):
        obj = live.active_live(context)
        if obj is None:
            self.report({"ERROR"}, "the active object is not a live skelmorph blend")
            return {"CANCELLED"}
        try:
            path, out = live.bake(context, obj, self.directory)
            if self.import_result:
                scene_import.import_scene(context, path, out, run=False)
        except Exception as e:  # a report, never a traceback (the import removes what it made)
            self.report({"ERROR"}, error_text(e))
            return {"CANCELLED"}
        self.report({"INFO"}, "baked %s into %s" % (os.path.basename(path), out))
        return {"FINISHED"}


# --- blend shapes -----------------------------------------------------------------------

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


def _shape_targets(context):
    """(base, targets by name) of the selection: the active curve and the other curves."""
    base = context.active_object
    sel = context.selected_objects
    if base is None or base.type != "CURVE" or base not in sel:
        raise AddonError("the active object must be a selected curve object (the base)")
    others = other_selected(context)
    if others:
        raise AddonError("not curve objects: %s (select curve objects only)" % ", ".join(others))
    targets = sorted((o for o in sel if o.type == "CURVE" and o != base), key=lambda o: o.name)
    if not targets:
        raise AddonError("select one or more target curves besides the active base")
    return base, targets


class SKELMORPH_OT_blend_shapes(_MakeLive, bpy.types.Operator):
    """Blend shapes: the active curve object is the base, the other selected curves are
    targets mixed in by weights (sliders, keyable); run again to update"""
    bl_idname = "skelmorph.blend_shapes"
    bl_label = "Blend shapes"

    name: bpy.props.StringProperty(name="Name", default="",
                                   description="The object's name (empty: BASE_shapes)")

    def draw(self, context):
        self.layout.prop(self, "name")
        panel.draw_options(self.layout, self, skeleton_rows=panel.MIX_SKELETON_ROWS,
                           tube_rows=panel.MIX_TUBE_ROWS)

    def _checked(self, context):
        """(base, targets, their points, the existing object or None, the options and
        weights it will have), the mix at them evaluated: refused before anything changes."""
        base, targets = _shape_targets(context)
        pts = [curves.curve_points(context, o) for o in [base] + targets]
        sm = module.get()
        ident = "shapes:" + base.name
        obj = next((o for o in bpy.data.objects if o.type == "MESH" and o.skelmorph.is_shapes
                    and o.get("skelmorph_id") == ident), None)
        # a new object takes every option; an update the ones given
        opts = SimpleNamespace(**{o: getattr(self, o) if obj is None or self.properties.is_property_set(o)
                                  else getattr(obj.skelmorph, o) for o in OPTIONS})
        kept = {t.name: t.weight for t in obj.skelmorph_shapes} if obj is not None else {}
        w = [kept.get(o.name, 0.0) for o in targets]
        m = shapes.make_mixer(sm, pts, opts)
        shapes.mix(sm, m, opts, checked_weights([o.name for o in targets], w))
        return base, targets, pts, obj, opts, w, m

    def _make(self, context, base, targets, pts, obj, opts, w, m, made):
        if obj is None:
            obj = new_mesh_object(context, safe_name(self.name or base.name + "_shapes"), made)
            obj["skelmorph_id"] = "shapes:" + base.name
        s = obj.skelmorph
        old = [t.name for t in obj.skelmorph_shapes]
        props.copy_options(s, opts)
        with state.suspend():
            s.keys.clear()
            k = s.keys.add()
            k.object = base
            curves.store_points(k, pts[0])
            obj.skelmorph_shapes.clear()
            for o, p, weight in zip(targets, pts[1:], w):
                t = obj.skelmorph_shapes.add()
                t.name, t.object, t.weight = o.name, o, weight
                curves.store_points(t, p)
            s.keys_version += 1
            _remap_fcurves(obj, old)
            if s.use_tube and s.tube_object is None:
                add_tube_object(context, obj, made)
            s.is_shapes = True
        state.mixers[obj.name] = (shapes.signature(obj), m)  # the mixer checked above
        return finish_made(obj, context.scene)

    def _done(self, context, obj, checked):
        base, targets = checked[0], checked[1]
        self.report({"INFO"}, "%s: base %s, %d target(s) %s"
                    % (obj.name, base.name, len(targets), ", ".join(o.name for o in targets)))
        return {"FINISHED"}


class SKELMORPH_OT_update_shapes(_ReadAgain, bpy.types.Operator):
    """Read the base and target curves again (as Blender shows them now)"""
    bl_idname = "skelmorph.update_shapes"
    bl_label = "Re-read shapes"
    what = "a skelmorph blend-shapes object"
    find = staticmethod(shapes.active_shapes)

    curve_items = staticmethod(curves.key_items)


# --- deformed meshes --------------------------------------------------------------------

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


class SKELMORPH_OT_deform_selected(props.ZoneMixin, bpy.types.Operator):
    """The selected mesh objects follow the active live blend on every frame change, bound
    to its curve at its first key (modifiers, materials, UVs kept)"""
    bl_idname = "skelmorph.deform_selected"
    bl_label = "Deform selected mesh along the live blend"
    bl_options = {"REGISTER", "UNDO"}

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
        fps = live.fps_of(context.scene)
        meshes = _selected_meshes(context, blend)
        rest, rest_frames = deform.rest_curve(blend, fps)
        done = []
        for o in meshes:
            rest_local, normals = deform.rest_of(o)
            m = np.array(o.matrix_world, dtype=np.float64)
            if abs(np.linalg.det(m[:3, :3])) < 1e-12:
                raise AddonError("%s: its transform is singular (a zero scale)" % o.name)
            value = deform.make_binding(sm, rest_local, normals, m, rest, rest_frames, self.zone,
                                        self.falloff)
            pts, frames = deform.blend_curve(blend, context.scene.frame_current, fps)
            try:
                value[0].deform(pts, frames=frames)
            except sm.InputError as e:
                raise AddonError("%s: %s" % (o.name, e))
            done.append((o, rest_local, normals, m))
        return blend, done

    def execute(self, context):
        try:
            blend, done = self._checked(context)
        except Exception as e:  # a report, never a traceback; nothing was changed
            self.report({"ERROR"}, error_text(e))
            return {"CANCELLED"}
        for o, rest_local, normals, m in done:
            deform.bind(o, blend, rest_local, normals, m, self.zone, self.falloff)
            handlers.refresh(o, context.scene)
        names = ", ".join(o.name for o, *_ in done)
        self.report({"INFO"}, "%s follow%s %s" % (names, "s" if len(done) == 1 else "", blend.name))
        return {"FINISHED"}


class SKELMORPH_OT_deform_unbind(bpy.types.Operator):
    """The active deformed mesh back at its rest shape, no longer following its blend"""
    bl_idname = "skelmorph.deform_unbind"
    bl_label = "Unbind"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        obj = deform.active_deformed(context)
        if obj is None:
            self.report({"ERROR"}, "the active object is not a mesh following a live blend")
            return {"CANCELLED"}
        deform.unbind(obj)
        return {"FINISHED"}


class SKELMORPH_OT_deform_bake(_FolderOperator, bpy.types.Operator):
    """Write the active deformed mesh's blend as a skelmorph scene with its [[deform]] and run
    it into DIRECTORY/out"""
    bl_idname = "skelmorph.deform_bake"
    bl_label = "Bake deform"

    def execute(self, context):
        obj = deform.active_deformed(context)
        if obj is None:
            self.report({"ERROR"}, "the active object is not a mesh following a live blend")
            return {"CANCELLED"}
        try:
            path, out, how = deform.bake(context, obj, self.directory)
        except Exception as e:  # a report, never a traceback
            self.report({"ERROR"}, error_text(e))
            return {"CANCELLED"}
        self.report({"INFO"}, "baked %s into %s (%s)" % (os.path.basename(path), out, how))
        return {"FINISHED"}


classes = [SKELMORPH_OT_blend_selected, SKELMORPH_OT_update_keys, SKELMORPH_OT_contacts,
           SKELMORPH_OT_bake, SKELMORPH_OT_blend_shapes, SKELMORPH_OT_update_shapes,
           SKELMORPH_OT_deform_selected, SKELMORPH_OT_deform_unbind, SKELMORPH_OT_deform_bake]
