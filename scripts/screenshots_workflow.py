"""An artist's workflow on real material (issue 16), on a virtual display with real X input.

Starts Xvfb and the app with fresh settings and drives it only with xdotool (real
pointer and key events through the X server), as a new user would: New Project on
``goat.mp4`` with an OpenMoji drawing (OpenMoji has no horse: its cat, the closest
animal outline there, six paths), chosen through the file dialogs -> the Rigid brush
dragged along the cat's head only (its outline turns green there, nowhere else), then
back to Draw -> seven clicks on the goat and a click beside one point -> Track All
Points -> Map Points -> the wheel over the side panel (it scrolls; the fields keep
their values) -> type 2 into the Motion panel's Speed -> click the timeline at frame
61 -> Flip Drawing -> Export a GIF -> the window at 1024 x 640. To know where to click,
the app process writes where its widgets are on screen, and the model's state, into a
JSON file twice a second (``--inner`` mode); the script checks the state after each
step and takes a screenshot.

Screenshots (in ``--out``): ``1-new-project.png``, ``2-rigid-head.png``,
``3-points-clicked.png``, ``4-tap-beside-a-point.png``, ``5-tracked.png``,
``6-mapped.png``, ``7-panel-scrolled.png``, ``8-speed-typed.png``,
``9-timeline-tap.png``, ``10-flipped.png``, ``11-export-dialog.png``,
``12-exported.png``, ``13-small-window.png``.

Usage: ``python scripts/screenshots_workflow.py [--out FOLDER]``; needs Xvfb, xdotool and
ImageMagick's ``import`` (``.ci/setup-xvfb.sh`` installs them) and ``../shared/data``.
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

import numpy as np
from xvfb_session import REPO, missing_tool, run, virtual_display, wait_for_window

SHARED = Path(os.environ.get("LIVESKETCH_SHARED_DATA", REPO.parent / "shared" / "data"))
VIDEO = SHARED / "videos" / "goat.mp4"
DRAWING = SHARED / "sketches" / "openmoji" / "1F408_cat.svg"
#: Where a user would click on the goat on frame 1 (video pixels): head, neck, chest,
#: back, rump, front leg, hind leg.
GOAT_POINTS = [(515, 100), (495, 155), (520, 215), (430, 160), (385, 215), (440, 345),
               (362, 365)]
TAPPED_FRAME = 60  # 0-based: "Frame 61" on the timeline
#: The cat's head in the drawing's own units (its 72 x 72 viewBox; the cat faces left):
#: x0, y0, x1, y1. Only the outline's run from the chin round the ear to the brow lies
#: in it; the chest line, the nearest other stroke, stays 4 units off.
HEAD_BOX = (0.0, 18.0, 15.0, 38.0)
RIGID_RGB = (0x1A, 0x9E, 0x3A)  # how the sketch pane shows rigid strokes (sketch_pane.py)


def in_head(x: float, y: float) -> bool:
    return HEAD_BOX[0] <= x <= HEAD_BOX[2] and HEAD_BOX[1] <= y <= HEAD_BOX[3]


# ---------------------------------------------------------------------- inside the app
def inner(state_path: str) -> int:
    """Run the app; every 500 ms write where things are on screen and the model's state."""
    sys.path.insert(0, str(REPO))
    from PySide6.QtCore import QPoint, QTimer
    from PySide6.QtWidgets import QApplication, QStyle, QStyleOptionSlider, QToolBar

    from livesketch.ui.app import run_app

    app = QApplication(sys.argv[:1])

    def centre(widget):
        if widget is None or not widget.isVisible():
            return None
        c = widget.mapToGlobal(widget.rect().center())
        return [c.x(), c.y()]

    def slider_at(slider, value: int):
        option = QStyleOptionSlider()
        slider.initStyleOption(option)
        style = slider.style()
        cc = QStyle.ComplexControl.CC_Slider
        groove = style.subControlRect(cc, option, QStyle.SubControl.SC_SliderGroove, slider)
        handle = style.subControlRect(cc, option, QStyle.SubControl.SC_SliderHandle, slider)
        x = groove.x() + handle.width() // 2 + QStyle.sliderPositionFromValue(
            slider.minimum(), slider.maximum(), value, groove.width() - handle.width())
        p = slider.mapToGlobal(QPoint(x, slider.height() // 2))
        return [p.x(), p.y()]

    def in_view(widget) -> bool:
        """Whether the widget's centre shows inside the side panel's scroll area."""
        port = widget.window().sketch_area.panel_scroll.viewport()
        return port.rect().contains(widget.mapTo(port, widget.rect().center()))

    def dump() -> None:
        from livesketch.ui.main_window import MainWindow

        windows = [w for w in app.topLevelWidgets() if isinstance(w, MainWindow)]
        if not windows:
            return
        w = windows[0]
        area, video, project = w.sketch_area, w.video_pane, w.document.project
        vo = video.mapToGlobal(video.rect().topLeft())

        def on_video(x, y):
            p = video.to_widget(float(x), float(y))
            return [vo.x() + p.x(), vo.y() + p.y()]

        pane = area.pane
        po = pane.mapToGlobal(pane.rect().topLeft())

        def on_sketch(x, y):
            p = pane.to_widget(float(x), float(y))
            return [po.x() + p.x(), po.y() + p.y()]

        toolbar = w.findChild(QToolBar, "main_toolbar")
        buttons = {}
        if toolbar is not None:
            for name, action in (("new", w.new_action), ("track", w.track_all_action)):
                buttons[name] = centre(toolbar.widgetForAction(action))
        for name, b in (("map", area.map_button), ("export", area.export_button),
                        ("flip", area.flip_button), ("other_match", area.other_match_button),
                        ("draw", area.tool_buttons["draw"]),
                        ("rigid", area.tool_buttons["rigid"]),
                        ("speed", area.adjust_widgets["speed"]),
                        ("offset_x", area.adjust_widgets["offset_x"])):
            buttons[name] = centre(b)
        motion = project.motions[0] if project.motions else None
        adjust = project.adjustment(motion.id) if motion is not None else None
        strokes = project.sketch.strokes
        dialog = w.export_dialog
        state = {
            "buttons": buttons,
            "title": w.windowTitle(),
            "video_open": w.video is not None,
            "video_points": [on_video(x, y) for x, y in GOAT_POINTS],
            "slider": {str(f): slider_at(w.timeline.slider, f)
                       for f in (0, TAPPED_FRAME)} if w.video is not None else {},
            "points": len(motion.points) if motion else 0,
            "selected": video.selected,
            "tracked": bool(motion and motion.points and all(p.track is not None
                                                             for p in motion.points)),
            "tracking": w.workflow.track_job is not None,
            "bindings": len(project.bindings),
            "mapping": w.sketch_flow.mapping,
            "source": project.sketch.source,
            "strokes": len(strokes),
            "first_point": strokes[0].points[0].tolist() if strokes else None,
            # Per stroke: id, rigidity, width, number of points, bounds x0 y0 x1 y1.
            "stroke_info": [[s.id, s.rigidity, s.width, len(s.points),
                             *s.points.min(axis=0).tolist(), *s.points.max(axis=0).tolist()]
                            for s in strokes],
            # The head's outline on screen, in stroke order (where a user would paint).
            "head_path": [on_sketch(x, y) for s in strokes for x, y in s.points.tolist()
                          if in_head(x, y)],
            "head_strokes": sorted({s.id for s in strokes
                                    for x, y in s.points.tolist() if in_head(x, y)}),
            "tool": pane.tools.tool,
            "brush_px": pane.tools.brush_px,
            "zoom": pane.zoom,
            "sketch_rect": [po.x(), po.y(), pane.width(), pane.height()],
            "canvas": [project.sketch.width, project.sketch.height],
            "speed": adjust.speed if adjust else None,
            "offset_x": adjust.offset[0] if adjust else None,
            "offset_field": area.adjust_widgets["offset_x"].value(),
            "panel_scroll": area.panel_scroll.verticalScrollBar().value(),
            "panel_visible": area.panel_scroll.isVisible(),
            "panel_left": area.panel_scroll.mapToGlobal(area.panel_scroll.rect().topLeft()).x(),
            "in_view": {name: in_view(widget) for name, widget in (
                ("flip", area.flip_button), ("speed", area.adjust_widgets["speed"]),
                ("offset_x", area.adjust_widgets["offset_x"]))},
            "sketch_pane_width": w.sketch_pane.width(),
            "frame": w.cursor.frame,
            "status": w.statusBar().currentMessage(),
            "notes": [n.text for n in w.notes_panel.notes()],
            "undo_text": w.undo_stack.undoText(),
            "undo_index": w.undo_stack.index(),
            "focus": next((name for name, f in area.adjust_widgets.items()
                           if app.focusWidget() in (f, f.lineEdit())), ""),
            "export": None if dialog is None or not dialog.isVisible() else {
                "path": centre(dialog.path_edit), "export": centre(dialog.export_button),
                "close": centre(dialog.close_button),
                "ready": dialog.geometry_ is not None,
                "width": dialog.width_spin.value(), "size": dialog.size_label.text(),
                "speed": dialog.speed_label.text(),
                "written": str(dialog.written) if dialog.written else "",
                "message": dialog.message.text()},
        }
        tmp = state_path + ".tmp"
        Path(tmp).write_text(json.dumps(state))
        os.replace(tmp, state_path)

    timer = QTimer()
    timer.timeout.connect(dump)
    timer.start(500)
    return run_app()


# ---------------------------------------------------------------------- outside: X input
class Session:
    def __init__(self, env: dict, out: Path, state: Path) -> None:
        self.env, self.out, self.state_path = env, out, state
        self.window = ""  # the main window's X id

    def focus(self) -> None:
        """Give the main window the keyboard, as a window manager does on a click (Xvfb
        has none: after a file dialog closes, key presses went nowhere)."""
        self.xdo("windowfocus", "--sync", self.window)

    def state(self) -> dict:
        return json.loads(self.state_path.read_text())

    def wait(self, what: str, condition, timeout: float = 60.0) -> dict:
        t0 = time.time()
        while time.time() - t0 < timeout:
            try:
                s = self.state()
                if condition(s):
                    return s
            except (OSError, ValueError, KeyError, TypeError, IndexError):
                pass
            time.sleep(0.25)
        raise RuntimeError(f"timed out waiting for: {what}")

    def settled(self, key: str) -> dict:
        """The state once ``key`` has kept its value for a second (a scroll has ended:
        the positions written before it are stale)."""
        last, since = object(), time.time()
        for _ in range(80):
            st = self.state()
            if st[key] != last:
                last, since = st[key], time.time()
            elif time.time() - since > 1.0:
                return st
            time.sleep(0.25)
        raise RuntimeError(f"{key} did not settle")

    def xdo(self, *args) -> None:
        run("xdotool", *[str(a) for a in args], env=self.env)

    def shot(self, name: str) -> None:
        time.sleep(0.6)  # one more dump and repaint
        path = self.out / name
        run("import", "-window", "root", str(path), env=self.env)
        print(f"screenshot: {path}")

    def click(self, at, pause: float = 0.4) -> None:
        self.xdo("mousemove", int(at[0]), int(at[1]))
        time.sleep(0.15)
        self.xdo("click", 1)
        time.sleep(pause)

    def type_path(self, title: str, path: Path) -> None:
        """Type a file name into the file dialog titled ``title`` once it shows, and
        accept it."""
        for _ in range(120):
            found = run("xdotool", "search", "--onlyvisible", "--name", title, env=self.env,
                        check=False).split()
            if found:
                break
            time.sleep(0.25)
        else:
            raise RuntimeError(f"the file dialog “{title}” did not open")
        time.sleep(0.8)  # its file list is filled in after it shows
        self.xdo("windowfocus", "--sync", found[-1])
        self.xdo("type", "--delay", "15", str(path))
        self.xdo("key", "Return")


def pixels(path: Path, rect) -> np.ndarray:
    """The part of a screenshot inside ``rect`` (x, y, w, h), RGB."""
    from PIL import Image

    x, y, w, h = rect
    with Image.open(path) as image:
        return np.asarray(image.convert("RGB"), dtype=np.int16)[y:y + h, x:x + w]


def rigid_head(s: Session, home: Path, check) -> dict:
    """Select the Rigid brush, drag it along the cat's head only, and check that only the
    head's span of its stroke became rigid, in the model and on screen; back to Draw.
    The rigid rows of ``stroke_info``, for the check after the flip."""
    st = s.state()
    before, head_ids = st["stroke_info"], set(st["head_strokes"])
    s.click(st["buttons"]["rigid"])
    s.wait("the Rigid brush", lambda st: st["tool"] == "rigid", timeout=10)
    st = s.settled("sketch_rect")  # the hint under the pane changed: it may have refitted
    rect = st["sketch_rect"]
    run("import", "-window", "root", str(home / "before.png"), env=s.env)
    reference = pixels(home / "before.png", rect)  # no brush circle: the pointer is off it
    path = np.array(st["head_path"], dtype=float).reshape(-1, 2)
    if len(path) < 3 or len(head_ids) != 1:
        raise RuntimeError(f"the head's outline: {len(path)} points of strokes "
                           f"{sorted(head_ids)} inside {HEAD_BOX}; one stroke expected")
    check(True, f"the head's outline: {len(path)} points of stroke {sorted(head_ids)} in "
                f"{HEAD_BOX} (drawing units), on screen from "
                f"{path.min(axis=0).round().tolist()} to {path.max(axis=0).round().tolist()}")
    # One drag along it, the pointer moving at most 4 px at a time, as a hand would.
    s.xdo("mousemove", *np.round(path[0]).astype(int))
    time.sleep(0.15)
    s.xdo("mousedown", 1)
    time.sleep(0.1)
    for a, b in zip(path, path[1:], strict=False):
        steps = max(1, int(np.ceil(np.hypot(*(b - a)) / 4.0)))
        for k in range(1, steps + 1):
            s.xdo("mousemove", *np.round(a + (b - a) * k / steps).astype(int))
            time.sleep(0.01)
    time.sleep(0.1)
    s.xdo("mouseup", 1)
    st = s.wait("the rigid span", lambda st: st["undo_text"].startswith("Rigidity"),
                timeout=10)
    s.shot("2-rigid-head.png")

    # The model: the head's stroke was cut where the brush left it; only the covered
    # piece is rigid, and it lies in the head (give or take the brush's reach); the
    # other pieces and every other stroke are as they were.
    old, new = {r[0]: r for r in before}, {r[0]: r for r in st["stroke_info"]}
    rigid = [r for r in st["stroke_info"] if r[1] > 1.0]
    reach = st["brush_px"] / st["zoom"] + max(r[2] for r in before) / 2
    x0, y0, x1, y1 = HEAD_BOX
    in_box = all(r[4] >= x0 - reach and r[5] >= y0 - reach and r[6] <= x1 + reach
                 and r[7] <= y1 + reach for r in rigid)
    pieces = [r for i, r in new.items() if i in head_ids or i not in old]
    rest = [r for r in pieces if r[1] == 1.0]

    def bounds(rows):
        return [min(r[4] for r in rows), min(r[5] for r in rows),
                max(r[6] for r in rows), max(r[7] for r in rows)]

    whole = np.allclose(bounds(pieces), bounds([old[i] for i in head_ids]), atol=1e-6)
    others = [i for i in old if i not in head_ids]
    kept = all(new.get(i) == old[i] for i in others)
    check(len(rigid) == 1 and in_box and rest and whole and kept,
          f"Rigid on the head: {len(rigid)} rigid span (×{rigid[0][1]:g}) of stroke "
          f"{sorted(head_ids)}, x {rigid[0][4]:.1f}..{rigid[0][6]:.1f}, y {rigid[0][5]:.1f}"
          f"..{rigid[0][7]:.1f}; the rest of that stroke ({len(rest)} piece(s), to x "
          f"{bounds(rest)[2]:.1f}) and the {len(others)} other strokes unchanged; "
          f"“{st['undo_text']}”" if rigid and rest else
          f"Rigid on the head: {len(rigid)} rigid and {len(rest)} other piece(s)")

    # The pixels: green only around the head's outline, the rest of the pane as before.
    shot = pixels(s.out / "2-rigid-head.png", rect)
    same_place = st["sketch_rect"] == rect and shot.shape == reference.shape
    margin = st["brush_px"] + max(r[2] for r in before) * st["zoom"] + 4
    lo = np.floor(path.min(axis=0) - rect[:2] - margin).astype(int)
    hi = np.ceil(path.max(axis=0) - rect[:2] + margin).astype(int)
    near = np.zeros(shot.shape[:2], dtype=bool)
    near[max(lo[1], 0):hi[1] + 1, max(lo[0], 0):hi[0] + 1] = True
    green = np.abs(shot - np.array(RIGID_RGB)).max(axis=2) <= 40
    was_green = np.abs(reference - np.array(RIGID_RGB)).max(axis=2) <= 40
    changed = (shot != reference).any(axis=2) if same_place else np.ones_like(near)
    check(same_place and not was_green.any() and green[near].sum() >= 100
          and not green[~near].any() and not changed[~near].any(),
          f"on screen: {int(green[near].sum())} green pixels around the head, "
          f"{int(green[~near].sum())} elsewhere; {int(changed[~near].sum())} pixels of the "
          f"pane changed away from the head (box {lo.tolist()}..{hi.tolist()} in the pane)")

    s.click(st["buttons"]["draw"])
    s.wait("the Draw tool", lambda st: st["tool"] == "draw", timeout=10)
    return {r[0]: r for r in rigid}


def session(s: Session, home: Path) -> list[str]:
    problems: list[str] = []

    def check(ok: bool, text: str) -> None:
        print(("ok: " if ok else "PROBLEM: ") + text)
        if not ok:
            problems.append(text)

    st = s.wait("the window", lambda st: st["buttons"].get("new") is not None)
    s.click(st["buttons"]["new"], 0.2)
    s.type_path("choose a video", VIDEO)
    s.type_path("Choose a sketch", DRAWING)
    st = s.wait("the project", lambda st: st["video_open"] and DRAWING.stem in st["source"])
    check(st["strokes"] > 0, f"New Project on {VIDEO.name} with {DRAWING.name}: "
                             f"{st['strokes']} strokes on a {st['canvas']} canvas")
    s.shot("1-new-project.png")

    rigid = rigid_head(s, home, check)
    st = s.state()

    for k, at in enumerate(st["video_points"]):
        s.click(at, 0.5)
        s.wait(f"point {k + 1}", lambda st, k=k: st["points"] == k + 1)
    st = s.state()
    check(st["points"] == len(GOAT_POINTS), f"{st['points']} points clicked on the goat")
    s.shot("3-points-clicked.png")

    # A click 15 px beside point 1 selects it rather than adding a point, and says so.
    x, y = st["video_points"][0]
    s.click((x + 15, y), 0.6)
    st = s.state()
    check(st["points"] == len(GOAT_POINTS) and st["selected"] == 0
          and st["status"].startswith("Point 1 selected"),
          f"a click beside point 1 selected it: “{st['status']}”")
    s.shot("4-tap-beside-a-point.png")

    s.click(st["buttons"]["track"])
    st = s.wait("tracking", lambda st: st["tracked"] and not st["tracking"], timeout=600)
    check(True, "Track All Points: every point tracked")
    s.shot("5-tracked.png")

    s.click(st["buttons"]["map"])
    st = s.wait("Map Points", lambda st: st["bindings"] and not st["mapping"], timeout=120)
    check(st["bindings"] == len(GOAT_POINTS), f"Map Points placed {st['bindings']} points; "
                                              f"{len(st['notes'])} note(s): {st['notes']}")
    s.shot("6-mapped.png")

    # The wheel over the panel's fields scrolls the panel; the fields keep their values.
    scroll, offset = st["panel_scroll"], st["offset_field"]
    s.xdo("mousemove", *[int(v) for v in st["buttons"]["offset_x"]])
    time.sleep(0.2)
    for _ in range(4):
        s.xdo("click", 5)
        time.sleep(0.15)
    s.wait("the panel to scroll", lambda st: st["panel_scroll"] > scroll, timeout=10)
    st = s.settled("panel_scroll")
    check(st["offset_field"] == offset and st["offset_x"] == offset,
          f"the wheel scrolled the panel ({scroll} -> {st['panel_scroll']}) and left "
          f"Offset x at {st['offset_field']}")
    s.shot("7-panel-scrolled.png")

    check(st["in_view"]["speed"], "Speed is in view")
    s.focus()
    s.click(st["buttons"]["speed"], 0.3)
    st = s.wait("the keyboard in Speed", lambda st: st["focus"] == "speed", timeout=5)
    s.xdo("key", "ctrl+a")
    s.xdo("type", "--delay", "60", "2")
    s.xdo("key", "Return")
    st = s.wait("the typed speed", lambda st: st["speed"] == 2.0, timeout=10)
    check(st["points"] == len(GOAT_POINTS), "typed 2 into Speed: the motion's speed is 2 "
                                            "and no point was deleted")
    s.shot("8-speed-typed.png")

    s.click(st["slider"][str(TAPPED_FRAME)], 0.6)
    st = s.wait("the timeline", lambda st: abs(st["frame"] - TAPPED_FRAME) <= 1, timeout=10)
    check(True, f"a click on the timeline went to frame {st['frame'] + 1}")
    s.shot("9-timeline-tap.png")

    # Further down for Flip Drawing (in the Canvas box), with the wheel again: over the
    # row names this time (Speed has the keyboard now, so it would take the wheel).
    s.xdo("mousemove", int(st["panel_left"] + 25), int(st["buttons"]["speed"][1]))
    for _ in range(10):
        s.xdo("click", 5)
        time.sleep(0.1)
    s.wait("Flip Drawing in view", lambda st: st["in_view"]["flip"], timeout=10)
    st = s.settled("panel_scroll")
    check(st["speed"] == 2.0 and st["offset_x"] == offset, "scrolled to Flip Drawing; Speed "
                                                           "and Offset x kept their values")
    before = st["first_point"]
    s.click(st["buttons"]["flip"])
    st = s.wait("the flip", lambda st: st["first_point"] != before and not st["mapping"],
                timeout=120)
    flipped = abs(st["first_point"][0] - (st["canvas"][0] - before[0])) < 1e-6
    check(flipped and st["undo_text"] == "Flip drawing",
          f"Flip Drawing: first stroke starts at {st['first_point']} (was {before}); the "
          f"points mapped again into the same undo step “{st['undo_text']}”")
    # The head's rigid span flipped with the drawing: same id and rigidity, mirrored.
    width = st["canvas"][0]
    now = {r[0]: r for r in st["stroke_info"] if r[1] > 1.0}
    mirrored = now.keys() == rigid.keys() and all(
        np.allclose(now[i][4:], [width - r[6], r[5], width - r[4], r[7]], atol=1e-6)
        for i, r in rigid.items())
    check(mirrored, f"the head's rigid span flipped with it: now x "
                    f"{', '.join(f'{r[4]:.1f}..{r[6]:.1f}' for r in now.values())}")
    s.shot("10-flipped.png")

    s.click(st["buttons"]["export"], 1.0)
    st = s.wait("the export dialog", lambda st: st["export"] and st["export"]["ready"],
                timeout=120)
    e = st["export"]
    check(e["width"] > 0 and "512" in e["size"], f"export width {e['width']} ({e['size']}); "
                                                 f"speed row: {e['speed']}")
    s.shot("11-export-dialog.png")
    target = home / "goat-cat.gif"
    s.click(e["path"])
    s.xdo("key", "ctrl+a")
    s.xdo("type", "--delay", "10", str(target))
    s.click(e["export"])
    st = s.wait("the export", lambda st: st["export"]["written"], timeout=300)
    s.shot("12-exported.png")
    size = None
    if target.exists():
        from PIL import Image

        with Image.open(target) as gif:
            size = gif.size
    check(size is not None and max(size) == 512, f"exported {target.name}: {size} px")
    s.click(st["export"]["close"])

    # A small screen: the side panel gives way to the drawing.
    s.xdo("windowsize", s.window, 1024, 640)
    st = s.wait("the small window", lambda st: not st["panel_visible"], timeout=10)
    check(st["sketch_pane_width"] >= 400,
          f"at 1024 x 640 the panel folded away; the drawing is {st['sketch_pane_width']} "
          "px wide")
    s.shot("13-small-window.png")
    return problems


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(Path(tempfile.gettempdir()) /
                                             "livesketch-workflow-screenshots"))
    parser.add_argument("--inner", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.inner:
        return inner(args.inner)
    tool = missing_tool()
    if tool is not None:
        print(f"screenshots_workflow: {tool} is not installed (.ci/setup-xvfb.sh installs "
              "it)", file=sys.stderr)
        return 2
    for needed in (VIDEO, DRAWING):
        if not needed.exists():
            print(f"screenshots_workflow: {needed} is absent (the real material is kept in "
                  "../shared/data)", file=sys.stderr)
            return 2
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    with virtual_display(190, 239) as (env, home):
        state = home / "state.json"
        app = subprocess.Popen([sys.executable, __file__, "--inner", str(state)], env=env,
                               cwd=str(home))
        try:
            s = Session(env, out, state)
            s.window = wait_for_window(app, env)
            time.sleep(2.5)
            problems = session(s, home)
            print("session finished" + (f" with {len(problems)} problem(s)" if problems else ""))
            return 1 if problems else 0
        finally:
            if app.poll() is None:
                app.kill()


if __name__ == "__main__":
    sys.exit(main())
