"""Scene.frame(f)'s curve frames and [[deform]] meshes (python/src/bind_scene.cpp) over
scenes/deform_snake.toml: on the rest key's frame the deformed mesh is the input mesh bit for
bit; on another frame it is what `skelmorph run` writes (the OBJ writer writes the shortest
round-trip decimal, so the parse is exact); each curve frame is a rotation whose first column
is its edge's direction. Run by CTest (python_module), SKELMORPH_BIN the CLI.
"""
import os
import pathlib
import subprocess

import numpy as np
import pytest

import skelmorph

BIN = os.environ.get("SKELMORPH_BIN", "skelmorph")
SCENES = pathlib.Path(__file__).resolve().parents[2] / "scenes"
SCENE = SCENES / "deform_snake.toml"


def obj_rows(path, tag):
    """The float rows of an OBJ's `tag` lines ('v' or 'vn'), as Python parses them."""
    rows = []
    with open(path) as f:
        for line in f:
            parts = line.split()
            if parts and parts[0] == tag:
                rows.append([float(x) for x in parts[1:4]])
    return np.array(rows, dtype=np.float64).reshape(-1, 3)


def bits(a):
    return np.ascontiguousarray(a, dtype=np.float64).view(np.uint64)


@pytest.fixture(scope="module")
def scene():
    return skelmorph.Scene.load(str(SCENE))


def test_rest_frame_gives_the_input_mesh_bitwise(scene):
    frame = scene.frame(scene.first)  # the rest key's frame (rest = 0, the key on frame 1)
    assert sorted(frame.deforms) == ["snake"]
    snake = frame.deforms["snake"]
    assert sorted(snake) == ["normals", "positions"]
    mesh = SCENES / "meshes" / "snake.obj"
    v, vn = obj_rows(mesh, "v"), obj_rows(mesh, "vn")
    assert snake["positions"].shape == v.shape and snake["positions"].dtype == np.float64
    assert snake["normals"].shape == vn.shape
    assert np.array_equal(bits(snake["positions"]), bits(v))
    assert np.array_equal(bits(snake["normals"]), bits(vn))


@pytest.mark.parametrize("f", [7, 24])
def test_frame_equals_what_run_writes(scene, tmp_path, f):
    subprocess.run([BIN, "run", str(SCENE), "--out", str(tmp_path), "--frames", str(f),
                    "--quiet", "--no-preview"], check=True)
    written = tmp_path / f"snake.{f:04d}.obj"
    snake = scene.frame(f).deforms["snake"]
    v, vn = obj_rows(written, "v"), obj_rows(written, "vn")
    assert len(v) > 1000
    assert np.array_equal(bits(snake["positions"]), bits(v))
    assert np.array_equal(bits(snake["normals"]), bits(vn))
    # the mesh moved off its rest
    rest = scene.frame(scene.first).deforms["snake"]["positions"]
    assert np.abs(snake["positions"] - rest).max() > 0.1


@pytest.mark.parametrize("f", [1, 9, 24])
def test_curve_frames_are_rotations_along_the_edges(scene, f):
    frame = scene.frame(f)
    assert sorted(frame.curve_frames) == sorted(frame.curves) == ["spine"]
    p = frame.curves["spine"]
    R = frame.curve_frames["spine"]
    assert p.shape == (40, 3)
    assert R.shape == (39, 3, 3) and R.dtype == np.float64
    eye = np.broadcast_to(np.eye(3), R.shape)
    assert np.abs(np.einsum("kji,kjl->kil", R, R) - eye).max() < 1e-12
    assert np.abs(np.linalg.det(R) - 1).max() < 1e-12
    edges = np.diff(p, axis=0)
    T = edges / np.linalg.norm(edges, axis=1, keepdims=True)
    assert np.abs(R[:, :, 0] - T).max() < 1e-9
    if f == 24:  # not the segment's: the curve coils, so the tangents turn
        assert np.abs(T - T[0]).max() > 0.5
