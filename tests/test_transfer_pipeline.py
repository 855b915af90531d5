"""The whole pipeline (``livesketch.pipeline``) and ``livesketch animate`` on tiny inputs."""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np
import pytest

from livesketch.cli import main
from livesketch.core.errors import TransferError
from livesketch.core.model import (
    Binding,
    ControlPoint,
    Keyframe,
    Motion,
    Project,
    Sketch,
    Stroke,
    Track,
    VideoRef,
)
from livesketch.pipeline import animation_from_project, run_pipeline

W, H, T = 160, 120, 8
STEP = 3.0  # the disc moves 3 px right per frame


def disc_frame(t: int) -> np.ndarray:
    """A textured orange disc sliding right over a textured blue background."""
    rng = np.random.default_rng(0)
    img = (np.array([40, 110, 150]) + rng.integers(-25, 26, (H, W, 3))).astype(np.uint8)
    spots = (np.array([230, 140, 40]) + rng.integers(-60, 61, (61, 61, 3))).clip(0, 255)
    mask = np.zeros((H, W), np.uint8)
    cx = int(60 + STEP * t)
    cv2.circle(mask, (cx, 60), 30, 1, -1)
    ys, xs = np.nonzero(mask)
    img[ys, xs] = spots[ys - 30, xs - cx + 30]
    return img


@pytest.fixture
def clip(tmp_path: Path) -> Path:
    folder = tmp_path / "clip"
    folder.mkdir()
    for t in range(T):
        cv2.imwrite(str(folder / f"{t:03d}.png"), disc_frame(t)[..., ::-1])
    return folder


POINTS = [(60.0, 60.0), (40.0, 50.0), (80.0, 70.0), (60.0, 38.0)]


def write_points(path: Path, points=POINTS) -> Path:
    path.write_text(json.dumps({"points": [
        {"id": i, "frame": 0, "x": x, "y": y} for i, (x, y) in enumerate(points)]}))
    return path


def write_sketch(path: Path, radius: float = 60.0) -> Path:
    path.write_text(
        '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 200 200">'
        f'<circle cx="100" cy="100" r="{radius}" fill="none" stroke="black" stroke-width="2"/>'
        '<path d="M 180 20 L 190 30" fill="none" stroke="black" stroke-width="2"/></svg>')
    return path


def write_motion(path: Path, width: int = W, height: int = H, frames: int = T) -> Path:
    pts = []
    for i, (x, y) in enumerate(POINTS):
        track = [[x + STEP * t, y] for t in range(frames)]
        pts.append({"id": i, "keyframes": {"0": [x, y]}, "track": track,
                    "visible": [True] * frames, "cost": 0.0})
    path.write_text(json.dumps({
        "format": "livesketch.motion", "version": 1,
        "video": {"path": "clip", "fps": 24.0, "width": width, "height": height,
                  "frames": frames},
        "points": pts}))
    return path


def test_animate_with_a_motion_moves_the_drawing_by_the_scaled_displacement(clip, tmp_path):
    out = tmp_path / "anim.npz"
    project = tmp_path / "anim.livesketch"
    code = main(["animate", "--video", str(clip), "--sketch", str(write_sketch(tmp_path / "s.svg")),
                 "--points", str(write_points(tmp_path / "p.json")),
                 "--motion", str(write_motion(tmp_path / "m.json")),
                 "--out", str(out), "--project", str(project)])
    assert code == 0
    data = np.load(out)
    frames = data["frames"]
    assert frames.shape[0] == T
    # Disc radius 30 px -> drawn circle radius 60 (61 to the ink's edge): displacements
    # double.
    shift = (frames[-1] - frames[0]).mean(axis=0)
    assert shift[0] == pytest.approx(2.0 * STEP * (T - 1), rel=0.1)
    assert abs(shift[1]) < 1.0
    from livesketch.core.project_file import load_project

    saved = load_project(project)
    assert len(saved.bindings) == len(POINTS)
    assert saved.motions[0].points[0].track is not None


