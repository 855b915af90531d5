"""The sketch pane's tools one by one: each change is one undo step with the right model."""

from __future__ import annotations

import json

import numpy as np
import pytest
from PySide6.QtCore import QPointF, Qt
from PySide6.QtGui import QPointingDevice, QTabletEvent
from PySide6.QtTest import QTest
from PySide6.QtWidgets import QApplication
from test_ui_sketch_support import drag_path, example_window, isolated_strokes, map_points
from test_ui_support import wait_idle

from livesketch.core.commands import SetTrack
from livesketch.core.model import Track
from livesketch.ui.sketch_tools import BRUSH_PX, DRAW, ERASE, JOINT, LAYER, PIN, SELECT
from livesketch.ui.stroke_geometry import (
    finished_stroke,
    simplify_path,
    smooth_path,
    strokes_hit,
)

# ------------------------------------------------------------------ geometry (no window)


def test_smoothing_keeps_the_ends_and_straightens_jitter():
    x = np.arange(21.0)
    jitter = np.where(np.arange(21) % 2 == 0, 1.0, -1.0)
    p = np.column_stack([x, jitter])
    s = smooth_path(p, 2)
    assert np.array_equal(s[0], p[0]) and np.array_equal(s[-1], p[-1])
    assert np.abs(s[2:-2, 1]).max() == pytest.approx(0.2)  # a 5-point mean of +-1
    line = np.column_stack([x, 0.5 * x])
    assert np.allclose(smooth_path(line, 2), line)  # a straight line stays put


def test_simplify_keeps_the_corners_of_a_polyline():
    a = np.column_stack([np.linspace(0, 10, 11), np.zeros(11)])
    b = np.column_stack([np.full(10, 10.0), np.linspace(1, 10, 10)])
    out = simplify_path(np.vstack([a, b]), 0.1)
    assert np.allclose(out, [[0, 0], [10, 0], [10, 10]])


def test_pen_pressure_sets_the_width():
    pts = np.column_stack([np.linspace(0, 30, 16), np.zeros(16)])
    _, full = finished_stroke(pts, np.ones(16), 4.0, 2.0)
    _, light = finished_stroke(pts, np.full(16, 0.2), 4.0, 2.0)
    assert full == pytest.approx(4.0)
    assert light == pytest.approx(4.0 * (0.35 + 0.65 * 0.2))


def test_a_brush_hits_the_strokes_within_its_radius():
    strokes = [np.array([[0.0, 0.0], [10.0, 0.0]]), np.array([[0.0, 5.0], [10.0, 5.0]]),
               np.array([[20.0, 20.0]])]
    widths = [2.0, 2.0, 4.0]
    assert strokes_hit(strokes, widths, np.array([[5.0, 2.0]]), 1.0) == [0]  # 2 <= 1 + 1
    assert strokes_hit(strokes, widths, np.array([[5.0, 2.5]]), 1.6) == [0, 1]
    assert strokes_hit(strokes, widths, np.array([[23.0, 20.0]]), 1.0) == [2]
    assert strokes_hit(strokes, widths, np.array([[5.0, 2.5]]), 0.4) == []


# ------------------------------------------------------------------ in the window


def _fake_tracks(window):
    """Give every point a gentle sideways track (one undo step) instead of tracking."""
    motion = window.document.project.motions[0]
    n = window.video.n_frames
    commands = []
    for p in motion.points:
        (key,) = p.keyframes.values()
        t = np.arange(n)[:, None]
        pos = np.array([key.x, key.y]) + t * np.array([0.6, 0.2 * np.sin(p.id)])
        commands.append(SetTrack(p.id, Track(pos, np.ones(n, dtype=bool)), motion_id=motion.id))
    window.undo.push(*commands, text="Track")


@pytest.fixture
def ex(qtbot, tmp_path):
    window, _dialogs = example_window(qtbot, tmp_path, track=False)
    return window


