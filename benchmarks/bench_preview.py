"""Live preview speed in the app: playback frames per second, slider and drag latency.

The bundled example is tracked, its points are mapped onto the drawing (Map Points),
and the preview's rig is rebuilt with a vertex budget that gives at least 2,500 mesh
vertices. Then, in the real main window under Qt (offscreen when there is no display):

* playback: every frame of the clip is shown in turn (timeline cursor moved, sketch
  pane repainted through ``paint_frame``) with nothing cached, frames per second;
  beside the batch way (what ``deform_project`` does: mesh, factor and solve the whole
  clip before the first frame can be shown, the same frames painted after), on a rig
  of the same size.
* rigidity slider: the time from a slider value to the repainted preview while the
  slider is held (the rig's low-rank update, ``prepare_rigidity`` / ``set_rigidity``),
  beside rebuilding the rig for the new rigidity (what a non-incremental app would do),
  and beside re-factoring it without the low-rank path.
* adjustment and mapped-point changes: targets recomputed (a spin box), rig rebuilt
  (a point dropped), and a point dropped by the fast path (the rig's handle moved,
  ``LayeredRig.move_handle``, checked against a fresh rebuild), each followed by the
  repaint.

Run: ``python benchmarks/bench_preview.py``. Bars (issue 8): playback of a 2,500-vertex
rig at >= 30 fps; a rigidity-slider drag updates the preview in <= 50 ms.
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
from PySide6.QtCore import QSettings, Qt, QTimer  # noqa: E402
from PySide6.QtWidgets import QApplication  # noqa: E402

from livesketch.pipeline import deform_project, track_motion  # noqa: E402
from livesketch.ui.app import build_main_window, example_document  # noqa: E402
from livesketch.ui.preview_engine import PreviewEngine  # noqa: E402
from livesketch.ui.scripted_dialogs import ScriptedDialogs  # noqa: E402

MIN_VERTICES = 2500
FPS_BAR = 30.0
SLIDER_BAR_MS = 50.0


def _wait(app, condition, timeout=120.0) -> None:
    t0 = time.perf_counter()
    while not condition():
        app.processEvents()
        time.sleep(0.002)
        if time.perf_counter() - t0 > timeout:
            raise TimeoutError("the app did not finish in time")


def _window(app, tmp: Path):
    document, video = example_document()
    track_motion(document.project.motions[0])  # tracking is not what is measured here
    window = build_main_window(document, video, dialogs=ScriptedDialogs(),
                               settings=QSettings(str(tmp / "s.ini"), QSettings.Format.IniFormat),
                               autosave_dir=tmp / "autosave")
    window.resize(1400, 820)
    window.show()
    app.processEvents()
    window.sketch_flow.map_points()
    _wait(app, lambda: not window.sketch_flow.mapping)
    return window


def _big_rig(window) -> int:
    """Rebuild the preview rig with enough vertices; returns their number."""
    flow = window.sketch_flow
    budget = MIN_VERTICES
    while True:
        flow.engine.vertex_budget = budget
        flow.engine.rebuild(window.document.project)
        n = len(flow.engine.geometry.mesh_vertices)
        if n >= MIN_VERTICES:
            return n
        budget = int(budget * MIN_VERTICES / max(n, 1) * 1.05) + 50


def _play_all(window, app, uncached: bool, with_video: bool = False) -> float:
    """Show every frame in turn (cursor + repaint); frames per second."""
    engine, pane, cursor = window.sketch_flow.engine, window.sketch_pane, window.cursor
    if uncached:
        engine.solved[:] = False
    n = cursor.n_frames
    t0 = time.perf_counter()
    for f in range(n):
        cursor.set(f)
        pane.repaint()
        if with_video:
            window.video_pane.repaint()
    app.processEvents()
    return n / (time.perf_counter() - t0)


def _slider_ms(window, app, values) -> list[float]:
    """Per value: time from the slider's new value to the repainted preview (held slider)."""
    area = window.sketch_area
    slider = area.rigidity_slider
    out = []
    slider.setSliderDown(True)
    for v in values:
        t0 = time.perf_counter()
        slider.setValue(int(v))  # -> low-rank update, solve and repaint, synchronously
        out.append(1000 * (time.perf_counter() - t0))
    slider.setSliderDown(False)
    app.processEvents()
    return out


def _median(xs) -> float:
    return float(np.median(np.asarray(xs)))


