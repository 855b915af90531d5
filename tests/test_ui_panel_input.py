"""Typing, the wheel and taps in the panels (issue 16, item 3)."""

from __future__ import annotations

import pytest
from PySide6.QtCore import QPoint, QPointF, Qt
from PySide6.QtGui import QColor, QWheelEvent
from PySide6.QtTest import QTest
from PySide6.QtWidgets import QApplication, QStyle, QStyleOptionSlider
from test_ui_support import make_window, new_project, touch_point, widget_point, write_clip


@pytest.fixture
def window(qtbot, tmp_path):
    clip, _ = write_clip(tmp_path / "clip", n_frames=60)
    window, _dialogs = make_window(qtbot, tmp_path)
    new_project(qtbot, window, clip)
    window.activateWindow()
    qtbot.waitActive(window)
    return window


def _add_point(window, x=40.0, y=40.0):
    pane = window.video_pane
    QTest.mouseClick(pane, Qt.MouseButton.LeftButton, Qt.KeyboardModifier.NoModifier,
                     widget_point(pane, x, y))
    return window.document.project.motions[0].points


def _type_into(field, text: str) -> None:
    """Click into a field as a user does, select what it holds, type, press Return."""
    edit = field.lineEdit()
    QTest.mouseClick(edit, Qt.MouseButton.LeftButton, Qt.KeyboardModifier.NoModifier,
                     edit.rect().center())
    target = QApplication.focusWidget() or field
    QTest.keyClick(target, Qt.Key.Key_A, Qt.KeyboardModifier.ControlModifier)
    QTest.keyClicks(target, text)
    QTest.keyClick(target, Qt.Key.Key_Return)


def test_the_motion_and_canvas_fields_take_typed_values(qtbot, window):
    points = _add_point(window)
    assert window.video_pane.selected == points[0].id
    area = window.sketch_area
    speed = area.adjust_widgets["speed"]
    _type_into(speed, "2")
    assert speed.value() == pytest.approx(2.0)
    area.commit_adjust()
    assert window.document.project.adjust[0].speed == pytest.approx(2.0)
    # A Backspace meant for the field edits the field; the selected point stays.
    QTest.keyClick(QApplication.focusWidget(), Qt.Key.Key_Backspace)
    assert len(window.document.project.motions[0].points) == 1
    assert QApplication.focusWidget() in (speed, speed.lineEdit())
    _type_into(area.canvas_w, "300")
    assert area.canvas_w.value() == 300


def _wheel(widget, ticks: int) -> None:
    at = QPointF(widget.rect().center())
    for _ in range(abs(ticks)):
        event = QWheelEvent(at, widget.mapToGlobal(at), QPoint(0, 0),
                            QPoint(0, -120 if ticks > 0 else 120), Qt.MouseButton.NoButton,
                            Qt.KeyboardModifier.NoModifier, Qt.ScrollPhase.NoScrollPhase, False)
        QApplication.sendEvent(widget, event)


def test_the_wheel_over_the_panel_scrolls_it_and_leaves_the_fields_alone(qtbot, window):
    _add_point(window)
    area = window.sketch_area
    window.resize(1000, 520)  # short enough that the panel scrolls
    qtbot.waitUntil(lambda: area.panel_scroll.verticalScrollBar().maximum() > 0)
    offset = area.adjust_widgets["offset_x"]
    bar = area.panel_scroll.verticalScrollBar()
    before = bar.value()
    _wheel(offset, 10)
    assert offset.value() == 0.0  # ten ticks set it to -50 before
    assert bar.value() > before  # the panel scrolled instead
    # A field the user is in takes the wheel, as in any editor.
    offset.setFocus()
    qtbot.waitUntil(offset.hasFocus)
    _wheel(offset, -2)
    assert offset.value() == pytest.approx(10.0)


def _slider_x(slider, value: int) -> int:
    option = QStyleOptionSlider()
    slider.initStyleOption(option)
    style = slider.style()
    groove = style.subControlRect(QStyle.ComplexControl.CC_Slider, option,
                                  QStyle.SubControl.SC_SliderGroove, slider)
    handle = style.subControlRect(QStyle.ComplexControl.CC_Slider, option,
                                  QStyle.SubControl.SC_SliderHandle, slider)
    span = groove.width() - handle.width()
    return groove.x() + handle.width() // 2 + QStyle.sliderPositionFromValue(
        slider.minimum(), slider.maximum(), value, span)


def test_a_tap_on_the_timeline_goes_to_the_frame_tapped(qtbot, window):
    slider = window.timeline.slider
    y = slider.height() // 2
    QTest.mouseClick(slider, Qt.MouseButton.LeftButton, Qt.KeyboardModifier.NoModifier,
                     QPoint(_slider_x(slider, 40), y))
    assert abs(window.cursor.frame - 40) <= 1  # it paged 10 frames (to 10) before
    touch = QTest.createTouchDevice()
    at = slider.mapTo(slider.window(), QPoint(_slider_x(slider, 15), y))
    QTest.touchEvent(slider, touch).press(0, at)
    QTest.touchEvent(slider, touch).release(0, at)
    qtbot.waitUntil(lambda: abs(window.cursor.frame - 15) <= 1)


def test_a_tap_beside_a_point_selects_it_shows_it_and_says_so(qtbot, window):
    points = _add_point(window)
    pane = window.video_pane
    pane.select(None)
    window.statusBar().clearMessage()
    at = widget_point(pane, 40.0, 40.0) + QPoint(16, 0)
    QTest.mouseClick(pane, Qt.MouseButton.LeftButton, Qt.KeyboardModifier.NoModifier, at)
    assert len(points) == 1 and pane.selected == points[0].id
    message = window.statusBar().currentMessage()
    assert message.startswith("Point 1 selected") and "farther" in message
    # The selection ring, drawn around the marker, is there to see.
    image = pane.grab().toImage()
    centre = widget_point(pane, 40.0, 40.0)
    ring = [image.pixelColor(centre + QPoint(dx, dy)) for dx, dy in
            ((15, 0), (-15, 0), (0, 15), (0, -15))]
    want = QColor("#ffd400")
    assert all(abs(c.red() - want.red()) + abs(c.green() - want.green())
               + abs(c.blue() - want.blue()) < 60 for c in ring)
    touch = QTest.createTouchDevice()
    pane.select(None)
    qtbot.wait(450)
    finger = touch_point(pane, 40.0, 40.0) + QPoint(24, 0)
    QTest.touchEvent(pane, touch).press(0, finger)
    QTest.touchEvent(pane, touch).release(0, finger)
    assert pane.selected == points[0].id and len(points) == 1
    assert window.statusBar().currentMessage().startswith("Point 1 selected")
