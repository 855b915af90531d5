"""Skip edges crossed by the flow, and which neighbours vote in the visibility check
(livesketch.tracking.visibility.bridge_skips, TrackerParams.bridge_skips / flow_voters)."""

import numpy as np

import livesketch.tracking.session as session_module
import livesketch.tracking.session_verify as verify_module
from livesketch.io.video import ArrayVideo
from livesketch.tracking import TrackerParams, TrackerSession
from livesketch.tracking.synthetic import translation_clip
from livesketch.tracking.visibility import bridge_skips

STARTS = np.array([[50.0, 40.0], [80.0, 60.0], [30.0, 70.0], [110.0, 50.0]])


def _gray(frames):
    return [f.mean(axis=2).astype(np.uint8) for f in frames]


def _record_checks(monkeypatch, record):
    """Call ``record(index, positions, visible)`` on every neighbour test of the session."""
    real_check = verify_module.neighbour_check

    def check(index, positions, visible, radius, **kwargs):
        record(index, positions, visible)
        return real_check(index, positions, visible, radius, **kwargs)

    monkeypatch.setattr(verify_module, "neighbour_check", check)


def _jump(monkeypatch, jumps):
    """Shift each point of ``jumps`` (id -> frames) 6 px right on those frames of the
    path, before the visibility check sees it (the flow test then fails there)."""
    real_solve = session_module.TrackerSession._solve_group

    def jumping(self, group, snapshot, versions):
        out = real_solve(self, group, snapshot, versions)
        for pid, frames in jumps.items():
            if pid in out:
                out[pid].positions[frames] += [6.0, 0.0]
        return out

    monkeypatch.setattr(session_module.TrackerSession, "_solve_group", jumping)


def test_a_skip_in_plain_view_is_crossed_on_the_true_positions():
    frames, shift = translation_clip(n_frames=12, velocity=(1.5, 0.75))
    gray = _gray(frames)
    truth = STARTS[:, None] + shift[None]
    spans = [(2, 9, truth[i, 2], truth[i, 9]) for i in range(4)]
    for n in (1, 4):  # crops (few spans) and whole frames
        out = bridge_skips(lambda t: gray[t], spans[:n], window=21, levels=3, tolerance=0.8)
        assert len(out) == n
        for i, chain in enumerate(out):
            assert chain.shape == (6, 2)
            np.testing.assert_allclose(chain, truth[i, 3:9], atol=0.25)


def test_a_skip_that_lands_elsewhere_or_hides_a_covered_point_is_not_crossed():
    frames, shift = translation_clip(n_frames=12, velocity=(1.5, 0.75))
    truth = STARTS[0] + shift
    gray = _gray(frames)
    read = []

    def reader(t):
        read.append(t)
        return gray[t]

    # The path lands 3 px from where the flow arrives (tolerance 0.8 px).
    out = bridge_skips(reader, [(2, 9, truth[2], truth[9] + [3.0, 0.0])], window=21, levels=3,
                       tolerance=0.8)
    assert out == [None]
    assert read == list(range(2, 10))  # the frames of the span, in order, once each
    # A flat gray square covers the point on frames 5..7: the flow cannot cross it.
    covered = frames.copy()
    for t in range(5, 8):
        x, y = truth[t].astype(int)
        covered[t, y - 14:y + 15, x - 14:x + 15] = 128
    gray_c = _gray(covered)
    out = bridge_skips(lambda t: gray_c[t], [(2, 9, truth[2], truth[9])], window=21,
                       levels=3, tolerance=0.8)
    assert out == [None]
    assert bridge_skips(reader, [], window=21, levels=3, tolerance=0.8) == []


def _session_with_a_skip(params, monkeypatch, frames):
    """Four points on a translation; the path of point 0 skips frames 4..7 (as Eq. 1 does
    where the node weights cost more than a skip), with positions 2 px off there."""
    real_solve = session_module.TrackerSession._solve_group

    def skipping(self, group, snapshot, versions):
        out = real_solve(self, group, snapshot, versions)
        if 0 in out:
            out[0].visible[4:8] = False
            out[0].positions[4:8] += [2.0, 0.0]
        return out

    monkeypatch.setattr(session_module.TrackerSession, "_solve_group", skipping)
    s = TrackerSession(ArrayVideo(frames), params)
    for i, xy in enumerate(STARTS):
        s.add_point(i, {0: tuple(xy)})
    return s.solve()


