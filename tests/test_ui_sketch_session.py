"""The second half of the workflow through the window, as a user would do it.

Open the example, draw a stroke, import an SVG, map points, drag a mapped point, paint
rigidity on one stroke (and drag the slider), mark a decoration stroke, split the
drawing into two layers, play, export GIF and SVG; the model and the exported files are
checked at each step, and undo takes the whole session back to the start.
"""

from __future__ import annotations

import copy
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from conftest import shared_data_or_skip
from PIL import Image
from test_ui_sketch_support import drag_path, example_window, isolated_strokes, map_points
from test_ui_support import wait_idle

from livesketch.core.model import ROLE_DECORATION
from livesketch.core.stroke_chains import chains, stroke_continues
from livesketch.io.sketch_file import load_sketch
from livesketch.render.frame import image_to_array
from livesketch.ui.preview_engine import PreviewEngine
from livesketch.ui.sketch_tools import BRUSH_PX, DECORATION, DRAW, LAYER, POINTS, RIGID


def _steps(window) -> int:
    return window.undo_stack.index()


def _export(qtbot, window, path):
    dialog = window.open_export_dialog()
    qtbot.waitUntil(lambda: dialog.geometry_ is not None, timeout=60_000)
    assert dialog.preview_label.pixmap() is not None and not dialog.preview_label.pixmap().isNull()
    ending = path.suffix
    index = [dialog.format_combo.itemData(i) for i in range(dialog.format_combo.count())]
    dialog.format_combo.setCurrentIndex(index.index(ending))
    dialog.path_edit.setText(str(path))
    dialog.export_button.click()
    assert dialog.cancel_button.isVisibleTo(dialog)
    qtbot.waitUntil(lambda: not dialog.task_running(), timeout=120_000)
    qtbot.waitUntil(lambda: dialog.written is not None or bool(dialog.error_message), timeout=5000)
    assert dialog.written == path, dialog.error_message
    assert dialog.open_folder_button.isVisibleTo(dialog)
    dialog.open_folder_button.click()
    assert window.dialogs.shown[-1].kind == "open_folder"
    assert window.dialogs.shown[-1].title == str(path.parent)
    return dialog


