"""Where points were not found for a while: the stretches named, in the order a user
should look, by the pipeline, ``livesketch track`` and the app's Notes list."""

from __future__ import annotations

import json

import imageio.v2 as imageio
import numpy as np
import pytest

from livesketch.cli import main
from livesketch.commands.track import KEYFRAME
from livesketch.core.model import ControlPoint, Keyframe, Motion, Track, VideoRef
from livesketch.pipeline import lost_items
from livesketch.tracking.lost import LOST_FRAMES, hidden_stretches, lost_note
from livesketch.tracking.synthetic import object_clip


def _visible(n: int, *hidden: tuple[int, int]) -> np.ndarray:
    v = np.ones(n, bool)
    for a, b in hidden:
        v[a:b] = False
    return v


def test_hidden_stretches_are_the_runs_of_hidden_frames():
    v = _visible(30, (0, 2), (10, 16), (29, 30))
    assert hidden_stretches(v) == [(0, 2), (10, 16), (29, 30)]
    assert hidden_stretches(v, 2) == [(0, 2), (10, 16)]
    assert hidden_stretches(v, 7) == []
    assert hidden_stretches(np.ones(5, bool)) == []
    assert hidden_stretches(np.zeros(4, bool)) == [(0, 4)]


def test_the_note_names_the_longest_stretch_and_counts_the_rest():
    v = _visible(60, (5, 11), (20, 40), (50, 53))
    text, frame, length = lost_note("4 (left paw)", v)
    assert text == ("control point 4 (left paw) was not found on frames 21 to 40 (and on "
                    "9 other frames), where its place is estimated: if it is off on frame "
                    "30, drag it where it is")
    assert (frame, length) == (29, 20)  # 0-based, the middle of frames 20..39
    # Shorter than LOST_FRAMES: not worth a look; as long, it is.
    assert lost_note("4", _visible(60, (20, 20 + LOST_FRAMES - 1))) is None
    text, frame, length = lost_note("4", _visible(60, (20, 20 + LOST_FRAMES), (50, 51)))
    assert f"frames 21 to {20 + LOST_FRAMES} (and on 1 other frame), " in text
    assert length == LOST_FRAMES
    text, frame, _ = lost_note("2", _visible(9, (3, 4)), min_frames=1)
    assert text.startswith("control point 2 was not found on frame 4, ") and frame == 3
    # The advice is the caller's, with the frame counted from 0 where it asks for it.
    text, _, _ = lost_note("2", _visible(9, (3, 4)), min_frames=1, advice="key {frame0}")
    assert text.endswith("if it is off on frame 4, key 3")
    # Nothing else in it is a placeholder: a path with braces stays as it is.
    text, _, _ = lost_note("2", _visible(9, (3, 4)), min_frames=1,
                           advice="open {a}/p{0}.livesketch at {frame0}")
    assert text.endswith("if it is off on frame 4, open {a}/p{0}.livesketch at 3")


def test_the_longest_stretch_is_the_first_of_the_longest():
    from livesketch.tracking.lost import longest_stretch

    v = _visible(40, (2, 8), (12, 18), (25, 27))
    assert longest_stretch(v) == (2, 8, 2, 14)  # two 6-frame stretches; 14 frames hidden
    assert longest_stretch(v, min_frames=7) is None
    assert longest_stretch(_visible(10)) is None


def _motion(*visibles) -> Motion:
    n = len(visibles[0])
    points = [ControlPoint(i, name=f"paw {i}" if i == 1 else None,
                           keyframes={0: Keyframe(0, 10.0, 10.0)},
                           track=Track(np.zeros((n, 2)), v))
              for i, v in enumerate(visibles)]
    return Motion(3, VideoRef("v.mp4", 24.0, 64, 48, n), points)


def test_lost_items_put_the_longest_stretch_first():
    motion = _motion(_visible(40, (2, 8)), _visible(40, (10, 30)), _visible(40),
                     _visible(40, (30, 36)))
    items = lost_items(motion)
    assert [(n.point_ids, n.frame) for n in items] == [((1,), 19), ((0,), 4), ((3,), 32)]
    assert items[0].motion_id == 3
    assert items[0].text.startswith("motion 3: control point 2 (paw 1) was not found on "
                                    "frames 11 to 30, ")
    motion.points[1].track = None  # untracked: nothing to say of it
    assert [n.point_ids for n in lost_items(motion)] == [(0,), (3,)]


@pytest.fixture
def occluded(tmp_path):
    """The synthetic object with a bar sweeping over it: point 0 is covered on frames
    15-24."""
    sc = object_clip(192, 144, n_frames=36, n_points=6, seed=1)
    folder = tmp_path / "frames"
    folder.mkdir()
    for k, f in enumerate(sc.frames):
        imageio.imwrite(folder / f"{k:03d}.png", f)
    return folder, sc


def _points_file(tmp_path, sc):
    """Each point of the clip clicked on frame 0 (``points.json``)."""
    pts = tmp_path / "points.json"
    pts.write_text(json.dumps({"points": [
        {"id": i, "frame": 0, "x": float(x), "y": float(y)}
        for i, (x, y) in enumerate(sc.tracks[0])]}))
    return pts


def _body_sketch(tmp_path):
    """A rectangle over the object's body: a drawing to animate."""
    sketch = tmp_path / "body.svg"
    sketch.write_text('<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 192 144">'
                      '<path d="M 40 40 L 150 40 L 150 110 L 40 110 Z" fill="none" '
                      'stroke="#000" stroke-width="2"/></svg>')
    return sketch


