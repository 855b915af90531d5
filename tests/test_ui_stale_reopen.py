"""A project saved before a drag's re-solve came: opened in the window, the dragged
point is re-solved at once (one undo step), the others keep their saved tracks."""

from __future__ import annotations

import numpy as np
from test_pipeline_stale_tracks import TRUTH, TRUTH_2, save_stale_project, write_clip
from test_ui_support import make_window, wait_idle


def test_opening_a_stale_project_re_solves_the_dragged_point(qtbot, tmp_path):
    path = save_stale_project(write_clip(tmp_path / "clip"), tmp_path / "p.livesketch")
    window, dialogs = make_window(qtbot, tmp_path / "app")
    window.projects.open_project(path)
    wait_idle(qtbot, window)
    assert dialogs.errors() == []
    head, other = window.document.project.motions[0].points
    assert np.abs(head.track.positions - TRUTH).max() < 0.5  # re-solved: on the square
    assert head.track.solved_for == {0: (60.0, 60.0), 4: (68.0, 60.0)}
    np.testing.assert_array_equal(other.track.positions, np.tile((72.0, 48.0), (8, 1)))
    assert window.undo_stack.count() == 1  # "Re-track point": undo shows the saved one
    assert window.statusBar().currentMessage() == (
        "Point 1 re-tracked: the project was saved before its drag was re-tracked.")
    window.undo_stack.undo()
    assert head.track.solved_for == {}


def test_two_stale_points_are_re_solved_in_one_undo_step(qtbot, tmp_path):
    path = save_stale_project(write_clip(tmp_path / "clip"), tmp_path / "p.livesketch",
                              both=True)
    window, dialogs = make_window(qtbot, tmp_path / "app")
    window.projects.open_project(path)
    wait_idle(qtbot, window)
    assert dialogs.errors() == []
    head, other = window.document.project.motions[0].points
    assert np.abs(head.track.positions - TRUTH).max() < 0.5
    assert np.abs(other.track.positions - TRUTH_2).max() < 0.5
    assert window.undo_stack.count() == 1
    assert window.statusBar().currentMessage() == (
        "Points 1, 2 re-tracked: the project was saved before their drags were re-tracked.")
    assert window.undo_stack.isClean() is False  # the file still holds the stale tracks
    window.undo_stack.undo()
    assert head.track.solved_for == {} and other.track.solved_for == {}
