"""Undoing an edit in the session: removing the keyframe just set gives back the tracks
that were there before it (the candidates its search merged in and the chains it cut
are put back)."""

import numpy as np
import pytest

from livesketch.io.video import ArrayVideo
from livesketch.tracking import TrackerSession
from livesketch.tracking.synthetic import object_clip


def _session(sc):
    s = TrackerSession(ArrayVideo(sc.frames))
    for i, p in enumerate(sc.tracks[0]):
        s.add_point(i, {0: (float(p[0]), float(p[1]))})
    return s


def _snapshot(s):
    return {i: (s.track(i).positions.copy(), s.track(i).visible.copy()) for i in s.point_ids}


# (3, 25) failed before the undo: point 3 came back up to 2.9 px off on 35 of its 36 frames.
@pytest.mark.parametrize("point, frame, drag", [(1, 14, (6.0, -4.0)), (3, 25, (-5.0, 3.0))])
def test_removing_the_keyframe_just_set_restores_every_track(point, frame, drag):
    sc = object_clip(192, 144, n_frames=36, n_points=6, seed=1)
    s = _session(sc)
    s.solve()
    before = _snapshot(s)
    x, y = before[point][0][frame] + drag
    s.set_keyframe(point, frame, float(x), float(y))
    s.solve()
    assert np.abs(s.track(point).positions[frame] - (x, y)).max() < 1e-9
    s.remove_keyframe(point, frame)
    s.solve()
    after = _snapshot(s)
    for i in before:
        np.testing.assert_array_equal(after[i][0], before[i][0])
        np.testing.assert_array_equal(after[i][1], before[i][1])
