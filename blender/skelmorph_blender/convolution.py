# A live blend's convolution preview (docs/dcc.md, "Convolution preview"): with the option
# on, every re-evaluation of the live blend (live.refresh: frame changes, option changes,
# key edits) also makes the convolution surface of its in-between curve at a coarse preview
# voxel, skelmorph.convolve in memory (the library's one path: libvdb's convolve and its
# meshing, what a scene's [[convolution]] makes), and writes it into a mesh object
# NAME_convolution beside the live object (its faces change every frame: all of it is
# written each time, from the module's arrays with foreach_set). Bake writes the scene with a
# [[convolution]] of the same radius at the full voxel. A refusal (a voxel too small for the
# preview's budget) is the live object's error (the panel shows it); the mesh keeps its last
# good shape.
import bpy
import numpy as np

from . import mesh_data, module, state
from .module import AddonError

# The preview's budget of active voxels (skelmorph.convolve max_voxels): a frame of that many
# takes about half a second on 2 cores (docs/performance.md, "Live convolution preview"); a
# smaller voxel is refused at once, naming its estimate, instead of stalling every frame.
PREVIEW_MAX_VOXELS = 4e6


def _changed(self, context):
    """An option changed: the preview object removed when the preview is off, the live
    object evaluated again (handlers.refresh: it writes the preview when on)."""
    if state.suspended() or context is None or context.scene is None:
        return
    from . import handlers  # handlers -> live -> this module: imported when first needed

    if not self.preview:
        remove_object(self)
    handlers.refresh(self.id_data, context.scene)


class SKELMORPH_PG_convolution(bpy.types.PropertyGroup):
    preview: bpy.props.BoolProperty(
        name="Convolution preview", default=False, update=_changed,
        description="Show the convolution surface of the live blend (a mesh object "
                    "NAME_convolution) at the preview voxel, made again on every frame "
                    "change; Bake writes it as the scene's [[convolution]] at the bake voxel")
    radius: bpy.props.FloatProperty(
        name="Radius", default=0.2, min=1e-6, soft_max=10.0, subtype="DISTANCE", update=_changed,
        description="The convolution surface's radius around the curve (world units)")
    preview_voxel: bpy.props.FloatProperty(
        name="Preview voxel", default=0.06, min=1e-4, soft_min=1e-3, soft_max=1.0,
        subtype="DISTANCE", precision=4, update=_changed,
        description="Voxel size of the live preview (world units): coarse enough to stay "
                    "interactive (about radius / 3)")
    voxel: bpy.props.FloatProperty(
        name="Bake voxel", default=0.04, min=1e-4, soft_min=1e-3, soft_max=1.0,
        subtype="DISTANCE", precision=4,
        description="Voxel size of the baked convolution (world units): the scene's "
                    "[[convolution]] voxel")
    object: bpy.props.PointerProperty(type=bpy.types.Object)


def typed(x):
    """A float property's value as typed (Blender keeps float32: 0.05 reads back as
    0.05000000074505806): the shortest decimal of that float32, what the preview uses and
    the bake writes."""
    return float(str(np.float32(x)))


def preview_mesh(pts, c):
    """The preview's skelmorph.Mesh of an in-between (n, 3) with the settings `c` (an
    object's skelmorph_convolution): skelmorph.convolve at the preview voxel and budget."""
    sm = module.get()
    try:
        return sm.convolve(pts, typed(c.radius), typed(c.preview_voxel), max_voxels=PREVIEW_MAX_VOXELS)
    except (sm.InputError, sm.OutputError) as e:
        raise AddonError("convolution preview: %s" % e)


def _preview_object(obj):
    """The live object's preview mesh object, made (linked where the live object is) when it
    has none or it was deleted."""
    c = obj.skelmorph_convolution
    o = c.object
    if o is not None and o.type == "MESH" and o.name in bpy.data.objects:
        return o
    name = obj.name + "_convolution"
    o = bpy.data.objects.new(name, bpy.data.meshes.new(name))
    o["skelmorph_live"] = obj.name  # selecting it shows the live blend's panel
    cols = obj.users_collection
    (cols[0] if cols else bpy.context.scene.collection).objects.link(o)
    c.object = o
    return o


def write(me, mesh):
    """A convolution mesh (skelmorph.Mesh: triangles) into Blender mesh `me`, smooth shaded:
    its vertices and faces replaced (the topology changes from frame to frame)."""
    f = mesh.faces
    n = len(f)
    mesh_data.set_polygons(me, mesh.vertices, f.ravel(), np.arange(0, 3 * n, 3, dtype=np.int32),
                           np.full(n, 3, dtype=np.int32), smooth=True)


def refresh(obj, pts):
    """The live object's preview of its in-between `pts` when on (live.refresh calls it after
    the curve and the tube are written). A refusal raises AddonError: the mesh keeps its
    last good shape."""
    c = obj.skelmorph_convolution
    if not c.preview:
        return
    mesh = preview_mesh(pts, c)
    write(_preview_object(obj).data, mesh)


def remove_object(c):
    """The preview's mesh object and its mesh removed (the preview turned off)."""
    o = c.object
    c.object = None
    if o is None:
        return
    try:
        me = o.data
        bpy.data.objects.remove(o)
        if me is not None and me.users == 0:
            bpy.data.meshes.remove(me)
    except ReferenceError:  # removed already
        pass


def scene_table(obj, name):
    """The [[convolution]] table a bake writes for skeleton `name` (docs/scene-format.md):
    the preview's radius at the bake voxel; "" when the preview is off."""
    c = obj.skelmorph_convolution
    if not c.preview:
        return ""
    return "\n".join(["", "[[convolution]]", 'name = "%s_convolution"' % name,
                      'skeletons = ["%s"]' % name, "radius = %r" % typed(c.radius),
                      "voxel = %r" % typed(c.voxel)]) + "\n"


def draw(layout, obj):
    """The preview's rows in the live blend's panel."""
    c = obj.skelmorph_convolution
    col = layout.column(align=True)
    col.prop(c, "preview")
    sub = col.column(align=True)
    sub.active = c.preview
    sub.prop(c, "radius")
    sub.prop(c, "preview_voxel")
    sub.prop(c, "voxel")


classes = [SKELMORPH_PG_convolution]


def register():
    bpy.types.Object.skelmorph_convolution = bpy.props.PointerProperty(type=SKELMORPH_PG_convolution)


def unregister():
    del bpy.types.Object.skelmorph_convolution
