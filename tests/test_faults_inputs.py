"""Bounded inputs: every reader ends a hostile or broken file in its format's own error,
quickly and without reading more than the format allows (limits in docs/formats.md)."""

from __future__ import annotations

import json
import os
import time

import numpy as np
import pytest

from livesketch.cli import main
from livesketch.core.errors import ExportError, PointsError, ProjectError, SketchError

DEEP = "[" * 200_000 + "]" * 200_000


def _readers():
    from livesketch.commands.animate import read_outline
    from livesketch.commands.deform import load_targets
    from livesketch.core.project_file import load_project
    from livesketch.io.motion_file import read_motion
    from livesketch.io.points_file import read_points
    from livesketch.io.quickdraw import load_ndjson

    return [("points.json", read_points, PointsError),
            ("motion.json", read_motion, PointsError),
            ("targets.json", load_targets, PointsError),
            ("outline.json", read_outline, PointsError),
            ("p.livesketch", load_project, ProjectError),
            ("d.ndjson", load_ndjson, SketchError)]


@pytest.mark.parametrize("name, read, error", _readers(), ids=lambda v: getattr(v, "__name__", v))
@pytest.mark.parametrize("text", [DEEP, '{"points": ' * 50_000, "1" * 10_000],
                         ids=["nested", "nested-objects", "long-integer"])
def test_every_json_reader_ends_deep_nesting_in_its_own_error(tmp_path, name, read, error,
                                                              text):
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(error):
        read(str(path))


def test_info_on_deeply_nested_json_is_an_error_not_a_traceback(tmp_path, capsys):
    path = tmp_path / "points.json"
    path.write_text(DEEP)
    assert main(["info", str(path)]) == 2
    assert "nested too deeply" in capsys.readouterr().err


def test_a_zero_byte_npz_is_refused_in_words(tmp_path, capsys):
    from livesketch.io.geometry_npz import load_npz

    empty = tmp_path / "anim.npz"
    empty.write_bytes(b"")
    with pytest.raises(ExportError, match="not a readable npz file"):
        load_npz(empty)
    assert main(["export", str(empty), str(tmp_path / "a.svg")]) == 2
    assert "not a readable npz file" in capsys.readouterr().err


def test_an_npz_whose_arrays_unpack_past_the_bound_is_refused_before_reading(
        tmp_path, monkeypatch):
    from livesketch.io import geometry_npz

    big = tmp_path / "big.npz"
    np.savez_compressed(big, frames=np.zeros((64, 1024, 2)))  # 1 MB unpacked, 4 KB on disk
    monkeypatch.setattr(geometry_npz, "MAX_ARRAY_BYTES", 512 * 1024)
    monkeypatch.setattr(np, "load", lambda *a, **k: pytest.fail("read before the check"))
    with pytest.raises(ExportError, match="at most"):
        geometry_npz.load_npz(big)


def _points(tmp_path, entries):
    path = tmp_path / "points.json"
    path.write_text(json.dumps({"points": entries}))
    return path


def test_negative_point_ids_are_refused_by_the_points_reader(tmp_path):
    from livesketch.io.points_file import read_points

    with pytest.raises(PointsError, match=r"points\[0\]\.id: ids are whole numbers from 0"):
        read_points(_points(tmp_path, [{"id": -1, "frame": 0, "x": 5, "y": 5}]))
    with pytest.raises(PointsError, match="from 0"):
        read_points(_points(tmp_path, [{"id": 2**40, "frame": 0, "x": 5, "y": 5}]))


def test_animate_with_a_negative_id_writes_no_project_it_cannot_open(tmp_path, capsys):
    import imageio.v2 as iio
    from test_animate_command import OVAL, _clip

    iio.mimwrite(tmp_path / "clip.mp4", _clip(False), fps=12, quality=10, macro_block_size=16)
    (tmp_path / "s.svg").write_text(
        f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 60">{OVAL}</svg>')
    pts = _points(tmp_path, [{"id": -3, "frame": 0, "x": 34, "y": 44},
                             {"id": 1, "frame": 0, "x": 74, "y": 44}])
    code = main(["animate", "--video", str(tmp_path / "clip.mp4"), "--sketch",
                 str(tmp_path / "s.svg"), "--points", str(pts), "--out",
                 str(tmp_path / "a.gif"), "--project", str(tmp_path / "a.livesketch")])
    assert code == 2 and "id: ids are whole numbers from 0" in capsys.readouterr().err
    assert not (tmp_path / "a.livesketch").exists() and not (tmp_path / "a.gif").exists()


def test_a_motion_file_with_a_negative_id_is_refused(tmp_path):
    from livesketch.io.motion_file import read_motion

    doc = {"format": "livesketch.motion", "version": 1,
           "video": {"path": "v.mp4", "fps": 24, "width": 64, "height": 48, "frames": 1},
           "points": [{"id": -1, "track": [[1, 2]], "visible": [True], "cost": 0}]}
    path = tmp_path / "m.json"
    path.write_text(json.dumps(doc))
    with pytest.raises(PointsError, match=r"points\[0\]\.id"):
        read_motion(path)


def test_a_2_gb_points_file_is_refused_without_reading_it(tmp_path):
    import tracemalloc

    from livesketch.io.points_file import read_points

    huge = tmp_path / "points.json"
    with open(huge, "wb") as fh:  # sparse: 2 GB of size, no blocks
        fh.truncate(2 * 2**30)
    tracemalloc.start()
    t0 = time.perf_counter()
    with pytest.raises(PointsError, match="at most 16 MB"):
        read_points(huge)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert time.perf_counter() - t0 < 1.0 and peak < 16 * 2**20


def test_ten_thousand_points_are_refused_at_once(tmp_path, capsys):
    entries = [{"id": k, "frame": 0, "x": 5.0, "y": 5.0} for k in range(10_000)]
    pts = _points(tmp_path, entries)
    frames = tmp_path / "frames"
    frames.mkdir()
    import imageio.v2 as iio

    for k in range(3):
        iio.imwrite(frames / f"{k:03d}.png", np.full((20, 20), 100 + k, np.uint8))
    t0 = time.perf_counter()
    code = main(["track", str(frames), "--points", str(pts), "--out",
                 str(tmp_path / "m.json"), "--quiet"])
    assert code == 2 and time.perf_counter() - t0 < 5.0
    assert "more than 200 control points" in capsys.readouterr().err
    assert not os.path.exists(tmp_path / "m.json")
