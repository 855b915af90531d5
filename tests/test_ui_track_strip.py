"""The strip under the timeline marks where the selected point (or every point) was not
found and its keyframes, each frame under the slider handle's centre for that frame; a
press on it goes to that frame; it follows drags, undo and the selection."""

from __future__ import annotations

import cv2
import numpy as np
from PySide6.QtCore import QPoint, QPointF, Qt
from PySide6.QtWidgets import QStyle, QStyleOptionSlider
from test_ui_support import make_window, new_project, track_covered_clip, wait_idle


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
    window, dialogs = make_window(qtbot, tmp_path)
    window.resize(1100, 700)
    sc = track_covered_clip(qtbot, window, tmp_path)  # point 0 covered on frames 15-24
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


def _two_point_clip(qtbot, window, tmp_path, n: int = 30):
    folder = tmp_path / "clip"
    folder.mkdir()
    for t in range(n):
        cv2.imwrite(str(folder / f"frame{t:03d}.png"), np.full((48, 64, 3), 40 + 5 * t,
                                                              np.uint8))
    new_project(qtbot, window, folder)
    window.workflow.add_point(0, 20.0, 20.0)
    window.workflow.add_point(0, 40.0, 20.0)
    return window.document.project.motions[0]


def test_j_k_and_n_go_to_keyframes_and_where_the_point_is_lost(qtbot, tmp_path):
    from livesketch.core.model import Keyframe, Track

    window, _ = make_window(qtbot, tmp_path)
    motion = _two_point_clip(qtbot, window, tmp_path)
    visible = np.ones(30, bool)
    visible[3:5] = False    # two frames: on the strip, but no stop
    visible[10:15] = False  # frames 11-15 as the app numbers them
    visible[22:28] = False
    for p in motion.points:  # set as a saved project would hold them
        p.track = Track(np.tile([[20.0, 20.0]], (30, 1)), visible.copy())
    motion.points[0].keyframes[18] = Keyframe(18, 21.0, 20.0)
    window.video_pane.select(0)
    window.refresh_frame_marks()
    window.cursor.set(0)
    shown = []

    def press(action) -> int:
        action.trigger()
        shown.append(window.statusBar().currentMessage())
        return window.cursor.frame

    assert press(window.next_key_action) == 18
    assert shown[-1] == "Frame 19: a keyframe of point 1."
    assert press(window.next_key_action) == 18
    assert shown[-1] == "No keyframe of point 1 lies after frame 19."
    assert press(window.prev_key_action) == 0
    assert press(window.next_lost_action) == 10
    assert shown[-1] == ("Frame 11: point 1 is not found on frames 11 to 15; its place "
                         "there is estimated: check it, drag it where it drifts.")
    assert press(window.next_lost_action) == 22
    assert press(window.next_lost_action) == 22
    assert shown[-1] == ("No stretch of 5 frames or more where point 1 is not found "
                         "begins after frame 23.")
    assert press(window.prev_lost_action) == 10
    assert press(window.prev_lost_action) == 10  # frames 4-5 are too short to stop on
    window.video_pane.select(None)  # every point: the other has no keyframe on 18
    window.cursor.set(29)
    assert press(window.prev_key_action) == 18
    assert shown[-1] == "Frame 19: a keyframe."
    assert press(window.prev_lost_action) == 10
    assert shown[-1] == ("Frame 11: points 1 and 2 are not found from frame 11 (to 15, to "
                         "15); their places there are estimated: check them, drag each "
                         "where it drifts.")
    window.video_pane.select(1)
    assert press(window.prev_key_action) == 0  # its only keyframe
    # The shortcuts are single keys, as in After Effects (J / K) and N.
    assert window.next_key_action.shortcut().toString() == "K"
    assert window.prev_key_action.shortcut().toString() == "J"
    assert window.next_lost_action.shortcut().toString() == "N"
    assert window.prev_lost_action.shortcut().toString() == "Shift+N"


