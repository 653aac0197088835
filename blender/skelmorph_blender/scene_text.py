# The scene text a live object is (docs/scene-format.md), and the other rules of the add-on
# that need no Blender: frame lists, object names, weights, the order of a curve's vertices.
# bpy-free, so that it reads (and can be tried) without Blender.
import math
import re


class AddonError(Exception):
    """A message for the user (operators report it; never a traceback)."""

# The live object's option attributes -> the scene's [[skeleton]] / [[tube]] keys that they
# write (the enum options' names come from skelmorph.option_names: props.py).
SKELETON_KEYS = {"method": "method", "frame_type": "frame", "roll": "roll",
                 "interpolation": "interpolation", "twist_mode": "twist_mode",
                 "self_intersection": "self_intersection", "samples": "samples", "speed": "speed"}
TUBE_KEYS = {"radius_start": "radius", "radius_end": "radius", "sides": "sides",
             "profile": "profile", "rotation": "rotation", "caps": "caps",
             "cap_rings": "cap_rings", "uv": "uv", "limit_radius": "limit_radius"}
OPTIONS = list(SKELETON_KEYS) + ["use_tube"] + list(TUBE_KEYS)
# The options a mix of blend shapes takes (interpolation, speed, self-intersection and the
# tube's rotation are a scene's over time: not a mix's).
MIX_OPTIONS = ["method", "frame_type", "roll", "twist_mode", "samples"]


def safe_name(name):
    return re.sub(r"[^A-Za-z0-9_-]", "_", name) or "blend"


def _num(x):
    return repr(float(x))


def _points_toml(p):
    return "[" + ", ".join("[%s, %s, %s]" % (_num(a), _num(b), _num(c)) for a, b, c in p) + "]"


def tube_options(s, mix=False):
    """The [[tube]] options of `s` (TUBE_KEYS' attributes) as the module's TubeBuilder and a
    scene's table take them, one rule for both (the live tube and Bake): the radius a number,
    or a field [(position, value)] from radius_start at 0 to radius_end at 1 when they differ.
    `mix`: a blend-shapes object's, without rotation (a scene's over time, not a mix's:
    MIX_OPTIONS)."""
    r0, r1 = float(s.radius_start), float(s.radius_end)
    o = {"radius": r0 if r0 == r1 else [(0.0, r0), (1.0, r1)], "sides": s.sides,
         "profile": s.profile, "rotation": float(s.rotation), "caps": s.caps,
         "cap_rings": s.cap_rings, "uv": s.uv, "limit_radius": bool(s.limit_radius)}
    if mix:
        del o["rotation"]
    return o


def _tube_lines(name, s):
    o = tube_options(s)
    r = o["radius"]
    radius = _num(r) if not isinstance(r, list) else \
        "{ positions = [%s], values = [%s] }" % (", ".join("%d" % p for p, _ in r),
                                                 ", ".join(_num(v) for _, v in r))
    return ["", "[[tube]]", 'name = "%s_tube"' % name, 'skeleton = "%s"' % name,
            "radius = " + radius, "sides = %d" % o["sides"], 'profile = "%s"' % o["profile"],
            "rotation = %s" % _num(o["rotation"]), 'caps = "%s"' % o["caps"],
            "cap_rings = %d" % o["cap_rings"], 'uv = "%s"' % o["uv"],
            "limit_radius = %s" % ("true" if o["limit_radius"] else "false")]


def scene_toml(name, s, keys, fps, first, last, key_files=None):
    """The scene text of a skeleton `name` with keys [(frame, points)] and the options of
    `s` (an object with the OPTIONS attributes); with key_files [path], keys are files."""
    lines = ["# written by skelmorph's Blender add-on", "version = 1", "",
             "[timeline]", "fps = %s" % _num(fps), "frames = [%d, %d]" % (first, last), "",
             "[[skeleton]]", 'name = "%s"' % name]
    if s.samples:
        lines.append("samples = %d" % s.samples)
    lines += ['method = "%s"' % s.method, 'frame = "%s"' % s.frame_type, 'roll = "%s"' % s.roll,
              'interpolation = "%s"' % s.interpolation, 'twist_mode = "%s"' % s.twist_mode,
              'self_intersection = "%s"' % s.self_intersection]
    if abs(s.speed - 1.0) > 1e-12:
        lines.append("speed = %s" % _num(s.speed))
    for i, (frame, pts) in enumerate(keys):
        lines += ["  [[skeleton.key]]", "  frame = %d" % frame]
        lines.append('  file = "%s"' % key_files[i] if key_files else "  points = " + _points_toml(pts))
    if s.use_tube:
        lines += _tube_lines(name, s)
    return "\n".join(lines) + "\n"


