"""Helpers shared by the app's tests (no tests here): clips, windows, pointer input."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
from PySide6.QtCore import QPoint, QSettings, Qt
from PySide6.QtTest import QTest

from livesketch.ui.app import build_main_window
from livesketch.ui.scripted_dialogs import ScriptedDialogs
from livesketch.ui.tracking_runner import TrackingRunner

SVG = """<svg xmlns="http://www.w3.org/2000/svg" width="100" height="80" viewBox="0 0 100 80">
<path d="M 10 10 L 90 10 L 90 70" fill="none" stroke="#000000" stroke-width="2"/>
<path d="M 20 60 L 50 30" fill="none" stroke="#ff0000" stroke-width="3"/>
</svg>
"""


def write_clip(folder: Path, n_frames: int = 16, width: int = 120, height: int = 90,
               velocity=(1.5, 0.75)) -> tuple[Path, np.ndarray]:
    """A photo translating by ``velocity`` px per frame, as lossless numbered PNGs.

    Returns the folder and the displacement of frame t from frame 0, shape (T, 2).
    """
    from livesketch.tracking.synthetic import translation_clip

    frames, shift = translation_clip(width, height, n_frames, velocity)
    folder.mkdir(parents=True, exist_ok=True)
    for t, rgb in enumerate(frames):
        cv2.imwrite(str(folder / f"frame{t:03d}.png"), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
    return folder, shift


def write_svg(path: Path) -> Path:
    path.write_text(SVG, encoding="utf-8")
    return path


def make_window(qtbot, tmp_path: Path, document=None, video=None):
    """A main window with temporary settings and autosave folder and scripted dialogs.

    Its tracking helper process starts on the first Track, not when a video opens, so
    tests that never track never pay for it.
    """
    dialogs = ScriptedDialogs()
    settings = QSettings(str(tmp_path / "settings.ini"), QSettings.Format.IniFormat)
    window = build_main_window(document, video, settings=settings, dialogs=dialogs,
                               autosave_dir=tmp_path / "autosave",
                               runner=TrackingRunner(prewarm=False))
    qtbot.addWidget(window, before_close_func=_discard)
    window.resize(1000, 640)
    window.show()
    qtbot.waitExposed(window)
    return window, dialogs


def _discard(window) -> None:
    # Tests end with whatever they changed: close without the unsaved-changes question.
    window.undo_stack.setClean()
    window.workflow.cancel_tracking()


def wait_idle(qtbot, window, timeout: int = 60_000) -> None:
    """Wait until no video is opening, no file is being written and no job runs.

    A save's or autosave's thread can be over while its done callback still waits in the
    UI thread's queue; the flags those callbacks clear say when they have run (a test
    that moved the autosave folder before an autosave's callback ran saw its side file
    deleted as stale, under load).
    """
    qtbot.waitUntil(lambda: window._busy_count == 0 and not window.tasks_running()
                    and not window.runner.busy()
                    and not window.projects.saving and not window.projects.autosaving
                    and window.workflow.track_job is None and not window.workflow.resolve_jobs,
                    timeout=timeout)


def new_project(qtbot, window, video_path: Path, sketch_path: Path | None = None) -> None:
    window.projects.new_project(str(video_path), str(sketch_path) if sketch_path else None)
    wait_idle(qtbot, window)
    assert window.video is not None


def widget_point(pane, x: float, y: float) -> QPoint:
    return pane.to_widget(x, y).toPoint()


def touch_point(pane, x: float, y: float) -> QPoint:
    """Where a finger must land for scene point (x, y): QTest's touch sequences for a
    widget take window coordinates (Qt 6 does not map them), unlike its mouse calls."""
    return pane.mapTo(pane.window(), widget_point(pane, x, y))


def click(pane, x: float, y: float) -> None:
    QTest.mouseClick(pane, Qt.MouseButton.LeftButton, Qt.KeyboardModifier.NoModifier,
                     widget_point(pane, x, y))


def drag(pane, start: tuple[float, float], end: tuple[float, float], steps: int = 6,
         before_release=None) -> None:
    """Press at ``start``, move in steps, release at ``end`` (scene coordinates)."""
    a, b = pane.to_widget(*start), pane.to_widget(*end)
    QTest.mousePress(pane, Qt.MouseButton.LeftButton, Qt.KeyboardModifier.NoModifier,
                     a.toPoint())
    for i in range(1, steps + 1):
        p = a + (b - a) * (i / steps)
        QTest.mouseMove(pane, p.toPoint())
    if before_release is not None:
        before_release()
    QTest.mouseRelease(pane, Qt.MouseButton.LeftButton, Qt.KeyboardModifier.NoModifier,
                       b.toPoint())


def keyframes_of(window) -> dict[int, dict[int, tuple[float, float]]]:
    motion = window.document.project.motions[0]
    return {p.id: {f: (k.x, k.y) for f, k in p.keyframes.items()} for p in motion.points}


def track_covered_clip(qtbot, window, tmp_path: Path):
    """Open the synthetic object with a bar passing over its point 0 on frames 15-24
    (``object_clip`` 192x144, 36 frames, seed 1) in ``window``, click each of its points
    on frame 0 and Track All. Returns the clip (its ``tracks`` are the truth)."""
    from livesketch.tracking.synthetic import object_clip

    sc = object_clip(192, 144, n_frames=36, n_points=6, seed=1)
    folder = tmp_path / "clip"
    folder.mkdir()
    for t, rgb in enumerate(sc.frames):
        cv2.imwrite(str(folder / f"frame{t:03d}.png"), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
    new_project(qtbot, window, folder)
    for x, y in sc.tracks[0]:
        window.workflow.add_point(0, float(x), float(y))
    window.track_all_action.trigger()
    wait_idle(qtbot, window, timeout=300_000)
    return sc
