"""The sketch half of the workflow on a virtual display, with real X input and screenshots.

Starts Xvfb and the app on the bundled example (``run_app(example=True)``, the code
behind ``livesketch --example``) with fresh settings. The app is driven only with
xdotool (real pointer and key events through the X server); to know where to click,
the app process writes where its widgets and the drawing's strokes are on screen into a
JSON file twice a second (``--inner`` mode), and reports the model's state there too,
which the script checks after each step:

Track All -> a later frame -> Import Sketch (an OpenMoji fish from ../shared/data, when
present, through the file dialog) -> Map Points -> drag a mapped point -> draw a stroke
-> rigidity brush on one stroke and a slider drag -> decoration brush on another ->
New Layer and the layer brush -> Preview, Play -> Export (GIF) -> undo everything.

Screenshots: ``1-video-pane-tracked.png``, ``0-mapped-points.png``,
``2a-rigid-and-decoration.png`` (rigid stroke green, decoration grey),
``2-sketch-brushes.png`` (layer brush: layer colours), ``3-preview-mid-animation.png``,
``4-export-dialog.png``.

Usage: ``python scripts/screenshots_sketch.py [--out FOLDER]``; needs Xvfb, xdotool and
ImageMagick's ``import``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from xvfb_session import REPO, missing_tool, run, virtual_display, wait_for_window

SHARED = Path(os.environ.get("LIVESKETCH_SHARED_DATA", REPO.parent / "shared" / "data"))


# ---------------------------------------------------------------------- inside the app
def inner(state_path: str) -> int:
    """Run the app; every 500 ms write where things are on screen and the model's state."""
    sys.path.insert(0, str(REPO))
    sys.path.insert(0, str(REPO / "tests"))
    from PySide6.QtCore import QTimer
    from PySide6.QtWidgets import QApplication, QToolBar

    from livesketch.ui.app import run_app

    app = QApplication(sys.argv[:1])

    def centre(widget):
        if widget is None or not widget.isVisible():
            return None
        c = widget.mapToGlobal(widget.rect().center())
        return [c.x(), c.y()]

    def dump() -> None:
        from livesketch.ui.main_window import MainWindow

        windows = [w for w in app.topLevelWidgets() if isinstance(w, MainWindow)]
        if not windows:
            return
        w = windows[0]
        area, pane, project = w.sketch_area, w.sketch_pane, w.document.project
        origin = pane.mapToGlobal(pane.rect().topLeft())

        def screen(x, y):
            p = pane.to_widget(float(x), float(y))
            return [origin.x() + p.x(), origin.y() + p.y()]

        toolbar = w.findChild(QToolBar, "main_toolbar")
        buttons = {name: centre(b) for name, b in area.tool_buttons.items()}
        for name, b in (("map", area.map_button), ("import", area.import_button),
                        ("preview", area.preview_box), ("export", area.export_button),
                        ("new_layer", area.new_layer_button), ("play", w.timeline.play_button),
                        ("slider", w.timeline.slider)):
            buttons[name] = centre(b)
        if toolbar is not None:
            buttons["track"] = centre(toolbar.widgetForAction(w.track_all_action))
            buttons["undo"] = centre(toolbar.widgetForAction(w.undo_action))
        handle = area.rigidity_slider
        groove = handle.mapToGlobal(handle.rect().topLeft())
        isolated = []
        if project.sketch.strokes and pane.zoom > 0:
            from test_ui_sketch_support import isolated_strokes

            isolated = [[sid, screen(*p)] for sid, p in
                        isolated_strokes(project.sketch, 14 / pane.zoom)[:2]]
        strokes = project.sketch.strokes
        lo, hi = [0.0, 0.0], [0.0, 0.0]
        if strokes:
            import numpy as np

            every = np.concatenate([s.points for s in strokes])
            lo, hi = every.min(axis=0).tolist(), every.max(axis=0).tolist()
        dialog = w.export_dialog
        state = {
            "buttons": buttons,
            "rigidity_slider": [groove.x(), groove.y(), handle.width(), handle.height(),
                                handle.minimum(), handle.maximum(), handle.value()],
            "pane": [origin.x(), origin.y(), pane.width(), pane.height()],
            "canvas": [screen(0, 0), screen(project.sketch.width, project.sketch.height)],
            "drawing_box": [screen(*lo), screen(*hi)],
            "bindings": [[b.point_id, screen(b.x, b.y), b.user_set] for b in project.bindings],
            "isolated": isolated,
            "tracked": bool(project.motions and all(p.track is not None
                                                    for p in project.motions[0].points)),
            "strokes": len(strokes),
            "source": project.sketch.source,
            "rigid": [s.id for s in strokes if s.rigidity > 1],
            "rigidity": {str(s.id): s.rigidity for s in strokes if s.rigidity > 1},
            "decoration": [s.id for s in strokes if s.role == "decoration"],
            "layers": {str(layer.id): sum(1 for s in strokes if s.layer_id == layer.id)
                       for layer in project.sketch.layers},
            "undo_index": w.undo_stack.index(),
            "frame": w.cursor.frame,
            "preview_frame": pane.shown_frame,
            "mapping": w.sketch_flow.mapping,
            "tool": pane.tools.tool,
            "export": None if dialog is None or not dialog.isVisible() else {
                "path": centre(dialog.path_edit), "export": centre(dialog.export_button),
                "close": centre(dialog.close_button),
                "ready": dialog.geometry_ is not None,
                "written": str(dialog.written) if dialog.written else "",
                "message": dialog.message.text()},
        }
        tmp = state_path + ".tmp"
        Path(tmp).write_text(json.dumps(state))
        os.replace(tmp, state_path)

    timer = QTimer()
    timer.timeout.connect(dump)
    timer.start(500)
    return run_app(example=True)


