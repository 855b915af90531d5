"""Ctrl-C while an export draws its frames, made deterministic (the random-timing test in
test_faults_runaway.py hit the original SystemError in about 1 run of 23)."""

import dataclasses
import os
import signal

import numpy as np
from browser.synthetic import two_strokes

import livesketch.render as render
from livesketch import cli
from livesketch.io.geometry_npz import save_npz


def _animation(tmp_path):
    g = two_strokes(n_frames=40)
    wiggle = 20 * np.sin(np.arange(40) / 7.0)[:, None, None]
    save_npz(dataclasses.replace(g, frames=g.rest_points[None] + wiggle), tmp_path / "a.npz")
    old = tmp_path / "old.mp4"
    old.write_bytes(b"the user's earlier export")
    return tmp_path / "a.npz", old


def _draw_then(monkeypatch, on_third):
    real = render.render_frame_array
    calls = []

    def drawing(*args, **kwargs):
        calls.append(1)
        if len(calls) == 3:
            on_third()
        return real(*args, **kwargs)

    monkeypatch.setattr(render, "render_frame_array", drawing)
    return calls


def test_an_interrupt_inside_a_qt_call_ends_with_130_and_keeps_the_old_file(
        tmp_path, monkeypatch, capsys):
    npz, old = _animation(tmp_path)

    def inside_qt():
        # What Python's signal handler does inside a C++ call: the KeyboardInterrupt
        # comes out as a SystemError ("returned a result with an exception set").
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt:
            # Implicitly chained (__context__), as the real one is: no "from".
            raise SystemError(  # noqa: B904
                "<built-in method> returned a result with an exception set")

    _draw_then(monkeypatch, inside_qt)
    code = cli.main(["export", str(npz), str(old), "--overwrite", "--quiet"])
    err = capsys.readouterr().err
    assert code == 130 and "interrupted" in err and "Traceback" not in err
    assert old.read_bytes() == b"the user's earlier export"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.npz", "old.mp4"]


def test_ctrl_c_between_frames_stops_the_export_with_130_and_nothing_left(
        tmp_path, monkeypatch, capsys):
    npz, old = _animation(tmp_path)
    calls = _draw_then(monkeypatch, lambda: os.kill(os.getpid(), signal.SIGINT))
    code = cli.main(["export", str(npz), str(old), "--overwrite", "--quiet"])
    err = capsys.readouterr().err
    assert code == 130 and "Traceback" not in err
    assert len(calls) == 3  # the frame being drawn finished; no frame after it was drawn
    assert old.read_bytes() == b"the user's earlier export"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.npz", "old.mp4"]
    # The terminal's own Ctrl-C handling is back once the export has ended.
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
