"""``livesketch info`` names what it was given: targets files and geometry files too."""

from __future__ import annotations

import json

import numpy as np

from livesketch.cli import main
from livesketch.core.animation import AnimationGeometry
from livesketch.io.geometry_npz import save_npz


def test_a_targets_file_is_called_one(tmp_path, capsys):
    path = tmp_path / "t.json"
    path.write_text(json.dumps({"fps": 12, "points": [
        {"id": 3, "rest": [5, 30], "track": [[5, 30]] * 4},
        {"id": 7, "rest": [95, 30], "track": [[95, 30 + t] for t in range(4)]}]}))
    assert main(["info", str(path)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out == [f"targets file: {path}", "  control points: 2  entries: 2",
                   "  frames: 4  fps: 12"]


def test_a_points_file_is_still_a_points_file(tmp_path, capsys):
    path = tmp_path / "p.json"
    path.write_text(json.dumps({"points": [{"id": 0, "frame": 0, "x": 1, "y": 2}]}))
    assert main(["info", str(path)]) == 0
    assert capsys.readouterr().out.startswith(f"points file: {path}")


def test_a_geometry_file_is_described(tmp_path, capsys):
    rest = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]])
    frames = np.stack([rest + [t, 0.0] for t in range(6)])
    geo = AnimationGeometry(rest_points=rest, stroke_offsets=np.array([0, 3]), frames=frames,
                            fps=12.0, width=40.0, height=20.0)
    path = save_npz(geo, tmp_path / "anim.npz")
    assert main(["info", str(path)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0] == f"animation geometry: {path}"
    assert out[1] == "  frames: 6  fps: 12  duration: 0.50 s"
    assert out[2] == "  drawing at rest: 10 x 10, from (0, 0)"
    assert out[3].startswith("  strokes: 1  points: 3")


def test_a_broken_geometry_file_is_a_plain_error(tmp_path, capsys):
    path = tmp_path / "anim.npz"
    path.write_bytes(b"not a zip")
    assert main(["info", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("livesketch: error:") and "video" not in err


def _motion_doc(visible: list[list[bool]]) -> dict:
    from livesketch.io.motion_file import MotionFile, MotionTrack, motion_document

    n = len(visible[0])
    return motion_document(MotionFile(
        video={"path": "clip.mp4", "fps": 24.0, "width": 64, "height": 48, "frames": n},
        points=[MotionTrack(i, np.tile([[1.0, 2.0]], (n, 1)), np.array(v), 0.0,
                            {0: (1.0, 2.0)}) for i, v in enumerate(visible)]))


def test_a_motion_file_says_which_points_were_not_found_for_a_while(tmp_path, capsys):
    runs = [[True] * 30, [True] * 30, [True] * 30]
    runs[1][10:16] = [False] * 6  # 6 frames: named, with its 2 other frames
    runs[1][20:22] = [False] * 2
    runs[2][3:7] = [False] * 4    # 4 frames: under the 5 of a lost-point note
    path = tmp_path / "m.json"
    path.write_text(json.dumps(_motion_doc(runs)))
    assert main(["info", str(path)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[3:] == ["  not found for 5 frames or more in a row: 1 of 3 tracked points "
                       "(the longest stretch, frames from 1)",
                       "    point 2 (id 1): frames 11 to 16, 8 frames in all"]


def test_a_motion_file_with_bad_tracks_is_described_as_far_as_it_goes(tmp_path, capsys):
    doc = _motion_doc([[True] * 10])
    doc["points"][0]["visible"] = doc["points"][0]["visible"][:9]  # one flag short
    path = tmp_path / "m.json"
    path.write_text(json.dumps(doc))
    assert main(["info", str(path)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[:2] == [f"motion file: {path}", "  control points: 1  entries: 1"]
    assert out[-1].startswith("  tracks: cannot be read: motion file ")
