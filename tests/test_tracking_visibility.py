"""Visibility of solved tracks from their evidence (livesketch.tracking.visibility)."""

import numpy as np

from livesketch.io.video import ArrayVideo
from livesketch.tracking import TrackerParams, TrackerSession
from livesketch.tracking.synthetic import translation_clip
from livesketch.tracking.visibility import (
    masked_median,
    neighbour_check,
    neighbour_fill,
    steps_agree,
    verified_visibility,
)

RULE = dict(ratio=2.0, limit=0.5, update_limit=0.3, memory=10)


def _desc(n, seed=0):
    """Unit descriptors, far from each other (squared distances about 2)."""
    d = np.random.default_rng(seed).normal(size=(n, 128))
    return d / np.linalg.norm(d, axis=1, keepdims=True)


def test_a_run_of_flow_steps_from_the_keyframe_is_visible():
    n = 8
    kf = np.zeros(n, bool)
    kf[0] = True
    out = verified_visibility(np.ones(n, bool), np.full(n, 1.5), _desc(n), np.ones(n, bool),
                              kf, **RULE)
    assert out.all()


def test_a_failed_flow_step_hides_the_point_until_it_looks_like_itself_again():
    n = 10
    kf = np.zeros(n, bool)
    kf[0] = True
    step = np.ones(n, bool)
    step[4] = False  # the step 3 -> 4 fails the flow test
    a = np.array([0.0, 0.1, 0.1, 0.1, 0.9, 0.9, 0.15, 0.9, 0.9, 0.9])
    out = verified_visibility(np.ones(n, bool), a, _desc(n), step, kf, **RULE)
    # Frames 4 and 5 (and 5 -> 6 is a flow step, but from a hidden frame) are hidden;
    # frame 6 matches the keyframe (0.15 <= 2 * median 0.1) and restarts the run.
    np.testing.assert_array_equal(out, [1, 1, 1, 1, 0, 0, 1, 1, 1, 1])


def test_a_skip_breaks_the_run_and_the_last_verified_look_brings_it_back():
    n = 10
    kf = np.zeros(n, bool)
    kf[0] = True
    vis = np.ones(n, bool)
    vis[3:5] = False  # the path skips frames 3 and 4
    a = np.array([0.0, 0.05, 0.05, 0.0, 0.0, 0.8, 0.8, 0.8, 0.8, 0.8])
    desc = _desc(n)
    out = verified_visibility(vis, a, desc, np.ones(n, bool), kf, **RULE)
    np.testing.assert_array_equal(out, [1, 1, 1, 0, 0, 0, 0, 0, 0, 0])
    # The same positions, now with frame 5 looking like frame 2 (the last verified one).
    desc[5] = desc[2]
    out = verified_visibility(vis, a, desc, np.ones(n, bool), kf, **RULE)
    np.testing.assert_array_equal(out, [1, 1, 1, 0, 0, 1, 1, 1, 1, 1])


def test_a_reacquisition_must_move_with_the_neighbours():
    n = 6
    kf = np.zeros(n, bool)
    kf[0] = True
    step = np.ones(n, bool)
    step[2] = False
    a = np.array([0.0, 0.1, 0.1, 0.1, 0.1, 0.1])
    calls = []

    def refuse(t0, t1):
        calls.append((t0, t1))
        return False

    out = verified_visibility(np.ones(n, bool), a, _desc(n), step, kf, coherent=refuse,
                              **RULE)
    np.testing.assert_array_equal(out, [1, 1, 0, 0, 0, 0])
    assert calls == [(1, 2), (1, 3), (1, 4), (1, 5)]


def test_a_failed_flow_step_is_bridged_by_the_flow_when_the_neighbours_agree():
    n = 10
    kf = np.zeros(n, bool)
    kf[0] = True
    step = np.ones(n, bool)
    step[4] = False  # the step 3 -> 4 fails the flow test
    step[7] = False  # and so does 6 -> 7
    a = np.full(n, 1.5)  # never looks like the keyframe (fur far from it)
    a[0] = 0.0
    asked = []

    def agree(t0, t1):
        asked.append((t0, t1))
        return True

    out = verified_visibility(np.ones(n, bool), a, _desc(n), step, kf, relock=agree, **RULE)
    # 4 is reached by the failed step: hidden; 5 by an agreeing one: re-locked; the
    # run goes on to 6; 7 is hidden again and 8 re-locks from 6.
    np.testing.assert_array_equal(out, [1, 1, 1, 1, 0, 1, 1, 0, 1, 1])
    assert asked == [(3, 5), (6, 8)]
    # Without the re-lock the first failed step hides the rest.
    out = verified_visibility(np.ones(n, bool), a, _desc(n), step, kf, **RULE)
    np.testing.assert_array_equal(out, [1, 1, 1, 1, 0, 0, 0, 0, 0, 0])
    # The neighbours refusing it: hidden as well.
    out = verified_visibility(np.ones(n, bool), a, _desc(n), step, kf,
                              relock=lambda t0, t1: False, **RULE)
    np.testing.assert_array_equal(out, [1, 1, 1, 1, 0, 0, 0, 0, 0, 0])


