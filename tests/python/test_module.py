"""The Python module against the command line: the same inputs give the same files and
numbers (bitwise for curves, within 1e-12 for mesh vertices), bad arrays are refused with
InputError, failed outputs raise OutputError, Ctrl-C stops a long call. Run by CTest
(python_module) with PYTHONPATH at the build's python/ folder and SKELMORPH_BIN the CLI.
"""
import inspect
import math
import os
import pathlib
import re
import subprocess
import textwrap

import numpy as np
import pytest

import skelmorph

BIN = os.environ.get("SKELMORPH_BIN", "skelmorph")


def cli(*args, check=True):
    r = subprocess.run([BIN, *map(str, args)], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"skelmorph {' '.join(map(str, args))}: {r.returncode}: {r.stderr}")
    return r


def write_xyz(path, points):
    # repr() is the shortest text that reads back to the same double
    with open(path, "w") as f:
        for p in points:
            f.write(" ".join(repr(float(c)) for c in p) + "\n")


def read_xyz(path):
    rows = [l.split() for l in open(path) if l.strip() and not l.startswith("#")]
    return np.array([[float(c) for c in r] for r in rows])


def read_obj(path):
    v, f = [], []
    for line in open(path):
        t = line.split()
        if not t:
            continue
        if t[0] == "v":
            v.append([float(c) for c in t[1:4]])
        elif t[0] == "f":
            f.append([int(c.split("/")[0]) - 1 for c in t[1:]])
    return np.array(v), np.array(f)


def helix(n, turns=2.0, r=1.0, pitch=0.5):
    s = np.linspace(0, 1, n)
    a = 2 * math.pi * turns * s
    return np.stack([r * np.cos(a), r * np.sin(a), pitch * turns * s], axis=1)


def spiral(n):
    s = np.linspace(0, 1, n)
    return np.stack([s * np.cos(6 * s), s * np.sin(6 * s), 0.3 * s * s], axis=1)


def ring(n, radius=1.0):  # closed: the first point again at the end
    a = np.linspace(0, 2 * math.pi, n + 1)
    p = np.stack([radius * np.cos(a), radius * np.sin(a), 0 * a], axis=1)
    p[-1] = p[0]
    return p


def trefoil(n):
    a = np.linspace(0, 2 * math.pi, n + 1)
    p = np.stack([np.sin(a) + 2 * np.sin(2 * a), np.cos(a) - 2 * np.cos(2 * a), -np.sin(3 * a)],
                 axis=1)
    p[-1] = p[0]
    return p


# ---- blend -----------------------------------------------------------------------------------

BLEND_CASES = [
    ("q", [], {}),
    ("a", ["--method", "a"], {"method": "a"}),
    ("frenet-minimal", ["--frame", "frenet", "--roll", "minimal"],
     {"frame": "frenet", "roll": "minimal"}),
    ("global-twist", ["--twist-mode", "global", "--twist", "0.7"],
     {"twist_mode": "global", "twist": 0.7}),
]


@pytest.mark.parametrize("name,flags,options", BLEND_CASES, ids=[c[0] for c in BLEND_CASES])
@pytest.mark.parametrize("t", [0.0, 0.3, 0.5, 1.0])
def test_blend_equals_the_command_line_bitwise(tmp_path, name, flags, options, t):
    k0, k1 = np.stack([np.linspace(0, 2, 30), 0 * np.ones(30), np.zeros(30)], 1), helix(30)
    write_xyz(tmp_path / "a.xyz", k0)
    write_xyz(tmp_path / "b.xyz", k1)
    cli("blend", tmp_path / "a.xyz", tmp_path / "b.xyz", "--t", repr(t), *flags,
        "-o", tmp_path / "out.xyz")
    got = skelmorph.blend(k0, k1, t, **options)
    assert got.dtype == np.float64 and got.shape == (30, 3)
    assert np.array_equal(got, read_xyz(tmp_path / "out.xyz")), name


