"""Pointer input for mouse, pen and touch; zoom and pan; the point tool's edits; trails."""

from __future__ import annotations

import numpy as np
import pytest
from PySide6.QtCore import QPoint, QPointF, Qt
from PySide6.QtGui import QInputDevice, QPointingDevice, QTabletEvent, QWheelEvent
from PySide6.QtTest import QTest
from PySide6.QtWidgets import QApplication
from test_ui_support import (
    click,
    drag,
    keyframes_of,
    make_window,
    new_project,
    touch_point,
    wait_idle,
    widget_point,
    write_clip,
)

from livesketch.core.commands import RemoveKeyframe
from livesketch.core.model import ControlPoint, Keyframe, Track
from livesketch.ui.point_display import KEYFRAME, OCCLUDED, TRACKED, UNTRACKED, shown_position
from livesketch.ui.pointer import HIT_RADIUS, PEN, PRESS, from_tablet
from livesketch.ui.trails import trail_runs


@pytest.fixture
def window(qtbot, tmp_path):
    clip, _ = write_clip(tmp_path / "clip", n_frames=10)
    window, dialogs = make_window(qtbot, tmp_path)
    new_project(qtbot, window, clip)
    return window


def _points(window):
    return window.document.project.motions[0].points


_DEVICES: list[QPointingDevice] = []  # events point at their device: keep it alive


def _stylus() -> QPointingDevice:
    if _DEVICES:
        return _DEVICES[0]
    _DEVICES.append(QPointingDevice("test pen", 77, QInputDevice.DeviceType.Stylus,
                           QPointingDevice.PointerType.Pen,
                           QInputDevice.Capability.Position | QInputDevice.Capability.Pressure,
                           1, 2))
    return _DEVICES[0]


def _tap(pane, touch: QPointingDevice, at: QPoint) -> None:
    """One finger down and up at ``at`` (window coordinates, see ``touch_point``)."""
    QTest.touchEvent(pane, touch).press(0, at)
    QTest.touchEvent(pane, touch).release(0, at)


def _tablet(kind, pos: QPointF, pressure: float, buttons) -> QTabletEvent:
    button = Qt.MouseButton.LeftButton if kind != QTabletEvent.Type.TabletMove \
        else Qt.MouseButton.NoButton
    return QTabletEvent(kind, _stylus(), pos, pos, pressure, 0.0, 0.0, 0.0, 0.0, 0.0,
                        Qt.KeyboardModifier.NoModifier, button, buttons)


def test_a_pen_tap_adds_a_point_and_carries_its_pressure(window):
    pane = window.video_pane
    at = pane.to_widget(50.0, 40.0)
    press = _tablet(QTabletEvent.Type.TabletPress, at, 0.4, Qt.MouseButton.LeftButton)
    assert from_tablet(press, PRESS).pressure == pytest.approx(0.4)
    assert from_tablet(press, PRESS).kind == PEN
    QApplication.sendEvent(pane, press)
    QApplication.sendEvent(pane, _tablet(QTabletEvent.Type.TabletRelease, at, 0.0,
                                         Qt.MouseButton.NoButton))
    (point,) = _points(window)
    assert (point.keyframes[0].x, point.keyframes[0].y) == pytest.approx((50.0, 40.0), abs=1e-6)


def test_a_finger_tap_adds_a_point_and_hits_a_point_from_farther_away(qtbot, window):
    pane = window.video_pane
    touch = QTest.createTouchDevice()
    at = touch_point(pane, 40.0, 40.0)
    _tap(pane, touch, at)
    (point,) = _points(window)
    x, y = pane.to_scene(widget_point(pane, 40.0, 40.0))
    # QTest's synthetic touch lands within 2 px of where it was sent (plus rounding).
    tolerance = 2.5 / pane.zoom
    assert (point.keyframes[0].x, point.keyframes[0].y) == pytest.approx((x, y), abs=tolerance)
    # 32 screen px beside the point: a finger selects it, a mouse would add a new one.
    offset = QPoint(20 + int(HIT_RADIUS["mouse"]), 0)
    assert HIT_RADIUS["mouse"] + 9 < offset.x() < HIT_RADIUS["touch"] + 9
    pane.select(None)
    qtbot.wait(450)  # not a double tap
    _tap(pane, touch, at + offset)
    assert len(_points(window)) == 1 and pane.selected == point.id
    QTest.mouseClick(pane, Qt.MouseButton.LeftButton, Qt.KeyboardModifier.NoModifier,
                     widget_point(pane, 40.0, 40.0) + offset)
    assert len(_points(window)) == 2


