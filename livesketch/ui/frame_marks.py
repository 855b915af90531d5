"""What the timeline marks under its slider: where points were not found, and keyframes.

A pure function of the model (no Qt), so the marks are tested on numbers. The strip
(:mod:`livesketch.ui.track_strip`) paints them: the frames where a point's place is
estimated rather than seen (``Track.visible`` False, the frames the lost-point notes
name, :mod:`livesketch.tracking.lost`) are where a drag is most often needed, and the
keyframes are where the user already put it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from livesketch.core.model import Motion


@dataclass(frozen=True)
class FrameMarks:
    """The marks of one timeline.

    Attributes
    ----------
    hidden : ndarray, shape (T,), float64
        Per frame, the share of the marked points whose track says they were not found
        there (0 or 1 for a single point; 0 everywhere without tracks).
    keyframes : tuple of int
        Frames (sorted, 0-based) holding a keyframe of a marked point.
    points : int
        How many points are marked (tracked or not).
    """

    hidden: np.ndarray
    keyframes: tuple[int, ...]
    points: int


def frame_marks(motion: Motion | None, n_frames: int,
                point_id: int | None = None) -> FrameMarks:
    """The marks for ``point_id`` alone, or for every point of the motion (None, or an
    id the motion does not hold).

    Tracks of another length than ``n_frames`` (made for another video) are left out of
    ``hidden``; keyframes beyond the clip are left out.
    """
    n = max(0, int(n_frames))
    points = [] if motion is None else list(motion.points)
    if point_id is not None and any(p.id == point_id for p in points):
        points = [p for p in points if p.id == point_id]
    hidden = np.zeros(n)
    for p in points:
        if p.track is not None and len(p.track.visible) == n:
            hidden += ~p.track.visible
    if points:
        hidden /= len(points)
    keys = sorted({int(f) for p in points for f in p.keyframes if 0 <= int(f) < n})
    return FrameMarks(hidden, tuple(keys), len(points))


#: What :func:`next_mark` goes to.
KEYFRAMES, NOT_FOUND = "keyframes", "not found"


def mark_frames(marks: FrameMarks, kind: str) -> list[int]:
    """The frames :func:`next_mark` stops on: each keyframe (``KEYFRAMES``), or the first
    frame of each run of frames where a marked point was not found (``NOT_FOUND``),
    where its drift most often begins."""
    if kind == KEYFRAMES:
        return list(marks.keyframes)
    if kind != NOT_FOUND:
        raise ValueError(f"unknown kind of mark: {kind!r}")
    hidden = marks.hidden > 0
    starts = hidden & ~np.concatenate([[False], hidden[:-1]])
    return np.flatnonzero(starts).tolist()


def next_mark(marks: FrameMarks, frame: int, step: int, kind: str) -> int | None:
    """The nearest mark of ``kind`` after ``frame`` (``step`` 1) or before it (-1); None
    when there is none that way."""
    frames = mark_frames(marks, kind)
    if step > 0:
        later = [f for f in frames if f > frame]
        return later[0] if later else None
    earlier = [f for f in frames if f < frame]
    return earlier[-1] if earlier else None