def test_track_prints_where_a_covered_point_was_not_found(tmp_path, occluded, capsys):
    folder, sc = occluded
    assert hidden_stretches(sc.visible[:, 0]) == [(15, 25)]
    pts = _points_file(tmp_path, sc)
    out = tmp_path / "motion.json"
    assert main(["track", str(folder), "--points", str(pts), "--out", str(out),
                 "--quiet"]) == 0
    notes = [line for line in capsys.readouterr().err.splitlines()
             if line.startswith("note: ")]
    doc = json.loads(out.read_text())
    found = [lost_note(f"{p['id'] + 1} (id {p['id']})", np.array(p["visible"]),
                       advice=KEYFRAME) for p in doc["points"]]
    expected = [f"note: {out}: {n[0]}" for n in sorted((n for n in found if n is not None),
                                                       key=lambda n: -n[2])]
    assert notes == expected  # one per point hidden for a while, as the file says
    # The covered point is named, on frames within the bar's pass.
    first = [n for n in notes if "control point 1 (id 0)" in n]
    assert len(first) == 1
    a, b = map(int, first[0].split("not found on frames ")[1].split(",")[0]
               .split(" (")[0].split(" to "))
    assert 15 <= a - 1 and b <= 25
    # The command line has nothing to drag: it asks for a keyframe, counted from 0.
    middle = (a - 1 + b - 1) // 2
    assert first[0].endswith(f'give it a keyframe there (an entry with its id and '
                             f'"frame": {middle} in the points file)')


def test_animate_and_export_say_where_points_were_not_found(tmp_path, occluded, capsys):
    """The commands that track and render in one go say it too: `animate` as `track`
    does (a keyframe in the points file), `export` of the project it saved by asking for
    a drag in the app; the same stretches as the tracks it saved."""
    from livesketch.core.project_file import load_project
    from livesketch.pipeline import lost_notes

    folder, sc = occluded
    pts = _points_file(tmp_path, sc)
    sketch = _body_sketch(tmp_path)
    project = tmp_path / "a{b}" / "body.livesketch"  # braces: the advice is formatted
    project.parent.mkdir()
    assert main(["animate", "--video", str(folder), "--sketch", str(sketch), "--points",
                 str(pts), "--out", str(tmp_path / "body.gif"), "--project",
                 str(project)]) == 0
    err = capsys.readouterr().err.splitlines()
    saved = load_project(project)
    lost = [line for line in err if "was not found on" in line]
    # One video: the notes leave out the "motion 0: " the pipeline's notes begin with.
    expected = [f"note: {n.removeprefix('motion 0: ')}" for n in lost_notes(
        saved, KEYFRAME, lambda p: f"{p.id + 1} (id {p.id})")]
    assert lost == expected and expected  # the covered point at least
    first = [n for n in lost if "control point 1 (id 0) " in n]
    assert len(first) == 1 and first[0].startswith("note: control point 1 ")
    a, b = map(int, first[0].split("not found on frames ")[1].split(",")[0]
               .split(" (")[0].split(" to "))
    assert 15 <= a - 1 and b <= 25  # where the bar covers it
    assert first[0].endswith(f'"frame": {(a - 1 + b - 1) // 2} in the points file)')
    # Exported from the project: the same stretches, fixed in the app.
    assert main(["export", str(project), str(tmp_path / "again.gif"), "--quiet"]) == 0
    err = capsys.readouterr().err.splitlines()
    again = [line for line in err if "was not found on" in line]
    assert len(again) == len(lost)
    assert all(line.endswith(f"open {project} in the app and drag it where it is")
               for line in again)
    assert [a.split(" was not found on ")[1].split(", where")[0] for a in again] == \
        [b.split(" was not found on ")[1].split(", where")[0] for b in lost]
    # `info` of the project names the same points, each with its longest stretch.
    assert main(["info", str(project)]) == 0
    out = capsys.readouterr().out.splitlines()
    head = next(i for i, line in enumerate(out) if "not found for 5 frames" in line)
    named = out[head + 1:head + 1 + len(lost)]
    assert out[head].endswith(f": {len(lost)} of {len(saved.motions[0].points)} tracked "
                              "points (the longest stretch, frames from 1)")
    assert f"      point 1 (id 0): frames {a} to {b}" in [n.split(",")[0] for n in named]


def test_animate_with_a_motion_file_asks_to_track_again(tmp_path, occluded, capsys):
    """With --motion, a keyframe added to the points file alone is refused (the motion
    file holds the old keyframes): the note says to track again."""
    folder, sc = occluded
    pts = _points_file(tmp_path, sc)
    motion = tmp_path / "{m}.json"
    assert main(["track", str(folder), "--points", str(pts), "--out", str(motion),
                 "--quiet"]) == 0
    sketch = _body_sketch(tmp_path)
    capsys.readouterr()
    assert main(["animate", "--video", str(folder), "--sketch", str(sketch), "--points",
                 str(pts), "--motion", str(motion), "--out",
                 str(tmp_path / "body.gif")]) == 0
    lost = [line for line in capsys.readouterr().err.splitlines()
            if "was not found on" in line]
    assert lost and all(line.endswith(
        f' in the points file), then track again (livesketch track, or animate without '
        f'--motion {motion})') for line in lost)


def test_notes_name_the_motion_only_where_there_are_several(capsys):
    from livesketch.pipeline import one_video_note, print_notes

    assert one_video_note("motion 3: control point 2 ...", 1) == "control point 2 ..."
    assert one_video_note("motion 3: control point 2 ...", 2) == "motion 3: control point 2 ..."
    assert one_video_note("motion file m.json: ...", 1) == "motion file m.json: ..."
    print_notes(["motion 0: a", "the canvas: b"], 1)
    print_notes(["motion 0: a"])
    assert capsys.readouterr().err.splitlines() == ["note: a", "note: the canvas: b",
                                                    "note: motion 0: a"]