def test_animate_tracks_when_no_motion_is_given(clip, tmp_path):
    out = tmp_path / "anim.npz"
    code = main(["animate", "--video", str(clip), "--sketch", str(write_sketch(tmp_path / "s.svg")),
                 "--points", str(write_points(tmp_path / "p.json")), "--out", str(out)])
    assert code == 0
    frames = np.load(out)["frames"]
    shift = (frames[-1] - frames[0]).mean(axis=0)
    assert shift[0] == pytest.approx(2.0 * STEP * (T - 1), rel=0.2)


def test_motion_file_of_another_video_is_refused_and_nothing_written(clip, tmp_path, capsys):
    out = tmp_path / "anim.npz"
    project = tmp_path / "anim.livesketch"
    code = main(["animate", "--video", str(clip), "--sketch", str(write_sketch(tmp_path / "s.svg")),
                 "--points", str(write_points(tmp_path / "p.json")),
                 "--motion", str(write_motion(tmp_path / "m.json", width=854, height=480)),
                 "--out", str(out), "--project", str(project)])
    assert code == 2
    err = capsys.readouterr().err
    assert "854 x 480" in err and "another video" in err
    assert not out.exists() and not project.exists()
    assert list(tmp_path.glob("*.part")) == []


def test_sketch_without_closed_outline_is_refused(clip, tmp_path, capsys):
    line = tmp_path / "line.svg"
    line.write_text('<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">'
                    '<path d="M 10 50 L 90 50" fill="none" stroke="black"/></svg>')
    out = tmp_path / "anim.gif"
    code = main(["animate", "--video", str(clip), "--sketch", str(line),
                 "--points", str(write_points(tmp_path / "p.json")),
                 "--motion", str(write_motion(tmp_path / "m.json")), "--out", str(out)])
    assert code == 2
    assert "no closed outline" in capsys.readouterr().err
    assert not out.exists()


def test_points_outside_the_video_are_refused(clip, tmp_path, capsys):
    out = tmp_path / "anim.npz"
    code = main(["animate", "--video", str(clip), "--sketch", str(write_sketch(tmp_path / "s.svg")),
                 "--points", str(write_points(tmp_path / "p.json", [(60, 60), (400, 20)])),
                 "--out", str(out)])
    assert code == 2
    assert "outside" in capsys.readouterr().err
    assert not out.exists()


def model_project(clip: Path) -> Project:
    ref = VideoRef(str(clip), 24.0, W, H, T)
    points = [ControlPoint(i, keyframes={0: Keyframe(0, x, y)},
                           track=Track([[x + STEP * t, y] for t in range(T)], [True] * T))
              for i, (x, y) in enumerate(POINTS)]
    t = np.linspace(0, 2 * np.pi, 60, endpoint=False)
    ring = np.column_stack([100 + 60 * np.cos(t), 100 + 60 * np.sin(t)])
    sketch = Sketch(200, 200, [Stroke(0, ring, closed=True)])
    return Project(motions=[Motion(0, ref, points)], sketch=sketch)


def test_user_placed_point_keeps_its_place_and_others_are_bound(clip):
    project = model_project(clip)
    project.bindings.append(Binding(0, 2, 120.0, 130.0, user_set=True))
    geometry = animation_from_project(project)
    assert geometry.n_frames == T
    b = project.binding(0, 2)
    assert (b.x, b.y) == (120.0, 130.0)
    assert all(project.binding(0, i) is not None for i in range(len(POINTS)))
    # The handle of the user's point starts where the user put it.
    np.testing.assert_allclose(geometry.handle_targets[0, 2], [120.0, 130.0], atol=1e-9)


def test_drawn_video_outline_replaces_grabcut(clip):
    project = model_project(clip)
    t = np.linspace(0, 2 * np.pi, 40, endpoint=False)
    outline = np.column_stack([60 + 30 * np.cos(t), 60 + 30 * np.sin(t)])
    result = run_pipeline(project, video_outlines={0: outline})
    mt = result.transfers[0]
    assert mt.video_outline.message.startswith("outline drawn by the user")
    assert mt.mapping.similarity.scale == pytest.approx(2.0, rel=0.05)


def test_project_without_motion_is_refused():
    with pytest.raises(TransferError, match="no video motion"):
        animation_from_project(Project())