def test_blend_resamples_and_loops_as_the_command_line(tmp_path):
    # different point counts, resampled; and two closed keys, blended as loops
    for k0, k1, samples in [(spiral(25), helix(41), 40), (ring(60), trefoil(80), 64)]:
        write_xyz(tmp_path / "a.xyz", k0)
        write_xyz(tmp_path / "b.xyz", k1)
        cli("blend", tmp_path / "a.xyz", tmp_path / "b.xyz", "--t", "0.45", "--samples",
            samples, "-o", tmp_path / "out.xyz")
        b = skelmorph.Blender(k0, k1, samples=samples)
        got = b.evaluate(0.45)
        assert np.array_equal(got, read_xyz(tmp_path / "out.xyz"))
        assert b.points == samples
    assert skelmorph.Blender(ring(60), trefoil(80), samples=64).closed
    loop = skelmorph.blend(ring(60), trefoil(80), 0.5, samples=64)
    assert np.array_equal(loop[0], loop[-1])


def test_evaluate_stacks_times_and_returns_frames():
    b = skelmorph.Blender(spiral(50), helix(50))
    ts = np.linspace(0, 1, 7)
    stack = b.evaluate(ts)
    assert stack.shape == (7, 50, 3)
    for k, t in enumerate(ts):
        assert np.array_equal(stack[k], b.evaluate(float(t)))
    pts, frames = b.evaluate(0.4, return_frames=True)
    assert frames.shape == (49, 3, 3)
    # orthonormal, right-handed, first column along each edge
    eye = np.einsum("nij,nik->njk", frames, frames)
    assert np.abs(eye - np.eye(3)).max() < 1e-12
    assert np.abs(np.linalg.det(frames) - 1).max() < 1e-12
    e = np.diff(pts, axis=0)
    e /= np.linalg.norm(e, axis=1)[:, None]
    assert np.abs(frames[:, :, 0] - e).max() < 1e-9
    sp, sf = b.evaluate(ts, return_frames=True)
    assert sf.shape == (7, 49, 3, 3)
    assert np.array_equal(sf[3], b.evaluate(float(ts[3]), return_frames=True)[1])
    # the keys come back at t = 0 and 1 (the paper's claim), within 1e-12 of the length
    assert np.abs(b.evaluate(0.0) - spiral(50)).max() < 1e-12 * 3
    assert np.abs(b.evaluate(1.0) - helix(50)).max() < 1e-12 * 10


def test_odd_layouts_give_the_same_numbers():
    k0, k1 = spiral(40), helix(40)
    ref = skelmorph.blend(k0, k1, 0.6)
    fortran = np.asfortranarray(k0)
    strided = np.zeros((80, 6))
    strided[::2, ::2] = k1
    view = strided[::2, ::2]  # non-contiguous rows and columns
    assert not view.flags.c_contiguous and not fortran.flags.c_contiguous
    assert np.array_equal(skelmorph.blend(fortran, view, 0.6), ref)
    assert np.array_equal(skelmorph.blend(k0.tolist(), k1.tolist(), 0.6), ref)
    # float32 and longdouble: the values they hold, widened
    k32 = k0.astype(np.float32)
    assert np.array_equal(skelmorph.blend(k32, k1, 0.6),
                          skelmorph.blend(k32.astype(np.float64), k1, 0.6))
    assert np.array_equal(skelmorph.blend(k0.astype(np.longdouble), k1, 0.6), ref)


@pytest.mark.parametrize("bad,message", [
    (np.zeros((10, 3), dtype=np.int64), "dtype int64"),
    (np.zeros((10, 2)), "shape (10, 2)"),
    (np.zeros((10, 3, 1)), "shape (10, 3, 1)"),
    (np.zeros(30), "shape (30,)"),
    (np.zeros((0, 3)), "key0"),
    (np.zeros((1, 3)), "key0"),
    ("a string", "key0"),
    (np.broadcast_to(np.zeros(3), (10_000_001, 3)), "at most 10000000"),
])
def test_bad_arrays_are_refused(bad, message):
    with pytest.raises(skelmorph.InputError, match=None) as e:
        skelmorph.blend(bad, helix(10), 0.5)
    assert message in str(e.value), str(e.value)
    assert isinstance(e.value, ValueError)


