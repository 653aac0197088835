# docs/images/deform_snake_sheet.png: the snake of scripts/make_snake_mesh.py following the
# blend of scenes/fig5.toml (a segment coiling into a spiral) at frames 1, 12, 24, 36 and 48:
# top row skelmorph's axial deformation (AxialBinding with the blend's own frames, what the
# add-on's "Deform selected mesh along the live blend" writes), bottom row the same mesh on a
# curve object holding the same in-between through Blender's Curve modifier (Stretch, Bounds
# Clamp). Belly plates pale, back dark: the roll of the body shows. Workbench, headless:
#   PYTHONPATH=build/python blender -b --factory-startup --python tests/dcc/deform_sheet.py -- OUT.png
import math
import os
import sys

import bpy
import mathutils
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import snake  # noqa: E402
import skelmorph  # noqa: E402

out = sys.argv[sys.argv.index("--") + 1]
FRAMES = (1, 12, 24, 36, 48)
DX, DZ = 5.2, 8.5  # spacing of the columns and the rows

bpy.ops.wm.read_homefile(use_empty=True)
sc = bpy.context.scene
col = sc.collection
keys = snake.fig5_keys(skelmorph)
pair = skelmorph.Blender(keys[0][1], keys[1][1], samples=40)
rest, rest_frames = pair.evaluate(0.0, return_frames=True)
pos, uvs, faces, normals = snake.snake_geometry()
binding = skelmorph.AxialBinding(pos, rest, rest_frames=rest_frames)


def material(name, rgb):
    m = bpy.data.materials.new(name)
    m.diffuse_color = (*rgb, 1.0)
    return m


back, belly = material("back", (0.18, 0.32, 0.16)), material("belly", (0.93, 0.86, 0.62))
back2, belly2 = material("back_peer", (0.42, 0.22, 0.12)), material("belly_peer", (0.93, 0.86, 0.62))
# the belly: faces on the -x side of the body (flattened into plates by the script)
centres = np.array([pos[list(f)].mean(axis=0) for f in faces])
is_belly = np.arctan2(centres[:, 1], centres[:, 0]) ** 2 > (0.75 * math.pi) ** 2


def place(obj, mats, shift):
    me = obj.data
    me.materials.clear()
    for m in mats:
        me.materials.append(m)
    me.polygons.foreach_set("material_index", is_belly.astype(np.int32))
    obj.location = shift


def label(col, text, size, at):
    t = bpy.data.objects.new("label", bpy.data.curves.new("label", "FONT"))
    t.data.body, t.data.size = text, size
    t.location, t.rotation_euler = at, (math.pi / 2, 0, 0)  # facing -y, the camera
    t.data.materials.append(ink)
    col.objects.link(t)


ink = material("ink", (0.05, 0.05, 0.05))
base = snake.mesh_object(col, "snake_rest", pos, faces)
base.hide_render = True
for c, f in enumerate(FRAMES):
    pts, frames = pair.evaluate((f - 1) / 47, return_frames=True)
    ours = snake.mesh_object(col, "skelmorph_%d" % f, binding.deform(pts, frames=frames), faces)
    place(ours, (back, belly), (c * DX, 0, 0))
    cobj = snake.poly_curve(col, "inbetween_%d" % f, pts)
    cobj.location = (c * DX, 0, -DZ)
    peer = snake.curve_modifier_copy(col, "curve_modifier_%d" % f, base, cobj)
    place(peer, (back2, belly2), (c * DX, 0, -DZ))
    for row, z in ((0, 0.0), (1, -DZ)):
        label(col, "frame %d" % f, 0.55, (c * DX - 1.1, -3, z - 1.0))
for text, z in (("skelmorph AxialBinding (the add-on's Deform)", 0.0), ("Blender's Curve modifier", -DZ)):
    label(col, text, 0.7, (1.0, -3, z + 5.6))

cam = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
col.objects.link(cam)
cam.data.type, cam.data.ortho_scale = "ORTHO", 27.5
target = mathutils.Vector((2 * DX, 0.0, -DZ / 2 + 1.6))
eye = target + mathutils.Vector((0.0, -30.0, 13.0))
cam.location = eye
cam.rotation_euler = (target - eye).to_track_quat("-Z", "Y").to_euler()
sc.camera = cam
sc.world = bpy.data.worlds.new("white")
sc.world.color = (1.0, 1.0, 1.0)
sc.render.engine = "BLENDER_WORKBENCH"
sc.display.shading.light = "STUDIO"
sc.display.shading.color_type = "MATERIAL"
sc.display.shading.show_cavity = True
sc.display.shading.cavity_type = "WORLD"
sc.display.shading.show_shadows = False
sc.display.shading.background_type = "VIEWPORT"
sc.display.shading.background_color = (1.0, 1.0, 1.0)
sc.render.film_transparent = False
sc.render.resolution_x, sc.render.resolution_y = 1400, 820
sc.render.resolution_percentage = 100
sc.render.image_settings.file_format = "PNG"
sc.render.image_settings.color_mode = "RGB"
sc.render.image_settings.compression = 100
sc.render.filepath = out
bpy.ops.render.render(write_still=True)
print("wrote", out)
