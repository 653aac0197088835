"""skelmorph.TubeBuilder (python/src/bind_live.cpp): skelmorph.tube of curve after curve into
kept buffers, bit for bit, with the faces written (and reported) only when they change."""
import gc

import numpy as np
import pytest

import skelmorph


def blend_frames(n, ts):
    b = skelmorph.Blender(helix(n), knot(n))
    return [b.evaluate(t) for t in ts]


def helix(n):
    a = np.linspace(0.0, 4.0 * np.pi, n)
    return np.stack([np.cos(a), np.sin(a), a / (2.0 * np.pi)], axis=1)


def knot(n):
    t = np.linspace(0.0, 1.8 * np.pi, n)
    return np.stack([np.sin(t) + 2 * np.sin(2 * t), np.cos(t) - 2 * np.cos(2 * t), -np.sin(3 * t)], axis=1)


def loop(n):
    a = np.linspace(0.0, 2.0 * np.pi, n)
    p = np.stack([2 * np.cos(a), np.sin(a), 0.3 * np.sin(2 * a)], axis=1)
    p[-1] = p[0]
    return p


def expect_same(builder, mesh, what):
    assert np.array_equal(builder.vertices, mesh.vertices), what
    assert builder.vertices.dtype == np.float64 and builder.vertices32.dtype == np.float32
    # float32 positions: exactly numpy's rounding of the float64 ones
    assert builder.vertices32.tobytes() == mesh.vertices.astype(np.float32).tobytes(), what
    assert builder.normals.tobytes() == mesh.normals.tobytes(), what
    assert builder.faces.tobytes() == mesh.faces.tobytes(), what
    assert builder.uv.tobytes() == mesh.uv.tobytes(), what


def test_every_build_is_tube_bit_for_bit():
    options = dict(sides=12, caps="flat")
    b = skelmorph.TubeBuilder(0.1, **options)
    steps = [(c, True if k == 0 else False) for k, c in enumerate(blend_frames(40, [0.0, 0.3, 0.9]))]
    steps += [(c, k == 0) for k, c in enumerate(blend_frames(57, [0.5, 0.1]))]  # another count
    steps += [(loop(30), True), (loop(30) * 1.1, False), (helix(57), True)]  # a loop and back
    steps += [(c, k == 0) for k, c in enumerate(blend_frames(6000, [0.2, 0.4]))]  # in parallel
    for k, (curve, faces) in enumerate(steps):
        assert b.build(curve) is faces, k
        assert b.topology_changed is faces
        expect_same(b, skelmorph.tube(curve, 0.1, **options), "step %d" % k)


def test_positions_only_are_the_tubes_positions():
    """positions_only=True (the add-on's UV map "none" with Blender's normals): every build's
    vertices and faces are skelmorph.tube's bit for bit; normals and uv are refused."""
    options = dict(sides=12, caps="round", cap_rings=3)
    b = skelmorph.TubeBuilder(0.1, positions_only=True, **options)
    curves = blend_frames(40, [0.0, 0.3]) + [loop(30), loop(30) * 1.2] + blend_frames(6000, [0.2, 0.4])
    for k, curve in enumerate(curves):
        b.build(curve)
        m = skelmorph.tube(curve, 0.1, **options)
        assert np.array_equal(b.vertices, m.vertices), k
        assert b.vertices32.tobytes() == m.vertices.astype(np.float32).tobytes(), k
        assert b.faces.tobytes() == m.faces.tobytes(), k
        for what in ("normals", "uv"):
            with pytest.raises(ValueError, match="positions_only"):
                getattr(b, what)


@pytest.mark.parametrize("positions_only", [False, True])
def test_a_loops_next_build_writes_into_the_views(positions_only):
    """A loop built again at the same size, a view of it held: the faces are kept and the
    view sees the new positions (with positions_only too, whose mesh has no seams to tell a
    loop by)."""
    b = skelmorph.TubeBuilder(0.1, sides=8, positions_only=positions_only)
    assert b.build(loop(30)) is True
    view = b.vertices
    assert b.build(loop(30) * 1.5) is False and b.topology_changed is False
    assert np.array_equal(view, skelmorph.tube(loop(30) * 1.5, 0.1, sides=8).vertices)