def test_bad_values_are_refused_with_what_and_where():
    k = helix(10)
    k[4, 1] = np.nan
    with pytest.raises(skelmorph.InputError, match=r"key1: point 4 \(.*nan.*\) is not finite"):
        skelmorph.blend(helix(10), k, 0.5)
    dup = helix(10)
    dup[5] = dup[4]
    with pytest.raises(skelmorph.InputError, match="key0"):
        skelmorph.blend(dup, helix(10), 0.5)
    with pytest.raises(skelmorph.InputError, match="samples=N"):
        skelmorph.blend(helix(10), helix(12), 0.5)
    with pytest.raises(skelmorph.InputError, match="method must be 'q' or 'a', got 'z'"):
        skelmorph.blend(helix(10), spiral(10), 0.5, method="z")
    with pytest.raises(skelmorph.InputError, match=r"t must be in \[0, 1\]"):
        skelmorph.blend(helix(10), spiral(10), 1.5)
    with pytest.raises(skelmorph.InputError, match="closed=True"):
        skelmorph.blend(helix(10), spiral(10), 0.5, closed=True)


# ---- tubes and convolution surfaces -------------------------------------------------------------

def test_tube_equals_the_command_line(tmp_path):
    c = helix(60)
    write_xyz(tmp_path / "c.xyz", c)
    cli("tube", tmp_path / "c.xyz", "--radius", "0.1", "--sides", "12", "--caps", "round",
        "-o", tmp_path / "t.obj")
    m = skelmorph.tube(c, 0.1, sides=12, caps="round")
    v, f = read_obj(tmp_path / "t.obj")
    assert m.vertices.dtype == np.float64 and m.faces.dtype == np.int32
    assert m.normals.dtype == np.float32 and m.uv.shape == (len(m.vertices), 2)
    assert m.vertices.shape == v.shape and np.abs(m.vertices - v).max() <= 1e-12
    assert np.array_equal(m.faces, f)
    assert not m.vertices.flags.writeable  # a view of the mesh's memory
    # every ring vertex 0.1 from the skeleton's nearest edge (the tube's promise)
    d = distance_to_polyline(m.vertices, c)
    ring = np.abs(d - 0.1) < 0.1 * 0.01
    assert ring.mean() > 0.8 and m.volume() > 0


def distance_to_polyline(points, curve):
    a, b = curve[:-1], curve[1:]
    e = b - a
    best = np.full(len(points), np.inf)
    for i in range(len(e)):
        t = np.clip(((points - a[i]) @ e[i]) / (e[i] @ e[i]), 0, 1)
        best = np.minimum(best, np.linalg.norm(points - (a[i] + t[:, None] * e[i]), axis=1))
    return best


def test_tube_radius_field_and_closed_loop():
    c = ring(48)
    m = skelmorph.tube(c, np.array([[0, 0.1], [1, 0.3]]), sides=8)
    assert m.faces.shape == (2 * 8 * 48, 3)  # closed: n rings for n edges, no caps
    with pytest.raises(skelmorph.InputError, match="radius"):
        skelmorph.tube(c, -1.0)
    with pytest.raises(skelmorph.InputError, match="caps must be"):
        skelmorph.tube(helix(10), 0.1, caps="pointy")


def test_convolve_equals_the_command_line(tmp_path):
    c = helix(80, turns=1.0, r=0.4)
    write_xyz(tmp_path / "c.xyz", c)
    cli("convolve", tmp_path / "c.xyz", "--radius", "0.05", "--voxel", "0.01",
        "-o", tmp_path / "cli.vdb", "--mesh", tmp_path / "cli.obj")
    m = skelmorph.convolve(c, 0.05, 0.01, vdb=str(tmp_path / "py.vdb"))
    assert (tmp_path / "py.vdb").read_bytes() == (tmp_path / "cli.vdb").read_bytes()
    v, f = read_obj(tmp_path / "cli.obj")
    assert m.vertices.shape == v.shape and np.abs(m.vertices - v).max() <= 1e-12
    assert np.array_equal(m.faces.shape, f.shape)
    # the surface sits at the radius from the curve, away from the ends
    d = distance_to_polyline(m.vertices, c)
    assert np.median(np.abs(d - 0.05)) < 0.01 * 0.5


