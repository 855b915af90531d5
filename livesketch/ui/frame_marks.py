"""What the timeline marks under its slider: where points were not found, and keyframes.

A pure function of the model (no Qt), so the marks are tested on numbers. The strip
(:mod:`livesketch.ui.track_strip`) paints them: the frames where a point's place is
estimated rather than seen (``Track.visible`` False, the frames the lost-point notes
name, :mod:`livesketch.tracking.lost`) are where a drag is most often needed, and the
keyframes are where the user already put it. The Track menu's Next / Previous Lost
Stretch stop where a stretch the notes would name begins (:func:`next_mark`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from livesketch.core.model import Motion
from livesketch.tracking.lost import LOST_FRAMES, hidden_stretches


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
    stretches : tuple of (point id, start, stop)
        Each marked point's runs of ``LOST_FRAMES`` or more frames not found (frames
        ``start .. stop - 1``), ordered by start, then point id: the stretches worth a
        look, as the lost-point notes count them.
    """

    hidden: np.ndarray
    keyframes: tuple[int, ...]
    points: int
    stretches: tuple[tuple[int, int, int], ...] = ()


def frame_marks(motion: Motion | None, n_frames: int,
                point_id: int | None = None) -> FrameMarks:
    """The marks for one point, or for every point of the motion.

    Parameters
    ----------
    motion : Motion or None
    n_frames : int
        Frames of the clip the timeline shows.
    point_id : int, optional
        The selected point; None, or an id the motion does not hold, marks every point.

    Returns
    -------
    marks : FrameMarks
        Tracks of another length than ``n_frames`` (made for another video) are left
        out of ``hidden`` and ``stretches``; keyframes beyond the clip are left out.
    """
    n = max(0, int(n_frames))
    points = [] if motion is None else list(motion.points)
    if point_id is not None and any(p.id == point_id for p in points):
        points = [p for p in points if p.id == point_id]
    hidden = np.zeros(n)
    stretches = []
    for p in points:
        if p.track is not None and len(p.track.visible) == n:
            hidden += ~p.track.visible
            stretches += [(p.id, a, b) for a, b in hidden_stretches(p.track.visible,
                                                                      LOST_FRAMES)]
    if points:
        hidden /= len(points)
    keys = sorted({int(f) for p in points for f in p.keyframes if 0 <= int(f) < n})
    return FrameMarks(hidden, tuple(keys), len(points),
                      tuple(sorted(stretches, key=lambda s: (s[1], s[0]))))


#: What :func:`next_mark` goes to.
KEYFRAMES, LOST = "keyframes", "lost"


def mark_frames(marks: FrameMarks, kind: str) -> list[int]:
    """The frames :func:`next_mark` stops on.

    Parameters
    ----------
    marks : FrameMarks
    kind : str
        ``KEYFRAMES``: each keyframe; ``LOST``: the first frame of each stretch in
        ``marks.stretches``, where a drift most often begins (a stretch of another
        point that starts inside one is a stop of its own).

    Returns
    -------
    frames : list of int
        Sorted, 0-based, each once.
    """
    if kind == KEYFRAMES:
        return list(marks.keyframes)
    if kind != LOST:
        raise ValueError(f"unknown kind of mark: {kind!r}")
    return sorted({a for _, a, _ in marks.stretches})


def next_mark(marks: FrameMarks, frame: int, step: int, kind: str) -> int | None:
    """The nearest of :func:`mark_frames` after ``frame`` (``step`` 1) or before it
    (``step`` -1); None when there is none that way."""
    frames = mark_frames(marks, kind)
    if step > 0:
        later = [f for f in frames if f > frame]
        return later[0] if later else None
    earlier = [f for f in frames if f < frame]
    return earlier[-1] if earlier else None


def lost_from(marks: FrameMarks, frame: int) -> str:
    """What the status bar says at the start of lost stretches: which points are not
    found from ``frame`` on and until when, frames numbered from 1 ("point 2 is not
    found on frames 11 to 16"; "points 2 and 5 are not found from frame 11 (to 16, to
    30)"); "" when no stretch starts there."""
    here = [(pid, b) for pid, a, b in marks.stretches if a == frame]
    if not here:
        return ""
    if len(here) == 1:
        pid, b = here[0]
        return f"point {pid + 1} is not found on frames {frame + 1} to {b}"
    names = [str(pid + 1) for pid, _ in here]
    listed = ", ".join(names[:-1]) + f" and {names[-1]}"
    ends = ", ".join(f"to {b}" for _, b in here)
    return f"points {listed} are not found from frame {frame + 1} ({ends})"
