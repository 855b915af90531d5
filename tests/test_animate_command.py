"""``livesketch animate`` end to end on tiny synthetic clips, and the headless example's notes.

The clips are 6 frames of 128 x 96 written into a temporary folder, so each run of the
whole pipeline (track, transfer, deform, write) takes about a second.
"""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import imageio.v2 as iio
import numpy as np
import pytest
from PIL import Image

from livesketch.cli import main

N_FRAMES = 6
POINTS = [[34.0, 44.0], [74.0, 44.0], [54.0, 38.0], [54.0, 58.0]]
OVAL = ('<path d="M 10 30 C 10 10, 90 10, 90 30 C 90 50, 10 50, 10 30 Z" fill="none" '
        'stroke="#000" stroke-width="2"/><circle cx="70" cy="26" r="3" fill="none" '
        'stroke="#000" stroke-width="1"/>')
ZIGZAG = '<path d="M10 50 L30 20 L50 50 L70 20 L90 50" fill="none" stroke="#000"/>'


def _clip(flat: bool) -> list[np.ndarray]:
    """A textured orange oval gliding 3 px a frame over a textured background (or gray)."""
    h, w = 96, 128
    if flat:
        return [np.full((h, w, 3), 128, np.uint8)] * N_FRAMES
    rng = np.random.default_rng(3)
    background = np.clip((40, 110, 150) + rng.integers(-30, 31, (h, w, 3)), 0, 255)
    texture = np.clip((230, 140, 40) + rng.integers(-30, 31, (h, w + 40, 3)), 0, 255)
    frames = []
    for k in range(N_FRAMES):
        frame = background.copy()
        body = np.zeros((h, w), np.uint8)
        cv2.ellipse(body, (54 + 3 * k, 48), (30, 18), 0, 0, 360, 1, -1)
        frame[body > 0] = texture[:, 40 - 3 * k:40 - 3 * k + w][body > 0]
        frames.append(frame.astype(np.uint8))
    return frames


