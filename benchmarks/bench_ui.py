"""Responsiveness of the app: UI-thread stalls while tracking and saving, playback fps.

A timer probe ticks every 2 ms in the event loop; the longest gap between ticks is the
longest time the UI thread could not react to input. Ours (tracking in the worker thread,
saving in a background thread) is measured beside what a user would get from the naive
way (the same work run on the UI thread), on the same input in one run. Playback counts
the distinct frames the video pane paints per second while playing the bundled example,
beside a plain one-frame-per-tick timer.

Run: ``python benchmarks/bench_ui.py`` (uses the offscreen platform when there is no
display). Bars (issue 7): UI stall <= 100 ms while tracking or saving; playback keeps the
video's fps.
"""

from __future__ import annotations

import copy
import os
import sys
import tempfile
import time
from pathlib import Path

if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
    os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402
from PySide6.QtCore import QElapsedTimer, QSettings, Qt, QTimer  # noqa: E402
from PySide6.QtWidgets import QApplication  # noqa: E402

from livesketch.core.model import Stroke, Track  # noqa: E402
from livesketch.core.project_file import save_project  # noqa: E402
from livesketch.ui.app import build_main_window, example_document  # noqa: E402
from livesketch.ui.scripted_dialogs import ScriptedDialogs  # noqa: E402
from livesketch.ui.tracking_jobs import SessionMirror  # noqa: E402
from livesketch.ui.workflow import keyframe_snapshot  # noqa: E402

PROBE_MS = 2
SHARED = Path(os.environ.get("LIVESKETCH_SHARED_DATA",
                             Path(__file__).resolve().parents[2] / "shared" / "data"))
STALL_BAR_MS = 100.0


class Probe:
    """Records the longest gap between ticks of a 2 ms timer (the UI thread's stalls)."""

    def __init__(self) -> None:
        self.timer = QTimer()
        self.timer.setTimerType(Qt.TimerType.PreciseTimer)
        self.timer.timeout.connect(self._tick)
        self.clock = QElapsedTimer()
        self.last = 0.0
        self.max_gap = 0.0

    def start(self) -> None:
        self.max_gap = 0.0
        self.clock.start()
        self.last = 0.0
        self.timer.start(PROBE_MS)

    def _tick(self) -> None:
        now = self.clock.nsecsElapsed() / 1e6
        self.max_gap = max(self.max_gap, now - self.last)
        self.last = now

    def stop(self) -> float:
        self._tick()
        self.timer.stop()
        return self.max_gap


def spin_until(app, condition, timeout: float = 600.0) -> None:
    end = time.perf_counter() + timeout
    while not condition():
        if time.perf_counter() > end:
            raise TimeoutError("the benchmark step did not finish")
        app.processEvents()
        time.sleep(0.001)


def spin_for(app, seconds: float) -> None:
    end = time.perf_counter() + seconds
    while time.perf_counter() < end:
        app.processEvents()
        time.sleep(0.001)


def shown_window(tmp: Path, document, video):
    """A shown main window on ``document`` and ``video``, its settings and autosave in ``tmp``."""
    settings = QSettings(str(tmp / "settings.ini"), QSettings.Format.IniFormat)
    window = build_main_window(document, video, settings=settings, dialogs=ScriptedDialogs(),
                               autosave_dir=tmp / "autosave")
    window.resize(1280, 760)
    window.show()
    return window


def fresh_window(tmp: Path):
    return shown_window(tmp, *example_document())


def tracking_stalls(app, tmp: Path) -> tuple[float, float, float, float, int, int]:
    """Max stall tracking the example's points: in the worker, then on the UI thread."""
    window = fresh_window(tmp)
    spin_for(app, 0.3)
    motion = window.document.project.motions[0]
    probe = Probe()
    probe.start()
    t0 = time.perf_counter()
    window.workflow.track()
    spin_until(app, lambda: window.workflow.track_job is None)
    ours_s = time.perf_counter() - t0
    ours = probe.stop()
    assert all(p.track is not None for p in motion.points)

    # The naive way: the same solve, called from the event loop on the UI thread.
    mirror = SessionMirror(window.video)
    keys = keyframe_snapshot(motion)
    done = {}

    def solve_here() -> None:
        start = time.perf_counter()
        mirror.sync(keys)
        mirror.solve(sorted(keys), lambda d, t: None, lambda: False)
        done["s"] = time.perf_counter() - start

    probe.start()
    QTimer.singleShot(20, solve_here)
    spin_until(app, lambda: "s" in done)
    spin_for(app, 0.05)
    naive = probe.stop()
    n_points, n_frames = len(motion.points), window.video.n_frames
    edit = drag_latency(app, window, mirror)
    window.undo_stack.setClean()
    window.close()
    return ours, naive, ours_s, done["s"], n_points, n_frames, edit


