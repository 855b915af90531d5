"""Failed writes cost nothing: a full disk, a read-only folder or a kill leaves the old
file whole, says so in words, and keeps a long job's result where the user is told."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from browser.synthetic import two_strokes
from fault_support import fill_disk, mp4_frame_count, small_disk

from livesketch.cli import main
from livesketch.core.errors import ExportError
from livesketch.io.geometry_npz import save_npz
from livesketch.io.writers import write_animation


@pytest.fixture(autouse=True)
def _qt(qapp):
    return qapp


def test_mp4_export_onto_a_full_disk_fails_and_keeps_the_old_file(tmp_path, capsys):
    with small_disk(tmp_path, 300) as disk:
        anim = two_strokes(n_frames=24)
        save_npz(anim, disk / "anim.npz")
        write_animation(anim, disk / "old.mp4")
        old = (disk / "old.mp4").read_bytes()
        fill_disk(disk, 4096)
        code = main(["export", str(disk / "anim.npz"), str(disk / "old.mp4"), "--overwrite",
                     "--quiet"])
        err = capsys.readouterr().err
        assert code == 2
        assert "disk is full" in err and "wrote" not in capsys.readouterr().out
        assert (disk / "old.mp4").read_bytes() == old
        assert mp4_frame_count(disk / "old.mp4") == 24
        assert sorted(p.name for p in disk.iterdir()) == ["anim.npz", "filler", "old.mp4"]


@pytest.mark.parametrize("ending", [".gif", ".svg", ".json", ".npz"])
def test_every_writer_onto_a_full_disk_keeps_the_old_file(tmp_path, ending):
    with small_disk(tmp_path, 300) as disk:
        anim = two_strokes(n_frames=40)
        old_path = disk / f"old{ending}"
        old_path.write_bytes(b"the old file")
        fill_disk(disk, 2048)
        with pytest.raises(ExportError, match="disk is full"):
            write_animation(anim, old_path)
        assert old_path.read_bytes() == b"the old file"
        assert sorted(p.name for p in disk.iterdir()) == ["filler", old_path.name]


def test_mp4_encoder_that_exits_with_an_error_is_not_success(tmp_path, monkeypatch):
    """Without a real small disk: ffmpeg's non-zero exit alone must fail the export."""
    from livesketch.io.writers import mp4

    old = tmp_path / "old.mp4"
    old.write_bytes(b"old")
    real = mp4.encoder_command

    def failing(*args, **kwargs):  # the encoder runs, then fails writing the trailer
        return [*real(*args, **kwargs)[:-1], "/dev/full"]

    monkeypatch.setattr(mp4, "encoder_command", failing)
    with pytest.raises(ExportError, match="nothing was written"):
        write_animation(two_strokes(n_frames=3), old)
    assert old.read_bytes() == b"old"
    assert [p.name for p in tmp_path.iterdir()] == ["old.mp4"]


# -- track and animate: the result of minutes of work is never lost ------------------------

def _clip_and_points(tmp_path):
    import json

    import imageio.v2 as imageio

    from livesketch.tracking.synthetic import translation_clip

    frames, _ = translation_clip(n_frames=8, velocity=(1.0, 0.5))
    folder = tmp_path / "frames"
    folder.mkdir()
    for k, f in enumerate(frames):
        imageio.imwrite(folder / f"{k:03d}.png", f)
    points = tmp_path / "points.json"
    points.write_text(json.dumps({"points": [{"id": 0, "frame": 0, "x": 50, "y": 40}]}))
    return folder, points


def _track(folder, points, out):
    return main(["track", str(folder), "--points", str(points), "--out", str(out),
                 "--max-candidates", "4", "--skip", "5", "--quiet"])


@pytest.fixture
def no_tracking(monkeypatch):
    """Fails the test if tracking starts: a refusal must come before the work."""
    from livesketch.tracking.session import TrackerSession

    def solve(*args, **kwargs):
        raise AssertionError("tracking ran before the output was checked")

    monkeypatch.setattr(TrackerSession, "solve", solve)


@pytest.mark.parametrize("where", ["read-only disk", "/proc/self"])
def test_track_into_an_unwritable_folder_is_refused_before_tracking(
        tmp_path, capsys, no_tracking, where):
    from fault_support import remount_read_only

    folder, points = _clip_and_points(tmp_path)
    if where == "/proc/self":
        out = Path("/proc/self/motion.json")
        if not Path("/proc/self").is_dir():
            pytest.skip("no /proc here")
        assert _track(folder, points, out) == 2
    else:
        with small_disk(tmp_path, 100) as disk:
            remount_read_only(disk)
            out = disk / "motion.json"
            assert _track(folder, points, out) == 2
    assert f"cannot write {out}" in capsys.readouterr().err


