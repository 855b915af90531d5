"""Tracks made before a drag's re-solve carry the drag's one-frame jump: the user is
told so where it matters, when the project opens without its video and before an
export is written; with every track current, nothing is said."""

from __future__ import annotations

import shutil

from test_pipeline_stale_tracks import save_stale_project, write_clip
from test_ui_export import _dialog, mapped  # noqa: F401  (the fixture)
from test_ui_support import make_window, wait_idle

from livesketch.core.commands import SetKeyframe
from livesketch.core.project_file import load_project
from livesketch.ui.workflow import stale_warning

SAID = ("Point 1 has not been re-tracked since its keyframes changed: the animation can "
        "jump there. ")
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
    assert window.statusBar().currentMessage() == SAID + LOCATE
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


def test_the_export_dialog_says_a_drag_is_not_re_tracked_and_follows_the_project(
        qtbot, mapped):  # noqa: F811
    dialog = _dialog(qtbot, mapped)
    assert "re-tracked" not in dialog.message.text()
    motion = mapped.document.project.motions[0]
    point = motion.points[0]
    x, y = point.track.positions[5]
    # A drag whose re-solve was not asked for: the dialog, left open, computes the
    # animation again and says what it would carry.
    mapped.undo.push(SetKeyframe(point.id, 5, float(x) + 4.0, float(y),
                                 motion_id=motion.id))
    qtbot.waitUntil(lambda: "re-tracked" in dialog.message.text(), timeout=60_000)
    assert dialog.message.text().endswith(SAID + "Track All Points re-tracks it.")
    assert dialog.geometry_ is not None and dialog.export_button.isEnabled()
    mapped.undo_stack.undo()  # the drag taken back: nothing stale any more
    qtbot.waitUntil(lambda: "re-tracked" not in dialog.message.text(), timeout=60_000)


def test_what_is_said_of_stale_tracks(tmp_path):
    project = load_project(save_stale_project(write_clip(tmp_path / "clip"),
                                              tmp_path / "p.livesketch", both=True))
    both = ("Points 1, 2 have not been re-tracked since their keyframes changed: the "
            "animation can jump there. ")
    assert stale_warning(project, False) == both + (
        "Locate the video (File ▸ Locate Video…) to re-track them.")
    assert stale_warning(project, True) == both + "Track All Points re-tracks them."
    assert stale_warning(project, True, {0}) == both + "Track All Points re-tracks them."
    assert stale_warning(project, True, {0, 1}) == both + (
        "They are being re-tracked; the animation is computed again when that is done.")
    for point in project.motions[0].points:
        point.track.solved_for = point.keyframe_xy()  # re-tracked
    assert stale_warning(project, True) == ""


def test_the_export_dialog_does_not_compute_again_for_a_rename(qtbot, mapped):  # noqa: F811
    from livesketch.core.commands import RenamePoint
    from livesketch.ui.export_dialog import PREPARE_AGAIN_MS

    dialog = _dialog(qtbot, mapped)
    qtbot.waitUntil(dialog.export_button.isEnabled, timeout=60_000)
    motion = mapped.document.project.motions[0]
    point = motion.points[0]
    generation = dialog._generation
    mapped.undo.push(RenamePoint(point.id, "left paw", motion_id=motion.id))
    mapped.undo_stack.undo()
    mapped.undo_stack.redo()
    qtbot.wait(3 * PREPARE_AGAIN_MS)
    assert dialog._generation == generation and dialog.export_button.isEnabled()
    x, y = point.track.positions[5]
    mapped.undo.push(SetKeyframe(point.id, 5, float(x) + 4.0, float(y), motion_id=motion.id))
    qtbot.waitUntil(lambda: dialog._generation > generation, timeout=5_000)
    qtbot.waitUntil(dialog.export_button.isEnabled, timeout=60_000)  # computed again
