"""Map Points on a drawing that faces the other way (issue 16, item 5).

dog.mp4's dog faces right; OpenMoji has no dog, and its cat (the closest animal outline
there) faces left. The dog's BADJA joints on frame 3 are the control points (held still:
the mapping only uses the reference frame). The direct match put the tail points on the
cat's head and the nose on a hind paw; the mirrored one costs about the same, so Map
Points says so and offers it, and Flip Drawing turns the cat round.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import shared_data_or_skip
from test_ui_mapping_support import open_saved
from test_ui_sketch_support import map_points

from livesketch.core.model import ControlPoint, Keyframe, Track
from livesketch.project_builder import project_from_files

#: The cat's head end: the front three-tenths of the 72-unit canvas (the head is at
#: x 4-16; the sniffing dog holds its nose at its paws, so the nose lands at the cat's
#: chin, just below the head).
FRONT = 0.3 * 72


@pytest.fixture
def dog_and_cat(qtbot, tmp_path):
    video = shared_data_or_skip("videos", "dog.mp4")
    cat = shared_data_or_skip("sketches", "openmoji", "1F408_cat.svg")
    joints = json.loads(shared_data_or_skip("joints", "dog.json").read_text())
    project = project_from_files(video, cat)
    motion = project.motions[0]
    ref, xy, visible = joints["frames"][0], joints["points_xy"][0], joints["visible"][0]
    names = [n for n, v in zip(joints["joint_names"], visible, strict=True) if v]
    n = motion.video.frames
    for k, (x, y) in enumerate(p for p, v in zip(xy, visible, strict=True) if v):
        motion.points.append(ControlPoint(k, name=names[k], keyframes={ref: Keyframe(ref, x, y)},
                                          track=Track(np.tile([x, y], (n, 1)), np.ones(n, bool))))
    project.reference_frame = ref
    window, _loaded = open_saved(qtbot, tmp_path, project)
    return window, {name: k for k, name in enumerate(names)}


def _at(window, ids, name):
    b = window.document.project.binding(0, ids[name])
    return b.x, b.y


def _tail_on_tail(x, y, facing_left=True):
    # The tail rises at the back, top of the canvas (x 55-68 facing left, y 15-30).
    return (x > 72 - FRONT if facing_left else x < FRONT) and y < 32


def test_an_undecided_mirror_is_said_and_the_other_match_puts_the_nose_on_the_head(
        qtbot, dog_and_cat):
    window, ids = dog_and_cat
    area = window.sketch_area
    map_points(qtbot, window)
    # The guess: the direct match, nose at the back of the cat (on a hind paw).
    assert _at(window, ids, "nose")[0] > 36
    texts = [n.text for n in window.notes_panel.notes()]
    assert any("about as well mirrored as it is" in t and "the direct match was used" in t
               for t in texts), texts
    assert area.other_match_button.isVisible()
    area.other_match_button.click()
    qtbot.waitUntil(lambda: not window.sketch_flow.mapping, timeout=60_000)
    x, y = _at(window, ids, "nose")
    assert x < FRONT and 35 < y < 56, (x, y)  # the head end, at the chin
    assert all(_tail_on_tail(*_at(window, ids, t)) for t in ("tail_3", "tail_6"))
    assert any("the mirrored match was used" in n.text for n in window.notes_panel.notes())
    assert window.sketch_flow.engine.transfers[0].mapping.mirrored


def test_flip_drawing_turns_the_cat_round_and_maps_again_in_one_undo_step(qtbot, dog_and_cat):
    window, ids = dog_and_cat
    map_points(qtbot, window)
    before = [(b.point_id, b.x, b.y) for b in window.document.project.bindings]
    strokes = [s.points.copy() for s in window.document.project.sketch.strokes]
    steps = window.undo_stack.count()
    window.sketch_area.flip_button.click()
    qtbot.waitUntil(lambda: not window.sketch_flow.mapping, timeout=60_000)
    window.sketch_flow.refresh()
    assert window.undo_stack.count() == steps + 1  # flip and new placements: one step
    assert window.undo_stack.undoText() == "Flip drawing"
    np.testing.assert_allclose(window.document.project.sketch.strokes[0].points,
                               strokes[0] * (-1, 1) + (72, 0))
    # The cat faces right now, as the dog does: the direct match is the right one.
    x, y = _at(window, ids, "nose")
    assert x > 72 - FRONT and 35 < y < 56, (x, y)
    assert all(_tail_on_tail(*_at(window, ids, t), facing_left=False)
               for t in ("tail_3", "tail_6"))
    assert window.sketch_flow.engine.ready, window.sketch_flow.engine.message
    window.undo_stack.undo()
    assert [(b.point_id, b.x, b.y) for b in window.document.project.bindings] == before
    np.testing.assert_array_equal(window.document.project.sketch.strokes[0].points, strokes[0])
    window.undo_stack.redo()
    assert _at(window, ids, "nose") == (x, y)


def test_the_other_match_taken_is_the_one_a_reopened_project_previews(qtbot, dog_and_cat,
                                                                      tmp_path):
    import copy

    from test_ui_support import make_window, wait_idle

    from livesketch.core.project_file import save_project

    window, ids = dog_and_cat
    map_points(qtbot, window)
    window.sketch_area.other_match_button.click()
    qtbot.waitUntil(lambda: not window.sketch_flow.mapping, timeout=60_000)
    path = tmp_path / "mirrored.livesketch"
    save_project(copy.deepcopy(window.document.project), path)
    again, _dialogs = make_window(qtbot, tmp_path / "again")
    again.projects.open_project(path, ask_to_save=False)
    wait_idle(qtbot, again)
    flow = again.sketch_flow
    qtbot.waitUntil(lambda: not flow._restoring(), timeout=60_000)
    flow.refresh()
    # The stored places are the mirrored match's: so is the similarity the preview
    # moves the drawing with (the automatic guess would mirror the motion).
    assert flow.engine.ready, flow.engine.message
    assert flow.engine.transfers[0].mapping.mirrored
    assert _at(again, ids, "nose") == _at(window, ids, "nose")
