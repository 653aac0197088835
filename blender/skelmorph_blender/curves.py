# Curve objects as key curves: the points Blender shows (evaluated), stored on a key and
# read back.
import bpy
import numpy as np

from .scene_text import AddonError, ordered_path


class NotEvaluated(AddonError):
    """A curve object Blender does not evaluate (disabled in viewports, its collection
    excluded): nothing to read, which is no fault of the curve."""


def _centre_line_copy(context, obj):
    """A temporary copy of a bevelled, extruded or filled curve object without them (the key
    is the centre line), or None when it has none."""
    data = obj.data
    if not (data.bevel_depth > 0 or data.extrude > 0 or data.bevel_object is not None
            or (data.dimensions == "2D" and data.fill_mode != "NONE")):
        return None
    tmp_data = data.copy()
    tmp_data.bevel_depth, tmp_data.extrude, tmp_data.bevel_object = 0.0, 0.0, None
    if tmp_data.dimensions == "2D":
        tmp_data.fill_mode = "NONE"
    tmp = obj.copy()
    tmp.data = tmp_data
    context.scene.collection.objects.link(tmp)
    return tmp


def _chain_order(n, ed):
    """ordered_path's order, found without a loop over the vertices, when the edges are
    Blender's for one spline (a chain 0-1, 1-2, ..., and for a cyclic one the edge back to
    0 last): live keys read a key on every edit. None for any other edge list."""
    if n < 3 or len(ed) not in (n - 1, n):
        return None
    i = np.arange(n - 1)
    if not (np.array_equal(ed[:n - 1, 0], i) and np.array_equal(ed[:n - 1, 1], i + 1)):
        return None
    if len(ed) == n - 1:
        return np.arange(n)
    if sorted(ed[n - 1].tolist()) == [0, n - 1]:
        return np.append(np.arange(n), 0)
    return None


def curve_points(context, obj, depsgraph=None):
    """The curve as Blender shows it (evaluated depsgraph: resolution, modifiers, shape
    keys, animation), in world space: an (n, 3) float64 array. Bevel, extrusion and 2D
    fill are left out (the key is the centre line). `depsgraph`: an evaluated one to read
    from (a depsgraph handler's; default, and for a centre-line copy, the context's)."""
    if obj.type != "CURVE":
        raise AddonError("%s is a %s, not a curve object" % (obj.name, obj.type.lower()))
    tmp = _centre_line_copy(context, obj)
    try:
        if tmp is not None or depsgraph is None:
            depsgraph = context.evaluated_depsgraph_get()
        ev = (tmp or obj).evaluated_get(depsgraph)
        if tmp is None and _points_as_evaluated(obj, ev):
            return _poly_points(ev)
        return _mesh_points(obj, ev)
    finally:
        if tmp is not None:
            d = tmp.data
            bpy.data.objects.remove(tmp)
            bpy.data.curves.remove(d)


def _mesh_points(obj, ev):
    """curve_points of the evaluated curve object ev (of obj, or of its centre-line copy),
    read from the mesh Blender makes of it (to_mesh), its vertices ordered along its edges."""
    me = ev.to_mesh()
    try:
        if me is None:
            raise NotEvaluated("%s is not evaluated (disabled in viewports, or its collection "
                               "excluded): enable it to read it" % obj.name)
        if len(me.vertices) < 2:
            raise AddonError("%s: its evaluated curve has fewer than 2 points" % obj.name)
        if len(me.polygons):
            raise AddonError("%s: evaluates to a surface (%d faces)" % (obj.name, len(me.polygons)))
        n = len(me.vertices)
        co = np.empty(3 * n, dtype=np.float32)
        me.vertices.foreach_get("co", co)
        # uint32, Blender's own type, is read at once (int32 one by one: 25 times slower)
        ed = np.empty(2 * len(me.edges), dtype=np.uint32)
        me.edges.foreach_get("vertices", ed)
        m = np.array(ev.matrix_world, dtype=np.float64)
    finally:
        ev.to_mesh_clear()
    order = _chain_order(n, ed.reshape(-1, 2))
    if order is None:
        order = ordered_path(n, ed.reshape(-1, 2).tolist(), obj.name)
    local = co.reshape(-1, 3).astype(np.float64)[order]
    return local @ m[:3, :3].T + m[:3, 3]


