"""Export options and a project's stored export settings: each is checked against the
range its format can hold and refused in words (never a traceback, never a broken file)."""

from __future__ import annotations

import json

import pytest
from browser.synthetic import two_strokes

from livesketch.cli import main
from livesketch.io.geometry_npz import save_npz


@pytest.fixture(autouse=True)
def _qt(qapp):
    return qapp


@pytest.fixture
def anim(tmp_path):
    path = tmp_path / "anim.npz"
    save_npz(two_strokes(n_frames=8), path)
    return path


@pytest.mark.parametrize("out, option, value, words", [
    ("a.gif", "--loop", "70000", "loop count must be at most 65535"),
    ("a.gif", "--speed", "1e-9", "speed must be from 0.01 to 100"),
    ("a.gif", "--fps", "1e300", "frame rate (fps) must be from 0.1 to 1000"),
    ("a.svg", "--fps", "1e12", "frame rate (fps) must be from 0.1 to 1000"),
    ("a.svg", "--precision", "1e-300", "precision must be from 0.0001 to 100"),
    ("a.json", "--precision", "1e-300", "precision must be from 0.0001 to 100"),
    ("a.mp4", "--fps", "1e-9", "frame rate (fps) must be from 0.1"),
    ("a.mp4", "--loop", "60000", "at most 100000 are written"),
    ("a.gif", "--scale", "1e-300", "scale must be from 0.001"),
])
def test_export_options_out_of_range_are_refused_in_words(tmp_path, capsys, anim, out,
                                                          option, value, words):
    code = main(["export", str(anim), str(tmp_path / out), option, value, "--quiet"])
    err = capsys.readouterr().err
    assert code == 2 and words in err and "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["anim.npz"]


def test_a_playback_rate_out_of_range_from_speed_and_source_fps_is_refused(tmp_path, capsys,
                                                                          anim):
    # 4 fps at speed 0.01 plays one frame every 25 s: more than a GIF frame can last
    assert main(["export", str(anim), str(tmp_path / "a.gif"), "--speed", "0.01"]) == 2
    assert "would play at 0.04 fps" in capsys.readouterr().err


def test_svg_precision_too_fine_for_the_coordinates_is_refused(tmp_path):
    import dataclasses

    from livesketch.core.errors import ExportError
    from livesketch.io.writers import ExportOptions, write_animation

    g = two_strokes(n_frames=2)
    far = dataclasses.replace(g, frames=g.frames * 1e11, rest_points=g.rest_points * 1e11,
                              width=g.width * 1e11, height=g.height * 1e11)
    with pytest.raises(ExportError, match="coarser precision"):
        write_animation(far, tmp_path / "a.svg", options=ExportOptions(precision=1e-4))
    assert list(tmp_path.iterdir()) == []


def _project_with_export(tmp_path, **export):
    from livesketch.core.project_file import save_project
    from livesketch.project_builder import example_project

    project = example_project()
    path = tmp_path / "p.livesketch"
    save_project(project, path)
    doc = json.loads(path.read_text())
    doc["export"].update(export)
    path.write_text(json.dumps(doc))
    return path


@pytest.mark.parametrize("export, field", [
    ({"loop_count": 70000}, "export.loop_count: must be at most 65535"),
    ({"fps": 1e300}, "export.fps: must be at most 1000"),
    ({"fps": 1e-9}, "export.fps: must be 0 (the video's rate) or at least 0.1"),
    ({"svg_precision": 1e-300}, "export.svg_precision: must be at least 0.0001"),
    ({"scale": 1e300}, "export.scale: must be at most 1000"),
    ({"width": 10**9}, "export.width: must be at most 16384"),
])
def test_stored_export_settings_out_of_range_are_refused_by_export_and_headless_render(
        tmp_path, capsys, export, field):
    path = _project_with_export(tmp_path, **export)
    assert main(["export", str(path), str(tmp_path / "a.gif"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert field in err and "Traceback" not in err
    assert main(["app", str(path), "--headless", "--out", str(tmp_path / "b.gif")]) == 2
    assert field in capsys.readouterr().err
    assert not (tmp_path / "a.gif").exists() and not (tmp_path / "b.gif").exists()
