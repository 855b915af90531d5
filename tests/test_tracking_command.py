"""``livesketch track`` end to end, and its bad inputs (nothing written)."""

import json

import imageio.v2 as imageio
import numpy as np
import pytest

from livesketch.cli import main
from livesketch.tracking.synthetic import translation_clip


@pytest.fixture
def clip(tmp_path):
    frames, shift = translation_clip(n_frames=10, velocity=(1.0, 0.5))
    folder = tmp_path / "frames"
    folder.mkdir()
    for k, f in enumerate(frames):
        imageio.imwrite(folder / f"{k:03d}.png", f)
    return folder, shift


def _points(tmp_path, entries):
    p = tmp_path / "points.json"
    p.write_text(json.dumps({"points": entries}))
    return p


def test_track_writes_motion(tmp_path, clip):
    folder, shift = clip
    pts = _points(tmp_path, [{"id": 0, "frame": 0, "x": 50, "y": 40, "name": "eye"},
                             {"id": 4, "frame": 2, "x": 82, "y": 61}])
    out = tmp_path / "motion.json"
    assert main(["track", str(folder), "--points", str(pts), "--out", str(out),
                 "--max-candidates", "4", "--skip", "5"]) == 0
    doc = json.loads(out.read_text())
    assert doc["video"]["frames"] == 10 and doc["video"]["width"] == 160
    assert [p["id"] for p in doc["points"]] == [0, 4]
    track = np.array(doc["points"][0]["track"])
    assert np.abs(track - ([50, 40] + shift)).max() <= 0.5
    assert doc["points"][1]["track"][2] == [82.0, 61.0]


@pytest.mark.parametrize("entries, message", [
    ([{"id": 0, "frame": 0, "x": 500, "y": 40}], "outside the 160x120 frame"),
    ([{"id": 0, "frame": 10, "x": 50, "y": 40}], "beyond the last frame"),
    ([{"id": 0, "frame": 0, "x": 5, "y": 4}, {"id": 0, "frame": 0, "x": 6, "y": 4}],
     "given twice on frame 0"),
    ([], "no points"),
])
def test_bad_points_write_nothing(tmp_path, clip, capsys, entries, message):
    folder, _ = clip
    out = tmp_path / "motion.json"
    code = main(["track", str(folder), "--points", str(_points(tmp_path, entries)),
                 "--out", str(out)])
    assert code == 2
    assert message in capsys.readouterr().err
    assert not out.exists()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".motion")]


def test_video_failing_mid_way_writes_nothing(tmp_path, clip, capsys, monkeypatch):
    folder, _ = clip
    import livesketch.io.video as video_mod

    real_open = video_mod.open_video

    def failing_open(path, *a, **k):
        src = real_open(path, *a, **k)
        real_frame = src.frame

        def frame(idx):
            if idx >= 6:
                raise video_mod.VideoError(f"{path} stopped decoding at frame {idx}")
            return real_frame(idx)

        src.frame = frame
        return src

    monkeypatch.setattr(video_mod, "open_video", failing_open)
    out = tmp_path / "motion.json"
    pts = _points(tmp_path, [{"id": 0, "frame": 0, "x": 50, "y": 40}])
    assert main(["track", str(folder), "--points", str(pts), "--out", str(out)]) == 2
    assert "stopped decoding at frame 6" in capsys.readouterr().err
    assert not out.exists()


def test_missing_output_folder_is_refused_before_tracking(tmp_path, clip, capsys):
    folder, _ = clip
    out = tmp_path / "absent" / "motion.json"
    pts = _points(tmp_path, [{"id": 0, "frame": 0, "x": 50, "y": 40}])
    assert main(["track", str(folder), "--points", str(pts), "--out", str(out)]) == 2
    assert f"the folder {out.parent} does not exist" in capsys.readouterr().err
    assert not out.parent.exists()
