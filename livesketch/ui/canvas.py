"""A pane that shows content in scene coordinates with zoom (wheel, pinch) and pan.

Subclasses draw in scene coordinates (video pixels or sketch units) in
:meth:`Canvas.paint_scene` and receive every mouse, pen and one-finger touch input as a
:class:`~livesketch.ui.pointer.PointerEvent` in :meth:`Canvas.pointer_event`. Two fingers
pinch-zoom and pan; the wheel zooms about the cursor; the middle button (or Shift + drag)
pans. The view is fitted to the content until the user zooms or pans.
"""

from __future__ import annotations

import math
import time

from PySide6.QtCore import QEvent, QPointF, QRectF, Qt, QTimer, Signal
from PySide6.QtGui import (
    QColor,
    QEventPoint,
    QMouseEvent,
    QNativeGestureEvent,
    QPainter,
    QTabletEvent,
    QTouchEvent,
    QTransform,
    QWheelEvent,
)
from PySide6.QtWidgets import QWidget

from livesketch.ui.pointer import (
    CANCEL,
    MOVE,
    PRESS,
    RELEASE,
    TOUCH,
    PointerEvent,
    from_mouse,
    from_tablet,
    from_touch_point,
)

MIN_ZOOM, MAX_ZOOM = 0.05, 40.0
LONG_PRESS_MS = 600
#: A finger that moves farther than this (px) is dragging, not long-pressing or tapping.
TAP_SLOP = 12.0
BACKGROUND = QColor("#2b2b2b")
FIT_MARGIN = 12.0


DOUBLE_TAP_S = 0.4


def _distance(a: QPointF, b: QPointF) -> float:
    return math.hypot(a.x() - b.x(), a.y() - b.y())