def test_two_motions_drive_their_own_layers(clip):
    from livesketch.core.model import Layer

    project = model_project(clip)
    ref = project.motions[0].video
    down = [ControlPoint(i, keyframes={0: Keyframe(0, x, y)},
                         track=Track([[x, y + STEP * t] for t in range(T)], [True] * T))
            for i, (x, y) in enumerate(POINTS)]
    project.motions.append(Motion(1, ref, down))
    t = np.linspace(0, 2 * np.pi, 60, endpoint=False)
    ring = np.column_stack([np.cos(t), np.sin(t)]) * 40
    project.sketch = Sketch(400, 200, [Stroke(0, ring + [80, 100], closed=True, layer_id=0),
                                       Stroke(1, ring + [300, 100], closed=True, layer_id=1)],
                            layers=[Layer(0, motion_id=0), Layer(1, z=1, motion_id=1)])
    result = run_pipeline(project, fit=False)
    geo = result.geometry
    first = geo.frames[-1, geo.stroke_offsets[0]:geo.stroke_offsets[1]] - geo.stroke(0)
    second = geo.frames[-1, geo.stroke_offsets[1]:geo.stroke_offsets[2]] - geo.stroke(1)
    # Disc radius 30 -> ring radius 40 (41 to the ink's edge): displacements x 4/3 or so.
    expected = 41.0 / 30.0 * STEP * (T - 1)
    assert first.mean(axis=0) == pytest.approx([expected, 0.0], abs=0.15 * expected)
    assert second.mean(axis=0) == pytest.approx([0.0, expected], abs=0.15 * expected)


def test_crossing_tracks_are_reported_by_point_and_frame():
    from livesketch.core.model import ControlPoint, Keyframe, Motion, Track, VideoRef
    from livesketch.pipeline import fold_note

    T = 6
    still = np.array([[0.0, 0.0], [10.0, 0.0], [5.0, 8.0]])
    tracks = np.repeat(still[None], T, axis=0)
    tracks[3:, 2] = [5.0, -8.0]  # point 3 swings through the line of points 1-2
    points = [ControlPoint(i, keyframes={0: Keyframe(0, *still[i])},
                           track=Track(tracks[:, i], np.ones(T, bool))) for i in range(3)]
    motion = Motion(0, VideoRef("v.mp4", 24.0, 20, 20, T), points)
    note = fold_note(motion)
    assert note is not None
    assert "control points 1, 2, 3 cross over each other on 3 of 6 frames (from frame 4)" in note
    for p, row in zip(points, still, strict=True):
        p.track = Track(np.repeat(row[None], T, axis=0), np.ones(T, bool))
    assert fold_note(motion) is None


def stick_figure_project(clip: Path) -> Project:
    """The model project with a stick figure (five open strokes, enclosing nothing)."""
    project = model_project(clip)
    # The arms' line runs through where the video points land under the similarity of
    # test_stick_figure_placed_by_hand_is_animated, so hand-placed points can sit on ink.
    lines = [[(100, 40), (100, 120)], [(60, 60), (140, 100)], [(100, 120), (70, 170)],
             [(100, 120), (130, 170)], [(90, 30), (110, 30)]]
    project.sketch = Sketch(200, 200, [Stroke(k, np.array(line, float))
                                       for k, line in enumerate(lines)])
    return project


def test_stick_figure_is_refused_before_tracking(clip, monkeypatch):
    import livesketch.pipeline as pipeline
    from livesketch.transfer.sketch_contour import OpenDrawingError

    project = stick_figure_project(clip)
    tracked = []
    monkeypatch.setattr(pipeline, "track_motion", lambda motion, **kw: tracked.append(motion))
    with pytest.raises(OpenDrawingError, match="no closed outline"):
        run_pipeline(project)
    assert tracked == []  # the long stage never started
    assert project.bindings == []  # nothing placed