def test_track_onto_a_full_disk_keeps_the_tracks_and_says_where(tmp_path, capsys,
                                                               monkeypatch):
    from livesketch.io.motion_file import read_motion

    monkeypatch.setenv("LIVESKETCH_RESCUE_DIR", str(tmp_path / "rescued"))
    folder, points = _clip_and_points(tmp_path)
    with small_disk(tmp_path, 100) as disk:
        fill_disk(disk, 0)
        out = disk / "motion.json"
        assert _track(folder, points, out) == 2
        err = capsys.readouterr().err
        assert f"cannot write {out}: the disk is full" in err
        kept = list((tmp_path / "rescued").iterdir())
        assert len(kept) == 1 and f"the tracks were kept in {kept[0]}" in err
        motion = read_motion(kept[0])
        assert [t.id for t in motion.points] == [0] and len(motion.points[0].positions) == 8
        assert sorted(p.name for p in disk.iterdir()) == ["filler"]


def test_animate_project_onto_a_full_disk_keeps_the_project_and_says_where(
        tmp_path, capsys, monkeypatch):
    from test_animate_command import animate, inputs  # noqa: F401 - the fixture

    from livesketch.core.project_file import load_project
    from livesketch.io.geometry_npz import load_npz

    monkeypatch.setenv("LIVESKETCH_RESCUE_DIR", str(tmp_path / "rescued"))
    src = tmp_path / "in"
    src.mkdir()
    _animate_inputs(src)
    with small_disk(tmp_path, 100) as disk:
        fill_disk(disk, 0)
        code = animate(src, disk / "a.gif", "--project", str(disk / "a.livesketch"))
        err = capsys.readouterr().err
        assert code == 2 and "the disk is full" in err, err[-600:]
        rescued = {p.suffix: p for p in (tmp_path / "rescued").iterdir()}
        assert set(rescued) == {".livesketch", ".npz"}
        assert f"the project was kept in {rescued['.livesketch']}" in err
        project = load_project(rescued[".livesketch"])
        assert len(project.motions[0].points) == 4 and project.motions[0].points[0].track
        assert load_npz(rescued[".npz"]).n_frames == 6
        assert sorted(p.name for p in disk.iterdir()) == ["filler"]


def _animate_inputs(folder):
    import json

    import imageio.v2 as iio
    from test_animate_command import OVAL, POINTS, _clip

    iio.mimwrite(folder / "clip.mp4", _clip(False), fps=12, quality=10, macro_block_size=16)
    (folder / "oval.svg").write_text(
        f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 60">{OVAL}</svg>')
    (folder / "points.json").write_text(json.dumps(
        {"points": [{"id": k, "frame": 0, "x": x, "y": y} for k, (x, y) in enumerate(POINTS)]}))


# -- hidden temporary files a kill left behind ----------------------------------------------

def test_a_killed_exports_part_file_is_removed_by_the_next_export(tmp_path):
    import dataclasses
    import signal
    import subprocess
    import sys
    import time

    import numpy as np

    anim = two_strokes(n_frames=400)
    wiggle = 20 * np.sin(np.arange(400) / 7.0)[:, None, None] * np.array([1.0, 0.5])
    anim = dataclasses.replace(anim, frames=anim.rest_points[None] + wiggle)
    save_npz(anim, tmp_path / "anim.npz")
    out = tmp_path / "out.mp4"
    env = {**os.environ, "QT_QPA_PLATFORM": "offscreen"}
    proc = subprocess.Popen([sys.executable, "-m", "livesketch", "export",
                             str(tmp_path / "anim.npz"), str(out), "--quiet", "--scale", "3"],
                            env=env, cwd=Path(__file__).resolve().parents[1])
    deadline = time.monotonic() + 60
    parts = []
    while time.monotonic() < deadline and not parts:
        parts = [p for p in tmp_path.iterdir() if p.name.startswith(".out.mp4.")
                 and p.stat().st_size > 0]
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert parts, "the export never started writing"
    assert parts[0].exists()  # what the kill left

    from livesketch.core.atomic import temp_beside

    with temp_beside(out, ".mp4.part") as running:  # another export still running
        running.write_bytes(b"x")
        write_animation(two_strokes(n_frames=3), out)
        assert running.exists()
    assert not parts[0].exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["anim.npz", "out.mp4"]


def test_stale_parts_of_animate_and_png_frames_are_removed(tmp_path):
    from livesketch.core.atomic import remove_stale_parts

    names = [".a.gif.k3j2x9q1.part.gif", ".a.gif.abcdefgh.gif.part",
             ".p.livesketch.zz99yy88.part.livesketch"]
    for name in names:
        (tmp_path / name).write_bytes(b"half")
    stage = tmp_path / ".frame_0000.png.q1w2e3r4.part"
    stage.mkdir()
    (stage / "frame_0000.png").write_bytes(b"half")
    keep = [tmp_path / ".a.gif.notes", tmp_path / "a.gif.part", tmp_path / ".a.gif"]
    for p in keep:
        p.write_bytes(b"the user's")
    assert len(remove_stale_parts(tmp_path / "a.gif")) == 2
    assert len(remove_stale_parts(tmp_path / "p.livesketch")) == 1
    assert remove_stale_parts(tmp_path / "frame_0000.png") == [stage]
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(p.name for p in keep)
