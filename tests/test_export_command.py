"""``livesketch export INPUT OUT``: the command a user runs, end to end."""

from __future__ import annotations

import json
import sys
import types

import pytest
from browser.synthetic import two_strokes
from PIL import Image

from livesketch.cli import main
from livesketch.commands.export import load_animation_input
from livesketch.core.errors import ExportError


@pytest.fixture(autouse=True)
def _full_qt_app(qapp):
    """Render inside pytest-qt's QApplication: a bare QGuiApplication made by the renderer
    would stay for the whole session and break the widget tests that run later."""
    return qapp


@pytest.fixture
def geometry_file(tmp_path):
    from livesketch.io.geometry_npz import save_npz

    path = tmp_path / "walk.npz"
    save_npz(two_strokes(n_frames=8, fps=4.0), path)
    return path


def test_export_gif_with_options(tmp_path, geometry_file, capsys):
    out = tmp_path / "walk.gif"
    code = main(["export", str(geometry_file), str(out), "--frames", "2:6", "--speed", "2",
                 "--width", "100", "--quiet"])
    assert code == 0
    with Image.open(out) as im:
        assert im.n_frames == 4 and im.info["loop"] == 0
        assert im.info["duration"] in (120, 130)  # 8 fps after doubling the speed
    assert "4 frames" in capsys.readouterr().out


def test_export_lottie_fps_and_progress_bar(tmp_path, geometry_file, capsys):
    out = tmp_path / "walk.json"
    assert main(["export", str(geometry_file), str(out), "--fps", "2"]) == 0
    doc = json.loads(out.read_text())
    assert doc["fr"] == 2.0 and doc["op"] == 4
    assert "exporting" in capsys.readouterr().err


def test_unknown_ending_is_exit_2_with_the_list(tmp_path, geometry_file, capsys):
    assert main(["export", str(geometry_file), str(tmp_path / "walk.webm")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("livesketch: error:") and ".svg" in err and ".mp4" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["walk.npz"]


def test_bad_frame_range_is_an_argument_error(geometry_file, tmp_path):
    with pytest.raises(SystemExit) as exit_:
        main(["export", str(geometry_file), str(tmp_path / "a.svg"), "--frames", "3"])
    assert exit_.value.code == 2


def test_missing_input_says_so(tmp_path, capsys):
    assert main(["export", str(tmp_path / "none.npz"), str(tmp_path / "a.svg")]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_project_input_goes_through_the_pipeline(tmp_path, monkeypatch):
    project = tmp_path / "bird.livesketch"
    project.write_text("{}")
    fake = types.ModuleType("livesketch.pipeline")
    fake.animation_from_project = lambda path: two_strokes(n_frames=3)
    monkeypatch.setitem(sys.modules, "livesketch.pipeline", fake)
    assert load_animation_input(project).n_frames == 3


def test_other_inputs_are_refused(tmp_path):
    odd = tmp_path / "drawing.svg"
    odd.write_text("<svg/>")
    with pytest.raises(ExportError, match=r"geometry file \(.npz\) or a project"):
        load_animation_input(odd)
