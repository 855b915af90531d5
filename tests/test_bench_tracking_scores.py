"""TAP-Vid's average Jaccard as the tracking benchmark computes it
(``benchmarks/bench_tracking.py``), on made-up tracks with answers counted by hand."""

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

_path = Path(__file__).resolve().parents[1] / "benchmarks" / "bench_tracking.py"
_spec = importlib.util.spec_from_file_location("bench_tracking", _path)
bench = importlib.util.module_from_spec(_spec)
sys.modules.setdefault("bench_tracking", bench)
_spec.loader.exec_module(bench)


def _truth(n_frames=5, n_points=2):
    t = np.arange(n_frames, dtype=float)[:, None, None]
    return np.broadcast_to(t * [1.0, 0.5], (n_frames, n_points, 2)).copy()


def test_average_jaccard_is_one_for_the_truth_and_drops_for_hiding_or_showing():
    gt = _truth()
    seen = np.ones(gt.shape[:2], bool)
    seen[3:, 1] = False  # point 1 occluded on frames 3 and 4
    assert bench.average_jaccard(gt, seen, gt, seen) == 1.0
    # Shown where it is occluded: 2 false positives beside 6 true positives (frame 0 out).
    assert bench.average_jaccard(gt, np.ones_like(seen), gt, seen) == pytest.approx(6 / 8)
    # Hidden on one frame it is seen on: a false negative.
    hidden = seen.copy()
    hidden[1, 0] = False
    assert bench.average_jaccard(gt, hidden, gt, seen) == pytest.approx(5 / 6)


def test_average_jaccard_averages_over_the_thresholds():
    gt = _truth()
    seen = np.ones(gt.shape[:2], bool)
    pred = gt.copy()
    pred[1:, 0, 0] += 3.0  # point 0 3 px off: wrong at 1 and 2 px, right from 4 px on
    # At 1 and 2 px: 4 right of 8 shown, so TP 4, FP 4, FN 4; at 4, 8, 16 px all right.
    expected = (2 * 4 / 12 + 3 * 1.0) / 5
    assert bench.average_jaccard(pred, seen, gt, seen) == pytest.approx(expected)
    where = np.zeros_like(seen)
    where[:, 1] = True
    assert bench.average_jaccard(pred, seen, gt, seen, where) == 1.0
