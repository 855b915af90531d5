"""Motion retargeting: displacement mapping, time range, speed, loop blend, smoothing."""

from __future__ import annotations

import numpy as np
import pytest

from livesketch.core.errors import TransferError
from livesketch.transfer.folds import fold_report
from livesketch.transfer.retarget import (
    displacement_matrix,
    loop_blend_end,
    resample_time,
    retarget,
    smooth_time,
)
from livesketch.transfer.similarity import fit_similarity


def wobbly_tracks(t: int = 40, p: int = 3, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    base = rng.uniform(50, 150, (1, p, 2))
    time = np.arange(t)[:, None, None]
    return base + np.concatenate([3 * np.sin(time / 5.0), 2 * np.cos(time / 7.0)], axis=2) \
        + rng.normal(0, 0.5, (t, p, 2))


def test_identity_adjustment_reproduces_video_displacement_mapped_by_contour_similarity():
    tracks = wobbly_tracks()
    angle, scale = 0.6, 0.25
    lin = scale * np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    src = np.random.default_rng(1).uniform(0, 100, (30, 2))
    sim = fit_similarity(src, src @ lin.T + [5.0, 7.0])
    sketch = np.array([[10.0, 12.0], [20.0, 25.0], [30.0, 5.0]])
    out = retarget(tracks, 4, sketch, sim.linear)
    expected = sketch + (tracks - tracks[4]) @ lin.T
    np.testing.assert_allclose(out, expected, atol=1e-9)
    np.testing.assert_allclose(out[4], sketch, atol=1e-12)


def test_user_scale_rotation_and_offset():
    tracks = np.zeros((3, 1, 2))
    tracks[1, 0] = [1.0, 0.0]
    out = retarget(tracks, 0, np.array([[5.0, 5.0]]), np.eye(2),
                   scale=2.0, rotation=90.0, offset=(1.0, -1.0))
    # +x rotated 90 degrees counter-clockwise on a y-down screen points up (-y).
    np.testing.assert_allclose(out[1, 0], [5.0 + 1.0, 5.0 - 2.0 - 1.0], atol=1e-12)
    np.testing.assert_allclose(out[0, 0], [6.0, 4.0])
    np.testing.assert_allclose(displacement_matrix(np.eye(2), 1.0, 90.0) @ [0.0, 1.0], [1.0, 0.0],
                               atol=1e-12)


def test_time_range_and_speed_resample_linearly():
    x = np.arange(11, dtype=float)[:, None, None] * np.ones((1, 2, 2))
    np.testing.assert_allclose(resample_time(x, 2, 8, 1.0)[:, 0, 0], np.arange(2, 9))
    np.testing.assert_allclose(resample_time(x, 0, 10, 2.0)[:, 0, 0], [0, 2, 4, 6, 8, 10])
    np.testing.assert_allclose(resample_time(x, 0, 3, 0.5)[:, 0, 0],
                               [0, 0.5, 1, 1.5, 2, 2.5, 3])
    tracks = np.arange(20, dtype=float)[:, None, None] * np.ones((1, 1, 2))
    out = retarget(tracks, 0, np.zeros((1, 2)), np.eye(2), start=5, end=15, speed=2.5)
    np.testing.assert_allclose(out[:, 0, 0], [5.0, 7.5, 10.0, 12.5, 15.0])


def test_loop_blend_makes_the_last_frame_flow_into_the_first():
    t = np.arange(30, dtype=float)
    x = np.stack([t * 2.0, np.sin(t / 3.0)], axis=1)[:, None, :]  # drifts 58 units
    out = loop_blend_end(x, 8)
    step_first = x[1] - x[0]
    step_last = x[-1] - x[-2]
    wrap = out[0] - out[-1]
    np.testing.assert_allclose(wrap, 0.5 * (step_first + step_last), atol=1e-12)
    np.testing.assert_array_equal(out[: 30 - 9], x[: 30 - 9])  # untouched before the blend
    # The blend ramps in smoothly: no step inside it is larger than the jump it removed.
    jumps = np.linalg.norm(np.diff(out[:, 0], axis=0), axis=1)
    assert jumps.max() < np.linalg.norm(x[-1, 0] - x[0, 0]) / 2


def test_smoothing_reduces_jitter_and_keeps_a_straight_motion():
    rng = np.random.default_rng(5)
    line = np.arange(50, dtype=float)[:, None, None] * np.array([1.0, 0.5])
    noisy = line + rng.normal(0, 1.0, line.shape)
    smooth = smooth_time(noisy, 3.0)

    def jitter(a):
        return np.abs(np.diff(a, 2, axis=0)).mean()

    assert jitter(smooth) < 0.2 * jitter(noisy)
    np.testing.assert_allclose(smooth_time(line, 3.0), line, atol=1e-9)
    out = retarget(noisy, 0, noisy[0], np.eye(2), smoothing=1.0)
    assert jitter(out) < jitter(noisy)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(start=5, end=3), "frame range"),
        (dict(end=99), "frame range"),
        (dict(speed=0.0), "speed"),
        (dict(smoothing=2.0), "smoothing"),
    ],
)
def test_bad_adjustments_are_refused(kwargs, message):
    with pytest.raises(TransferError, match=message):
        retarget(wobbly_tracks(), 0, np.zeros((3, 2)), np.eye(2), **kwargs)