def test_unwritable_output_is_an_oserror(tmp_path):
    with pytest.raises(skelmorph.OutputError) as e:
        skelmorph.convolve(helix(20), 0.1, 0.05, vdb=str(tmp_path / "missing" / "x.vdb"))
    assert isinstance(e.value, OSError) and "missing" in str(e.value)



# ---- blend shapes ----------------------------------------------------------------------------

def wave(n):
    s = np.linspace(0, 1, n)
    return np.stack([2 * s, 0.3 * np.sin(4 * s), 0.2 * s * s], axis=1)


MIX_CASES = [("q", [], {}), ("a", ["--method", "a"], {"method": "a"}),
             ("minimal", ["--roll", "minimal"], {"roll": "minimal"})]


@pytest.mark.parametrize("name,flags,options", MIX_CASES, ids=[c[0] for c in MIX_CASES])
def test_blend_weighted_equals_the_command_line_bitwise(tmp_path, name, flags, options):
    keys = [spiral(30), helix(30), wave(30)]
    for k, key in enumerate(keys):
        write_xyz(tmp_path / f"k{k}.xyz", key)
    w = [0.5, 0.7, -0.2]
    cli("blend", *[tmp_path / f"k{k}.xyz" for k in range(3)], "--weights",
        ",".join(map(repr, w)), *flags, "-o", tmp_path / "out.xyz")
    got = skelmorph.blend_weighted(keys, w, **options)
    assert got.dtype == np.float64 and got.shape == (30, 3)
    assert np.array_equal(got, read_xyz(tmp_path / "out.xyz")), name


def test_mixer_is_the_blend_for_two_keys_and_keeps_lengths():
    k0, k1, k2 = spiral(40), helix(40), wave(40)
    L = lambda p: np.linalg.norm(np.diff(p, axis=0), axis=1)
    for t in [0.0, 0.25, 0.8]:
        a = skelmorph.Mixer([k0, k1]).evaluate([1 - t, t])
        assert np.abs(a - skelmorph.blend(k0, k1, t)).max() < 1e-12 * L(k0).sum() + 1e-15
    m = skelmorph.Mixer([k0, k1, k2])
    assert m.keys == 3 and m.points == 40
    w = np.array([0.2, 0.5, 0.3])
    mix = m.evaluate(w)
    want = w[0] * L(k0) + w[1] * L(k1) + w[2] * L(k2)
    assert np.abs(L(mix) - want).max() < 1e-9
    assert np.abs(m.evaluate([0, 0, 1]) - k2).max() < 1e-9
    # loops mix as loops: closed, and two of them by (1 - t, t) are the closed blend at t (to
    # the closure's tolerance)
    a = np.linspace(0, 2 * math.pi, 41)
    r0, r1 = ring(40), np.stack([1.5 * np.cos(a), 0.7 * np.sin(a), 0.3 * np.cos(2 * a)], axis=1)
    r1[-1] = r1[0]
    for t in [0.3, 0.7]:
        a = skelmorph.Mixer([r0, r1]).evaluate([1 - t, t])
        assert np.array_equal(a[0], a[-1])
        assert np.abs(a - skelmorph.blend(r0, r1, t)).max() < 1e-7
    # a (T, K) array gives a stack, row by row
    rows = np.array([[1, 0, 0], [0.2, 0.5, 0.3], [0.1, 0.1, 0.8]])
    stack = m.evaluate(rows)
    assert stack.shape == (3, 40, 3)
    assert np.array_equal(stack[1], mix)
    # resampled keys of any counts, frames on request
    pts, frames = skelmorph.blend_weighted([spiral(25), helix(41)], [0.5, 0.5], samples=33,
                                           return_frames=True)
    assert pts.shape == (33, 3) and frames.shape == (32, 3, 3)


