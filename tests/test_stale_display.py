"""A DISPLAY that names no running X server: render headless, never abort."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
from pathlib import Path

import pytest

from livesketch.commands.app import has_display, x_server_answers

REPO = Path(__file__).resolve().parents[1]
NOBODY = ":987"  # no X server listens there on a test machine


def test_no_server_at_a_display_means_no_display(monkeypatch):
    assert not x_server_answers(NOBODY)
    assert not x_server_answers("127.0.0.1:987")
    monkeypatch.setenv("DISPLAY", NOBODY)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.delenv("QT_QPA_PLATFORM", raising=False)
    assert not has_display() or not sys.platform.startswith("linux")


def test_a_listening_local_socket_counts_as_a_server():
    if not sys.platform.startswith("linux"):
        pytest.skip("abstract sockets are Linux's")
    with socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) as server:
        server.bind("\0/tmp/.X11-unix/X986")  # where an X server on :986 listens too
        server.listen(1)
        assert x_server_answers(":986")
        assert x_server_answers(":986.0")
    assert x_server_answers("a display name of another form")  # left for Qt to judge


def test_the_example_renders_headless_with_a_stale_display(tmp_path):
    out = tmp_path / "fish.gif"
    env = {k: v for k, v in os.environ.items() if k not in ("WAYLAND_DISPLAY", "QT_QPA_PLATFORM")}
    env["DISPLAY"] = NOBODY
    proc = subprocess.run([sys.executable, "-m", "livesketch", "--example", "--out", str(out)],
                          cwd=REPO, capture_output=True, text=True, timeout=600, env=env)
    assert proc.returncode == 0, proc.stderr  # Qt aborted here (exit 134) before
    assert proc.stdout.strip().splitlines()[-1] == str(out.resolve())
    assert out.stat().st_size > 10_000


def test_a_raster_export_with_a_stale_display_is_written(tmp_path):
    import numpy as np

    from livesketch.core.animation import AnimationGeometry
    from livesketch.io.geometry_npz import save_npz

    rest = np.array([[10.0, 10.0], [60.0, 10.0], [60.0, 40.0]])
    geo = AnimationGeometry(rest_points=rest, stroke_offsets=np.array([0, 3]),
                            frames=np.stack([rest + [t, 0.0] for t in range(4)]), fps=12.0,
                            width=80.0, height=50.0)
    npz = save_npz(geo, tmp_path / "a.npz")
    out = tmp_path / "a.gif"
    env = {k: v for k, v in os.environ.items() if k not in ("WAYLAND_DISPLAY", "QT_QPA_PLATFORM")}
    env["DISPLAY"] = NOBODY
    proc = subprocess.run([sys.executable, "-m", "livesketch", "export", str(npz), str(out)],
                          cwd=REPO, capture_output=True, text=True, timeout=300, env=env)
    assert proc.returncode == 0, proc.stderr
    assert out.stat().st_size > 0
