"""skelmorph.AxialBinding (docs/deform.md): exact at rest and under rigid motions, a blend's
own frames taken, deform_many the same bits as deform frame by frame, any float dtype and
order giving the same bits, weight 0 keeping the input's bits, the summary, and every bad
argument refused with an InputError naming it. Run by CTest (python_module).
"""
import math

import numpy as np
import pytest

import skelmorph


def segment(length, n):
    return np.stack([np.linspace(0, length, n), np.zeros(n), np.zeros(n)], axis=1)


def bar(length, r, rings, sides):
    """A cylinder of radius r around the x axis: vertices and outward normals."""
    x = np.repeat(np.linspace(0, length, rings), sides)
    a = np.tile(2 * np.pi * np.arange(sides) / sides, rings)
    normals = np.stack([np.zeros_like(a), np.cos(a), np.sin(a)], axis=1)
    return np.stack([x, r * np.cos(a), r * np.sin(a)], axis=1), normals


def wavy(n, length=4.0):
    t = np.linspace(0, length, n)
    return np.stack([t, 0.3 * np.sin(1.3 * t), 0.2 * t * t / length], axis=1)


def random_rotation(rng):
    q = rng.normal(size=4)
    w, x, y, z = q / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def test_exact_at_rest_and_under_rigid_motions():
    rng = np.random.default_rng(39)
    rest = wavy(41)
    v = rest[rng.integers(0, 41, 2000)] + rng.normal(scale=0.3, size=(2000, 3))
    b = skelmorph.AxialBinding(v, rest)
    size = np.linalg.norm(v.max(0) - v.min(0))
    out = b.deform(rest)
    assert out.dtype == np.float64 and out.shape == v.shape
    assert np.abs(out - v).max() <= 1e-12 * size
    for _ in range(3):
        R, d = random_rotation(rng), rng.normal(scale=5, size=3)
        moved = b.deform(rest @ R.T + d)
        assert np.abs(moved - (v @ R.T + d)).max() <= 1e-12 * size


def test_bent_bar_keeps_its_distance_to_the_arc():
    L, r, n = 10.0, 0.5, 4097
    v, normals = bar(L, r, 101, 16)
    b = skelmorph.AxialBinding(v, segment(L, n), normals=normals)
    assert b.has_normals and b.vertices == len(v) and b.points == n and not b.closed
    rho = L / (1.5 * math.pi)
    s = np.linspace(0, L, n)
    arc = np.stack([rho * np.sin(s / rho), rho * (1 - np.cos(s / rho)), 0 * s], axis=1)
    out, turned = b.deform(arc)
    q = np.hypot(out[:, 0], out[:, 1] - rho)
    assert np.abs(np.hypot(q - rho, out[:, 2]) - r).max() <= 1e-3 * r
    assert np.abs(np.linalg.norm(turned, axis=1) - 1).max() <= 1e-12
    # the turned normal points away from the arc, as the input's pointed away from the axis
    centre = np.stack([rho * np.sin(v[:, 0] / rho), rho * (1 - np.cos(v[:, 0] / rho)),
                       0 * v[:, 0]], axis=1)
    radial = (out - centre) / r
    assert np.abs(radial - turned).max() <= 1e-3


def test_blend_frames_and_deform_many_bits():
    key0, key1 = wavy(30), wavy(30)[:, [0, 2, 1]] * [1, -1, 2]
    blender = skelmorph.Blender(key0, key1, twist=np.array([[0.0, 0.0], [1.0, 2.0]]))
    rest, rest_frames = blender.evaluate(0.0, return_frames=True)
    rng = np.random.default_rng(3)
    v = rest[rng.integers(0, 30, 500)] + rng.normal(scale=0.2, size=(500, 3))
    b = skelmorph.AxialBinding(v, rest, rest_frames=rest_frames)
    out = b.deform(rest, frames=rest_frames)
    assert np.abs(out - v).max() <= 1e-12 * np.linalg.norm(v.max(0) - v.min(0))
    ts = np.linspace(0, 1, 5)
    curves, frames = blender.evaluate(ts, return_frames=True)
    many = b.deform_many(curves, frames=frames)
    assert many.shape == (5, 500, 3)
    for k in range(5):
        one = b.deform(curves[k], frames=frames[k])
        assert one.tobytes() == many[k].tobytes()
    # the blend's twist is in its frames, not in the bare curve's own: the mesh turns with it
    assert np.abs(b.deform(curves[2]) - many[2]).max() > 1e-6


