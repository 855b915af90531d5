"""Helpers for the Map Points / reopened-project app tests (no tests here).

The clip is a blackswan in miniature: a dark textured disc gliding right over its own
still, dark reflection on a light background. Colour alone cannot tell the disc from
the reflection it touches (GrabCut spills into it); the next frame can (the disc moves,
the reflection does not), so the outline depends on the neighbouring frame.
"""

from __future__ import annotations

import copy
from pathlib import Path

import cv2
import numpy as np
from test_ui_support import make_window, wait_idle

from livesketch.core.model import (
    ControlPoint,
    Keyframe,
    Motion,
    Project,
    Sketch,
    Stroke,
    Track,
    VideoRef,
)
from livesketch.core.project_file import load_project, save_project

W, H, T = 160, 120, 6
STEP = 3.0  # the disc moves 3 px right per frame
DISC = ((60, 50), 24)  # centre on frame 0, radius
POINTS = [(60.0, 50.0), (40.0, 45.0), (80.0, 55.0), (60.0, 30.0), (60.0, 72.0), (45.0, 65.0)]


def swan_frame(t: int) -> np.ndarray:
    """Frame ``t`` (H, W, 3) uint8 RGB of the clip."""
    rng = np.random.default_rng(0)
    img = (200 + rng.integers(-20, 21, (H, W, 3))).astype(np.uint8)
    dark = (45 + rng.integers(-25, 26, (H, W, 3))).astype(np.uint8)
    reflection = np.zeros((H, W), np.uint8)
    cv2.ellipse(reflection, (62, 75), (30, 12), 0, 0, 360, 1, -1)
    img[reflection > 0] = dark[reflection > 0]
    texture = (45 + rng.integers(-25, 26, (61, 61, 3))).astype(np.uint8)
    (cx, cy), r = DISC
    cx = int(cx + STEP * t)
    disc = np.zeros((H, W), np.uint8)
    cv2.circle(disc, (cx, cy), r, 1, -1)
    ys, xs = np.nonzero(disc)
    img[ys, xs] = texture[ys - cy + 30, xs - cx + 30]
    return img


def disc_mask() -> np.ndarray:
    """The disc's pixels (H, W) bool on frame 0 (the ground truth)."""
    (cx, cy), r = DISC
    mask = np.zeros((H, W), np.uint8)
    cv2.circle(mask, (cx, cy), r, 1, -1)
    return mask.astype(bool)


def write_swan_clip(folder: Path) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    for t in range(T):
        cv2.imwrite(str(folder / f"{t:03d}.png"), swan_frame(t)[..., ::-1])
    return folder


def ring(cx: float, cy: float, rx: float, ry: float, n: int = 64) -> np.ndarray:
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.column_stack([cx + rx * np.cos(t), cy + ry * np.sin(t)])


def swan_project(clip: Path, tracks: np.ndarray | None = None) -> Project:
    """A tracked project over the clip (tracks follow the disc) with a round drawing."""
    if tracks is None:
        shift = np.column_stack([STEP * np.arange(T), np.zeros(T)])
        tracks = np.array(POINTS)[None] + shift[:, None]
    points = [ControlPoint(i, keyframes={0: Keyframe(0, x, y)},
                           track=Track(tracks[:, i], np.ones(T, dtype=bool)))
              for i, (x, y) in enumerate(POINTS)]
    sketch = Sketch(200, 200, [Stroke(0, ring(100, 100, 60, 60), closed=True)])
    return Project(motions=[Motion(0, VideoRef(str(clip), 24.0, W, H, T), points)],
                   sketch=sketch)


def open_saved(qtbot, tmp_path: Path, project: Project):
    """Save ``project``, open the file in a new window; returns (window, the file as loaded)."""
    path = tmp_path / "swan.livesketch"
    save_project(copy.deepcopy(project), path)
    window, _dialogs = make_window(qtbot, tmp_path)
    window.projects.open_project(path, ask_to_save=False)
    wait_idle(qtbot, window)
    assert window.document.path == path.resolve()
    return window, load_project(path)
