"""A track saved before its drag was re-solved ("stale" in the project file) is tracked
again by the pipeline, not rendered with the drag's one-frame jump; current tracks are
left as they are."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

from livesketch.core.commands import SetKeyframe
from livesketch.core.document import Document
from livesketch.core.model import ControlPoint, Keyframe, Motion, Project, Track, VideoRef
from livesketch.core.project_file import load_project, save_project
from livesketch.pipeline import stale_tracks, track_motion

W, H, T = 160, 120, 8


def frame(t: int) -> np.ndarray:
    """An even grey background with a checkered square sliding right 2 px per frame."""
    img = np.full((H, W, 3), 128, np.uint8)
    cells = (np.indices((48, 48)) // 6).sum(axis=0) % 2  # 6 px checks
    x0 = 36 + 2 * t
    img[36:84, x0:x0 + 48] = (40 + 180 * cells)[..., None].astype(np.uint8)
    return img


def write_clip(folder: Path) -> Path:
    folder.mkdir()
    for t in range(T):
        cv2.imwrite(str(folder / f"{t:03d}.png"), frame(t)[..., ::-1])
    return folder


@pytest.fixture
def clip(tmp_path: Path) -> Path:
    return write_clip(tmp_path / "clip")


def _motion(clip: Path) -> Motion:
    # Both points sit on the square; their saved tracks stand still (wrong, made by hand,
    # so that a track left alone shows).
    still = [Track(np.tile(xy, (T, 1)), np.ones(T, bool)) for xy in ((60.0, 60.0),
                                                                     (72.0, 48.0))]
    points = [ControlPoint(i, keyframes={0: Keyframe(0, *xy)}, track=track)
              for i, (xy, track) in enumerate(zip(((60.0, 60.0), (72.0, 48.0)), still,
                                                  strict=True))]
    return Motion(0, VideoRef(str(clip), 24.0, W, H, T), points)


def save_stale_project(clip: Path, path: Path) -> Path:
    """A project whose point 1 was dragged on frame 4 to where the square has taken it,
    saved before the drag's re-solve came: its track is patched on that frame only."""
    project = Project(motions=[_motion(clip)])
    SetKeyframe(0, 4, 68.0, 60.0).do(Document(project))
    save_project(project, path)
    return path


#: Where the square takes point 1, (T, 2).
TRUTH = np.column_stack([60.0 + 2.0 * np.arange(T), np.full(T, 60.0)])


def test_a_stale_track_is_tracked_again_and_a_current_one_kept(clip, tmp_path):
    motion = load_project(save_stale_project(clip, tmp_path / "p.livesketch")).motions[0]
    assert stale_tracks(motion) == [0]
    kept = motion.points[1].track
    track_motion(motion)
    head = motion.points[0].track
    assert np.abs(head.positions - TRUTH).max() < 0.5  # it follows the square
    assert head.positions[4] == pytest.approx((68.0, 60.0))  # the drag, a keyframe
    assert stale_tracks(motion) == []
    assert motion.points[1].track is kept  # current: not tracked again


def test_nothing_stale_nothing_tracked(clip):
    motion = _motion(clip)
    tracks = [p.track for p in motion.points]
    assert stale_tracks(motion) == []
    assert track_motion(motion) is None
    assert [p.track for p in motion.points] == tracks
    assert all(a is b for a, b in zip((p.track for p in motion.points), tracks, strict=True))
