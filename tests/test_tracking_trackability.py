"""Points clicked on smooth patches: the Shi-Tomasi test and where the user is told."""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np
import pytest

from livesketch.cli import main
from livesketch.core.model import ControlPoint, Keyframe, Motion, VideoRef
from livesketch.pipeline import track_motion
from livesketch.tracking.trackability import (
    SMOOTH_BELOW,
    smooth_hint,
    smooth_keyframes,
    smooth_points,
    texture_strength,
)

W, H, T = 160, 120, 5
TEXTURED = (60.0, 60.0)  # inside the checkered square
FLAT = (135.0, 100.0)  # on the even grey background, 40 px from the square


def frame(t: int = 0) -> np.ndarray:
    """An even grey background with a checkered square sliding right 2 px per frame."""
    img = np.full((H, W, 3), 128, np.uint8)
    cells = (np.indices((48, 48)) // 6).sum(axis=0) % 2  # 6 px checks
    x0 = 36 + 2 * t
    img[36:84, x0:x0 + 48] = (40 + 180 * cells)[..., None].astype(np.uint8)
    return img


def gray(t: int = 0) -> np.ndarray:
    return cv2.cvtColor(frame(t), cv2.COLOR_RGB2GRAY)


def test_a_corner_is_trackable_and_an_even_patch_is_not():
    s = texture_strength(gray(), np.array([TEXTURED, FLAT]))
    assert s[0] >= 0.5  # a grid of corners: near the frame's strongest
    assert s[1] == 0.0  # no gradient anywhere in its window
    np.testing.assert_array_equal(smooth_points(gray(), np.array([TEXTURED, FLAT])),
                                  [False, True])


def test_an_edge_is_smooth_along_itself():
    # A straight edge has one strong direction only: Lucas-Kanade can slide along it.
    img = np.zeros((H, W), np.uint8)
    img[:, 80:] = 200
    img[20:40, 20:40] = np.indices((20, 20)).sum(0) % 2 * 200  # some corners elsewhere
    s = texture_strength(img, np.array([[80.0, 90.0], [30.0, 30.0]]))
    assert s[0] < SMOOTH_BELOW <= s[1]


def test_strength_is_relative_to_the_frame_and_zero_on_a_flat_frame():
    pts = np.array([TEXTURED, FLAT])
    dim = (gray().astype(np.float32) - 128) * 0.25 + 128  # the same picture, less contrast
    np.testing.assert_allclose(texture_strength(dim, pts), texture_strength(gray(), pts),
                               atol=1e-6)
    np.testing.assert_array_equal(texture_strength(np.full((H, W), 7, np.uint8), pts), [0, 0])
    assert smooth_points(np.full((H, W), 7, np.uint8), pts).all()


def test_points_outside_are_read_at_the_nearest_pixel_and_bad_frames_refused():
    s = texture_strength(gray(), np.array([[-50.0, 60.0], [1e4, 60.0]]))
    inside = texture_strength(gray(), np.array([[0.0, 60.0], [W - 1.0, 60.0]]))
    np.testing.assert_array_equal(s, inside)
    with pytest.raises(ValueError, match="grey"):
        texture_strength(np.zeros((4, 4, 3)), np.zeros((1, 2)))


def test_smooth_keyframes_reads_each_frame_once_and_flags_any_smooth_keyframe():
    reads = []

    def read(t):
        reads.append(t)
        return gray(t)

    keys = {5: {0: TEXTURED}, 2: {0: TEXTURED, 3: FLAT}, 9: {3: (64.0, 60.0)}}
    assert smooth_keyframes(read, keys) == [2]
    assert sorted(reads) == [0, 3]


def test_hint_names_the_points():
    assert smooth_hint([]) == ""
    assert smooth_hint(["3"]).startswith("Point 3 sits on a smooth, even patch")
    assert smooth_hint(["1", "4"]).startswith("Points 1, 4 sit on smooth, even patches")


@pytest.fixture
def clip(tmp_path: Path) -> Path:
    folder = tmp_path / "clip"
    folder.mkdir()
    for t in range(T):
        cv2.imwrite(str(folder / f"{t:03d}.png"), frame(t)[..., ::-1])
    return folder


def test_pipeline_tracking_says_which_points_sit_on_smooth_patches(clip):
    points = [ControlPoint(i, keyframes={0: Keyframe(0, x, y)})
              for i, (x, y) in enumerate([TEXTURED, FLAT, (70.0, 50.0)])]
    motion = Motion(0, VideoRef(str(clip), 24.0, W, H, T), points)
    note = track_motion(motion)
    assert note is not None and note.startswith("motion 0: control point 2 sits on a smooth")
    assert all(p.track is not None for p in points)  # the tracks are kept all the same
    # Tracked already: nothing tracked, nothing said.
    assert track_motion(motion) is None


def test_track_command_writes_the_tracks_and_names_the_smooth_point(clip, tmp_path, capsys):
    pts = tmp_path / "points.json"
    pts.write_text(json.dumps({"points": [
        {"id": 4, "frame": 0, "x": TEXTURED[0], "y": TEXTURED[1]},
        {"id": 7, "frame": 0, "x": FLAT[0], "y": FLAT[1]}]}))
    out = tmp_path / "motion.json"
    assert main(["track", str(clip), "--points", str(pts), "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert f"note: {pts}: Point 8 (id 7) sits on a smooth, even patch" in err
    assert "id 4" not in err
    assert [p["id"] for p in json.loads(out.read_text())["points"]] == [4, 7]
