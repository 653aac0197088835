"""Hostile inputs to the Python module: every bad value is an exception naming the
argument, never a crash; threads, signals and other threads' writes do not change results;
the module reads numbers as the command line does. docs/reliability.md lists each case.
Run by CTest (python_module) with PYTHONPATH at the build's python/ folder and SKELMORPH_BIN
the CLI.
"""
import math
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest

import skelmorph

BIN = os.environ.get("SKELMORPH_BIN", "skelmorph")


def helix(n, turns=2.0):
    s = np.linspace(0, 1, n)
    a = 2 * math.pi * turns * s
    return np.stack([np.cos(a), np.sin(a), 0.5 * turns * s], axis=1)


def ring(n, radius=1.0):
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


def write_17g(path, points):  # as a script printing %.17g writes them: exact doubles
    with open(path, "w") as f:
        for p in points:
            f.write(" ".join("%.17g" % c for c in p) + "\n")


def read_xyz(path):
    rows = [l.split() for l in open(path) if l.strip() and not l.startswith("#")]
    return np.array([[float(c) for c in r] for r in rows])


SCENE = textwrap.dedent("""\
    version = 1
    [timeline]
    frames = [1, 6]
    [[skeleton]]
    name = "arm"
    samples = 400
      [[skeleton.key]]
      frame = 1
      line = { from = [0, 0, 0], to = [2, 0, 0] }
      [[skeleton.key]]
      frame = 6
      arc = { radius = 1, angle = 2 }
    [[tube]]
    name = "arm_tube"
    skeleton = "arm"
    radius = 0.05
    sides = 8
    """)


def same_frame(a, b):
    return (a.frame == b.frame and a.curves.keys() == b.curves.keys()
            and all(np.array_equal(a.curves[k], b.curves[k]) for k in a.curves)
            and all(np.array_equal(a.tubes[k].vertices, b.tubes[k].vertices)
                    and np.array_equal(a.tubes[k].faces, b.tubes[k].faces) for k in a.tubes))


# ---- a fresh Scene shared by threads --------------------------------------------------------

