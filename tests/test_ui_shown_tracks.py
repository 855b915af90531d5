"""The tracks the app sends a tracker session with each job (``workflow.shown_tracks``),
each with the keyframes it was made for."""

from __future__ import annotations

import numpy as np

from livesketch.core.commands import AddPoint, RemoveKeyframe, SetKeyframe, SetTrack
from livesketch.core.document import Document
from livesketch.core.model import Motion, Project, Sketch, Stroke, Track, VideoRef
from livesketch.ui.workflow import keyframe_snapshot, shown_tracks

N_FRAMES = 10


def _document() -> Document:
    sketch = Sketch(100, 80, [Stroke(0, [[0, 0], [10, 10]])])
    doc = Document(Project([Motion(0, VideoRef("/clip.mp4", 24.0, 64, 48, N_FRAMES))],
                           sketch))
    for x in (10.0, 30.0, 50.0):
        AddPoint(0, x, 20.0).do(doc)
    return doc


def _solved(doc, pid, shift=0.0) -> SetTrack:
    """A tracker result for the point's keyframes now, as the workflow stamps it."""
    motion = doc.project.motions[0]
    track = Track(np.full((N_FRAMES, 2), 20.0 + shift), np.ones(N_FRAMES, bool))
    track.solved_for = dict(keyframe_snapshot(motion)[pid])
    command = SetTrack(pid, track)
    command.do(doc)
    return command


def test_tracks_go_with_the_keyframes_they_were_made_for():
    doc = _document()
    motion = doc.project.motions[0]
    for pid in (0, 1, 2):
        _solved(doc, pid)
    before = keyframe_snapshot(motion)
    assert sorted(shown_tracks(motion)) == [0, 1, 2]
    assert all(shown_tracks(motion)[p][2] == before[p] for p in (0, 1, 2))
    # A drag patches point 0's track at once: made for no keyframes, it is not sent
    # until its re-solve comes; an undo of the drag brings back the one made before.
    drag = SetKeyframe(0, 5, 12.0, 22.0)
    drag.do(doc)
    assert sorted(shown_tracks(motion)) == [1, 2]
    drag.undo(doc)
    assert shown_tracks(motion)[0][2] == before[0]
    drag.do(doc)
    # Re-solved: sent for the new keyframes; the re-solve undone alone, not sent.
    resolve = _solved(doc, 0, shift=1.0)
    assert shown_tracks(motion)[0][2] == keyframe_snapshot(motion)[0] != before[0]
    np.testing.assert_array_equal(shown_tracks(motion)[0][0], np.full((N_FRAMES, 2), 21.0))
    resolve.undo(doc)
    assert 0 not in shown_tracks(motion)
    resolve.do(doc)
    # A removed keyframe: the track goes with the keyframes it was made for (an undo
    # brings them back), not with the point's now.
    remove = RemoveKeyframe(0, 5)
    remove.do(doc)
    assert 5 in shown_tracks(motion)[0][2] and 5 not in keyframe_snapshot(motion)[0]
    track = Track(np.zeros((N_FRAMES, 2)), np.ones(N_FRAMES, bool))  # made elsewhere
    SetTrack(2, track).do(doc)
    assert shown_tracks(motion)[2][2] == keyframe_snapshot(motion)[2]  # taken as now


def test_the_sent_tracks_are_copies():
    doc = _document()
    _solved(doc, 0)
    sent = shown_tracks(doc.project.motions[0])
    sent[0][0][:] = -1.0
    assert doc.project.motions[0].points[0].track.positions[0, 0] == 20.0


def test_a_new_point_with_a_deleted_ones_id_has_another_serial():
    import copy

    from livesketch.core.commands import DeletePoint
    from livesketch.ui.workflow import point_serials

    doc = _document()
    motion = doc.project.motions[0]
    first = point_serials(motion)
    delete = DeletePoint(2)
    delete.do(doc)
    AddPoint(0, 70.0, 20.0).do(doc)
    assert motion.points[-1].id == 2 and point_serials(motion)[2] != first[2]
    assert point_serials(motion)[0] == first[0]
    # A copy is the same point; serials are not compared.
    same = copy.deepcopy(motion.points[0])
    assert same.serial == motion.points[0].serial and same == motion.points[0]
    other = copy.deepcopy(same)
    other.serial = -1
    assert other == same
