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


def save_stale_project(clip: Path, path: Path, both: bool = False) -> Path:
    """A project whose point 1 (and with ``both`` point 2) was dragged on frame 4 to
    where the square has taken it, saved before the drag's re-solve came: the track is
    patched on that frame only."""
    project = Project(motions=[_motion(clip)])
    SetKeyframe(0, 4, 68.0, 60.0).do(Document(project))
    if both:
        SetKeyframe(1, 4, 80.0, 48.0).do(Document(project))
    save_project(project, path)
    return path


#: Where the square takes point 1, (T, 2), and point 2.
TRUTH = np.column_stack([60.0 + 2.0 * np.arange(T), np.full(T, 60.0)])
TRUTH_2 = np.column_stack([72.0 + 2.0 * np.arange(T), np.full(T, 48.0)])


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


def test_a_track_made_before_a_keyframe_was_removed_is_stale(clip):
    motion = _motion(clip)
    point = motion.points[0]
    point.keyframes[4] = Keyframe(4, 68.0, 60.0)
    point.track.solved_for = point.keyframe_xy()
    assert stale_tracks(motion) == []
    del point.keyframes[4]
    assert stale_tracks(motion) == [0]
    point.track.solved_for = None  # made for keyframes not known: taken as these
    assert stale_tracks(motion) == []


def test_re_tracked_look_alikes_agree_with_the_apps_session(tmp_path):
    # The limb clip's leg middles (points 7 and 9) are one look-alike group. Both dragged
    # and saved before the re-solve came: `livesketch animate` tracks them again beside
    # the other points' saved tracks, as the app's tracker session does after opening
    # (SessionMirror adopts what the window shows). Solved beside freshly solved
    # neighbours instead, the two differed.
    from livesketch.io.video import open_video
    from livesketch.tracking.synthetic import limb_clip
    from livesketch.ui.tracking_jobs import SessionMirror
    from livesketch.ui.workflow import keyframe_snapshot, point_serials, shown_tracks

    scene = limb_clip(320, 240, n_frames=48, speed=2.0)
    folder = tmp_path / "limbs"
    folder.mkdir()
    for t, rgb in enumerate(scene.frames):
        cv2.imwrite(str(folder / f"frame{t:03d}.png"), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
    points = [ControlPoint(i, keyframes={0: Keyframe(0, float(x), float(y))})
              for i, (x, y) in enumerate(scene.tracks[0])]
    project = Project(motions=[Motion(0, VideoRef(str(folder), 24.0, 320, 240, 48), points)])
    track_motion(project.motions[0])
    document = Document(project)
    for pid, frame in ((6, 27), (8, 40)):
        SetKeyframe(pid, frame, *map(float, scene.tracks[frame, pid])).do(document)
    path = tmp_path / "limbs.livesketch"
    save_project(project, path)

    cli = load_project(path).motions[0]
    assert stale_tracks(cli) == [6, 8]
    kept = {p.id: p.track for p in cli.points if p.id not in (6, 8)}
    track_motion(cli)
    assert all(cli.point(pid).track is t for pid, t in kept.items())
    app = load_project(path).motions[0]
    with open_video(str(folder)) as video:
        mirror = SessionMirror(video)
        mirror.sync(keyframe_snapshot(app), shown_tracks(app), point_serials(app))
        solved = mirror.solve([6, 8], lambda done, total: None, lambda: False)
    for pid in (6, 8):
        np.testing.assert_array_equal(solved[pid].positions, cli.point(pid).track.positions)
        np.testing.assert_array_equal(solved[pid].visible, cli.point(pid).track.visible)
