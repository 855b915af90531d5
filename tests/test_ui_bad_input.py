"""Bad input through the window: a clear dialog in plain words, the project untouched."""

from __future__ import annotations

import json
import shutil

import pytest
from test_ui_support import click, make_window, new_project, wait_idle, write_clip, write_svg

from livesketch.core.project_file import project_to_dict


@pytest.fixture
def window_with_work(qtbot, tmp_path):
    """A window with a saved project holding one point, then one unsaved edit."""
    clip, _ = write_clip(tmp_path / "clip", n_frames=8)
    window, dialogs = make_window(qtbot, tmp_path)
    new_project(qtbot, window, clip, write_svg(tmp_path / "drawing.svg"))
    click(window.video_pane, 40.0, 30.0)
    path = tmp_path / "work.livesketch"
    dialogs.answer(file=path)
    window.save_action.trigger()
    wait_idle(qtbot, window)
    click(window.video_pane, 70.0, 50.0)  # unsaved work that must survive every failure
    assert window.isWindowModified()
    return window, dialogs


def _state(window):
    return (window.document, json.dumps(project_to_dict(window.document.project)),
            window.undo_stack.count(), window.isWindowModified(), window.video)


def _one_plain_error(dialogs, title_part: str, *words: str) -> str:
    errors = dialogs.errors()
    assert len(errors) == 1, errors
    assert title_part in errors[0].title
    message = errors[0].message
    assert "Traceback" not in message and "File \"" not in message
    for w in words:
        assert w in message, message
    return message


@pytest.mark.parametrize(("name", "content", "how"), [
    ("broken.mp4", b"\x00\x00\x00\x18ftypmp42" + bytes(range(256)) * 40, "new project"),
    ("empty.mov", b"", "dropped"),
])
def test_a_corrupt_video_is_refused_and_the_project_kept(qtbot, tmp_path, window_with_work,
                                                          name, content, how):
    window, dialogs = window_with_work
    bad = tmp_path / name
    bad.write_bytes(content)
    before = _state(window)
    dialogs.answer(choice="Don't Save")
    if how == "new project":
        window.projects.new_project(str(bad))
    else:
        window.projects.open_any(bad)
    wait_idle(qtbot, window)
    _one_plain_error(dialogs, "video", name)
    assert _state(window) == before


def test_an_invalid_svg_is_refused_and_the_sketch_kept(qtbot, tmp_path, window_with_work):
    window, dialogs = window_with_work
    bad = tmp_path / "broken.svg"
    bad.write_text("<svg xmlns='http://www.w3.org/2000/svg'><path d='M 0 0 L", "utf-8")
    before = _state(window)
    window.projects.import_sketch(str(bad))
    wait_idle(qtbot, window)  # the import runs in the background
    _one_plain_error(dialogs, "sketch", "broken.svg")
    assert _state(window) == before


def test_a_project_of_a_newer_version_is_refused(qtbot, tmp_path, window_with_work):
    window, dialogs = window_with_work
    data = json.loads((tmp_path / "work.livesketch").read_text("utf-8"))
    data["version"] = 99
    newer = tmp_path / "newer.livesketch"
    newer.write_text(json.dumps(data), "utf-8")
    before = _state(window)
    dialogs.answer(choice="Don't Save")
    window.projects.open_project(newer)
    message = _one_plain_error(dialogs, "project", "newer")
    assert "99" in message
    assert _state(window) == before


def test_a_broken_project_file_is_refused(qtbot, tmp_path, window_with_work):
    window, dialogs = window_with_work
    broken = tmp_path / "broken.livesketch"
    broken.write_text('{"format": "livesketch.project", "version": 1, "sketch": ', "utf-8")
    before = _state(window)
    dialogs.answer(choice="Don't Save")
    window.projects.open_project(broken)
    _one_plain_error(dialogs, "project", "broken.livesketch", "line")
    assert _state(window) == before


def test_a_moved_video_can_be_located(qtbot, tmp_path, window_with_work):
    window, dialogs = window_with_work
    window.undo_stack.setClean()
    moved = tmp_path / "moved" / "clip"
    moved.parent.mkdir()
    shutil.move(str(tmp_path / "clip"), moved)
    other, _ = make_window(qtbot, tmp_path / "other")
    other.dialogs.answer(choice="Locate…", file=moved)
    other.projects.open_project(tmp_path / "work.livesketch")
    wait_idle(qtbot, other)
    assert other.dialogs.errors() == []
    asked = [s for s in other.dialogs.shown if s.kind == "choose"]
    assert asked[0].title == "Video not found" and "clip" in asked[0].message
    assert other.video is not None and other.video.n_frames == 8
    assert other.document.project.motions[0].video.path == str(moved.resolve())
    assert other.isWindowModified()  # the new place is an edit to save
    assert other.undo_stack.undoText() == "Locate video"
    assert len(other.document.project.motions[0].points) == 1


def test_locating_the_wrong_video_is_refused(qtbot, tmp_path, window_with_work):
    window, dialogs = window_with_work
    window.undo_stack.setClean()
    shutil.move(str(tmp_path / "clip"), tmp_path / "gone")
    wrong, _ = write_clip(tmp_path / "wrong", n_frames=5)
    before = _state(window)
    dialogs.answer(choice="Locate…", file=wrong).answer(choice="Cancel")
    window.projects.open_project(tmp_path / "work.livesketch")
    wait_idle(qtbot, window)
    asked = dialogs.shown[-1]
    assert asked.title == "Wrong video" and "5 frames instead of 8" in asked.message
    assert "Traceback" not in asked.message
    assert _state(window) == before
    # Or the project opens without a video, its points kept.
    dialogs.answer(choice="Locate…", file=wrong).answer(choice="Open without the video")
    window.projects.open_project(tmp_path / "work.livesketch", ask_to_save=False)
    wait_idle(qtbot, window)
    assert window.video is None and window.document.path == (tmp_path / "work.livesketch")
    assert len(window.document.project.motions[0].points) == 1


def test_cancelling_the_locate_question_keeps_the_current_project(qtbot, tmp_path,
                                                                  window_with_work):
    window, dialogs = window_with_work
    window.undo_stack.setClean()
    shutil.move(str(tmp_path / "clip"), tmp_path / "gone")
    before = _state(window)
    dialogs.answer(choice="Cancel")
    window.projects.open_project(tmp_path / "work.livesketch")
    wait_idle(qtbot, window)
    assert dialogs.errors() == []
    assert _state(window) == before


def test_a_project_opens_without_its_missing_video_when_asked(qtbot, tmp_path,
                                                              window_with_work):
    window, dialogs = window_with_work
    window.undo_stack.setClean()
    shutil.move(str(tmp_path / "clip"), tmp_path / "gone")
    dialogs.answer(choice="Open without the video")
    window.projects.open_project(tmp_path / "work.livesketch")
    wait_idle(qtbot, window)
    assert window.video is None
    assert len(window.document.project.motions[0].points) == 1
    assert not window.track_all_action.isEnabled()


def test_saving_into_a_missing_folder_says_so_and_keeps_the_work(qtbot, tmp_path,
                                                                 window_with_work):
    window, dialogs = window_with_work
    target = tmp_path / "no such folder" / "x.livesketch"
    before = _state(window)
    dialogs.answer(file=target)
    window.save_as_action.trigger()
    wait_idle(qtbot, window)
    _one_plain_error(dialogs, "save", "no such folder")
    assert not target.exists()
    assert _state(window) == before
