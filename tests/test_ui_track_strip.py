"""The strip under the timeline marks where the selected point (or every point) was not
found and its keyframes, each frame under the slider handle's centre for that frame; a
press on it goes to that frame; it follows drags, undo and the selection."""

from __future__ import annotations

import cv2
import numpy as np
from PySide6.QtCore import QPoint, QPointF, Qt
from PySide6.QtWidgets import QStyle, QStyleOptionSlider
from test_ui_support import make_window, new_project, wait_idle

from livesketch.tracking.synthetic import object_clip


def _handle_centre_x(strip, frame: int) -> float:
    """Strip x of the slider handle's centre when the slider shows ``frame``."""
    slider = strip.slider
    slider.setValue(frame)
    option = QStyleOptionSlider()
    slider.initStyleOption(option)
    handle = slider.style().subControlRect(QStyle.ComplexControl.CC_Slider, option,
                                           QStyle.SubControl.SC_SliderHandle, slider)
    centre = slider.mapToGlobal(QPoint(0, 0)).x() + handle.x() + handle.width() / 2
    return centre - strip.mapToGlobal(QPoint(0, 0)).x()


def test_the_strip_marks_the_selected_points_hidden_frames(qtbot, tmp_path):
    sc = object_clip(192, 144, n_frames=36, n_points=6, seed=1)  # point 0 covered 15-24
    folder = tmp_path / "clip"
    folder.mkdir()
    for t, rgb in enumerate(sc.frames):
        cv2.imwrite(str(folder / f"frame{t:03d}.png"), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
    window, dialogs = make_window(qtbot, tmp_path)
    window.resize(1100, 700)
    window.show()
    new_project(qtbot, window, folder)
    for x, y in sc.tracks[0]:
        window.workflow.add_point(0, float(x), float(y))
    window.track_all_action.trigger()
    wait_idle(qtbot, window, timeout=300_000)
    assert dialogs.errors() == []
    strip = window.timeline.strip
    motion = window.document.project.motions[0]
    hidden = np.array([~p.track.visible for p in motion.points], float)  # (points, 36)
    assert window.video_pane.selected is not None  # the last point added
    window.video_pane.select(None)
    assert np.allclose(strip.marks.hidden, hidden.mean(axis=0))  # nothing selected
    assert strip.marks.keyframes == (0,) and "Select a point" in strip.toolTip()

    window.video_pane.select(0)
    assert np.array_equal(strip.marks.hidden, hidden[0])
    assert strip.marks.hidden[15:25].any()  # where the bar covers it
    assert strip.toolTip().startswith("Orange: frames where point 1 was not found")

    # Each frame sits under the handle's centre (within a pixel: the style rounds).
    for f in (0, 7, 20, 35):
        assert abs(strip.frame_x(f) - _handle_centre_x(strip, f)) <= 1.0
    # A press on the strip goes to the frame under it.
    for f in (3, 20, 35):
        qtbot.mouseClick(strip, Qt.MouseButton.LeftButton,
                         pos=QPointF(strip.frame_x(f), 5).toPoint())
        assert window.cursor.frame == f

    # A drag on a hidden frame: a keyframe there, and the strip follows.
    t = int(np.flatnonzero(hidden[0])[0])
    window.workflow.move_point(0, t, *map(float, sc.tracks[t, 0]))
    wait_idle(qtbot, window)
    assert strip.marks.keyframes == (0, t)
    assert np.array_equal(strip.marks.hidden, ~motion.points[0].track.visible)
    assert not strip.marks.hidden[t]
    window.undo_stack.undo()
    assert strip.marks.keyframes == (0,)
    assert np.array_equal(strip.marks.hidden, hidden[0])

    window.video_pane.select(None)
    assert strip.marks.points == len(motion.points)
