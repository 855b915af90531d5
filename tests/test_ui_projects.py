"""Projects in the window: title, close prompt, autosave and restore, recent files,
drops, remembered layout, playback and the keyboard."""

from __future__ import annotations

import os

from PySide6.QtCore import QMimeData, QPointF, Qt, QUrl
from PySide6.QtGui import QDropEvent
from PySide6.QtTest import QTest
from test_ui_support import click, make_window, new_project, wait_idle, write_clip, write_svg

from livesketch.ui import autosave


def _window_with_clip(qtbot, tmp_path, n_frames=10):
    clip, _ = write_clip(tmp_path / "clip", n_frames=n_frames)
    window, dialogs = make_window(qtbot, tmp_path)
    new_project(qtbot, window, clip)
    return window, dialogs, clip


def _save(qtbot, window, dialogs, path):
    dialogs.answer(file=path)
    window.save_action.trigger()
    wait_idle(qtbot, window)


def test_the_title_shows_unsaved_changes_from_the_undo_stack(qtbot, tmp_path):
    window, dialogs, _ = _window_with_clip(qtbot, tmp_path)
    assert "Untitled" in window.windowTitle()
    assert window.isWindowModified()  # a new project is not saved anywhere yet
    path = tmp_path / "p.livesketch"
    _save(qtbot, window, dialogs, path)
    assert not window.isWindowModified()
    assert "p.livesketch" in window.windowTitle()
    click(window.video_pane, 30.0, 30.0)
    assert window.isWindowModified()
    window.undo_action.trigger()
    assert not window.isWindowModified()  # back at the saved state


def test_closing_asks_about_unsaved_changes(qtbot, tmp_path):
    window, dialogs, _ = _window_with_clip(qtbot, tmp_path)
    click(window.video_pane, 30.0, 30.0)
    dialogs.answer(choice="Cancel")
    assert not window.close()
    assert window.isVisible()
    assert dialogs.shown[-1].title == "Unsaved changes"
    path = tmp_path / "closing.livesketch"
    dialogs.answer(choice="Save", file=path)
    assert window.close()
    assert path.is_file()
    assert not window.autosave_file().exists()


def test_an_unsaved_project_autosaves_and_is_offered_back_after_a_crash(qtbot, tmp_path):
    window, dialogs, _ = _window_with_clip(qtbot, tmp_path)
    click(window.video_pane, 30.0, 30.0)
    click(window.video_pane, 60.0, 40.0)
    window.projects.autosave_now()
    wait_idle(qtbot, window)
    side = window.autosave_file()
    assert side.is_file()
    # A crash leaves the side file of another process behind.
    crashed = side.with_name("untitled-999999.livesketch.autosave")
    os.replace(side, crashed)
    again, dialogs2 = make_window(qtbot, tmp_path / "restart")
    again.autosave_dir = window.autosave_dir
    dialogs2.answer(choice="Restore")
    again.projects.offer_unsaved_restore()
    wait_idle(qtbot, again)
    points = again.document.project.motions[0].points
    assert [(p.keyframes[0].x, p.keyframes[0].y) for p in points] == [
        (p.keyframes[0].x, p.keyframes[0].y) for p in window.document.project.motions[0].points]
    assert again.video is not None
    assert again.isWindowModified() and again.document.path is None
    assert crashed.exists()  # until the restored work is autosaved again (a second crash)
    again.projects.autosave_now()
    # the side file goes in the autosave's done callback, queued to the UI thread
    qtbot.waitUntil(lambda: not crashed.exists(), timeout=30_000)
    assert again.autosave_file().is_file()


def test_a_saved_project_autosaves_beside_itself_and_restores(qtbot, tmp_path):
    window, dialogs, _ = _window_with_clip(qtbot, tmp_path)
    path = tmp_path / "saved.livesketch"
    _save(qtbot, window, dialogs, path)
    click(window.video_pane, 30.0, 30.0)
    window.projects.autosave_now()
    wait_idle(qtbot, window)
    side = autosave.autosave_path(path.resolve(), window.autosave_dir)
    assert side == path.resolve().with_name("saved.livesketch.autosave") and side.is_file()

    other, dialogs2 = make_window(qtbot, tmp_path / "b")
    dialogs2.answer(choice="Open the saved file")
    other.projects.open_project(path)
    wait_idle(qtbot, other)
    assert other.document.project.motions[0].points == []  # as saved
    assert not side.exists()  # the user chose: the side file is gone

    window.projects.autosave_now()
    wait_idle(qtbot, window)
    third, dialogs3 = make_window(qtbot, tmp_path / "c")
    dialogs3.answer(choice="Restore")
    third.projects.open_project(path)
    wait_idle(qtbot, third)
    assert len(third.document.project.motions[0].points) == 1
    assert third.isWindowModified() and third.document.path == path.resolve()


def test_a_clean_close_removes_the_autosave(qtbot, tmp_path):
    window, dialogs, _ = _window_with_clip(qtbot, tmp_path)
    window.projects.autosave_now()
    wait_idle(qtbot, window)
    side = window.autosave_file()
    assert side.is_file()
    dialogs.answer(choice="Don't Save")
    assert window.close()
    assert not side.exists()