@pytest.mark.parametrize("options", [
    dict(radius=np.array([[0.0, 0.05], [1.0, 0.2]]), caps="round", cap_rings=3, uv="normalized"),
    dict(radius=0.1, profile="square", caps="none"),
    dict(radius=0.1, profile=np.array([[-1, -1], [1, -1], [1, -0.2], [-0.2, -0.2], [-0.2, 1], [-1, 1]]),
         limit_radius=True),
])
def test_options_as_tube(options):
    radius = options.pop("radius")
    b = skelmorph.TubeBuilder(radius, **options)
    for curve in blend_frames(33, [0.0, 0.5, 1.0]):
        b.build(curve)
        expect_same(b, skelmorph.tube(curve, radius, **options), str(options))


def test_topology_and_uv_flags():
    b = skelmorph.TubeBuilder(0.1)
    assert not b.topology_changed and not b.uv_changed  # nothing built yet
    a, c = blend_frames(20, [0.0, 0.5])
    assert b.build(a) and b.uv_changed
    assert not b.build(c) and b.uv_changed  # v is arc length, which the blend changes
    assert not b.build(c) and not b.uv_changed  # the same curve: the same uv
    turned = np.stack([-c[:, 1], c[:, 0], c[:, 2]], axis=1)  # a quarter turn: the same lengths, exactly
    assert not b.build(turned) and not b.uv_changed
    assert not np.array_equal(b.vertices, skelmorph.tube(c, 0.1).vertices)
    assert b.build(helix(21))


def test_views_and_their_lifetime():
    b = skelmorph.TubeBuilder(0.1)
    with pytest.raises(ValueError, match="no tube yet"):
        b.vertices
    a, c = blend_frames(20, [0.0, 0.5])
    b.build(a)
    v, faces = b.vertices, b.faces
    assert not v.flags.writeable and not faces.flags.writeable
    b.build(c)  # the same size: the views see the new values
    assert np.array_equal(v, skelmorph.tube(c, 0.1).vertices)
    before = v.copy()
    b.build(helix(50))  # another size: the views taken before keep their values and memory
    assert v.shape == before.shape and np.array_equal(v, before)
    assert b.vertices.shape == skelmorph.tube(helix(50), 0.1).vertices.shape
    n = b.normals
    del b
    gc.collect()
    assert np.array_equal(n, skelmorph.tube(helix(50), 0.1).normals)  # the view keeps it alive


@pytest.mark.parametrize("bad", [
    dict(sides=2), dict(caps="domed"), dict(uv="polar"), dict(cap_rings=0), dict(cap_rings=10001),
    dict(profile="no such profile file"), dict(profile=np.zeros((2, 2)))])
def test_options_refused_as_tube_refuses_them(bad):
    with pytest.raises(Exception) as expected:
        skelmorph.tube(helix(10), 0.1, **bad)
    with pytest.raises(type(expected.value)) as got:
        skelmorph.TubeBuilder(0.1, **bad)
    assert str(got.value) == str(expected.value)


@pytest.mark.parametrize("radius", [-1.0, 0.0, np.array([[0.5, 1.0], [0.2, 2.0]]), "wide"])
def test_radius_refused_as_tube_refuses_it(radius):
    with pytest.raises(Exception) as expected:
        skelmorph.tube(helix(10), radius)
    with pytest.raises(type(expected.value)) as got:
        skelmorph.TubeBuilder(radius)
    assert str(got.value) == str(expected.value)


@pytest.mark.parametrize("curve", [np.zeros((1, 3)), np.array([[0, 0, 0], [np.nan, 0, 0]]), "curve",
                                   np.zeros((4, 2))])
def test_curves_refused_as_tube_refuses_them(curve):
    with pytest.raises(Exception) as expected:
        skelmorph.tube(curve, 0.1)
    b = skelmorph.TubeBuilder(0.1)
    b.build(helix(10))
    with pytest.raises(type(expected.value)) as got:
        b.build(curve)
    assert str(got.value) == str(expected.value)
    expect_same(b, skelmorph.tube(helix(10), 0.1), "refused before building: the last tube stays")


