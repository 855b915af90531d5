"""After Map Points the app keeps what the command line notes about the same mapping in
the Notes list; the hints sit under the panes, not over the drawing."""

from __future__ import annotations

import copy

import numpy as np
from PySide6.QtCore import Qt
from PySide6.QtTest import QTest
from test_ui_mapping_support import POINTS, STEP, T, open_saved, swan_project, write_swan_clip
from test_ui_sketch_support import map_points

from livesketch.pipeline import run_pipeline
from livesketch.ui.sketch_tools import DRAW
from livesketch.ui.sketch_tools import POINTS as POINTS_TOOL


def _crossing_tracks() -> np.ndarray:
    """The disc's motion, but points 2 and 3 swap places over the clip (a fold)."""
    tracks = np.array(POINTS)[None] + np.column_stack([STEP * np.arange(T), np.zeros(T)])[:, None]
    a, b = tracks[0, 1].copy(), tracks[0, 2].copy()
    s = np.linspace(0, 1, T)[:, None]
    tracks[:, 1] += s * (b - a)
    tracks[:, 2] += s * (a - b)
    return tracks


def test_map_points_keeps_the_pipelines_notes_in_the_notes_list(qtbot, tmp_path):
    project = swan_project(write_swan_clip(tmp_path / "c"), tracks=_crossing_tracks())
    window, loaded = open_saved(qtbot, tmp_path, project)
    messages = []
    window.sketch_flow.mapping_done.connect(messages.append)
    window.resize(1000, 800)  # tall enough for the list to open by itself
    map_points(qtbot, window)

    cli = [n for n in run_pipeline(copy.deepcopy(loaded)).notes if n.startswith("motion 0: ")]
    assert any("cross over each other" in n for n in cli)
    (message,) = messages
    # The status bar says there are notes (it lost them after a few seconds and cut
    # them at the window's edge); the Notes list, opened, keeps them whole.
    assert message.startswith("Points mapped onto the drawing.")
    assert message.endswith(f"{len(cli)} note{'s' if len(cli) > 1 else ''} to check: see Notes.")
    panel = window.notes_panel
    assert panel.isVisible()
    texts = [n.text for n in panel.notes()]
    for note in cli:
        said = note.removeprefix("motion 0: ")
        said = said[0].upper() + said[1:]
        assert any(t.startswith(said) for t in texts), (note, texts)
    (crossing,) = [n for n in panel.notes() if "cross over" in n.text]
    assert crossing.point_ids == (0, 1, 2, 3, 4, 5) and crossing.frame == 3  # "from frame 4"
    item = panel.list.item([n.text for n in panel.notes()].index(crossing.text))
    assert item.text().startswith("Points 1, 2, 3, 4, 5, 6 · frame 4: Control points")
    assert window.notes_button.text() == f"Notes ({len(cli)})"
    # A click on the note selects its points in both panes and shows its frame.
    window.cursor.set(0)
    rect = panel.list.visualItemRect(item)
    QTest.mouseClick(panel.list.viewport(), Qt.MouseButton.LeftButton,
                     Qt.KeyboardModifier.NoModifier, rect.center())
    assert window.cursor.frame == 3
    assert window.video_pane.selected == 0 and window.video_pane.marked == set(range(6))
    assert window.sketch_pane.marked == {(0, i) for i in range(6)}
    # The sketch pane's hint no longer repeats them over the drawing.
    window.sketch_area.set_tool(POINTS_TOOL)
    assert "cross over" not in window.sketch_pane.hint_text()
    assert "see Notes" in window.sketch_pane.hint_text()
    # Once Map Points is undone its notes go with the placements; the tracks' own note
    # stays, since they still cross.
    window.undo_stack.undo()
    assert panel.notes() == [crossing] and window.notes_button.text() == "Notes (1)"


def test_the_hint_is_under_the_drawing_not_over_it_and_can_be_closed(qtbot, tmp_path):
    project = swan_project(write_swan_clip(tmp_path / "c"), tracks=_crossing_tracks())
    window, _loaded = open_saved(qtbot, tmp_path, project)
    map_points(qtbot, window)
    # In a window this short the list stays closed (the panes keep their height); the
    # Notes button, bold, says it holds them.
    assert not window.notes_panel.isVisible() and window.notes_panel.notes()
    assert window.notes_button.text().startswith("Notes (") and window.notes_button.font().bold()
    window.sketch_area.set_tool(POINTS_TOOL)
    pane = window.sketch_pane
    bar = pane.hint_bar
    # The strip takes the pane's hint on the pane's next paint (the hint follows whatever
    # repaints it); under load that paint can come after the strip showed the one before.
    qtbot.waitUntil(lambda: bar.isVisible() and bar.label.text() == pane.hint_text())
    assert "see Notes" in bar.label.text()
    # Below the pane, never over it (it covered the bottom third of the drawing).
    top_left = bar.mapTo(window, bar.rect().topLeft())
    assert top_left.y() >= pane.mapTo(window, pane.rect().bottomLeft()).y()
    assert abs(top_left.x() - pane.mapTo(window, pane.rect().topLeft()).x()) <= 1
    QTest.mouseClick(bar.close_button, Qt.MouseButton.LeftButton)
    assert not bar.isVisible()
    pane.repaint()  # a paint now, which publishes the pane's hint again
    assert pane.hint_text() == bar.label.text()
    bar.show_hint(pane.hint_text())  # and the same hint said once more
    assert not bar.isVisible()  # closed stays closed...
    window.sketch_area.set_tool(DRAW)
    qtbot.waitUntil(bar.isVisible)  # ...until it has something else to say
    assert bar.label.text().startswith("Draw:")