def test_any_float_dtype_and_order_give_the_same_bits():
    rest = wavy(21)
    v = (np.random.default_rng(5).normal(scale=0.3, size=(300, 3)) + [2, 0, 0])
    v = v.astype(np.float32).astype(np.float64)  # values a float32 holds exactly
    target = wavy(21)[:, [0, 2, 1]]
    a = skelmorph.AxialBinding(v, rest).deform(target)
    b = skelmorph.AxialBinding(np.asfortranarray(v.astype(np.float32)), rest).deform(
        np.asfortranarray(target))
    assert a.tobytes() == b.tobytes()


def test_out_kept_array_same_bits_as_a_new_one():
    """deform(out=) writes into the caller's array (returned in place of a new one): float64
    the same bits as a new array, float32 those bits rounded (astype), frame after frame into
    the same array, with normals, weights and scale; the kept pose gives the same bits."""
    rest, target = segment(4, 41), wavy(41)
    v, normals = bar(4, 0.3, 21, 8)
    w = np.where(np.arange(len(v)) % 3 == 0, 0.0, 1.0)
    scale = np.linspace(1.0, 0.5, 41)
    b = skelmorph.AxialBinding(v, rest, normals=normals, weights=w)
    o64, o32 = np.empty((len(v), 3)), np.full((len(v), 3), np.nan, dtype=np.float32)
    for curve in (target, target[:, [0, 2, 1]], rest, target):
        p, n = b.deform(curve, scale=scale)
        q, m = b.deform(curve, scale=scale, out=o64)
        assert q is o64 and q.tobytes() == p.tobytes() and m.tobytes() == n.tobytes()
        r, _ = b.deform(curve, scale=scale, out=o32)
        assert r is o32 and r.tobytes() == p.astype(np.float32).tobytes()
    plain = skelmorph.AxialBinding(v, rest)
    assert plain.deform(target, out=o32) is o32
    assert o32.tobytes() == plain.deform(target).astype(np.float32).tobytes()
    out, folds = plain.deform(target, return_folds=True, out=o64)
    assert out is o64 and folds.dtype == np.uint32


@pytest.mark.parametrize("out, says", [
    (np.empty((5, 3), dtype=np.int32), "dtype"),
    (np.empty((5, 3), dtype=np.float16), "dtype"),
    (np.empty((5, 3), dtype=">f8"), "dtype"),
    (np.empty((4, 3)), "shape"),
    (np.empty((5, 4)), "shape"),
    (np.empty(15), "shape"),
    (np.empty((3, 5)).T, "C-contiguous"),
    (np.empty((5, 6))[:, :3], "C-contiguous"),
    ([[0.0] * 3] * 5, "list"),
])
def test_out_refused_naming_itself(out, says):
    b = skelmorph.AxialBinding(np.zeros((5, 3)) + [0.5, 0.1, 0], segment(1, 5))
    with pytest.raises(skelmorph.InputError, match="out.*" + says):
        b.deform(segment(1, 5), out=out)


def test_out_read_only_refused_and_untouched():
    b = skelmorph.AxialBinding(np.zeros((5, 3)) + [0.5, 0.1, 0], segment(1, 5))
    out = np.zeros((5, 3), dtype=np.float32)
    out.flags.writeable = False
    with pytest.raises(skelmorph.InputError, match="out: must be C-contiguous and writable"):
        b.deform(segment(2, 5), out=out)
    assert not out.any()


