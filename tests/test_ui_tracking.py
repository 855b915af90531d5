"""Tracking from the window: cancel keeps what finished, stale results are dropped, a
crashed tracking process is reported and replaced."""

from __future__ import annotations

import numpy as np
from test_ui_support import click, make_window, new_project, wait_idle, write_clip

from livesketch.core.model import Track
from livesketch.ui.tracking_runner import RESOLVE
from livesketch.ui.workflow import keyframe_snapshot


def _window(qtbot, tmp_path, n_frames=24):
    clip, shift = write_clip(tmp_path / "clip", n_frames=n_frames)
    window, dialogs = make_window(qtbot, tmp_path)
    new_project(qtbot, window, clip)
    for x, y in ((30.0, 25.0), (80.0, 30.0), (45.0, 60.0)):
        click(window.video_pane, x, y)
    return window, dialogs


def test_cancel_keeps_the_tracks_that_finished_as_one_step(qtbot, tmp_path):
    window, dialogs = _window(qtbot, tmp_path)
    delivered: set[int] = set()

    def arrived(kind, job_id, tracks, keyframes) -> None:
        delivered.update(tracks)
        window.cancel_button.click()  # the user presses Cancel after the first track

    window.runner.tracks_ready.connect(arrived)
    steps = window.undo_stack.count()
    window.track_all_action.trigger()
    assert window.progress.isVisible() and window.cancel_button.isVisible()
    wait_idle(qtbot, window)
    points = window.document.project.motions[0].points
    tracked = {p.id for p in points if p.track is not None}
    assert delivered and tracked == delivered  # shown as they arrived, and kept
    assert window.undo_stack.count() == steps + 1
    assert window.progress.isHidden() and window.track_all_action.isEnabled()
    window.undo_action.trigger()
    assert all(p.track is None for p in points)
    assert dialogs.errors() == []


def test_escape_cancels_a_running_track(qtbot, tmp_path):
    window, dialogs = _window(qtbot, tmp_path)
    finished = []
    window.runner.job_finished.connect(lambda kind, job, status, message:
                                       finished.append(status))
    window.track_all_action.trigger()
    window.escape()
    wait_idle(qtbot, window)
    assert window.workflow.track_job is None and dialogs.errors() == []
    assert finished == ["cancelled"]  # stopped by Escape, not run to the end


def test_a_result_for_keyframes_that_changed_meanwhile_is_dropped(qtbot, tmp_path):
    window, _ = _window(qtbot, tmp_path)
    motion = window.document.project.motions[0]
    point = motion.points[0]
    old = keyframe_snapshot(motion)
    stale = {pid: dict(keys) for pid, keys in old.items()}
    stale[point.id][5] = (10.0, 10.0)  # a keyframe the model no longer has (undone)
    window.workflow.resolve_jobs[999] = point.id
    n = window.video.n_frames
    window.workflow._tracks_ready(RESOLVE, 999, {point.id: Track(np.zeros((n, 2)),
                                                                 np.ones(n, bool))}, stale)
    assert point.track is None
    window.workflow._tracks_ready(RESOLVE, 999, {point.id: Track(np.zeros((n, 2)),
                                                                 np.ones(n, bool))}, old)
    assert point.track is not None  # the same result for the current keyframes applies


def test_a_crashed_tracking_process_is_reported_and_replaced(qtbot, tmp_path):
    window, dialogs = _window(qtbot, tmp_path, n_frames=40)
    window.track_all_action.trigger()
    qtbot.waitUntil(lambda: window.runner._helper is not None, timeout=20_000)
    window.runner._helper.process.kill()
    wait_idle(qtbot, window)
    # Killed while it was still starting (importing takes a second): the user is told.
    errors = dialogs.errors()
    points = window.document.project.motions[0].points
    assert len(errors) == 1 and errors[0].title == "Tracking failed"
    assert "tracking process stopped" in errors[0].message
    assert all(p.track is None for p in points)
    window.track_all_action.trigger()
    wait_idle(qtbot, window)
    assert all(p.track is not None for p in points)
    assert len(dialogs.errors()) == len(errors)


def test_track_selected_point_tracks_only_that_point(qtbot, tmp_path):
    window, dialogs = _window(qtbot, tmp_path, n_frames=12)
    points = window.document.project.motions[0].points
    window.video_pane.select(points[1].id)
    window.track_one_action.trigger()
    wait_idle(qtbot, window)
    assert [p.track is not None for p in points] == [False, True, False]
    assert window.undo_stack.undoText() == f"Track point {points[1].id + 1}"
