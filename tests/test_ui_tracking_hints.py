"""The window warns when a point is clicked on a smooth patch of the video."""

from __future__ import annotations

import cv2
from test_tracking_trackability import FLAT, TEXTURED, frame
from test_ui_support import click, make_window, new_project


def test_a_click_on_an_even_patch_is_warned_and_a_click_on_texture_is_not(qtbot, tmp_path):
    folder = tmp_path / "clip"
    folder.mkdir()
    for t in range(4):
        cv2.imwrite(str(folder / f"frame{t:03d}.png"), frame(t)[..., ::-1])
    window, _ = make_window(qtbot, tmp_path)
    new_project(qtbot, window, folder)
    pane = window.video_pane
    motion = window.document.project.motions[0]

    click(pane, *TEXTURED)
    message = window.statusBar().currentMessage()
    assert message == "Added point 1 on frame 1. Add more, then Track."

    click(pane, *FLAT)
    message = window.statusBar().currentMessage()
    assert message.startswith("Added point 2 on frame 1. Point 2 sits on a smooth, even patch")
    assert len(motion.points) == 2  # warned, and placed all the same


def test_finished_tracking_names_the_points_that_cross_and_the_first_frame(qtbot, tmp_path):
    import numpy as np

    from livesketch.core.commands import SetTrack
    from livesketch.core.model import Track
    from livesketch.ui.tracking_runner import TRACK

    folder = tmp_path / "clip"
    folder.mkdir()
    n = 6
    for t in range(n):
        cv2.imwrite(str(folder / f"frame{t:03d}.png"), frame(t)[..., ::-1])
    window, _ = make_window(qtbot, tmp_path)
    new_project(qtbot, window, folder)
    pane = window.video_pane
    motion = window.document.project.motions[0]
    for x, y in [(40.0, 40.0), (80.0, 40.0), (60.0, 80.0), (120.0, 80.0)]:
        click(pane, x, y)
    # Point 3 moves up through the segment 1-2 (y = 40) between frames 4 and 5: triangle
    # 1-2-3 turns over on frame 5 (frame 6 counted from 1); triangle 2-4-3 does not.
    t = np.arange(n)[:, None]
    paths = {0: [40.0, 40.0] + 0 * t, 1: [80.0, 40.0] + 0 * t,
             2: np.column_stack([np.full(n, 60.0), 80.0 - 9.0 * np.arange(n)]),
             3: [120.0, 80.0] + 0 * t}
    workflow = window.workflow

    def finish(tracks):
        workflow.track_job, workflow.track_text = 99, "Track all points"
        for pid, pos in tracks.items():
            command = SetTrack(pid, Track(np.asarray(pos, float), np.ones(n, bool)),
                               motion_id=motion.id)
            command.do(window.document)
            workflow.applied.append(command)
        window.runner.job_finished.emit(TRACK, 99, "done", "")
        return window.statusBar().currentMessage()

    message = finish(paths)
    assert message.startswith("Tracking finished. Points 1, 2, 3 cross over each other on "
                              "1 of 6 frames, from frame 6: the drawing would fold there.")

    paths[2] = np.column_stack([np.full(n, 60.0), 80.0 - 4.0 * np.arange(n)])  # stays below
    message = finish(paths)
    assert message == "Tracking finished. Scrub the timeline; drag a point that drifts."