@pytest.fixture
def mapped(qtbot, ex):
    _fake_tracks(ex)
    map_points(qtbot, ex)
    assert ex.sketch_flow.engine.ready, ex.sketch_flow.engine.message
    return ex


_DEVICES: list[QPointingDevice] = []  # kept alive: an event must not outlive its device


def _tablet(kind, pos: QPointF, pressure: float) -> QTabletEvent:
    if not _DEVICES:
        _DEVICES.append(QPointingDevice("sketch pen", 78, QPointingDevice.DeviceType.Stylus,
                                        QPointingDevice.PointerType.Pen,
                                        QPointingDevice.Capability.Position
                                        | QPointingDevice.Capability.Pressure, 1, 2))
    stylus = _DEVICES[0]
    button = Qt.MouseButton.NoButton if kind == QTabletEvent.Type.TabletMove \
        else Qt.MouseButton.LeftButton
    buttons = Qt.MouseButton.NoButton if kind == QTabletEvent.Type.TabletRelease \
        else Qt.MouseButton.LeftButton
    return QTabletEvent(kind, stylus, pos, pos, pressure, 0.0, 0.0, 0.0, 0.0, 0.0,
                        Qt.KeyboardModifier.NoModifier, button, buttons)


def test_a_pen_stroke_takes_its_width_from_the_pressure(ex):
    area, pane = ex.sketch_area, ex.sketch_pane
    area.set_tool(DRAW)
    area.width_spin.setValue(6.0)
    n = len(ex.document.project.sketch.strokes)
    pts = [pane.to_widget(20.0 + 5 * k, 130.0) for k in range(12)]
    T = QTabletEvent.Type
    QApplication.sendEvent(pane, _tablet(T.TabletPress, pts[0], 0.5))
    for p in pts[1:]:
        QApplication.sendEvent(pane, _tablet(T.TabletMove, p, 0.5))
    QApplication.sendEvent(pane, _tablet(T.TabletRelease, pts[-1], 0.0))
    strokes = ex.document.project.sketch.strokes
    assert len(strokes) == n + 1 and ex.undo_stack.undoText() == "Draw stroke"
    # The release reports no pressure: the median over the stroke is still 0.5.
    assert strokes[-1].width == pytest.approx(6.0 * (0.35 + 0.65 * 0.5))
    assert len(strokes[-1].points) == 2  # a straight drag is thinned to its two ends


def test_erase_select_and_the_slider_on_a_selection(ex):
    area, pane = ex.sketch_area, ex.sketch_pane
    sketch = ex.document.project.sketch
    (sid, at), (other, at2) = isolated_strokes(sketch, BRUSH_PX / pane.zoom + 1.0)[:2]
    before = [s for s in sketch.strokes]
    erased = sketch.stroke(sid)
    area.set_tool(ERASE)
    drag_path(pane, [at, at + 0.3])
    assert [s.id for s in sketch.strokes] == [s.id for s in before if s.id != sid]
    ex.undo_stack.undo()
    assert sketch.stroke(sid) == erased and len(sketch.strokes) == len(before)

    area.set_tool(SELECT)
    drag_path(pane, [at2, at2 + 0.3])
    assert pane.tools.selection == {other} and area.rigidity_targets == [other]
    steps = ex.undo_stack.index()
    area.rigidity_slider.setValue(9)  # a tap on the slider's groove: one step at once
    assert sketch.stroke(other).rigidity == 9.0 and ex.undo_stack.index() == steps + 1


