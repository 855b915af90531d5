"""Flip Drawing as a model command: do, undo, redo (exact coordinates back)."""

from __future__ import annotations

import numpy as np

from livesketch.core.document import Document
from livesketch.core.flip_commands import FlipSketch, flipped_sketch
from livesketch.core.model import Binding, Joint, Pin, Project, Sketch, Stroke


def _project() -> Project:
    sketch = Sketch(100.0, 60.0, [Stroke(0, [[10.0, 5.0], [30.0, 20.0]]),
                                  Stroke(1, [[70.0, 40.0], [90.0, 50.0]], closed=True)])
    return Project(sketch=sketch, bindings=[Binding(0, 0, 12.5, 7.0, user_set=True)],
                   pins=[Pin(0, 80.0, 45.0)], joints=[Joint(0, 0, 1, 50.0, 30.0)])


def test_flip_mirrors_the_drawing_and_what_sits_on_it_and_undo_restores_it_exactly():
    doc = Document(_project())
    p = doc.project
    kinds = []
    doc.events.subscribe(lambda e: kinds.append(e.kind))
    old_sketch, old_points = p.sketch, [s.points.copy() for s in p.sketch.strokes]
    command = FlipSketch()
    command.do(doc)
    assert p.sketch is not old_sketch  # a new drawing (per-drawing state stays apart)
    np.testing.assert_array_equal(p.sketch.strokes[0].points, [[90.0, 5.0], [70.0, 20.0]])
    np.testing.assert_array_equal(p.sketch.strokes[1].points, [[30.0, 40.0], [10.0, 50.0]])
    assert (p.bindings[0].x, p.bindings[0].y, p.bindings[0].user_set) == (87.5, 7.0, True)
    assert (p.pins[0].x, p.joints[0].x) == (20.0, 50.0)
    assert p.sketch.strokes[1].closed and (p.sketch.width, p.sketch.height) == (100.0, 60.0)
    assert {"strokes", "bindings", "pins", "joints"} <= set(kinds)
    flipped = p.sketch
    command.undo(doc)
    assert p.sketch is old_sketch
    for s, pts in zip(p.sketch.strokes, old_points, strict=True):
        np.testing.assert_array_equal(s.points, pts)
    assert (p.bindings[0].x, p.pins[0].x) == (12.5, 80.0)
    command.do(doc)  # redo: the same flipped drawing again
    assert p.sketch is flipped and p.bindings[0].x == 87.5


def test_flipping_twice_gives_the_drawing_back():
    sketch = _project().sketch
    twice = flipped_sketch(flipped_sketch(sketch))
    for a, b in zip(twice.strokes, sketch.strokes, strict=True):
        np.testing.assert_allclose(a.points, b.points)
