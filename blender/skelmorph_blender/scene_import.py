# bpy.ops.skelmorph.import_scene: a scene's output folder as Blender objects (docs/dcc.md).
# One object per skin: tubes are the first frame's mesh with the stock Mesh Cache modifier on
# NAME.pc2, convolutions a Volume on the VDB sequence with its velocity grid, skeletons an
# edge mesh with Mesh Cache on NAME.skeleton.pc2 (written here from the curve files).
# Objects are found again by their custom properties skelmorph_scene and skelmorph_id, so a
# second import updates them.
import math
import os

import bpy
import numpy as np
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


# The datablocks an import may add, removed again when it fails (objects first: they use
# the others), so that a failed import changes nothing in the .blend.
_DATA = ("objects", "meshes", "volumes", "materials", "images", "collections")


class _Added:
    def __init__(self):
        self.before = {k: set(getattr(bpy.data, k)) for k in _DATA}

    def remove(self):
        for k in _DATA:
            data = getattr(bpy.data, k)
            for d in [d for d in data if d not in self.before[k]]:
                data.remove(d)


def _place(context, coll, scene_path, oid, name, data, up):
    """The object of that id with `data` (an existing object gets the new data, its
    materials kept, its old data deleted when nothing else uses it), rotated for the files'
    up axis."""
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
        elif old.users == 0 and isinstance(old, bpy.types.Volume):
            bpy.data.volumes.remove(old)
    data.name = name  # the old data's name, now free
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
        raise AddonError("%s: expected one mesh, the importer made %d objects" % (path, len(new)))
    me = new[0].data
    bpy.data.objects.remove(new[0])
    return me


def _curve_mesh(name, points, edges):
    me = bpy.data.meshes.new(name)
    me.from_pydata(np.asarray(points).tolist(), [tuple(e) for e in edges], [])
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


def output_folder(scene, scene_path, out):
    if out:
        return os.path.abspath(bpy.path.abspath(out))
    folder = scene.folder or "out"
    return os.path.abspath(folder if os.path.isabs(folder) else
                           os.path.join(os.path.dirname(scene_path), folder))


def _by_kind(entries, kind):
    return {e["name"]: e for e in entries if e["kind"] == kind}


def _skeleton_frames(sm, sf, name, first, last, warnings):
    """(points of every frame, edges) of a skeleton's curve files; a loop (OBJ: its vertices
    once; .xyz: the first point repeated) as a loop. One frame when the point count changes."""
    frames, edges = [], None
    for f in range(first, last + 1):
        entry = _by_kind(sf.frame(f), "curve")[name]
        try:
            pts, e = files.read_curve(entry["path"])
        except files.FileError as err:
            raise AddonError(str(err))
        if entry["ext"] == "xyz" and sm.is_closed(pts):
            pts, e = files.loop_edges(pts, True)
        if frames and len(pts) != len(frames[0]):
            warnings.append("skeleton %s: its point count changes over the frames; imported as "
                            "frame %d only" % (name, first))
            return frames[:1], edges
        if edges is None:
            edges = e
        frames.append(pts)
    return frames, edges


def _plan(sm, scene, sf, warnings):
    """Everything an import reads, checked before Blender's data is changed: the tubes' mesh
    files and caches, the skeletons' curves, the convolutions' first .vdb (the writer's
    names, from skelmorph.scene_files)."""
    first, last = sf.first, sf.last
    at_first = sf.frame(first)
    caches = {c["tube"]: c["path"] for c in sf.caches if c["format"] == "pc2"}
    plan = {"tubes": [], "skeletons": [], "convolutions": []}
    for name, e in _by_kind(at_first, "tube").items():
        if e["ext"] == "stl":
            warnings.append("tube %s: STL meshes have no point cache; skipped" % name)
            continue
        pc2 = caches.get(name, os.path.join(sf.out, name + ".pc2"))
        if not os.path.isfile(pc2):
            raise AddonError("missing point cache %s (a chunked run: `skelmorph cache SCENE "
                             "--out DIR` writes it)" % pc2)
        if not os.path.isfile(e["path"]):
            raise AddonError("missing file " + e["path"])
        plan["tubes"].append((name, e["path"], e["ext"], pc2))
    for name in _by_kind(at_first, "curve"):
        frames, edges = _skeleton_frames(sm, sf, name, first, last, warnings)
        plan["skeletons"].append((name, frames, edges))
    vdbs = _by_kind(at_first, "vdb")
    if not vdbs and scene.convolutions:
        warnings.append("convolutions %s: the scene writes no .vdb ([output] vdb = false); "
                        "their mesh sequences are not imported" % ", ".join(scene.convolutions))
    elif vdbs and first < 0:
        warnings.append("convolutions %s: Blender's volume sequences do not load negative "
                        "frame numbers (%s); not imported"
                        % (", ".join(vdbs), os.path.basename(next(iter(vdbs.values()))["path"])))
        vdbs = {}
    for name, e in vdbs.items():
        if not os.path.isfile(e["path"]):
            raise AddonError("missing file " + e["path"])
        plan["convolutions"].append((name, e["path"]))
    return plan