def _session(qtbot, tmp_path, svg_path):
    window, dialogs = example_window(qtbot, tmp_path, track=False)
    document = window.document
    project = document.project
    start = copy.deepcopy(project)
    window.track_all_action.trigger()
    wait_idle(qtbot, window, timeout=120_000)
    assert all(p.track is not None for p in project.motions[0].points)
    steps0 = _steps(window)
    area, pane, flow = window.sketch_area, window.sketch_pane, window.sketch_flow

    # -- draw a stroke with the mouse: one step, smoothed, in the chosen colour and width
    area.set_tool(DRAW)
    area.set_color("#3366cc")
    area.width_spin.setValue(4.0)
    n_before = len(project.sketch.strokes)
    path = [(30.0 + 4 * k, 20.0 + 2 * np.sin(k / 2)) for k in range(20)]
    drag_path(pane, path)
    assert len(project.sketch.strokes) == n_before + 1 and _steps(window) == steps0 + 1
    drawn = project.sketch.strokes[-1]
    assert drawn.color == "#3366cc" and drawn.width == pytest.approx(4.0)  # mouse: full pressure
    tolerance = 1.5 / pane.zoom + 1.0
    assert np.allclose(drawn.points[0], path[0], atol=tolerance)
    assert np.allclose(drawn.points[-1], path[-1], atol=tolerance)
    assert 2 <= len(drawn.points) <= len(path)

    # -- import an SVG: replaces the drawing, one step
    if svg_path is not None:
        window.projects.import_sketch(str(svg_path))
        wait_idle(qtbot, window)  # the import runs in the background
        expected = load_sketch(svg_path)
        assert _steps(window) == steps0 + 2
        assert project.sketch is not start.sketch
        assert len(document.project.sketch.strokes) == len(expected.strokes)
        for a, b in zip(document.project.sketch.strokes, expected.strokes, strict=True):
            assert np.array_equal(a.points, b.points) and a.color == b.color
    project = document.project
    sketch = project.sketch
    steps = _steps(window)

    # -- map points: every control point lands on the drawing, one step
    map_points(qtbot, window)
    motion = project.motions[0]
    assert _steps(window) == steps + 1 and window.undo_stack.undoText() == "Map points"
    assert {b.point_id for b in project.bindings} == {p.id for p in motion.points}
    assert not any(b.user_set for b in project.bindings)
    for b in project.bindings:
        assert -1 <= b.x <= sketch.width + 1 and -1 <= b.y <= sketch.height + 1
    assert flow.engine.ready and pane.tools.tool == POINTS
    assert window.video_pane.video_outline is not None
    steps = _steps(window)

    # -- drag a mapped point: SetBinding, user_set, where it was dropped (put back onto
    #    the drawing when dropped beside it: the mesh must carry it)
    b0 = project.bindings[0]
    grab = (b0.x, b0.y)
    drop_widget = pane.to_widget(*grab) + type(pane.to_widget(0, 0))(25.0, 15.0)
    drop = pane.to_scene(drop_widget.toPoint())
    drag_path(pane, [grab, ((grab[0] + drop[0]) / 2, (grab[1] + drop[1]) / 2), drop])
    moved = project.binding(b0.motion_id, b0.point_id)
    expected = pane.tools.onto_drawing(b0.motion_id, drop)
    assert moved.user_set and (moved.x, moved.y) == pytest.approx(expected[:2], abs=1e-9)
    assert np.hypot(moved.x - grab[0], moved.y - grab[1]) > 1.0
    drop = (moved.x, moved.y)
    assert _steps(window) == steps + 1
    assert flow.engine.current_transfers(project)[0].sketch_points[0] == pytest.approx(drop)
    steps = _steps(window)

    # -- paint rigidity on one stroke, then drag the slider: one step each
    clearance = BRUSH_PX / pane.zoom + 1.0
    candidates = isolated_strokes(sketch, clearance)
    assert len(candidates) >= 2, "the test drawing needs two strokes apart from the others"
    (rigid_id, at), (deco_id, deco_at) = candidates[0], candidates[1]
    area.set_tool(RIGID)
    area.rigidity_slider.setValue(5)
    n_strokes = len(sketch.strokes)
    drag_path(pane, [at, at + 0.2])
    # the span under the brush: the stroke itself, or the piece cut from it there
    (rigid_id,) = pane.tools.last_painted
    assert [s.id for s in sketch.strokes if s.rigidity != 1.0] == [rigid_id]
    assert len(sketch.strokes) - n_strokes in (0, 1, 2)  # cut in up to three pieces
    assert sketch.stroke(rigid_id).rigidity == 5.0 and _steps(window) == steps + 1
    flow.refresh()
    assert flow.engine.ready, flow.engine.message
    slider = area.rigidity_slider
    slider.setSliderDown(True)
    for value in (8, 11, 14):
        slider.setValue(value)
    assert flow.engine.ready, flow.engine.message
    low_rank = flow.engine.geometry.frames[flow.engine.frame(40)].copy()
    slider.setSliderDown(False)
    assert sketch.stroke(rigid_id).rigidity == 14.0 and _steps(window) == steps + 2
    # The slider's fast path gives the frame a full rebuild with that rigidity gives.
    fresh = PreviewEngine()
    fresh.set_transfers(list(flow.engine.transfers.values()))
    fresh.rebuild(project)
    assert np.allclose(low_rank, fresh.geometry.frames[fresh.frame(40)], atol=1e-6)
    steps = _steps(window)

    # -- mark a decoration stroke: it stays still on every frame of the preview
    area.set_tool(DECORATION)
    drag_path(pane, [deco_at, deco_at + 0.2])
    (deco_id,) = [s.id for s in sketch.strokes if s.role == ROLE_DECORATION]
    assert _steps(window) == steps + 1
    flow.refresh()
    steps = _steps(window)

    # -- split into two layers: New Layer, then the layer brush over the left half
    area.new_layer_button.click()
    assert len(sketch.layers) == 2 and area.layer_id == sketch.layers[1].id
    assert pane.tools.tool == LAYER and _steps(window) == steps + 1
    lo = np.min([s.points.min(0) for s in sketch.strokes], axis=0)
    hi = np.max([s.points.max(0) for s in sketch.strokes], axis=0)
    x_cut = lo[0] + 0.3 * (hi[0] - lo[0])
    # the brush paints the span under it: scrub over the whole left part, in passes
    # closer than the brush's width
    step = 1.5 * BRUSH_PX / pane.zoom
    ys = np.arange(lo[1] - step, hi[1] + 2 * step, step)
    brush = [(x, y) for k, y in enumerate(ys)
             for x in ((lo[0] - step, x_cut) if k % 2 == 0 else (x_cut, lo[0] - step))]
    drag_path(pane, brush)
    new_layer = area.layer_id
    in_new = {s.id for s in sketch.strokes if s.layer_id == new_layer}
    assert in_new and len(in_new) < len(sketch.strokes)
    assert _steps(window) == steps + 2
    flow.refresh()
    assert sorted(flow.engine.layer_ids()) == sorted({s.layer_id for s in sketch.strokes
                                                      if s.role != ROLE_DECORATION})

    # -- play: the preview follows the timeline frame by frame, painted by paint_frame
    area.set_preview(True)
    window.cursor.set(0)
    painted = []
    pane.frame_painted.connect(painted.append)
    window.playback.play()
    qtbot.waitUntil(lambda: window.cursor.frame >= 12, timeout=10_000)
    window.playback.pause()
    qtbot.wait(50)
    assert len({f for f in painted if f >= 0}) >= 3
    t = flow.animation_frame(window.cursor.frame)
    geometry = flow.engine.geometry
    deco = sketch.strokes.index(sketch.stroke(deco_id))
    # its rows in the output (it may be one piece of a line: the brush paints a span)
    a, b, _lo, _hi = flow.engine._stroke_layout.slots[deco]
    assert b > a and np.array_equal(geometry.frames[t, a:b], geometry.rest_points[a:b])
    # The view holds the whole canvas the export will have (the drawing may swim out).
    r = pane.scene_rect()
    every = geometry.frames.reshape(-1, 2)
    assert r.left() <= every[:, 0].min() and every[:, 0].max() <= r.right()
    assert r.top() <= every[:, 1].min() and every[:, 1].max() <= r.bottom()
    # The points shown on the preview are keyed as the targets were built.
    transfers = flow.engine.current_transfers(project)
    assert flow.engine.target_keys == [(t.motion_id, pid) for t in transfers
                                       for pid in t.point_ids]
    # The mesh overlay draws the deformed mesh's edges (blue) over the drawing.
    plain = image_to_array(pane.grab().toImage()).astype(int)
    pane.show_mesh = True
    meshed = image_to_array(pane.grab().toImage()).astype(int)
    pane.show_mesh = False
    changed = np.any(plain != meshed, axis=-1)
    assert changed.sum() > 100
    bluer = (meshed[changed, 2] - meshed[changed, 0]) - (plain[changed, 2] - plain[changed, 0])
    assert np.median(bluer) > 20  # the overlay's blue (30, 110, 220) over the drawing
    area.set_preview(False)

    # -- export GIF and SVG: the files hold the preview's animation
    gif = _export(qtbot, window, tmp_path / "out" / "fish.gif")
    for f in range(geometry.n_frames):
        flow.engine.frame(f)
    exported = gif.geometry_
    shift = exported.rest_points[0] - geometry.rest_points[0]
    assert np.allclose(exported.frames, geometry.frames + shift, atol=1e-6)
    with Image.open(tmp_path / "out" / "fish.gif") as im:
        assert im.n_frames == exported.n_frames
        width = document.project.export.width or round(exported.width)  # 0 = as drawn
        assert im.size[0] == width
        assert abs(im.size[1] - width * exported.height / exported.width) <= 1
    _export(qtbot, window, tmp_path / "out" / "fish.svg")
    root = ET.parse(tmp_path / "out" / "fish.svg").getroot()
    paths = [e for e in root.iter() if e.tag.endswith("path")]
    # one path per line: the pieces the brushes cut a stroke into export as one
    assert len(paths) == len(chains(stroke_continues(sketch)))
    assert any(e.tag.endswith("animate") for e in root.iter())

    # -- undo the whole session: the project is the example as it was opened
    while window.undo_stack.canUndo():
        window.undo_stack.undo()
    # The export dialog remembers its last choices in the project (not an edit).
    assert document.project.export.path == str(tmp_path / "out" / "fish.svg")
    start.export = document.project.export
    assert document.project == start
    flow.refresh()
    assert not flow.engine.ready
    return window


def test_whole_sketch_session_with_an_imported_svg(qtbot, tmp_path):
    svg = shared_data_or_skip("sketches", "openmoji", "1F41F_fish.svg")
    _session(qtbot, tmp_path, svg)


def test_whole_sketch_session_on_the_example_drawing(qtbot, tmp_path):
    _session(qtbot, tmp_path, None)
