# bpy.ops.skelmorph.import_scene: a scene's output folder as Blender objects (docs/dcc.md).
# One object per skin: tubes and deformed meshes are the first frame's mesh with the stock
# Mesh Cache modifier on NAME.pc2, convolutions a Volume on the VDB sequence with its velocity
# grid, skeletons an edge mesh with Mesh Cache on NAME.skeleton.pc2 (written here from the
# curve files). One plan/build pair of functions per skin kind (KINDS). Files are read and
# written through the module (skelmorph.scene_files, read_point_cache, read_curve, read_mesh,
# write_point_cache). Objects are found again by their custom properties skelmorph_scene and
# skelmorph_id, so a second import updates them.
import math
import os

import bpy
import numpy as np
from bpy_extras.io_utils import ImportHelper

from . import mesh_data, module
from .module import AddonError
from .scene_text import loop_edges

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
        return mesh_data.mesh_from_file(path, os.path.basename(path))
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


def check_cache(sm, path, points, first, samples):
    """Raises AddonError unless `path` is a whole point cache (skelmorph.read_point_cache) of
    `samples` samples of `points` points from frame `first`: what the Mesh Cache is given."""
    try:
        c = sm.read_point_cache(path)
    except (sm.InputError, OSError) as e:
        raise AddonError(str(e))
    s, n = c.samples.shape[0], c.samples.shape[1]
    if n != points:
        raise AddonError("%s: %d points a frame, its mesh has %d" % (path, n, points))
    if s != samples or c.first != first:
        raise AddonError("%s: %d samples from frame %d; the scene's frames %d-%d need %d from %d"
                         % (path, s, c.first, first, first + samples - 1, samples, first))


# --- one pair of functions per skin kind: what it reads (checked before Blender's data
# changes: plan_KIND(sm, scene, sf, at_first, warnings) -> [item]) and the data it makes
# (build_KIND(sm, item, sf) -> (id, name, data, point cache or None, a write of a file the
# import makes, run once all data is made, or None)). KINDS lists them.

def _require_cache(path):
    if not os.path.isfile(path):
        raise AddonError("missing point cache %s (a chunked run: `skelmorph cache SCENE "
                         "--out DIR` writes it)" % path)


def _plan_cached_meshes(kind, sf, at_first, warnings):
    """Frame meshes of `kind` ('tube', 'deform') with their point caches: (name, first
    frame's file, its format, cache)."""
    caches = {c["name"]: c["path"] for c in sf.caches if c["format"] == "pc2" and c["kind"] == kind}
    items = []
    for name, e in _by_kind(at_first, kind).items():
        if e["ext"] == "stl":
            warnings.append("%s %s: STL meshes have no point cache; skipped" % (kind, name))
            continue
        if kind == "deform" and name not in caches:  # its formats list no "pc2"
            warnings.append("deform %s: its formats write no .pc2, which the import reads "
                            "(add \"pc2\" to them); skipped" % name)
            continue
        pc2 = caches.get(name, os.path.join(sf.out, name + ".pc2"))
        _require_cache(pc2)
        if not os.path.isfile(e["path"]):
            raise AddonError("missing file " + e["path"])
        items.append((name, e["path"], e["ext"], pc2))
    return items


def plan_tubes(sm, scene, sf, at_first, warnings):
    return _plan_cached_meshes("tube", sf, at_first, warnings)


def plan_deforms(sm, scene, sf, at_first, warnings):
    """The deformed meshes with frame files (the first's the base of its Mesh Cache), and
    those that write their cache alone (formats = ["pc2"]): their own mesh file is the base,
    item (name, (mesh file, OBJ object), "source", cache)."""
    items = _plan_cached_meshes("deform", sf, at_first, warnings)
    framed = set(_by_kind(at_first, "deform"))
    for c in sf.caches:
        if c["kind"] != "deform" or c["name"] in framed or c["format"] != "pc2":
            continue
        _require_cache(c["path"])
        items.append((c["name"], (c["mesh"], c["object"]), "source", c["path"]))
    names = {i[0] for i in items} | framed
    for c in sf.caches:
        if c["kind"] == "deform" and c["name"] not in names:
            warnings.append("deform %s: only an .mdd cache, which the import does not read "
                            "(add \"pc2\" to its formats); skipped" % c["name"])
            names.add(c["name"])
    return items


def _build_cached_mesh(kind):
    def build(sm, item, sf):
        name, path, fmt, pc2 = item
        if fmt == "source":  # a deform's own mesh file: its vertices in the cache's order
            me = mesh_data.mesh_from_file(path[0], name, path[1])
        else:
            me = _import_mesh(path, fmt)  # named NAME.####.EXT until it is placed
        check_cache(sm, pc2, len(me.vertices), sf.first, sf.last - sf.first + 1)
        return kind + ":" + name, name, me, pc2, None
    return build


