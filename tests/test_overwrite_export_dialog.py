"""The export dialog asks before it replaces a file or a folder's frames, and never writes
over the project's video."""

from __future__ import annotations

import pytest
from test_ui_export import _choose, _dialog, _run
from test_ui_sketch_support import example_window, map_points
from test_ui_sketch_tools import _fake_tracks


@pytest.fixture
def mapped(qtbot, tmp_path):
    window, dialogs = example_window(qtbot, tmp_path, track=False)
    _fake_tracks(window)
    map_points(qtbot, window)
    return window, dialogs


def _questions(dialogs):
    return [s for s in dialogs.shown if s.kind == "choose"]


def test_an_existing_file_is_asked_about_and_kept_on_cancel(qtbot, mapped, tmp_path):
    window, dialogs = mapped
    out = tmp_path / "anim.gif"
    out.write_bytes(b"mine")
    dialog = _dialog(qtbot, window)
    _choose(dialog, ".gif")
    dialog.width_spin.setValue(60)
    dialog.path_edit.setText(str(out))
    dialog.export_button.click()  # no scripted answer: the question's Cancel
    assert [q.message for q in _questions(dialogs)] == [f"{out} exists. Replace it?"]
    assert not dialog.task_running() and out.read_bytes() == b"mine"
    assert dialog.message.text() == f"Not exported: {out} was kept."
    dialogs.answer(choice="Replace")
    _run(qtbot, dialog, out)
    assert dialog.written == out and out.read_bytes()[:6] == b"GIF89a"


def test_a_path_the_save_dialog_confirmed_is_not_asked_again(qtbot, mapped, tmp_path):
    window, dialogs = mapped
    out = tmp_path / "anim.gif"
    out.write_bytes(b"mine")
    dialog = _dialog(qtbot, window)
    _choose(dialog, ".gif")
    dialog.width_spin.setValue(60)
    dialogs.answer(file=out)
    dialog.browse()
    dialog.export_button.click()
    qtbot.waitUntil(lambda: dialog.written is not None or bool(dialog.error_message),
                    timeout=120_000)
    assert _questions(dialogs) == [] and out.read_bytes()[:6] == b"GIF89a"


def test_frames_already_in_the_folder_are_asked_about_and_stale_ones_removed(qtbot, mapped,
                                                                            tmp_path):
    window, dialogs = mapped
    folder = tmp_path / "frames"
    folder.mkdir()
    dialog = _dialog(qtbot, window)
    n_new = dialog.geometry_.n_frames
    for k in range(n_new + 5):  # an older, longer export
        (folder / f"frame_{k:04d}.png").write_bytes(b"old")
    (folder / "notes.txt").write_text("mine")
    _choose(dialog, ".png")
    dialog.width_spin.setValue(40)
    dialogs.answer(choice="Replace")
    _run(qtbot, dialog, f"{folder}/")
    assert dialog.written is not None, dialog.error_message
    assert _questions(dialogs)[0].message.startswith(
        f"{folder}/ holds {n_new + 5} frame files (frame_0000.png, …). Replace them?")
    frames = sorted(p.name for p in folder.glob("frame_*.png"))
    assert frames == [f"frame_{k:04d}.png" for k in range(n_new)]
    assert all(p.read_bytes()[:4] == b"\x89PNG" for p in folder.glob("frame_*.png"))
    assert (folder / "notes.txt").read_text() == "mine"


def test_the_projects_video_is_never_written_over(qtbot, mapped, tmp_path):
    import shutil

    window, dialogs = mapped
    # a copy stands in for the video: a failure must not write over the bundled example
    ref = window.document.project.motions[0].video
    video = tmp_path / "video.mp4"
    shutil.copyfile(ref.path, video)
    ref.path = str(video)
    before = video.read_bytes()
    dialog = _dialog(qtbot, window)
    _choose(dialog, ".mp4")  # the path typed in is what would be written
    dialogs.answer(choice="Replace")
    dialog.path_edit.setText(str(video))
    dialog.export_button.click()
    assert "is the project's video" in dialog.message.text()
    assert not dialog.task_running()
    assert video.read_bytes() == before
