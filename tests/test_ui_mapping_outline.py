"""The app's Map Points finds the object outline the command line finds (motion seeds)."""

from __future__ import annotations

import copy

import numpy as np
from test_ui_mapping_support import (
    POINTS,
    H,
    W,
    disc_mask,
    open_saved,
    swan_frame,
    swan_project,
    write_swan_clip,
)
from test_ui_sketch_support import map_points

from livesketch.pipeline import transfer_motion
from livesketch.transfer.video_contour import polygon_mask, video_object_contour


def _iou(contour: np.ndarray) -> float:
    found, truth = polygon_mask(contour, W, H).astype(bool), disc_mask()
    return float((found & truth).sum() / (found | truth).sum())


def test_map_points_in_the_app_gives_the_command_lines_outline_and_placements(qtbot, tmp_path):
    window, loaded = open_saved(qtbot, tmp_path, swan_project(write_swan_clip(tmp_path / "c")))
    map_points(qtbot, window)
    app = window.sketch_flow.engine.transfers[0]

    # The command line's path: transfer_motion reads the frames from the file itself.
    cli_project = copy.deepcopy(loaded)
    cli = transfer_motion(cli_project, cli_project.motions[0])
    np.testing.assert_array_equal(app.video_outline.contour, cli.video_outline.contour)
    np.testing.assert_array_equal(app.sketch_points, cli.sketch_points)
    placed = window.document.project
    assert [(b.x, b.y) for b in placed.bindings] == [(b.x, b.y) for b in cli_project.bindings]

    # The clip is one where the neighbouring frame matters: colour alone spills into
    # the still reflection under the disc.
    colour_only = video_object_contour(swan_frame(0), np.array(POINTS))
    assert _iou(colour_only.contour) < 0.8
    assert _iou(app.video_outline.contour) > 0.95
