"""Small synthetic animations shared by the render, export and browser tests."""

from __future__ import annotations

import numpy as np

from livesketch.core.animation import AnimationGeometry


def two_strokes(n_frames: int = 8, fps: float = 4.0) -> AnimationGeometry:
    """A red open curve that slides down and a blue closed ring that slides right.

    240 x 180 canvas; frame ``k`` moves the curve by ``(0, 10k)`` and the ring by
    ``(8k, -5k)``, so every frame looks different from every other.
    """
    t = np.linspace(0.0, 1.0, 20)
    curve = np.stack([30 + 150 * t, 50 + 20 * np.sin(5 * t)], axis=1)
    ring = np.stack([120 + 40 * np.cos(2 * np.pi * t[:-1]), 110 + 40 * np.sin(2 * np.pi * t[:-1])],
                    axis=1)
    rest = np.concatenate([curve, ring])
    k = np.arange(n_frames, dtype=float)[:, None, None]
    move = np.where(np.arange(len(rest))[None, :, None] < len(curve),
                    np.array([0.0, 10.0]) * k, np.array([8.0, -5.0]) * k)
    return AnimationGeometry(
        rest_points=rest, stroke_offsets=np.array([0, len(curve), len(rest)]),
        frames=rest[None] + move, fps=fps, width=240.0, height=180.0,
        colors=["#d62728", "#1f3fb4"], widths=np.array([4.0, 6.0]),
        closed=np.array([False, True]),
    )


def horizontal_line(y: float = 20.5, width: float = 4.0, color: str = "#000000",
                    n_frames: int = 2) -> AnimationGeometry:
    """One straight stroke from (10, y) to (50, y) on a 60 x 40 canvas, moving 10 px down."""
    rest = np.array([[10.0, y], [50.0, y]])
    frames = np.stack([rest + [0.0, 10.0 * k] for k in range(n_frames)])
    return AnimationGeometry(
        rest_points=rest, stroke_offsets=np.array([0, 2]), frames=frames, fps=10.0,
        width=60.0, height=40.0, colors=[color], widths=np.array([width]),
    )
