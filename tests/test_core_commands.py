"""Every command does, undoes and redoes to the same state, and says what changed."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from livesketch.core import commands as c
from livesketch.core.document import Document
from livesketch.core.model import (
    Binding,
    ControlPoint,
    Joint,
    Keyframe,
    Layer,
    Motion,
    MotionAdjust,
    Pin,
    Project,
    Sketch,
    Stroke,
    Track,
    VideoRef,
)
from livesketch.core.project_file import project_to_dict


def make_project() -> Project:
    track = Track(np.column_stack([np.linspace(10, 20, 5), np.full(5, 30.0)]),
                  np.array([True, True, False, True, True]), 3.5)
    points = [
        ControlPoint(0, "head", keyframes={0: Keyframe(0, 10.0, 30.0)}, track=track),
        ControlPoint(1, keyframes={0: Keyframe(0, 50.0, 60.0), 3: Keyframe(3, 52.0, 61.0)}),
    ]
    motion = Motion(0, VideoRef("clip.mp4", 24.0, 64, 48, 5), points)
    strokes = [Stroke(i, np.array([[i, 0.0], [i + 5.0, 3.0], [i + 9.0, 1.0]]), width=1.5)
               for i in range(4)]
    sketch = Sketch(100.0, 80.0, strokes, [Layer(0), Layer(1, z=1)])
    return Project(
        motions=[motion], sketch=sketch,
        bindings=[Binding(0, 0, 12.0, 13.0), Binding(0, 1, 40.0, 41.0, user_set=True)],
        pins=[Pin(0, 5.0, 5.0)], joints=[Joint(0, 0, 1, 20.0, 20.0)],
        adjust={0: MotionAdjust(scale=1.5)},
    )


def state(doc: Document) -> dict:
    return project_to_dict(doc.project)


COMMANDS = {
    "add point": lambda: c.AddPoint(2, 33.0, 44.0, name="tail"),
    "delete bound point": lambda: c.DeletePoint(0),
    "delete unbound point": lambda: c.DeletePoint(1, motion_id=0),
    "rename point": lambda: c.RenamePoint(1, "fin"),
    "new keyframe": lambda: c.SetKeyframe(0, 3, 17.0, 29.0),
    "move keyframe": lambda: c.SetKeyframe(1, 3, 55.0, 66.0),
    "remove keyframe": lambda: c.RemoveKeyframe(1, 3),
    "set track": lambda: c.SetTrack(1, Track(np.ones((5, 2)), np.ones(5, bool), 1.0)),
    "clear track": lambda: c.SetTrack(0, None),
    "draw outline": lambda: c.SetVideoOutline(np.array([[1.0, 1.0], [30.0, 2.0], [15.0, 20.0]])),
    "add stroke": lambda: c.AddStroke(np.array([[0.0, 0.0], [3.0, 4.0]]), "#ff0000", 3.0, 1),
    "erase strokes": lambda: c.EraseStrokes((0, 2)),
    "decoration": lambda: c.SetStrokeRole((1, 3), "decoration"),
    "rigidity": lambda: c.SetStrokeRigidity((2,), 10.0),
    "layer": lambda: c.SetStrokeLayer((0, 1), 1),
    "add layer": lambda: c.AddLayer("wing"),
    "remove layer": lambda: c.Macro([c.SetStrokeLayer((0,), 0), c.RemoveLayer(1)]),
    "new binding": lambda: c.SetBinding(1, 70.0, 71.0, motion_id=0),
    "map points": lambda: c.SetBindings([Binding(0, 0, 1.0, 2.0), Binding(0, 1, 3.0, 4.0)]),
    "add pin": lambda: c.AddPin(9.0, 9.0),
    "move pin": lambda: c.MovePin(0, 6.0, 7.0),
    "remove pin": lambda: c.RemovePin(0),
    "add joint": lambda: c.AddJoint(1, 0, 30.0, 31.0),
    "move joint": lambda: c.MoveJoint(0, 25.0, 26.0),
    "remove joint": lambda: c.RemoveJoint(0),
    "adjust": lambda: c.SetAdjustment(MotionAdjust(scale=2.0, rotation=15.0, loop=True)),
    "macro": lambda: c.Macro([c.AddStroke(np.zeros((1, 2))), c.SetStrokeRigidity((0, 1), 3.0)]),
}


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_command_do_undo_redo(name):
    doc = Document(make_project())
    before = copy.deepcopy(state(doc))
    events = []
    doc.events.subscribe(events.append)
    command = COMMANDS[name]()
    command.do(doc)
    after = copy.deepcopy(state(doc))
    assert after != before, "the command changed nothing"
    assert events, "the command emitted no change event"
    command.undo(doc)
    assert state(doc) == before
    command.do(doc)
    assert state(doc) == after
    command.undo(doc)
    assert state(doc) == before


def test_dragged_keyframe_patches_the_track_at_once_and_undo_restores_it():
    doc = Document(make_project())
    old = doc.project.motion().point(0).track
    cmd = c.SetKeyframe(0, 2, 99.0, 98.0)
    cmd.do(doc)
    track = doc.project.motion().point(0).track
    assert track.positions[2].tolist() == [99.0, 98.0] and track.visible[2]
    assert old.positions[2].tolist() == [15.0, 30.0], "the old track object was mutated"
    cmd.undo(doc)
    assert doc.project.motion().point(0).track is old


def test_map_points_keeps_bindings_the_user_dragged():
    doc = Document(make_project())
    c.SetBindings([Binding(0, 0, 1.0, 2.0), Binding(0, 1, 3.0, 4.0)]).do(doc)
    by_point = {b.point_id: (b.x, b.y) for b in doc.project.bindings}
    assert by_point == {0: (1.0, 2.0), 1: (40.0, 41.0)}


@pytest.mark.parametrize(
    ("make", "error", "words"),
    [
        (lambda: c.RemoveKeyframe(0, 0), ValueError, "at least one keyframe"),
        (lambda: c.RemoveKeyframe(1, 4), KeyError, "no keyframe on frame 4"),
        (lambda: c.SetStrokeRole((0,), "sparkly"), ValueError, "normal, decoration"),
        (lambda: c.SetStrokeRigidity((0,), 0.5), ValueError, "at least 1"),
        (lambda: c.SetStrokeRigidity((0,), float("nan")), ValueError, "at least 1"),
        (lambda: c.SetStrokeLayer((0,), 7), KeyError, "no layer 7"),
        (lambda: c.RemoveLayer(0), ValueError, "still holds strokes"),
        (lambda: c.EraseStrokes((0, 42)), KeyError, "no stroke 42"),
        (lambda: c.AddJoint(0, 0, 1.0, 1.0), ValueError, "two different layers"),
        (lambda: c.AddStroke(np.array([[np.nan, 1.0]])), ValueError, "finite"),
        (lambda: c.SetAdjustment(MotionAdjust(speed=0)), ValueError, "positive"),
        (lambda: c.SetAdjustment(MotionAdjust(start=5, end=2)), ValueError, "empty"),
        (lambda: c.DeletePoint(9), KeyError, "no control point 9"),
    ],
)
def test_refused_edits_explain_and_change_nothing(make, error, words):
    doc = Document(make_project())
    before = copy.deepcopy(state(doc))
    with pytest.raises(error, match=words):
        make().do(doc)
    assert state(doc) == before


def test_failing_macro_rolls_back_its_finished_parts():
    doc = Document(make_project())
    before = copy.deepcopy(state(doc))
    macro = c.Macro([c.SetStrokeRigidity((0,), 4.0), c.SetStrokeLayer((1,), 99)])
    with pytest.raises(KeyError):
        macro.do(doc)
    assert state(doc) == before


def test_subscribers_hear_only_the_kinds_they_asked_for():
    doc = Document(make_project())
    heard = []
    unsubscribe = doc.events.subscribe(heard.append, kinds=("strokes",))
    c.AddPin(1.0, 1.0).do(doc)
    c.SetStrokeRigidity((1,), 2.0).do(doc)
    assert [(e.kind, e.ids) for e in heard] == [("strokes", (1,))]
    unsubscribe()
    c.SetStrokeRigidity((2,), 2.0).do(doc)
    assert len(heard) == 1
    with pytest.raises(ValueError, match="unknown event kind"):
        doc.events.subscribe(heard.append, kinds=("colour",))


def test_reading_an_adjustment_does_not_change_the_project():
    project = make_project()
    before = project_to_dict(project)
    assert project.adjustment(5) == MotionAdjust()
    assert project_to_dict(project) == before
