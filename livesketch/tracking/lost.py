"""Where a track says its point was not found: the stretches worth a user's look.

A frame reported hidden is one the evidence does not vouch for (see
:mod:`livesketch.tracking.visibility`): the point was covered, or the tracker lost it,
and its position there is estimated (carried by its neighbours, or the path's own),
not seen. On the hand-labelled DAVIS joints (``benchmarks/bench_tracking.py``, default
tracker, one keyframe per joint) 68 of 86 labels on hidden frames (dog) and 103 of 119
(horsejump-high) lie outside the PCK-T radius, against 28 of 85 and 0 of 30 of those on
frames reported visible: the hidden stretches are where a drag is most likely needed,
so the app lists them (the Notes) and ``livesketch track`` prints them.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from livesketch.tracking.runs import true_runs

#: Fewer hidden frames in a row are not named: a blink of an occlusion, or a frame or
#: two the check could not vouch for, is not worth a look (a fifth of a second at 24 fps).
LOST_FRAMES = 5


def hidden_stretches(visible: np.ndarray, min_frames: int = 1) -> list[tuple[int, int]]:
    """Runs of hidden frames of one track, in order.

    Parameters
    ----------
    visible : ndarray of bool, shape (T,)
    min_frames : int
        Shorter runs are left out.

    Returns
    -------
    stretches : list of (start, stop)
        Frames ``start .. stop - 1`` hidden, ``stop - start >= min_frames``.
    """
    return [(a, b) for a, b in true_runs(~np.asarray(visible, dtype=bool))
            if b - a >= min_frames]


class Lost(NamedTuple):
    """A track's longest hidden stretch, frames ``start .. stop - 1`` (the first of the
    longest), with how many stretches that long it has and how many frames in all it is
    hidden on."""

    start: int
    stop: int
    stretches: int
    hidden: int


def longest_stretch(visible: np.ndarray, min_frames: int = LOST_FRAMES) -> Lost | None:
    """What every lost-point message names (the notes, ``livesketch info``, the status
    bar after a re-solve): the longest of :func:`hidden_stretches`, or None without one
    ``min_frames`` long."""
    runs = hidden_stretches(visible, min_frames)
    if not runs:
        return None
    a, b = max(runs, key=lambda r: r[1] - r[0])  # the first of the longest
    return Lost(a, b, len(runs), int(np.count_nonzero(~np.asarray(visible, dtype=bool))))


#: What the app's note asks the user to do (``livesketch track`` asks for a keyframe).
DRAG = "drag it where it is"


def lost_note(label: str, visible: np.ndarray, min_frames: int = LOST_FRAMES,
              advice: str = DRAG) -> tuple[str, int, int] | None:
    """The note on one point's hidden stretches, or None when it has none that long.

    Parameters
    ----------
    label : str
        How the note names the point ("4", "4 (left paw)").
    visible : ndarray of bool, shape (T,)
    min_frames : int
    advice : str
        The note's last words, after "if it is off on frame N,"; ``{frame0}`` in it
        becomes that frame counted from 0 (as the points file counts). Nothing else in
        it is read as a placeholder: a path with braces in it stays as it is.

    Returns
    -------
    note : (text, frame, length) or None
        The sentence (frames numbered from 1, as the app shows them), the frame to look
        at (0-based: the middle of the longest stretch, where one drag splits it) and
        the longest stretch's length, by which notes are ordered.
    """
    lost = longest_stretch(visible, min_frames)
    if lost is None:
        return None
    a, b = lost.start, lost.stop
    others = lost.hidden - (b - a)
    where = f"frame {a + 1}" if b - a == 1 else f"frames {a + 1} to {b}"
    more = f" (and on {others} other frame{'s' if others > 1 else ''})" if others else ""
    middle = (a + b - 1) // 2
    text = (f"control point {label} was not found on {where}{more}, where its place is "
            f"estimated: if it is off on frame {middle + 1}, "
            f"{advice.replace('{frame0}', str(middle))}")
    return text, middle, b - a
