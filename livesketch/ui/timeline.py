"""The shared timeline: the current frame, playback, and the widget under the panes.

:class:`FrameCursor` is view state (which frame both panes show), not document state.
:class:`Playback` advances it in real time: each tick picks the frame the clock says,
so a slow paint drops frames instead of slowing the video down, and the video pane
keeps the video's fps.
"""

from __future__ import annotations

import time

import numpy as np
from PySide6.QtCore import QObject, QSize, Qt, QTimer, Signal
from PySide6.QtWidgets import (
    QCheckBox,
    QComboBox,
    QHBoxLayout,
    QLabel,
    QSlider,
    QStyle,
    QStyleOptionSlider,
    QToolButton,
    QVBoxLayout,
    QWidget,
)

from livesketch.ui.track_strip import TrackStrip

SPEEDS = (0.25, 0.5, 1.0, 1.5, 2.0)


class FrameCursor(QObject):
    """The frame both panes show, clamped to ``0 .. n_frames - 1``."""

    changed = Signal(int)
    range_changed = Signal(int)

    def __init__(self) -> None:
        super().__init__()
        self.frame = 0
        self.n_frames = 0
        self.fps = 24.0

    def set_range(self, n_frames: int, fps: float) -> None:
        self.n_frames = max(0, int(n_frames))
        self.fps = float(fps) if fps > 0 else 24.0
        self.range_changed.emit(self.n_frames)
        self.set(min(self.frame, max(0, self.n_frames - 1)), force=True)

    def set(self, frame: int, force: bool = False) -> None:
        frame = max(0, min(int(frame), max(0, self.n_frames - 1)))
        if frame != self.frame or force:
            self.frame = frame
            self.changed.emit(frame)

    def step(self, delta: int) -> None:
        self.set(self.frame + delta)


class Playback(QObject):
    """Plays the cursor at ``fps * speed``, optionally looping; stops at the end otherwise."""

    playing_changed = Signal(bool)

    def __init__(self, cursor: FrameCursor) -> None:
        super().__init__()
        self.cursor = cursor
        self.speed = 1.0
        self.loop = True
        self._timer = QTimer(self)
        self._timer.setTimerType(Qt.TimerType.PreciseTimer)
        self._timer.timeout.connect(self._tick)
        self._start_time = 0.0
        self._start_frame = 0
        self._ticked = -1
        # A jump made elsewhere (slider, keys) while playing: play on from there.
        cursor.changed.connect(self._cursor_moved)

    @property
    def playing(self) -> bool:
        return self._timer.isActive()

    def play(self) -> None:
        if self.cursor.n_frames < 2 or self.playing:
            return
        if self.cursor.frame >= self.cursor.n_frames - 1 and not self.loop:
            self.cursor.set(0)
        self._restart_clock()
        self._timer.start(self._interval_ms())
        self.playing_changed.emit(True)

    def pause(self) -> None:
        if self.playing:
            self._timer.stop()
            self.playing_changed.emit(False)

    def toggle(self) -> None:
        self.pause() if self.playing else self.play()

    def set_speed(self, speed: float) -> None:
        self.speed = float(speed)
        if self.playing:
            self._restart_clock()
            self._timer.setInterval(self._interval_ms())

    def _interval_ms(self) -> int:
        # Tick at twice the frame rate so no frame waits a whole period for its turn.
        return max(1, int(500 / (self.cursor.fps * self.speed)))

    def _restart_clock(self) -> None:
        self._start_time = time.perf_counter()
        self._start_frame = self.cursor.frame

    def _cursor_moved(self, frame: int) -> None:
        if self.playing and frame != self._ticked:
            self._restart_clock()

    def _tick(self) -> None:
        n = self.cursor.n_frames
        elapsed = time.perf_counter() - self._start_time
        frame = self._start_frame + int(elapsed * self.cursor.fps * self.speed)
        if frame >= n:
            if not self.loop:
                self._ticked = n - 1
                self.cursor.set(n - 1)
                self.pause()
                return
            frame %= n
        self._ticked = frame
        self.cursor.set(frame)


