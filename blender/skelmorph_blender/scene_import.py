# bpy.ops.skelmorph.import_scene: a scene's output folder as Blender objects (docs/dcc.md).
# One object per skin: tubes are the first frame's mesh with the stock Mesh Cache modifier on
# NAME.pc2, convolutions a Volume on the VDB sequence with its velocity grid, skeletons an
# edge mesh with Mesh Cache on NAME.skeleton.pc2 (written here from the curve files).
# Objects are found again by their custom properties skelmorph_scene and skelmorph_id, so a
# second import updates them.
import math
import os
import tomllib

import bpy
from bpy_extras.io_utils import ImportHelper

from . import files, module
from .module import AddonError

ID_KEY, SCENE_KEY = "skelmorph_id", "skelmorph_scene"
MAX_REPORT = 200


def find_object(scene_path, oid):
    for o in bpy.data.objects:
        if o.get(ID_KEY) == oid and o.get(SCENE_KEY) == scene_path:
            return o
    return None


def _collection(context, scene_path):
    for c in bpy.data.collections:
        if c.get(SCENE_KEY) == scene_path:
            break
    else:
        c = bpy.data.collections.new("skelmorph " + os.path.splitext(os.path.basename(scene_path))[0])
        c[SCENE_KEY] = scene_path
    if c not in context.scene.collection.children_recursive:
        context.scene.collection.children.link(c)
    return c


def _place(context, coll, scene_path, oid, name, data, up):
    """The object of that id with `data` (an existing object gets the new data, its
    materials kept), rotated for the files' up axis."""
    obj = find_object(scene_path, oid)
    if obj is not None and (obj.data is None or type(obj.data) is not type(data)):
        bpy.data.objects.remove(obj)
        obj = None
    if obj is None:
        obj = bpy.data.objects.new(name, data)
        obj[ID_KEY], obj[SCENE_KEY] = oid, scene_path
    elif obj.data != data:
        old = obj.data
        if hasattr(old, "materials") and len(data.materials) == 0:
            for m in old.materials:
                data.materials.append(m)
        obj.data = data
        if old.users == 0 and isinstance(old, bpy.types.Mesh):
            bpy.data.meshes.remove(old)
    if context.scene not in obj.users_scene:
        coll.objects.link(obj)
    # Y-up files hold (x, z, -y): +90 degrees about x turns them back into Blender's Z-up.
    obj.rotation_mode = "XYZ"
    obj.rotation_euler = (math.pi / 2 if up == "y" else 0.0, 0.0, 0.0)
    return obj


def _import_mesh(path, fmt):
    """The mesh of a frame file, positions as written (no axis change)."""
    if not os.path.isfile(path):
        raise AddonError("missing file " + path)
    if fmt == "off":
        try:
            verts, faces = files.read_off(path)
        except files.FileError as e:
            raise AddonError(str(e))
        me = bpy.data.meshes.new(os.path.basename(path))
        me.from_pydata(verts.tolist(), [], faces)
        me.validate()
        return me
    before = set(bpy.data.objects)
    try:
        if fmt == "obj":
            bpy.ops.wm.obj_import(filepath=path, forward_axis="Y", up_axis="Z")
        elif fmt == "ply":
            bpy.ops.import_mesh.ply(filepath=path)
        else:
            raise AddonError("%s: %s meshes have no point cache (use obj, ply or off)" % (path, fmt))
    except (RuntimeError, AttributeError) as e:
        raise AddonError("importing %s: %s" % (path, e))
    new = [o for o in bpy.data.objects if o not in before]
    if len(new) != 1 or new[0].type != "MESH":
        for o in new:
            bpy.data.objects.remove(o)
        raise AddonError("%s: expected one mesh, the importer made %d objects" % (path, len(new)))
    me = new[0].data
    bpy.data.objects.remove(new[0])
    return me


def _curve_mesh(name, points, edges):
    me = bpy.data.meshes.new(name)
    me.from_pydata(points.tolist(), edges.tolist(), [])
    return me


def mesh_cache(obj, path, first):
    mod = next((m for m in obj.modifiers if m.type == "MESH_CACHE" and m.name == "skelmorph"), None)
    if mod is None:
        mod = obj.modifiers.new("skelmorph", "MESH_CACHE")
    mod.cache_format = "PC2"
    mod.filepath = path
    mod.time_mode = "FRAME"
    mod.play_mode = "SCENE"
    mod.frame_start = first  # the cache's sample 0 is the scene's first frame
    mod.frame_scale = 1.0
    mod.forward_axis, mod.up_axis, mod.flip_axis = "POS_Y", "POS_Z", set()
    mod.deform_mode = "OVERWRITE"
    mod.interpolation = "LINEAR"
    return mod