def _volume(name, path, velocity, first, last):
    vol = bpy.data.volumes.new(name)
    vol.filepath = path
    # The velocity grid is chosen among loaded grids: load the first frame's as a single
    # file (a sequence's original data would load frame 0), then the sequence.
    vol.is_sequence = False
    vol.grids.load()
    if velocity not in vol.grids:
        raise AddonError("%s: no grid named %r (%s)" % (path, velocity, vol.grids.error_message
                                                         or "grids: " + ", ".join(g.name for g in vol.grids)))
    vol.velocity_grid = velocity
    vol.is_sequence = True
    vol.frame_duration = last - first + 1
    vol.frame_start = first
    vol.frame_offset = first - 1  # the file of scene frame f is NAME.f.vdb
    vol.sequence_mode = "EXTEND"
    vol.velocity_unit = "SECOND"  # skelmorph writes world units per second at fps
    vol.velocity_scale = 1.0
    return vol


def _build(plan, sf):
    """The new meshes and volumes (not yet in any object) and the skeletons' caches written;
    raises AddonError naming the file (the caller removes what was made)."""
    first, last = sf.first, sf.last
    built = []  # (id, name, data, cache or None)
    for name, path, fmt, pc2 in plan["tubes"]:
        me = _import_mesh(path, fmt)  # named NAME.####.EXT until it is placed
        try:
            files.check_pc2(pc2, len(me.vertices), first, last - first + 1)
        except files.FileError as e:
            raise AddonError(str(e))
        built.append(("tube:" + name, name, me, pc2))
    for name, frames, edges in plan["skeletons"]:
        built.append(("skeleton:" + name, name, _curve_mesh(name, frames[0], edges),
                      os.path.join(sf.out, name + ".skeleton.pc2")))
    for name, path in plan["convolutions"]:
        built.append(("convolution:" + name, name, _volume(name, path, sf.velocity, first, last), None))
    for name, frames, edges in plan["skeletons"]:
        pc2 = os.path.join(sf.out, name + ".skeleton.pc2")
        try:
            files.write_pc2(pc2, frames, first)
        except OSError as e:
            raise AddonError("writing %s: %s" % (pc2, e))
    return built


def _load(sm, scene_path, out, run, threads, warnings):
    """(skelmorph.Scene, skelmorph.scene_files) of a scene, run first with `run`; changes
    nothing in Blender."""
    if not os.path.isfile(scene_path):
        raise AddonError("no scene file " + scene_path)
    try:
        scene = sm.Scene.load(scene_path)
    except (sm.InputError, OSError) as e:
        raise AddonError(str(e))
    out_dir = output_folder(scene, scene_path, out)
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
        sf = sm.scene_files(scene_path, out_dir)
    except (sm.InputError, OSError) as e:
        raise AddonError(str(e))
    return scene, sf


def import_scene(context, filepath, out="", run=True, up_axis="SCENE", contacts=True,
                 threads=0):
    """Returns (objects by id, warnings, report lines). Raises AddonError, having changed
    nothing in Blender: every file is read and checked, and the new data made, before the
    scene's frame range, fps and objects are set."""
    sm = module.get()
    scene_path = os.path.abspath(bpy.path.abspath(filepath))
    warnings, report = [], []
    scene, sf = _load(sm, scene_path, out, run, threads, warnings)
    plan = _plan(sm, scene, sf, warnings)
    added = _Added()
    try:
        built = _build(plan, sf)
        if contacts:
            try:
                report = list(scene.contacts())
            except (sm.InputError, KeyboardInterrupt) as e:
                warnings.append("self-intersection check: %s" % e)
        return _apply(context, scene, sf, scene_path, up_axis, built, contacts, report, warnings)
    except BaseException:
        added.remove()
        raise


def _apply(context, scene, sf, scene_path, up_axis, built, contacts, report, warnings):
    """The checked import into Blender: frame range, fps, the collection, the objects."""
    up = scene.up_axis if up_axis == "SCENE" else up_axis.lower()
    first, last = sf.first, sf.last
    bscene = context.scene
    # Blender's frame range starts at 0 or later; a Mesh Cache or a key may start before.
    bscene.frame_start, bscene.frame_end = max(first, 0), max(last, 0)
    if first < 0:
        warnings.append("frames %d to %d are before Blender's frame range (it starts at 0 at the "
                        "earliest; Preferences > Animation > Allow Negative Frames shows them)"
                        % (first, min(last, -1)))
    set_fps(bscene, scene.fps)
    coll = _collection(context, scene_path)
    made = {}
    for oid, name, data, cache in built:
        obj = _place(context, coll, scene_path, oid, name, data, up)
        if cache:
            mesh_cache(obj, cache, first)
        made[oid] = obj
    lines = ["%s: %d frames (%d-%d), %g fps, up %s, %s" % (
        os.path.basename(scene_path), last - first + 1, first, last, scene.fps, up, sf.out)]
    lines += ["self-intersection: " + c for c in report] if contacts else []
    if contacts and not report:
        lines.append("self-intersection: none")
    lines += ["warning: " + w for w in warnings]
    bscene.skelmorph_last_scene = scene_path
    bscene.skelmorph_last_out = sf.out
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
        except Exception as e:  # never a traceback; the import has removed what it made
            self.report({"ERROR"}, "importing %s: %s: %s" % (self.filepath, type(e).__name__, e))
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
