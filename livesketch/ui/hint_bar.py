"""The next-step hint under a pane, on its own strip, with a button that closes it.

The hint used to be painted over the bottom of the pane: after Map Points its notes
covered the bottom third of the drawing (where the feet are) and could not be closed.
On its own strip it never covers the picture; closed, it stays closed until it says
something else.
"""

from __future__ import annotations

from PySide6.QtCore import Qt
from PySide6.QtWidgets import QHBoxLayout, QLabel, QToolButton, QVBoxLayout, QWidget


class HintBar(QWidget):
    """Shows ``pane.hint_changed`` texts; the × hides the one shown."""

    def __init__(self, pane, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.setObjectName("hint_bar")
        self.setStyleSheet("#hint_bar { background: #3a3a3a; } QLabel { color: #f0f0f0; }")
        self.setAttribute(Qt.WidgetAttribute.WA_StyledBackground, True)
        self.label = QLabel()
        self.label.setWordWrap(True)
        self.label.setTextInteractionFlags(Qt.TextInteractionFlag.TextSelectableByMouse)
        self.close_button = QToolButton()
        self.close_button.setText("×")
        self.close_button.setToolTip("Hide this hint (a new one shows again)")
        self.close_button.setMinimumSize(30, 26)
        self.close_button.setFocusPolicy(Qt.FocusPolicy.NoFocus)
        self.close_button.clicked.connect(self.dismiss)
        row = QHBoxLayout(self)
        row.setContentsMargins(8, 2, 2, 2)
        row.addWidget(self.label, 1)
        row.addWidget(self.close_button, 0, Qt.AlignmentFlag.AlignTop)
        self.dismissed = ""
        self.hide()
        pane.hint_changed.connect(self.show_hint)

    def show_hint(self, text: str) -> None:
        self.label.setText(text)
        if text != self.dismissed:
            self.dismissed = ""
        self.setVisible(bool(text) and not self.dismissed)

    def dismiss(self) -> None:
        self.dismissed = self.label.text()
        self.hide()


def with_hint_bar(pane) -> QWidget:
    """``pane`` over its hint strip, in one widget (``pane.hint_bar`` is the strip)."""
    box = QWidget()
    column = QVBoxLayout(box)
    column.setContentsMargins(0, 0, 0, 0)
    column.setSpacing(0)
    column.addWidget(pane, 1)
    pane.hint_bar = HintBar(pane)
    column.addWidget(pane.hint_bar)
    return box
