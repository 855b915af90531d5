"""The optional fill of unverified frames by the point's own flow (``fill_by_flow``):
exact blends from both verified ends, the gate against the neighbours' fill, and the
session's carried stretches (exact on a translation, reused by a re-solve)."""

import numpy as np

from livesketch.io.video import ArrayVideo
from livesketch.tracking import TrackerParams, TrackerSession
from livesketch.tracking.synthetic import translation_clip
from livesketch.tracking.visibility import flow_fill


def _carry_of(truth, drift):
    """A flow that follows ``truth`` (T, 2) but drifts ``drift`` px per step."""
    def carry(i, a, b):
        s = 1 if b > a else -1
        frames = np.arange(a + s, b + s, s)
        return truth[frames] + np.abs(frames - a)[:, None] * drift
    return carry


def test_a_stretch_between_verified_frames_blends_both_ends_linearly():
    truth = np.column_stack([np.arange(10.0) * 3, np.full(10, 5.0)])
    verified = np.ones((1, 10), bool)
    verified[0, 3:7] = False  # frames 3..6, verified ends 2 and 7
    positions = truth[None].copy()
    positions[0, 3:7] += 1.0  # the neighbours' fill, 1.4 px off
    drift = np.array([0.5, 0.0])
    out = flow_fill(positions, verified, _carry_of(truth, drift), radius=10.0)
    frames = np.arange(3, 7)
    w = (frames - 2) / 5.0
    # Forward drifts +0.5 per step from frame 2, backward +0.5 per step from frame 7.
    expected_x = truth[frames, 0] + (1 - w) * 0.5 * (frames - 2) + w * 0.5 * (7 - frames)
    np.testing.assert_allclose(out[0, frames, 0], expected_x, atol=1e-12)
    np.testing.assert_allclose(out[0, frames, 1], 5.0)
    np.testing.assert_array_equal(out[0, verified[0]], truth[verified[0]])


def test_the_ends_of_the_clip_are_carried_from_their_one_verified_side():
    truth = np.column_stack([np.arange(8.0), np.arange(8.0) * 2])
    verified = np.zeros((1, 8), bool)
    verified[0, 3:5] = True
    positions = np.zeros((1, 8, 2))
    positions[0, 3:5] = truth[3:5]
    out = flow_fill(positions, verified, _carry_of(truth, np.zeros(2)), radius=100.0)
    np.testing.assert_allclose(out[0], truth, atol=1e-12)


def test_where_the_flow_parts_from_the_neighbours_fill_the_fill_is_kept():
    truth = np.zeros((12, 2))
    verified = np.ones((2, 12), bool)
    verified[0, 4:] = False  # to the end: only the forward carry, g = t - 3
    positions = np.zeros((2, 12, 2))
    drift = np.array([2.0, 0.0])  # the flow rides an occluder away, 2 px per frame
    out = flow_fill(positions, verified, _carry_of(truth, drift), radius=3.0,
                    rows=np.array([0]))
    g = np.arange(4, 12) - 3
    agree = 2.0 * g <= 3.0 * np.sqrt(g)  # g = 1, 2: the flow; later: the fill
    np.testing.assert_allclose(out[0, 4:, 0], np.where(agree, 2.0 * g, 0.0))
    np.testing.assert_array_equal(out[1], positions[1])  # a row not asked for


def test_a_track_verified_everywhere_or_nowhere_is_left_alone():
    positions = np.random.default_rng(0).normal(size=(2, 6, 2))
    verified = np.array([[True] * 6, [False] * 6])

    def carry(i, a, b):
        raise AssertionError("nothing to carry")

    np.testing.assert_array_equal(flow_fill(positions, verified, carry, 5.0), positions)


def test_the_session_carries_hidden_frames_exactly_on_a_translation_and_reuses_them():
    frames, shift = translation_clip(n_frames=16, velocity=(1.5, -0.5))
    s = TrackerSession(ArrayVideo(frames), TrackerParams(fill_by_flow=4.0))
    start = np.array([60.0, 60.0])
    s.add_point(0, {0: tuple(start)})
    res = s.solve()[0]
    err = np.linalg.norm(res.positions - (start + shift), axis=1)
    assert res.visible.all() and err.max() <= 0.5
    # Every frame verified: nothing carried, nothing cached.
    assert s._points[0].seen_carry == {}
    # The carry itself, from frame 3 to frame 12 and back: Lucas-Kanade on a
    # translation lands on the truth.
    fwd = s._carried(start + shift[3], 3, 12)
    bwd = s._carried(start + shift[12], 12, 3)
    np.testing.assert_allclose(fwd, (start + shift)[4:13], atol=0.2)
    np.testing.assert_allclose(bwd, (start + shift)[3:12][::-1], atol=0.2)


def test_a_re_solve_carries_nothing_twice_and_drops_what_it_no_longer_uses(monkeypatch):
    from test_tracking_visibility import _vanishing_patch_clip

    frames, centers = _vanishing_patch_clip()
    s = TrackerSession(ArrayVideo(frames), TrackerParams(fill_by_flow=4.0))
    s.add_point(0, {0: tuple(centers[0])})
    res = s.solve()[0]
    # Alone, nothing vouches for it after its keyframe: frames 1..29 are one stretch,
    # carried forward from frame 0 (the clip's end: no backward carry).
    assert res.visible[0] and not res.visible[1:].any()
    assert list(s._points[0].seen_carry) == [(0, 29, (50.0, 60.0))]
    calls = []
    real = s._carried
    monkeypatch.setattr(s, "_carried", lambda *a: calls.append(a[1:]) or real(*a))
    s.solve()  # nothing changed: nothing is carried again
    assert calls == []
    # A drag on frame 20: the chains from the new keyframe vouch for every frame, so
    # nothing is carried and the old stretch is dropped from the cache.
    s.set_keyframe(0, 20, float(res.positions[20, 0]) + 3.0, float(res.positions[20, 1]))
    after = s.solve()[0]
    assert after.visible.all()
    assert calls == [] and s._points[0].seen_carry == {}