def test_weights_zone_and_normals():
    rest, target = segment(4, 41), wavy(41)
    v, normals = bar(4, 0.3, 21, 8)
    w = np.where(np.arange(len(v)) % 3 == 0, 0.0, 1.0)
    full = skelmorph.AxialBinding(v, rest, normals=normals)
    weighted = skelmorph.AxialBinding(v, rest, normals=normals, weights=w)
    p, n = full.deform(target)
    pw, nw = weighted.deform(target)
    still = w == 0
    assert pw[still].tobytes() == v[still].tobytes()
    assert nw[still].tobytes() == normals[still].tobytes()
    assert pw[~still].tobytes() == p[~still].tobytes()
    assert weighted.summary["still"] == int(still.sum())
    assert weighted.place(0)["weight"] == 0.0
    # a zone smaller than the bar's radius: nothing moves
    zoned = skelmorph.AxialBinding(v, rest, zone=0.1, falloff=0.1)
    assert zoned.deform(target).tobytes() == v.tobytes()
    # a falloff as a percentage of the zone (libskin's rule): 50% of 0.25 is 0.125
    percent = skelmorph.AxialBinding(v, rest, zone=0.25, falloff="50%")
    world = skelmorph.AxialBinding(v, rest, zone=0.25, falloff=0.125)
    assert percent.deform(target).tobytes() == world.deform(target).tobytes()
    assert percent.summary["partial"] == world.summary["partial"] > 0
    # without normals, deform returns the positions alone
    assert isinstance(skelmorph.AxialBinding(v, rest).deform(target), np.ndarray)


def test_summary_scale_and_folds():
    # the hairpin's legs x = 0 and x = 0.6: a vertex midway is ambiguous
    s = np.linspace(0, 2, 50)
    legs = math.pi * 0.3
    half = np.linspace(0, math.pi, 30)[1:-1]
    hairpin = np.concatenate([
        np.stack([0 * s, s, 0 * s], 1),
        np.stack([0.3 - 0.3 * np.cos(half), 2 + 0.3 * np.sin(half), 0 * half], 1),
        np.stack([0.6 + 0 * s, 2 - s, 0 * s], 1)])
    b = skelmorph.AxialBinding(np.array([[0.3, 1.0, 0.0], [0.05, 1.0, 0.0]]), hairpin)
    summary = b.summary
    assert summary["ambiguous"] == 1 and summary["ambiguous_first"][0][0] == 0
    assert abs(b.place(0)["arc"] - 1.0) < 1e-9
    assert legs > 0
    rest = segment(4, 41)
    v, _ = bar(4, 0.3, 11, 8)
    bb = skelmorph.AxialBinding(v, rest)
    twice = bb.deform(rest, scale=np.full(41, 2.0))
    assert np.abs(twice[:, 1:] - 2 * v[:, 1:]).max() <= 1e-12
    # a bend of radius 0.2 folds a bar of radius 0.3 on its inside
    t = np.linspace(0, 4, 41)
    tight = np.stack([0.2 * np.sin(t / 0.2), 0.2 * (1 - np.cos(t / 0.2)), 0 * t], 1)
    tight[:, 2] = 0.05 * t  # a tight helix: curvature about 5
    out, folds = bb.deform(tight, return_folds=True)
    assert folds.dtype == np.uint32 and len(folds) > 0 and out.shape == v.shape