def test_two_fingers_pinch_zoom_and_do_not_edit(window):
    pane = window.video_pane
    touch = QTest.createTouchDevice()
    zoom = pane.zoom
    a, b = QPoint(300, 250), QPoint(340, 250)
    QTest.touchEvent(pane, touch).press(0, a).press(1, b)
    QTest.touchEvent(pane, touch).move(0, a - QPoint(40, 0)).move(1, b + QPoint(40, 0))
    QTest.touchEvent(pane, touch).release(0, a - QPoint(40, 0)).release(1, b + QPoint(40, 0))
    assert pane.zoom == pytest.approx(zoom * 3.0, rel=0.05)  # fingers 40 -> 120 px apart
    assert _points(window) == []


def test_the_wheel_zooms_about_the_cursor(window):
    pane = window.video_pane
    anchor = QPointF(200.0, 150.0)
    before = pane.to_scene(anchor)
    zoom = pane.zoom
    event = QWheelEvent(anchor, pane.mapToGlobal(anchor), QPoint(0, 0), QPoint(0, 240),
                        Qt.MouseButton.NoButton, Qt.KeyboardModifier.NoModifier,
                        Qt.ScrollPhase.NoScrollPhase, False)
    QApplication.sendEvent(pane, event)
    assert pane.zoom == pytest.approx(zoom * 1.15 ** 2)
    assert pane.to_scene(anchor) == pytest.approx(before)
    # Middle-button drag pans by exactly the pointer's movement.
    start = pane.to_scene(QPointF(100, 100))
    QTest.mousePress(pane, Qt.MouseButton.MiddleButton, Qt.KeyboardModifier.NoModifier,
                     QPoint(100, 100))
    QTest.mouseMove(pane, QPoint(130, 110))
    QTest.mouseRelease(pane, Qt.MouseButton.MiddleButton, Qt.KeyboardModifier.NoModifier,
                       QPoint(130, 110))
    assert pane.to_scene(QPointF(130, 110)) == pytest.approx(start)
    assert _points(window) == []


def test_a_drag_is_one_undo_step_and_escape_cancels_one(window):
    pane = window.video_pane
    click(pane, 30.0, 30.0)
    steps = window.undo_stack.count()
    drag(pane, (30.0, 30.0), (50.0, 45.0))
    (point,) = _points(window)
    assert (point.keyframes[0].x, point.keyframes[0].y) == pytest.approx((50.0, 45.0), abs=0.5)
    assert window.undo_stack.count() == steps + 1
    window.undo_action.trigger()
    assert (point.keyframes[0].x, point.keyframes[0].y) == pytest.approx((30.0, 30.0), abs=0.5)
    keys = keyframes_of(window)
    drag(pane, (30.0, 30.0), (70.0, 60.0),
         before_release=lambda: QTest.keyClick(window, Qt.Key.Key_Escape))
    assert keyframes_of(window) == keys
    assert window.undo_stack.count() == steps + 1 and window.undo_stack.canRedo()


def test_delete_and_rename_the_selected_point(window):
    pane = window.video_pane
    click(pane, 30.0, 30.0)
    click(pane, 80.0, 60.0)
    first, second = _points(window)
    assert pane.selected == second.id
    window.dialogs.answer(text="left fin")
    QTest.mouseDClick(pane, Qt.MouseButton.LeftButton, Qt.KeyboardModifier.NoModifier,
                      widget_point(pane, 30.0, 30.0))
    assert first.name == "left fin"
    assert len(_points(window)) == 2  # a double click does not add a point
    pane.select(second.id)
    window.activateWindow()
    QTest.keyClick(window, Qt.Key.Key_Delete)
    assert [p.id for p in _points(window)] == [first.id]
    window.undo_action.trigger()
    assert [p.id for p in _points(window)] == [first.id, second.id]


def test_a_refused_edit_leaves_no_step_and_says_why(window):
    click(window.video_pane, 30.0, 30.0)
    (point,) = _points(window)
    steps = window.undo_stack.count()
    assert not window.undo.push(RemoveKeyframe(point.id, 0))
    assert window.undo_stack.count() == steps
    assert "at least one keyframe" in window.dialogs.errors()[-1].message
    assert list(point.keyframes) == [0]


def test_the_new_trail_appears_while_the_pointer_is_still_down(qtbot, window):
    pane = window.video_pane
    click(pane, 40.0, 30.0)
    window.track_all_action.trigger()
    wait_idle(qtbot, window)
    (point,) = _points(window)
    window.cursor.set(6)
    x, y = point.track.positions[6]
    seen = {}

    def hold() -> None:
        qtbot.waitUntil(lambda: point.id in pane.preview_tracks, timeout=20_000)
        seen["preview"] = pane.preview_tracks[point.id].positions.copy()
        seen["model"] = point.track.positions.copy()

    drag(pane, (x, y), (x + 5.0, y + 3.0), before_release=hold)
    preview, model_during = seen["preview"], seen["model"]
    assert np.abs(model_during[6] - (x, y)).max() < 1e-9  # the model waits for the drop
    kx, ky = pane.to_scene(widget_point(pane, x + 5.0, y + 3.0))
    assert preview[6] == pytest.approx((point.keyframes[6].x, point.keyframes[6].y), abs=0.6)
    wait_idle(qtbot, window)
    assert point.track.positions[6] == pytest.approx(
        (point.keyframes[6].x, point.keyframes[6].y))
    assert pane.preview_tracks == {}


