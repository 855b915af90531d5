"""Runaway work: modest drawings deform in bounded memory and time, and what cannot fit
is refused in words."""

from __future__ import annotations

import numpy as np
import pytest
from runaway_support import many_small_paths, one_long_path, run_capped

from livesketch.core.errors import DeformError

GB = 2**30


@pytest.mark.parametrize("make, seconds", [(many_small_paths, 120), (one_long_path, 60)],
                         ids=["20000 small paths", "one 20000-point path"])
def test_deform_of_a_modest_drawing_stays_within_1_5_gb(tmp_path, make, seconds):
    svg, targets = make(tmp_path)
    code, took, peak, err = run_capped(
        ["deform", str(svg), "--targets", str(targets), "--out", str(tmp_path / "o.npz")],
        cap_bytes=6 * GB, timeout=600)
    assert code == 0, err[-800:]
    assert took < seconds
    assert peak < 1.5 * GB


def test_a_5000_point_scribble_deforms_in_seconds(tmp_path):
    import time

    from livesketch.deform import deform_animation

    pts = np.random.default_rng(2).uniform(50, 950, (5000, 2))
    rest = pts[[0, 2500, 4999]]
    targets = rest[None] + np.arange(3)[:, None, None] * np.array([2.0, 1.0])
    t0 = time.perf_counter()
    g = deform_animation([pts], rest, targets)
    assert time.perf_counter() - t0 < 30
    assert g.frames.shape[0] == 3 and np.isfinite(g.frames).all()
    # the drawing still follows its control points
    assert np.abs(g.frames[2, 0] - (pts[0] + [4.0, 2.0])).max() < 5.0


def test_tiny_strokes_ride_the_mesh_and_still_follow_a_rigid_motion():
    from livesketch.deform import deform_animation

    rng = np.random.default_rng(5)
    starts = rng.uniform(0, 300, (400, 2))
    strokes = [s + np.array([[0.0, 0.0], [1.5, 1.0]]) for s in starts]
    rest = np.array([[0.0, 0.0], [300.0, 0.0], [0.0, 300.0]])
    strokes += [rest[[0, 1]], rest[[0, 2]]]  # long strokes reach the handles
    shift = np.array([25.0, -10.0])
    g = deform_animation(strokes, rest, np.stack([rest, rest + shift]))
    assert np.abs(g.frames[1] - (g.rest_points + shift)).max() < 1e-6


def test_an_animation_too_large_for_memory_is_refused_in_words():
    from livesketch.deform.simplify import check_output_size

    check_output_size(100_000, 100)
    with pytest.raises(DeformError, match=r"GB\); at most 2 GB"):
        check_output_size(2_000_000, 1000)


@pytest.mark.parametrize("css", ["a" * 100_000, "/*" + "a{b:c}" * 20_000,
                                 "g {" + "stroke:red;" * 10_000],
                         ids=["unclosed rule", "unclosed comment", "unclosed block"])
def test_a_large_unclosed_style_sheet_imports_in_linear_time(tmp_path, css):
    import time

    from livesketch.io.svg_import import load_svg

    svg = tmp_path / "s.svg"
    svg.write_text('<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10"><style>'
                   f'{css}</style><path d="M0 0 L5 5" stroke="#000"/></svg>')
    t0 = time.perf_counter()
    sketch = load_svg(svg)
    assert time.perf_counter() - t0 < 2.0 and len(sketch.strokes) == 1


def test_the_style_sheet_still_styles_by_tag_class_and_id(tmp_path):
    from livesketch.io.svg_import import load_svg

    svg = tmp_path / "s.svg"
    svg.write_text(
        '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10"><style>'
        "/* a comment */ path { stroke: #00ff00 } .thick { stroke-width: 3 !important }"
        " #red, .other { stroke: #ff0000 } @media print { path { stroke: #0000ff } }"
        '</style><path d="M0 0 L5 5"/><path class="thick" d="M0 1 L5 6"/>'
        '<path id="red" d="M0 2 L5 7"/></svg>')
    strokes = load_svg(svg).strokes
    assert [s.color for s in strokes] == ["#00ff00", "#00ff00", "#ff0000"]
    assert [s.width for s in strokes] == [1.0, 3.0, 1.0]


