"""The timeline's marks, counted by hand: hidden frames of the selected point or the
share of every point, and keyframes."""

from __future__ import annotations

import numpy as np
import pytest

from livesketch.core.model import ControlPoint, Keyframe, Motion, Track, VideoRef
from livesketch.ui.frame_marks import frame_marks


def _point(pid: int, hidden: range, keys: tuple[int, ...], n: int = 20) -> ControlPoint:
    visible = np.ones(n, bool)
    visible[list(hidden)] = False
    return ControlPoint(pid, keyframes={f: Keyframe(f, 1.0, 2.0) for f in keys},
                        track=Track(np.zeros((n, 2)), visible))


def _motion(*points) -> Motion:
    return Motion(0, VideoRef("clip.mp4", 24.0, 64, 48, 20), points=list(points))


def test_one_point_marks_its_own_hidden_frames_and_keyframes():
    m = _motion(_point(0, range(5, 10), (0, 12)), _point(1, range(8, 14), (3,)))
    marks = frame_marks(m, 20, point_id=1)
    assert marks.points == 1
    assert np.flatnonzero(marks.hidden).tolist() == list(range(8, 14))
    assert set(marks.hidden.tolist()) == {0.0, 1.0}
    assert marks.keyframes == (3,)


def test_every_point_gives_the_share_hidden_on_each_frame():
    m = _motion(_point(0, range(5, 10), (0, 12)), _point(1, range(8, 14), (3, 12)))
    for selected in (None, 7):  # nothing selected, or an id the motion lacks
        marks = frame_marks(m, 20, point_id=selected)
        expected = np.zeros(20)
        expected[5:10] += 0.5
        expected[8:14] += 0.5
        assert np.array_equal(marks.hidden, expected)
        assert marks.keyframes == (0, 3, 12) and marks.points == 2


def test_untracked_points_and_tracks_of_another_clip_mark_nothing_hidden():
    untracked = ControlPoint(0, keyframes={4: Keyframe(4, 1.0, 1.0),
                                           30: Keyframe(30, 1.0, 1.0)})
    other = _point(1, range(0, 3), (2,), n=25)  # made for a longer video
    marks = frame_marks(_motion(untracked, other), 20)
    assert not marks.hidden.any() and len(marks.hidden) == 20
    assert marks.keyframes == (2, 4)  # frame 30 lies beyond the clip
    assert frame_marks(None, 20).points == 0
    assert frame_marks(None, 0).hidden.shape == (0,)


def test_next_and_previous_marks_stop_on_keyframes_and_where_stretches_begin():
    from livesketch.ui.frame_marks import KEYFRAMES, LOST, lost_from, mark_frames, next_mark

    m = _motion(_point(0, range(5, 10), (0, 12)), _point(1, range(8, 14), (3, 12)))
    one = frame_marks(m, 20, point_id=1)
    every = frame_marks(m, 20)
    assert one.stretches == ((1, 8, 14),)
    assert mark_frames(one, LOST) == [8]
    # Every point: point 1's stretch begins inside point 0's, and is a stop of its own.
    assert every.stretches == ((0, 5, 10), (1, 8, 14))
    assert mark_frames(every, LOST) == [5, 8]
    # Stretches shorter than a lost-point note's five frames are no stops (they show on
    # the strip all the same).
    short = frame_marks(_motion(_point(0, range(0, 5), ()), _point(1, range(7, 11), ())), 20)
    assert mark_frames(short, LOST) == [0] and short.hidden[7:11].tolist() == [0.5] * 4
    assert next_mark(every, 0, 1, KEYFRAMES) == 3
    assert next_mark(every, 3, 1, KEYFRAMES) == 12  # strictly after
    assert next_mark(every, 12, 1, KEYFRAMES) is None
    assert next_mark(every, 12, -1, KEYFRAMES) == 3
    assert next_mark(every, 0, -1, KEYFRAMES) is None
    assert next_mark(one, 0, 1, LOST) == 8 and next_mark(one, 8, 1, LOST) is None
    assert next_mark(one, 19, -1, LOST) == 8
    assert next_mark(every, 5, 1, LOST) == 8
    with pytest.raises(ValueError, match="unknown kind"):
        mark_frames(one, "frames")
    # What the status bar says there, frames from 1.
    assert lost_from(one, 8) == "point 2 is not found on frames 9 to 14"
    assert lost_from(one, 9) == ""
    both = frame_marks(_motion(_point(3, range(2, 8), ()), _point(4, range(2, 12), ())), 20)
    assert lost_from(both, 2) == "points 4 and 5 are not found from frame 3 (to 8, to 12)"
