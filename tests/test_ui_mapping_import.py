"""Importing a new drawing into a mapped project: the old placements leave the screen."""

from __future__ import annotations

from PySide6.QtGui import QColor
from test_ui_mapping_support import open_saved, swan_project, write_swan_clip
from test_ui_sketch_support import map_points

from livesketch.ui.sketch_tools import POINTS as POINTS_TOOL

SQUARE = ('<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 300 200">'
          '<path d="M 150 20 L 280 20 L 280 180 L 150 180 Z" fill="none" stroke="black" '
          'stroke-width="3"/></svg>')


def _marker_colours(window) -> list[bool]:
    """For each binding: is its point's colour painted where its marker would be?"""
    pane = window.sketch_pane
    image = pane.grab().toImage()
    project = window.document.project
    colours = {p.id: QColor(p.color) for p in project.motions[0].points}
    out = []
    for b in project.bindings:
        at = pane.to_widget(b.x, b.y).toPoint()
        want = colours[b.point_id]
        # Around the label, inside the disc (a neighbouring marker may cover one side).
        seen = [image.pixelColor(at.x() + dx, at.y() + dy)
                for dx, dy in ((5, 5), (-5, 5), (5, -5), (-5, -5))]
        out.append(any(max(abs(c.red() - want.red()), abs(c.green() - want.green()),
                           abs(c.blue() - want.blue())) < 40 for c in seen))
    return out


def test_import_hides_the_old_placements_and_undo_brings_them_back(qtbot, tmp_path):
    window, _loaded = open_saved(qtbot, tmp_path, swan_project(write_swan_clip(tmp_path / "c")))
    map_points(qtbot, window)
    flow, pane = window.sketch_flow, window.sketch_pane
    window.sketch_area.set_tool(POINTS_TOOL)
    assert flow.engine.ready
    assert all(_marker_colours(window))
    first = window.document.project.bindings[0]
    grab_at = pane.to_widget(first.x, first.y)
    assert pane.binding_at(grab_at, 4.0) == ("binding", 0, first.point_id)

    svg = tmp_path / "square.svg"
    svg.write_text(SQUARE)
    window.projects.import_sketch(str(svg))
    flow.refresh()
    # The placements went with the last drawing (ReplaceSketch; its undo brings them
    # back): no markers, nothing to drag, and the preview asks for Map Points.
    assert window.document.project.bindings == []
    assert not any(_marker_colours(window))
    assert pane.binding_at(pane.to_widget(first.x, first.y), 4.0) is None
    assert not flow.engine.ready
    assert flow.engine.message.startswith("Press Map Points")
    assert pane.hint_text().startswith("Press Map Points")
    assert window.video_pane.video_outline is None

    window.undo_stack.undo()  # the old drawing, with its placements and preview
    flow.refresh()
    assert len(window.document.project.bindings) == 6
    assert flow.engine.ready, flow.engine.message
    assert all(_marker_colours(window))

    window.undo_stack.redo()
    map_points(qtbot, window)  # placed anew on the new drawing
    flow.refresh()
    assert flow.engine.ready, flow.engine.message
    assert all(_marker_colours(window))
    assert all(150 <= b.x <= 280 and 20 <= b.y <= 180 for b in window.document.project.bindings)