def test_import_sketch_runs_off_the_ui_thread(qtbot, tmp_path, monkeypatch):
    import threading

    from test_ui_support import make_window, wait_idle

    from livesketch.ui import projects

    window, _ = make_window(qtbot, tmp_path)
    real, seen = projects.load_sketch_file, []

    def slow_load(path, record=0):
        seen.append(threading.current_thread() is threading.main_thread())
        threading.Event().wait(0.5)
        return real(path, record)

    monkeypatch.setattr(projects, "load_sketch_file", slow_load)
    svg = tmp_path / "s.svg"
    svg.write_text('<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10">'
                   '<path d="M0 0 L5 5" stroke="#000"/></svg>')
    window.projects.import_sketch(str(svg))
    assert len(window.document.project.sketch.strokes) == 0  # not yet: the UI goes on
    wait_idle(qtbot, window)
    assert seen == [False]
    assert len(window.document.project.sketch.strokes) == 1


def test_ctrl_c_during_an_mp4_export_always_ends_with_130_and_no_traceback(tmp_path):
    import dataclasses
    import os
    import random
    import signal
    import subprocess
    import sys
    import time
    from pathlib import Path

    from browser.synthetic import two_strokes

    from livesketch.io.geometry_npz import save_npz

    g = two_strokes(n_frames=300)
    wiggle = 20 * np.sin(np.arange(300) / 7.0)[:, None, None]
    save_npz(dataclasses.replace(g, frames=g.rest_points[None] + wiggle), tmp_path / "a.npz")
    env = {**os.environ, "QT_QPA_PLATFORM": "offscreen"}
    rng = random.Random(11)
    for run in range(8):
        out = tmp_path / "out.mp4"
        proc = subprocess.Popen(
            [sys.executable, "-m", "livesketch", "export", str(tmp_path / "a.npz"), str(out),
             "--quiet", "--scale", "2"], env=env, stderr=subprocess.PIPE, text=True,
            cwd=Path(__file__).resolve().parents[1])
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and proc.poll() is None and not any(
                p.name.startswith(".out.mp4.") for p in tmp_path.iterdir()):
            time.sleep(0.01)
        time.sleep(rng.uniform(0.0, 0.6))  # somewhere among the frames
        proc.send_signal(signal.SIGINT)
        err = proc.communicate(timeout=60)[1]
        assert "Traceback" not in err and "SystemError" not in err, (run, err[-1500:])
        if proc.returncode == 0:  # the export finished before the signal
            out.unlink()
            continue
        assert proc.returncode == 130, (run, err[-800:])
        assert sorted(p.name for p in tmp_path.iterdir()) == ["a.npz"]


def _gif_peak(tmp_path, n_frames: int) -> int:
    """Peak RSS of a separate ``livesketch export`` of an ``n_frames`` GIF, 1200 px wide."""
    import dataclasses
    import subprocess
    import sys

    from browser.synthetic import two_strokes

    from livesketch.io.geometry_npz import save_npz

    g = two_strokes(n_frames=n_frames)
    wiggle = 20 * np.sin(np.arange(n_frames) / 7.0)[:, None, None]
    save_npz(dataclasses.replace(g, frames=g.rest_points[None] + wiggle),
             tmp_path / f"a{n_frames}.npz")
    script = ("import resource, sys\n"
              "from livesketch.cli import main\n"
              "code = main(sys.argv[1:])\n"
              "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)\n"
              "sys.exit(code)\n")
    done = subprocess.run(
        [sys.executable, "-c", script, "export", str(tmp_path / f"a{n_frames}.npz"),
         str(tmp_path / f"a{n_frames}.gif"), "--width", "1200", "--quiet"],
        capture_output=True, text=True, timeout=300,
        env={**__import__("os").environ, "QT_QPA_PLATFORM": "offscreen"})
    assert done.returncode == 0, done.stderr[-800:]
    return int(done.stdout.strip().splitlines()[-1]) * 1024


def test_a_long_gif_export_does_not_hold_its_frames(tmp_path):
    short, long = _gif_peak(tmp_path, 40), _gif_peak(tmp_path, 240)
    # 200 more indexed 1200 x 900 frames are 216 MB: a writer that keeps them shows it
    assert long < short + 60 * 2**20, (short / 2**20, long / 2**20)
    from PIL import Image

    with Image.open(tmp_path / "a240.gif") as gif:
        assert gif.n_frames == 240
