"""What both screenshot scripts need: a virtual X display, the app's window on it, and
commands run against it (xdotool, ImageMagick's ``import``)."""

from __future__ import annotations

import contextlib
import os
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SCREEN = (1440, 900)
TOOLS = ("Xvfb", "xdotool", "import")


def run(*cmd: str, env=None, check: bool = True) -> str:
    """Run a command with a time limit; its stdout, or an error naming the command."""
    out = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=60)
    if check and out.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed: {out.stderr.strip()}")
    return out.stdout


def missing_tool() -> str | None:
    """The first of Xvfb, xdotool and import that is not installed, or None."""
    return next((tool for tool in TOOLS if shutil.which(tool) is None), None)


def free_display(first: int, last: int) -> int:
    """A display number in ``first..last`` with no X server (each script has its own range
    so the two can run at once)."""
    for n in range(first, last + 1):
        if not Path(f"/tmp/.X11-unix/X{n}").exists() and not Path(f"/tmp/.X{n}-lock").exists():
            return n
    raise RuntimeError(f"no free X display number between :{first} and :{last}")


@contextlib.contextmanager
def virtual_display(first: int, last: int) -> Iterator[tuple[dict, Path]]:
    """Start Xvfb at ``SCREEN`` size; yield the environment for the app (fresh HOME and
    settings, this checkout on PYTHONPATH) and that HOME. Everything is removed after."""
    home = Path(tempfile.mkdtemp(prefix="livesketch-xvfb-"))
    display = free_display(first, last)
    xvfb = subprocess.Popen(["Xvfb", f":{display}", "-screen", "0",
                             f"{SCREEN[0]}x{SCREEN[1]}x24", "-nolisten", "tcp"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    env = {k: v for k, v in os.environ.items() if k != "QT_QPA_PLATFORM"}
    env.update(DISPLAY=f":{display}", HOME=str(home), XDG_CONFIG_HOME=str(home / "config"),
               XDG_DATA_HOME=str(home / "data"), PYTHONPATH=str(REPO))
    try:
        for _ in range(100):
            if Path(f"/tmp/.X11-unix/X{display}").exists():
                break
            time.sleep(0.05)
        yield env, home
    finally:
        xvfb.terminate()
        xvfb.wait(10)
        shutil.rmtree(home, ignore_errors=True)


def wait_for_window(app: subprocess.Popen, env: dict, name: str = "Live Sketch") -> str:
    """The X id of the app's window once it is shown, placed at (0, 0) and sized to the
    screen; an error when the app exits first or no window appears in 30 s."""
    for _ in range(300):
        if app.poll() is not None:
            print(f"the app exited early (status {app.returncode}); on Linux Qt's xcb "
                  "plugin needs libxcb-cursor0", file=sys.stderr)
            raise RuntimeError("the app exited before its window appeared")
        found = run("xdotool", "search", "--onlyvisible", "--name", name,
                    env=env, check=False).split()
        if found:
            run("xdotool", "windowmove", found[0], "0", "0", env=env)
            run("xdotool", "windowsize", found[0], str(SCREEN[0]), str(SCREEN[1]), env=env)
            return found[0]
        time.sleep(0.1)
    raise RuntimeError("the app window did not appear")
