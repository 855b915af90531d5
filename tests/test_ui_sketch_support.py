"""Helpers for the sketch-side app tests (no tests here)."""

from __future__ import annotations

import numpy as np
from PySide6.QtCore import Qt
from PySide6.QtTest import QTest
from test_ui_support import make_window, wait_idle

from livesketch.ui.app import example_document
from livesketch.ui.stroke_geometry import segment_distances


def example_window(qtbot, tmp_path, track: bool = True):
    """The bundled example in a window; tracked (one undo step) when ``track``."""
    document, video = example_document()
    window, dialogs = make_window(qtbot, tmp_path, document, video)
    if track:
        window.track_all_action.trigger()
        wait_idle(qtbot, window, timeout=120_000)
        assert all(p.track is not None for p in document.project.motions[0].points)
    return window, dialogs


def map_points(qtbot, window) -> None:
    window.sketch_area.map_button.click()
    qtbot.waitUntil(lambda: not window.sketch_flow.mapping, timeout=60_000)
    window.sketch_flow.refresh()


def drag_path(pane, points, release: bool = True) -> None:
    """Press at the first scene point, move through the others, release at the last."""
    widget = [pane.to_widget(float(x), float(y)).toPoint() for x, y in points]
    QTest.mousePress(pane, Qt.MouseButton.LeftButton, Qt.KeyboardModifier.NoModifier, widget[0])
    for p in widget[1:]:
        QTest.mouseMove(pane, p)
    if release:
        QTest.mouseRelease(pane, Qt.MouseButton.LeftButton, Qt.KeyboardModifier.NoModifier,
                           widget[-1])


def isolated_strokes(sketch, clearance: float, exclude=()) -> list[tuple[int, np.ndarray]]:
    """Strokes with a point at least ``clearance`` (plus widths) from every other stroke.

    Returns (stroke id, that point) pairs, the most isolated first.
    """
    out = []
    for s in sketch.strokes:
        if s.id in exclude or len(s.points) < 2:
            continue
        best, best_gap = None, -1.0
        for p in s.points:
            gap = np.inf
            for o in sketch.strokes:
                if o.id == s.id:
                    continue
                q = o.points if len(o.points) > 1 else np.vstack([o.points, o.points])
                d = segment_distances(p[None], q[:-1], q[1:]).min() - 0.5 * o.width
                gap = min(gap, d)
            if gap > best_gap:
                best, best_gap = p, gap
        if best_gap > clearance:
            out.append((best_gap, s.id, best))
    out.sort(key=lambda t: -t[0])
    return [(sid, p) for _g, sid, p in out]
