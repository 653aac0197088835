"""Scene.frame at a fractional frame (sub-frames for motion blur and sub-frame simulation):
the curve and the tube at 12.5 lie between frames 12 and 13 (docs/scene-format.md)."""
import math
import os

import numpy as np
import pytest

import skelmorph

# A bar keyed at frames 12 and 13, swept linearly in time (same frames, constant radius):
# each point and tube vertex at 12 + t is (1 - t) of frame 12's plus t of frame 13's.
BAR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data", "subframe_bar.toml")


def test_a_sub_frame_of_a_linear_bar_lies_between_its_frames():
    s = skelmorph.Scene.load(BAR)
    a, b = s.frame(12), s.frame(13)
    assert a.frame == 12 and isinstance(a.frame, int)
    for f in (12.25, 12.5, 12.75, np.float32(12.5)):
        t = float(f) - 12
        m = s.frame(f)
        assert m.frame == float(f)
        want = (1 - t) * a.curves["bar"] + t * b.curves["bar"]
        assert np.abs(m.curves["bar"] - want).max() < 1e-12
        assert np.linalg.norm(m.curves["bar"][5] - a.curves["bar"][5]) > 0.1  # it moves
        ta, tb, tm = (x.tubes["bar_tube"].vertices for x in (a, b, m))
        assert tm.shape == ta.shape
        assert np.abs(tm - ((1 - t) * ta + t * tb)).max() < 1e-12


def test_the_papers_blend_at_a_sub_frame_is_the_blend_at_its_time():
    s = skelmorph.Scene.demo()
    f12, f13, mid = s.frame(12), s.frame(13), s.frame(12.5)
    for name, c in mid.curves.items():
        length = lambda p: np.linalg.norm(np.diff(p, axis=0), axis=1).sum()  # noqa: E731
        a, b = f12.curves[name], f13.curves[name]
        apart = np.abs(a - b).max()
        assert apart > 0  # the demo moves between 12 and 13
        assert np.abs(c - a).max() < apart and np.abs(c - b).max() < apart
        lo, hi = sorted((length(a), length(b)))
        assert lo - 1e-9 <= length(c) <= hi + 1e-9


@pytest.mark.parametrize("bad, words", [
    (math.nan, "not a frame"), (math.inf, "not a frame"), (0.5, "outside the scene's frames"),
    (24.01, "outside the scene's frames"), ("12", "frame: expected a frame number"),
    (True, "frame: expected a frame number"),
])
def test_a_frame_that_is_not_one_of_the_scenes_is_refused(bad, words):
    s = skelmorph.Scene.load(BAR)
    with pytest.raises(skelmorph.InputError, match=words):
        s.frame(bad)
