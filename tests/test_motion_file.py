"""motion.json round trip and validation."""

import json

import numpy as np
import pytest

from livesketch.core.errors import PointsError
from livesketch.io.motion_file import MotionFile, MotionTrack, read_motion, write_motion


def _motion(n=4):
    pos = np.column_stack([np.arange(n) * 1.25, np.arange(n) * -0.5 + 3])
    vis = np.array([True, False, True, True][:n])
    tr = MotionTrack(0, pos, vis, 12.7, {0: (0.0, 3.0)}, "left wing")
    return MotionFile({"path": "bird.mp4", "fps": 24.0, "width": 854, "height": 480,
                       "frames": n}, [tr])


def test_round_trip(tmp_path):
    out = tmp_path / "motion.json"
    write_motion(out, _motion())
    doc = json.loads(out.read_text())
    assert doc["format"] == "livesketch.motion" and doc["version"] == 1
    assert doc["points"][0]["keyframes"] == {"0": [0.0, 3.0]}
    back = read_motion(out)
    np.testing.assert_allclose(back.points[0].positions, _motion().points[0].positions)
    np.testing.assert_array_equal(back.points[0].visible, [True, False, True, True])
    assert back.points[0].name == "left wing" and back.points[0].cost == 12.7
    assert back.video["frames"] == 4
    assert [p.name for p in tmp_path.iterdir()] == ["motion.json"]  # no temporary left


def test_wrong_track_length_is_refused(tmp_path):
    out = tmp_path / "motion.json"
    write_motion(out, _motion())
    doc = json.loads(out.read_text())
    doc["points"][0]["track"] = doc["points"][0]["track"][:3]
    out.write_text(json.dumps(doc))
    with pytest.raises(PointsError, match=r"points\[0\]\.track: expected 4"):
        read_motion(out)


def test_newer_version_is_refused(tmp_path):
    out = tmp_path / "motion.json"
    write_motion(out, _motion())
    doc = json.loads(out.read_text())
    doc["version"] = 7
    out.write_text(json.dumps(doc))
    with pytest.raises(PointsError, match="newer"):
        read_motion(out)
