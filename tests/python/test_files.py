"""The names of a run's files from the module (python/src/bind_files.cpp): frame_path and
scene_files name exactly the files `skelmorph run` writes (negative frames included: the
writer's NAME.-0003.EXT), is_closed is the library's loop rule, bad arguments are an
InputError naming them. Run by CTest (python_module), SKELMORPH_BIN the CLI.
"""
import os
import pathlib
import subprocess

import numpy as np
import pytest

import skelmorph

BIN = os.environ.get("SKELMORPH_BIN", "skelmorph")

SCENE = """version = 1
[timeline]
fps = 24
frames = [-3, 2]
[output]
mdd = true
[[skeleton]]
name = "s"
samples = 12
  [[skeleton.key]]
  frame = -3
  line = { from = [0, 0, 0], to = [0, 0, 2] }
  [[skeleton.key]]
  frame = 2
  spiral = { r0 = 1, r1 = 0.4, height = 1, turns = 1 }
[[tube]]
name = "t"
skeleton = "s"
radius = 0.1
sides = 6
"""


def test_scene_files_name_what_run_writes(tmp_path):
    scene = tmp_path / "neg.toml"
    scene.write_bytes(b"\xef\xbb\xbf" + SCENE.encode())  # a byte-order mark, as run reads it
    out = tmp_path / "out"
    subprocess.run([BIN, "run", str(scene), "--out", str(out), "--quiet", "--no-preview"], check=True)
    files = skelmorph.scene_files(str(scene), str(out))
    assert (files.first, files.last, files.velocity) == (-3, 2, "velocity")
    listed = set()
    for f in range(files.first, files.last + 1):
        for e in files.frame(f):
            assert e["path"] == skelmorph.frame_path(str(out), e["name"], f, e["ext"])
            listed.add(os.path.basename(e["path"]))
    listed |= {os.path.basename(c["path"]) for c in files.caches}
    assert sorted(c["format"] for c in files.caches) == ["mdd", "pc2"]
    written = {p.name for p in out.iterdir() if not p.name.startswith(".")
               and not p.name.endswith((".record", ".json"))}
    assert "t.-0003.obj" in listed and "s.0002.obj" in listed
    assert listed <= written, sorted(listed - written)
    # every frame file the run wrote is listed (the records and the report aside)
    frame_like = {n for n in written if n.count(".") >= 2 and not n.endswith((".pc2", ".mdd"))}
    assert frame_like <= listed, sorted(frame_like - listed)


def test_frame_path_naming():
    assert skelmorph.frame_path("d", "a", -3, "obj") == os.path.join("d", "a.-0003.obj")
    assert skelmorph.frame_path("d", "a", 0, "vdb") == os.path.join("d", "a.0000.vdb")
    assert skelmorph.frame_path(pathlib.Path("d"), "a", np.int64(123456), "obj") == \
        os.path.join("d", "a.123456.obj")


@pytest.mark.parametrize("args, word", [
    (("d", "a", 2 ** 40, "obj"), "frame"), (("d", "a", True, "obj"), "frame"),
    (("d", "a", 1.0, "obj"), "frame"), (("d", "a", None, "obj"), "frame"),
    (("d\0x", "a", 1, "obj"), "folder"), ((None, "a", 1, "obj"), "folder"),
    (("d", 3, 1, "obj"), "name"), (("d", "a", 1, b"obj"), "ext"),
])
def test_frame_path_refuses(args, word):
    with pytest.raises(skelmorph.InputError, match=word):
        skelmorph.frame_path(*args)


def test_scene_files_refuses(tmp_path):
    scene = tmp_path / "s.toml"
    scene.write_text(SCENE)
    files = skelmorph.scene_files(str(scene), str(tmp_path))
    for bad in (-4, 3, "1", None, 2 ** 70):
        with pytest.raises(skelmorph.InputError, match="frame"):
            files.frame(bad)
    with pytest.raises(skelmorph.InputError, match="no such file"):
        skelmorph.scene_files(str(tmp_path / "none.toml"), str(tmp_path))
    with pytest.raises(skelmorph.InputError, match="NUL"):
        skelmorph.scene_files(str(scene) + "\0junk", str(tmp_path))
    scene.write_text(SCENE.replace("sides = 6", "sides = 1"))
    with pytest.raises(skelmorph.InputError, match=r"s\.toml:\d+:\d+"):
        skelmorph.scene_files(str(scene), str(tmp_path))


def test_is_closed_is_the_loop_rule():
    a = np.linspace(0, 2 * np.pi, 9)
    loop = np.c_[np.cos(a), np.sin(a), 0 * a]
    loop[-1] = loop[0]
    assert skelmorph.is_closed(loop)
    assert skelmorph.Blender(loop, loop * 2).closed == skelmorph.is_closed(loop)
    assert not skelmorph.is_closed(loop[:-1])
    assert not skelmorph.is_closed(np.array([[0.0, 0, 0], [1, 0, 0], [0, 0, 0]]))
    with pytest.raises(skelmorph.InputError, match="points"):
        skelmorph.is_closed("abc")


OBJ_TWO = """o a
v 0 0 0
v 1 0 0
v 0 1 0
vt 0 0
vt 1 0
vt 0 1
f 1/1 2/2 3/3
o b
v 5 0 0
v 6 0 0
v 6 1 0
v 5 1 0
vt 0.5 0.5
f 4/4 5/4 6/4 7/4
"""


def test_read_mesh_picks_an_object_and_gives_its_corners_uvs(tmp_path):
    p = tmp_path / "two.obj"
    p.write_text(OBJ_TWO)
    whole = skelmorph.read_mesh(str(p))
    assert whole.vertices.shape == (7, 3) and list(whole.face_offsets) == [0, 3, 7]
    assert whole.uv.shape == (7, 2) and whole.uv[1].tolist() == [1.0, 0.0]
    b = skelmorph.read_mesh(str(p), object="b")
    assert b.vertices[:, 0].tolist() == [5.0, 6.0, 6.0, 5.0]
    assert list(b.face_offsets) == [0, 4] and list(b.face_vertices) == [0, 1, 2, 3]
    assert b.uv.tolist() == [[0.5, 0.5]] * 4
    with pytest.raises(skelmorph.InputError, match="c"):
        skelmorph.read_mesh(str(p), object="c")
    bare = tmp_path / "bare.obj"
    bare.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    assert skelmorph.read_mesh(str(bare)).uv is None
    with pytest.raises(skelmorph.InputError, match="object"):
        skelmorph.read_mesh(str(p), object=3)
