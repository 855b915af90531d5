"""The labelled-joint scores of the tracking benchmark (``benchmarks/joints_eval.py``) on
made-up labels: PCK-T and its bootstrap intervals."""

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

_spec = importlib.util.spec_from_file_location(
    "joints_eval", Path(__file__).resolve().parents[1] / "benchmarks" / "joints_eval.py")
je = importlib.util.module_from_spec(_spec)
sys.modules.setdefault("joints_eval", je)  # dataclasses look their module up there
_spec.loader.exec_module(je)

N_FRAMES, N_JOINTS = 30, 12


def _clip():
    rng = np.random.default_rng(0)
    frames = np.arange(0, N_FRAMES, 5)
    gt = rng.uniform(20, 200, (len(frames), N_JOINTS, 2))
    visible = np.ones((len(frames), N_JOINTS), bool)
    visible[3:, 0] = False
    return je.LabelledClip("made-up", frames, gt, visible, np.full(len(frames), 10.0),
                           [f"j{i}" for i in range(N_JOINTS)])


def _tracks(clip, off_joints=(), offset=25.0):
    """Tracks on the labels (linear between labelled frames), ``off_joints`` moved away."""
    q = clip.queries()
    out = np.zeros((N_FRAMES, len(q), 2))
    for n, (j, _, _) in enumerate(q):
        for c in range(2):
            out[:, n, c] = np.interp(np.arange(N_FRAMES), clip.frames, clip.gt[:, j, c])
        if j in off_joints:
            out[:, n] += offset
    return out


def test_pck_counts_the_labels_after_each_query_within_the_radius():
    clip = _clip()
    q = clip.queries()
    assert je.pck_t(clip, q, _tracks(clip)) == 1.0
    # Joint 0 has 2 scored labels, the others 5: three joints off of 12.
    scored = clip.scored(q)
    off = (1, 2, 3)
    expected = 1.0 - sum(1 for n, _, _ in scored if q[n][0] in off) / len(scored)
    assert je.pck_t(clip, q, _tracks(clip, off)) == pytest.approx(expected)


def test_intervals_hold_the_estimate_and_a_difference_of_nothing_is_zero():
    clip = _clip()
    q = clip.queries()
    good, worse = _tracks(clip, (1,)), _tracks(clip, (1, 2, 3, 4, 5, 6))
    (lo, hi), (glo, ghi), (dlo, dhi) = je.pck_intervals(clip, q, worse, good)
    value = je.pck_t(clip, q, worse)
    assert lo <= value <= hi and lo < hi
    assert glo <= je.pck_t(clip, q, good) <= ghi and hi < ghi
    # Every joint the worse tracks get right the good ones get right too.
    assert dlo < 0.0 and dhi <= 0.0
    _, _, (slo, shi) = je.pck_intervals(clip, q, good, good)
    assert (slo, shi) == (0.0, 0.0)
    # All right: no spread at all.
    (alo, ahi), _, _ = je.pck_intervals(clip, q, _tracks(clip), good)
    assert (alo, ahi) == (1.0, 1.0)


@pytest.mark.parametrize("method", ["dis", "farneback"])
def test_dense_flow_tracks_follow_a_translated_photo(method):
    from livesketch.io.video import ArrayVideo
    from livesketch.tracking.synthetic import translation_clip

    frames, shift = translation_clip(160, 120, n_frames=12, velocity=(1.5, 0.75))
    # The photo's content moves by ``shift``.
    queries = [(0, 0, np.array([60.0, 50.0])), (1, 4, np.array([90.0, 70.0]) + shift[4])]
    tracks = je.run_dense(ArrayVideo(frames), queries, method)
    for n, (_, f0, xy) in enumerate(queries):
        expected = xy[None] + (shift[f0:] - shift[f0])
        np.testing.assert_allclose(tracks[f0:, n], expected, atol=1.0)
        np.testing.assert_array_equal(tracks[:f0 + 1, n], np.repeat(xy[None], f0 + 1, 0))
    with pytest.raises(ValueError, match="unknown dense flow"):
        je.run_dense(ArrayVideo(frames), queries, "raft")


def test_jaccard_counts_hidden_right_positions_and_shown_hidden_joints_against_it():
    clip = _clip()
    q = clip.queries()
    exact = _tracks(clip)
    shown = np.ones(exact.shape[:2], bool)
    # Joint 0 is labelled hidden on frames 15, 20, 25 (3 labels); 57 labels are visible.
    assert je.jaccard(clip, q, exact, shown) == pytest.approx(57 / 60)
    honest = shown.copy()
    honest[15:, [n for n, (j, _, _) in enumerate(q) if j == 0]] = False
    assert je.jaccard(clip, q, exact, honest) == 1.0
    # Joints 1 and 2 off on their 10 labels: each is a false positive and a false negative.
    assert je.jaccard(clip, q, _tracks(clip, (1, 2)), shown) == pytest.approx(47 / 70)
    assert je.jaccard(clip, q, exact, np.zeros_like(shown)) == 0.0


def test_single_drags_count_what_each_drag_did_to_the_other_points():
    clip = _clip()
    q = clip.queries()
    state = {"tracks": _tracks(clip, (1, 2)), "drags": 0}
    exact = _tracks(clip)

    def drag(n, f, xy):
        # Each drag puts its point right everywhere; the first also knocks joint 5 off.
        state["tracks"][:, n] = exact[:, n]
        if state["drags"] == 0:
            state["tracks"][:, 5] += 25.0
        state["drags"] += 1

    drags, fixed, broken, moved, final = je.single_drags(
        clip, q, drag, lambda: state["tracks"].copy())
    # Joint 1, then 2 (the first of the equal worst), then 5; joint 5's 5 labels broke
    # and its 30 frames moved on the first drag; nobody else's label was fixed by it.
    assert (drags, fixed, broken, moved, final) == (3, 0, 5, N_FRAMES, 1.0)


