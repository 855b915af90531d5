"""A drag after reopening a project, through the window and its tracking helper process:
the points it does not reach keep exactly the tracks the project was saved with, though
the helper's tracker session is a new one (``TrackerSession.adopt``)."""

from __future__ import annotations

import cv2
import numpy as np
from test_ui_support import make_window, new_project, wait_idle

from livesketch.tracking.synthetic import limb_clip

# The limb clip's legs carry one texture: the middle points of the two legs (6 and 8)
# are one look-alike group, solved together whenever either is dragged.
DRAGGED, OTHER = 6, 8


def _tracks(window) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    motion = window.document.project.motions[0]
    return {p.id: (p.track.positions.copy(), p.track.visible.copy()) for p in motion.points}


def test_a_drag_after_reopening_moves_no_point_it_does_not_reach(qtbot, tmp_path):
    scene = limb_clip(320, 240, n_frames=48, speed=2.0)
    folder = tmp_path / "limbs"
    folder.mkdir()
    for t, rgb in enumerate(scene.frames):  # lossless: the frames the tracker tests use
        cv2.imwrite(str(folder / f"frame{t:03d}.png"), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
    window, dialogs = make_window(qtbot, tmp_path)
    new_project(qtbot, window, folder)
    for x, y in scene.tracks[0]:  # some are too close to click apart at this size
        window.workflow.add_point(0, float(x), float(y))
    assert len(window.document.project.motions[0].points) == len(scene.tracks[0])
    window.track_all_action.trigger()
    wait_idle(qtbot, window, timeout=300_000)
    for pid, frame in ((DRAGGED, 27), (OTHER, 40)):  # the work before saving
        window.workflow.move_point(pid, frame, *map(float, scene.tracks[frame, pid]))
        wait_idle(qtbot, window)
    path = tmp_path / "limbs.livesketch"
    dialogs.answer(file=path)
    window.save_action.trigger()
    wait_idle(qtbot, window)

    window2, dialogs2 = make_window(qtbot, tmp_path / "second")
    window2.projects.open_project(path)
    wait_idle(qtbot, window2)
    saved = _tracks(window2)
    x, y = saved[DRAGGED][0][33]
    window2.workflow.move_point(DRAGGED, 33, float(x) + 0.5, float(y))
    wait_idle(qtbot, window2)
    after = _tracks(window2)
    assert dialogs2.errors() == []
    # The re-solve came back (the dragged point's track is a new one, not the patch)...
    assert not np.array_equal(np.delete(after[DRAGGED][0], 33, axis=0),
                              np.delete(saved[DRAGGED][0], 33, axis=0))
    np.testing.assert_allclose(after[DRAGGED][0][33], (float(x) + 0.5, float(y)))
    # ... and the other leg's middle point, solved again with it, is as it was saved.
    for pid in saved:
        if pid != DRAGGED:
            np.testing.assert_array_equal(after[pid][0], saved[pid][0])
            np.testing.assert_array_equal(after[pid][1], saved[pid][1])