def _skeleton_frames(sm, sf, name, warnings):
    """(points of every frame, edges) of a skeleton's curve files (skelmorph.read_curve: a
    loop comes back with its first point repeated, and is made a loop). One frame when the
    point count changes."""
    frames, edges = [], None
    for f in range(sf.first, sf.last + 1):
        entry = _by_kind(sf.frame(f), "curve")[name]
        try:
            pts = sm.read_curve(entry["path"])
        except (sm.InputError, OSError) as err:
            raise AddonError(str(err))
        pts, e = loop_edges(pts, sm.is_closed(pts))
        if frames and len(pts) != len(frames[0]):
            warnings.append("skeleton %s: its point count changes over the frames; imported as "
                            "frame %d only" % (name, sf.first))
            return frames[:1], edges
        if edges is None:
            edges = e
        frames.append(pts)
    return frames, edges


def plan_skeletons(sm, scene, sf, at_first, warnings):
    return [(name,) + _skeleton_frames(sm, sf, name, warnings) for name in _by_kind(at_first, "curve")]


def build_skeleton(sm, item, sf):
    """The skeleton's edge mesh at the first frame, its frames written as
    NAME.skeleton.pc2 (skelmorph.write_point_cache)."""
    name, frames, edges = item
    pc2 = os.path.join(sf.out, name + ".skeleton.pc2")

    def write():
        try:
            sm.write_point_cache(pc2, np.asarray(frames), first=sf.first)
        except (sm.InputError, sm.OutputError, OSError) as e:
            raise AddonError("writing %s: %s" % (pc2, e))
    return "skeleton:" + name, name, mesh_data.curve_mesh(name, frames[0], edges), pc2, write


def plan_convolutions(sm, scene, sf, at_first, warnings):
    """The convolutions' first .vdb files (their sequences)."""
    vdbs = _by_kind(at_first, "vdb")
    if not vdbs and scene.convolutions:
        warnings.append("convolutions %s: the scene writes no .vdb ([output] vdb = false); "
                        "their mesh sequences are not imported" % ", ".join(scene.convolutions))
    elif vdbs and sf.first < 0:
        warnings.append("convolutions %s: Blender's volume sequences do not load negative "
                        "frame numbers (%s); not imported"
                        % (", ".join(vdbs), os.path.basename(next(iter(vdbs.values()))["path"])))
        vdbs = {}
    for e in vdbs.values():
        if not os.path.isfile(e["path"]):
            raise AddonError("missing file " + e["path"])
    return [(name, e["path"]) for name, e in vdbs.items()]


def build_convolution(sm, item, sf):
    name, path = item
    vol = bpy.data.volumes.new(name)
    vol.filepath = path
    # The velocity grid is chosen among loaded grids: load the first frame's as a single
    # file (a sequence's original data would load frame 0), then the sequence.
    vol.is_sequence = False
    vol.grids.load()
    if sf.velocity not in vol.grids:
        raise AddonError("%s: no grid named %r (%s)" % (path, sf.velocity, vol.grids.error_message
                                                         or "grids: " + ", ".join(g.name for g in vol.grids)))
    vol.velocity_grid = sf.velocity
    vol.is_sequence = True
    vol.frame_duration = sf.last - sf.first + 1
    vol.frame_start = sf.first
    vol.frame_offset = sf.first - 1  # the file of scene frame f is NAME.f.vdb
    vol.sequence_mode = "EXTEND"
    vol.velocity_unit = "SECOND"  # skelmorph writes world units per second at fps
    vol.velocity_scale = 1.0
    return "convolution:" + name, name, vol, None, None


# In the order objects are made: a new skin kind adds its pair here.
KINDS = [(plan_tubes, _build_cached_mesh("tube")), (plan_skeletons, build_skeleton),
         (plan_convolutions, build_convolution), (plan_deforms, _build_cached_mesh("deform"))]


def _plan(sm, scene, sf, warnings):
    """Everything an import reads, checked before Blender's data is changed (the writer's
    names, from skelmorph.scene_files): one list of items per KINDS entry."""
    at_first = sf.frame(sf.first)
    return [plan(sm, scene, sf, at_first, warnings) for plan, _ in KINDS]


def _build(sm, plan, sf):
    """The new meshes and volumes (not yet in any object) and the skeletons' caches written;
    raises AddonError naming the file (the caller removes what was made)."""
    built = [build(sm, item, sf) for (_, build), items in zip(KINDS, plan) for item in items]
    for *_, write in built:
        if write is not None:
            write()
    return [b[:4] for b in built]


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
        built = _build(sm, plan, sf)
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
    bpy.types.TOPBAR_MT_file_import.append(_menu)


def unregister():
    bpy.types.TOPBAR_MT_file_import.remove(_menu)