def test_no_relock_by_the_flow_after_a_skip_edge():
    n = 8
    kf = np.zeros(n, bool)
    kf[0] = True
    vis = np.ones(n, bool)
    vis[3] = False  # a skip edge jumps over frame 3: it may land anywhere
    a = np.full(n, 1.5)
    a[0] = 0.0
    asked = []

    def agree(t0, t1):
        asked.append((t0, t1))
        return True

    out = verified_visibility(vis, a, _desc(n), np.ones(n, bool), kf, relock=agree, **RULE)
    np.testing.assert_array_equal(out, [1, 1, 1, 0, 0, 0, 0, 0])
    assert asked == []


def test_frames_before_a_later_keyframe_are_verified_backwards():
    n = 8
    kf = np.zeros(n, bool)
    kf[5] = True
    step = np.ones(n, bool)
    step[2] = False  # the step 1 -> 2 fails: frames 0 and 1 are not reached
    out = verified_visibility(np.ones(n, bool), np.full(n, 1.5), _desc(n), step, kf, **RULE)
    np.testing.assert_array_equal(out, [0, 0, 1, 1, 1, 1, 1, 1])


def test_keyframes_stay_visible_and_nothing_hidden_becomes_visible():
    n = 6
    kf = np.zeros(n, bool)
    kf[[0, 3]] = True
    vis = np.array([1, 0, 0, 1, 1, 0], bool)
    out = verified_visibility(vis, np.zeros(n), _desc(n), np.ones(n, bool), kf, **RULE)
    np.testing.assert_array_equal(out, [1, 0, 0, 1, 1, 0])


def test_neighbour_check_compares_with_the_nearest_points_motion():
    t = 5
    pos = np.zeros((4, t, 2))
    pos[:, :, 0] = np.arange(t) * 10.0  # everyone moves 10 px/frame along x
    pos[1:, :, 1] = [[5.0], [10.0], [200.0]]
    pos[3, :, 0] = 0.0  # a far point standing still
    vis = np.ones((4, t), bool)
    check = neighbour_check(0, pos, vis, radius=2.0, neighbours=2)
    assert check(0, 4)
    pos[0, 4, 0] = 40.0 + 2.0 * np.sqrt(4.0) - 0.01  # just within 2 px * sqrt(4 frames)
    assert check(0, 4)
    pos[0, 4, 0] = 40.0 + 2.0 * np.sqrt(4.0) + 0.01
    assert not check(0, 4)
    pos[0, 4, 0] = 0.0  # moves like the far point only
    assert not check(0, 4)
    vis[1:, 4] = False  # three other points, all lost: no support
    assert not neighbour_check(0, pos, vis, 2.0)(0, 4)
    vis[1, 4] = vis[2, 4] = True  # two of three verified: still fewer than three
    assert not neighbour_check(0, pos, vis, 2.0)(0, 4)
    vis[3, 4] = True  # all three: the median of 40, 40 and 0 px is 40 px
    pos[0, 4, 0] = 40.0
    assert neighbour_check(0, pos, vis, 2.0, neighbours=3)(0, 4)
    pos[0, 4, 0] = 0.0
    assert not neighbour_check(0, pos, vis, 2.0, neighbours=3)(0, 4)


def test_neighbour_check_passes_when_there_is_nobody_to_compare_with():
    pos = np.zeros((3, 3, 2))
    pos[0, :, 0] = [0.0, 50.0, 100.0]  # a lone jump no neighbour could vouch for
    vis = np.ones((3, 3), bool)
    vis[1:, 2] = False
    # Two other points only (fewer than min_neighbours = 3): nothing to compare with.
    assert neighbour_check(0, pos, vis, 1.0)(0, 2)
    assert neighbour_check(0, pos[:1], vis[:1], 1.0)(0, 2)  # a lone point
    assert not neighbour_check(0, pos, vis, 1.0, alone=False)(0, 2)
    vis[1:, 2] = True  # they are verified and stand still: the jump is refused
    assert not neighbour_check(0, pos, vis, 1.0)(0, 2)
    # With min_neighbours 2 the two lost points are no support either.
    vis[1:, 2] = False
    assert not neighbour_check(0, pos, vis, 1.0, min_neighbours=2)(0, 2)