def test_the_session_shows_a_bridged_skip_on_the_flow_and_hides_an_occlusion(monkeypatch):
    frames, shift = translation_clip(n_frames=12, velocity=(1.0, 0.5))
    truth = STARTS[0] + shift
    res = _session_with_a_skip(TrackerParams(), monkeypatch, frames)[0]
    assert res.visible.all()
    assert np.linalg.norm(res.positions - truth, axis=1).max() <= 0.5
    # Switched off, the skipped frames stay hidden (the fill moves them with the
    # neighbours, which share the translation).
    res = _session_with_a_skip(TrackerParams(bridge_skips=False), monkeypatch, frames)[0]
    np.testing.assert_array_equal(np.flatnonzero(~res.visible), [4, 5, 6, 7])
    # Really covered on frames 5..6: the skip stays a skip.
    covered = frames.copy()
    for t in (5, 6):
        x, y = truth[t].astype(int)
        covered[t, y - 14:y + 15, x - 14:x + 15] = 128
    res = _session_with_a_skip(TrackerParams(), monkeypatch, covered)[0]
    plain = _session_with_a_skip(TrackerParams(bridge_skips=False), monkeypatch, covered)[0]
    assert not res.visible[4:8].any()
    np.testing.assert_array_equal(res.visible, plain.visible)
    np.testing.assert_array_equal(res.positions, plain.positions)


def test_only_flow_runs_vote_in_the_neighbour_tests(monkeypatch):
    """Point 0 jumps 6 px off on frames 4..5 and point 1 on frames 8..9 (the flow test
    fails); each is back on the frames after (re-acquired: it looks like its keyframe and
    moves with its neighbours). As a voter for point 1, point 0 counts only where its
    run of flow steps from the keyframe verified it."""
    voters = {}
    _record_checks(monkeypatch, lambda index, positions, visible: voters.__setitem__(
        index, visible.copy()))
    _jump(monkeypatch, {0: slice(4, 6), 1: slice(8, 10)})
    frames, _ = translation_clip(n_frames=12, velocity=(1.0, 0.5))
    starts = np.vstack([STARTS, [[70.0, 90.0]]])
    for flow_voters in (True, False):
        voters.clear()
        s = TrackerSession(ArrayVideo(frames), TrackerParams(flow_voters=flow_voters))
        for i, xy in enumerate(starts):
            s.add_point(i, {0: tuple(xy)})
        res = s.solve()
        assert sorted(voters) == [0, 1]  # only the points with a broken run are asked
        expected = np.ones(12, bool)
        expected[4:] = not flow_voters  # unchecked looks count only with the old rule
        expected[4:6] = False
        np.testing.assert_array_equal(voters[1][0], expected)
        assert voters[1][2:].all()
        # Either way each jump is hidden and the point shown again after it: their
        # other neighbours ran unbroken.
        np.testing.assert_array_equal(np.flatnonzero(~res[0].visible), [4, 5])
        np.testing.assert_array_equal(np.flatnonzero(~res[1].visible), [8, 9])


def test_a_re_solve_counts_the_other_points_on_their_flow_runs_only(monkeypatch):
    """After an edit of point 2, point 0 (not re-solved, re-acquired after a jump on
    frames 4..5) votes for point 2 only on its flow run, as in the first solve."""
    calls = []
    _record_checks(monkeypatch, lambda index, positions, visible: calls.append(
        (positions.copy(), visible.copy())))
    _jump(monkeypatch, {0: slice(4, 6), 2: slice(8, 10)})
    frames, shift = translation_clip(n_frames=12, velocity=(1.0, 0.5))
    starts = np.vstack([STARTS, [[70.0, 90.0]]])
    s = TrackerSession(ArrayVideo(frames))
    for i, xy in enumerate(starts):
        s.add_point(i, {0: tuple(xy)})
    first = s.solve()
    np.testing.assert_array_equal(np.flatnonzero(~first[0].visible), [4, 5])
    calls.clear()
    s.set_keyframe(2, 11, *map(float, starts[2] + shift[11]))
    again = s.solve()
    assert list(again) == [2]
    assert calls
    positions, visible = calls[0]
    row = int(np.flatnonzero(np.all(positions[:, 0] == starts[0], axis=1))[0])
    assert row != 0  # point 0 is one of the published tracks, after the re-solved one
    expected = np.ones(12, bool)
    expected[4:] = False  # its flow run ends at the jump; the re-acquisition does not vote
    np.testing.assert_array_equal(visible[row], expected)
    np.testing.assert_array_equal(s.track(0).visible, first[0].visible)
