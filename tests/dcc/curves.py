"""Blender curve objects for the headless checks (addon_check.py) and the screenshot
(screenshot.py): one spline of POLY, BEZIER ((point, left handle, right handle) triples) or
NURBS (order 4, endpoints) control points, linked to `collection`."""
import bpy


def add_curve(collection, name, kind, pts, loc=(0, 0, 0), rot=(0, 0, 0), scale=(1, 1, 1),
              res=12):
    cu = bpy.data.curves.new(name, "CURVE")
    cu.dimensions, cu.resolution_u = "3D", res
    sp = cu.splines.new(kind)
    if kind == "BEZIER":
        sp.bezier_points.add(len(pts) - 1)
        for bp, (p, hl, hr) in zip(sp.bezier_points, pts):
            bp.co, bp.handle_left, bp.handle_right = p, hl, hr
    else:
        sp.points.add(len(pts) - 1)
        for cp, p in zip(sp.points, pts):
            cp.co = (*p, 1.0)
        if kind == "NURBS":
            sp.order_u, sp.use_endpoint_u = 4, True
    o = bpy.data.objects.new(name, cu)
    o.location, o.rotation_euler, o.scale = loc, rot, scale
    collection.objects.link(o)
    return o
