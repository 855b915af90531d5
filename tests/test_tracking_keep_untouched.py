"""A drag re-solves the dragged point's look-alike group (Eq. 2); the members it did not
touch, whose chosen paths come out the same, keep their tracks exactly
(``TrackerParams.keep_untouched``)."""

import numpy as np
import pytest

from livesketch.io.video import ArrayVideo
from livesketch.tracking import TrackerParams, TrackerSession
from livesketch.tracking.synthetic import limb_clip

# The limb clip's legs carry one texture: the middle points of the two legs (6 and 8)
# are one look-alike group, and so are the tips (7 and 9).
DRAGGED, OTHER, FRAME = 6, 8, 27


@pytest.fixture(scope="module")
def limbs():
    return limb_clip(320, 240, n_frames=48, speed=2.0)


def _drag_and_compare(limbs, **params):
    s = TrackerSession(ArrayVideo(limbs.frames), TrackerParams(**params))
    for i, xy in enumerate(limbs.tracks[0]):
        s.add_point(i, {0: (float(xy[0]), float(xy[1]))})
    s.solve()
    assert [DRAGGED, OTHER] in s._groups({i: s.keyframes(i) for i in range(len(limbs.tracks[0]))})
    before = s.track(OTHER)
    s.set_keyframe(DRAGGED, FRAME, *map(float, limbs.tracks[FRAME, DRAGGED]))
    solved = s.solve()
    assert OTHER in solved  # its group was solved again
    return s, before, s.track(OTHER)


def test_the_other_look_alike_keeps_its_track_when_its_path_stays(limbs):
    s, before, after = _drag_and_compare(limbs)
    np.testing.assert_array_equal(after.positions, before.positions)
    np.testing.assert_array_equal(after.visible, before.visible)
    # The dragged point itself took the drag.
    np.testing.assert_allclose(s.track(DRAGGED).positions[FRAME], limbs.tracks[FRAME, DRAGGED])


def test_without_it_the_check_and_fill_move_the_untouched_point(limbs):
    # The same drag re-checks and re-fills the other leg against the new track of the
    # dragged one: its path is the same, yet frames move (the effect the switch stops).
    _, before, after = _drag_and_compare(limbs, keep_untouched=False)
    moved = np.linalg.norm(after.positions - before.positions, axis=1) > 0.01
    assert moved.sum() >= 10