def drag_latency(app, window, mirror) -> dict[str, float]:
    """A drag on a later frame: how soon the previewed trail shows while the button is
    down, how soon the re-solved track lands after the drop, and the UI stall meanwhile;
    beside the same re-solve run on the UI thread."""
    from PySide6.QtCore import QPoint
    from PySide6.QtTest import QTest

    pane = window.video_pane
    motion = window.document.project.motions[0]
    point = motion.points[0]
    frame = 40
    window.cursor.set(frame)
    spin_for(app, 0.2)
    x, y = point.track.positions[frame]
    start = pane.to_widget(x, y).toPoint()
    probe = Probe()
    probe.start()
    QTest.mousePress(pane, Qt.MouseButton.LeftButton, Qt.KeyboardModifier.NoModifier, start)
    t0 = time.perf_counter()
    for i in range(1, 7):
        QTest.mouseMove(pane, start + QPoint(2 * i, -i))
    spin_until(app, lambda: point.id in pane.preview_tracks, timeout=60)
    preview = time.perf_counter() - t0
    QTest.mouseRelease(pane, Qt.MouseButton.LeftButton, Qt.KeyboardModifier.NoModifier,
                       start + QPoint(12, -6))
    t1 = time.perf_counter()
    spin_until(app, lambda: not window.workflow.resolve_jobs, timeout=60)
    resolve = time.perf_counter() - t1
    stall = probe.stop()
    keys = keyframe_snapshot(motion)
    keys[point.id][frame + 3] = (float(x) + 1.0, float(y))
    t2 = time.perf_counter()
    mirror.sync(keys)
    mirror.solve([point.id], lambda d, t: None, lambda: False)
    naive = time.perf_counter() - t2
    return {"preview": preview * 1000, "resolve": resolve * 1000, "stall": stall,
            "naive": naive * 1000}


def big_project(document):
    """The example, tracked, plus a large drawing: a heavy but plausible project."""
    project = copy.deepcopy(document.project)
    rng = np.random.default_rng(0)
    n = project.motions[0].video.frames
    for p in project.motions[0].points:
        p.track = Track(rng.uniform(0, 300, (n, 2)), np.ones(n, bool), 1.0)
    strokes = [Stroke(i, np.cumsum(rng.normal(0, 1, (200, 2)), axis=0) + 200)
               for i in range(1000)]  # 200 000 stroke points
    project.sketch.strokes = strokes
    return project


def saving_stalls(app, tmp: Path) -> tuple[float, float, float]:
    window = fresh_window(tmp)
    window.document.project = big_project(window.document)
    window.undo_stack.resetClean()
    spin_for(app, 0.2)
    probe = Probe()
    probe.start()
    t0 = time.perf_counter()
    window.dialogs.answer(file=tmp / "big.livesketch")
    window.save_action.trigger()
    spin_until(app, lambda: not window.projects.saving)
    ours_s = time.perf_counter() - t0
    ours = probe.stop()
    probe.start()
    QTimer.singleShot(20, lambda: save_project(window.document.project, tmp / "naive.livesketch"))
    spin_for(app, 1.0 + 3 * ours_s)
    naive = probe.stop()
    window.undo_stack.setClean()
    window.close()
    return ours, naive, ours_s


def clip_window(tmp: Path, path: Path):
    """A window on a new project of ``path`` (a real clip of the shared material)."""
    from livesketch.core.document import Document
    from livesketch.core.model import Motion, Project
    from livesketch.ui.projects import open_video_source, video_ref

    video = open_video_source(path)
    document = Document(Project(motions=[Motion(0, video_ref(path, video))]))
    return shown_window(tmp, document, video)


