"""Project files: round trips, validation that names the field, atomic save, versions."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest
from test_core_commands import make_project

from livesketch.core import project_file
from livesketch.core.errors import ProjectError
from livesketch.core.project_file import load_project, project_to_dict, save_project


def test_save_then_load_gives_an_equal_project(tmp_path):
    project = make_project()
    project.motions[0].video.path = str(tmp_path / "videos" / "clip.mp4")
    project.motions[0].outline = np.array([[1.0, 2.0], [30.5, 2.0], [15.25, 20.0]])
    path = tmp_path / "work" / "fish.livesketch"
    path.parent.mkdir()
    save_project(project, path)
    loaded = load_project(path)
    assert loaded == project
    # and the reloaded project saves to the same bytes
    save_project(loaded, tmp_path / "work" / "again.livesketch")
    assert (tmp_path / "work" / "again.livesketch").read_text() == path.read_text()


def test_video_is_stored_relative_to_the_project_and_resolved_on_load(tmp_path):
    project = make_project()
    video = tmp_path / "media" / "clip.mp4"
    project.motions[0].video.path = str(video)
    path = tmp_path / "projects" / "p.livesketch"
    path.parent.mkdir()
    save_project(project, path)
    stored = json.loads(path.read_text())["motions"][0]["video"]["path"]
    assert stored == "../media/clip.mp4"
    # moving project and media together keeps the link
    moved = tmp_path / "moved"
    (moved / "projects").mkdir(parents=True)
    (moved / "projects" / "p.livesketch").write_text(path.read_text())
    loaded = load_project(moved / "projects" / "p.livesketch")
    assert Path(loaded.motions[0].video.path) == moved / "media" / "clip.mp4"


def _saved_dict(tmp_path) -> dict:
    return project_to_dict(make_project(), tmp_path / "p.livesketch")


@pytest.mark.parametrize(
    ("mutate", "message"),
    [
        (lambda d: d["sketch"]["strokes"][3].__setitem__("points", "zigzag"),
         r"sketch\.strokes\[3\]\.points: expected a list of \[x, y\]"),
        (lambda d: d["sketch"]["strokes"][1].__setitem__("points", [[1, 2, 3]]),
         r"sketch\.strokes\[1\]\.points: expected a list of \[x, y\]"),
        (lambda d: d["sketch"]["strokes"][0].__setitem__("width", -1),
         r"sketch\.strokes\[0\]\.width: must be positive"),
        (lambda d: d["sketch"]["strokes"][0].__setitem__("role", "glitter"),
         r"sketch\.strokes\[0\]\.role: expected one of normal, decoration"),
        (lambda d: d["sketch"]["strokes"][2].__setitem__("layer_id", 5),
         r"sketch\.strokes\[2\]\.layer_id: there is no layer 5"),
        (lambda d: d["sketch"]["strokes"][2].__setitem__("rigidity", 0.2),
         r"sketch\.strokes\[2\]\.rigidity: must be at least 1"),
        (lambda d: d["sketch"]["strokes"][2].__setitem__("id", 0),
         r"sketch\.strokes\[2\]\.id: stroke id 0 is used twice"),
        (lambda d: d["motions"][0]["points"][1]["keyframes"].__setitem__("9", [1, 2]),
         r"motions\[0\]\.points\[1\]\.keyframes\.9: frame 9 is outside the video's 5 frames"),
        (lambda d: d["motions"][0]["points"][0].__setitem__("visible", [True]),
         r"motions\[0\]\.points\[0\]\.visible: expected 5 entries"),
        (lambda d: d["motions"][0]["points"][0].__setitem__("color", "red"),
         r"motions\[0\]\.points\[0\]\.color: expected a colour like #rrggbb"),
        (lambda d: d["motions"][0]["points"][0].__setitem__("stale", "yes"),
         r"motions\[0\]\.points\[0\]\.stale: expected true or false"),
        (lambda d: d["bindings"][0].__setitem__("point_id", 7),
         r"bindings\[0\]\.point_id: motion 0 has no control point 7"),
        (lambda d: d["joints"][0].__setitem__("layer_b", 3),
         r"joints\[0\]\.layer_b: there is no layer 3"),
        (lambda d: d["adjust"]["0"].__setitem__("speed", 0),
         r"adjust\.0\.speed: must be positive"),
        (lambda d: d["sketch"].pop("strokes") and d.pop("sketch"), r"sketch: missing"),
        (lambda d: d.__setitem__("format", "something.else"), r"not a Live Sketch project"),
    ],
)
def test_invalid_fields_are_named_with_the_reason(tmp_path, mutate, message):
    data = _saved_dict(tmp_path)
    mutate(data)
    path = tmp_path / "bad.livesketch"
    path.write_text(json.dumps(data))
    with pytest.raises(ProjectError, match=message):
        load_project(path)


def test_a_newer_version_is_refused_with_a_clear_message(tmp_path):
    data = _saved_dict(tmp_path)
    data["version"] = project_file.VERSION + 1
    path = tmp_path / "future.livesketch"
    path.write_text(json.dumps(data))
    with pytest.raises(ProjectError, match="newer Live Sketch .* Update Live Sketch"):
        load_project(path)


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (b"", "not a valid project file: the file is empty"),
        (b'{"format": "livesketch.project", "version": 1, ', "not valid JSON .* at line 1"),
        (b"\xff\xfe\x00garbage", "not a text file"),
        (b"[1, 2, 3]", "does not hold a JSON object"),
    ],
)
def test_broken_files_give_plain_messages(tmp_path, content, message):
    path = tmp_path / "broken.livesketch"
    path.write_bytes(content)
    with pytest.raises(ProjectError, match=message):
        load_project(path)


def test_missing_file_and_folder(tmp_path):
    with pytest.raises(ProjectError, match="there is no project file"):
        load_project(tmp_path / "nope.livesketch")
    with pytest.raises(ProjectError, match="is a folder"):
        load_project(tmp_path)


def test_a_failed_save_leaves_the_old_file_and_no_temporary(tmp_path, monkeypatch):
    path = tmp_path / "p.livesketch"
    save_project(make_project(), path)
    good = path.read_bytes()

    def broken_replace(src, dst):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", broken_replace)
    changed = make_project()
    changed.sketch.strokes.pop()
    with pytest.raises(ProjectError, match="could not save the project .*the disk is full"):
        save_project(changed, path)
    assert path.read_bytes() == good
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.livesketch"]


def test_save_into_a_missing_folder_is_an_error_not_a_crash(tmp_path):
    with pytest.raises(ProjectError, match="could not save"):
        save_project(make_project(), tmp_path / "no" / "such" / "p.livesketch")


def test_points_and_layers_without_a_colour_get_their_palette_colours(tmp_path):
    from livesketch.core.model import LAYER_COLORS, POINT_COLORS

    data = _saved_dict(tmp_path)
    for p in data["motions"][0]["points"]:
        del p["color"]
    for la in data["sketch"]["layers"]:
        del la["color"]
    path = tmp_path / "plain.livesketch"
    path.write_text(json.dumps(data))
    project = load_project(path)
    assert [p.color for p in project.motions[0].points] == list(POINT_COLORS[:2])
    assert [la.color for la in project.sketch.layers] == list(LAYER_COLORS[:2])


def test_a_track_saved_before_its_drag_was_re_solved_reads_back_as_made_for_none(tmp_path):
    from livesketch.core.commands import SetKeyframe
    from livesketch.core.document import Document

    project = make_project()
    project.motions[0].video.path = str(tmp_path / "clip.mp4")
    path = tmp_path / "fish.livesketch"
    save_project(project, path)
    head = load_project(path).motions[0].points[0]
    # Read back: made for the keyframes it was saved with.
    assert head.track.solved_for == {0: (10.0, 30.0)}
    assert "stale" not in path.read_text()
    # A drag patches the track; saved before its re-solve comes, it says so.
    doc = Document(project)
    SetKeyframe(0, 2, 14.0, 31.0).do(doc)
    save_project(project, path)
    assert json.loads(path.read_text())["motions"][0]["points"][0]["stale"] is True
    loaded = load_project(path)
    assert loaded.motions[0].points[0].track.solved_for == {}
    assert loaded == project  # the same model otherwise
