"""Run the app on a virtual display, do a session with real X input, take screenshots.

Starts Xvfb, runs ``python -m livesketch --example`` in it with fresh settings, and with xdotool
(real X events through the X server: pointer motion, button presses, key strokes) adds
four control points, tracks, steps to a later frame, drags a point while the new trail
is previewed, undoes, redoes and saves through the Save As dialog. Three screenshots:

1. ``1-example-opened.png``: the example as a new user first sees it;
2. ``2-tracked-later-frame.png``: after Track, on a later frame, trails showing;
3. ``3-dragging-a-point.png``: during the drag of a point on that frame (live re-solve).

Usage: ``python scripts/screenshots_app.py [--out FOLDER]``. Needs Xvfb, xdotool and
ImageMagick's ``import``. Prints what it did and where the screenshots are.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from PIL import Image
from xvfb_session import REPO, missing_tool, run, virtual_display, wait_for_window

PANE_BACKGROUND = np.array([0x2B, 0x2B, 0x2B])
NEW_POINTS = [(245.0, 110.0), (155.0, 135.0), (250.0, 170.0), (235.0, 140.0)]


class Session:
    def __init__(self, env: dict, out: Path) -> None:
        self.env = env
        self.out = out
        self.window = ""

    def xdo(self, *args: str) -> str:
        return run("xdotool", *args, env=self.env)

    def shot(self, name: str) -> Path:
        path = self.out / name
        run("import", "-window", "root", str(path), env=self.env)
        print(f"screenshot: {path}")
        return path

    def grab(self) -> np.ndarray:
        tmp = self.out / ".grab.png"
        run("import", "-window", "root", str(tmp), env=self.env)
        image = np.asarray(Image.open(tmp).convert("RGB"))
        tmp.unlink()
        return image

    def video_rect(self) -> tuple[float, float, float]:
        """Screen position of video pixel (0, 0)'s corner and the zoom, found on screen:
        the video is the big non-background block in the left pane."""
        img = self.grab().astype(int)
        h, w = img.shape[:2]
        left = img[:, : w // 2]
        not_bg = np.abs(left - PANE_BACKGROUND).sum(axis=2) > 30
        rows = np.flatnonzero(not_bg.mean(axis=1) > 0.5)
        cols = np.flatnonzero(not_bg[rows].mean(axis=0) > 0.9) if len(rows) else []
        if len(rows) < 50 or len(cols) < 50:
            raise RuntimeError("could not find the video on screen")
        # The longest run of rows is the video (menus and bars are short).
        runs = np.split(rows, np.flatnonzero(np.diff(rows) > 1) + 1)
        block = max(runs, key=len)
        top, bottom = block[0], block[-1] + 1
        cols = np.flatnonzero(not_bg[top:bottom].mean(axis=0) > 0.9)
        col_runs = np.split(cols, np.flatnonzero(np.diff(cols) > 1) + 1)
        widest = max(col_runs, key=len)  # not the window's light border beside the pane
        x0, x1 = widest[0], widest[-1] + 1
        zoom = (x1 - x0) / 480.0
        return float(x0), float(top), zoom

    def to_screen(self, rect, x: float, y: float) -> tuple[int, int]:
        x0, y0, zoom = rect
        return int(round(x0 + (x + 0.5) * zoom)), int(round(y0 + (y + 0.5) * zoom))

    def click(self, sx: int, sy: int) -> None:
        self.xdo("mousemove", str(sx), str(sy))
        time.sleep(0.1)
        self.xdo("click", "1")
        time.sleep(0.3)

    def key(self, *keys: str) -> None:
        for k in keys:
            self.xdo("key", k)
            time.sleep(0.15)

    def find_color(self, rgb: tuple[int, int, int], region) -> tuple[int, int] | None:
        img = self.grab().astype(int)
        x0, y0, x1, y1 = region
        part = img[y0:y1, x0:x1]
        near = (np.abs(part - np.array(rgb)).sum(axis=2) < 40).astype(np.float32)
        if near.sum() < 20:
            return None
        # The filled disc is where that colour is densest (its trail is thin).
        from scipy.ndimage import uniform_filter

        density = uniform_filter(near, size=13)
        y, x = np.unravel_index(int(np.argmax(density)), density.shape)
        return int(x) + x0, int(y) + y0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(Path(tempfile.gettempdir()) /
                                             "livesketch-screenshots"))
    args = parser.parse_args()
    tool = missing_tool()
    if tool is not None:
        print(f"screenshots_app: {tool} is not installed", file=sys.stderr)
        return 2
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    with virtual_display(90, 139) as (env, home):
        # The user's own command: ``livesketch --example``.
        app = subprocess.Popen([sys.executable, "-m", "livesketch", "--example"],
                               env=env, cwd=str(home))
        try:
            return _session(app, env, home, out)
        finally:
            if app.poll() is None:
                app.kill()


def _session(app: subprocess.Popen, env: dict, home: Path, out: Path) -> int:
    """The scripted session, with screenshots at three moments; 0 when it all held."""
    s = Session(env, out)
    s.window = wait_for_window(app, env)
    time.sleep(2.5)  # the example's video opens and the first frame paints
    s.shot("1-example-opened.png")

    rect = s.video_rect()
    print(f"video on screen at ({rect[0]:.0f}, {rect[1]:.0f}), zoom {rect[2]:.2f}")
    for x, y in NEW_POINTS:
        s.click(*s.to_screen(rect, x, y))
    print("added four points with clicks")
    s.key("ctrl+t")
    print("Track All (Ctrl+T) ...")
    time.sleep(20)  # the tracker works in its own process; the UI stays live
    for _ in range(40):
        s.xdo("key", "Right")
    time.sleep(0.8)
    s.shot("2-tracked-later-frame.png")

    # Drag point 9 (the first one added; its colour is the 9th of the palette).
    x0, y0, zoom = rect
    region = (int(x0), int(y0), int(x0 + 480 * zoom), int(y0 + 320 * zoom))
    found = s.find_color((0xFA, 0xBE, 0xD4), region)
    if found is None:
        print("point 9 not found on screen: dragging where it was clicked")
        found = s.to_screen(rect, *NEW_POINTS[0])
    sx, sy = found
    s.xdo("mousemove", str(sx), str(sy))
    s.xdo("mousedown", "1")
    for i in range(1, 11):
        s.xdo("mousemove", str(sx + 2 * i), str(sy - i))
        time.sleep(0.05)
    time.sleep(2.0)  # hold: the live preview of the new trail arrives meanwhile
    s.shot("3-dragging-a-point.png")
    s.xdo("mouseup", "1")
    time.sleep(2.0)
    print("dragged point 9 on frame 41; undo, redo")
    s.key("ctrl+z", "ctrl+shift+z")
    saved = home / "fish-session.livesketch"
    s.key("ctrl+s")
    time.sleep(1.5)
    s.xdo("type", "--delay", "20", str(saved))
    s.key("Return")
    for _ in range(50):
        if saved.exists():
            break
        time.sleep(0.2)
    print(f"saved through the Save As dialog: {saved.exists()} ({saved})")
    time.sleep(0.5)
    # Without a window manager the closed dialog leaves the X focus nowhere.
    s.xdo("windowfocus", s.window)
    time.sleep(0.3)
    s.key("ctrl+q")
    try:
        code = app.wait(15)
    except subprocess.TimeoutExpired:
        code = None
    print(f"app exit status after Ctrl+Q: {code}")
    if code is None:
        s.shot("x-still-open-after-quit.png")
    if not saved.exists():
        return 1
    sys.path.insert(0, str(REPO))
    from livesketch.core.project_file import load_project

    points = load_project(saved).motions[0].points
    dragged = next(p for p in points if p.id == 8)
    print(f"saved project: {len(points)} points, {sum(p.track is not None for p in points)}"
          f" tracked; point 9 keyframes on frames {sorted(dragged.keyframes)}")
    ok = len(points) == 12 and sorted(dragged.keyframes) == [0, 40]
    return 0 if ok and code == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
