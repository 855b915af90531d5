"""points.json reading and validation."""

import json

import pytest

from livesketch.core.errors import PointsError
from livesketch.io.points_file import check_fits_video, read_points


def _write(tmp_path, doc):
    p = tmp_path / "points.json"
    p.write_text(doc if isinstance(doc, str) else json.dumps(doc))
    return p


def test_entries_of_one_id_are_its_keyframes(tmp_path):
    p = _write(tmp_path, {"points": [
        {"id": 0, "frame": 0, "x": 120.5, "y": 88.0, "name": "left wing"},
        {"id": 1, "frame": 3, "x": 10, "y": 20},
        {"id": 0, "frame": 40, "x": 180.0, "y": 95.5}]})
    pts = read_points(p)
    assert [s.id for s in pts] == [0, 1]
    assert pts[0].keyframes == {0: (120.5, 88.0), 40: (180.0, 95.5)}
    assert pts[0].name == "left wing" and pts[1].name is None


@pytest.mark.parametrize("doc, message", [
    ("", "empty"),
    ({"points": []}, "no points"),
    ("{not json", "not valid JSON"),
    ({"pts": []}, '"points" list'),
    ({"points": [{"id": 0, "frame": 0, "x": 1}]}, r'points\[0\]: "y" is missing'),
    ({"points": [{"id": 0, "frame": 1.5, "x": 1, "y": 2}]}, r"points\[0\]\.frame"),
    ({"points": [{"id": 0, "frame": -1, "x": 1, "y": 2}]}, "count from 0"),
    ({"points": [{"id": 0, "frame": 0, "x": "a", "y": 2}]}, r"points\[0\]\.x"),
    ({"points": [{"id": 0, "frame": 2, "x": 1, "y": 2}, {"id": 0, "frame": 2, "x": 3, "y": 4}]},
     r"points\[1\]: point 0 is given twice on frame 2"),
])
def test_bad_files_name_the_problem(tmp_path, doc, message):
    with pytest.raises(PointsError, match=message):
        read_points(_write(tmp_path, doc))


def test_missing_file(tmp_path):
    with pytest.raises(PointsError, match="no such file"):
        read_points(tmp_path / "absent.json")


def test_points_must_fit_the_video(tmp_path):
    pts = read_points(_write(tmp_path, {"points": [{"id": 3, "frame": 0, "x": 200, "y": 5}]}))
    with pytest.raises(PointsError, match=r"point 3: \(200, 5\) on frame 0 is outside the 160x120"):
        check_fits_video(pts, 10, 160, 120)
    pts = read_points(_write(tmp_path, {"points": [{"id": 3, "frame": 10, "x": 20, "y": 5}]}))
    with pytest.raises(PointsError, match="frame 10 is beyond the last frame"):
        check_fits_video(pts, 10, 160, 120)
    check_fits_video(pts, 11, 160, 120)
