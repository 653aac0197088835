# The screenshot of docs/dcc.md: Blender's window with the add-on's sidebar panel and a
# live blend of a poly, a Bezier and a NURBS curve. Under Xvfb (not part of make dcc-test):
#   blender -b --factory-startup --python-expr \
#     'import bpy; bpy.ops.wm.save_as_mainfile(filepath="/tmp/empty.blend")'
#   LIBGL_ALWAYS_SOFTWARE=1 xvfb-run -s '-screen 0 1280x1000x24' blender --factory-startup \
#     --enable-event-simulate /tmp/empty.blend --python tests/dcc/screenshot.py -- P docs/images/blender-addon.png
# (a file on the command line: no splash screen). P: an install prefix.
import math
import os
import sys

import addon_utils
import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import curves  # noqa: E402  tests/dcc/curves.py

prefix, png = sys.argv[sys.argv.index("--") + 1:][:2]
bpy.context.preferences.filepaths.script_directory = os.path.join(prefix, "share", "skelmorph", "blender")
bpy.utils.refresh_script_paths()
addon_utils.enable("skelmorph_blender", default_set=True, handle_error=None)

scene = bpy.context.scene
for o in list(scene.objects):
    bpy.data.objects.remove(o)
scene.frame_start, scene.frame_end = 1, 48


def add_curve(name, kind, pts, loc):
    o = curves.add_curve(scene.collection, name, kind, pts, loc)
    o.data.bevel_depth = 0.025  # drawn as thin tubes; the keys are their centre lines
    o.select_set(True)
    return o


add_curve("a_segment", "POLY", [(0, 0, 0.25 * i) for i in range(17)], (-3, 0, 0))
add_curve("b_bezier", "BEZIER", [((0, 0, 0), (0, -0.5, -0.5), (0, 0.5, 0.5)),
                                 ((1.0, 1.0, 2.0), (0.2, 1.2, 1.5), (1.8, 0.8, 2.5)),
                                 ((0.0, 0.0, 4.0), (0.8, -0.3, 3.6), (-0.8, 0.3, 4.4))], (0, 0, 0))
add_curve("c_nurbs", "NURBS", [(1.2 * math.cos(1.6 * i), 1.2 * math.sin(1.6 * i), 0.5 * i)
                               for i in range(8)], (3, 0, 0))
bpy.ops.skelmorph.blend_selected(frames="1, 24, 48", name="blend", radius_start=0.18,
                                 radius_end=0.06, caps="round", sides=16)
live = bpy.data.objects["blend"]
live.location = (0, -3.5, 0)
live.skelmorph.tube_object.location = (0, -3.5, 0)
scene.frame_set(12)
bpy.context.view_layer.objects.active = live
live.select_set(True)
bpy.ops.skelmorph.contacts()


def shoot():
    win = bpy.context.window_manager.windows[0]
    for area in win.screen.areas:
        if area.type == "VIEW_3D":
            space = area.spaces.active
            space.show_region_ui = True
            space.shading.type = "SOLID"
            space.overlay.show_floor = True
            region = next(r for r in area.regions if r.type == "WINDOW")
            with bpy.context.temp_override(window=win, area=area, region=region):
                bpy.ops.view3d.view_all()
            ui = next(r for r in area.regions if r.type == "UI")
            # Blender 3.4 has no Python setter for the sidebar's tab: click it (event
            # simulation, --enable-event-simulate). The tabs are on the region's right edge,
            # in registration order: Item, Tool, View, skelmorph.
            tab_x = ui.x + ui.width - 10
            tab_y = ui.y + ui.height - 190 * bpy.context.preferences.view.ui_scale
            win.event_simulate(type="MOUSEMOVE", value="NOTHING", x=int(tab_x), y=int(tab_y))
            win.event_simulate(type="LEFTMOUSE", value="PRESS", x=int(tab_x), y=int(tab_y))
            win.event_simulate(type="LEFTMOUSE", value="RELEASE", x=int(tab_x), y=int(tab_y))
    bpy.app.timers.register(save, first_interval=1.5)


def save():
    win = bpy.context.window_manager.windows[0]
    with bpy.context.temp_override(window=win, screen=win.screen):
        bpy.ops.screen.screenshot(filepath=png)
    print("screenshot", png)
    bpy.ops.wm.quit_blender()


bpy.app.timers.register(shoot, first_interval=1.5)