def test_pins_add_move_and_remove_one_step_each(mapped, qtbot):
    area, pane, project = mapped.sketch_area, mapped.sketch_pane, mapped.document.project
    area.set_tool(PIN)
    b = project.bindings[0]
    at = (b.x + 3.0, b.y)
    drag_path(pane, [at])
    (pin,) = project.pins
    exp = pane.to_scene(pane.to_widget(*at).toPoint())
    assert (pin.x, pin.y) == pytest.approx(exp, abs=1e-9)
    mapped.sketch_flow.refresh()
    targets = mapped.sketch_flow.engine.targets
    assert np.allclose(targets[:, -1], [pin.x, pin.y])  # a pin stays put on every frame
    to = pane.to_scene((pane.to_widget(pin.x, pin.y) + QPointF(0, 20)).toPoint())
    drag_path(pane, [(pin.x, pin.y), to])
    assert (project.pins[0].x, project.pins[0].y) == pytest.approx(to, abs=1e-9)
    QTest.mouseDClick(pane, Qt.MouseButton.LeftButton, Qt.KeyboardModifier.NoModifier,
                      pane.to_widget(*to).toPoint())
    assert project.pins == []
    texts = [mapped.undo_stack.text(i) for i in range(mapped.undo_stack.index())][-3:]
    assert texts == ["Add pin", "Move pin", "Remove pin"]


def _two_layers(window):
    area, pane, sketch = window.sketch_area, window.sketch_pane, window.document.project.sketch
    area.new_layer_button.click()
    lo = np.min([s.points.min(0) for s in sketch.strokes], axis=0)
    hi = np.max([s.points.max(0) for s in sketch.strokes], axis=0)
    x = lo[0] + 0.25 * (hi[0] - lo[0])
    drag_path(pane, [(x, y) for y in np.linspace(lo[1], hi[1], 10)])
    assert area.pane.tools.tool == LAYER
    window.sketch_flow.refresh()


def test_joints_auto_then_moved_added_and_deleted(mapped):
    area, pane, project, flow = (mapped.sketch_area, mapped.sketch_pane, mapped.document.project,
                                 mapped.sketch_flow)
    _two_layers(mapped)
    auto = flow.engine.joints()
    assert auto, "two overlapping layers get an automatic joint"
    area.set_tool(JOINT)
    shown = pane.shown_joints()
    assert [(x, y) for _i, x, y, is_auto in shown] == [tuple(p) for _a, _b, p in auto]
    assert all(is_auto for *_r, is_auto in shown)
    steps = mapped.undo_stack.index()
    jid, x, y, _ = shown[0]
    to = pane.to_scene((pane.to_widget(x, y) + QPointF(4, 3)).toPoint())
    drag_path(pane, [(x, y), to])
    assert mapped.undo_stack.index() == steps + 1
    assert len(project.joints) == len(auto)  # the automatic ones became the user's list
    moved = next(j for j in project.joints if j.id == jid)
    assert (moved.x, moved.y) == pytest.approx(to, abs=1e-9)
    QTest.mouseDClick(pane, Qt.MouseButton.LeftButton, Qt.KeyboardModifier.NoModifier,
                      pane.to_widget(moved.x, moved.y).toPoint())
    assert all(j.id != jid for j in project.joints) and mapped.undo_stack.index() == steps + 2
    mapped.undo_stack.undo()
    mapped.undo_stack.undo()
    assert project.joints == []


def test_the_outline_pen_draws_the_video_outline(ex):
    area, video_pane = ex.sketch_area, ex.video_pane
    motion = ex.document.project.motions[0]
    area.outline_button.click()
    assert video_pane.outline_tool is not None and ex.cursor.frame == 0
    ring = [(240 + 120 * np.cos(a), 160 + 80 * np.sin(a)) for a in np.linspace(0, 6.2, 40)]
    drag_path(video_pane, ring)
    assert motion.outline is not None and len(motion.outline) >= 8
    assert ex.undo_stack.undoText() == "Draw object outline"
    r = np.hypot((motion.outline[:, 0] - 240) / 120, (motion.outline[:, 1] - 160) / 80)
    assert np.all(np.abs(r - 1) < 0.1)
    area.outline_button.click()
    assert video_pane.outline_tool is None
    ex.undo_stack.undo()
    assert motion.outline is None


