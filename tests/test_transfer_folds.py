"""fold_report: which frames the control points' arrangement turns over on."""

import numpy as np
import pytest

from livesketch.core.errors import TransferError
from livesketch.transfer.folds import fold_report

# A fat arrangement: the corners of a square and its centre.
SQUARE = np.array([[0.0, 0.0], [100.0, 0.0], [100.0, 100.0], [0.0, 100.0], [50.0, 50.0]])


def _still(points: np.ndarray, n_frames: int) -> np.ndarray:
    return np.repeat(points[None], n_frames, axis=0)


def test_a_similarity_motion_never_folds():
    angles = np.linspace(0.0, 2.0 * np.pi, 12)
    frames = []
    for k, a in enumerate(angles):
        rot = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
        frames.append(0.5 * (1 + k) * SQUARE @ rot.T + [3.0 * k, -2.0 * k])
    report = fold_report(np.array(frames))
    assert report.n_folded == 0
    assert report.points_involved().size == 0


def test_two_points_swapping_places_fold_on_exactly_those_frames():
    pos = _still(SQUARE, 6)
    pos[3:, [0, 1]] = pos[3:, [1, 0]]  # two corners exchange places from frame 3 on
    report = fold_report(pos)
    assert report.folded.tolist() == [False, False, False, True, True, True]
    assert {0, 1} <= set(report.points_involved().tolist())


def test_the_centre_crossing_a_side_folds():
    pos = _still(SQUARE, 3)
    pos[2, 4] = [50.0, -30.0]  # the centre jumps out below the bottom side
    report = fold_report(pos)
    assert report.folded.tolist() == [False, False, True]
    assert 4 in report.points_involved()


def test_a_nearly_collinear_triple_bending_through_its_line_is_not_a_fold():
    # Point 4 sits 1 px inside the bottom side; a 2 px bend takes it 1 px past the line.
    # Its thin triangle turns over, but nothing about the arrangement has.
    points = SQUARE.copy()
    points[4] = [50.0, 1.0]
    pos = _still(points, 2)
    pos[1, 4] = [50.0, -1.0]
    assert fold_report(pos).n_folded == 0


def test_the_reference_frame_decides_what_counts_as_unfolded():
    pos = _still(SQUARE, 4)
    pos[:2, [0, 1]] = pos[:2, [1, 0]]  # swapped on frames 0-1, in order on 2-3
    assert fold_report(pos, ref_frame=0).folded.tolist() == [False, False, True, True]
    assert fold_report(pos, ref_frame=3).folded.tolist() == [True, True, False, False]


def test_fewer_than_three_or_collinear_points_cannot_fold():
    assert fold_report(_still(SQUARE[:2], 3)).n_folded == 0
    line = np.column_stack([np.arange(5.0), np.zeros(5)])
    assert fold_report(_still(line, 3)).n_folded == 0


@pytest.mark.parametrize(
    ("positions", "ref", "message"),
    [
        (np.zeros((3, 4)), 0, "shape"),
        (np.full((2, 3, 2), np.nan), 0, "missing"),
        (_still(SQUARE, 3), 5, "outside the motion"),
    ],
)
def test_bad_input_says_what_is_wrong(positions, ref, message):
    with pytest.raises(TransferError, match=message):
        fold_report(positions, ref_frame=ref)
