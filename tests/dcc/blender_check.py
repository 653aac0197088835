# Headless Blender as the real client of skelmorph's files (tests/dcc/run.sh runs it):
#   blender -b --factory-startup --python tests/dcc/blender_check.py -- OUT_Z OUT_Y PLY_DIR
# OUT_Z: a run of tests/dcc/scene.toml (Z-up) with previews; OUT_Y: the same run --up y;
# PLY_DIR: the same tube written as t.obj and t.ply. Every check uses Blender's stock
# importers and modifiers only; any failure exits 1.
import math
import os
import sys

import bpy

args = sys.argv[sys.argv.index("--") + 1:]
out_z, out_y, ply_dir = args[0], args[1], args[2]
FIRST, LAST, SAMPLES = 1, 12, 30
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def clear():
    bpy.ops.wm.read_factory_settings(use_empty=True)


def import_obj(path, forward="Y", up="Z"):
    # Blender 3.4's default OBJ importer; skelmorph's data is Z-up (forward Y, up Z).
    before = set(bpy.data.objects)
    bpy.ops.wm.obj_import(filepath=path, forward_axis=forward, up_axis=up)
    new = [o for o in bpy.data.objects if o not in before]
    assert len(new) == 1, "%s: %d objects imported" % (path, len(new))
    return new[0]


def frame(name, f, ext, folder):
    return os.path.join(folder, "%s.%04d.%s" % (name, f, ext))


# 1. The tube as one animated object: the base mesh (frame 1) with the stock Mesh Cache
# modifier on spine_tube.pc2; its evaluated vertices equal each frame file's.
clear()
scene = bpy.context.scene
base = import_obj(frame("spine_tube", FIRST, "obj", out_z))
mod = base.modifiers.new("skelmorph", "MESH_CACHE")
mod.cache_format = "PC2"
mod.filepath = os.path.join(out_z, "spine_tube.pc2")
mod.frame_start = FIRST  # cache sample 0 is the scene's first frame
for f in (1, 4, 9, 12):
    ref = import_obj(frame("spine_tube", f, "obj", out_z))
    scene.frame_set(f)
    depsgraph = bpy.context.evaluated_depsgraph_get()
    evaluated = base.evaluated_get(depsgraph).to_mesh()
    n = len(evaluated.vertices)
    same = n == len(ref.data.vertices) and n > 0
    err = max(((evaluated.vertices[i].co - ref.data.vertices[i].co).length for i in range(n)),
              default=1e9) if same else 1e9
    check(same and err < 1e-5,
          "Mesh Cache (PC2) frame %d: %d vertices, max distance to the frame file %.2g" % (f, n, err))
    base.evaluated_get(depsgraph).to_mesh_clear()
    bpy.data.objects.remove(ref)
mod.cache_format = "MDD"
mod.filepath = os.path.join(out_z, "spine_tube.mdd")
mod.time_mode = "TIME"  # MDD times are frame / fps seconds
mod.frame_start = 0
for f in (3, 12):
    ref = import_obj(frame("spine_tube", f, "obj", out_z))
    scene.frame_set(f)
    depsgraph = bpy.context.evaluated_depsgraph_get()
    evaluated = base.evaluated_get(depsgraph).to_mesh()
    n = len(evaluated.vertices)
    err = max((evaluated.vertices[i].co - ref.data.vertices[i].co).length for i in range(n))
    check(n == len(ref.data.vertices) and err < 1e-4,
          "Mesh Cache (MDD, time mode) frame %d: max distance %.2g" % (f, err))
    base.evaluated_get(depsgraph).to_mesh_clear()
    bpy.data.objects.remove(ref)

# 2. The skeleton curve: every point read, one edge between neighbours.
clear()
curve = import_obj(frame("spine", 6, "obj", out_z))
check(len(curve.data.vertices) == SAMPLES and len(curve.data.edges) == SAMPLES - 1,
      "skeleton OBJ: %d vertices, %d edges (expected %d, %d)"
      % (len(curve.data.vertices), len(curve.data.edges), SAMPLES, SAMPLES - 1))

# 3. Up axis: the Y-up files imported with Blender's default axes (forward -Z, up Y) land
# where the Z-up files do with forward Y, up Z.
for name in ("spine_tube", "spine", "spine_blob"):
    clear()
    z = import_obj(frame(name, 7, "obj", out_z))
    y = import_obj(frame(name, 7, "obj", out_y), forward="NEGATIVE_Z", up="Y")
    n = len(z.data.vertices)
    err = max(((z.matrix_world @ z.data.vertices[i].co) - (y.matrix_world @ y.data.vertices[i].co)).length
              for i in range(n)) if n == len(y.data.vertices) else 1e9
    check(err < 1e-5, "up_axis y: %s imported with Blender's Y-up defaults matches the Z-up file (%.2g)"
          % (name, err))

# 4. Convolution OBJ meshes carry no dummy texture coordinates.
clear()
blob = import_obj(frame("spine_blob", 7, "obj", out_z))
check(len(blob.data.uv_layers) == 0, "convolution OBJ: no UV layer")

# 5. PLY: UVs read (s, t) and continuous across the seam, normals outward and as the OBJ's.
clear()
obj = import_obj(os.path.join(ply_dir, "t.obj"))
bpy.ops.import_mesh.ply(filepath=os.path.join(ply_dir, "t.ply"))
ply = bpy.context.selected_objects[0]
check(len(ply.data.uv_layers) == 1, "PLY: a UV layer")
om, pm = obj.data, ply.data
om.calc_normals_split()