def test_the_motion_panel_previews_at_once_and_commits_one_step(mapped, qtbot):
    area, flow, project = mapped.sketch_area, mapped.sketch_flow, mapped.document.project
    before = flow.engine.targets.copy()
    steps = mapped.undo_stack.index()
    for v in (1.2, 1.5, 2.0):
        area.adjust_widgets["scale"].setValue(v)
    # Shown now, committed once after the user pauses.
    ref = project.reference_frame
    rest = before[ref]
    assert np.allclose(flow.engine.targets[10] - rest, 2.0 * (before[10] - rest), atol=1e-6)
    assert mapped.undo_stack.index() == steps
    qtbot.waitUntil(lambda: mapped.undo_stack.index() == steps + 1, timeout=3000)
    assert project.adjust[0].scale == 2.0
    mapped.undo_stack.undo()
    assert area.adjust_widgets["scale"].value() == 1.0
    flow.refresh()
    assert np.allclose(flow.engine.targets, before)


def test_canvas_size_and_position(ex):
    area, sketch = ex.sketch_area, ex.document.project.sketch
    before = [s.points.copy() for s in sketch.strokes]
    w, h = sketch.width, sketch.height
    area.canvas_w.setValue(w + 100)
    area.canvas_dx.setValue(40)
    area.apply_canvas()
    assert (sketch.width, sketch.height) == (w + 100, h)
    assert all(np.array_equal(s.points, b + (40, 0)) for s, b in zip(sketch.strokes, before,
                                                                     strict=True))
    ex.undo_stack.undo()
    assert (sketch.width, sketch.height) == (w, h)
    assert all(np.array_equal(s.points, b) for s, b in zip(sketch.strokes, before, strict=True))


def test_a_quickdraw_file_asks_which_drawing(ex, tmp_path, qtbot):
    path = tmp_path / "cats.ndjson"
    records = [{"word": w, "drawing": [[[0, 50 + k, 100], [0, 40, 0]]]}
               for k, w in enumerate(("cat", "dog", "fish"))]
    path.write_text("\n".join(json.dumps(r) for r in records) + "\n")
    ex.dialogs.answer(number=2)
    ex.projects.import_sketch(str(path))
    wait_idle(qtbot, ex)  # the import runs in the background
    asked = ex.dialogs.shown[-1]
    assert asked.kind == "number" and "holds 3 drawings" in asked.message
    sketch = ex.document.project.sketch
    assert "dog" in sketch.source and len(sketch.strokes) == 1
    assert np.array_equal(sketch.strokes[0].points, [[0, 0], [51, 40], [100, 0]])
    before = ex.undo_stack.index()
    ex.projects.import_sketch(str(path))  # no answer: Cancel, nothing changes
    wait_idle(qtbot, ex)  # the import runs in the background
    assert ex.dialogs.shown[-1].kind == "number"
    assert ex.undo_stack.index() == before and "dog" in ex.document.project.sketch.source


def test_empty_states_say_what_to_do_next(ex):
    pane, flow = ex.sketch_pane, ex.sketch_flow
    assert flow.can_map() == "Track the control points first (Track All Points)."
    assert pane.hint_text() == flow.can_map()
    ex.sketch_area.set_preview(True)
    assert "Map Points" in pane.hint_text()
    ex.sketch_area.set_preview(False)
    from livesketch.core.model import Sketch
    from livesketch.core.project_commands import ReplaceSketch

    ex.undo.push(ReplaceSketch(Sketch()))
    assert flow.can_map() == "Import or draw a drawing first."
    for tool, button in ex.sketch_area.tool_buttons.items():
        assert button.toolTip(), tool
    assert ex.sketch_area.map_button.toolTip() and ex.sketch_area.export_button.toolTip()


