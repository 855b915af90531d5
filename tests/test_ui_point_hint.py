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
