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
        """Show ``marks``; ``label`` is the selected point's ("" when they are every
        point's), for the tooltip."""
        self.marks = marks
        self.label = label
        self._update_tip()
        self.update()

    def _update_tip(self) -> None:
        if self.label:
            tip = (f"Orange: frames where point {self.label} was not found (its place "
                   "there is estimated: check it, drag it where it drifts). Ticks: its "
                   "keyframes. N / Shift+N go to the next / previous stretch of frames "
                   "where it is not found, K / J to its next / previous keyframe.")
        else:
            tip = ("Orange: frames where points were not found (their places there are "
                   "estimated), deeper where more were. Ticks: keyframes. Select a point "
                   "to see its own. N / Shift+N go to the next / previous stretch where "
                   "a point is not found, K / J to the next / previous keyframe.")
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
        return self._x(frame, *self.frame_span())

    def _x(self, frame: int, first: float, last: float) -> float:
        n = len(self.marks.hidden)
        return first if n < 2 else first + (last - first) * frame / (n - 1)

    def frame_at(self, x: float) -> int:
        """The frame whose centre is nearest strip x (clamped to the clip)."""
        n = len(self.marks.hidden)
        if n < 2:
            return 0
        first, last = self.frame_span()
        return int(np.clip(round((x - first) / max(1e-6, last - first) * (n - 1)), 0, n - 1))

    def paintEvent(self, event) -> None:  # noqa: N802 - Qt's name
        hidden = self.marks.hidden
        n = len(hidden)
        if n == 0:
            return
        painter = QPainter(self)
        first, last = self.frame_span()  # once: style queries cost (10,000 frames)
        # A frame's cell spans half-way to its neighbours; a one-frame clip gets a
        # handle-wide cell where its one frame sits.
        cell = (last - first) / (n - 1) if n > 1 else 2 * max(1.0, first - self._left())
        h = self.height()
        # One rectangle per run of equal shares: a long clip paints its bands, not frames.
        change = np.flatnonzero(np.diff(hidden)) + 1
        for a, b in zip(np.r_[0, change], np.r_[change, n], strict=True):
            if hidden[a] <= 0:
                continue
            colour = QColor(HIDDEN)
            colour.setAlphaF(0.35 + 0.65 * float(hidden[a]))
            x0 = self._x(int(a), first, last) - cell / 2
            x1 = self._x(int(b) - 1, first, last) + cell / 2
            painter.fillRect(QRectF(x0, 2, x1 - x0, h - 4), colour)
        for f in self.marks.keyframes:
            painter.fillRect(QRectF(self._x(f, first, last) - 1.5, 0, 3, h), KEYFRAME)
        painter.end()

    def _left(self) -> float:
        """Strip x of the slider groove's left end."""
        return float(self.mapFromGlobal(self.slider.mapToGlobal(QPoint(0, 0))).x())

    def mousePressEvent(self, event) -> None:  # noqa: N802 - Qt's name
        if event.button() == Qt.MouseButton.LeftButton and len(self.marks.hidden):
            self.frame_chosen.emit(self.frame_at(event.position().x()))
