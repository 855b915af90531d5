"""Nothing is overwritten without asking: export, deform, animate and the headless app.

An output that is one of the inputs is refused even with --overwrite; an existing output
is asked about on a terminal, refused elsewhere, replaced with --overwrite.
"""

from __future__ import annotations

import io
import json
import os
import sys

import pytest
from browser.synthetic import two_strokes
from test_animate_command import animate, inputs  # noqa: F401 - the module fixture
from test_deform_command import SVG, targets, write

from livesketch.cli import main
from livesketch.commands.overwrite import check_outputs, output_files, same_file
from livesketch.core.errors import ExportError


@pytest.fixture(autouse=True)
def _full_qt_app(qapp):
    """Render inside pytest-qt's QApplication (see test_export_command.py)."""
    return qapp


@pytest.fixture(autouse=True)
def _no_terminal(monkeypatch):
    """Run as a script would: stdin is not a terminal (tests that ask replace it)."""
    monkeypatch.setattr(sys, "stdin", io.StringIO(""))


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


@pytest.fixture
def geometry_file(tmp_path):
    from livesketch.io.geometry_npz import save_npz

    path = tmp_path / "walk.npz"
    save_npz(two_strokes(n_frames=8, fps=4.0), path)
    return path


def _snapshot(folder):
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir()) if p.is_file()}


# ------------------------------------------------------------------ the shared check
def test_same_file_sees_links_and_spellings(tmp_path):
    a = tmp_path / "a.json"
    a.write_text("{}")
    os.link(a, tmp_path / "hard.json")
    (tmp_path / "soft.json").symlink_to(a)
    assert same_file(a, tmp_path / "hard.json")
    assert same_file(a, tmp_path / "soft.json")
    assert same_file(a, tmp_path / "sub" / ".." / "a.json")
    assert not same_file(a, tmp_path / "b.json")


def test_an_input_is_refused_even_with_overwrite(tmp_path):
    src = tmp_path / "points.json"
    src.write_text("{}")
    with pytest.raises(ExportError, match=r"it is the input .*points\.json"):
        check_outputs([src], [tmp_path / "video.mp4", src], overwrite=True)
    assert src.read_text() == "{}"


def test_an_existing_output_is_refused_without_a_terminal(tmp_path):
    out = tmp_path / "m.json"
    out.write_text("old")
    with pytest.raises(ExportError, match=r"m\.json exists: add --overwrite to replace it"):
        check_outputs([out], [], overwrite=False, stdin=io.StringIO("y\n"))
    check_outputs([out], [], overwrite=True)  # passes
    check_outputs([tmp_path / "new.json"], [], overwrite=False)  # nothing there: passes


@pytest.mark.parametrize("answer, passes", [("y\n", True), ("yes\n", True), ("n\n", False),
                                            ("\n", False), ("", False)])
def test_a_terminal_is_asked(tmp_path, answer, passes):
    out = tmp_path / "m.json"
    out.write_text("old")
    err = io.StringIO()
    if passes:
        check_outputs([out], [], overwrite=False, stdin=_Terminal(answer), stderr=err)
    else:
        with pytest.raises(ExportError, match="was kept: nothing was written"):
            check_outputs([out], [], overwrite=False, stdin=_Terminal(answer), stderr=err)
    assert err.getvalue() == f"{out} exists: replace it? [y/N] "


def test_frame_files_of_the_pattern_only(tmp_path):
    for name in ("frame_0000.png", "frame_0012.png", "frame_12.png", "frame_0001.jpg",
                 "notes.txt", "walk_007.png"):
        (tmp_path / name).write_bytes(b"x")
    assert [p.name for p in output_files(f"{tmp_path}/")] == ["frame_0000.png",
                                                              "frame_0012.png"]
    assert [p.name for p in output_files(tmp_path / "walk_%03d.png")] == ["walk_007.png"]
    assert output_files(tmp_path / "run_%03d.png") == []


# ------------------------------------------------------------------ export
def test_export_refuses_an_existing_file_and_replaces_it_with_overwrite(tmp_path,
                                                                        geometry_file, capsys):
    out = tmp_path / "walk.svg"
    out.write_text("mine")
    assert main(["export", str(geometry_file), str(out)]) == 2
    err = capsys.readouterr().err
    assert f"{out} exists: add --overwrite to replace it" in err
    assert out.read_text() == "mine"
    assert main(["export", str(geometry_file), str(out), "--overwrite"]) == 0
    assert out.read_text().lstrip().startswith(("<?xml", "<svg"))


def test_export_asks_on_a_terminal(tmp_path, geometry_file, capsys, monkeypatch):
    out = tmp_path / "walk.svg"
    out.write_text("mine")
    monkeypatch.setattr(sys, "stdin", _Terminal("n\n"))
    assert main(["export", str(geometry_file), str(out)]) == 2
    assert f"{out} exists: replace it? [y/N]" in capsys.readouterr().err
    assert out.read_text() == "mine"
    monkeypatch.setattr(sys, "stdin", _Terminal("y\n"))
    assert main(["export", str(geometry_file), str(out)]) == 0
    assert out.read_text() != "mine"


