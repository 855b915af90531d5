"""Importing a new drawing into a mapped project: the old placements leave the screen."""

from __future__ import annotations

from PySide6.QtGui import QColor
from test_ui_mapping_support import open_saved, swan_project, write_swan_clip
from test_ui_sketch_support import map_points
from test_ui_support import wait_idle

from livesketch.ui.sketch_tools import POINTS as POINTS_TOOL

SQUARE = ('<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 300 200">'
          '<path d="M 150 20 L 280 20 L 280 180 L 150 180 Z" fill="none" stroke="black" '
          'stroke-width="3"/></svg>')


def _marker_colours(window, bindings=None) -> list[bool]:
    """For each binding (the project's, or those given): is its point's colour painted
    where its marker would be?"""
    pane = window.sketch_pane
    image = pane.grab().toImage()
    project = window.document.project
    colours = {p.id: QColor(p.color) for p in project.motions[0].points}
    out = []
    for b in project.bindings if bindings is None else bindings:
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
    old = list(window.document.project.bindings)
    first = old[0]
    grab_at = pane.to_widget(first.x, first.y)
    assert pane.binding_at(grab_at, 4.0) == ("binding", 0, first.point_id)

    svg = tmp_path / "square.svg"
    svg.write_text(SQUARE)
    window.projects.import_sketch(str(svg))
    wait_idle(qtbot, window)  # the import runs in the background
    flow.refresh()
    # The placements went with the last drawing (ReplaceSketch; its undo brings them
    # back): no markers, nothing to drag, and the preview asks for Map Points.
    assert window.document.project.bindings == []
    assert not any(_marker_colours(window, old))  # nothing painted where they were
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


def _ready(qtbot, window):
    from test_ui_support import wait_idle

    wait_idle(qtbot, window)
    flow = window.sketch_flow
    qtbot.waitUntil(lambda: not flow._restoring(), timeout=30_000)
    flow.refresh()
    return flow.engine.ready


def test_undo_and_redo_across_an_import_and_a_map_points_keep_the_preview(qtbot, tmp_path):
    # The second user test: map, import, map the new drawing, undo twice, redo twice.
    window, _loaded = open_saved(qtbot, tmp_path, swan_project(write_swan_clip(tmp_path / "c")))
    map_points(qtbot, window)
    first = [(b.point_id, b.x, b.y) for b in window.document.project.bindings]
    svg = tmp_path / "square.svg"
    svg.write_text(SQUARE)
    window.projects.import_sketch(str(svg))
    wait_idle(qtbot, window)  # the import runs in the background
    map_points(qtbot, window)
    second = [(b.point_id, b.x, b.y) for b in window.document.project.bindings]
    assert _ready(qtbot, window)
    stack = window.undo_stack
    stack.undo()  # the square's Map Points
    assert not _ready(qtbot, window)
    stack.undo()  # the import: the round drawing and its placements
    assert [(b.point_id, b.x, b.y) for b in window.document.project.bindings] == first
    assert _ready(qtbot, window), window.sketch_flow.engine.message
    assert all(_marker_colours(window))
    stack.redo()
    stack.redo()  # the square and its placements again
    assert [(b.point_id, b.x, b.y) for b in window.document.project.bindings] == second
    assert _ready(qtbot, window), window.sketch_flow.engine.message
    assert all(_marker_colours(window))


def test_locating_the_missing_video_brings_the_stored_placements_back(qtbot, tmp_path):
    import shutil

    from test_ui_support import make_window, wait_idle

    from livesketch.core.project_file import save_project

    clip = write_swan_clip(tmp_path / "c")
    window, _loaded = open_saved(qtbot, tmp_path, swan_project(clip))
    map_points(qtbot, window)
    path = tmp_path / "mapped.livesketch"
    save_project(window.document.project, path)
    moved = tmp_path / "moved"
    shutil.move(str(clip), moved)
    other, dialogs = make_window(qtbot, tmp_path)
    dialogs.answer(choice="Open without the video")
    other.projects.open_project(path, ask_to_save=False)
    wait_idle(qtbot, other)
    assert other.video is None
    assert not _ready(qtbot, other)  # nothing to find the outline match on
    dialogs.answer(file=moved)
    other.projects.locate_video()
    wait_idle(qtbot, other)
    assert other.video is not None
    assert _ready(qtbot, other), other.sketch_flow.engine.message
