"""Trajectories drawn as trails: the past solid, the future faint, occlusions dashed.

:func:`trail_runs` splits a window of a track into runs of consecutive segments that are
drawn alike; it is plain numpy so a test can check it without painting.
"""

from __future__ import annotations

import numpy as np
from PySide6.QtCore import QPointF, Qt
from PySide6.QtGui import QColor, QPainter, QPen, QPolygonF

#: Frames of trail shown before and after the current frame.
TRAIL_FRAMES = 40


def trail_runs(visible: np.ndarray, start: int, stop: int) -> list[tuple[int, int, bool]]:
    """Runs of segments ``k -> k+1`` over frames ``start .. stop`` alike in visibility.

    Parameters
    ----------
    visible : ndarray of bool, shape (T,)
        Visibility per frame.
    start, stop : int
        First and last frame of the window (inclusive), ``0 <= start <= stop < T``.

    Returns
    -------
    list of (first, last, occluded)
        Each run covers frames ``first .. last`` (``last > first``); ``occluded`` is True
        when a segment touches an occluded frame, and the run is drawn dashed.
    """
    if stop <= start:
        return []
    seg_occluded = ~(visible[start:stop] & visible[start + 1 : stop + 1])  # (stop - start,)
    change = np.flatnonzero(np.diff(seg_occluded.astype(np.int8))) + 1
    bounds = np.concatenate(([0], change, [len(seg_occluded)]))
    return [(start + int(a), start + int(b), bool(seg_occluded[a]))
            for a, b in zip(bounds[:-1], bounds[1:], strict=True)]


def draw_trail(painter: QPainter, positions: np.ndarray, visible: np.ndarray, frame: int,
               color: QColor, scale: float) -> None:
    """Draw the trail of one track around ``frame`` in scene coordinates.

    Parameters
    ----------
    positions : ndarray, shape (T, 2)
    visible : ndarray of bool, shape (T,)
    frame : int
        The current frame: the past ends here, the future starts here.
    color : QColor
        The point's colour.
    scale : float
        The view's zoom, so lines keep their on-screen width.
    """
    n = len(positions)
    if n < 2:
        return
    frame = min(max(frame, 0), n - 1)
    windows = ((max(0, frame - TRAIL_FRAMES), frame, True),
               (frame, min(n - 1, frame + TRAIL_FRAMES), False))
    for start, stop, past in windows:
        for first, last, occluded in trail_runs(visible, start, stop):
            pen_color = QColor(color)
            pen_color.setAlphaF(0.95 if past else 0.45)
            pen = QPen(pen_color, (2.5 if past else 1.6) / scale)
            pen.setCapStyle(Qt.PenCapStyle.RoundCap)
            if occluded:
                pen.setStyle(Qt.PenStyle.DashLine)
            painter.setPen(pen)
            pts = positions[first : last + 1]
            painter.drawPolyline(QPolygonF([QPointF(x, y) for x, y in pts]))
