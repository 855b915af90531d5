"""A whole session through the window, as a user would do it, asserting the model at
each step: open, add four points, track, drag a point on a later frame, undo, redo,
save, reopen."""

from __future__ import annotations

import numpy as np
import pytest
from test_ui_support import (
    click,
    drag,
    keyframes_of,
    make_window,
    new_project,
    wait_idle,
    write_clip,
    write_svg,
)

from livesketch.core.project_file import load_project
from livesketch.ui.workflow import keyframe_snapshot

CLICKS = [(30.0, 25.0), (80.0, 30.0), (45.0, 60.0), (90.0, 70.0)]


def _tracks(window) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    motion = window.document.project.motions[0]
    return {p.id: (p.track.positions.copy(), p.track.visible.copy())
            for p in motion.points if p.track is not None}


def _session(qtbot, window, dialogs, tmp_path, clicks, shift=None):
    pane = window.video_pane
    motion = window.document.project.motions[0]
    before = {p.id for p in motion.points}
    n = window.video.n_frames
    steps0 = window.undo_stack.count()

    # -- add four points on frame 0: one click each, one undo step each
    placed = []
    for x, y in clicks:
        click(pane, x, y)
        placed.append(pane.to_scene(pane.to_widget(x, y).toPoint()))
    new_ids = [p.id for p in motion.points if p.id not in before]
    assert len(new_ids) == 4
    assert window.undo_stack.count() == steps0 + 4
    for pid, (x, y) in zip(new_ids, placed, strict=True):
        (key,) = motion.point(pid).keyframes.values()
        assert key.frame == 0
        assert key.x == pytest.approx(x, abs=1e-6) and key.y == pytest.approx(y, abs=1e-6)
        assert motion.point(pid).track is None
    assert window.isWindowModified()

    # -- track all points in the background: one undo step
    window.track_all_action.trigger()
    assert window.workflow.track_job is not None
    assert not window.undo_action.isEnabled()  # no undo while a run uses the keyframes
    wait_idle(qtbot, window, timeout=120_000)
    assert window.undo_stack.count() == steps0 + 5
    assert window.undo_stack.undoText().startswith("Track")
    tracked = _tracks(window)
    assert set(tracked) == {p.id for p in motion.points}
    for pid in new_ids:
        positions, visible = tracked[pid]
        assert positions.shape == (n, 2) and visible.shape == (n,)
        assert positions[0] == pytest.approx(placed[new_ids.index(pid)], abs=1e-6)
        if shift is not None:  # the clip moves from frame 0 on: so must every track
            assert np.linalg.norm(positions[1] - positions[0]) > 0.5
    # What the window shows is exactly what the tracker computes for these keyframes.
    direct = _track_directly(window.video.path, keyframe_snapshot(motion))
    for pid, (positions, visible) in tracked.items():
        assert np.array_equal(positions, direct[pid].positions)
        assert np.array_equal(visible, direct[pid].visible)

    # -- drag a point on a later frame: a keyframe there, re-solved, still one step
    frame = n - 4
    window.cursor.set(frame)
    pid = new_ids[0]
    x0, y0 = tracked[pid][0][frame]
    target = (x0 + 4.0, y0 - 3.0)
    drag(pane, (x0, y0), target)
    wait_idle(qtbot, window)
    point = motion.point(pid)
    assert set(point.keyframes) == {0, frame}
    kx, ky = point.keyframes[frame].x, point.keyframes[frame].y
    assert kx == pytest.approx(target[0], abs=1.0) and ky == pytest.approx(target[1], abs=1.0)
    assert point.track.positions[frame] == pytest.approx((kx, ky), abs=1e-9)
    assert window.undo_stack.count() == steps0 + 6
    assert window.undo_stack.undoText() == f"Move point {pid + 1}"
    resolved = _tracks(window)
    assert not np.array_equal(resolved[pid][0], tracked[pid][0])
    for other in new_ids[1:]:  # an edit of one point leaves the other tracks alone
        assert np.allclose(resolved[other][0], tracked[other][0], atol=1e-6)
    moved_keys = keyframes_of(window)

    # -- undo takes back the keyframe and the re-solved track together
    window.undo_action.trigger()
    assert set(point.keyframes) == {0}
    undone = _tracks(window)
    for p in tracked:
        assert np.array_equal(undone[p][0], tracked[p][0])
        assert np.array_equal(undone[p][1], tracked[p][1])

    # -- redo brings both back exactly
    window.redo_action.trigger()
    assert keyframes_of(window) == moved_keys
    redone = _tracks(window)
    for p in resolved:
        assert np.array_equal(redone[p][0], resolved[p][0])

    # -- save: the title loses its unsaved mark
    path = tmp_path / "session.livesketch"
    dialogs.answer(file=path)
    window.save_action.trigger()
    wait_idle(qtbot, window)
    assert path.is_file()
    assert not window.isWindowModified()
    assert window.document.path == path.resolve()

    # -- reopen in a fresh window: the same model
    window2, _ = make_window(qtbot, tmp_path / "second")
    window2.projects.open_project(path)
    wait_idle(qtbot, window2)
    assert window2.video is not None
    assert _keys_close(keyframes_of(window2), moved_keys)
    reopened = _tracks(window2)
    assert set(reopened) == set(redone)
    for p in redone:
        assert np.abs(reopened[p][0] - redone[p][0]).max() <= 1e-4  # saved to 4 decimals
        assert np.array_equal(reopened[p][1], redone[p][1])
    assert not window2.isWindowModified()
    assert load_project(path).motions[0].points[0].name == motion.points[0].name

    # -- a drag after reopening: the tracker, new to these points, is sent the tracks the
    # user sees, and keeps those of the points the drag does not reach
    sent = []
    submit = window2.runner.submit
    window2.runner.submit = lambda *a: (sent.append(a), submit(*a))[1]
    pid = next(iter(reopened))
    frame = n - 3
    x, y = reopened[pid][0][frame]
    window2.workflow.move_point(pid, frame, float(x) + 1.0, float(y))
    wait_idle(qtbot, window2)
    (_, _, asked, shown, _), = sent
    # Not the dragged one: its track, patched at the drag, was made for other keyframes.
    assert asked == [pid] and set(shown) == set(reopened) - {pid}
    for p in shown:
        assert np.array_equal(shown[p][0], reopened[p][0])
    after = _tracks(window2)
    assert np.allclose(after[pid][0][frame], (float(x) + 1.0, float(y)))
    for p in reopened:
        if p != pid:
            assert np.array_equal(after[p][0], reopened[p][0])


