"""Frames the visibility check cannot verify, reported visible where the path found the
point and its neighbours' motion agrees (``TrackerParams.report_consistent``)."""

import numpy as np
import pytest
from test_tracking_visibility import _moving_group

from livesketch.io.video import ArrayVideo
from livesketch.tracking import TrackerParams, TrackerSession
from livesketch.tracking.synthetic import limb_clip
from livesketch.tracking.visibility import neighbour_fill


def test_neighbour_fill_says_where_the_neighbours_vouch_for_the_path():
    truth = _moving_group()
    pos = truth.copy()
    pos[0, 3:6] = [200.0, 200.0]  # wandered off: replaced, not vouched for
    pos[1, 6:8] = truth[1, 6:8] + [0.5, 0.0]  # 0.5 px off, within 1 px * sqrt(g): kept
    verified = np.ones(pos.shape[:2], bool)
    verified[0, 3:6] = verified[1, 6:8] = False
    out, agreed = neighbour_fill(pos, verified, radius=1.0, with_agreement=True)
    np.testing.assert_array_equal(out, neighbour_fill(pos, verified, radius=1.0))
    expected = np.zeros_like(verified)
    expected[1, 6:8] = True
    np.testing.assert_array_equal(agreed, expected)


def test_no_agreement_where_too_few_neighbours_carry():
    pos = _moving_group(n_points=3)
    verified = np.ones(pos.shape[:2], bool)
    verified[0, 4] = False  # on the path's position, but two neighbours carry nothing
    out, agreed = neighbour_fill(pos, verified, radius=1.0, with_agreement=True)
    np.testing.assert_array_equal(out, pos)
    assert not agreed.any()


def _solve(sc, drags=(), **params):
    """Positions (P, T, 2) and visible (P, T) after the first solve and after each drag
    ``(point, frame)`` to the truth."""
    s = TrackerSession(ArrayVideo(sc.frames), TrackerParams(**params))
    for i, xy in enumerate(sc.tracks[0]):
        s.add_point(i, {0: (float(xy[0]), float(xy[1]))})
    out = []
    for step in [None, *drags]:
        if step is not None:
            i, f = step
            s.set_keyframe(i, f, *map(float, sc.tracks[f, i]))
        s.solve()
        n = len(sc.tracks[0])
        out.append((np.stack([s.track(i).positions for i in range(n)]),
                    np.stack([s.track(i).visible for i in range(n)])))
    return out


@pytest.fixture(scope="module")
def limbs():
    return limb_clip(320, 240, n_frames=48, speed=2.0)


def test_frames_it_adds_are_seen_and_right_and_positions_do_not_move(limbs):
    """The legs turn fast at twice the speed, so their flow runs break while the path
    stays on them: those frames were reported hidden. What is added is truly visible and
    within 4 px of the truth; the tracks themselves are the same."""
    [(pos, vis)] = _solve(limbs)
    [(pos_off, vis_off)] = _solve(limbs, report_consistent=False)
    np.testing.assert_array_equal(pos, pos_off)
    assert np.all(vis >= vis_off)
    added = (vis & ~vis_off).T  # (T, P) like the scene's truth
    err = np.linalg.norm(pos.transpose(1, 0, 2) - limbs.tracks, axis=-1)
    assert added.sum() >= 100
    assert not (added & ~limbs.visible).any()
    assert np.mean(err[added] < 4.0) >= 0.95


def test_after_drags_the_fill_still_anchors_on_verified_frames_only(limbs):
    """A re-solve fills the dragged point from the other points' verified frames, not
    from what they report: the same positions as with the rule off, drag after drag."""
    drags = [(7, 12), (9, 30), (6, 20)]
    on = _solve(limbs, drags)
    off = _solve(limbs, drags, report_consistent=False)
    for (pos, vis), (pos_off, vis_off) in zip(on, off, strict=True):
        np.testing.assert_array_equal(pos, pos_off)
        assert np.all(vis >= vis_off)
    assert any((vis & ~vis_off).any() for (_, vis), (_, vis_off) in zip(on, off, strict=True))


def test_a_stretch_no_neighbour_was_seen_through_vouches_for_nothing():
    # The neighbours are verified on the anchor frames 2 and 6 but on no step between
    # (an occluder over all of them): their "motion" there is none, and a path standing
    # still agrees with it without any evidence.
    pos = _moving_group()
    pos[0, 3:6] = pos[0, 2]
    verified = np.ones(pos.shape[:2], bool)
    verified[:, 3:6] = False
    _, agreed = neighbour_fill(pos, verified, radius=100.0, rows=np.array([0]),
                               with_agreement=True)
    assert not agreed.any()
    # Seen through on every step, the same stretch is vouched for.
    verified[1:, 3:6] = True
    _, agreed = neighbour_fill(pos, verified, radius=100.0, rows=np.array([0]),
                               with_agreement=True)
    assert agreed[0, 3:6].all()
