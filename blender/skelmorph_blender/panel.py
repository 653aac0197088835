# The sidebar panel: 3D Viewport > Sidebar (N) > skelmorph.
import bpy

from . import convolution, deform, live, module, shapes
from .scene_text import MIX_OPTIONS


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
# The rows of the options a mix takes (scene_text.MIX_OPTIONS; the tube's rotation is a
# scene's over time: not a mix's).
MIX_SKELETON_ROWS = [r for r in SKELETON_ROWS if r[0] in MIX_OPTIONS]
MIX_TUBE_ROWS = [r for r in TUBE_ROWS if r[0] != "rotation"]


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
        _row(sub, s, "uv_map", "UV map")


def draw_deform(layout, context):
    """The deform box of the main panel: the button, and the active deformed mesh's state."""
    box = layout.box()
    box.label(text="Deform meshes", icon="MOD_SIMPLEDEFORM")
    box.operator("skelmorph.deform_selected", text="Deform selected mesh along the live blend",
                 icon="MOD_CURVE")
    obj = deform.active_deformed(context)
    if obj is None:
        return
    d = obj.skelmorph_deform
    box.label(text="%s follows %s" % (obj.name, d.blend.name), icon="LINKED")
    if d.error:
        box.label(text=d.error[:120], icon="ERROR")
    col = box.column(align=True)
    col.prop(d, "zone")
    col.prop(d, "falloff")
    if deform.REST_NORMAL in obj.data.attributes:
        col.prop(d, "turn_normals")
    row = box.row(align=True)
    row.operator("skelmorph.deform_unbind", icon="UNLINKED")
    row.operator("skelmorph.deform_bake", icon="EXPORT")


class _Sidebar:
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "skelmorph"


class _ObjectPanel(_Sidebar):
    """A panel of the active live object that find(context) gives (None: no panel)."""

    @classmethod
    def poll(cls, context):
        return cls.find(context) is not None

    def draw(self, context):
        obj = self.find(context)
        draw_header(self.layout, obj)
        self.draw_object(self.layout, obj, obj.skelmorph)


class SKELMORPH_PT_main(_Sidebar, bpy.types.Panel):
    bl_label = "skelmorph"

    def draw(self, context):
        layout = self.layout
        bscene = context.scene
        box = layout.box()
        box.label(text="Scene", icon="FILE")
        box.operator("skelmorph.import_scene", icon="IMPORT")
        if bscene.skelmorph_last_scene:
            row = box.row()
            row.operator_context = "EXEC_DEFAULT"  # the last scene and folder, no file browser
            op = row.operator("skelmorph.import_scene", text="Re-import", icon="FILE_REFRESH")
            op.filepath, op.out = bscene.skelmorph_last_scene, bscene.skelmorph_last_out
            box.label(text=bpy.path.basename(bscene.skelmorph_last_scene))
        box = layout.box()
        box.label(text="Blend curves", icon="CURVE_DATA")
        n = sum(1 for o in context.selected_objects if o.type == "CURVE")
        box.operator("skelmorph.blend_selected", text="Blend %d selected curves" % n
                     if n else "Blend selected curves", icon="MOD_CURVE").frames = ""
        box.operator("skelmorph.blend_shapes", text="Blend shapes (active = base)", icon="SHAPEKEY_DATA")
        draw_deform(layout, context)
        try:
            module.get()
        except module.AddonError:
            layout.label(text="skelmorph module not found (see the add-on's preferences)", icon="ERROR")


def draw_header(layout, obj):
    """A live object's panel header: its name and the first lines of its last error."""
    layout.label(text=obj.name, icon="OUTLINER_OB_MESH")
    if obj.skelmorph.error:
        for i, line in enumerate(obj.skelmorph.error.split("\n")[:4]):
            layout.label(text=line, icon="ERROR" if i == 0 else "BLANK1")


class SKELMORPH_PT_live(_ObjectPanel, bpy.types.Panel):
    bl_label = "Live blend"
    find = staticmethod(live.active_live)

    @staticmethod
    def draw_object(layout, obj, s):
        col = layout.column(align=True)
        col.label(text="Keys")
        for k in s.keys:
            row = col.row(align=True)
            row.prop(k, "frame", text="")
            row.label(text=k.object.name if k.object else "(curve removed)")
        row = layout.row(align=True)
        row.operator("skelmorph.update_keys", text="Re-read", icon="FILE_REFRESH")
        row.operator("skelmorph.bake", icon="EXPORT")
        draw_options(layout, s)
        convolution.draw(layout, obj)


class SKELMORPH_PT_shapes(_ObjectPanel, bpy.types.Panel):
    bl_label = "Blend shapes"
    find = staticmethod(shapes.active_shapes)

    @staticmethod
    def draw_object(layout, obj, s):
        col = layout.column(align=True)
        base = s.keys[0].object if len(s.keys) else None
        w = shapes.weights(obj)
        col.label(text="Base %s: %.3f" % (base.name if base else "(curve removed)", w[0]))
        for t in obj.skelmorph_shapes:  # right-click a slider: Insert Keyframe
            col.prop(t, "weight", text=t.name if t.object else t.name + " (curve removed)", slider=True)
        layout.operator("skelmorph.update_shapes", text="Re-read", icon="FILE_REFRESH")
        draw_options(layout, s, skeleton_rows=MIX_SKELETON_ROWS, tube_rows=MIX_TUBE_ROWS)


class SKELMORPH_PT_report(_Sidebar, bpy.types.Panel):
    bl_label = "Self-intersection report"

    def draw(self, context):
        layout = self.layout
        layout.operator("skelmorph.contacts", text="Check", icon="VIEWZOOM")
        for line in context.scene.skelmorph_report.split("\n")[:40]:
            if line:
                layout.label(text=line, icon="ERROR" if "self-intersection: none" not in line
                             and line.startswith(("self-intersection", "warning")) else "NONE")


classes = [SKELMORPH_PT_main, SKELMORPH_PT_live, SKELMORPH_PT_shapes, SKELMORPH_PT_report]