def deform_table(name, skeleton, mesh_file, zone, falloff):
    """The scene's [[deform]] table (docs/scene-format.md)."""
    lines = ["", "[[deform]]", 'name = "%s"' % name, 'skeleton = "%s"' % skeleton,
             'mesh = "%s"' % mesh_file, "rest = 0"]
    if zone > 0:
        lines.append("zone = %r" % float(zone))
        if falloff > 0:
            lines.append("falloff = %r" % float(falloff))
    return "\n".join(lines) + "\n"


def key_file(name, i):
    """A baked key's file, relative to the scene: keys/NAME.keyI.xyz."""
    return "keys/%s.key%d.xyz" % (name, i)


def bake_range(keys, frame_start, frame_end):
    """(first, last) of a bake: the keys' frames and the Blender scene's frame range."""
    first = min(keys[0][0], frame_start)
    return first, max(keys[-1][0], frame_end, first + 1)


def parse_frames(text, count, frame_start, frame_end):
    """The keys' frames from the text "1, 24, 48" (empty: spread over frame_start to
    frame_end)."""
    if not text.strip():
        a, b = frame_start, frame_end
        if count > 1 and b - a < count - 1:
            raise AddonError("the scene's frame range %d-%d is too short for %d keys" % (a, b, count))
        return [a + round(i * (b - a) / (count - 1)) for i in range(count)]
    try:
        frames = [int(x) for x in re.split(r"[,\s]+", text.strip())]
    except ValueError:
        raise AddonError("frames: expected whole numbers separated by commas, got %r" % text)
    if len(frames) != count:
        raise AddonError("frames: %d given for %d selected curves" % (len(frames), count))
    if any(b <= a for a, b in zip(frames, frames[1:])):
        raise AddonError("frames: must increase (%s)" % text)
    return frames


# The targets' weights together: beyond this the base's weight 1 - sum loses its 1 to
# rounding (a slider holds up to 3.4e38) and no mix is meant.
MAX_WEIGHTS = 1e6


def checked_weights(names, values):
    """[1 - sum(w), w_1, ...] of the targets' weights, refused (naming the target) when one
    is not finite or they are too large for the base's weight to be exact."""
    for n, w in zip(names, values):
        if not math.isfinite(w):
            raise AddonError("target %s: its weight %r is not a number" % (n, w))
        if abs(w) > MAX_WEIGHTS:
            raise AddonError("target %s: its weight %.6g is out of range: the weights lie within "
                        "+-%g (the base takes 1 - their sum)" % (n, w, MAX_WEIGHTS))
    if sum(abs(w) for w in values) > MAX_WEIGHTS:
        raise AddonError("the targets' weights %s add up beyond %g in size (the base takes 1 - "
                    "their sum)" % (", ".join("%.6g" % w for w in values), MAX_WEIGHTS))
    return [1.0 - sum(values)] + list(values)


def ordered_path(n, edges, name):
    """Vertex order of a mesh that is one chain or one loop (loops end on their start)."""
    adj = [[] for _ in range(n)]
    for a, b in edges:
        adj[a].append(b)
        adj[b].append(a)
    if any(len(a) > 2 for a in adj):
        raise AddonError("%s: its evaluated curve branches (a key is one spline)" % name)
    ends = [i for i in range(n) if len(adj[i]) == 1]
    if any(len(a) == 0 for a in adj) or len(ends) not in (0, 2):
        raise AddonError("%s: has several splines or loose points (a key is one spline)" % name)
    start = ends[0] if ends else 0
    order, prev, cur = [start], -1, start
    nxt = min(adj[start]) if adj[start] else -1
    while nxt != -1 and nxt != start:
        order.append(nxt)
        prev, cur = cur, nxt
        nxt = next((v for v in adj[cur] if v != prev), -1)
    if len(order) != n:
        raise AddonError("%s: has several splines (a key is one spline)" % name)
    if not ends:
        order.append(start)  # a cyclic spline: closed key (last point = first)
    return order


def loop_edges(points, closed):
    """A curve's edge mesh: (vertices, edges). A closed curve (last point = first, as files
    and scenes spell it) is a loop: its vertices once, an edge back to vertex 0."""
    n = len(points)
    if closed:
        return points[:-1], [(i, (i + 1) % (n - 1)) for i in range(n - 1)]
    return points, [(i, i + 1) for i in range(n - 1)]
