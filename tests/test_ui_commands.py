"""The app's own commands (do -> undo -> redo) and the undo stack's merge rule."""

from __future__ import annotations

import copy

import numpy as np
from PySide6.QtGui import QUndoStack

from livesketch.core.commands import AddPoint, SetKeyframe, SetTrack
from livesketch.core.document import Document
from livesketch.core.model import Motion, Project, Sketch, Stroke, Track, VideoRef
from livesketch.ui.ui_commands import RelocateVideo, ReplaceSketch
from livesketch.ui.undo import UndoController


def _document() -> Document:
    sketch = Sketch(100, 80, [Stroke(0, [[0, 0], [10, 10]])])
    return Document(Project([Motion(0, VideoRef("/old/clip.mp4", 24.0, 64, 48, 10))], sketch))


def _events(doc):
    seen = []
    doc.events.subscribe(lambda e: seen.append(e.kind))
    return seen


def test_replace_sketch_do_undo_redo():
    doc = _document()
    before = copy.deepcopy(doc.project.sketch)
    new = Sketch(50, 40, [Stroke(0, [[1, 2], [3, 4], [5, 6]], "#ff0000")])
    seen = _events(doc)
    command = ReplaceSketch(new)
    command.do(doc)
    assert doc.project.sketch == new and doc.project.sketch is not new
    assert "strokes" in seen
    command.undo(doc)
    assert doc.project.sketch == before
    command.do(doc)
    assert doc.project.sketch == new


def test_relocate_video_do_undo_redo():
    doc = _document()
    moved = VideoRef("/new/clip.mp4", 24.0, 64, 48, 10)
    seen = _events(doc)
    command = RelocateVideo(moved)
    command.do(doc)
    assert doc.project.motions[0].video == moved and seen == ["motions"]
    command.undo(doc)
    assert doc.project.motions[0].video.path == "/old/clip.mp4"
    command.do(doc)
    assert doc.project.motions[0].video.path == "/new/clip.mp4"


def test_a_resolve_merges_into_the_drag_it_belongs_to_only(qtbot):
    doc = _document()
    stack = QUndoStack()
    errors = []
    undo = UndoController(doc, stack, errors.append)
    assert undo.push(AddPoint(0, 5.0, 5.0))
    pid = doc.project.motions[0].points[0].id
    first = Track(np.full((10, 2), 5.0), np.ones(10, bool))
    undo.push_applied([_applied(doc, SetTrack(pid, first))], "Track 1 points")
    assert stack.count() == 2
    # A drag waits for its re-solve: the result joins the same step.
    assert undo.push(SetKeyframe(pid, 4, 7.0, 6.0), awaiting_track_of=pid)
    second = Track(np.full((10, 2), 6.0), np.ones(10, bool))
    undo.push_resolve([SetTrack(pid, second)])
    assert stack.count() == 3
    point = doc.project.motions[0].points[0]
    assert point.track == second and set(point.keyframes) == {0, 4}
    stack.undo()
    assert point.track == first and set(point.keyframes) == {0}
    stack.redo()
    assert point.track == second and set(point.keyframes) == {0, 4}
    # A result nobody waits for is a step of its own.
    undo.push_resolve([SetTrack(pid, first)])
    assert stack.count() == 4 and stack.undoText() == "Re-track point"
    assert errors == []


def _applied(doc, command):
    command.do(doc)
    return command
