"""Map Points on a drawing that encloses nothing (a stick figure), in the app."""

from __future__ import annotations

from test_ui_sketch_support import example_window, map_points
from test_ui_sketch_tools import _fake_tracks
from test_ui_support import wait_idle

STICK_FIGURE = (
    '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 200 200">'
    '<g fill="none" stroke="black" stroke-width="3">'
    '<path d="M 100 40 L 100 120"/><path d="M 60 70 L 140 70"/>'
    '<path d="M 100 120 L 70 170"/><path d="M 100 120 L 130 170"/>'
    '<path d="M 90 30 L 110 30"/></g></svg>'
)


def test_stick_figure_is_mapped_roughly_and_the_user_is_told_to_drag(qtbot, tmp_path):
    window, _dialogs = example_window(qtbot, tmp_path, track=False)
    _fake_tracks(window)
    svg = tmp_path / "stick.svg"
    svg.write_text(STICK_FIGURE)
    window.projects.import_sketch(str(svg))
    wait_idle(qtbot, window)  # the import runs in the background
    assert len(window.document.project.sketch.strokes) == 5
    messages = []
    window.sketch_flow.mapping_done.connect(messages.append)
    map_points(qtbot, window)
    assert len(messages) == 1
    assert messages[0].startswith("Points mapped onto the drawing.")
    assert messages[0].endswith("to check: see Notes.")  # the notes go to the Notes list
    assert any("no closed outline, so the points were placed inside" in n.text
               for n in window.notes_panel.notes())
    project = window.document.project
    points = project.motions[0].points
    assert all(project.binding(0, p.id) is not None for p in points)
    # Every point is on the drawing (inside its extent), and the preview runs.
    for p in points:
        b = project.binding(0, p.id)
        assert 55 <= b.x <= 145 and 25 <= b.y <= 175, (p.id, b.x, b.y)
    qtbot.waitUntil(lambda: window.sketch_flow.engine.ready, timeout=60_000)
    # One undo step takes the placements away again.
    assert window.undo_stack.undoText() == "Map points"
    window.undo_stack.undo()
    assert all(project.binding(0, p.id) is None for p in points)
