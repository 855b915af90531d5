"""kill -9 at random moments of a scripted app session (autosave, save, restore, a second
crash): the work of every completed step is offered back each time."""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from test_ui_support import write_clip

TESTS = Path(__file__).resolve().parent
RUNS = int(os.environ.get("LIVESKETCH_CRASH_RUNS", "20"))


def _start(mode: str, folder: Path) -> subprocess.Popen:
    env = {**os.environ, "QT_QPA_PLATFORM": "offscreen",
           "PYTHONPATH": os.pathsep.join([str(TESTS), str(TESTS.parent)])}
    return subprocess.Popen([sys.executable, str(TESTS / "crash_app.py"), mode, str(folder)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
                            cwd=TESTS.parent)


def _lines_until(proc, done, timeout=90.0) -> list[str]:
    """Read lines until ``done(lines)`` is true (or the process ends)."""
    lines: list[str] = []
    end = time.monotonic() + timeout
    while time.monotonic() < end and not done(lines):
        line = proc.stdout.readline()
        if not line:
            break
        lines.append(line.strip())
    return lines


def _kill(proc) -> None:
    proc.send_signal(signal.SIGKILL)
    proc.wait()


def _restore(folder: Path) -> int:
    proc = _start("restore", folder)
    lines = _lines_until(proc, lambda ls: any(x.startswith("RESTORED") for x in ls))
    _kill(proc)
    restored = [x for x in lines if x.startswith("RESTORED")]
    assert restored, proc.stderr.read()[-2000:]
    return int(restored[0].split()[1])


def test_kill_9_at_random_moments_loses_no_completed_step(tmp_path):
    rng = random.Random(15)
    clip, _ = write_clip(tmp_path / "clip-src", n_frames=6)
    for run in range(RUNS):
        folder = tmp_path / f"run{run}"
        folder.mkdir()
        os.symlink(clip, folder / "clip")
        proc = _start("work", folder)
        target = rng.randint(1, 6)  # kill while working on the step after this one
        lines = _lines_until(proc, lambda ls, t=target: f"AUTOSAVED {t}" in ls)
        time.sleep(rng.uniform(0.0, 0.4))
        _kill(proc)
        lines += [x.strip() for x in proc.stdout.read().splitlines()]
        done = [int(x.split()[1]) for x in lines if x.startswith(("AUTOSAVED", "SAVED"))]
        assert done, f"run {run}: the session never completed a step"
        completed = max(done)
        first = _restore(folder)  # after the first crash
        assert completed <= first <= completed + 1, (run, lines, first)
        # a second crash right after the restore, before any autosave: offered again
        second = _restore(folder)
        assert second == first, (run, first, second)


@pytest.fixture(autouse=True)
def _no_qt_here():
    """The sessions run in their own processes; nothing here needs the test's Qt app."""
    return None
