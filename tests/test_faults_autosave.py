"""Crash recovery: restored work survives a second crash, and a crashed run's autosave is
found even when every run has the same process id (Flatpak, containers)."""

from __future__ import annotations

import os
import shutil

from test_ui_support import click, make_window, new_project, wait_idle, write_clip

from livesketch.ui import autosave


def _clicks(window):
    return [(p.keyframes[0].x, p.keyframes[0].y) for p in window.document.project.motions[0].points]


def _unsaved_work(qtbot, tmp_path, name="a"):
    clip, _ = write_clip(tmp_path / f"clip-{name}", n_frames=6)
    window, dialogs = make_window(qtbot, tmp_path / name)
    new_project(qtbot, window, clip)
    click(window.video_pane, 30.0, 30.0)
    click(window.video_pane, 60.0, 40.0)
    window.projects.autosave_now()
    wait_idle(qtbot, window)
    return window, dialogs


def _crash(window):
    """What kill -9 does to a window's files: its lock goes, its side file stays, and it
    never runs its clean close (the test's own close then touches another folder)."""
    side = window.autosave_file()
    autosave.release(side)
    if window.projects.restored_side is not None:
        autosave.release(window.projects.restored_side)
        window.projects.restored_side = None
    window.autosave_dir = window.autosave_dir.parent / "after-the-crash"
    return side


def test_a_restored_unsaved_project_survives_a_second_crash(qtbot, tmp_path):
    first, _ = _unsaved_work(qtbot, tmp_path)
    folder = first.autosave_dir
    work = _clicks(first)
    crashed = _crash(first)

    second, dialogs2 = make_window(qtbot, tmp_path / "second")
    second.autosave_dir = folder
    dialogs2.answer(choice="Restore")
    assert second.projects.offer_unsaved_restore()
    wait_idle(qtbot, second)
    assert _clicks(second) == work
    assert crashed.is_file()  # kept until the restored work is autosaved or saved
    assert autosave.leftover_unsaved(folder) == []  # held by the window that restored it

    _crash(second)  # a second crash before the next autosave
    third, dialogs3 = make_window(qtbot, tmp_path / "third")
    third.autosave_dir = folder
    dialogs3.answer(choice="Restore")
    assert third.projects.offer_unsaved_restore()
    wait_idle(qtbot, third)
    assert _clicks(third) == work

    third.projects.autosave_now()  # the restored work is in the new side file now
    # the old side file goes in the autosave's done callback, queued to the UI thread
    qtbot.waitUntil(lambda: not crashed.exists(), timeout=30_000)
    restored, _ = autosave.read_autosave(third.autosave_file())
    assert [(p.keyframes[0].x, p.keyframes[0].y) for p in restored.motions[0].points] == work


def test_a_restored_saved_project_keeps_its_autosave_until_saved(qtbot, tmp_path):
    first, dialogs = _unsaved_work(qtbot, tmp_path)
    path = (tmp_path / "saved.livesketch").resolve()
    dialogs.answer(file=path)
    first.save_action.trigger()
    wait_idle(qtbot, first)
    click(first.video_pane, 80.0, 20.0)
    first.projects.autosave_now()
    wait_idle(qtbot, first)
    side = autosave.autosave_path(path, first.autosave_dir)
    saved_copy = side.read_bytes()
    first.autosave_dir = tmp_path / "elsewhere"
    first.undo_stack.setClean()

    second, dialogs2 = make_window(qtbot, tmp_path / "second")
    dialogs2.answer(choice="Restore")
    second.projects.open_project(path)
    wait_idle(qtbot, second)
    assert len(second.document.project.motions[0].points) == 3
    assert side.read_bytes() == saved_copy  # a second crash now still finds it

    dialogs2.answer(file=path)
    second.save_action.trigger()
    qtbot.waitUntil(lambda: not side.exists(), timeout=30_000)


def test_same_pid_runs_offer_each_others_autosave_and_quit_deletes_only_its_own(
        qtbot, tmp_path, monkeypatch):
    monkeypatch.setattr(os, "getpid", lambda: 2)  # a PID namespace: every run is pid 2
    first, _ = _unsaved_work(qtbot, tmp_path)
    folder = first.autosave_dir
    crashed = _crash(first)

    second, dialogs2 = make_window(qtbot, tmp_path / "second")
    second.autosave_dir = folder
    click_free = second.projects.offer_unsaved_restore()  # no answer scripted: Discard
    assert not click_free
    assert [s.title for s in dialogs2.shown] == ["Restore unsaved work?"]
    assert not crashed.exists()  # the user chose to discard it

    third_work, _ = _unsaved_work(qtbot, tmp_path, "b")
    third_work.autosave_dir  # noqa: B018
    kept = _crash(third_work)
    shutil.copy(kept, folder / kept.name)
    kept = folder / kept.name
    fourth, dialogs4 = make_window(qtbot, tmp_path / "fourth")
    fourth.autosave_dir = folder
    new_project(qtbot, fourth, write_clip(tmp_path / "clip-c", n_frames=6)[0])
    fourth.projects.autosave_now()
    wait_idle(qtbot, fourth)
    dialogs4.answer(choice="Don't Save")
    assert fourth.close()  # File > Quit
    assert kept.is_file()  # another run's autosave is not this run's to delete
    assert autosave.leftover_unsaved(folder) == [kept]


def test_every_leftover_autosave_is_offered(qtbot, tmp_path):
    first, _ = _unsaved_work(qtbot, tmp_path, "a")
    one = _crash(first)
    second, _ = _unsaved_work(qtbot, tmp_path, "b")
    two = _crash(second)
    folder = tmp_path / "leftovers"
    folder.mkdir()
    shutil.copy(one, folder / one.name)
    os.utime(folder / one.name, (1_000_000, 1_000_000))  # the older one
    shutil.copy(two, folder / two.name)

    third, dialogs3 = make_window(qtbot, tmp_path / "third")
    third.autosave_dir = folder
    dialogs3.answer(choice="Discard").answer(choice="Restore")
    assert third.projects.offer_unsaved_restore()
    wait_idle(qtbot, third)
    assert [s.title for s in dialogs3.shown if s.kind == "choose"] == [
        "Restore unsaved work?"] * 2
    assert "(1 of 2)" in dialogs3.shown[0].message
    assert not (folder / two.name).exists()
    assert _clicks(third) == _clicks(first)