class Canvas(QWidget):
    """Zoomable, pannable view of a ``scene_size`` content, with unified pointer input.

    Signals
    -------
    hint_changed(text)
        :meth:`hint_text` says something else (shown on a strip under the pane, see
        :mod:`livesketch.ui.hint_bar`, not over the picture).
    """

    hint_changed = Signal(str)

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self._hint = None
        self.setAttribute(Qt.WidgetAttribute.WA_AcceptTouchEvents, True)
        self.setAttribute(Qt.WidgetAttribute.WA_OpaquePaintEvent, True)
        self.setMouseTracking(True)
        self.setFocusPolicy(Qt.FocusPolicy.ClickFocus)
        self.setMinimumSize(160, 120)
        self._scene_w = 0.0
        self._scene_h = 0.0
        self._scale = 1.0
        self._offset = QPointF(0.0, 0.0)
        self._fitted = True  # keep fitting on resize until the user zooms or pans
        self._pan_from: QPointF | None = None
        self._pinch: tuple[float, QPointF, float, QPointF] | None = None
        self._finger_down = False
        self._pen_down = False
        # A finger has no right button or double click: a long press opens the menu and
        # two quick taps count as a double click.
        self._long_press = QTimer(self)
        self._long_press.setSingleShot(True)
        self._long_press.setInterval(LONG_PRESS_MS)
        self._long_press.timeout.connect(self._long_pressed)
        self._press_pos = QPointF()
        self._last_tap: tuple[float, QPointF] | None = None
        self._swallow_touch = False

    # -------------------------------------------------------------- view transform
    def set_scene_size(self, width: float, height: float) -> None:
        changed = (width, height) != (self._scene_w, self._scene_h)
        self._scene_w, self._scene_h = float(width), float(height)
        if changed:
            self.fit()

    def has_scene(self) -> bool:
        return self._scene_w > 0 and self._scene_h > 0

    def scene_rect(self) -> QRectF:
        """The content's bounds; pixel centres sit on integers, so pixels span +-0.5."""
        return QRectF(-0.5, -0.5, self._scene_w, self._scene_h)

    def fit(self) -> None:
        """Show the whole content, centred."""
        self._fitted = True
        if not self.has_scene() or self.width() <= 0 or self.height() <= 0:
            self.update()
            return
        r = self.scene_rect()
        s = min((self.width() - 2 * FIT_MARGIN) / r.width(),
                (self.height() - 2 * FIT_MARGIN) / r.height())
        self._scale = max(MIN_ZOOM, min(MAX_ZOOM, s))
        s = self._scale
        self._offset = QPointF((self.width() - r.width() * s) / 2 - r.left() * s,
                               (self.height() - r.height() * s) / 2 - r.top() * s)
        self.update()

    @property
    def zoom(self) -> float:
        return self._scale

    def transform(self) -> QTransform:
        """Scene to widget."""
        return QTransform(self._scale, 0, 0, self._scale, self._offset.x(), self._offset.y())

    def to_scene(self, pos: QPointF) -> tuple[float, float]:
        return ((pos.x() - self._offset.x()) / self._scale,
                (pos.y() - self._offset.y()) / self._scale)

    def to_widget(self, x: float, y: float) -> QPointF:
        return QPointF(x * self._scale + self._offset.x(), y * self._scale + self._offset.y())

    def zoom_about(self, factor: float, anchor: QPointF) -> None:
        """Multiply the zoom by ``factor`` keeping the scene point under ``anchor`` still."""
        new = max(MIN_ZOOM, min(MAX_ZOOM, self._scale * factor))
        sx, sy = self.to_scene(anchor)
        self._scale = new
        self._offset = QPointF(anchor.x() - sx * new, anchor.y() - sy * new)
        self._fitted = False
        self.update()

    def pan_by(self, delta: QPointF) -> None:
        self._offset += delta
        self._fitted = False
        self.update()

    def resizeEvent(self, event) -> None:  # noqa: N802 - Qt's name
        if self._fitted:
            self.fit()
        super().resizeEvent(event)

    # -------------------------------------------------------------- painting
    def paintEvent(self, event) -> None:  # noqa: N802
        painter = QPainter(self)
        painter.fillRect(self.rect(), BACKGROUND)
        painter.setRenderHint(QPainter.RenderHint.Antialiasing, True)
        painter.save()
        painter.setTransform(self.transform())
        self.paint_scene(painter)
        painter.restore()
        self.paint_overlay(painter)
        painter.end()
        self._publish_hint()

    def hint_text(self) -> str:
        """One line telling a newcomer what to do next ("" for none)."""
        return ""

    def _publish_hint(self) -> None:
        # Every change a hint can follow repaints the pane: checked once per paint.
        text = self.hint_text()
        if text != self._hint:
            self._hint = text
            self.hint_changed.emit(text)

    def paint_scene(self, painter: QPainter) -> None:
        """Draw the content; the painter maps scene coordinates to the widget."""

    def paint_overlay(self, painter: QPainter) -> None:
        """Draw on top in widget coordinates (labels that keep their size when zooming)."""

    def pointer_event(self, event: PointerEvent) -> None:
        """A mouse, pen or one-finger input for the pane's tool."""

    # -------------------------------------------------------------- mouse and pen
    def _starts_pan(self, event: QMouseEvent) -> bool:
        return event.button() == Qt.MouseButton.MiddleButton or (
            event.button() == Qt.MouseButton.LeftButton
            and event.modifiers() & Qt.KeyboardModifier.ShiftModifier)

    def mousePressEvent(self, event: QMouseEvent) -> None:  # noqa: N802
        if self._pen_down or self._finger_down:
            return  # the same contact already arrived as a tablet or touch event
        if self._starts_pan(event):
            self._pan_from = event.position()
            self.setCursor(Qt.CursorShape.ClosedHandCursor)
            return
        self.pointer_event(from_mouse(event, PRESS))

    def mouseDoubleClickEvent(self, event: QMouseEvent) -> None:  # noqa: N802
        if not (self._pen_down or self._finger_down):
            self.pointer_event(from_mouse(event, PRESS, double=True))

    def mouseMoveEvent(self, event: QMouseEvent) -> None:  # noqa: N802
        if self._pan_from is not None:
            self.pan_by(event.position() - self._pan_from)
            self._pan_from = event.position()
            return
        if not (self._pen_down or self._finger_down):
            self.pointer_event(from_mouse(event, MOVE))

    def mouseReleaseEvent(self, event: QMouseEvent) -> None:  # noqa: N802
        if self._pan_from is not None:
            self._pan_from = None
            self.unsetCursor()
            return
        if not (self._pen_down or self._finger_down):
            self.pointer_event(from_mouse(event, RELEASE))

    def tabletEvent(self, event: QTabletEvent) -> None:  # noqa: N802
        kind = event.type()
        if kind == QEvent.Type.TabletPress:
            self._pen_down = True
            self.pointer_event(from_tablet(event, PRESS))
        elif kind == QEvent.Type.TabletMove:
            self.pointer_event(from_tablet(event, MOVE))
        elif kind == QEvent.Type.TabletRelease:
            self._pen_down = False
            self.pointer_event(from_tablet(event, RELEASE))
        event.accept()  # keeps Qt from sending the same stroke again as mouse events

    def wheelEvent(self, event: QWheelEvent) -> None:  # noqa: N802
        steps = event.angleDelta().y() / 120.0
        if steps:
            self.zoom_about(1.15 ** steps, event.position())
        event.accept()

    # -------------------------------------------------------------- touch
    def event(self, event: QEvent) -> bool:
        kind = event.type()
        if kind in (QEvent.Type.TouchBegin, QEvent.Type.TouchUpdate, QEvent.Type.TouchEnd,
                    QEvent.Type.TouchCancel):
            self._touch(event)
            event.accept()  # accepted touch is not delivered again as mouse events
            return True
        if kind == QEvent.Type.NativeGesture:
            self._native_gesture(event)
            return True
        return super().event(event)

    def _touch(self, event: QTouchEvent) -> None:
        points = list(event.points())
        kind = event.type()
        if kind == QEvent.Type.TouchCancel:
            self._long_press.stop()
            if self._finger_down:
                self.pointer_event(PointerEvent(CANCEL, QPointF(), "touch"))
            self._finger_down = False
            self._pinch = None
            return
        active = [p for p in points if p.state() != QEventPoint.State.Released]
        if len(active) >= 2 or self._pinch is not None:
            self._long_press.stop()
            if self._finger_down:  # a second finger turns an edit into a pinch
                self.pointer_event(PointerEvent(CANCEL, QPointF(), "touch"))
                self._finger_down = False
            self._pinch_step(active)
            if kind == QEvent.Type.TouchEnd or not active:
                self._pinch = None
            return
        if not points:
            return
        p = points[0]
        pos = p.position()
        if kind == QEvent.Type.TouchBegin:
            now = time.monotonic()
            last = self._last_tap
            double = (last is not None and now - last[0] < DOUBLE_TAP_S
                      and _distance(pos, last[1]) < 2 * TAP_SLOP)
            self._last_tap = None if double else (now, QPointF(pos))
            self._finger_down = True
            self._swallow_touch = False
            self._press_pos = QPointF(pos)
            self._long_press.start()
            self.pointer_event(PointerEvent(PRESS, QPointF(pos), TOUCH, double=double))
        elif kind == QEvent.Type.TouchEnd or p.state() == QEventPoint.State.Released:
            self._long_press.stop()
            if self._finger_down and not self._swallow_touch:
                self.pointer_event(from_touch_point(pos, RELEASE))
            self._finger_down = False
        elif self._finger_down and not self._swallow_touch:
            if _distance(pos, self._press_pos) > TAP_SLOP:
                self._long_press.stop()
                self._last_tap = None
            self.pointer_event(from_touch_point(pos, MOVE))

    def _long_pressed(self) -> None:
        if not self._finger_down:
            return
        # The press becomes a "right click": drop what it started, open the menu.
        self.pointer_event(PointerEvent(CANCEL, QPointF(), TOUCH))
        self._swallow_touch = True
        self._last_tap = None
        self.pointer_event(PointerEvent(PRESS, QPointF(self._press_pos), TOUCH, secondary=True))

    def _pinch_step(self, active: list) -> None:
        if len(active) < 2:
            self._pinch = None
            return
        a, b = active[0].position(), active[1].position()
        centre = (a + b) / 2
        dist = max(1.0, math.hypot(a.x() - b.x(), a.y() - b.y()))
        if self._pinch is None:
            self._pinch = (dist, centre, self._scale, self._offset)
            return
        dist0, centre0, scale0, offset0 = self._pinch
        # Scene point under the starting centre follows the fingers' centre.
        sx, sy = ((centre0.x() - offset0.x()) / scale0, (centre0.y() - offset0.y()) / scale0)
        new = max(MIN_ZOOM, min(MAX_ZOOM, scale0 * dist / dist0))
        self._scale = new
        self._offset = QPointF(centre.x() - sx * new, centre.y() - sy * new)
        self._fitted = False
        self.update()

    def _native_gesture(self, event: QNativeGestureEvent) -> None:
        if event.gestureType() == Qt.NativeGestureType.ZoomNativeGesture:
            self.zoom_about(1.0 + event.value(), event.position())
        event.accept()
