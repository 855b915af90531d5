"""The whole-frame proposal's two shortcuts give OpenCV's own answers: the quarter-res
correlation computed as a filter equals ``cv2.matchTemplate``'s normalised correlation,
and the half-res re-scoring of many peaks in one strip equals one call per window."""

import cv2
import numpy as np

from livesketch.tracking import candidates as cand
from livesketch.tracking.frame_cache import compute_features


def _frame(seed=3, shape=(120, 168)):
    rng = np.random.default_rng(seed)
    noise = rng.integers(0, 256, (shape[0] // 4, shape[1] // 4, 3), dtype=np.uint8)
    frame = cv2.resize(noise, (shape[1], shape[0]), interpolation=cv2.INTER_CUBIC)
    frame[:40, :48] = 90  # a flat corner: no texture, its windows must score 0
    return frame


def test_filter_correlation_equals_match_template():
    feat = compute_features(_frame())
    q = feat.quarter
    r = 3
    templates = [q[10:17, 20:27].copy(), q[5:12, 30:37].copy()]
    ours = cand._whole_frame_score(feat, "quarter", templates)
    padded = cv2.copyMakeBorder(q, r, r, r, r, cv2.BORDER_REFLECT_101)
    ref = np.maximum(*[cv2.matchTemplate(padded, t, cv2.TM_CCOEFF_NORMED) for t in templates])
    assert ours.shape == q.shape
    textured = feat.window_scale("quarter", r) > 0
    # OpenCV runs its DFT in float32; away from flat windows the two agree to 1e-3.
    np.testing.assert_allclose(ours[textured], ref[textured], atol=1e-3)
    # The template's own place scores 1; flat windows score 0, never NaN or inf.
    assert ours[13, 23] > 0.999
    assert np.all(ours[:6, :8] == 0.0)
    assert np.all(np.isfinite(ours)) and ours.max() <= 1.0 and ours.min() >= -1.0


def test_strip_rescoring_equals_one_call_per_window():
    feat = compute_features(_frame(seed=7))
    h, w = feat.half.shape
    r = 5
    halves = [feat.half[30:41, 40:51].copy(), feat.half[12:23, 60:71].copy()]
    # Peaks inside, on every border and in a corner (their windows reach past the frame).
    rows = np.array([3, 0, 14, (h - 1) // 2, 7, 0])
    cols = np.array([5, 9, 0, 11, (w - 1) // 2, 0])
    found, scores = cand._rescore_half(feat, halves, rows, cols)
    step = cand._RESCORE_STEP
    padded = feat.padded("half", r)
    for k, (qr, qc) in enumerate(zip(rows, cols, strict=True)):
        y0, y1 = max(0, 2 * qr - step), min(h, 2 * qr + step + 2)
        x0, x1 = max(0, 2 * qc - step), min(w, 2 * qc + step + 2)
        s = np.maximum(*[cv2.matchTemplate(padded[y0:y1 + 2 * r, x0:x1 + 2 * r], t,
                                           cv2.TM_CCOEFF_NORMED) for t in halves])
        _, best, _, (bx, by) = cv2.minMaxLoc(s)
        # matchTemplate's DFT size follows its input: a strip and a window round apart.
        assert abs(scores[k] - best) < 1e-5
        np.testing.assert_array_equal(found[k], [2.0 * (x0 + bx) + 0.5,
                                                 2.0 * (y0 + by) + 0.5])
        assert 0 <= found[k, 0] < 2 * w and 0 <= found[k, 1] < 2 * h


def test_whole_frame_proposal_finds_a_moved_patch():
    frame = _frame(seed=11)
    feat = compute_features(frame)
    template = cand.make_template(feat, np.array([90.5, 70.5]), 5)
    shifted = np.roll(frame, (8, -12), axis=(0, 1))
    found = cand.propose(compute_features(shifted), [template], 4)
    np.testing.assert_allclose(found[0], [78.5, 78.5], atol=2.0)