def _track_directly(video_path, keyframes):
    """The tracker run on its own (no app) on the same video and keyframes."""
    from livesketch.io.video import open_video
    from livesketch.ui.tracking_jobs import SessionMirror, run_job

    found = {}
    with open_video(video_path) as video:
        run_job(SessionMirror(video), keyframes, sorted(keyframes), lambda d, t: None,
                found.update, lambda: False)
    return found


def _keys_close(a, b) -> bool:
    if a.keys() != b.keys():
        return False
    return all(a[p].keys() == b[p].keys() and all(
        np.allclose(a[p][f], b[p][f]) for f in a[p]) for p in a)


def test_whole_session_on_a_synthetic_clip(qtbot, tmp_path):
    clip, shift = write_clip(tmp_path / "clip")
    svg = write_svg(tmp_path / "drawing.svg")
    window, dialogs = make_window(qtbot, tmp_path)
    new_project(qtbot, window, clip, svg)
    assert len(window.document.project.sketch.strokes) == 2
    _session(qtbot, window, dialogs, tmp_path, CLICKS, shift)


def test_whole_session_on_the_bundled_example(qtbot, tmp_path):
    from livesketch.core.errors import LiveSketchError
    from livesketch.ui.app import example_document

    try:
        document, video = example_document()
    except LiveSketchError as exc:
        pytest.skip(f"the bundled example is not available: {exc}")
    window, dialogs = make_window(qtbot, tmp_path, document, video)
    example_points = len(document.project.motions[0].points)
    assert example_points > 0
    assert all(set(p.keyframes) == {0} for p in document.project.motions[0].points)
    # On the fish's body, clear of the example's own points (a click there selects).
    clicks = [(245.0, 110.0), (155.0, 135.0), (250.0, 170.0), (235.0, 140.0)]
    assert video.width == 480 and video.height == 320
    _session(qtbot, window, dialogs, tmp_path, clicks)
