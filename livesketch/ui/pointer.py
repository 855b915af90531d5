"""One pointer-event type for mouse, pen and touch, so every tool works with a finger.

Panes turn QMouseEvent, QTabletEvent and single-finger QTouchEvent into
:class:`PointerEvent` and hand that to their tool; tools never see Qt's event classes.
Touch gets larger hit targets (a fingertip covers about 7 mm, roughly 40 px).
"""

from __future__ import annotations

from dataclasses import dataclass

from PySide6.QtCore import QPointF, Qt
from PySide6.QtGui import QMouseEvent, QPointingDevice, QTabletEvent

MOUSE = "mouse"
PEN = "pen"
TOUCH = "touch"

PRESS = "press"
MOVE = "move"
RELEASE = "release"
CANCEL = "cancel"

#: Hit radius in screen pixels by device: a finger needs a large target.
HIT_RADIUS = {MOUSE: 12.0, PEN: 12.0, TOUCH: 26.0}


@dataclass(frozen=True)
class PointerEvent:
    """A press, move, release or cancel of the mouse, a pen or one finger.

    Attributes
    ----------
    phase : str
        ``"press"``, ``"move"``, ``"release"`` or ``"cancel"`` (touch cancelled, Escape).
    pos : QPointF
        Position in the pane's widget coordinates.
    kind : str
        ``"mouse"``, ``"pen"`` or ``"touch"``.
    pressure : float
        0-1; 1 for the mouse and touch, the pen's pressure for a pen.
    secondary : bool
        Right button / pen barrel button (opens the context menu instead of editing).
    double : bool
        A double click or double tap.
    """

    phase: str
    pos: QPointF
    kind: str = MOUSE
    pressure: float = 1.0
    secondary: bool = False
    double: bool = False

    @property
    def hit_radius(self) -> float:
        """How far (screen pixels) from a target this pointer still hits it."""
        return HIT_RADIUS[self.kind]


def _device_kind(device: QPointingDevice | None) -> str:
    if device is None:
        return MOUSE
    kind = device.type()
    if kind == QPointingDevice.DeviceType.TouchScreen:
        return TOUCH
    if kind in (QPointingDevice.DeviceType.Stylus, QPointingDevice.DeviceType.Airbrush,
                QPointingDevice.DeviceType.Puck):
        return PEN
    return MOUSE


def from_mouse(event: QMouseEvent, phase: str, double: bool = False) -> PointerEvent:
    """A pointer event from a mouse event (synthesised ones keep the device they came from)."""
    button = event.button() if phase != MOVE else Qt.MouseButton.NoButton
    secondary = button == Qt.MouseButton.RightButton
    return PointerEvent(phase, event.position(), _device_kind(event.pointingDevice()), 1.0,
                        secondary, double)


def from_tablet(event: QTabletEvent, phase: str) -> PointerEvent:
    """A pointer event from a pen; the barrel button counts as secondary."""
    secondary = bool(event.buttons() & Qt.MouseButton.RightButton)
    pressure = float(event.pressure()) if event.pressure() > 0 or phase == RELEASE else 1.0
    return PointerEvent(phase, event.position(), PEN, pressure, secondary)


def from_touch_point(pos: QPointF, phase: str) -> PointerEvent:
    """A pointer event from one finger."""
    return PointerEvent(phase, QPointF(pos), TOUCH, 1.0)