def _tool_button(icon: QStyle.StandardPixmap, tip: str) -> QToolButton:
    b = QToolButton()
    b.setIcon(b.style().standardIcon(icon))
    b.setIconSize(QSize(22, 22))
    b.setToolTip(tip)
    b.setMinimumSize(40, 36)  # big enough for a finger
    b.setFocusPolicy(Qt.FocusPolicy.NoFocus)  # keep Space / arrows for the window shortcuts
    return b


class FrameSlider(QSlider):
    """The timeline's slider: a press (or a tap) on the groove goes to the frame under it.

    A plain QSlider pages by ten frames toward the press, so a touch user could not
    reach a frame by tapping it; the handle still drags as usual.
    """

    def _rects(self):
        """The groove and the handle as this slider's style draws them, and whether
        values run right to left."""
        option = QStyleOptionSlider()
        self.initStyleOption(option)
        style, cc = self.style(), QStyle.ComplexControl.CC_Slider
        return (style.subControlRect(cc, option, QStyle.SubControl.SC_SliderGroove, self),
                style.subControlRect(cc, option, QStyle.SubControl.SC_SliderHandle, self),
                option.upsideDown)

    def travel(self) -> tuple[float, int, int, bool]:
        """Where the handle's centre goes: (its x at the start of the groove, the span
        it travels in px, the handle's width, values right to left). The handle's centre
        travels from half a handle in to half a handle short of the groove's ends."""
        groove, handle, upside = self._rects()
        return (groove.x() + handle.width() / 2, max(1, groove.width() - handle.width()),
                handle.width(), upside)

    def value_x(self, value: int, travel=None) -> float:
        """This slider's x of the handle's centre at ``value`` (Qt's own mapping, so a
        mark drawn there sits under the handle); ``travel`` from :meth:`travel`."""
        x0, span, _, upside = travel or self.travel()
        return x0 + QStyle.sliderPositionFromValue(self.minimum(), self.maximum(), value,
                                                   span, upside)

    def value_xs(self, values: np.ndarray, travel=None) -> np.ndarray:
        """:meth:`value_x` of many values at once, (N,) float: QStyle's
        ``sliderPositionFromValue`` rounding (p * span / range, halves up), in numpy,
        because a paint of 10,000 frames calling it per frame spent its time in calls."""
        x0, span, _, upside = travel or self.travel()
        lo, hi = self.minimum(), self.maximum()
        values = np.asarray(values, dtype=np.int64)
        if hi <= lo:
            return np.full(len(values), float(x0))
        p = np.clip(values, lo, hi) - lo
        if upside:
            p = (hi - lo) - p
        return x0 + (2 * p * span + (hi - lo)) // (2 * (hi - lo))

    def value_at(self, x: float, travel=None) -> int:
        """The value whose handle centre is nearest this slider's x (clamped)."""
        x0, span, _, upside = travel or self.travel()
        return QStyle.sliderValueFromPosition(self.minimum(), self.maximum(), round(x - x0),
                                              span, upside)

    def mousePressEvent(self, event) -> None:  # noqa: N802 - Qt's name
        if event.button() == Qt.MouseButton.LeftButton and self.maximum() > self.minimum():
            _, handle, _ = self._rects()
            if not handle.contains(event.position().toPoint()):
                self.setValue(self.value_at(event.position().x()))
        # The handle is under the pointer now: the press goes on as a drag of it.
        super().mousePressEvent(event)