def test_the_strip_paints_its_marks_where_the_frames_are(qtbot, tmp_path):
    from livesketch.core.model import Track
    from livesketch.ui.track_strip import HIDDEN, KEYFRAME

    window, _ = make_window(qtbot, tmp_path)
    motion = _two_point_clip(qtbot, window, tmp_path)
    visible = np.ones(30, bool)
    visible[10:20] = False
    motion.points[0].track = Track(np.zeros((30, 2)), visible)
    window.video_pane.select(0)
    window.refresh_frame_marks()
    strip = window.timeline.strip
    image = strip.grab().toImage()
    row = [image.pixelColor(x, strip.height() // 2) for x in range(image.width())]

    def is_colour(c, of) -> bool:
        return abs(c.red() - of.red()) + abs(c.green() - of.green()) + \
            abs(c.blue() - of.blue()) < 60

    orange = [x for x, c in enumerate(row) if is_colour(c, HIDDEN)]
    ticks = [x for x, c in enumerate(row) if is_colour(c, KEYFRAME)]
    half = (strip.frame_x(1) - strip.frame_x(0)) / 2
    assert orange and abs(orange[0] - (strip.frame_x(10) - half)) <= 2
    assert abs(orange[-1] - (strip.frame_x(19) + half)) <= 2
    assert ticks and abs(np.mean(ticks) - strip.frame_x(0)) <= 2  # the keyframe on 0


def test_a_one_frame_clip_marks_its_frame_under_the_handle(qtbot, tmp_path):
    from livesketch.core.model import Track

    window, _ = make_window(qtbot, tmp_path)
    motion = _two_point_clip(qtbot, window, tmp_path, n=1)
    motion.points[0].track = Track(np.zeros((1, 2)), np.array([False]))
    window.video_pane.select(0)
    window.refresh_frame_marks()
    strip = window.timeline.strip
    image = strip.grab().toImage()
    lit = [x for x in range(image.width())
           if image.pixelColor(x, 3).red() > 200 and image.pixelColor(x, 3).blue() < 80]
    first = strip.frame_x(0)
    assert lit and max(lit) - min(lit) < 0.2 * image.width()  # a cell, not half the strip
    assert min(lit) - 2 <= first <= max(lit) + 2


def test_the_actions_wait_for_points(qtbot, tmp_path):
    window, _ = make_window(qtbot, tmp_path)
    assert not window.next_lost_action.isEnabled()  # no video, no points
    _two_point_clip(qtbot, window, tmp_path)
    assert window.next_lost_action.isEnabled() and window.prev_key_action.isEnabled()


def test_typing_the_letters_in_a_text_box_does_not_jump(qtbot, tmp_path):
    from PySide6.QtWidgets import QLineEdit

    window, _ = make_window(qtbot, tmp_path)
    folder = tmp_path / "clip"
    folder.mkdir()
    for t in range(12):
        cv2.imwrite(str(folder / f"frame{t:03d}.png"), np.full((48, 64, 3), 9 * t, np.uint8))
    new_project(qtbot, window, folder)
    window.workflow.add_point(0, 20.0, 20.0)
    window.workflow.add_point(6, 20.0, 20.0)  # a keyframe on frame 6 (the same point)
    window.video_pane.select(None)
    window.refresh_frame_marks()
    window.cursor.set(0)
    assert window.timeline.strip.marks.keyframes
    box = QLineEdit()  # any text box of the window: a name, a number in the panel
    window.statusBar().addWidget(box)
    box.show()
    box.setFocus()
    qtbot.waitUntil(box.hasFocus)
    qtbot.keyClicks(box, "kn")
    qtbot.keyClick(box, Qt.Key.Key_N, Qt.KeyboardModifier.ShiftModifier)
    # (QTest sends the shifted key with the text "n".) The box took all three keys.
    assert window.cursor.frame == 0 and box.text() == "knn"
    window.video_pane.setFocus()
    qtbot.waitUntil(window.video_pane.hasFocus)
    qtbot.keyClick(window.video_pane, Qt.Key.Key_K)
    assert window.cursor.frame == 6  # the same key, away from the text box, goes there


def test_after_a_drag_the_status_bar_says_where_the_point_is_still_lost(qtbot, tmp_path):
    from livesketch.tracking.lost import hidden_stretches

    window, dialogs = make_window(qtbot, tmp_path)
    sc = track_covered_clip(qtbot, window, tmp_path)  # point 0 covered on frames 15-24
    motion = window.document.project.motions[0]
    before = hidden_stretches(motion.points[0].track.visible, 5)
    assert before  # covered: not found for a while
    t = 3  # a drag well before the cover: the covered stretch stays
    window.workflow.move_point(0, t, *map(float, sc.tracks[t, 0]))
    wait_idle(qtbot, window)
    message = window.statusBar().currentMessage()
    assert message.startswith("Point 1 re-tracked.")
    runs = hidden_stretches(motion.points[0].track.visible, 5)
    assert runs and 14 <= runs[0][0] and runs[-1][1] <= 26  # still the cover's frames
    a, b = max(runs, key=lambda r: r[1] - r[0])
    more = ", and on others" if len(runs) > 1 else ""
    assert message.endswith(f" It is still not found on frames {a + 1} to {b}{more} "
                            "(N and Shift+N go to each such stretch).")
    # Dragged where it is on every frame still lost: nothing more is said.
    for a, b in runs:
        for f in range(a, b):
            window.workflow.move_point(0, f, *map(float, sc.tracks[f, 0]))
            wait_idle(qtbot, window)
    assert not hidden_stretches(motion.points[0].track.visible, 5)
    assert "still not found" not in window.statusBar().currentMessage()


def _strip_alone(qtbot, n_frames: int):
    from PySide6.QtWidgets import QVBoxLayout, QWidget

    from livesketch.ui.timeline import FrameSlider
    from livesketch.ui.track_strip import TrackStrip

    holder = QWidget()
    column = QVBoxLayout(holder)
    slider = FrameSlider(Qt.Orientation.Horizontal)
    strip = TrackStrip(slider)
    column.addWidget(slider)
    column.addWidget(strip)
    qtbot.addWidget(holder)
    holder.resize(600, 60)
    holder.show()
    qtbot.waitExposed(holder)
    slider.setRange(0, n_frames - 1)
    return holder, slider, strip  # the holder too: its children go with it


def test_the_frames_x_in_numpy_are_qts_own(qtbot):
    _holder, slider, _ = _strip_alone(qtbot, 2)
    for n in (2, 3, 7, 60, 599, 3000, 100_000):
        slider.setRange(0, n - 1)
        values = np.unique(np.linspace(0, n - 1, 400).astype(int))
        x0, span, _, upside = travel = slider.travel()
        expected = [x0 + QStyle.sliderPositionFromValue(0, n - 1, int(v), span, upside)
                    for v in values]
        assert slider.value_xs(values, travel).tolist() == expected
        assert [slider.value_x(int(v)) for v in values[:5]] == expected[:5]


def test_a_long_clip_paints_its_hidden_frames_where_they_are(qtbot):
    from livesketch.ui.frame_marks import FrameMarks
    from livesketch.ui.track_strip import HIDDEN

    n = 5000  # more frames than the strip has pixels
    _holder, _, strip = _strip_alone(qtbot, n)
    hidden = np.zeros(n)
    hidden[1000:1400] = 1.0
    hidden[3000] = 0.5  # one frame: still a pixel's column
    strip.set_marks(FrameMarks(hidden, (), 2))
    image = strip.grab().toImage()
    row = [image.pixelColor(x, strip.height() // 2) for x in range(image.width())]
    lit = [x for x, c in enumerate(row) if c.red() > 200 and c.blue() < 150
           and abs(c.green() - HIDDEN.green()) < 80]
    band = [x for x in lit if x < strip.frame_x(2000)]
    assert abs(band[0] - strip.frame_x(1000)) <= 1 and abs(band[-1] - strip.frame_x(1399)) <= 1
    assert len(band) == band[-1] - band[0] + 1  # unbroken
    single = [x for x in lit if x > strip.frame_x(2000)]
    assert single and max(single) - min(single) <= 1
    assert abs(single[0] - strip.frame_x(3000)) <= 1