@pytest.fixture(scope="module")
def inputs(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("animate-inputs")
    for name, flat in (("clip.mp4", False), ("flat.mp4", True)):
        iio.mimwrite(folder / name, _clip(flat), fps=12, quality=10, macro_block_size=16)
    for name, body in (("oval.svg", OVAL), ("zigzag.svg", ZIGZAG)):
        (folder / name).write_text(
            f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 60">{body}</svg>')
    (folder / "points.json").write_text(json.dumps(
        {"points": [{"id": k, "frame": 0, "x": x, "y": y} for k, (x, y) in enumerate(POINTS)]}))
    return folder


def animate(inputs: Path, out: Path, *extra: str, video: str = "clip.mp4",
            sketch: str = "oval.svg") -> int:
    return main(["animate", "--video", str(inputs / video), "--sketch", str(inputs / sketch),
                 "--points", str(inputs / "points.json"), "--out", str(out), *extra])


def gif_frames(path: Path) -> list[np.ndarray]:
    with Image.open(path) as gif:
        frames = []
        for k in range(gif.n_frames):
            gif.seek(k)
            frames.append(np.asarray(gif.convert("L"), dtype=np.int16))
    return frames


def test_animate_writes_a_gif_with_a_frame_per_video_frame(inputs, tmp_path, capsys):
    from livesketch.io.video import open_video

    out, project = tmp_path / "oval.gif", tmp_path / "oval.livesketch"
    assert animate(inputs, out, "--project", str(project)) == 0
    stdout = capsys.readouterr().out.splitlines()
    assert stdout == [str(project.resolve()), str(out.resolve())]
    with open_video(inputs / "clip.mp4") as video:
        assert video.n_frames == N_FRAMES
    frames = gif_frames(out)
    assert len(frames) == N_FRAMES
    h, w = frames[0].shape
    assert 90 <= w <= 200 and 50 <= h <= 120  # the 100 x 60 drawing, maybe grown a little
    for frame in frames:
        assert (frame < 128).sum() > 100, "the drawing is missing from a frame"
    for a, b in zip(frames, frames[1:], strict=False):
        assert np.any(a != b), "two frames in a row are the same: the drawing does not move"
    assert np.abs(frames[0] - frames[-1]).mean() > 1.0
    doc = json.loads(project.read_text())
    assert doc["format"] == "livesketch.project"
    assert len(doc["motions"][0]["points"]) == len(POINTS)


def test_animate_keeps_the_drawn_outline_in_the_project(inputs, tmp_path):
    from livesketch.core.project_file import load_project

    outline = [[20.0, 30.0], [90.0, 30.0], [90.0, 66.0], [20.0, 66.0]]
    (tmp_path / "outline.json").write_text(json.dumps({"outline": outline}))
    project = tmp_path / "p.livesketch"
    assert animate(inputs, tmp_path / "o.gif", "--outline", str(tmp_path / "outline.json"),
                   "--project", str(project)) == 0
    assert np.array_equal(load_project(project).motions[0].outline, np.array(outline))


def test_animate_refuses_an_outline_outside_the_video(inputs, tmp_path, capsys):
    outline = [[20.0, 30.0], [5000.0, 30.0], [90.0, 66.0]]
    (tmp_path / "outline.json").write_text(json.dumps({"outline": outline}))
    out = tmp_path / "o.gif"
    assert animate(inputs, out, "--outline", str(tmp_path / "outline.json")) == 2
    err = capsys.readouterr().err
    assert "the point (5000, 30) lies outside the" in err
    assert not out.exists()


def test_animate_on_a_video_without_an_object_says_it_fell_back(inputs, tmp_path, capsys):
    out = tmp_path / "flat.gif"
    assert animate(inputs, out, video="flat.mp4") == 0
    err = capsys.readouterr().err
    assert ("note: GrabCut found no object around the control points; using the "
            "points' outline grown by a margin instead") in err
    # The drawing stands still on a still video (the GIF writer then keeps one frame).
    assert (gif_frames(out)[0] < 128).sum() > 100


def test_a_zigzag_sketch_is_refused_and_nothing_is_written(inputs, tmp_path, capsys):
    out, project = tmp_path / "z.gif", tmp_path / "z.livesketch"
    assert animate(inputs, out, "--project", str(project), sketch="zigzag.svg") == 2
    last = capsys.readouterr().err.splitlines()[-1]
    assert last.startswith("livesketch: error: the sketch has no closed outline")
    assert list(tmp_path.iterdir()) == []


def _interrupt(*args, **kwargs):
    raise KeyboardInterrupt


@pytest.mark.parametrize("old_files", [False, True], ids=["new files", "files already there"])
@pytest.mark.parametrize("where", ["saving the project", "after writing the animation"])
def test_an_interrupted_animate_writes_neither_file(inputs, tmp_path, monkeypatch, capsys,
                                                    where, old_files):
    import livesketch.core.project_file as project_file
    import livesketch.io.writers as writers

    out, project = tmp_path / "o.gif", tmp_path / "o.livesketch"
    if old_files:
        out.write_bytes(b"an older animation")
        project.write_bytes(b"an older project")
    if where == "saving the project":
        monkeypatch.setattr(project_file, "save_project", _interrupt)
    else:
        real = writers.write_animation

        def write_then_interrupt(*args, **kwargs):
            real(*args, **kwargs)  # the animation is complete: Ctrl-C comes just after
            raise KeyboardInterrupt

        monkeypatch.setattr(writers, "write_animation", write_then_interrupt)
    assert animate(inputs, out, "--project", str(project), "--overwrite") == 130
    assert "interrupted; nothing was written" in capsys.readouterr().err
    if old_files:
        assert out.read_bytes() == b"an older animation"
        assert project.read_bytes() == b"an older project"
    assert sorted(p.name for p in tmp_path.iterdir()) == (
        ["o.gif", "o.livesketch"] if old_files else [])


def test_a_failed_rename_says_what_was_written(inputs, tmp_path, monkeypatch, capsys):
    import livesketch.commands.animate as command

    out, project = tmp_path / "o.gif", tmp_path / "o.livesketch"
    real = command.os.replace

    def refuse_the_project(src, dst):
        if str(dst).endswith(".livesketch") and Path(src).name.startswith(".o.livesketch."):
            raise PermissionError(13, "Permission denied")
        return real(src, dst)

    monkeypatch.setattr(command.os, "replace", refuse_the_project)
    assert animate(inputs, out, "--project", str(project)) == 2
    err = capsys.readouterr().err
    assert f"cannot write {project}: Permission denied; {out} was written" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["o.gif"]  # no hidden file left


def test_the_headless_example_reports_the_pipelines_notes(inputs, tmp_path, monkeypatch,
                                                          capsys):
    import livesketch.project_builder as builder

    # The bundled fish has nothing to note: stand a clip where GrabCut fails in for it.
    monkeypatch.setattr(builder, "example_project", lambda: builder.project_from_files(
        inputs / "flat.mp4", inputs / "oval.svg", inputs / "points.json"))
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    out = tmp_path / "example.gif"
    assert main(["--example", "--out", str(out)]) == 0
    captured = capsys.readouterr()
    assert captured.out.splitlines() == [str(out.resolve())]
    assert "note: GrabCut found no object around the control points" in captured.err
    assert (gif_frames(out)[0] < 128).sum() > 100


# -- --motion must belong to these clicks and this video --------------------------------

def _with_motion(tmp_path, points_doc, motion_edit=None):
    from test_transfer_pipeline import write_motion, write_sketch

    motion = write_motion(tmp_path / "m.json")
    if motion_edit is not None:
        doc = json.loads(motion.read_text())
        motion_edit(doc)
        motion.write_text(json.dumps(doc))
    (tmp_path / "p.json").write_text(json.dumps({"points": points_doc}))
    return ["--sketch", str(write_sketch(tmp_path / "s.svg")), "--points",
            str(tmp_path / "p.json"), "--motion", str(motion)]


def _motion_points(moved=None, extra=None):
    from test_transfer_pipeline import POINTS

    doc = [{"id": i, "frame": 0, "x": x, "y": y} for i, (x, y) in enumerate(POINTS)]
    if moved is not None:
        doc[moved[0]]["x"] += moved[1]
    if extra is not None:
        doc.append(extra)
    return doc


@pytest.mark.parametrize("points, message", [
    (_motion_points(moved=(2, 30.0)), r"control point 2 is at \(110, 70\) on frame 0 in the "
                                      r"points file but at \(80, 70\) in the motion file"),
    (_motion_points(extra={"id": 1, "frame": 5, "x": 55.0, "y": 50.0}),
     r"control point 1 has keyframes on frames \[0, 5\] in the points file but on \[0\]"),
])
def test_a_motion_file_of_other_clicks_is_refused(tmp_path, capsys, points, message):
    import re

    clip_dir = tmp_path / "clip"
    _write_disc_clip(clip_dir)
    out = tmp_path / "o.npz"
    code = main(["animate", "--video", str(clip_dir), *_with_motion(tmp_path, points),
                 "--out", str(out), "--project", str(tmp_path / "o.livesketch")])
    assert code == 2
    err = capsys.readouterr().err
    assert re.search(message, err), err
    assert "other clicks" in err
    assert not out.exists() and not (tmp_path / "o.livesketch").exists()


def test_keyframes_within_half_a_pixel_are_the_same_clicks(tmp_path):
    clip_dir = tmp_path / "clip"
    _write_disc_clip(clip_dir)
    out = tmp_path / "o.npz"
    args = _with_motion(tmp_path, _motion_points(moved=(2, 0.4)))
    assert main(["animate", "--video", str(clip_dir), *args, "--out", str(out)]) == 0


def test_a_motion_file_with_a_point_the_clicks_lack_is_refused(tmp_path, capsys):
    clip_dir = tmp_path / "clip"
    _write_disc_clip(clip_dir)
    points = _motion_points()[:3]  # the motion file tracks 4 points
    code = main(["animate", "--video", str(clip_dir), *_with_motion(tmp_path, points),
                 "--out", str(tmp_path / "o.npz")])
    assert code == 2
    assert "tracks point 3, which the points file does not have" in capsys.readouterr().err


def test_a_motion_file_of_another_video_name_goes_on_with_a_note(tmp_path, capsys):
    clip_dir = tmp_path / "clip"
    _write_disc_clip(clip_dir)

    def other_video(doc):
        doc["video"]["path"] = "videos/other-take.mp4"

    out = tmp_path / "o.npz"
    args = _with_motion(tmp_path, _motion_points(), other_video)
    assert main(["animate", "--video", str(clip_dir), *args, "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert (f"note: the motion file {tmp_path / 'm.json'} was tracked on other-take.mp4, not "
            f"on clip") in err
    assert out.exists()


def _write_disc_clip(folder: Path) -> None:
    from test_transfer_pipeline import T, disc_frame

    folder.mkdir()
    for t in range(T):
        cv2.imwrite(str(folder / f"{t:03d}.png"), disc_frame(t)[..., ::-1])


# -- options are checked before the pipeline; the project keeps them --------------------

@pytest.mark.parametrize("out, extra, message", [
    ("o.mp4", ["--background", "transparent"], "an MP4 video cannot be transparent"),
    ("o.gif", ["--frames", "0:999"],
     f"the frame range 0:999 is not inside the animation's frames 0:{N_FRAMES}"),
    ("o.gif", ["--width", "100000"], "the output width 100000 px is too large"),
    ("o.gif", ["--scale", "500"], "the output would be at least 50000 x 30000 pixels"),
])
def test_export_options_are_refused_before_tracking(inputs, tmp_path, monkeypatch, capsys,
                                                    out, extra, message):
    import livesketch.pipeline as pipeline

    monkeypatch.setattr(pipeline, "run_pipeline",
                        lambda *a, **k: pytest.fail("the pipeline ran before the check"))
    assert animate(inputs, tmp_path / out, *extra) == 2
    assert message in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_the_project_keeps_the_export_settings_used(inputs, tmp_path):
    from livesketch.commands.app import export_options
    from livesketch.core.project_file import load_project

    out, project = tmp_path / "o.gif", tmp_path / "o.livesketch"
    assert animate(inputs, out, "--project", str(project), "--width", "400", "--fps", "6",
                   "--background", "#102030", "--loop", "2", "--precision", "0.5") == 0
    settings = load_project(project).export
    assert (settings.width, settings.fps, settings.background, settings.loop_count,
            settings.svg_precision) == (400, 6.0, "#102030", 2, 0.5)
    options = export_options(settings)  # what 'export PROJECT' and the app use
    assert (options.width, options.fps, options.background) == (400, 6.0, "#102030")
    with Image.open(out) as gif:
        assert gif.size[0] == 400