class Timeline(QWidget):
    """Slider, frame number and time, play / pause, step, loop and speed; under the
    slider, where points were not found and their keyframes (:class:`TrackStrip`)."""

    def __init__(self, cursor: FrameCursor, playback: Playback,
                 parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.cursor = cursor
        self.playback = playback
        sp = QStyle.StandardPixmap
        self.first_button = _tool_button(sp.SP_MediaSkipBackward, "First frame (Home)")
        self.back_button = _tool_button(sp.SP_MediaSeekBackward, "Previous frame (Left)")
        self.play_button = _tool_button(sp.SP_MediaPlay, "Play / pause (Space)")
        self.forward_button = _tool_button(sp.SP_MediaSeekForward, "Next frame (Right)")
        self.last_button = _tool_button(sp.SP_MediaSkipForward, "Last frame (End)")
        self.slider = FrameSlider(Qt.Orientation.Horizontal)
        self.slider.setFocusPolicy(Qt.FocusPolicy.NoFocus)
        self.slider.setMinimumHeight(32)
        self.strip = TrackStrip(self.slider)
        self.label = QLabel()
        self.label.setMinimumWidth(170)
        self.loop_box = QCheckBox("Loop")
        self.loop_box.setChecked(playback.loop)
        self.loop_box.setFocusPolicy(Qt.FocusPolicy.NoFocus)
        self.speed_box = QComboBox()
        self.speed_box.setFocusPolicy(Qt.FocusPolicy.NoFocus)
        self.speed_box.setToolTip("Playback speed")
        for s in SPEEDS:
            self.speed_box.addItem(f"{s:g}×", s)
        self.speed_box.setCurrentIndex(SPEEDS.index(1.0))

        row = QHBoxLayout(self)
        row.setContentsMargins(6, 2, 6, 2)
        for w in (self.first_button, self.back_button, self.play_button, self.forward_button,
                  self.last_button):
            row.addWidget(w)
        track = QVBoxLayout()
        track.setContentsMargins(0, 0, 0, 0)
        track.setSpacing(0)
        track.addWidget(self.slider)
        track.addWidget(self.strip)
        row.addLayout(track, 1)
        row.addWidget(self.label)
        row.addWidget(self.loop_box)
        row.addWidget(self.speed_box)

        self.first_button.clicked.connect(lambda: cursor.set(0))
        self.back_button.clicked.connect(lambda: cursor.step(-1))
        self.forward_button.clicked.connect(lambda: cursor.step(1))
        self.last_button.clicked.connect(lambda: cursor.set(cursor.n_frames - 1))
        self.play_button.clicked.connect(playback.toggle)
        self.slider.valueChanged.connect(cursor.set)
        self.strip.frame_chosen.connect(cursor.set)
        self.loop_box.toggled.connect(self._set_loop)
        self.speed_box.currentIndexChanged.connect(
            lambda i: playback.set_speed(self.speed_box.itemData(i)))
        cursor.changed.connect(self._show_frame)
        cursor.range_changed.connect(self._show_range)
        playback.playing_changed.connect(self._show_playing)
        self._show_range(cursor.n_frames)

    def _show_playing(self, playing: bool) -> None:
        sp = QStyle.StandardPixmap
        self.play_button.setIcon(self.style().standardIcon(
            sp.SP_MediaPause if playing else sp.SP_MediaPlay))

    def _set_loop(self, on: bool) -> None:
        self.playback.loop = on

    def _show_range(self, n_frames: int) -> None:
        self.slider.blockSignals(True)
        self.slider.setRange(0, max(0, n_frames - 1))
        self.slider.blockSignals(False)
        self.setEnabled(n_frames > 0)
        self._show_frame(self.cursor.frame)

    def _show_frame(self, frame: int) -> None:
        if self.slider.value() != frame:
            self.slider.blockSignals(True)
            self.slider.setValue(frame)
            self.slider.blockSignals(False)
        n = self.cursor.n_frames
        if n == 0:
            self.label.setText("No video")
            return
        seconds = frame / self.cursor.fps
        self.label.setText(f"Frame {frame + 1} / {n}   {seconds:5.2f} s")
