"""Where a control point is shown on a frame, and how (plain Python, testable headless)."""

from __future__ import annotations

from dataclasses import dataclass

from livesketch.core.model import ControlPoint, Track

KEYFRAME = "keyframe"    # the user placed it on this frame
TRACKED = "tracked"      # the tracker put it here
OCCLUDED = "occluded"    # hidden on this frame; the position is interpolated
UNTRACKED = "untracked"  # not tracked yet: shown where its nearest keyframe is


@dataclass(frozen=True)
class ShownPoint:
    point_id: int
    x: float
    y: float
    state: str


def shown_position(point: ControlPoint, frame: int, track: Track | None = None) -> ShownPoint:
    """The point's position and state on ``frame``.

    Parameters
    ----------
    point : ControlPoint
    frame : int
    track : Track, optional
        A track to show instead of ``point.track`` (a live preview during a drag).
    """
    key = point.keyframes.get(frame)
    if key is not None:
        return ShownPoint(point.id, key.x, key.y, KEYFRAME)
    track = point.track if track is None else track
    if track is not None and 0 <= frame < len(track.positions):
        x, y = track.positions[frame]
        return ShownPoint(point.id, float(x), float(y),
                          TRACKED if track.visible[frame] else OCCLUDED)
    nearest = min(point.keyframes.values(), key=lambda k: (abs(k.frame - frame), k.frame))
    return ShownPoint(point.id, nearest.x, nearest.y, UNTRACKED)