def test_trail_runs_split_visible_and_occluded_stretches():
    visible = np.array([True, True, False, False, True, True, True])
    assert trail_runs(visible, 0, 6) == [(0, 1, False), (1, 4, True), (4, 6, False)]
    assert trail_runs(visible, 4, 6) == [(4, 6, False)]
    assert trail_runs(visible, 2, 3) == [(2, 3, True)]
    assert trail_runs(visible, 3, 3) == []


def test_shown_position_says_how_a_point_is_drawn_on_each_frame():
    point = ControlPoint(0, keyframes={2: Keyframe(2, 5.0, 6.0)})
    assert shown_position(point, 2).state == KEYFRAME
    far = shown_position(point, 7)
    assert (far.x, far.y, far.state) == (5.0, 6.0, UNTRACKED)
    point.track = Track(np.arange(8.0)[:, None].repeat(2, 1),
                        np.array([True] * 4 + [False] + [True] * 3))
    assert shown_position(point, 3) .state == TRACKED
    hidden = shown_position(point, 4)
    assert (hidden.x, hidden.y, hidden.state) == (4.0, 4.0, OCCLUDED)


def test_the_hint_line_says_what_to_do_next(qtbot, window):
    pane = window.video_pane
    assert pane.hint_text().startswith("Click (or tap) on the moving object")
    click(pane, 40.0, 30.0)
    assert pane.hint_text().startswith("Point 1 selected: drag to move")
    pane.select(None)
    assert "Track All Points" in pane.hint_text()
    window.track_all_action.trigger()
    wait_idle(qtbot, window)
    assert pane.hint_text().startswith("Trails: solid = past")


def test_each_pane_can_take_the_whole_width(window):
    video_button, sketch_button = window.maximise_buttons
    sketch_button.click()
    assert window.splitter.sizes()[0] == 0 and sketch_button.text() == "Show Both"
    sketch_button.click()
    assert min(window.splitter.sizes()) > 0 and sketch_button.text() == "Maximise"
    video_button.click()
    assert window.splitter.sizes()[1] == 0


def test_a_long_press_opens_the_point_menu_and_a_double_tap_renames(qtbot, window):
    pane = window.video_pane
    touch = QTest.createTouchDevice()
    at = touch_point(pane, 40.0, 40.0)
    _tap(pane, touch, at)
    (point,) = _points(window)
    QTest.touchEvent(pane, touch).press(0, at)
    qtbot.waitUntil(lambda: window.workflow.menu is not None, timeout=3000)
    QTest.touchEvent(pane, touch).release(0, at)
    actions = [a.text() for a in window.workflow.menu.actions() if a.text()]
    assert actions[:2] == ["Rename…", "Track this point"] and "Delete point" in actions
    assert len(_points(window)) == 1  # the long press added nothing
    window.workflow.menu.close()
    qtbot.wait(450)  # not a double tap with the press before
    window.dialogs.answer(text="tail")
    for _ in range(2):
        _tap(pane, touch, at)
    assert point.name == "tail" and len(_points(window)) == 1


def test_a_pen_drag_moves_a_point_in_one_step(window):
    pane = window.video_pane
    click(pane, 30.0, 30.0)
    steps = window.undo_stack.count()
    start, end = pane.to_widget(30.0, 30.0), pane.to_widget(55.0, 50.0)
    QApplication.sendEvent(pane, _tablet(QTabletEvent.Type.TabletPress, start, 0.7,
                                         Qt.MouseButton.LeftButton))
    for i in range(1, 6):
        p = start + (end - start) * (i / 5)
        QApplication.sendEvent(pane, _tablet(QTabletEvent.Type.TabletMove, p, 0.7,
                                             Qt.MouseButton.LeftButton))
    QApplication.sendEvent(pane, _tablet(QTabletEvent.Type.TabletRelease, end, 0.0,
                                         Qt.MouseButton.NoButton))
    (point,) = _points(window)
    # The point keeps its offset from where the pen took it (the click was rounded to px).
    # Within the rounding of the click to whole screen pixels.
    tolerance = 0.75 / pane.zoom
    assert (point.keyframes[0].x, point.keyframes[0].y) == pytest.approx((55.0, 50.0),
                                                                         abs=tolerance)
    assert window.undo_stack.count() == steps + 1