class _TwoCandidateSession:
    """A stand-in for a solved session: on every frame the truth, which looks worse
    (node weight 1), and a far-off position that looks better (0)."""

    def __init__(self, clip):
        self.truth = _tracks(clip)

    def energy_weights(self):
        return dict(lambda_d=0.0, lambda_u=0.0, lambda_o=20.0, skip=1, motion_scale=1.0,
                    reference=None)

    def graph(self, n):
        pos = np.stack([self.truth[:, n], np.full((N_FRAMES, 2), 500.0)], axis=1)
        node_w = np.tile([1.0, 0.0], (N_FRAMES, 1))
        node_w[0] = [0.0, np.inf]  # the keyframe: the truth only
        keyframes = np.zeros(N_FRAMES, bool)
        keyframes[0] = True
        return pos, np.zeros((N_FRAMES, 2, 4), np.float32), node_w, keyframes


def test_judge_forces_the_labels_candidates_and_splits_the_energy():
    clip = _clip()
    q = clip.queries()
    out = je.judge(clip, q, _TwoCandidateSession(clip))
    # 57 visible labels after the query frames, each with the truth among its candidates.
    assert out["labels"] == out["forced"] == 57
    assert out["right"] == [0, 57]  # Eq. 1 takes the better-looking far-off position
    chosen, forced = out["terms"]
    assert chosen == {"appearance": 0.0, "velocity": 0.0, "update": 0.0, "occlusion": 0.0}
    # The forced path pays 1 on each forced label and nothing more (no velocity term).
    assert forced == {"appearance": 57.0, "velocity": 0.0, "update": 0.0, "occlusion": 0.0}


def test_interpolation_goes_through_the_keyframes_and_is_straight_between():
    q = [(0, 2, np.array([10.0, 20.0])), (1, 0, np.array([0.0, 0.0]))]
    out = je.interpolated(8, q, {0: {6: (30.0, 0.0)}})
    # Held before the query, straight from (10, 20) on frame 2 to (30, 0) on frame 6,
    # held after; a point with no keyframe stands on its query.
    assert np.allclose(out[:3, 0], [10.0, 20.0])
    assert np.allclose(out[4, 0], [20.0, 10.0])
    assert np.allclose(out[6:, 0], [30.0, 0.0])
    assert np.allclose(out[:, 1], 0.0)


def test_the_oracle_keyframes_an_interpolated_point_until_it_is_on_every_label():
    clip = _clip()
    q = clip.queries()
    edits, rounds, _, final, tracks = je.oracle(
        clip, q, lambda keys: je.interpolated(N_FRAMES, q, keys))
    # With no keyframe a point stands on its query, 20-200 px from its random labels:
    # every joint needs a drag, and none more than its scored labels; then all are right.
    assert final == 1.0
    assert len(q) <= edits <= len(clip.scored(q))
    assert rounds >= 1


def test_nudges_count_the_other_points_each_nudge_moved():
    shown = np.zeros((10, 4, 2))
    keys = {0: {2: (0.0, 0.0)}, 1: {0: (0.0, 0.0)}, 2: {8: (0.0, 0.0)}, 3: {0: (0.0, 0.0)}}
    calls = []

    def nudge(i, f, xy):
        calls.append((i, f, xy))
        moved = np.zeros((10, 2))
        moved[f] = xy
        out = {i: moved}
        if i == 2:  # this nudge also moves point 3 on 4 frames
            other = np.zeros((10, 2))
            other[:4] = 1.0
            out[3] = other
        return out

    assert je.nudges(keys, shown, nudge) == (2, 1, 1, 4)
    # Every other point, 3 px right three frames after its last keyframe (the last
    # frame at most).
    assert calls == [(0, 5, (3.0, 0.0)), (2, 9, (3.0, 0.0))]


def test_lost_notes_count_the_points_named_and_those_off_where_the_note_points():
    clip = _clip()  # labels on frames 0, 5, ..., 25; joint 0 up to frame 10 only
    q = clip.queries()
    row = {j: n for n, (j, _, _) in enumerate(q)}
    tracks = _tracks(clip, (2,))  # joint 2 off everywhere, the others right
    tracks[20, row[11]] += 25.0  # joint 11 off on frame 20 only
    visible = np.ones((N_FRAMES, len(q)), bool)
    assert je.lost_notes(clip, q, tracks, visible) == (0, 0, 0)
    visible[8:20, row[2]] = False  # named; middle frame 13, label 15 looked at: off
    visible[8:20, row[3]] = False  # named; right there
    visible[6:11, row[9]] = False  # named; its one label inside, frame 10, right
    visible[16:21, row[11]] = False  # named; label 20: off
    visible[11:15, row[4]] = False  # 4 frames: too short to name
    visible[16:19, row[5]] = False
    visible[21:24, row[5]] = False  # two short stretches: not named either
    assert je.lost_notes(clip, q, tracks, visible) == (4, 4, 2)
    visible[21:26, row[0]] = False  # named, but no label inside: not checked
    assert je.lost_notes(clip, q, tracks, visible) == (5, 4, 2)
