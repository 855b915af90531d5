"""The control-point tool of the video pane.

Click (or tap) on the video adds a numbered point on the current frame; pressing on a
point selects it and dragging moves it: on any frame the drop becomes a keyframe there
(one undo step) and the point's whole trajectory is re-solved in the background, with a
live preview of the new trail while the pointer is still down. Escape, or a second
finger, cancels the drag. A double click renames; the secondary button opens the point's
menu.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

from PySide6.QtCore import QPointF

from livesketch.ui.pointer import CANCEL, MOVE, PRESS, RELEASE, PointerEvent

#: A press that moves less than this (screen px) is a click, not a drag.
DRAG_THRESHOLD = 4.0


class PointEditor(Protocol):
    """What the tool asks of the window (the window turns it into commands)."""

    def add_point(self, frame: int, x: float, y: float) -> None: ...
    def move_point(self, point_id: int, frame: int, x: float, y: float) -> None: ...
    def preview_move(self, point_id: int, frame: int, x: float, y: float) -> None: ...
    def end_preview(self) -> None: ...
    def point_tapped(self, point_id: int, distance_px: float) -> None: ...
    def rename_point(self, point_id: int) -> None: ...
    def point_menu(self, point_id: int | None, pos: QPointF) -> None: ...
    def editing_locked(self) -> bool: ...


@dataclass
class Drag:
    """A press in progress: on a point (``point_id``) or a new point (None)."""

    point_id: int | None
    press_pos: QPointF
    x: float
    y: float
    moved: bool = False


class ControlPointTool:
    """Turns pointer events on the video pane into point edits."""

    def __init__(self, pane, editor: PointEditor) -> None:
        self.pane = pane
        self.editor = editor
        self.drag: Drag | None = None

    def handle(self, event: PointerEvent) -> None:
        if event.phase == CANCEL:
            self.cancel()
            return
        if event.phase == PRESS:
            self._press(event)
        elif event.phase == MOVE:
            self._move(event)
        elif event.phase == RELEASE:
            self._release(event)

    def cancel(self) -> None:
        """Drop the drag in progress; nothing is changed."""
        if self.drag is not None:
            self.drag = None
            self.editor.end_preview()
            self.pane.update()

    def _press(self, event: PointerEvent) -> None:
        hit = self.pane.point_at(event.pos, event.hit_radius)
        if event.secondary:
            if hit is not None:
                self.pane.select(hit)
            self.editor.point_menu(hit, event.pos)
            return
        if event.double and hit is not None:
            self.drag = None
            self.editor.rename_point(hit)
            return
        if self.editor.editing_locked() or not self.pane.has_frame():
            if hit is not None:
                self.pane.select(hit)
            return
        x, y = self.pane.to_scene(event.pos)
        if hit is None:
            if not self.pane.inside_frame(x, y):
                self.pane.select(None)
                return
            self.drag = Drag(None, QPointF(event.pos), *self.pane.clamp_to_frame(x, y))
        else:
            self.pane.select(hit)
            shown = self.pane.shown_point(hit)
            self.drag = Drag(hit, QPointF(event.pos), shown.x, shown.y)
            self._grab_offset = (shown.x - x, shown.y - y)
        self.pane.update()

    def _move(self, event: PointerEvent) -> None:
        drag = self.drag
        if drag is None:
            self.pane.hover(event.pos, event.hit_radius)
            return
        d = event.pos - drag.press_pos
        if not drag.moved and math.hypot(d.x(), d.y()) < DRAG_THRESHOLD:
            return
        drag.moved = True
        x, y = self.pane.to_scene(event.pos)
        if drag.point_id is not None:
            # Keep the grab offset, so the point does not jump under a fat finger.
            x, y = x + self._grab_offset[0], y + self._grab_offset[1]
        drag.x, drag.y = self.pane.clamp_to_frame(x, y)
        if drag.point_id is not None:
            self.editor.preview_move(drag.point_id, self.pane.frame, drag.x, drag.y)
        self.pane.update()

    def _release(self, event: PointerEvent) -> None:
        drag, self.drag = self.drag, None
        if drag is None:
            return
        frame = self.pane.frame
        if drag.point_id is None:
            self.editor.add_point(frame, drag.x, drag.y)
        elif drag.moved:
            self.editor.move_point(drag.point_id, frame, drag.x, drag.y)
        else:
            self.editor.end_preview()
            # A tap beside a point selects it rather than adding one: say so, or the
            # user taps again and again wondering where the new point went.
            shown = self.pane.to_widget(drag.x, drag.y)
            self.editor.point_tapped(drag.point_id, math.hypot(shown.x() - drag.press_pos.x(),
                                                               shown.y() - drag.press_pos.y()))
        self.pane.update()
