"""The strip under the timeline's slider: where points were not found, and keyframes.

Orange where the marked points' tracks say they were not found (their place there is
estimated: where a drift is most likely and a drag most often needed), deeper where
more of them were; a dark tick on each keyframe. It marks the selected point alone, or
every point when none is selected (:func:`livesketch.ui.frame_marks.frame_marks`). Each
frame sits under the slider handle's centre for that frame, so a mark and the handle
line up; a press on the strip goes to the frame under it, as a press on the slider does.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from PySide6.QtCore import QPoint, QRectF, Qt, Signal
from PySide6.QtGui import QColor, QPainter
from PySide6.QtWidgets import QWidget

from livesketch.ui.frame_marks import FrameMarks

if TYPE_CHECKING:  # the timeline holds both: no import of it at run time
    from livesketch.ui.timeline import FrameSlider

#: Not found: the lost-point notes' orange, its opacity growing with the share of points.
HIDDEN = QColor(230, 120, 20)
KEYFRAME = QColor(30, 40, 90)
STRIP_HEIGHT = 10


class TrackStrip(QWidget):
    """Paints :class:`FrameMarks` aligned with ``slider``'s frames
    (:meth:`FrameSlider.value_x`)."""

    frame_chosen = Signal(int)

    def __init__(self, slider: FrameSlider, parent: QWidget | None = None) -> None:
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

    def _offset(self) -> float:
        """Strip x of the slider's x = 0 (they share a column, maybe not an origin)."""
        return float(self.mapFromGlobal(self.slider.mapToGlobal(QPoint(0, 0))).x())

    def frame_x(self, frame: int) -> float:
        """Strip x of ``frame``'s centre: under the slider handle's centre there."""
        return self.slider.value_x(frame) + self._offset()

    def frame_at(self, x: float) -> int:
        """The frame whose centre is nearest strip x (clamped to the clip)."""
        return self.slider.value_at(x - self._offset())

    def paintEvent(self, event) -> None:  # noqa: N802 - Qt's name
        hidden = self.marks.hidden
        n = len(hidden)
        if n == 0:
            return
        # The style's rectangles once per paint, and every frame's x in one numpy call.
        travel, offset = self.slider.travel(), self._offset()
        _, span, handle_width, _ = travel
        xs = self.slider.value_xs(np.arange(n), travel) + offset  # (n,)
        # A frame's cell spans half-way to its neighbours; a one-frame clip's is the
        # handle's width.
        cell = span / (n - 1) if n > 1 else float(handle_width)
        if cell < 1:
            # More frames than pixels: each pixel column shows the most hidden of its
            # frames, so a paint costs the strip's width, not the clip's length.
            cols = np.floor(xs)
            firsts = np.flatnonzero(np.r_[True, np.diff(cols) != 0])
            shares = np.maximum.reduceat(hidden, firsts)
            lefts = cols[firsts]
            rights = lefts + 1
        else:
            shares, lefts, rights = hidden, xs - cell / 2, xs + cell / 2
        painter = QPainter(self)
        h = self.height()
        # One rectangle per run of equal shares: bands, not frames.
        change = np.flatnonzero(np.diff(shares)) + 1
        for a, b in zip(np.r_[0, change], np.r_[change, len(shares)], strict=True):
            if shares[a] <= 0:
                continue
            colour = QColor(HIDDEN)
            colour.setAlphaF(0.35 + 0.65 * float(shares[a]))
            painter.fillRect(QRectF(lefts[a], 2, rights[b - 1] - lefts[a], h - 4), colour)
        for f in self.marks.keyframes:
            painter.fillRect(QRectF(xs[f] - 1.5, 0, 3, h), KEYFRAME)
        painter.end()

    def mousePressEvent(self, event) -> None:  # noqa: N802 - Qt's name
        if event.button() == Qt.MouseButton.LeftButton and len(self.marks.hidden):
            self.frame_chosen.emit(self.frame_at(event.position().x()))