def test_frames_from_threads_on_a_fresh_scene_equal_the_serial_ones():
    serial_scene = skelmorph.Scene.from_toml(SCENE)
    serial = {f: serial_scene.frame(f) for f in range(1, 7)}
    for trial in range(4):
        s = skelmorph.Scene.from_toml(SCENE)  # nobody has evaluated it yet
        start = threading.Barrier(8)
        got, errors = {}, []

        def work(k):
            try:
                start.wait()
                f = 1 + k % 6
                got[k] = (f, s.contacts() if k == 7 else s.frame(f))
            except Exception as e:  # noqa: BLE001 - any error fails the test below
                errors.append(repr(e))

        threads = [threading.Thread(target=work, args=(k,)) for k in range(8)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        assert not errors, errors
        for k, (f, r) in got.items():
            if k == 7:
                assert r == serial_scene.contacts()
            else:
                assert same_frame(r, serial[f]), (trial, k, f)


def test_a_progress_callback_may_evaluate_a_fresh_scene(tmp_path):
    s, other = skelmorph.Scene.from_toml(SCENE), skelmorph.Scene.from_toml(SCENE)
    frames = {}
    s.run(str(tmp_path / "o"), threads=2,
          progress=lambda f, d, t: frames.setdefault(f, other.frame(f)))
    reference = skelmorph.Scene.from_toml(SCENE)
    assert sorted(frames) == list(range(1, 7))
    assert all(same_frame(frames[f], reference.frame(f)) for f in frames)


# ---- every conversion checked ------------------------------------------------------------

K = helix(20)
BAD = ["abc", {}, 0.5 + 0j, [[0.5], [0.2, 0.3]], object(), b"xy"]


def entry_points():
    b = skelmorph.Blender(K, K[::-1].copy())
    m = skelmorph.Mixer([K, K[::-1].copy()])
    s = skelmorph.Scene.from_toml(SCENE)
    return {
        "key0": lambda v: skelmorph.Blender(v, K),
        "key1": lambda v: skelmorph.Blender(K, v),
        "twist": lambda v: skelmorph.Blender(K, K, twist=v),
        "samples": lambda v: skelmorph.Blender(K, K, samples=v),
        "method": lambda v: skelmorph.Blender(K, K, method=v),
        "t": lambda v: b.evaluate(v),
        "keys": lambda v: skelmorph.Mixer(v),
        "keys[1]": lambda v: skelmorph.Mixer([K, v]),
        "twists": lambda v: skelmorph.Mixer([K, K], twists=v),
        "weights": lambda v: m.evaluate(v),
        "weights[0]": lambda v: m.evaluate([v, 0.5]),
        "interp": lambda v: m.evaluate([0.5, 0.5], interp=v),
        "curve": lambda v: skelmorph.tube(v, 0.1),
        "radius": lambda v: skelmorph.tube(K, v),
        "sides": lambda v: skelmorph.tube(K, 0.1, sides=v),
        "caps": lambda v: skelmorph.tube(K, 0.1, caps=v),
        "profile": lambda v: skelmorph.tube(K, 0.1, profile=v),
        "cap_rings": lambda v: skelmorph.tube(K, 0.1, cap_rings=v),
        "closed": lambda v: skelmorph.tube(K, 0.1, closed=v),
        "curves": lambda v: skelmorph.convolve(v, 0.1, 0.05),
        "curves[1]": lambda v: skelmorph.convolve([K, v], 0.1, 0.05),
        "voxel": lambda v: skelmorph.convolve(K, 0.1, v),
        "lambda_": lambda v: skelmorph.convolve(K, 0.1, 0.05, lambda_=v),
        "adaptivity": lambda v: skelmorph.convolve(K, 0.1, 0.05, adaptivity=v),
        "vdb": lambda v: skelmorph.convolve(K, 0.1, 0.05, vdb=v),
        "velocity": lambda v: skelmorph.convolve(K, 0.1, 0.05, velocity=v),
        "frame": lambda v: s.frame(v),
        "path": lambda v: skelmorph.Scene.load(v),
        "text": lambda v: skelmorph.Scene.from_toml(v),
        "out": lambda v: s.run(v),
        "frames": lambda v: s.run(frames=v),
        "chunk": lambda v: s.run(chunk=v),
        "threads": lambda v: s.run(threads=v),
        "memory": lambda v: s.run(memory=v),
        "progress": lambda v: s.run(progress=v),
    }


@pytest.mark.parametrize("bad", BAD, ids=["str", "dict", "complex", "ragged", "object", "bytes"])
def test_every_entry_point_refuses_every_bad_type(bad):
    for name, call in entry_points().items():
        if isinstance(bad, (str, bytes)) and name in ("method", "interp", "caps", "profile", "vdb",
                                             "velocity", "path", "text", "out"):
            continue  # a str (pybind11 takes bytes for one) is the right type there
        with pytest.raises((TypeError, ValueError)) as e:
            call(bad)
        # ours name the argument; pybind11's TypeError lists the signature, names included
        assert name.split("[")[0] in str(e.value), (name, str(e.value))


@pytest.mark.parametrize("cls,use", [
    (skelmorph.Mesh, lambda o: o.volume()), (skelmorph.Mesh, lambda o: o.faces),
    (skelmorph.Mesh, lambda o: o.vertices), (skelmorph.Mesh, repr),
    (skelmorph.Blender, lambda o: o.evaluate(0.5)), (skelmorph.Blender, lambda o: o.points),
    (skelmorph.Mixer, lambda o: o.evaluate([1.0])), (skelmorph.Mixer, lambda o: o.keys),
    (skelmorph.Scene, lambda o: o.first), (skelmorph.Scene, lambda o: o.frame(1)),
    (skelmorph.Scene, lambda o: o.run()), (skelmorph.Frame, lambda o: o.curves),
])
def test_uninitialised_instances_are_refused(cls, use):
    with pytest.raises(TypeError, match="never initialised"):
        use(cls.__new__(cls))


def test_a_second_init_is_refused_and_changes_nothing():
    b = skelmorph.Blender(K, K[::-1].copy())
    before = b.evaluate(0.3)
    with pytest.raises(TypeError, match="already made"):
        b.__init__(ring(30), ring(30))
    assert b.points == 20 and np.array_equal(b.evaluate(0.3), before)
    m = skelmorph.Mixer([K, K])
    with pytest.raises(TypeError, match="already made"):
        m.__init__([ring(30)])


# ---- loops that miss by round-off close, as in files ------------------------------------------

def test_a_ring_that_misses_by_round_off_closes_as_on_the_command_line(tmp_path):
    r, k = ring(60), trefoil(80)
    r[-1] = r[0] + np.array([4.9e-16, 0, 0])
    k[-1] = k[0] + np.array([0, 4.9e-16, 0])
    assert not np.array_equal(r[0], r[-1]) and not np.array_equal(k[0], k[-1])
    write_17g(tmp_path / "r.xyz", r)
    write_17g(tmp_path / "k.xyz", k)
    b = skelmorph.Blender(r, k, samples=64)
    assert b.closed
    subprocess.run([BIN, "blend", tmp_path / "r.xyz", tmp_path / "k.xyz", "--t", "0.5",
                    "--samples", "64", "-o", tmp_path / "out.xyz"], check=True)
    got = b.evaluate(0.5)
    assert np.array_equal(got, read_xyz(tmp_path / "out.xyz"))
    assert np.array_equal(got[0], got[-1])
    tube = skelmorph.tube(r, 0.1, sides=8)
    assert tube.faces.shape == (2 * 8 * 60, 3)  # closed on itself: no caps


# ---- no file from an interrupted or refused call ----------------------------------------------

def test_ctrl_c_while_meshing_leaves_no_vdb(tmp_path):
    # A convolution whose meshing is a large share of the call; SIGINT late in the call, where
    # the .vdb was written before meshing (and stayed). Either the call finished (the file is
    # whole) or it was interrupted and left nothing.
    script = textwrap.dedent(f"""\
        import sys, time, numpy as np, skelmorph
        s = np.linspace(0, 1, 300)
        c = np.stack([0.4 * np.cos(9 * s), 0.4 * np.sin(9 * s), s], 1)
        print("started", flush=True)
        t = time.monotonic()
        done = False
        try:
            skelmorph.convolve(c, 0.05, 0.0015, vdb=sys.argv[1])
            done = True
            print("finished", time.monotonic() - t, flush=True)
        except KeyboardInterrupt as e:
            # the call stopped: "interrupted" (3); the call had finished: Python's own, no
            # message (4), raised once it returned
            late = done or not e.args
            print("late" if late else "interrupted", flush=True)
            sys.exit(4 if late else 3)
        """)
    vdb = tmp_path / "x.vdb"
    first = subprocess.run([sys.executable, "-c", script, str(vdb)], capture_output=True,
                           text=True, check=True)
    seconds = float(first.stdout.split()[-1])
    whole = vdb.stat().st_size
    vdb.unlink()
    interrupted = 0
    # Late in the call, where the meshing runs; the earlier fractions make an interruption
    # certain on a loaded machine whose calls run slower than the first.
    for fraction in [0.5, 0.7, 0.8, 0.9, 0.95]:
        p = subprocess.Popen([sys.executable, "-c", script, str(vdb)], stdout=subprocess.PIPE,
                             text=True)
        assert p.stdout.readline().strip() == "started"
        time.sleep(fraction * seconds)
        p.send_signal(signal.SIGINT)
        out, _ = p.communicate(timeout=60)
        if p.returncode == 3:  # the call was interrupted: it left nothing
            assert not vdb.exists(), fraction
            interrupted += 1
        else:  # the call ended before the signal: the file is whole, whatever the signal then
            # did to the script (exit 0, 4, or killed by SIGINT after its last print)
            assert ("finished" in out or "late" in out) and vdb.stat().st_size == whole, \
                (fraction, p.returncode, out)
            vdb.unlink()
        assert not list(tmp_path.glob("*.skelmorph-tmp.*"))
    assert interrupted > 0


def test_paths_with_a_nul_byte_are_refused(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "s.toml").write_text(SCENE)
    calls = {
        "vdb": lambda: skelmorph.convolve(K, 0.1, 0.05, vdb="c.vdb\0.txt"),
        "path": lambda: skelmorph.Scene.load("s.toml\0junk"),
        "out": lambda: skelmorph.Scene.from_toml(SCENE).run("outA\0/evil"),
        "base_dir": lambda: skelmorph.Scene.from_toml(SCENE, base_dir=".\0x"),
        "profile": lambda: skelmorph.tube(K, 0.1, profile="p.txt\0x"),
    }
    for name, call in calls.items():
        with pytest.raises(ValueError, match=name + ": embedded null byte"):
            call()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.toml"]


# ---- items 10, 11, 14: values the writers and the command line refuse ---------------------------

@pytest.mark.parametrize("name", ["surface", "density", "", "a b/c\n", "vel-x"])
def test_velocity_names_follow_the_scenes_rule(tmp_path, name):
    with pytest.raises(skelmorph.InputError, match="velocity is '.*'; expected a grid name"):
        skelmorph.convolve(K, 0.1, 0.05, vdb=str(tmp_path / "c.vdb"), velocity=name)
    assert not (tmp_path / "c.vdb").exists()
    scene = SCENE + '[output]\nvelocity = "%s"\n' % name.replace("\n", "\\n")
    with pytest.raises(skelmorph.InputError, match="velocity is"):
        skelmorph.Scene.from_toml(scene)


def test_infinite_uvs_are_refused_as_the_writers_refuse_them(tmp_path):
    with pytest.raises(skelmorph.InputError, match="texture coordinate of vertex 0 is not finite"):
        skelmorph.tube(K, 1e38)
    np.savetxt(tmp_path / "k.xyz", K, fmt="%.17g")
    r = subprocess.run([BIN, "tube", tmp_path / "k.xyz", "--radius", "1e38", "-o",
                        tmp_path / "k.obj"], capture_output=True, text=True)
    assert r.returncode == 2 and "texture coordinate of vertex 0" in r.stderr
    assert np.isfinite(skelmorph.tube(K, 1e30, uv="normalized").uv).all()


@pytest.mark.parametrize("value", [np.float32(0.5), np.float16(0.5), np.array(0.5),
                                   np.longdouble(0.5)])
def test_numpy_scalars_are_numbers(value):
    b = skelmorph.Blender(K, K[::-1].copy())
    assert np.array_equal(b.evaluate(value), b.evaluate(0.5))
    assert np.array_equal(b.evaluate(np.int64(0)), b.evaluate(0.0))
    m = skelmorph.Mixer([K, K[::-1].copy()])
    assert np.array_equal(m.evaluate([value, value]), m.evaluate([0.5, 0.5]))
    assert np.array_equal(skelmorph.tube(K, value).vertices, skelmorph.tube(K, 0.5).vertices)


@pytest.mark.parametrize("kw,message", [
    ({"frames": 2**40}, "frames: 1099511627776 is not in"),
    ({"frames": (1, 2**40)}, "frames[1]: 1099511627776 is not in"),
    ({"frames": 2.5}, "frames: expected an integer"),
    ({"chunk": (0,)}, "chunk: expected (index, count)"),
    ({"chunk": "0/2"}, "chunk: expected (index, count), as the command line's --chunk I/N, got a str"),
    ({"chunk": (0, 2.0)}, "chunk[1]: expected an integer"),
])
def test_frames_and_chunks_name_the_argument(tmp_path, kw, message):
    with pytest.raises(skelmorph.InputError) as e:
        skelmorph.Scene.from_toml(SCENE).run(str(tmp_path / "o"), **kw)
    assert message in str(e.value)
    assert not (tmp_path / "o").exists()


def test_the_integer_hint_is_shown_only_for_integers():
    for bad in [None, {}, "abc"]:
        with pytest.raises(skelmorph.InputError) as e:
            skelmorph.tube(bad, 0.1)
        assert "dtype=float" not in str(e.value) and "curve: expected" in str(e.value)
    with pytest.raises(skelmorph.InputError, match=r"dtype int64 \(pass numpy.asarray"):
        skelmorph.tube(np.zeros((5, 3), dtype=np.int64), 0.1)
    with pytest.raises(skelmorph.InputError, match=r"t must be in \[0, 1\], got 1.00000001$"):
        skelmorph.Blender(K, K).evaluate(1.00000001)


@pytest.mark.parametrize("kw,message", [
    ({"adaptivity": float("nan")}, "adaptivity must be a number in [0, 1], got nan"),
    ({"adaptivity": -1}, "adaptivity must be a number in [0, 1], got -1"),
    ({"adaptivity": 5}, "adaptivity must be a number in [0, 1], got 5"),
    ({"vdb": ""}, "vdb: an empty path"),
    ({"vdb": "x.obj"}, "vdb: x.obj: unknown grid format '.obj' (expected .vdb)"),
    ({"max_voxels": float("nan")}, "max_voxels must be a number > 0 and at most the library's limit 4e+08, got nan"),
    ({"max_voxels": 0}, "max_voxels must be a number > 0 and at most the library's limit 4e+08, got 0"),
    ({"max_voxels": 1e300}, "at most the library's limit 4e+08, got 1e+300"),
    ({"max_voxels": float("inf")}, "at most the library's limit 4e+08, got inf"),
    ({"max_voxels": "many"}, "max_voxels: expected a number > 0, got a str"),
    # the budget the live preview sets: the library's refusal, with its estimate
    ({"max_voxels": 100, "vdb": "c.vdb"}, "would need about"),
])
def test_convolve_options_are_refused_before_any_work(tmp_path, monkeypatch, kw, message):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(skelmorph.InputError) as e:
        skelmorph.convolve(K, 0.1, 0.05, **kw)
    assert message in str(e.value)
    assert list(tmp_path.iterdir()) == []


# ---- an array changed by another thread during a call ----------------------------------------

def test_times_changed_by_another_thread_mid_call_do_not_reach_the_blend():
    b = skelmorph.Blender(helix(300), helix(300, turns=3.0))
    ts = np.linspace(0, 1, 400)
    good = ts.copy()
    stop = threading.Event()

    def scribble():  # runs while the call has the GIL released; sleeps let the call check
        while not stop.is_set():
            ts[200:] = -1e300
            time.sleep(0.0005)
            ts[200:] = good[200:]
            time.sleep(0.0005)

    writer = threading.Thread(target=scribble)
    writer.start()
    evaluated, end = 0, time.monotonic() + 20
    try:
        while evaluated < 20 and time.monotonic() < end:
            try:
                stack = b.evaluate(ts)
            except skelmorph.InputError as e:  # seen while checking: refused, as it should be
                assert "t must be in [0, 1], got -1e" in str(e)  # not 300 digits
                time.sleep(0.0003)  # to the writer's next half-period
                continue
            evaluated += 1
            assert np.isfinite(stack).all()
        assert evaluated > 0
    finally:
        stop.set()
        writer.join()


# ---- one rule, one message: the module and the command line say the library's words -------

GIB = "memory must be a positive number of GiB"


@pytest.mark.parametrize("kw,args,message,cli_message", [
    ({"frames": (4, 9)}, ["--frames", "4-9"],
     "frames 4-9 are outside the scene's frames 1-6 ([timeline] frames of ", None),
    ({"chunk": (3, 3)}, ["--chunk", "3/3"], "chunk 3/3: expected I/N, 0 <= I < N", None),
    ({"chunk": (0, 7)}, ["--chunk", "0/7"], "chunk 0/7: 6 frame(s) to split (", None),
    ({"memory": float("nan")}, ["--memory", "nan"], GIB, "--" + GIB),
    ({"memory": float("inf")}, ["--memory", "inf"], GIB, "--memory: Value inf not in range"),
])
def test_a_bad_run_selection_reads_alike_in_the_module_and_the_command_line(
        tmp_path, kw, args, message, cli_message):
    (tmp_path / "s.toml").write_text(SCENE)
    with pytest.raises(skelmorph.InputError) as e:
        skelmorph.Scene.load(str(tmp_path / "s.toml")).run(str(tmp_path / "o"), **kw)
    assert str(e.value).startswith(message), str(e.value)  # the library's words, not reworded
    r = subprocess.run([BIN, "run", str(tmp_path / "s.toml"), "--out", str(tmp_path / "c")] + args,
                       capture_output=True, text=True)
    assert r.returncode == 2 and (cli_message or message) in r.stderr, r.stderr
    assert not (tmp_path / "o").exists() and not (tmp_path / "c").exists()


def test_the_cap_rings_limit_is_the_same_everywhere(tmp_path):
    with pytest.raises(skelmorph.InputError, match=r"cap_rings must be in \[1, 10000\], got 10001"):
        skelmorph.tube(K, 0.1, caps="round", cap_rings=10001)
    assert skelmorph.tube(K, 0.1, sides=3, caps="round", cap_rings=10000).vertices.shape[0] > 0
    with pytest.raises(skelmorph.InputError, match="cap_rings"):
        skelmorph.Scene.from_toml(SCENE + "cap_rings = 10001\n")
    skelmorph.Scene.from_toml(SCENE + "cap_rings = 10000\n")
    np.savetxt(tmp_path / "k.xyz", K, fmt="%.17g")
    for rings, code in [(10000, 0), (10001, 2)]:
        r = subprocess.run([BIN, "tube", tmp_path / "k.xyz", "--radius", "0.1", "--sides", "3",
                            "--caps", "round", "--cap-rings", str(rings), "-o",
                            tmp_path / f"k{rings}.obj"], capture_output=True, text=True)
        assert r.returncode == code, r.stderr


def test_a_profile_is_the_same_from_the_module_a_scene_and_the_command_line(tmp_path):
    # skin::resolveProfile for all three: the square, and a clockwise polygon
    f = skelmorph.Scene.from_toml(SCENE.replace("sides = 8", 'profile = "square"')).frame(1)
    square = skelmorph.tube(f.curves["arm"], 0.05, profile="square")
    assert f.tubes["arm_tube"].faces.shape == square.faces.shape  # 4 sides, not the circle's
    assert np.array_equal(f.tubes["arm_tube"].faces, square.faces)
    tri = np.array([[0.0, 1.0], [1.0, -1.0], [-1.0, -1.0]])
    np.savetxt(tmp_path / "tri.txt", tri, fmt="%.17g")
    mine = skelmorph.tube(K, 0.1, profile=tri)
    from_file = skelmorph.tube(K, 0.1, profile=str(tmp_path / "tri.txt"))
    assert np.array_equal(mine.vertices, from_file.vertices)
    # an empty polygon is refused, not taken for the default circle
    with pytest.raises(skelmorph.InputError, match="at least 3 points"):
        skelmorph.tube(K, 0.1, profile=np.zeros((0, 2)))