def test_a_failed_build_leaves_no_tube():
    b = skelmorph.TubeBuilder(0.1)
    b.build(helix(10))
    with pytest.raises(skelmorph.InputError) as expected:
        skelmorph.tube(helix(10) * 1e39, 0.1)  # beyond single precision, found once built
    with pytest.raises(skelmorph.InputError) as got:
        b.build(helix(10) * 1e39)
    assert str(got.value) == str(expected.value)
    with pytest.raises(ValueError, match="no tube yet"):
        b.vertices
    assert not b.topology_changed
    assert b.build(helix(10))  # the next build writes the faces
    expect_same(b, skelmorph.tube(helix(10), 0.1), "after a failed build")


def test_closed_as_tube():
    with pytest.raises(skelmorph.InputError, match="closed=True needs a closed curve"):
        skelmorph.TubeBuilder(0.1, closed=True).build(helix(10))
    b = skelmorph.TubeBuilder(0.1, closed=False)
    b.build(loop(30))
    expect_same(b, skelmorph.tube(loop(30), 0.1, closed=False), "a loop built open")


def test_uninitialised_builder_is_refused():
    b = skelmorph.TubeBuilder.__new__(skelmorph.TubeBuilder)
    with pytest.raises(TypeError, match="never initialised"):
        b.build(helix(10))
    with pytest.raises(TypeError, match="never initialised"):
        b.vertices


def test_views_while_another_thread_builds():
    """Views are refused while a build runs in another thread (the GIL is released then):
    what is returned is always a whole tube's arrays, of one of the sizes built."""
    import threading
    b = skelmorph.TubeBuilder(0.1, sides=8)
    small, large = helix(50), helix(100000)
    sizes = {len(skelmorph.tube(c, 0.1, sides=8).vertices) for c in (small, large)}
    b.build(small)
    refused, seen = [0], set()

    def work():
        for c in (large, small, large):
            b.build(c)

    t = threading.Thread(target=work)
    t.start()
    while t.is_alive():
        try:
            seen.add(len(b.vertices))
        except ValueError as e:
            assert "building in another thread" in str(e)
            refused[0] += 1
    t.join()
    assert seen <= sizes
    assert len(b.vertices) in sizes


def scene_of(frame, keys, sides=7, rotation=0.3):
    """A scene blending `keys` over frames 1-40 with frame = `frame` and a tube (the add-on's
    live scene, blender/skelmorph_blender/scene_text.py, writes the same tables)."""
    def pts(p):
        return "[" + ", ".join("[%r, %r, %r]" % tuple(map(float, q)) for q in p) + "]"
    ks = "".join('  [[skeleton.key]]\n  frame = %d\n  points = %s\n' % (f, pts(p)) for f, p in keys)
    return skelmorph.Scene.from_toml(
        'version = 1\n[timeline]\nfps = 24.0\nframes = [1, 40]\n[[skeleton]]\nname = "s"\n'
        'samples = 60\nframe = "%s"\n%s[[tube]]\nname = "s_tube"\nskeleton = "s"\n'
        'radius = { positions = [0, 1], values = [0.1, 0.2] }\nsides = %d\nrotation = %r\n'
        'caps = "round"\ncap_rings = 3\n' % (frame, ks, sides, rotation))


def segment(n):
    t = np.linspace(0.0, 1.0, n)
    return np.stack([4.0 * t, np.zeros(n), np.zeros(n)], axis=1)