def test_bad_shapes_are_refused():
    with pytest.raises(TransferError, match="3 tracked points but 2"):
        retarget(wobbly_tracks(), 0, np.zeros((2, 2)), np.eye(2))
    with pytest.raises(TransferError, match="reference frame 40"):
        retarget(wobbly_tracks(), 40, np.zeros((3, 2)), np.eye(2))
    bad = wobbly_tracks()
    bad[3, 1, 0] = np.nan
    with pytest.raises(TransferError, match="missing"):
        retarget(bad, 0, np.zeros((3, 2)), np.eye(2))


def _square_with_centre() -> np.ndarray:
    return np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0], [5.0, 5.0]])


def test_a_rigidly_moving_arrangement_never_folds():
    ref = _square_with_centre()
    t = np.linspace(0.0, 1.0, 20)[:, None, None]
    angle = 2.5 * t
    c, s = np.cos(angle), np.sin(angle)
    x, y = ref[None, :, 0], ref[None, :, 1]
    moved = 1.5 * np.stack([c[..., 0] * x - s[..., 0] * y, s[..., 0] * x + c[..., 0] * y], -1)
    report = fold_report(moved + 30.0 * t)
    assert report.n_folded == 0
    assert len(report.triangles) == 4
    assert report.points_involved().size == 0


def test_a_point_crossing_its_neighbours_folds_exactly_those_frames():
    ref = _square_with_centre()
    frames = np.repeat(ref[None], 12, axis=0)
    # The centre point slides right; from x > 10 it is beyond the right edge and the
    # triangles it makes with that edge have turned over.
    frames[:, 4, 0] = 5.5 + 1.0 * np.arange(12)
    report = fold_report(frames)
    expected = frames[:, 4, 0] > 10.0
    assert np.array_equal(report.folded, expected)
    assert 4 in report.points_involved()
    # A similarity of the whole motion (what retargeting applies) gives the same answer.
    lin = np.array([[0.0, -2.0], [2.0, 0.0]])
    assert np.array_equal(fold_report(frames @ lin.T + 7.0).folded, expected)


def test_too_few_or_collinear_points_cannot_fold():
    line = np.zeros((5, 4, 2))
    line[:, :, 0] = np.arange(4.0)
    line[3:, 2, 0] = -5.0  # reordering along the line is no fold
    assert fold_report(line).n_folded == 0
    assert fold_report(np.zeros((5, 2, 2))).n_folded == 0


@pytest.mark.parametrize(
    ("positions", "ref", "words"),
    [
        (np.zeros((4, 5)), 0, "shape"),
        (np.full((3, 4, 2), np.nan), 0, "missing"),
        (np.zeros((3, 4, 2)), 3, "reference frame 3"),
    ],
)
def test_fold_report_bad_input_says_what_is_wrong(positions, ref, words):
    with pytest.raises(TransferError, match=words):
        fold_report(positions, ref)