def playback_fps(app, tmp: Path, seconds: float = 3.0, clip: Path | None = None
                 ) -> tuple[float, float, float]:
    """Distinct frames painted per second while playing: ours, and one frame per tick."""
    window = fresh_window(tmp) if clip is None else clip_window(tmp, clip)
    spin_for(app, 0.3)
    painted: list[tuple[float, int]] = []
    window.video_pane.frame_painted.connect(lambda k: painted.append((time.perf_counter(), k)))
    window.cursor.set(0)
    window.playback.play()
    spin_for(app, seconds)
    window.playback.pause()
    ours = _fps(painted)

    painted.clear()
    naive_timer = QTimer()
    naive_timer.setTimerType(Qt.TimerType.PreciseTimer)
    naive_timer.timeout.connect(lambda: window.cursor.set((window.cursor.frame + 1)
                                                          % window.cursor.n_frames))
    naive_timer.start(int(1000 / window.cursor.fps))  # the integer-ms interval most code uses
    spin_for(app, seconds)
    naive_timer.stop()
    naive = _fps(painted)
    fps = window.cursor.fps
    window.undo_stack.setClean()
    window.close()
    return ours, naive, fps


def _fps(painted: list[tuple[float, int]]) -> float:
    changes = [t for (t, k), (_, k0) in zip(painted[1:], painted[:-1], strict=True) if k != k0]
    if len(changes) < 2:
        return 0.0
    return (len(changes) - 1) / (changes[-1] - changes[0])


def main() -> int:
    app = QApplication.instance() or QApplication([])
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        (tmp / "a").mkdir()
        (tmp / "b").mkdir()
        (tmp / "c").mkdir()
        t_ours, t_naive, t_s, t_naive_s, n_points, n_frames, edit = tracking_stalls(
            app, tmp / "a")
        s_ours, s_naive, s_s = saving_stalls(app, tmp / "b")
        p_ours, p_naive, fps = playback_fps(app, tmp / "c")
        hd = SHARED / "videos" / "bigbuckbunny.mp4"
        hd_result = None
        if hd.is_file():
            (tmp / "d").mkdir()
            hd_result = playback_fps(app, tmp / "d", clip=hd)

    def verdict(ok: bool) -> str:
        return "met" if ok else "MISSED"

    rows = [
        (f"max UI stall, tracking {n_points} points x {n_frames} frames (ms)",
         f"{t_ours:.1f}", f"{t_naive:.1f}", f"{t_naive / t_ours:.1f}x",
         f"<= {STALL_BAR_MS:.0f}: {verdict(t_ours <= STALL_BAR_MS)}"),
        ("  time to track (s)", f"{t_s:.2f}", f"{t_naive_s:.2f}", f"{t_naive_s / t_s:.2f}x", ""),
        ("drag on frame 41: previewed trail shows after (ms)", f"{edit['preview']:.0f}",
         "", "", "while held"),
        ("  drop: re-solved track lands after (ms)", f"{edit['resolve']:.0f}",
         f"{edit['naive']:.0f}", "", ""),
        ("  max UI stall during the drag and re-solve (ms)", f"{edit['stall']:.1f}",
         f"{edit['naive']:.0f}", f"{edit['naive'] / edit['stall']:.1f}x",
         f"<= {STALL_BAR_MS:.0f}: {verdict(edit['stall'] <= STALL_BAR_MS)}"),
        ("max UI stall, saving a 200k-point project (ms)", f"{s_ours:.1f}", f"{s_naive:.1f}",
         f"{s_naive / s_ours:.1f}x", f"<= {STALL_BAR_MS:.0f}: {verdict(s_ours <= STALL_BAR_MS)}"),
        ("  time to save (s)", f"{s_s:.2f}", "", "", ""),
        (f"playback, distinct frames/s (video {fps:g} fps)", f"{p_ours:.1f}", f"{p_naive:.1f}",
         f"{p_ours / p_naive:.2f}x" if p_naive else "-",
         f">= {0.95 * fps:.1f}: {verdict(p_ours >= 0.95 * fps)}"),
    ]
    if hd_result is not None:
        h_ours, h_naive, h_fps = hd_result
        rows.append((f"playback 1280x720 bigbuckbunny (video {h_fps:g} fps)", f"{h_ours:.1f}",
                     f"{h_naive:.1f}", f"{h_ours / h_naive:.2f}x" if h_naive else "-",
                     f">= {0.95 * h_fps:.1f}: {verdict(h_ours >= 0.95 * h_fps)}"))
    else:
        rows.append(("playback 1280x720", "skipped: ../shared/data absent", "", "", ""))
    head = ("measure", "ours (worker / clock)", "UI thread / tick", "ratio", "bar")
    widths = [max(len(r[i]) for r in [*rows, head]) for i in range(5)]
    line = " | ".join(h.ljust(w) for h, w in zip(head, widths, strict=True))
    print(line)
    print("-+-".join("-" * w for w in widths))
    for r in rows:
        print(" | ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