def set_fps(scene, fps):
    for base in (1.0, 1.001):
        n = fps * base
        if abs(n - round(n)) < 1e-6 and 1 <= round(n) <= 32767:
            scene.render.fps, scene.render.fps_base = int(round(n)), base
            return
    scene.render.fps, scene.render.fps_base = int(round(fps * 1000)), 1000.0


def _scene_settings(path):
    """What the module does not tell: output formats and per-skin switches (the scene is
    valid TOML once skelmorph has loaded it)."""
    with open(path, "rb") as f:
        t = tomllib.load(f)
    out = t.get("output", {})
    return {
        "curves": out.get("curves", "obj"),
        "meshes": out.get("meshes", "obj"),
        "vdb": out.get("vdb", True),
        "velocity": out.get("velocity", "velocity"),
        "write_curve": {s["name"]: s.get("write_curve", True) for s in t.get("skeleton", [])},
    }


def output_folder(scene, scene_path, out):
    if out:
        return os.path.abspath(bpy.path.abspath(out))
    folder = scene.folder or "out"
    return os.path.abspath(folder if os.path.isabs(folder) else
                           os.path.join(os.path.dirname(scene_path), folder))


def import_scene(context, filepath, out="", run=True, up_axis="SCENE", contacts=True,
                 threads=0):
    """Returns (objects by id, warnings, report lines). Raises AddonError."""
    sm = module.get()
    scene_path = os.path.abspath(bpy.path.abspath(filepath))
    if not os.path.isfile(scene_path):
        raise AddonError("no scene file " + scene_path)
    try:
        scene = sm.Scene.load(scene_path)
    except (sm.InputError, OSError) as e:
        raise AddonError(str(e))
    out_dir = output_folder(scene, scene_path, out)
    warnings, report = [], []
    if run:
        try:
            r = scene.run(out_dir, skip_existing=True, threads=threads or None)
        except (sm.InputError, sm.OutputError, OSError) as e:
            raise AddonError(str(e))
        except KeyboardInterrupt:
            raise AddonError("the run was interrupted")
        warnings += list(r["warnings"])
        if not r["complete"]:
            raise AddonError("the run of %s did not complete in %s" % (scene_path, out_dir))
    elif not os.path.isdir(out_dir):
        raise AddonError("no output folder " + out_dir + " (import with Run on)")
    try:
        settings = _scene_settings(scene_path)
    except (OSError, tomllib.TOMLDecodeError) as e:
        raise AddonError(str(e))
    up = scene.up_axis if up_axis == "SCENE" else up_axis.lower()
    first, last = scene.first, scene.last
    bscene = context.scene
    bscene.frame_start, bscene.frame_end = first, last
    set_fps(bscene, scene.fps)
    coll = _collection(context, scene_path)
    made = {}

    for name in scene.tubes:
        fmt = settings["meshes"]
        if fmt == "stl":
            warnings.append("tube %s: STL meshes have no point cache; skipped" % name)
            continue
        pc2 = os.path.join(out_dir, name + ".pc2")
        if not os.path.isfile(pc2):
            raise AddonError("missing point cache %s (a chunked run: `skelmorph cache SCENE "
                             "--out DIR` writes it)" % pc2)
        me = _import_mesh(files.frame_path(out_dir, name, first, fmt), fmt)
        me.name = name
        obj = _place(context, coll, scene_path, "tube:" + name, name, me, up)
        mesh_cache(obj, pc2, first)
        made["tube:" + name] = obj

    for name in scene.skeletons:
        fmt = settings["curves"]
        if fmt == "none" or not settings["write_curve"].get(name, True):
            continue
        frames = []
        for f in range(first, last + 1):
            try:
                pts, edges = files.read_curve(files.frame_path(out_dir, name, f, fmt))
            except files.FileError as e:
                raise AddonError(str(e))
            if frames and len(pts) != len(frames[0]):
                frames = None
                warnings.append("skeleton %s: its point count changes over the frames; "
                                "imported as frame %d only" % (name, first))
                break
            if not frames:
                base_edges = edges
            frames.append(pts)
        if frames is None:
            pts, base_edges = files.read_curve(files.frame_path(out_dir, name, first, fmt))
            frames = [pts]
        me = _curve_mesh(name, frames[0], base_edges)
        obj = _place(context, coll, scene_path, "skeleton:" + name, name, me, up)
        pc2 = os.path.join(out_dir, name + ".skeleton.pc2")
        try:
            files.write_pc2(pc2, frames, first)
        except OSError as e:
            raise AddonError("writing %s: %s" % (pc2, e))
        mesh_cache(obj, pc2, first)
        made["skeleton:" + name] = obj

    if not settings["vdb"] and scene.convolutions:
        warnings.append("convolutions %s: the scene writes no .vdb ([output] vdb = false); "
                        "their mesh sequences are not imported" % ", ".join(scene.convolutions))
    if settings["vdb"]:
        for name in scene.convolutions:
            path = files.frame_path(out_dir, name, first, "vdb")
            if not os.path.isfile(path):
                raise AddonError("missing file " + path)
            oid = "convolution:" + name
            obj = find_object(scene_path, oid)
            vol = obj.data if obj is not None and isinstance(obj.data, bpy.types.Volume) \
                else bpy.data.volumes.new(name)
            vol.filepath = path
            # The velocity grid is chosen among loaded grids: load the first frame's as a
            # single file (a sequence's original data would load frame 0), then the sequence.
            vol.is_sequence = False
            vol.grids.load()
            if settings["velocity"] not in vol.grids:
                raise AddonError("%s: no grid named %r (%s)" % (path, settings["velocity"],
                                 vol.grids.error_message or "grids: " + ", ".join(g.name for g in vol.grids)))
            vol.velocity_grid = settings["velocity"]
            vol.is_sequence = True
            vol.frame_duration = last - first + 1
            vol.frame_start = first
            vol.frame_offset = first - 1  # the file of scene frame f is NAME.f.vdb
            vol.sequence_mode = "EXTEND"
            vol.velocity_unit = "SECOND"  # skelmorph writes world units per second at fps
            vol.velocity_scale = 1.0
            obj = _place(context, coll, scene_path, oid, name, vol, up)
            made[oid] = obj

    if contacts:
        try:
            report = list(scene.contacts())
        except (sm.InputError, KeyboardInterrupt) as e:
            warnings.append("self-intersection check: %s" % e)
    lines = ["%s: %d frames (%d-%d), %g fps, up %s, %s" % (
        os.path.basename(scene_path), last - first + 1, first, last, scene.fps, up, out_dir)]
    lines += ["self-intersection: " + c for c in report] if contacts else []
    if contacts and not report:
        lines.append("self-intersection: none")
    lines += ["warning: " + w for w in warnings]
    bscene.skelmorph_last_scene = scene_path
    bscene.skelmorph_last_out = out_dir
    bscene.skelmorph_report = "\n".join(lines[:MAX_REPORT])
    return made, warnings, report


