"""The outline pen of the video pane: redraw the object's outline when GrabCut fails.

On a cluttered background the automatic outline can swallow the background or miss a
fin; the user then traces the object on the reference frame with a pen, finger or
mouse. One drag is one :class:`~livesketch.core.commands.SetVideoOutline` step; the next
Map Points uses the drawn outline instead of GrabCut.
"""

from __future__ import annotations

import numpy as np

from livesketch.core.commands import SetVideoOutline
from livesketch.ui.pointer import CANCEL, MOVE, PRESS, RELEASE, PointerEvent
from livesketch.ui.stroke_geometry import MIN_STEP_PX, simplify_path, smooth_path


class OutlineTool:
    """Collects a traced outline in video pixels and commits it on release.

    Parameters
    ----------
    pane : VideoPane
    push : callable
        ``push(command)`` onto the undo stack; returns True when applied.
    status : callable
        ``status(text)`` for a word to the user.
    """

    def __init__(self, pane, push, status) -> None:
        self.pane = pane
        self.push = push
        self.status = status
        self.path: list[tuple[float, float]] | None = None

    def handle(self, event: PointerEvent) -> None:
        if event.phase == CANCEL:
            self.path = None
        elif event.phase == PRESS and not event.secondary:
            self.path = [self.pane.clamp_to_frame(*self.pane.to_scene(event.pos))]
        elif event.phase in (MOVE, RELEASE) and self.path is not None:
            x, y = self.pane.clamp_to_frame(*self.pane.to_scene(event.pos))
            last = self.path[-1]
            if np.hypot(x - last[0], y - last[1]) * self.pane.zoom >= MIN_STEP_PX:
                self.path.append((x, y))
            if event.phase == RELEASE:
                self._finish()
        self.pane.update()

    def _finish(self) -> None:
        path, self.path = np.array(self.path), None
        motion = self.pane.motion()
        if motion is None:
            return
        outline = simplify_path(smooth_path(path, 2), 0.5)
        if len(outline) < 3 or _area(outline) < 25.0:
            self.status("Trace all the way around the object to draw its outline.")
            return
        if self.push(SetVideoOutline(outline, motion_id=motion.id)):
            self.status("Outline drawn: press Map Points to use it.")


def _area(points: np.ndarray) -> float:
    """Area enclosed by a closed polygon (shoelace), in square pixels."""
    x, y = points[:, 0], points[:, 1]
    return 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))
