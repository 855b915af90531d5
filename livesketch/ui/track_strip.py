"""The strip under the timeline's slider: where points were not found, and keyframes.

Orange where the marked points' tracks say they were not found (their place there is
estimated: where a drift is most likely and a drag most often needed), deeper where
more of them were; a dark tick on each keyframe. It marks the selected point alone, or
every point when none is selected (:func:`livesketch.ui.frame_marks.frame_marks`). Each
frame sits under the slider handle's centre for that frame, so a mark and the handle
line up; a press on the strip goes to the frame under it, as a press on the slider does.
"""

from __future__ import annotations

import numpy as np
from PySide6.QtCore import QPoint, QRectF, Qt, Signal
from PySide6.QtGui import QColor, QPainter
from PySide6.QtWidgets import QSlider, QStyle, QStyleOptionSlider, QWidget

from livesketch.ui.frame_marks import FrameMarks

#: Not found: the lost-point notes' orange, its opacity growing with the share of points.
HIDDEN = QColor(230, 120, 20)
KEYFRAME = QColor(30, 40, 90)
STRIP_HEIGHT = 10


class TrackStrip(QWidget):
    """Paints :class:`FrameMarks` aligned with ``slider``'s frames."""

    frame_chosen = Signal(int)

    def __init__(self, slider: QSlider, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.slider = slider
        self.marks = FrameMarks(np.zeros(0), (), 0)
        self.label = ""  # the selected point's label, "" for all points
        self.setFixedHeight(STRIP_HEIGHT)
        self._update_tip()

    def set_marks(self, marks: FrameMarks, label: str = "") -> None:
        self.marks = marks
        self.label = label
        self._update_tip()
        self.update()

    def _update_tip(self) -> None:
        if self.label:
            tip = (f"Orange: frames where point {self.label} was not found (its place "
                   "there is estimated: check it, drag it where it drifts). Ticks: its "
                   "keyframes. N / Shift+N go to the next / previous stretch not found, "
                   "K / J to the next / previous keyframe.")
        else:
            tip = ("Orange: frames where points were not found (their places there are "
                   "estimated), deeper where more were. Ticks: keyframes. Select a point "
                   "to see its own. N / Shift+N, K / J go to them.")
        self.setToolTip(tip)

    def frame_span(self) -> tuple[float, float]:
        """Strip x of the handle's centre on the first and on the last frame."""
        option = QStyleOptionSlider()
        option.initFrom(self.slider)
        option.orientation = self.slider.orientation()
        option.minimum, option.maximum = self.slider.minimum(), self.slider.maximum()
        option.sliderPosition = option.sliderValue = self.slider.value()
        style = self.slider.style()
        cc = QStyle.ComplexControl.CC_Slider
        groove = style.subControlRect(cc, option, QStyle.SubControl.SC_SliderGroove,
                                      self.slider)
        handle = style.subControlRect(cc, option, QStyle.SubControl.SC_SliderHandle,
                                      self.slider)
        # The handle's centre travels from half a handle in to half a handle short.
        first = groove.x() + handle.width() / 2
        last = groove.x() + groove.width() - handle.width() / 2
        offset = self.mapFromGlobal(self.slider.mapToGlobal(QPoint(0, 0))).x()
        return first + offset, last + offset

    def frame_x(self, frame: int) -> float:
        """Strip x of ``frame``'s centre."""
        n = len(self.marks.hidden)
        first, last = self.frame_span()
        return first if n < 2 else first + (last - first) * frame / (n - 1)

    def frame_at(self, x: float) -> int:
        """The frame whose centre is nearest strip x (clamped to the clip)."""
        n = len(self.marks.hidden)
        if n < 2:
            return 0
        first, last = self.frame_span()
        return int(np.clip(round((x - first) / max(1e-6, last - first) * (n - 1)), 0, n - 1))

    def paintEvent(self, event) -> None:  # noqa: N802 - Qt's name
        n = len(self.marks.hidden)
        if n == 0:
            return
        painter = QPainter(self)
        first, last = self.frame_span()
        cell = (last - first) / (n - 1) if n > 1 else float(self.width())
        h = self.height()
        for f in np.flatnonzero(self.marks.hidden > 0):
            colour = QColor(HIDDEN)
            colour.setAlphaF(0.35 + 0.65 * float(self.marks.hidden[f]))
            # Neighbouring frames' cells meet: a run of hidden frames reads as one band.
            painter.fillRect(QRectF(self.frame_x(int(f)) - cell / 2, 2, cell, h - 4), colour)
        for f in self.marks.keyframes:
            painter.fillRect(QRectF(self.frame_x(f) - 1.5, 0, 3, h), KEYFRAME)
        painter.end()

    def mousePressEvent(self, event) -> None:  # noqa: N802 - Qt's name
        if event.button() == Qt.MouseButton.LeftButton and len(self.marks.hidden):
            self.frame_chosen.emit(self.frame_at(event.position().x()))