def test_stick_figure_placed_by_hand_is_animated(clip, capsys):
    project = stick_figure_project(clip)
    # The video points scaled by 1.5 about (60, 60) and moved to (100, 80).
    spots = [(100.0 + 1.5 * (x - 60.0), 80.0 + 1.5 * (y - 60.0)) for x, y in POINTS]
    project.bindings = [Binding(0, i, x, y, user_set=True) for i, (x, y) in enumerate(spots)]
    geometry = animation_from_project(project)
    np.testing.assert_allclose(geometry.handle_targets[0], spots, atol=1e-9)
    # The points' own similarity carries the video's 3 px steps: 4.5 px on the drawing.
    steps = np.diff(geometry.handle_targets, axis=0)
    np.testing.assert_allclose(steps, np.broadcast_to([1.5 * STEP, 0.0], steps.shape),
                               atol=1e-9)
    assert capsys.readouterr().err == ""  # no note about automatic placements not used


def test_app_places_a_stick_figure_inside_its_extent_and_says_so(clip):
    from livesketch.pipeline import transfer_motion
    from livesketch.transfer.sketch_contour import OpenDrawingError

    project = stick_figure_project(clip)
    with pytest.raises(OpenDrawingError):
        transfer_motion(project, project.motions[0], frame_rgb=disc_frame(0))
    mt = transfer_motion(project, project.motions[0], frame_rgb=disc_frame(0),
                         open_drawing=True)
    assert "no closed outline" in mt.sketch_note and "drag" in mt.sketch_note
    lo, hi = np.array([60.0, 30.0]), np.array([140.0, 170.0])  # the ink's extent
    assert np.all(mt.sketch_points >= lo - 1e-6) and np.all(mt.sketch_points <= hi + 1e-6)
    assert len(project.bindings) == len(POINTS)
    assert not any(b.user_set for b in project.bindings)


def test_app_places_a_straight_line_drawing_on_its_ink(clip):
    from livesketch.pipeline import transfer_motion

    # One straight stroke: its points' hull has no area, so the app's rough placement
    # (and the CLI's advice to use it) needs the ink's width to give it one.
    project = model_project(clip)
    project.sketch = Sketch(200, 200, [Stroke(0, np.array([[40.0, 100.0], [160.0, 100.0]]),
                                              width=4.0)])
    mt = transfer_motion(project, project.motions[0], frame_rgb=disc_frame(0),
                         open_drawing=True)
    assert "no closed outline" in mt.sketch_note
    lo, hi = np.array([38.0, 98.0]), np.array([162.0, 102.0])  # the ink's extent
    assert np.all(mt.sketch_points >= lo - 1e-6) and np.all(mt.sketch_points <= hi + 1e-6)
    assert len(project.bindings) == len(POINTS)


def test_a_project_with_every_point_placed_is_exported_with_its_stored_places(clip):
    project = model_project(clip)
    run_pipeline(project, fit=False)  # places every point (automatic bindings)
    b = project.binding(0, 1)
    assert b is not None and not b.user_set
    b.x, b.y = b.x + 3.0, b.y - 2.0  # as the app saved it, say: not what mapping gives
    stored = [(q.point_id, q.x, q.y) for q in project.bindings]
    result = run_pipeline(project, fit=False)
    np.testing.assert_allclose(result.geometry.handle_targets[0, 1], [b.x, b.y], atol=1e-9)
    assert [(q.point_id, q.x, q.y) for q in project.bindings] == stored  # left as stored


def test_a_drawing_that_leaves_only_on_the_right_is_said_to_enlarge_the_canvas(clip):
    result = run_pipeline(model_project(clip))  # the disc swims right: so does the ring
    assert result.geometry.width > 200 and np.all(result.canvas_offset == 0)
    assert any("canvas was enlarged" in n for n in result.notes)


def test_notes_name_the_points_the_user_named():
    from livesketch.pipeline import fold_note, named

    a, b = ControlPoint(0, name="left wing"), ControlPoint(2)
    assert (named(a), named(b)) == ("1 (left wing)", "3")
    n = 4
    still = [[0.0, 0.0]] * n
    crossing = [[20.0, 30.0 - 20.0 * t] for t in range(n)]  # passes between points 1 and 2
    points = [ControlPoint(i, name=nm, track=Track(tr, [True] * n))
              for i, (nm, tr) in enumerate([("head", still), ("", [[40.0, 0.0]] * n),
                                            ("tail", crossing)])]
    note = fold_note(Motion(0, VideoRef("v.mp4", 24.0, 64, 48, n), points))
    assert note.startswith("motion 0: control points 1 (head), 2, 3 (tail) cross over")