class SKELMORPH_OT_import_scene(bpy.types.Operator, ImportHelper):
    """Run a skelmorph scene (missing frames only) and load its tubes, skeletons and
    convolution volumes as animated objects (re-importing updates them)"""
    bl_idname = "skelmorph.import_scene"
    bl_label = "Import skelmorph scene"
    bl_options = {"REGISTER", "UNDO"}

    filename_ext = ".toml"
    filter_glob: bpy.props.StringProperty(default="*.toml", options={"HIDDEN"})
    out: bpy.props.StringProperty(
        name="Output folder", subtype="DIR_PATH",
        description="Where the scene's files are (or are written); empty: the scene's "
                    "[output] folder, relative to the scene file")
    run: bpy.props.BoolProperty(
        name="Run", default=True,
        description="Run the scene first (frames already written and current are kept); "
                    "off: use the output folder as it is")
    up_axis: bpy.props.EnumProperty(
        name="Files' up axis", default="SCENE",
        items=[("SCENE", "Scene", "The scene's [output] up_axis"),
               ("Z", "Z", "Files written Z-up (Blender's)"),
               ("Y", "Y", "Files written Y-up (run --up y): rotated back by +90 degrees about X")])
    contacts: bpy.props.BoolProperty(
        name="Self-intersection report", default=True,
        description="List where a skin passes through itself, over every frame")
    threads: bpy.props.IntProperty(name="Threads", default=0, min=0,
                                   description="Threads of the run (0: all cores)")

    def execute(self, context):
        try:
            made, warnings, report = import_scene(context, self.filepath, self.out, self.run,
                                                  self.up_axis, self.contacts, self.threads)
        except AddonError as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        for w in warnings[:10]:
            self.report({"WARNING"}, w)
        if report:
            self.report({"WARNING"}, "%d self-intersection(s): see the skelmorph panel" % len(report))
        self.report({"INFO"}, "skelmorph: %d object(s) from %s" % (len(made), os.path.basename(self.filepath)))
        return {"FINISHED"}


def _menu(self, context):
    self.layout.operator(SKELMORPH_OT_import_scene.bl_idname, text="skelmorph scene (.toml)")


classes = [SKELMORPH_OT_import_scene]


def register():
    S = bpy.types.Scene
    S.skelmorph_last_scene = bpy.props.StringProperty(name="Scene file", subtype="FILE_PATH")
    S.skelmorph_last_out = bpy.props.StringProperty(name="Output folder", subtype="DIR_PATH")
    S.skelmorph_report = bpy.props.StringProperty(name="Report")
    bpy.types.TOPBAR_MT_file_import.append(_menu)


def unregister():
    bpy.types.TOPBAR_MT_file_import.remove(_menu)
    for p in ("skelmorph_last_scene", "skelmorph_last_out", "skelmorph_report"):
        delattr(bpy.types.Scene, p)
