"""The re-solve's fast paths give the figures of the general code they stand in for."""

import cv2
import numpy as np

from livesketch.tracking import cv_threads
from livesketch.tracking.candidates import lk_flow, lk_flow_one
from livesketch.tracking.session_solve import _step_medians
from livesketch.tracking.shortest_path import _forward_tables
from livesketch.tracking.synthetic import translation_clip
from livesketch.tracking.visibility import _column_median


def _gray_pair():
    frames, _ = translation_clip(96, 80, n_frames=2)
    points = np.array([[30.0, 25.0], [48.3, 40.7], [70.5, 60.2], [12.0, 66.0]])
    return (cv2.cvtColor(frames[0], cv2.COLOR_RGB2GRAY),
            cv2.cvtColor(frames[1], cv2.COLOR_RGB2GRAY), points)


def test_one_point_flow_equals_lk_flow_on_views_and_copies():
    prev, nxt, points = _gray_pair()
    # Views whose rows are wider than the frame (row stride 112, not 96) read as the
    # contiguous frames do.
    wide_prev, wide_next = np.zeros((2, 80, 112), np.uint8)
    wide_prev[:, :96], wide_next[:, :96] = prev, nxt
    view_prev, view_next = wide_prev[:, :96], wide_next[:, :96]
    assert not view_prev.flags.c_contiguous
    for x, y in [*points, (0.0, 0.0), (95.0, 79.0)]:
        for backward in (True, False):
            moved, fb, ok = lk_flow(prev, nxt, np.array([[x, y]]), 9, 2, backward=backward)
            view = lk_flow_one(view_prev, view_next, float(x), float(y), 9, 2,
                               backward=backward)
            assert view == (moved[0, 0], moved[0, 1], fb[0], bool(ok[0]))
    crop = (slice(10, 70), slice(20, 90))
    x, y = points[0] - [20, 10]
    moved, fb, ok = lk_flow(np.ascontiguousarray(prev[crop]), np.ascontiguousarray(nxt[crop]),
                            np.array([[x, y]]), 9, 2)
    assert lk_flow_one(prev[crop], nxt[crop], x, y, 9, 2) == (
        moved[0, 0], moved[0, 1], fb[0], bool(ok[0]))


def test_column_median_is_numpys():
    rng = np.random.default_rng(0)
    for n in range(1, 9):
        values = np.round(rng.normal(0, 4, (n, 2)), 1)
        assert np.array_equal(_column_median(values), np.median(values, axis=0))
    with_nan = np.array([[1.0, np.nan], [2.0, 3.0]])
    assert np.array_equal(_column_median(with_nan), np.median(with_nan, axis=0),
                          equal_nan=True)


def test_step_medians_are_numpys_per_frame():
    rng = np.random.default_rng(1)
    n = 12
    first = np.sort(rng.integers(0, n - 1, 40))
    first = first[first != 5]  # a frame without steps gives 0
    step = np.round(rng.normal(0, 3, (len(first), 2)), 1)
    bounds = np.append(np.searchsorted(first, np.arange(n)), len(first))
    med = _step_medians(first, step, bounds, n)
    for t in range(n - 1):
        rows = step[first == t]
        expect = np.median(rows, axis=0) if len(rows) else np.zeros(2)
        assert np.array_equal(med[t], expect)


def test_forward_tables_match_the_sum_over_xy():
    """The DP's velocity term, x^2 + y^2, is np.sum over the coordinate axis: a path
    along a straight line at one px per frame costs lambda_d per step (scale 1)."""
    n_frames, k = 5, 2
    pos = np.zeros((1, n_frames, k, 2))
    pos[0, :, 0, 0] = np.arange(n_frames)  # candidate 0 moves 1 px / frame
    pos[0, :, 1] = [50.0, 50.0]
    desc = np.zeros((1, n_frames, k, 4), np.float32)
    desc[..., 0] = 1.0
    weight = np.zeros((1, n_frames, k))
    kf = np.zeros((1, n_frames), bool)
    kf[0, 0] = True
    weight[0, 0, 1] = np.inf
    cost, back_t, back_k = _forward_tables(pos, desc, weight, kf, 2.0, 1.0, 100.0, 2, 1.0)
    assert np.array_equal(cost[0, :, 0], 2.0 * np.arange(n_frames))
    assert np.array_equal(back_k[0, 1:, 0], np.zeros(n_frames - 1, int))


def test_single_cv_thread_sets_and_restores():
    before = cv2.getNumThreads()
    cv2.setNumThreads(3)  # not 1, so the restore is seen
    try:
        with cv_threads.single_cv_thread():
            assert cv2.getNumThreads() == 1
            with cv_threads.single_cv_thread():
                assert cv2.getNumThreads() == 1
            assert cv2.getNumThreads() == 1  # the outer context still holds it
        assert cv2.getNumThreads() == 3
    finally:
        cv2.setNumThreads(before)
