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


def test_where_one_carry_stopped_the_other_end_alone_fills():
    truth = np.column_stack([np.arange(10.0), np.zeros(10)])
    verified = np.ones((1, 10), bool)
    verified[0, 2:8] = False  # frames 2..7 between verified 1 and 8
    positions = truth[None].copy()
    exact = _carry_of(truth, np.zeros(2))

    def carry(i, a, b):
        out = exact(i, a, b)
        if b > a:
            out[3:] = np.nan  # the forward carry stopped after frame 4
        return out + (0.0 if b > a else 0.25)  # the backward one is 0.25 px off

    out = flow_fill(positions, verified, carry, radius=10.0)
    w = (np.arange(2, 5) - 1) / 7.0
    np.testing.assert_allclose(out[0, 2:5, 0], truth[2:5, 0] + w * 0.25, atol=1e-12)
    np.testing.assert_allclose(out[0, 5:8, 0], truth[5:8, 0] + 0.25, atol=1e-12)
    # Both stopped: the fill already there stays.
    nothing = flow_fill(positions + 1.0, verified, lambda i, a, b: np.full((abs(b - a), 2),
                                                                           np.nan), 10.0)
    np.testing.assert_array_equal(nothing, positions + 1.0)


def test_an_estimate_on_another_points_track_is_refused():
    # Point 1 sits at x = 6 throughout; point 0's flow slides onto it (a look-alike
    # passing over): the frames where the carry comes within 4.5 px keep their fill.
    verified = np.array([[True] + [False] * 5, [True] * 6])
    positions = np.zeros((2, 6, 2))
    positions[1, :, 0] = 6.0

    def carry(i, a, b):
        return np.column_stack([np.arange(1.0, 6.0) * 1.5, np.zeros(5)])

    out = flow_fill(positions, verified, carry, radius=100.0, apart=4.5)
    carried = np.arange(1.0, 6.0) * 1.5
    np.testing.assert_allclose(out[0, 1:, 0], np.where(np.abs(carried - 6.0) > 4.5,
                                                       carried, 0.0))
    np.testing.assert_array_equal(out[1], positions[1])


def test_patch_correlation_tells_the_same_patch_from_a_change():
    from livesketch.tracking.visibility import patch_correlation

    frames, shift = translation_clip(n_frames=3, velocity=(1.25, 0.5))
    a, b = (np.ascontiguousarray(f[..., 0]) for f in frames[:2])
    xy = np.array([60.0, 50.0])
    assert patch_correlation(a, xy, b, xy + shift[1]) > 0.95
    assert patch_correlation(a, xy, b, xy + shift[1] + (9.0, 0.0)) < 0.7
    flat = np.full_like(b, 128)
    assert patch_correlation(a, xy, flat, xy) == 0.0


def test_a_carry_ends_where_something_covers_the_point():
    frames, shift = translation_clip(n_frames=14, velocity=(1.0, 0.0))
    frames = frames.copy()
    start = np.array([60.0, 60.0])
    for t in range(8, 14):  # a flat gray square over the point from frame 8 on
        x, y = (start + shift[t]).astype(int)
        frames[t, y - 14:y + 15, x - 14:x + 15] = 128
    s = TrackerSession(ArrayVideo(frames), TrackerParams(fill_by_flow=4.0))
    s.add_point(0, {0: tuple(start)})
    s.solve()
    out = s._carried(start + shift[2], 2, 13)  # frames 3..13
    np.testing.assert_allclose(out[:5], (start + shift)[3:8], atol=0.2)
    assert np.isnan(out[5:]).all()  # from frame 8, where the square arrives
