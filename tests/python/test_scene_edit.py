"""Scene.with_key_points (libscene's scene::withKeyPoints and reprepare, docs/python.md): a
key's points replaced without scene text give the frames of the scene parsed from the same
text, bit for bit, at whole and fractional frames, prepared or not; bad points are refused
as the parser refuses them, naming the skeleton and key; the scene it came from is unchanged."""
import numpy as np
import pytest

import skelmorph


def toml_points(p):
    return "[" + ", ".join("[%r, %r, %r]" % (float(a), float(b), float(c)) for a, b, c in p) + "]"


def scene_text(k0, k1, k2):
    return ("version = 1\n[timeline]\nframes = [1, 9]\n"
            "[[skeleton]]\nname = \"arm\"\nsamples = 40\nroll = \"minimal\"\n"
            "  [[skeleton.key]]\n  frame = 1\n  points = %s\n"
            "  [[skeleton.key]]\n  frame = 9\n  points = %s\n"
            "[[skeleton]]\nname = \"hand\"\nparent = \"arm\"\nat = 0.6\n"
            "  [[skeleton.key]]\n  frame = 1\n  points = %s\n"
            "[[tube]]\nname = \"arm_tube\"\nskeleton = \"arm\"\nradius = 0.05\nsides = 7\n"
            "[[tube]]\nname = \"hand_tube\"\nskeleton = \"hand\"\nradius = 0.02\n"
            % (toml_points(k0), toml_points(k1), toml_points(k2)))


def keys():
    u = np.linspace(0, 1, 30)
    return (np.stack([3 * u, 0.3 * np.sin(4 * u), 0 * u], 1),
            np.stack([np.cos(5 * u), np.sin(5 * u), 2 * u], 1),
            np.stack([0 * u[:8], 0.1 * np.arange(8), 0.02 * np.arange(8) ** 2], 1))


def same_frames(a, b, frames=(1, 3.5, 5, 8.25, 9)):
    for f in frames:
        x, y = a.frame(f), b.frame(f)
        for name in ("arm", "hand"):
            assert np.array_equal(x.curves[name], y.curves[name]), (name, f)
            assert np.array_equal(x.curve_frames[name], y.curve_frames[name]), (name, f)
        for name in ("arm_tube", "hand_tube"):
            assert np.array_equal(x.tubes[name].vertices, y.tubes[name].vertices), (name, f)
            assert np.array_equal(x.tubes[name].normals, y.tubes[name].normals), (name, f)


@pytest.mark.parametrize("prepared", [True, False])
def test_edited_keys_give_the_parsed_scenes_frames_bit_for_bit(prepared):
    k0, k1, k2 = keys()
    s = skelmorph.Scene.from_toml(scene_text(k0, k1, k2), name="<edit>")
    before = s.frame(4.5).curves["hand"].copy()
    if prepared:
        s.frame(1)  # prepared: only the edited skeleton is prepared again
    e0 = k0.copy()
    e0[7] += (0.1, 0.4, -0.2)
    e2 = k2 + (0.05, 0, 0.1)
    e = s.with_key_points("arm", 0, e0).with_key_points("hand", 0, e2)
    e = e.with_key_points("arm", 1, k1 * 1.1)
    ref = skelmorph.Scene.from_toml(scene_text(e0, k1 * 1.1, e2), name="<edit>")
    same_frames(e, ref)
    assert (e.path, e.first, e.last, e.skeletons, e.tubes) == (ref.path, ref.first, ref.last,
                                                              ref.skeletons, ref.tubes)
    assert np.array_equal(s.frame(4.5).curves["hand"], before)  # the first scene unchanged
    assert not np.array_equal(e.frame(4.5).curves["hand"], before)  # the edit moved it


def test_float32_and_lists_are_points_too():
    k0, k1, k2 = keys()
    s = skelmorph.Scene.from_toml(scene_text(k0, k1, k2))
    p = k0.astype(np.float32)
    ref = skelmorph.Scene.from_toml(scene_text(p.astype(np.float64), k1, k2))
    same_frames(s.with_key_points("arm", 0, p), ref, (2,))
    same_frames(s.with_key_points("arm", 0, p.astype(np.float64).tolist()), ref, (2,))


@pytest.mark.parametrize("skeleton, key, points, words", [
    ("leg", 0, None, "skeleton: the scene has no skeleton 'leg' (it has 'arm', 'hand')"),
    ("arm", 2, None, "key_index (skeleton 'arm' has 2 keys): 2 is not in [0, 1]"),
    ("arm", -1, None, "key_index (skeleton 'arm' has 2 keys): -1 is not in [0, 1]"),
    ("arm", True, None, "key_index: expected a key index of skeleton 'arm', got a bool"),
    ("arm", 1.0, None, "key_index (skeleton 'arm' has 2 keys): expected an integer"),
    ("arm", 0, [[0.0, 0, 0]], "skeleton 'arm' key 0 points has 1 point(s); at least 2 are needed"),
    ("arm", 0, [[0.0, 0, 0], [1, 0, 0], [1, 0, 0]], "skeleton 'arm' key 0 points: points 1 and 2 coincide"),
    ("arm", 1, [[0.0, 0, 0], [np.nan, 0, 0], [2, 0, 0]],
     "skeleton 'arm' key 1 points: point 1 (nan, 0, 0) is not finite"),
    ("arm", 1, [[0.0, 0, 0], [1.0, 0], [2.0, 0, 0]], "skeleton 'arm' key 1 points"),
    ("arm", 0, "points", "skeleton 'arm' key 0 points"),
    ("hand", 0, [[0.0, 0, 0], [1, 0, 0]], None),  # one key: any count
])
def test_bad_points_or_names_are_refused_naming_them(skeleton, key, points, words):
    k0, k1, k2 = keys()
    s = skelmorph.Scene.from_toml(scene_text(k0, k1, k2), name="<edit>")
    pts = k0 if points is None else points
    if words is None:
        assert s.with_key_points(skeleton, key, pts).frame(1).curves["hand"].shape == (2, 3)
        return
    with pytest.raises(skelmorph.InputError) as e:
        s.with_key_points(skeleton, key, pts)
    assert words in str(e.value)


def test_a_point_count_other_than_key_0s_is_refused_as_the_parser_refuses_it():
    u = np.linspace(0, 1, 5)
    a, b = np.stack([u, 0 * u, 0 * u], 1), np.stack([u, u, 0 * u], 1)
    text = ("version = 1\n[[skeleton]]\nname = \"s\"\n  [[skeleton.key]]\n  frame = 1\n"
            "  points = %s\n  [[skeleton.key]]\n  frame = 5\n  points = %s\n")
    s = skelmorph.Scene.from_toml(text % (toml_points(a), toml_points(b)), name="<n>")
    c = np.stack([np.linspace(0, 1, 6), np.zeros(6), np.ones(6)], 1)
    with pytest.raises(skelmorph.InputError) as edited:
        s.with_key_points("s", 1, c)
    with pytest.raises(skelmorph.InputError) as parsed:
        skelmorph.Scene.from_toml(text % (toml_points(a), toml_points(c)), name="<n>")
    assert "skeleton 's' key 1 has 6 points, key 0 has 5; set samples" in str(edited.value)
    assert str(edited.value) == str(parsed.value)  # word for word, the key 1 table's place