@pytest.mark.parametrize("call, name", [
    (lambda r, v: skelmorph.AxialBinding(v[:, :2], r), "vertices"),
    (lambda r, v: skelmorph.AxialBinding(v.astype(int), r), "vertices"),
    (lambda r, v: skelmorph.AxialBinding(np.full((2, 3), np.nan), r), "vertices"),
    (lambda r, v: skelmorph.AxialBinding(v, r[:1]), "rest"),
    (lambda r, v: skelmorph.AxialBinding(v, "rest"), "rest"),
    (lambda r, v: skelmorph.AxialBinding(v, r, normals=v[:3]), "normals"),
    (lambda r, v: skelmorph.AxialBinding(v, r, weights=np.ones(3)), "weights"),
    (lambda r, v: skelmorph.AxialBinding(v, r, weights=np.ones((len(v), 1))), "weights"),
    (lambda r, v: skelmorph.AxialBinding(v, r, weights=np.full(len(v), 2.0)), "weights"),
    (lambda r, v: skelmorph.AxialBinding(v, r, zone=0.0), "zone"),
    (lambda r, v: skelmorph.AxialBinding(v, r, falloff=-1.0), "falloff"),
    (lambda r, v: skelmorph.AxialBinding(v, r, falloff="20x"), "falloff"),
    (lambda r, v: skelmorph.AxialBinding(v, r, falloff=[1]), "falloff"),
    (lambda r, v: skelmorph.AxialBinding(v, r, falloff="20%"), "zone"),
    (lambda r, v: skelmorph.AxialBinding(v, r, ambiguity=math.nan), "ambiguity"),
    (lambda r, v: skelmorph.AxialBinding(v, r, rest_frames=np.zeros((len(r) - 1, 3, 3))),
     "rest_frames"),
    (lambda r, v: skelmorph.AxialBinding(v, r).deform(r[:-1]), "curve"),
    (lambda r, v: skelmorph.AxialBinding(v, r).deform(r, frames=np.zeros((2, 3))), "frames"),
    (lambda r, v: skelmorph.AxialBinding(v, r).deform(r, scale=np.ones(3)), "scale"),
    (lambda r, v: skelmorph.AxialBinding(v, r).deform(r, scale=-np.ones(len(r))), "scale"),
    (lambda r, v: skelmorph.AxialBinding(v, r).deform_many(r), "curves"),
    (lambda r, v: skelmorph.AxialBinding(v, r).deform_many(r[None, :-1]), "curves"),
    (lambda r, v: skelmorph.AxialBinding(v, r).deform_many(r[None], frames=np.eye(3)), "frames"),
])
def test_bad_arguments_name_themselves(call, name):
    rest = segment(2, 11)
    v = np.random.default_rng(1).normal(scale=0.2, size=(20, 3)) + [1, 0, 0]
    with pytest.raises(skelmorph.InputError, match=name):
        call(rest, v)


def test_place_out_of_range():
    b = skelmorph.AxialBinding(np.zeros((2, 3)) + [0.5, 0.1, 0], segment(1, 5))
    with pytest.raises(IndexError):
        b.place(2)


def test_ctrl_c_stops_a_long_binding_within_a_second(interrupt_after):
    import textwrap
    # a binding of some seconds (2e6 vertices around a 4096-point helix) in a child python
    script = textwrap.dedent("""\
        import sys, numpy as np, skelmorph
        s = np.linspace(0, 40, 4096)
        rest = np.stack([np.cos(s), np.sin(s), 0.1 * s], 1)
        rng = np.random.default_rng(1)
        v = rest[rng.integers(0, 4096, 2000000)] + rng.normal(scale=0.3, size=(2000000, 3))
        print("started", flush=True)
        try:
            for _ in range(20):
                skelmorph.AxialBinding(v, rest)
        except KeyboardInterrupt:
            print("interrupted", flush=True)
            sys.exit(3)
        print("finished", flush=True)
        """)
    code, out, latency = interrupt_after(script)
    assert code == 3 and "interrupted" in out, out
    assert latency < 1.0, latency


def test_float32_out_refuses_positions_beyond_single_precision_and_is_left_unchanged():
    u = np.linspace(0, 1, 9)
    rest = np.stack([2 * u, 0 * u, 0 * u], 1)
    verts = np.array([[0.5, 0.05, 0.0], [1.5, 0.0, 0.05]])
    b = skelmorph.AxialBinding(verts, rest)
    out = np.full((2, 3), 7.0, dtype=np.float32)
    with pytest.raises(skelmorph.InputError, match="out: vertex 0 deformed to .*beyond single precision"):
        b.deform(rest * 1e39, out=out)
    assert (out == 7.0).all()
    assert np.isfinite(b.deform(rest * 1e39)).all()  # float64: finite, returned
