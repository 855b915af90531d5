"""A reopened project with placed points previews and exports at once, placements as stored."""

from __future__ import annotations

import copy
from dataclasses import replace

import numpy as np
from test_ui_mapping_support import open_saved, swan_project, write_swan_clip
from test_ui_support import wait_idle

from livesketch.core.model import Binding
from livesketch.pipeline import motion_targets, transfer_motion
from livesketch.ui import autosave


def _placed_project(clip):
    """Mapped as the command line maps it, then one point dragged by hand and one
    automatic placement moved a little (as an older mapping might have left it)."""
    project = swan_project(clip)
    transfer_motion(project, project.motions[0])
    b = project.binding(0, 2)
    project.bindings[project.bindings.index(b)] = Binding(0, 2, b.x - 6.0, b.y + 4.0, True)
    project.binding(0, 4).x += 3.0
    return project


def _stored(project):
    return [(b.motion_id, b.point_id, b.x, b.y, b.user_set) for b in project.bindings]


def test_reopened_project_previews_and_exports_its_stored_placements(qtbot, tmp_path):
    window, loaded = open_saved(qtbot, tmp_path, _placed_project(write_swan_clip(tmp_path / "c")))
    flow = window.sketch_flow
    qtbot.waitUntil(lambda: flow.engine.ready, timeout=60_000)
    project = window.document.project
    assert _stored(project) == _stored(loaded)  # never re-mapped
    assert window.undo_stack.count() == 0 and window.undo_stack.isClean()

    # The preview moves the stored placements with the command line's outline match.
    (shown,) = flow.engine.current_transfers(project)
    stored = np.array([[b.x, b.y] for b in loaded.bindings])
    np.testing.assert_array_equal(shown.sketch_points, stored)
    work = copy.deepcopy(loaded)
    cli = transfer_motion(work, work.motions[0])
    expected = motion_targets(loaded, replace(cli, sketch_points=stored))
    np.testing.assert_allclose(flow.engine.targets[:, :len(stored)], expected, atol=1e-9)
    np.testing.assert_array_equal(window.video_pane.video_outline, cli.video_outline.contour)

    dialog = window.open_export_dialog()
    qtbot.waitUntil(lambda: dialog.geometry_ is not None, timeout=60_000)
    assert dialog.export_button.isEnabled()
    assert "Nothing to export" not in dialog.message.text()
    np.testing.assert_allclose(dialog.geometry_.handle_targets[0, :len(stored)], stored,
                               atol=1e-9)
    dialog.close()


def test_export_dialog_opened_at_once_after_reopening_has_the_animation(qtbot, tmp_path):
    """The dialog may open before the background preparation lands."""
    project = _placed_project(write_swan_clip(tmp_path / "c"))
    window, loaded = open_saved(qtbot, tmp_path, project)
    dialog = window.open_export_dialog()
    qtbot.waitUntil(lambda: dialog.geometry_ is not None, timeout=60_000)
    assert dialog.export_button.isEnabled()
    assert _stored(window.document.project) == _stored(loaded)
    dialog.close()


def test_restored_autosave_previews_its_placements(qtbot, tmp_path):
    window, loaded = open_saved(qtbot, tmp_path, _placed_project(write_swan_clip(tmp_path / "c")))
    path = window.document.path
    # A crash left an autosave beside the file: restoring it must preview too.
    autosave.write_autosave(autosave.autosave_text(window.document.project, path),
                            autosave.autosave_path(path, tmp_path))
    assert autosave.leftover_for(path) is not None
    window.dialogs.answer(choice=0)  # "Restore"
    window.projects.open_project(path, ask_to_save=False)
    wait_idle(qtbot, window)
    assert not window.undo_stack.isClean()  # the restored copy is not the saved file
    flow = window.sketch_flow
    qtbot.waitUntil(lambda: flow.engine.ready, timeout=60_000)
    assert _stored(window.document.project) == _stored(loaded)
