"""After Map Points the app says what the command line notes about the same mapping."""

from __future__ import annotations

import copy

import numpy as np
from test_ui_mapping_support import POINTS, STEP, T, open_saved, swan_project, write_swan_clip
from test_ui_sketch_support import map_points

from livesketch.pipeline import run_pipeline
from livesketch.ui.sketch_tools import POINTS as POINTS_TOOL


def _crossing_tracks() -> np.ndarray:
    """The disc's motion, but points 2 and 3 swap places over the clip (a fold)."""
    tracks = np.array(POINTS)[None] + np.column_stack([STEP * np.arange(T), np.zeros(T)])[:, None]
    a, b = tracks[0, 1].copy(), tracks[0, 2].copy()
    s = np.linspace(0, 1, T)[:, None]
    tracks[:, 1] += s * (b - a)
    tracks[:, 2] += s * (a - b)
    return tracks


def test_map_points_shows_the_pipelines_notes(qtbot, tmp_path):
    project = swan_project(write_swan_clip(tmp_path / "c"), tracks=_crossing_tracks())
    window, loaded = open_saved(qtbot, tmp_path, project)
    messages, statuses = [], []
    window.sketch_flow.mapping_done.connect(messages.append)
    window.statusBar().messageChanged.connect(statuses.append)
    map_points(qtbot, window)

    cli = [n for n in run_pipeline(copy.deepcopy(loaded)).notes if n.startswith("motion 0: ")]
    assert any("cross over each other" in n for n in cli)
    (message,) = messages
    assert message.startswith("Points mapped onto the drawing.")
    for note in cli:
        said = note.removeprefix("motion 0: ")
        said = said[0].upper() + said[1:]
        assert said in message, (note, message)
        assert any(said in s for s in statuses)
    # The sketch pane keeps saying it (the status bar message times out).
    window.sketch_area.set_tool(POINTS_TOOL)
    hint = window.sketch_pane.hint_text()
    assert "cross over each other on 3 of 6 frames" in hint
    # Once Map Points is undone they go with the placements.
    window.undo_stack.undo()
    assert "cross over" not in window.sketch_pane.hint_text()
