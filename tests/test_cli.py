"""The ``livesketch`` command: subcommands, help texts, summaries and plain errors."""

from __future__ import annotations

import subprocess
import sys

import pytest
from conftest import REPO
from test_core_commands import make_project

from livesketch.cli import main
from livesketch.core.project_file import save_project


def run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "livesketch", *args], cwd=REPO,
                          capture_output=True, text=True, timeout=300)


def test_help_lists_every_subcommand():
    import re

    out = run_cli("--help")
    assert out.returncode == 0
    listed = set(re.findall(r"^    (\w+)\s", out.stdout, flags=re.MULTILINE))
    assert {"app", "info", "track", "deform", "animate", "export"} <= listed


def test_info_summarises_a_project(tmp_path, capsys):
    path = tmp_path / "p.livesketch"
    save_project(make_project(), path)
    assert main(["info", str(path)]) == 0
    text = capsys.readouterr().out
    assert "control points: 2  tracked: 1" in text
    assert "4 strokes (0 decoration, 0 rigid), 2 layers" in text
    assert "frames: 5  fps: 24  size: 64 x 48" in text
    assert "missing: the video has moved?" in text


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["info", "/no/such/file.mp4"], "there is no file or folder at /no/such/file.mp4"),
        (["/no/such/project.livesketch"], "there is no project file at"),
    ],
)
def test_bad_paths_give_a_plain_error_and_exit_2(args, words, capsys):
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.startswith("livesketch: error: ") and words in err
    assert "Traceback" not in err


def test_a_broken_project_is_reported_by_field(tmp_path, capsys):
    path = tmp_path / "bad.livesketch"
    path.write_text('{"format": "livesketch.project", "version": 1, "sketch": {"strokes": 3}}')
    assert main(["info", str(path)]) == 2
    assert "sketch.strokes: expected a list" in capsys.readouterr().err


def test_the_main_job_renders_the_example_where_there_is_no_display(tmp_path):
    import os

    import numpy as np
    from PIL import Image

    out = tmp_path / "fish.gif"
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    proc = subprocess.run([sys.executable, "-m", "livesketch", "--example", "--out", str(out)],
                          cwd=REPO, capture_output=True, text=True, timeout=600, env=env)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip().splitlines()[-1] == str(out.resolve())
    with Image.open(out) as gif:
        assert gif.n_frames == 72 and gif.size[0] == 640
        frames = []
        for k in (0, 36):
            gif.seek(k)
            frames.append(np.asarray(gif.convert("L"), dtype=np.int16))
    ink = [(f < 128).sum() for f in frames]
    assert min(ink) > 500, "the drawing is missing from a frame"
    assert np.abs(frames[0] - frames[1]).mean() > 1.0, "the drawing does not move"


def test_help_of_each_pipeline_stage():
    for name in ("track", "deform", "animate", "export", "info"):
        out = run_cli(name, "--help")
        assert out.returncode == 0 and out.stdout.startswith("usage: livesketch " + name)
