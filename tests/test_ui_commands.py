"""The app's own commands (do -> undo -> redo) and the undo stack's merge rule."""

from __future__ import annotations

import copy

import numpy as np
import pytest
from PySide6.QtGui import QUndoStack

from livesketch.core.commands import AddPoint, SetKeyframe, SetTrack
from livesketch.core.document import Document
from livesketch.core.model import Motion, Project, Sketch, Stroke, Track, VideoRef
from livesketch.core.project_commands import RelocateVideo, ReplaceSketch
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


def test_replace_sketch_takes_the_old_drawings_placements_pins_and_joints_along():
    from livesketch.core.model import Binding, Joint, Pin

    doc = _document()
    p = doc.project
    p.bindings = [Binding(0, 0, 5.0, 6.0, user_set=True), Binding(0, 1, 7.0, 8.0)]
    p.pins, p.joints = [Pin(0, 1.0, 2.0)], [Joint(0, 0, 1, 3.0, 4.0)]
    before = (list(p.bindings), list(p.pins), list(p.joints))
    seen = _events(doc)
    command = ReplaceSketch(Sketch(50, 40, [Stroke(0, [[1, 2], [3, 4]], "#ff0000")]))
    command.do(doc)
    assert (p.bindings, p.pins, p.joints) == ([], [], [])
    assert {"bindings", "pins", "joints"} <= set(seen)
    command.undo(doc)
    assert (p.bindings, p.pins, p.joints) == before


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


def test_set_canvas_do_undo_redo_moves_everything_on_the_drawing():
    from livesketch.core.model import Binding, Joint, Layer, Pin
    from livesketch.core.project_commands import SetCanvas

    doc = _document()
    p = doc.project
    p.sketch.layers.append(Layer(1))
    p.bindings.append(Binding(0, 0, 5.0, 6.0))
    p.pins.append(Pin(0, 7.0, 8.0))
    p.joints.append(Joint(0, 0, 1, 9.0, 1.0))
    before = copy.deepcopy(p)
    seen = _events(doc)
    command = SetCanvas(300.0, 200.0, 10.0, -2.0)
    command.do(doc)
    assert (p.sketch.width, p.sketch.height) == (300.0, 200.0)
    assert np.array_equal(p.sketch.strokes[0].points, [[10, -2], [20, 8]])
    assert (p.bindings[0].x, p.bindings[0].y) == (15.0, 4.0)
    assert (p.pins[0].x, p.pins[0].y) == (17.0, 6.0)
    assert (p.joints[0].x, p.joints[0].y) == (19.0, -1.0)
    assert {"strokes", "bindings", "pins", "joints"} <= set(seen)
    command.undo(doc)
    assert p == before
    command.do(doc)
    assert (p.pins[0].x, p.pins[0].y) == (17.0, 6.0) and p.sketch.width == 300.0
    with pytest.raises(ValueError, match="positive size"):
        SetCanvas(0.0, 10.0).do(doc)


def test_set_layer_motion_do_undo_redo_and_refuses_an_unknown_motion():
    from livesketch.core.project_commands import SetLayerMotion

    doc = _document()
    doc.project.motions.append(Motion(1, VideoRef("/b.mp4", 24.0, 64, 48, 10)))
    layer = doc.project.sketch.layers[0]
    command = SetLayerMotion(layer.id, 1)
    command.do(doc)
    assert layer.motion_id == 1
    command.undo(doc)
    assert layer.motion_id == 0
    command.do(doc)
    assert layer.motion_id == 1
    with pytest.raises(KeyError, match="no motion 5"):
        SetLayerMotion(layer.id, 5).do(doc)
    assert layer.motion_id == 1