# ---------------------------------------------------------------------- outside: X input
class Session:
    def __init__(self, env: dict, out: Path, state: Path) -> None:
        self.env, self.out, self.state_path = env, out, state

    def state(self) -> dict:
        return json.loads(self.state_path.read_text())

    def wait(self, what: str, condition, timeout: float = 60.0) -> dict:
        t0 = time.time()
        while time.time() - t0 < timeout:
            try:
                s = self.state()
                if condition(s):
                    return s
            except (OSError, ValueError, KeyError, TypeError):
                pass
            time.sleep(0.25)
        raise RuntimeError(f"timed out waiting for: {what}")

    def xdo(self, *args) -> None:
        run("xdotool", *[str(a) for a in args], env=self.env)

    def shot(self, name: str) -> None:
        path = self.out / name
        run("import", "-window", "root", str(path), env=self.env)
        print(f"screenshot: {path}")

    def click(self, at, pause: float = 0.4) -> None:
        self.xdo("mousemove", int(at[0]), int(at[1]))
        time.sleep(0.1)
        self.xdo("click", 1)
        time.sleep(pause)

    def drag(self, points, hold: float = 0.0) -> None:
        self.xdo("mousemove", int(points[0][0]), int(points[0][1]))
        time.sleep(0.1)
        self.xdo("mousedown", 1)
        for p in points[1:]:
            self.xdo("mousemove", int(p[0]), int(p[1]))
            time.sleep(0.03)
        time.sleep(hold)
        self.xdo("mouseup", 1)
        time.sleep(0.5)