def test_recent_files_and_the_layout_are_remembered(qtbot, tmp_path):
    window, dialogs, _ = _window_with_clip(qtbot, tmp_path)
    path = tmp_path / "recent.livesketch"
    _save(qtbot, window, dialogs, path)
    assert window.projects.recent()[0] == str(path.resolve())
    assert [a.text() for a in window.recent_menu.actions()] == ["recent.livesketch"]
    window.maximise_pane(0)
    assert window.splitter.sizes()[1] == 0
    window.save_layout()
    # A new window on the same settings: same recent files, same pane layout.
    from PySide6.QtCore import QSettings

    from livesketch.ui.app import build_main_window

    settings = QSettings(str(tmp_path / "settings.ini"), QSettings.Format.IniFormat)
    again = build_main_window(settings=settings, dialogs=dialogs,
                              autosave_dir=tmp_path / "autosave")
    qtbot.addWidget(again)
    again.show()
    assert again.projects.recent()[0] == str(path.resolve())
    assert again.splitter.sizes()[1] == 0
    assert settings.value("last_project") == str(path.resolve())


def test_dropping_files_opens_imports_or_starts_a_project(qtbot, tmp_path):
    window, dialogs, clip = _window_with_clip(qtbot, tmp_path)
    svg = write_svg(tmp_path / "drop.svg")
    mime = QMimeData()
    mime.setUrls([QUrl.fromLocalFile(str(svg))])
    event = QDropEvent(QPointF(50, 50), Qt.DropAction.CopyAction, mime,
                       Qt.MouseButton.LeftButton, Qt.KeyboardModifier.NoModifier)
    window.dropEvent(event)
    qtbot.waitUntil(lambda: len(window.document.project.sketch.strokes) == 2)
    assert window.undo_stack.undoText() == "Import drop.svg"
    sketch = window.document.project.sketch
    # A dropped video starts a new project that keeps the current drawing.
    clip2, _ = write_clip(tmp_path / "clip2", n_frames=6)
    dialogs.answer(choice="Don't Save")
    window.projects.open_any(clip2)
    wait_idle(qtbot, window)
    assert window.video.n_frames == 6
    assert window.document.project.sketch == sketch
    # A dropped project opens.
    path = tmp_path / "dropped.livesketch"
    _save(qtbot, window, dialogs, path)
    window.projects.new_project(str(clip))
    wait_idle(qtbot, window)
    assert window.video.n_frames == 10
    dialogs.answer(choice="Don't Save")
    window.projects.open_any(path)
    wait_idle(qtbot, window)
    assert window.document.path == path.resolve() and window.video.n_frames == 6
    window.projects.open_any(tmp_path / "notes.txt")
    assert "not a project" in dialogs.errors()[-1].message


def test_keyboard_steps_plays_and_jumps(qtbot, tmp_path):
    window, dialogs, _ = _window_with_clip(qtbot, tmp_path, n_frames=12)
    window.activateWindow()
    window.video_pane.setFocus()
    cursor = window.cursor
    QTest.keyClick(window, Qt.Key.Key_Right)
    QTest.keyClick(window, Qt.Key.Key_Right)
    assert cursor.frame == 2
    QTest.keyClick(window, Qt.Key.Key_Left)
    assert cursor.frame == 1
    QTest.keyClick(window, Qt.Key.Key_End)
    assert cursor.frame == 11
    QTest.keyClick(window, Qt.Key.Key_Home)
    assert cursor.frame == 0
    assert window.timeline.label.text().startswith("Frame 1 / 12")
    QTest.keyClick(window, Qt.Key.Key_Space)
    assert window.playback.playing
    qtbot.waitUntil(lambda: cursor.frame >= 3, timeout=3000)
    QTest.keyClick(window, Qt.Key.Key_Space)
    assert not window.playback.playing
    # Without loop, playback stops on the last frame.
    window.timeline.loop_box.setChecked(False)
    window.timeline.speed_box.setCurrentIndex(window.timeline.speed_box.count() - 1)
    assert window.playback.speed == 2.0
    cursor.set(8)
    window.playback.play()
    qtbot.waitUntil(lambda: not window.playback.playing, timeout=3000)
    assert cursor.frame == 11


def test_the_autosave_timer_writes_the_side_file(qtbot, tmp_path):
    window, dialogs, _ = _window_with_clip(qtbot, tmp_path)
    side = window.autosave_file()
    assert window.autosave_timer.interval() == 60_000  # once a minute
    window.autosave_timer.setInterval(30)
    qtbot.waitUntil(side.is_file, timeout=10_000)
    window.autosave_timer.stop()
    wait_idle(qtbot, window)
    restored, owner = autosave.read_autosave(side)
    assert owner is None and restored.motions[0].video.frames == 10


def test_ctrl_s_saves_and_an_unexpected_error_becomes_a_dialog(qtbot, tmp_path):
    import weakref

    from livesketch.ui.main_window import excepthook

    window, dialogs, _ = _window_with_clip(qtbot, tmp_path)
    path = tmp_path / "keys.livesketch"
    dialogs.answer(file=path)
    window.activateWindow()
    QTest.keyClick(window, Qt.Key.Key_S, Qt.KeyboardModifier.ControlModifier)
    wait_idle(qtbot, window)
    assert path.is_file() and not window.isWindowModified()
    hook = excepthook(weakref.ref(window))
    try:
        raise ZeroDivisionError("division by zero")
    except ZeroDivisionError as exc:
        hook(type(exc), exc, exc.__traceback__)
    error = dialogs.errors()[-1]
    assert error.title == "Something went wrong"
    assert "ZeroDivisionError" in error.message and "Traceback" not in error.message


def test_a_side_file_of_a_running_app_is_not_a_crash(tmp_path):
    folder = tmp_path / "autosave"
    folder.mkdir()
    live = autosave.autosave_path(None, folder, autosave.new_key())  # a running window's
    dead = folder / "untitled-999999.livesketch.autosave"
    live.write_text("{}", "utf-8")
    dead.write_text("{}", "utf-8")
    autosave.hold(live)
    try:
        assert autosave.leftover_unsaved(folder) == [dead]
    finally:
        autosave.release(live)
    assert sorted(autosave.leftover_unsaved(folder)) == sorted([dead, live])