def test_masks_act_on_part_of_the_curve_only():
    k0, k1 = wave(60), helix(60)
    m = skelmorph.Mixer([k0, k1])
    # the second key acts on u > 0.6 only (a mask); the first u < 0.5 is the first key's shape
    mask = np.array([[0.0, 0.0], [0.5, 0.0], [0.6, 1.0], [1.0, 1.0]])
    base = np.array([[0.0, 1.0], [0.5, 1.0], [0.6, 0.0], [1.0, 0.0]])
    got = m.evaluate([base, mask])
    L = np.linalg.norm(np.diff(got, axis=0), axis=1)
    L0, L1 = (np.linalg.norm(np.diff(k, axis=0), axis=1) for k in (k0, k1))
    u = np.concatenate([[0], np.cumsum(L0)]) / L0.sum()
    mid = 0.5 * (u[1:] + u[:-1])
    assert np.abs(L[mid < 0.5] - L0[mid < 0.5]).max() < 1e-12
    assert np.abs(L[mid > 0.6] - L1[mid > 0.6]).max() < 1e-12
    assert np.abs(got[u <= 0.5] - k0[u <= 0.5]).max() < 1e-9
    with pytest.raises(skelmorph.InputError, match="sum"):
        m.evaluate([base, 0.5])


@pytest.mark.parametrize("keys,weights,kw,message", [
    ([], [], {}, "at least one key"),
    ("spiral-helix", [0.5, 0.6], {}, "sum to"),
    ("spiral-helix", [0.5], {}, "1 for 2 keys"),
    ("spiral-helix", [3.0, -2.0], {}, "edge"),
    ("spiral-helix", [0.5, float("nan")], {}, "finite"),
    ("counts", [0.5, 0.5], {}, "samples=N"),
    ("ring-spiral", [0.5, 0.5], {}, "is open and keys[0] is closed"),
    ("spiral-helix", np.ones((2, 3)), {}, "(T, 2)"),
    ("spiral-helix", [0.5, 0.5], {"method": "z"}, "method"),
    ("spiral-helix", [0.5, 0.5], {"twists": [None]}, "twists"),
])
def test_bad_mixes_are_refused(keys, weights, kw, message):
    table = {"spiral-helix": [spiral(30), 3 * helix(30)], "counts": [spiral(30), helix(31)],
             "ring-spiral": [ring(30), spiral(31)]}
    with pytest.raises(skelmorph.InputError, match=re.escape(message)):
        skelmorph.blend_weighted(table.get(keys, keys) if isinstance(keys, str) else keys,
                                 weights, **kw)

# ---- scenes -----------------------------------------------------------------------------------

SCENE = textwrap.dedent("""\
    version = 1
    [timeline]
    frames = [1, 4]
    [[skeleton]]
    name = "arm"
    samples = 24
      [[skeleton.key]]
      frame = 1
      line = { from = [0, 0, 0], to = [2, 0, 0] }
      [[skeleton.key]]
      frame = 4
      arc = { radius = 1, angle = 2 }
    [[tube]]
    name = "arm_tube"
    skeleton = "arm"
    radius = 0.05
    sides = 8
    [[convolution]]
    name = "blob"
    skeletons = ["arm"]
    radius = 0.1
    voxel = 0.05
    mesh = true
    """)


def files_of(folder):
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file()}


