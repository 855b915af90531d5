"""Tracker settings: nonsense is refused in plain words before any work."""

from __future__ import annotations

import json

import pytest
from test_tracking_trackability import TEXTURED, clip  # noqa: F401 (fixture)

from livesketch.cli import main
from livesketch.tracking.params import MAX_CANDIDATES, TrackerParams


@pytest.mark.parametrize("kwargs, words", [
    ({"lambda_u": float("nan")}, "lambda_u must be a finite number, got nan"),
    ({"lambda_o": float("inf")}, "lambda_o must be a finite number, got inf"),
    ({"flow_tolerance": float("nan")}, "flow_tolerance must be a finite number"),
    ({"search_radius": -5.0}, "search_radius must be positive"),
    ({"search_radius": 0.0}, "search_radius must be positive"),
    ({"motion_scale": 0.0}, "motion_scale must be positive"),
    ({"max_candidates": MAX_CANDIDATES + 1}, f"between 1 and {MAX_CANDIDATES}"),
    ({"max_candidates": 0}, f"between 1 and {MAX_CANDIDATES}"),
    ({"lambda_d": -1.0}, "lambda_d must not be negative"),
])
def test_bad_settings_are_refused(kwargs, words):
    with pytest.raises(ValueError, match=words):
        TrackerParams(**kwargs)


def test_limits_themselves_are_accepted():
    TrackerParams(max_candidates=MAX_CANDIDATES, search_radius=0.5, lambda_o=0.0)


@pytest.mark.parametrize("flag, value", [("--lambda-u", "nan"), ("--lambda-o", "inf"),
                                         ("--search-radius", "-5"),
                                         ("--max-candidates", "1000")])
def test_track_command_refuses_them_and_writes_nothing(clip, tmp_path, capsys,  # noqa: F811
                                                       flag, value):
    pts = tmp_path / "points.json"
    pts.write_text(json.dumps({"points": [{"id": 0, "frame": 0, "x": TEXTURED[0],
                                           "y": TEXTURED[1]}]}))
    out = tmp_path / "motion.json"
    assert main(["track", str(clip), "--points", str(pts), "--out", str(out), flag,
                 value]) == 2
    assert "livesketch: error:" in capsys.readouterr().err
    assert not out.exists()


def _points(tmp_path):
    pts = tmp_path / "points.json"
    pts.write_text(json.dumps({"points": [{"id": 0, "frame": 0, "x": TEXTURED[0],
                                           "y": TEXTURED[1]}]}))
    return pts


def test_track_never_writes_onto_its_clicks(clip, tmp_path, capsys):  # noqa: F811
    pts = _points(tmp_path)
    before = pts.read_bytes()
    for extra in ([], ["--overwrite"]):
        assert main(["track", str(clip), "--points", str(pts), "--out", str(pts),
                     *extra]) == 2
        assert "livesketch: error:" in capsys.readouterr().err
        assert pts.read_bytes() == before


def test_track_replaces_a_motion_file_only_when_told(clip, tmp_path, capsys):  # noqa: F811
    pts = _points(tmp_path)
    out = tmp_path / "motion.json"
    out.write_text("the user's earlier motion")
    assert main(["track", str(clip), "--points", str(pts), "--out", str(out)]) == 2
    assert "--overwrite" in capsys.readouterr().err
    assert out.read_text() == "the user's earlier motion"
    assert main(["track", str(clip), "--points", str(pts), "--out", str(out),
                 "--overwrite"]) == 0
    assert json.loads(out.read_text())["format"] == "livesketch.motion"


def test_track_quiet_prints_no_progress(clip, tmp_path, capsys):  # noqa: F811
    pts = _points(tmp_path)
    out = tmp_path / "motion.json"
    assert main(["track", str(clip), "--points", str(pts), "--out", str(out), "--quiet"]) == 0
    assert "tracking" not in capsys.readouterr().err
    assert out.exists()
    assert main(["track", str(clip), "--points", str(pts), "--out", str(out),
                 "--overwrite"]) == 0
    assert "tracking" in capsys.readouterr().err  # the bar, without --quiet
