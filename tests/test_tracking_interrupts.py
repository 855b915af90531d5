"""Interrupting the tracker, and re-solving an ambiguity group of two after an edit."""

import json
import threading

import imageio.v2 as imageio
import numpy as np
import pytest

from livesketch.cli import main
from livesketch.core.errors import Cancelled
from livesketch.io.video import ArrayVideo
from livesketch.tracking import TrackerSession
from livesketch.tracking.synthetic import object_clip, translation_clip


def test_ctrl_c_while_tracking_writes_nothing_and_keeps_the_old_file(tmp_path, monkeypatch,
                                                                     capsys):
    frames, _ = translation_clip(n_frames=10, velocity=(1.0, 0.5))
    folder = tmp_path / "frames"
    folder.mkdir()
    for k, f in enumerate(frames):
        imageio.imwrite(folder / f"{k:03d}.png", f)
    import livesketch.io.video as video_mod

    real_open = video_mod.open_video

    def interrupted_open(path, *a, **k):
        src = real_open(path, *a, **k)
        real_frame = src.frame

        def frame(idx):
            if idx >= 6:  # the user presses Ctrl-C while frame 6 is being read
                raise KeyboardInterrupt
            return real_frame(idx)

        src.frame = frame
        return src

    monkeypatch.setattr(video_mod, "open_video", interrupted_open)
    points = tmp_path / "points.json"
    points.write_text(json.dumps({"points": [{"id": 0, "frame": 0, "x": 50, "y": 40}]}))
    out = tmp_path / "motion.json"
    out.write_text("the user's earlier motion")
    assert main(["track", str(folder), "--points", str(points), "--out", str(out),
                 "--overwrite"]) == 130
    assert "nothing was written" in capsys.readouterr().err
    assert out.read_text() == "the user's earlier motion"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["frames", "motion.json", "points.json"]


def test_cancel_in_the_middle_of_a_solve_publishes_nothing_and_a_new_solve_is_whole():
    sc = object_clip(192, 144, n_frames=24, n_points=4, occluder=False, lookalikes=False)
    s = TrackerSession(ArrayVideo(sc.frames))
    for i, p in enumerate(sc.tracks[0]):
        s.add_point(i, {0: (float(p[0]), float(p[1]))})
    stop = threading.Event()
    seen = []

    def progress(done, total):
        seen.append(done / total)
        if done / total >= 0.3:
            stop.set()  # as the Cancel button does, from another thread

    with pytest.raises(Cancelled):
        s.solve(progress=progress, cancel=stop)
    assert 0.3 <= max(seen) < 1.0  # cancelled part-way, not before or after the work
    assert all(s.track(i) is None for i in range(4)) and s.dirty == {0, 1, 2, 3}
    assert not [t for t in threading.enumerate() if t.name.startswith("livesketch-prefetch")]
    again = s.solve()
    fresh = TrackerSession(ArrayVideo(sc.frames))
    for i, p in enumerate(sc.tracks[0]):
        fresh.add_point(i, {0: (float(p[0]), float(p[1]))})
    whole = fresh.solve()
    for i in range(4):
        np.testing.assert_array_equal(again[i].positions, whole[i].positions)
        np.testing.assert_array_equal(again[i].visible, whole[i].visible)


def test_an_edit_re_solves_the_whole_look_alike_group_and_nothing_else():
    sc = object_clip(192, 144, n_frames=36, n_points=2, occluder=False, seed=0)
    a, b = sc.lookalike
    s = TrackerSession(ArrayVideo(sc.frames))
    for i, p in enumerate(sc.tracks[0]):
        s.add_point(i, {0: (float(p[0]), float(p[1]))})
    first = s.solve()
    others = [i for i in range(len(sc.tracks[0])) if i not in (a, b)]
    before = {i: (first[i].positions.copy(), first[i].visible.copy()) for i in others}
    x, y = sc.tracks[20, a]
    s.set_keyframe(a, 20, float(x), float(y))
    again = s.solve()
    assert sorted(again) == sorted([a, b])  # the edited point and its look-alike
    for i in others:  # not re-solved: exactly as before
        np.testing.assert_array_equal(s.track(i).positions, before[i][0])
        np.testing.assert_array_equal(s.track(i).visible, before[i][1])
    np.testing.assert_allclose(again[a].positions[20], [x, y], atol=1e-9)
