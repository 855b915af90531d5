"""Wheel and keyboard behaviour of the side panel's fields.

A field under a passing wheel (or a two-finger scroll on a touchpad) used to take the
scroll as edits: ten ticks over Offset x moved the drawing 50 units. Here a field takes
the wheel only while it has the keyboard focus (the user clicked or tapped into it, as in
Krita's and Animate's panels); otherwise the wheel scrolls the panel it sits in.
"""

from __future__ import annotations

from PySide6.QtCore import QCoreApplication, QEvent, QObject, Qt
from PySide6.QtWidgets import QAbstractSpinBox, QComboBox, QScrollArea, QSlider, QWidget

#: The kinds of field a stray wheel would change.
WHEELED = (QAbstractSpinBox, QComboBox, QSlider)


class WheelScrollsPanel(QObject):
    """Event filter: a wheel over an unfocused field scrolls ``scroll`` instead."""

    def __init__(self, scroll: QScrollArea) -> None:
        super().__init__(scroll)
        self.scroll = scroll

    def eventFilter(self, watched: QObject, event: QEvent) -> bool:  # noqa: N802 - Qt's name
        if event.type() == QEvent.Type.Wheel and isinstance(watched, QWidget) \
                and not watched.hasFocus():
            QCoreApplication.sendEvent(self.scroll.verticalScrollBar(), event)
            return True
        return False


def typed_fields(panel: QWidget, scroll: QScrollArea) -> WheelScrollsPanel:
    """Make every field of ``panel`` take typed values and leave the wheel to ``scroll``.

    Spin boxes get the keyboard on a click or tap (StrongFocus, not WheelFocus: a wheel
    must not grab the focus either), so Backspace goes to the field instead of the
    window's Delete Point shortcut; combo boxes and sliders only lose the stray wheel.
    """
    filt = WheelScrollsPanel(scroll)
    for widget in panel.findChildren(QWidget):
        if isinstance(widget, QAbstractSpinBox):
            widget.setFocusPolicy(Qt.FocusPolicy.StrongFocus)
        if isinstance(widget, WHEELED):
            widget.installEventFilter(filt)
    return filt