def test_neighbour_check_without_growth_keeps_the_radius():
    t = 10
    pos = np.zeros((4, t, 2))
    pos[1:, :, 1] = [[5.0], [10.0], [15.0]]
    vis = np.ones((4, t), bool)
    pos[0, 9, 0] = 2.99  # 2.99 px off the neighbours (who stand still) after 9 frames
    assert neighbour_check(0, pos, vis, 1.0)(0, 9)  # 1 px * sqrt(9) = 3 px
    assert not neighbour_check(0, pos, vis, 1.0, grow=False)(0, 9)
    assert neighbour_check(0, pos, vis, 3.0, grow=False)(0, 9)
    pos[0, 9, 0] = 3.01
    assert not neighbour_check(0, pos, vis, 3.0, grow=False)(0, 9)


def test_steps_agree_with_lucas_kanade_on_a_translation():
    frames, shift = translation_clip(n_frames=2, velocity=(3.0, 2.0))
    g0 = frames[0].mean(axis=2).astype(np.uint8)
    g1 = frames[1].mean(axis=2).astype(np.uint8)
    starts = np.array([[50.0, 40.0], [80.0, 60.0], [30.0, 70.0], [110.0, 50.0]])
    right = starts + shift[1]
    wrong = right + [5.0, 0.0]
    for n in (1, 4):  # crops (few points) and whole frames give the same answers
        ok = steps_agree(g0, g1, starts[:n], right[:n], window=21, levels=3, tolerance=1.0)
        assert ok.all(), n
        ok = steps_agree(g0, g1, starts[:n], wrong[:n], window=21, levels=3, tolerance=1.0)
        assert not ok.any(), n


def _vanishing_patch_clip(n_frames=30, gone_from=10):
    """A textured patch moving 2 px/frame over a static photo; from ``gone_from`` on it is
    gone and vertical bars stand still where it was (for longer than a skip edge
    can jump)."""
    frames, _ = translation_clip(n_frames=n_frames, velocity=(0.0, 0.0))
    frames = frames.copy()
    patch = np.ascontiguousarray(frames[0, 20:44, 100:124][::-1, ::-1])
    stripes = np.where(np.arange(24) % 6 < 3, 230, 25).astype(np.uint8)  # vertical bars
    other = np.repeat(np.tile(stripes, (24, 1))[:, :, None], 3, axis=2)
    centers = np.array([[50.0 + 2.0 * min(t, gone_from), 60.0] for t in range(n_frames)])
    for t in range(n_frames):
        x, y = centers[t].astype(int)
        frames[t, y - 12:y + 12, x - 12:x + 12] = patch if t < gone_from else other
    return frames, centers


def test_a_point_that_is_gone_is_reported_hidden_not_on_the_background():
    frames, centers = _vanishing_patch_clip()
    video = ArrayVideo(frames)
    plain = TrackerSession(video, TrackerParams(verify_visibility=False))
    plain.add_point(0, {0: tuple(centers[0])})
    before = plain.solve()[0]
    s = TrackerSession(video)
    s.add_point(0, {0: tuple(centers[0])})
    res = s.solve()[0]
    # The check changes what is shown, not where (a bridged skip takes the flow's
    # positions, within its tolerance of the path's).
    np.testing.assert_allclose(res.positions, before.positions, atol=0.05)
    assert before.visible[10:].any()  # Eq. 1 alone puts the point somewhere visible
    err = np.linalg.norm(res.positions - centers, axis=1)
    shown = np.flatnonzero(res.visible)
    assert shown[0] == 0 and shown.max() < 10  # never shown once the patch is gone
    assert err[shown].max() <= 1.0  # and never shown where it is not


def test_a_point_that_stays_is_shown_throughout():
    frames, centers = _vanishing_patch_clip(gone_from=30)
    s = TrackerSession(ArrayVideo(frames))
    s.add_point(0, {0: tuple(centers[0])})
    res = s.solve()[0]
    assert res.visible.all()
    assert np.linalg.norm(res.positions - centers, axis=1).max() <= 1.0


def _moving_group(n_points=5, n_frames=10, velocity=(2.0, -1.0)):
    """Points in a row, all moving by ``velocity`` per frame: (P, T, 2)."""
    base = np.column_stack([np.arange(n_points) * 10.0, np.full(n_points, 50.0)])
    t = np.arange(n_frames)[None, :, None]
    return base[:, None, :] + t * np.asarray(velocity)[None, None, :]


def test_neighbour_fill_carries_a_lost_point_with_its_neighbours():
    truth = _moving_group()
    pos = truth.copy()
    pos[0, 3:6] = [200.0, 200.0]  # the path wandered off on frames 3..5
    verified = np.ones(pos.shape[:2], bool)
    verified[0, 3:6] = False
    out = neighbour_fill(pos, verified, radius=1.0)
    np.testing.assert_allclose(out, truth, atol=1e-9)


