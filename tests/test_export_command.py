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


def test_a_fast_gif_reports_the_frames_and_rate_it_holds(tmp_path, geometry_file, capsys):
    out = tmp_path / "fast.gif"  # 8 frames at 4 fps: 2 s, asked at 60 fps = 120 frames
    assert main(["export", str(geometry_file), str(out), "--fps", "60", "--quiet"]) == 0
    assert capsys.readouterr().out.strip() == (
        f"wrote {out} (100 frames, 2.00 s at 50 fps; 20 of 120 frames dropped: a GIF plays "
        f"at most 50 fps)")
    with Image.open(out) as im:
        total = 0
        for k in range(im.n_frames):
            im.seek(k)
            total += im.info["duration"]
    assert total == 2000


def test_fewer_png_frames_into_a_folder_of_frames_ask_then_leave_no_stale_frames(
        tmp_path, geometry_file, capsys):
    folder = tmp_path / "frames"
    assert main(["export", str(geometry_file), f"{folder}/", "--quiet"]) == 0
    (folder / "notes.txt").write_text("mine")
    (folder / "frame_7.png").write_bytes(b"not of the pattern")
    eight = {p.name: p.read_bytes() for p in folder.iterdir()}
    assert main(["export", str(geometry_file), f"{folder}/", "--frames", "0:3",
                 "--quiet"]) == 2
    assert "holds 8 frame files (frame_0000.png, ...): add --overwrite" in \
        capsys.readouterr().err
    assert {p.name: p.read_bytes() for p in folder.iterdir()} == eight
    assert main(["export", str(geometry_file), f"{folder}/", "--frames", "0:3", "--quiet",
                 "--overwrite"]) == 0
    assert sorted(p.name for p in folder.iterdir()) == [
        "frame_0000.png", "frame_0001.png", "frame_0002.png", "frame_7.png", "notes.txt"]
    assert (folder / "notes.txt").read_text() == "mine"


def test_fewer_png_frames_after_a_pattern_remove_only_that_patterns_frames(tmp_path,
                                                                          geometry_file):
    pattern = tmp_path / "walk_%03d.png"
    assert main(["export", str(geometry_file), str(pattern), "--quiet"]) == 0
    assert main(["export", str(geometry_file), str(tmp_path / "run_%03d.png"), "--quiet"]) == 0
    assert main(["export", str(geometry_file), str(pattern), "--frames", "2:4", "--quiet",
                 "--overwrite"]) == 0
    names = sorted(p.name for p in tmp_path.iterdir() if p.suffix == ".png")
    assert names == [f"run_{k:03d}.png" for k in range(8)] + ["walk_000.png", "walk_001.png"]


def test_a_frame_pattern_in_a_missing_folder_is_refused(tmp_path, geometry_file, capsys):
    missing = tmp_path / "nodir"
    assert main(["export", str(geometry_file), str(missing / "f_%03d.png"), "--quiet"]) == 2
    assert f"the folder {missing} does not exist" in capsys.readouterr().err
    assert not missing.exists()
    assert main(["export", str(geometry_file), str(missing / "frames") + "/", "--quiet"]) == 2
    assert f"the folder {missing / 'frames'} does not exist" in capsys.readouterr().err


def test_the_message_names_the_frame_pattern(tmp_path, geometry_file, capsys):
    pattern = tmp_path / "f_%03d.png"
    assert main(["export", str(geometry_file), str(pattern), "--quiet"]) == 0
    assert capsys.readouterr().out.startswith(f"wrote {pattern} (8 frames")


@pytest.mark.parametrize("option, message", [
    (["--width", "100000"], "the output width 100000 px is too large: at most 16384 px"),
    (["--scale", "1000"], "pixels, too large: at most 16384 pixels a side"),
])
def test_a_huge_output_size_is_refused_in_words(tmp_path, geometry_file, capsys, option,
                                                message):
    out = tmp_path / "big.gif"
    assert main(["export", str(geometry_file), str(out), "--quiet", *option]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert not out.exists()


def test_a_project_exports_with_its_saved_settings_unless_told_otherwise(tmp_path,
                                                                         monkeypatch):
    from livesketch.core.model import ExportSettings, Project
    from livesketch.core.project_file import save_project

    project = tmp_path / "p.livesketch"
    save_project(Project(export=ExportSettings(width=400, fps=2.0, background="#102030")),
                 project)
    monkeypatch.setattr("livesketch.pipeline.animation_from_project",
                        lambda path: two_strokes(n_frames=8, fps=4.0))  # 240 x 180
    out = tmp_path / "saved.gif"
    assert main(["export", str(project), str(out), "--quiet"]) == 0
    with Image.open(out) as im:
        assert im.size == (400, 300) and im.n_frames == 4  # 2 s at the saved 2 fps
        assert im.convert("RGB").getpixel((1, 1)) == (0x10, 0x20, 0x30)
    out2 = tmp_path / "told.gif"
    assert main(["export", str(project), str(out2), "--quiet", "--scale", "0.5",
                 "--background", "white"]) == 0
    with Image.open(out2) as im:
        assert im.size == (120, 90)
        assert im.convert("RGB").getpixel((1, 1)) == (255, 255, 255)