def _points_as_evaluated(obj, ev):
    """Whether the evaluated curve's spline points are the points Blender shows (the mesh
    to_mesh makes of it, vertex for vertex, bit for bit): one 3D poly spline, visible (so
    evaluated: one disabled in viewports keeps a stale evaluated copy), nothing that moves
    its points after animation (no modifier or hook, no shape key, a parent only of the kinds
    that move the object alone). Read
    so, a key's edit skips to_mesh (0.7 ms at 1e4 points)."""
    if not (ev.is_evaluated and obj.visible_get()) or obj.modifiers or obj.data.shape_keys is not None:
        return False
    if obj.parent is not None and obj.parent_type not in {"OBJECT", "VERTEX", "VERTEX_3", "BONE"}:
        return False  # a deforming parent: a lattice, an armature, a curve (a file's Curve Deform)
    splines = ev.data.splines
    return (obj.data.dimensions == "3D" and len(splines) == 1 and splines[0].type == "POLY"
            and len(splines[0].points) >= (3 if splines[0].use_cyclic_u else 2))


def _poly_points(ev):
    """curve_points of a curve read as _points_as_evaluated allows: its poly spline's points
    (a cyclic one closed by its first point), in world space."""
    sp = ev.data.splines[0]
    n = len(sp.points)
    co = np.empty(4 * n, dtype=np.float32)
    sp.points.foreach_get("co", co)
    local = co.reshape(-1, 4)[:, :3].astype(np.float64)
    if sp.use_cyclic_u:  # to_mesh's loop: its edge back to the first point
        local = np.vstack([local, local[:1]])
    m = np.array(ev.matrix_world, dtype=np.float64)
    return local @ m[:3, :3].T + m[:3, 3]


def store_points(item, pts):
    """A key's (or target's) points, as the ID property "points", its version counted (a
    read error of it, read_live's, cleared). Points of the same count are written into the
    property's own array (a new array property costs 0.6 ms at 1e4 points, a key's edit)."""
    if "error" in item:
        del item["error"]
    flat = np.ascontiguousarray(pts, dtype=np.float64).ravel()
    held = _doubles(item.get("points"))
    if held is not None and held.shape == flat.shape:
        held[:] = flat
    else:
        item["points"] = flat  # a double array
    item["version"] = item.get("version", 0) + 1


def _doubles(prop):
    """A writable float64 view of an ID property double array, else None."""
    try:
        view = memoryview(prop)
    except TypeError:
        return None
    return np.asarray(view) if view.format == "d" and not view.readonly and view.ndim == 1 else None


def stored_array(pts):
    """An ID property array of points as a flat float64 copy (read through its buffer: no
    Python list; a copy, since the property's memory goes with the property)."""
    return np.array(pts, dtype=np.float64)


def stored_points(item, what, hint="Re-read"):
    """An item's stored points (n, 3) float64; AddonError naming `what` when it has none."""
    pts = item.get("points")
    if pts is None or len(pts) < 6:
        raise AddonError("%s has no points (%s)" % (what, hint))
    return stored_array(pts).reshape(-1, 3)


def read_again(context, items):
    """Every (item, what) whose curve object is read again, stored only when all were read:
    a failure changes none."""
    read = []
    for item, what in items:
        if item.object is None:
            raise AddonError("%s has lost its curve object" % what)
        read.append((item, curve_points(context, item.object)))
    for item, pts in read:
        store_points(item, pts)


def key_items(obj):
    """[(item, what)]: the items holding a live object's curves and their points (a live
    blend's keys; a blend-shapes object's base and targets), for messages."""
    s = obj.skelmorph
    if s.is_shapes:
        base = [(s.keys[0], "the base")] if len(s.keys) else []
        return base + [(t, "target " + t.name) for t in obj.skelmorph_shapes]
    return [(k, "the key at frame %d" % k.frame) for k in s.keys]


def read_live(context, items, changed=None, depsgraph=None):
    """Live keys (handlers.py): each (item, what) whose curve object is in `changed` (a
    set of ID pointers, the objects' and their curve data's; None: every item) read again,
    each for itself: its points stored when they differ from the stored ones (the version
    counted), a curve that cannot be read kept as the item's "error" (its points as they
    were) until it reads again; a curve Blender does not evaluate (disabled in viewports)
    left as it was read. (the number of items read, whether a points or an error
    changed)."""
    any_change, read = False, 0
    for item, what in items:
        o = item.object
        if o is None or (changed is not None and o.as_pointer() not in changed
                         and (o.data is None or o.data.as_pointer() not in changed)):
            continue
        read += 1
        try:
            pts = curve_points(context, o, depsgraph)
        except NotEvaluated:  # hidden from the depsgraph: the key stays as it was read
            continue
        except AddonError as e:
            msg = "%s: %s" % (what, e)
            if item.get("error") != msg:
                item["error"], any_change = msg, True
            continue
        if "error" in item:
            del item["error"]
            any_change = True
        old = item.get("points")
        if old is None or len(old) != pts.size or not np.array_equal(stored_array(old), pts.ravel()):
            store_points(item, pts)
            any_change = True
    return read, any_change


def read_error(items):
    """The first item's read error (read_live), or ""."""
    for item, what in items:
        e = item.get("error")
        if e:
            return e
    return ""