def main() -> int:
    app = QApplication.instance() or QApplication(sys.argv[:1])
    with tempfile.TemporaryDirectory() as tmp:
        window = _window(app, Path(tmp))
        project = window.document.project
        flow, area, pane = window.sketch_flow, window.sketch_area, window.sketch_pane
        n_vertices = _big_rig(window)
        area.set_preview(True)
        app.processEvents()
        n_frames = window.cursor.n_frames

        # -- playback
        fps_uncached = [_play_all(window, app, True) for _ in range(3)]
        fps_cached = [_play_all(window, app, False) for _ in range(3)]
        fps_side = [_play_all(window, app, True, with_video=True) for _ in range(3)]
        fps_side_cached = [_play_all(window, app, False, with_video=True) for _ in range(3)]
        # The batch way on the same rig size: mesh, factor and solve every frame first.
        batch_s = []
        for _ in range(2):
            t0 = time.perf_counter()
            other = PreviewEngine(vertex_budget=flow.engine.vertex_budget)
            other.set_transfers(list(flow.engine.transfers.values()))
            other.rebuild(project)
            for f in range(other.geometry.n_frames):
                other.frame(f)
            batch_s.append(time.perf_counter() - t0)
        batch_s = _median(batch_s)
        batch_fps = n_frames / (batch_s + n_frames / _median(fps_cached))
        batch_side_fps = n_frames / (batch_s + n_frames / _median(fps_side_cached))
        # deform_project (the export's own path, default budget) gives the same frames.
        check = deform_project(copy.deepcopy(project), flow.engine.current_transfers(project))
        assert check.n_frames == n_frames

        # -- rigidity slider on the most-drawn stroke (it has the most samples)
        sketch = project.sketch
        longest = max(sketch.strokes, key=lambda s: len(s.points))
        area.selection_changed([longest.id])
        window.cursor.set(n_frames // 2)
        slider = area.rigidity_slider
        slider.setSliderDown(True)  # sliderPressed: prepare_rigidity
        slider.setSliderDown(False)
        t0 = time.perf_counter()
        slider.setSliderDown(True)
        prepare_ms = 1000 * (time.perf_counter() - t0)
        values = list(range(2, 31)) + list(range(30, 1, -1))
        slider_ms = _slider_ms(window, app, values[1:])
        index = sketch.strokes.index(longest)

        def rebuild_with(value: float) -> float:
            longest.rigidity = float(value)
            flow.engine._built_from = None  # no fast path: mesh and factor again
            t = time.perf_counter()
            flow.engine.rebuild(project)
            pane.repaint()
            return 1000 * (time.perf_counter() - t)

        rebuild_ms = [rebuild_with(v) for v in (3, 9, 15, 21, 27)]

        def refactor_with(value: float) -> float:
            r = flow.engine._rigidity.copy()
            r[index] = value
            t = time.perf_counter()
            flow.engine.rig.rigidity = r
            flow.engine.rig.refactor()
            flow.engine.solved[:] = False
            pane.repaint()
            return 1000 * (time.perf_counter() - t)

        refactor_ms = [refactor_with(v) for v in (3, 9, 15, 21, 27)]

        # -- a spin box of the motion panel, and a dropped mapped point
        def adjust_ms(scale: float) -> float:
            t = time.perf_counter()
            area.adjust_widgets["scale"].setValue(scale)
            pane.repaint()
            return 1000 * (time.perf_counter() - t)

        adjust = [adjust_ms(s) for s in (1.1, 1.2, 1.3, 1.4, 1.5)]

        def point_ms() -> float:
            flow.engine._built_from = None  # no fast path: mesh and factor again
            t = time.perf_counter()
            flow.engine.rebuild(project)
            pane.repaint()
            return 1000 * (time.perf_counter() - t)

        point = [point_ms() for _ in range(3)]

        # -- a dropped mapped point, fast path: the rig's handle moved (move_handle)
        def fast_point_ms(b, dx: float) -> float:
            b.x += dx
            t = time.perf_counter()
            flow.engine.rebuild(project)
            pane.repaint()
            return 1000 * (time.perf_counter() - t)

        shown = window.cursor.frame
        fast = []
        for k in range(12):
            b = project.bindings[k % len(project.bindings)]
            fast.append(fast_point_ms(b, 0.5 if k % 4 < 2 else -0.5))
        fast_built = flow.engine._built_from is not None  # still the rig built above
        # The fast path's frame is the rebuilt one (same mesh): compare with a fresh rig.
        other = PreviewEngine(vertex_budget=flow.engine.vertex_budget)
        other.set_transfers(list(flow.engine.transfers.values()))
        other.rebuild(project)
        f = flow.engine.frame(shown)
        other.frame(f)
        same_mesh = np.array_equal(other.geometry.mesh_vertices,
                                   flow.engine.geometry.mesh_vertices)
        fast_err = float(np.abs(other.geometry.frames[f] - flow.engine.geometry.frames[f]).max()
                         / np.abs(other.geometry.frames[f]).max()) if same_mesh else np.nan

        # -- the same drop through the app: SetBinding, then the fast move on the window's
        #    own rig (or a worker-thread rebuild when the mesh must change); how long until
        #    the new preview is painted, and the longest UI-thread stall meanwhile
        from livesketch.core.commands import SetBinding

        def drop_in_app(dx: float) -> tuple[float, float]:
            b = project.bindings[0]
            before = flow.rebuilds + flow.moves
            ticks = [time.perf_counter()]
            timer = QTimer()
            timer.setTimerType(Qt.TimerType.PreciseTimer)
            timer.timeout.connect(lambda: ticks.append(time.perf_counter()))
            timer.start(2)
            t = time.perf_counter()
            window.undo.push(SetBinding(b.point_id, b.x + dx, b.y, motion_id=b.motion_id))
            while flow.rebuilds + flow.moves == before or flow._building is not None:
                app.processEvents()
                time.sleep(0.001)
            pane.repaint()
            done = time.perf_counter()
            timer.stop()
            gaps = np.diff(np.array(ticks + [done]))
            return 1000 * (done - t), 1000 * float(gaps.max())

        drops = [drop_in_app(dx) for dx in (0.5, -0.5, 0.5)]
        drop_latency = _median([d[0] for d in drops])
        drop_stall = max(d[1] for d in drops)
        window.undo_stack.setClean()
        window.close()

    rows = [
        ("playback, frames/s (2,5k-vertex rig)", _median(fps_uncached), batch_fps,
         "solve + paint per frame vs deform whole clip first", True),
        ("  same, frames already solved", _median(fps_cached), batch_fps, "", True),
        ("  side by side with the video frame", _median(fps_side), batch_side_fps, "", True),
        ("rigidity slider step, ms", _median(slider_ms), _median(rebuild_ms),
         "low-rank update vs rebuild the rig", False),
        ("  vs re-factoring without low rank, ms", _median(slider_ms), _median(refactor_ms),
         "", False),
        ("motion-panel value, ms", _median(adjust), _median(rebuild_ms),
         "retarget vs rebuild", False),
        ("mapped point dropped (rebuild), ms", _median(point), batch_s * 1000,
         "rebuild + 1 frame vs rebuild + every frame", False),
        ("mapped point moved (fast path), ms", _median(fast), _median(point),
         "move_handle + 1 frame vs rebuild + 1 frame", False),
        ("  in the app: new preview after, ms", drop_latency, _median(point),
         "drop in the window vs rebuild on the UI thread", False),
        ("  in the app: longest UI stall, ms", drop_stall, _median(point),
         "drop in the window vs rebuild on the UI thread", False),
    ]
    print(f"Live preview: bundled example, {n_vertices} mesh vertices, {n_frames} frames, "
          f"Qt platform {QApplication.platformName()}, slider prepare {prepare_ms:.1f} ms")
    print(f"{'measure':42s} {'ours':>10s} {'alternative':>12s} {'ratio':>8s}  alternative")
    for name, ours, alt, what, higher_better in rows:
        ratio = ours / alt if higher_better else alt / ours
        print(f"{name:42s} {ours:10.1f} {alt:12.1f} {ratio:7.1f}x  {what}")
    print(f"fast path: {len(fast)} drops, rig kept {fast_built}, same mesh as a rebuild "
          f"{same_mesh}, frame {f} vs fresh rebuild: max rel. difference {fast_err:.1e}, "
          f"worst drop {max(fast):.1f} ms")
    fps = min(_median(fps_uncached), _median(fps_side))
    worst = float(np.max(slider_ms))
    print(f"bar playback >= {FPS_BAR:.0f} fps: {'met' if fps >= FPS_BAR else 'MISSED'} "
          f"({fps:.1f} fps, the slower of sketch pane alone and side by side)")
    print(f"bar slider <= {SLIDER_BAR_MS:.0f} ms: "
          f"{'met' if worst <= SLIDER_BAR_MS else 'MISSED'} (median "
          f"{_median(slider_ms):.1f} ms, worst {worst:.1f} ms over {len(slider_ms)} steps)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
