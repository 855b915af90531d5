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


def label_color(fill: str) -> str:
    """Black or white digits, whichever contrasts more with a ``#rrggbb`` fill (WCAG 2
    relative luminance: HSL lightness put white digits on the light lime of point 8)."""
    rgb = [int(fill[i:i + 2], 16) / 255.0 for i in (1, 3, 5)]
    lin = [c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4 for c in rgb]
    luminance = 0.2126 * lin[0] + 0.7152 * lin[1] + 0.0722 * lin[2]
    # Contrast with black (L + 0.05) / 0.05 beats contrast with white 1.05 / (L + 0.05)
    # above L = 0.179.
    return "#000000" if (luminance + 0.05) ** 2 > 1.05 * 0.05 else "#ffffff"