def test_export_onto_its_input_is_refused_with_overwrite(tmp_path, geometry_file, capsys):
    before = geometry_file.read_bytes()
    assert main(["export", str(geometry_file), str(geometry_file), "--overwrite"]) == 2
    assert "it is the input" in capsys.readouterr().err
    assert geometry_file.read_bytes() == before


def test_export_onto_the_projects_video_is_refused(tmp_path, monkeypatch, capsys):
    import livesketch.core.project_file as project_file
    from livesketch.core.model import Motion, Project, VideoRef

    video = tmp_path / "clip.gif"
    video.write_bytes(b"GIF89a the user's video")
    project = Project(motions=[Motion(0, VideoRef(str(video), 12.0, 64, 48, 6), [])])
    project_file.save_project(project, tmp_path / "p.livesketch")
    assert main(["export", str(tmp_path / "p.livesketch"), str(video), "--overwrite"]) == 2
    assert f"it is the input {video}" in capsys.readouterr().err
    assert video.read_bytes() == b"GIF89a the user's video"


# ------------------------------------------------------------------ deform
@pytest.mark.parametrize("which", ["sketch", "targets"])
def test_deform_onto_an_input_is_refused(tmp_path, which, capsys):
    svg = write(tmp_path / "s.svg", SVG)
    tgt = write(tmp_path / "t.json", targets())
    out = svg if which == "sketch" else tgt
    before = _snapshot(tmp_path)
    # (a .json output is a Lottie file: the ending itself is fine)
    assert main(["deform", svg, "--targets", tgt, "--out", out, "--overwrite"]) == 2
    assert "it is the input" in capsys.readouterr().err
    assert _snapshot(tmp_path) == before


def test_deform_existing_output(tmp_path, capsys):
    svg = write(tmp_path / "s.svg", SVG)
    tgt = write(tmp_path / "t.json", targets())
    out = tmp_path / "a.npz"
    out.write_bytes(b"old")
    assert main(["deform", svg, "--targets", tgt, "--out", str(out)]) == 2
    assert "add --overwrite" in capsys.readouterr().err and out.read_bytes() == b"old"
    assert main(["deform", svg, "--targets", tgt, "--out", str(out), "--overwrite"]) == 0
    assert out.read_bytes() != b"old"


# ------------------------------------------------------------------ animate
@pytest.mark.parametrize("which", ["clip.mp4", "oval.svg", "points.json"])
def test_animate_onto_an_input_is_refused(inputs, which, capsys):  # noqa: F811
    target = inputs / which
    before = target.read_bytes()
    assert animate(inputs, target, "--overwrite") == 2  # .json is a Lottie ending: no excuse
    assert f"it is the input {target}" in capsys.readouterr().err
    assert target.read_bytes() == before


def test_animate_existing_out_or_project(inputs, tmp_path, capsys):  # noqa: F811
    out, project = tmp_path / "o.gif", tmp_path / "o.livesketch"
    project.write_text("an older project")
    assert animate(inputs, out, "--project", str(project)) == 2
    assert f"{project} exists: add --overwrite" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["o.livesketch"]
    assert animate(inputs, out, "--project", str(project), "--overwrite") == 0
    assert out.stat().st_size > 0 and project.read_text() != "an older project"


def test_animate_png_frames_into_the_video_folder_is_refused(tmp_path, capsys):
    import imageio.v2 as iio
    import numpy as np

    frames = tmp_path / "shots"
    frames.mkdir()
    for k in range(3):
        iio.imwrite(frames / f"img_{k:02d}.png", np.full((8, 8, 3), 40 * k, np.uint8))
    (tmp_path / "p.json").write_text(json.dumps({"points": []}))
    (tmp_path / "s.svg").write_text(SVG)
    before = _snapshot(frames)
    code = main(["animate", "--video", str(frames), "--sketch", str(tmp_path / "s.svg"),
                 "--points", str(tmp_path / "p.json"), "--out", f"{frames}/", "--overwrite"])
    assert code == 2
    assert "it is the input" in capsys.readouterr().err
    assert _snapshot(frames) == before


# ------------------------------------------------------------------ the headless app
def test_headless_example_default_is_replaced_but_a_named_out_is_not(tmp_path, monkeypatch,
                                                                     capsys):
    import livesketch.commands.app as app

    calls = []

    def fake_write(geometry, out, **kwargs):
        calls.append(out)
        out.write_bytes(b"GIF89a new")
        return out

    monkeypatch.setattr("livesketch.io.writers.write_animation", fake_write)
    monkeypatch.setattr("livesketch.pipeline.animation_from_project",
                        lambda project, progress=None: two_strokes(n_frames=2, fps=4.0))
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.chdir(tmp_path)
    default = tmp_path / "livesketch-example.gif"
    default.write_bytes(b"GIF89a old")
    assert main(["--example"]) == 0
    assert default.read_bytes() == b"GIF89a new"
    named = tmp_path / "mine.gif"
    named.write_bytes(b"GIF89a mine")
    assert main(["--example", "--out", str(named)]) == 2
    assert f"{named} exists: add --overwrite" in capsys.readouterr().err
    assert named.read_bytes() == b"GIF89a mine"
    assert main(["--example", "--out", str(named), "--overwrite"]) == 0
    assert named.read_bytes() == b"GIF89a new"
    assert len(calls) == 2 and app.NAME == "app"