@pytest.mark.parametrize("frame", ["rpaf", "frenet"])
def test_frames_sweep_as_the_scenes_tube(frame):
    # The scene's tube sweeps along the blend's own frames; given them (curve_frames), the
    # builder does too. Its faces and UVs are the scene's bit for bit; its vertices to the
    # rounding of the frames' way through rotation matrices (Scene.frame gives matrices, the
    # tube turns quaternions: 1 ulp).
    sc = scene_of(frame, [(1, segment(50)), (40, helix(50))])
    radius = np.array([[0.0, 0.1], [1.0, 0.2]])
    b = skelmorph.TubeBuilder(radius, sides=7, caps="round", cap_rings=3, rotation=0.3)
    points_only = skelmorph.TubeBuilder(radius, sides=7, caps="round", cap_rings=3, rotation=0.3)
    for f in [1, 12, 12.5, 30.25, 40]:
        fr = sc.frame(f)
        ref = fr.tubes["s_tube"]
        b.build(fr.curves["s"], frames=fr.curve_frames["s"])
        assert b.faces.tobytes() == ref.faces.tobytes() and b.uv.tobytes() == ref.uv.tobytes(), f
        assert np.abs(b.vertices - ref.vertices).max() < 1e-13, f
        assert np.abs(b.normals - ref.normals).max() < 1e-6, f
        points_only.build(fr.curves["s"])
        far = np.abs(points_only.vertices - ref.vertices).max()
        if frame == "frenet" and f != 1:  # Frenet frames of a bent curve are not its RPAF
            assert far > 1e-2, f
        else:
            assert far < 1e-12, f


def test_frames_of_a_closed_blend_as_the_scenes_tube():
    # A loop's frames close (morph::closedFrames): not skelmorph.tube's RPAF of its points.
    ring = loop(40)
    sc = scene_of("rpaf", [(1, ring), (40, ring * np.array([1.0, 1.5, 1.0]))])
    b = skelmorph.TubeBuilder(np.array([[0.0, 0.1], [1.0, 0.2]]), sides=7, caps="round", cap_rings=3,
                              rotation=0.3)
    for f in [5, 20.5]:
        fr = sc.frame(f)
        ref = fr.tubes["s_tube"]
        b.build(fr.curves["s"], frames=fr.curve_frames["s"])
        assert b.faces.tobytes() == ref.faces.tobytes() and b.uv.tobytes() == ref.uv.tobytes(), f
        assert np.abs(b.vertices - ref.vertices).max() < 1e-13, f


@pytest.mark.parametrize("frames, message", [
    (np.tile(np.eye(3), (5, 1, 1)), "frames: 5 frames for 9 edges"),
    (np.zeros((9, 3)), r"frames: expected an \(n - 1, 3, 3\) float array of rotations"),
    (np.tile(2 * np.eye(3), (9, 1, 1)), "frames: frame 0 is not a rotation matrix"),
    (np.tile(np.eye(3, dtype=int), (9, 1, 1)), "frames: expected .* got dtype int"),
    ("frames", "frames: expected"),
])
def test_frames_refused(frames, message):
    b = skelmorph.TubeBuilder(0.1)
    b.build(helix(10))
    with pytest.raises(skelmorph.InputError, match=message):
        b.build(helix(10), frames=frames)
    expect_same(b, skelmorph.tube(helix(10), 0.1), "refused before building: the last tube stays")


def test_the_first_bad_frame_is_named():
    """Frames are checked in parallel blocks: the first bad one is named, wherever it is."""
    b = skelmorph.TubeBuilder(0.1)
    frames = np.tile(np.eye(3), (4999, 1, 1))
    for bad in ([4500, 1500, 3001], [4998], [0, 4998]):
        f = frames.copy()
        f[bad] = 2 * np.eye(3)
        with pytest.raises(skelmorph.InputError, match="frames: frame %d is not" % min(bad)):
            b.build(helix(5000), frames=f)


def test_rotation_turns_the_profile():
    b = skelmorph.TubeBuilder(0.1, sides=4, rotation=0.5)
    b.build(helix(10))
    square = np.array([[np.cos(a), np.sin(a)] for a in 0.5 + np.arange(4) * np.pi / 2])
    turned = skelmorph.tube(helix(10), 0.1, profile=square)
    assert np.abs(b.vertices - turned.vertices).max() < 1e-12
    with pytest.raises(skelmorph.InputError, match="rotation"):
        skelmorph.TubeBuilder(0.1, rotation=float("nan"))