def test_neighbour_fill_fills_the_ends_from_one_side_and_keeps_coherent_positions():
    truth = _moving_group()
    pos = truth.copy()
    pos[0, :2] = [0.0, 0.0]  # lost before its first verified frame ...
    pos[0, 7:] = truth[0, 7:] + [0.5, 0.0]  # ... and 0.5 px off after its last one
    verified = np.ones(pos.shape[:2], bool)
    verified[0, :2] = False
    verified[0, 7:] = False
    out = neighbour_fill(pos, verified, radius=1.0)
    np.testing.assert_allclose(out[0, :2], truth[0, :2], atol=1e-9)
    np.testing.assert_array_equal(out[0, 7:], pos[0, 7:])  # within 1 px * sqrt(g): kept
    np.testing.assert_array_equal(out[1:], pos[1:])


def test_neighbour_fill_needs_enough_neighbours():
    pos = _moving_group(n_points=3)
    pos[0, 4] = [0.0, 0.0]
    verified = np.ones(pos.shape[:2], bool)
    verified[0, 4] = False
    np.testing.assert_array_equal(neighbour_fill(pos, verified, radius=1.0), pos)
    out = neighbour_fill(pos, verified, radius=1.0, min_neighbours=2)
    np.testing.assert_allclose(out[0, 4], _moving_group(n_points=3)[0, 4], atol=1e-9)


def test_the_session_scales_the_flow_tests_with_the_frame(monkeypatch):
    """The flow tolerance and the re-lock radius are in motion scales (1% of the frame
    diagonal, 2 px at 160x120); the re-lock's neighbour test does not grow with the
    gap and fails with nobody to vote."""
    import livesketch.tracking.session as session_module
    import livesketch.tracking.session_verify as verify_module

    tolerances, checks = [], []
    real_steps, real_check = verify_module.steps_agree, verify_module.neighbour_check

    def steps(*args, **kwargs):
        tolerances.append(kwargs["tolerance"])
        return real_steps(*args, **kwargs)

    def check(index, positions, visible, radius, **kwargs):
        checks.append((radius, kwargs))
        return real_check(index, positions, visible, radius, **kwargs)

    monkeypatch.setattr(verify_module, "steps_agree", steps)
    monkeypatch.setattr(verify_module, "neighbour_check", check)
    frames, shift = translation_clip(n_frames=12, velocity=(1.0, 0.5))
    params = TrackerParams(flow_tolerance=0.3, relock_radius=0.6, coherence_radius=1.5)
    s = TrackerSession(ArrayVideo(frames), params)
    assert s.motion_scale == 2.0
    starts = [(50.0, 40.0), (80.0, 60.0), (100.0, 50.0), (60.0, 80.0)]
    for i, xy in enumerate(starts):
        s.add_point(i, {0: xy})
    # One point whose track fails the flow test from frame 5 on: its neighbour tests run.
    real_solve = session_module.TrackerSession._solve_group

    def shifted(self, group, snapshot, versions):
        out = real_solve(self, group, snapshot, versions)
        if 0 in out:
            out[0].positions[5:] += [6.0, 0.0]
        return out

    monkeypatch.setattr(session_module.TrackerSession, "_solve_group", shifted)
    res = s.solve()
    assert tolerances and set(tolerances) == {0.3 * 2.0}
    assert (1.5 * 2.0, {}) in checks
    assert (0.6 * 2.0, {"grow": False, "alone": False}) in checks
    assert res[0].visible[:5].all() and not res[0].visible[5]
    for i in range(1, 4):
        assert res[i].visible.all()


def test_masked_median_is_nanmedian_of_the_valid_entries():
    rng = np.random.default_rng(3)
    values = rng.normal(size=(5, 40, 2))
    valid = rng.random((5, 40)) < 0.6
    valid[:, 0] = False  # no valid entry: 0
    valid[:, 1] = True
    expected = np.nanmedian(np.where(valid[:, :, None], values, np.nan)[:, 1:], axis=0)
    got = masked_median(values, valid)
    np.testing.assert_array_equal(got[0], [0.0, 0.0])
    np.testing.assert_allclose(got[1:], expected, rtol=0, atol=1e-12)


def test_neighbour_fill_of_chosen_rows_leaves_the_others():
    pos = _moving_group(n_points=5, n_frames=10)
    verified = np.ones((5, 10), bool)
    pos[0, 4:7] = [[500.0, 500.0]] * 3
    pos[1, 4:7] = [[400.0, 400.0]] * 3
    verified[0, 4:7] = verified[1, 4:7] = False
    every = neighbour_fill(pos, verified, radius=1.0)
    only = neighbour_fill(pos, verified, radius=1.0, rows=np.array([1]))
    np.testing.assert_array_equal(only[1], every[1])
    np.testing.assert_allclose(only[1], _moving_group(n_points=5, n_frames=10)[1])
    np.testing.assert_array_equal(only[0], pos[0])  # not asked for: as it was
    np.testing.assert_array_equal(only[2:], pos[2:])