def test_scene_run_writes_what_the_command_line_writes(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(SCENE)
    cli("run", path, "--out", tmp_path / "cli", "--quiet")
    s = skelmorph.Scene.load(str(path))
    assert (s.first, s.last, s.fps) == (1, 4, 24.0)
    assert s.skeletons == ["arm"] and s.tubes == ["arm_tube"] and s.convolutions == ["blob"]
    done = []
    report = s.run(str(tmp_path / "py"), threads=2, progress=lambda f, d, t: done.append(f))
    assert sorted(done) == [1, 2, 3, 4] and report["complete"] == [1, 2, 3, 4]
    cli_files, py_files = files_of(tmp_path / "cli"), files_of(tmp_path / "py")
    assert sorted(cli_files) == sorted(py_files) and len(py_files) > 8
    assert all(cli_files[k] == py_files[k] for k in cli_files)
    # a frame in memory is its files: curves bitwise, tube vertices within 1e-12
    fr = s.frame(3)
    v, _ = read_obj(tmp_path / "cli" / "arm.0003.obj")
    assert np.array_equal(fr.curves["arm"], v)
    tv, tf = read_obj(tmp_path / "cli" / "arm_tube.0003.obj")
    assert np.abs(fr.tubes["arm_tube"].vertices - tv).max() <= 1e-12
    assert np.array_equal(fr.tubes["arm_tube"].faces, tf)
    cv, _ = read_obj(tmp_path / "cli" / "blob.0003.obj")
    assert np.abs(fr.convolution_meshes["blob"].vertices - cv).max() <= 1e-12
    # skip_existing keeps every file
    again = s.run(str(tmp_path / "py"), skip_existing=True)
    assert again["written"] == 0 and again["kept"] == len(py_files) - 0 - len(
        [k for k in py_files if k.startswith(".skelmorph")])


def test_scene_errors_carry_the_command_lines_messages(tmp_path):
    bad = SCENE.replace("radius = 0.05", "radius = -0.05")
    with pytest.raises(skelmorph.InputError) as e:
        skelmorph.Scene.from_toml(bad, "bad.toml")
    path = tmp_path / "bad.toml"
    path.write_text(bad)
    r = cli("check", path, check=False)
    assert r.returncode == 2
    assert str(e.value).split(": ", 1)[1] in r.stderr  # the same message after the file name
    assert str(e.value).startswith("bad.toml:")  # file:line:column
    s = skelmorph.Scene.from_toml(SCENE)
    with pytest.raises(skelmorph.InputError, match="frames"):
        s.run(str(tmp_path / "o"), frames=(3, 9))
    with pytest.raises(skelmorph.InputError, match="outside"):
        s.frame(9)
    blocked = tmp_path / "file"
    blocked.write_text("")
    with pytest.raises(skelmorph.OutputError):
        s.run(str(blocked / "sub"))


def test_a_progress_callback_that_raises_stops_the_run(tmp_path):
    s = skelmorph.Scene.from_toml(SCENE)

    def progress(frame, done, total):
        raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        s.run(str(tmp_path / "o"), threads=1, progress=progress)
    assert not list((tmp_path / "o").glob("*.skelmorph-tmp.*"))


def test_ctrl_c_stops_a_long_convolve_within_a_second(tmp_path, interrupt_after):
    # a convolution of some seconds in a child python; SIGINT once it has started
    script = textwrap.dedent(f"""\
        import sys, numpy as np, skelmorph
        s = np.linspace(0, 1, 400)
        c = np.stack([0.4 * np.cos(12 * s), 0.4 * np.sin(12 * s), s], 1)
        print("started", flush=True)
        try:
            skelmorph.convolve(c, 0.05, 0.0008, vdb={str(tmp_path / 'x.vdb')!r})
        except KeyboardInterrupt:
            print("interrupted", flush=True)
            sys.exit(3)
        print("finished", flush=True)
        """)
    code, out, latency = interrupt_after(script, timeout=30)
    assert code == 3 and "interrupted" in out, out
    assert latency < 1.0, latency
    assert not (tmp_path / "x.vdb").exists()
    assert not list(tmp_path.glob("*.skelmorph-tmp.*"))


def test_help_and_stubs_show_the_signatures():
    sig = inspect.signature(skelmorph.blend)
    assert list(sig.parameters)[:3] == ["key0", "key1", "t"]
    assert sig.parameters["method"].kind is inspect.Parameter.KEYWORD_ONLY
    assert "(m, 3) float64" in skelmorph.blend.__doc__
    assert "float16 to longdouble" in skelmorph.__doc__
    stubs = pathlib.Path(skelmorph.__file__).with_name("__init__.pyi").read_text()
    for name in ["def blend(", "def tube(", "def convolve(", "class Scene:", "class Mesh:"]:
        assert name in stubs
    assert (pathlib.Path(skelmorph.__file__).with_name("py.typed")).exists()