def session(s: Session, home: Path) -> list[str]:
    problems: list[str] = []

    def check(ok: bool, text: str) -> None:
        print(("ok: " if ok else "PROBLEM: ") + text)
        if not ok:
            problems.append(text)

    st = s.wait("the window", lambda st: st["buttons"].get("track") is not None)
    start_index = st["undo_index"]
    s.click(st["buttons"]["track"])
    st = s.wait("tracking", lambda st: st["tracked"], timeout=180)
    check(True, "Track All Points clicked; every point tracked")
    sx, sy = st["buttons"]["slider"]
    s.click((sx + 40, sy), 1.0)  # a later frame on the timeline
    s.shot("1-video-pane-tracked.png")

    svg = SHARED / "sketches" / "openmoji" / "1F41F_fish.svg"
    if svg.exists():
        s.click(st["buttons"]["import"], 1.5)
        s.xdo("type", "--delay", "15", str(svg))
        s.xdo("key", "Return")
        st = s.wait("the import", lambda st: "1F41F" in st["source"])
        check(True, f"imported {svg.name} through the file dialog: {st['strokes']} strokes")
    else:
        print(f"skipped the import: {svg} is absent")
    time.sleep(0.8)
    st = s.state()
    s.click(st["buttons"]["map"])
    st = s.wait("Map Points", lambda st: st["bindings"] and not st["mapping"], timeout=90)
    check(st["tool"] == "points", f"Map Points placed {len(st['bindings'])} points")
    time.sleep(0.8)
    s.shot("0-mapped-points.png")

    pid, (bx, by), _ = st["bindings"][0]
    s.drag([(bx, by), (bx + 6, by + 4), (bx + 10, by + 8)])
    st = s.wait("the point drag", lambda st: any(b[0] == pid and b[2] for b in st["bindings"]))
    check(True, f"dragged mapped point {pid + 1}: user_set")

    s.click(st["buttons"]["draw"])
    (x0, y0), (x1, y1) = st["canvas"]
    n = st["strokes"]
    s.drag([(x0 + 20 + 6 * k, y0 + 18 + (k % 3)) for k in range(15)])
    st = s.wait("the drawn stroke", lambda st: st["strokes"] == n + 1)
    check(True, "drew a stroke with the mouse")

    (rid, rat), (did, dat) = st["isolated"][:2]
    s.click(st["buttons"]["rigid"])
    s.drag([rat, (rat[0] + 2, rat[1] + 1)])
    st = s.wait("rigidity", lambda st: rid in st["rigid"])
    check(st["rigid"] == [rid], f"rigidity brush painted stroke {rid}")
    gx, gy, gw, gh, lo, hi, value = st["rigidity_slider"]
    # The handle sits at value's place along the groove; drag it to the right.
    hx = gx + 8 + (gw - 16) * (value - lo) / (hi - lo)
    s.drag([(hx, gy + gh / 2)] + [(hx + 12 * k, gy + gh / 2) for k in range(1, 8)])
    st = s.wait("the slider", lambda st: st["rigidity"].get(str(rid), 0) > value)
    check(True, f"slider drag: stroke {rid} rigidity {st['rigidity'][str(rid)]}")

    s.click(st["buttons"]["decoration"])
    s.drag([dat, (dat[0] + 2, dat[1] + 1)])
    st = s.wait("decoration", lambda st: did in st["decoration"])
    check(True, f"decoration brush marked stroke {did}")
    s.xdo("mousemove", int(st["canvas"][1][0] - 10), int(st["canvas"][0][1] + 10))
    time.sleep(0.5)
    s.shot("2a-rigid-and-decoration.png")

    s.click(st["buttons"]["new_layer"])
    st = s.wait("a new layer", lambda st: len(st["layers"]) == 2)
    (lx0, ly0), (lx1, ly1) = st["drawing_box"]
    xc = lx0 + 0.28 * (lx1 - lx0)
    s.drag([(xc, ly0 - 4 + (ly1 - ly0 + 8) * k / 12) for k in range(13)])
    st = s.wait("the layer brush", lambda st: min(st["layers"].values()) > 0)
    check(True, f"layer brush: strokes per layer {st['layers']}")
    s.xdo("mousemove", int(lx1 + 30), int(ly0 - 20))
    time.sleep(0.5)
    s.shot("2-sketch-brushes.png")

    s.click(st["buttons"]["preview"])
    s.click(st["buttons"]["play"], 1.6)
    s.shot("3-preview-mid-animation.png")
    st = s.state()
    check(st["preview_frame"] >= 0, f"preview showing animation frame {st['preview_frame']}")
    s.click(st["buttons"]["play"])

    s.click(st["buttons"]["export"], 1.0)
    st = s.wait("the export dialog", lambda st: st["export"] and st["export"]["ready"])
    target = home / "fish.gif"
    s.click(st["export"]["path"])
    s.xdo("key", "ctrl+a")
    s.xdo("type", "--delay", "10", str(target))
    s.click(st["export"]["export"])
    st = s.wait("the export", lambda st: st["export"]["written"], timeout=120)
    time.sleep(0.5)
    s.shot("4-export-dialog.png")
    check(target.exists() and target.stat().st_size > 1000, f"exported {target}")
    s.click(st["export"]["close"])

    for _ in range(st["undo_index"] - start_index):
        s.click(st["buttons"]["undo"], 0.25)
    st = s.wait("undo all", lambda st: st["undo_index"] == start_index, timeout=30)
    check(not st["bindings"] and not st["tracked"], "undid the whole session")
    return problems


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(Path(tempfile.gettempdir()) /
                                             "livesketch-sketch-screenshots"))
    parser.add_argument("--inner", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.inner:
        return inner(args.inner)
    tool = missing_tool()
    if tool is not None:
        print(f"screenshots_sketch: {tool} is not installed", file=sys.stderr)
        return 2
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    with virtual_display(140, 189) as (env, home):
        state = home / "state.json"
        app = subprocess.Popen([sys.executable, __file__, "--inner", str(state)], env=env,
                               cwd=str(home))
        try:
            s = Session(env, out, state)
            wait_for_window(app, env)
            time.sleep(2.5)
            problems = session(s, home)
            print("session finished" + (f" with {len(problems)} problem(s)" if problems else ""))
            return 1 if problems else 0
        finally:
            if app.poll() is None:
                app.kill()


if __name__ == "__main__":
    sys.exit(main())