def test_each_layer_chooses_its_motion_when_there_are_several_videos(ex):
    import copy

    from livesketch.core.model import Motion

    area, project = ex.sketch_area, ex.document.project
    # Within the side panel (which folds away in a window as narrow as the test's).
    panel = area.panel_scroll.widget()
    assert not area.layer_motion_combo.isVisibleTo(panel)  # one video: nothing to choose
    first = project.motions[0]
    project.motions.append(Motion(1, copy.copy(first.video), []))
    ex.document.events.emit("motions")
    area.new_layer_button.click()
    assert area.layer_motion_combo.isVisibleTo(panel)
    assert area.layer_motion_combo.count() == 2
    layer = project.sketch.layer(area.layer_id)
    assert layer.motion_id == 0
    steps = ex.undo_stack.index()
    area.layer_motion_combo.setCurrentIndex(1)
    assert layer.motion_id == 1 and ex.undo_stack.index() == steps + 1
    ex.undo_stack.undo()
    assert layer.motion_id == 0 and area.layer_motion_combo.currentIndex() == 0


def test_the_rig_is_rebuilt_in_the_background_and_the_newest_edit_wins(mapped, qtbot):
    flow, area, pane = mapped.sketch_flow, mapped.sketch_area, mapped.sketch_pane
    sketch = mapped.document.project.sketch
    old = flow.engine
    old_strokes = old.geometry.n_strokes
    rebuilds = flow.rebuilds
    area.set_tool(DRAW)
    drag_path(pane, [(20.0 + 4 * k, 20.0) for k in range(10)])
    drag_path(pane, [(20.0 + 4 * k, 30.0) for k in range(10)])  # while the first builds
    assert flow.engine is old and old.ready  # the old preview stays until the new one lands
    qtbot.waitUntil(lambda: flow._building is None and not flow._stale
                    and flow.rebuilds > rebuilds, timeout=20_000)
    new = flow.engine
    assert new is not old and new.ready
    # Both new strokes are in (with the solver's samples inserted along them). Counted
    # per stroke: the old strokes' samples follow the new mesh, so the total may shrink.
    assert new.geometry.n_strokes == old_strokes + 2 == len(sketch.strokes)
    samples = np.diff(new.geometry.stroke_offsets)[-2:]
    assert all(samples >= [len(s.points) for s in sketch.strokes[-2:]])


def test_mesh_edges_lists_each_edge_once():
    from livesketch.ui.sketch_pane import mesh_edges

    # Two triangles sharing the edge 1-2: five edges, the shared one once.
    edges = mesh_edges(np.array([[0, 1, 2], [2, 1, 3]]))
    assert edges.tolist() == [[0, 1], [0, 2], [1, 2], [1, 3], [2, 3]]
    assert mesh_edges(np.zeros((0, 3), dtype=np.int64)).shape == (0, 2)


def test_the_motion_panel_counts_frames_from_1_as_the_timeline_does(ex, qtbot):
    from livesketch.core.model import MotionAdjust

    area, project = ex.sketch_area, ex.document.project
    n = project.motions[0].video.frames
    start, end = area.adjust_widgets["start"], area.adjust_widgets["end"]
    assert (start.value(), end.value()) == (1, n)  # the whole clip: frames 1 .. n
    assert (start.minimum(), end.maximum()) == (1, n)
    start.setValue(3)
    end.setValue(n - 1)
    adjust = area.current_adjust()
    assert (adjust.start, adjust.end) == (2, n - 2)  # the model counts from 0
    end.setValue(n)
    assert area.current_adjust().end == -1  # to the last frame
    project.adjust[0] = MotionAdjust(start=4, end=9)
    ex.document.events.emit("adjust")  # as a command does
    assert (start.value(), end.value()) == (5, 10)
    area.adjust_widgets["scale"].setValue(1.5)  # an edit still to be committed ...
    start.setValue(12)  # ... then a first frame after the last: refused, and the box says so
    assert (start.value(), end.value()) == (5, 10)
    assert area.adjust_widgets["scale"].value() == 1.5  # the other edit is kept
