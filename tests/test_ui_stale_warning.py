"""Tracks made before a drag's re-solve carry the drag's one-frame jump: the user is
told so where it matters, when the project opens without its video and before an
export is written; with every track current, nothing is said."""

from __future__ import annotations

import shutil

from test_pipeline_stale_tracks import save_stale_project, write_clip
from test_ui_export import _dialog, mapped  # noqa: F401  (the fixture)
from test_ui_support import make_window, wait_idle

from livesketch.core.commands import SetKeyframe

LOCATE = "Locate the video (File ▸ Locate Video…) to re-track it."


def test_opening_without_the_video_says_which_track_jumps(qtbot, tmp_path):
    path = save_stale_project(write_clip(tmp_path / "clip"), tmp_path / "p.livesketch")
    shutil.rmtree(tmp_path / "clip")
    window, dialogs = make_window(qtbot, tmp_path / "app")
    dialogs.answer(choice="Open without the video")
    window.projects.open_project(path)
    wait_idle(qtbot, window)
    assert dialogs.errors() == []
    assert window.video is None
    assert window.statusBar().currentMessage() == (
        "Point 1 has not been re-tracked since its drag: the animation jumps where the "
        "drag was. " + LOCATE)
    head = window.document.project.motions[0].points[0]
    assert head.track.solved_for == {}  # kept as saved: nothing was lost or re-made


def test_opening_a_current_project_without_its_video_says_only_that(qtbot, tmp_path):
    path = save_stale_project(write_clip(tmp_path / "clip"), tmp_path / "p.livesketch")
    window, dialogs = make_window(qtbot, tmp_path / "app")
    window.projects.open_project(path)
    wait_idle(qtbot, window)  # re-tracked: current now
    window.projects.save()
    wait_idle(qtbot, window)
    shutil.rmtree(tmp_path / "clip")
    again, dialogs = make_window(qtbot, tmp_path / "app2")
    dialogs.answer(choice="Open without the video")
    again.projects.open_project(path)
    wait_idle(qtbot, again)
    assert again.statusBar().currentMessage() == (
        "The video is missing: File ▸ Locate Video… when you find it.")


def test_the_export_dialog_says_a_drag_is_not_re_tracked_yet(qtbot, mapped):  # noqa: F811
    assert "re-tracked" not in _dialog(qtbot, mapped).message.text()
    motion = mapped.document.project.motions[0]
    point = motion.points[0]
    x, y = point.track.positions[5]
    mapped.undo.push(SetKeyframe(point.id, 5, float(x) + 4.0, float(y),
                                 motion_id=motion.id))  # a drag whose re-solve is to come
    text = _dialog(qtbot, mapped).message.text()
    assert text.endswith("Point 1 has not been re-tracked since its drag: the animation "
                         "jumps where the drag was. It is re-tracked in a moment (or use "
                         "Track All Points).")