def corners(m, uv):
    # per polygon: its corners as (position rounded, uv rounded), sorted
    out = []
    for p in m.polygons:
        out.append(sorted((tuple(round(c, 5) for c in m.vertices[m.loops[li].vertex_index].co),
                           tuple(round(c, 4) for c in uv.data[li].uv)) for li in p.loop_indices))
    return out


oc, pc = corners(om, om.uv_layers[0]), corners(pm, pm.uv_layers[0])
check(len(oc) == len(pc) and oc == pc, "PLY: every face corner has the OBJ's texture coordinate (%d faces)" % len(pc))
span = max(max(c[1][0] for c in p) - min(c[1][0] for c in p) for p in pc)
width = max(c[1][0] for p in pc for c in p) - min(c[1][0] for p in pc for c in p)
# A seam vertex with one UV would stretch its faces across the whole texture (~11/12 of it);
# the widest faces here are the round caps' tips (half of it).
check(span < 0.75 * width, "PLY: no face spans the texture across the seam (%.3g of %.3g)" % (span, width))
normal_at = {}
for li, loop in enumerate(om.loops):
    normal_at[tuple(round(c, 5) for c in om.vertices[loop.vertex_index].co)] = loop.normal.copy()
worst = 1.0
for v in pm.vertices:
    ref = normal_at.get(tuple(round(c, 5) for c in v.co))
    worst = min(worst, v.normal.dot(ref) if ref is not None else -1.0)
check(worst > math.cos(math.radians(20)),
      "PLY: Blender's vertex normals agree with the OBJ's normals (worst angle %.1f deg)"
      % math.degrees(math.acos(max(-1.0, min(1.0, worst)))))

# 5b. A tube around a closed loop: watertight (every edge on two faces), Euler characteristic
# 0 (a torus), OBJ and PLY corners alike, and v runs on across the loop's seam: no face spans
# the texture's v range (a seam vertex with one v would stretch its strip across all of it).
import bmesh
clear()
lobj = import_obj(os.path.join(ply_dir, "loop.obj"))
bpy.ops.import_mesh.ply(filepath=os.path.join(ply_dir, "loop.ply"))
lply = bpy.context.selected_objects[0]
for name, ob in (("OBJ", lobj), ("PLY", lply)):
    bm = bmesh.new()
    bm.from_mesh(ob.data)
    bmesh.ops.remove_doubles(bm, verts=bm.verts, dist=1e-6)  # PLY's seam copies, merged
    open_edges = sum(1 for e in bm.edges if not e.is_manifold)
    euler = len(bm.verts) - len(bm.edges) + len(bm.faces)
    check(open_edges == 0 and euler == 0,
          "closed loop %s: watertight torus (%d open edges, Euler %d, %d faces)"
          % (name, open_edges, euler, len(bm.faces)))
    bm.free()
loc, lpc = corners(lobj.data, lobj.data.uv_layers[0]), corners(lply.data, lply.data.uv_layers[0])
check(loc == lpc, "closed loop: every PLY face corner has the OBJ's texture coordinate")
vspan = max(max(c[1][1] for c in p) - min(c[1][1] for c in p) for p in lpc)
vwidth = max(c[1][1] for p in lpc for c in p) - min(c[1][1] for p in lpc for c in p)
check(vwidth > 0.99 and vspan < 0.1 * vwidth,
      "closed loop: v runs 0..1 and no face spans the v seam (%.3g of %.3g)" % (vspan, vwidth))

# 6. The VDB sequence: one volume object over every frame, with its velocity grid.
clear()
files = [{"name": os.path.basename(frame("spine_blob", f, "vdb", out_z))} for f in range(FIRST, LAST + 1)]
bpy.ops.object.volume_import(filepath=frame("spine_blob", FIRST, "vdb", out_z), directory=out_z,
                             files=files, use_sequence_detection=True)
vol = bpy.context.selected_objects[0].data
vol.grids.load()
grids = {g.name: g.data_type for g in vol.grids}
check(vol.is_sequence and vol.frame_duration == LAST - FIRST + 1,
      "VDB: one sequence of %d frames" % vol.frame_duration)
check(grids.get("velocity") == "VECTOR_FLOAT" and "density" in grids and "surface" in grids,
      "VDB grids %s" % grids)

# 7. The EXR preview opens as a plain image with pixels; depth and normals in the passes file.
clear()
img = bpy.data.images.load(frame("preview", 6, "exr", out_z))
px = img.pixels[:]
alpha = sum(1 for i in range(3, len(px), 4) if px[i] > 0)
check(len(px) == 4 * img.size[0] * img.size[1] and alpha > 0,
      "EXR: %dx%d RGBA pixels, %d covered" % (img.size[0], img.size[1], alpha))
passes = bpy.data.images.load(frame("preview.passes", 6, "exr", out_z))
passes.pixels[:1]
scene = bpy.context.scene
scene.use_nodes = True
node = scene.node_tree.nodes.new("CompositorNodeImage")
node.image = passes
sockets = [s.name for s in node.outputs if s.enabled]
check(passes.type == "MULTILAYER" and "Depth" in sockets and "Normal" in sockets,
      "passes EXR: %s, compositor sockets %s" % (passes.type, sockets))

print("blender check: %d failure(s)" % len(failures))
sys.exit(1 if failures else 0)
