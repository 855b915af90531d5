"""The video-tracking pane: the current frame, the control points and their trails.

It shows the model and never changes it: pointer input goes to the
:class:`~livesketch.ui.point_tool.ControlPointTool`, which asks the window for edits.
It redraws on the document's change events and on the shared frame cursor.
"""

from __future__ import annotations

import math

import numpy as np
from PySide6.QtCore import QPointF, QRectF, Qt, Signal
from PySide6.QtGui import QBrush, QColor, QFont, QImage, QPainter, QPen

from livesketch.core.document import Document
from livesketch.core.errors import VideoError
from livesketch.core.model import ControlPoint, Motion, Track
from livesketch.ui.canvas import Canvas
from livesketch.ui.outline_tool import OutlineTool
from livesketch.ui.point_display import (
    KEYFRAME,
    OCCLUDED,
    UNTRACKED,
    ShownPoint,
    label_color,
    shown_position,
)
from livesketch.ui.point_tool import ControlPointTool, PointEditor
from livesketch.ui.pointer import PointerEvent
from livesketch.ui.timeline import FrameCursor
from livesketch.ui.trails import draw_trail

#: Radius of a drawn point in screen pixels (big enough to see under a finger's edge).
POINT_RADIUS = 9.0
#: The selected point's ring: a bright yellow on a dark edge reads on any footage (the
#: white halo it replaces vanished on pale fur and sky).
SELECTED_RING = QColor("#ffd400")


def frame_to_qimage(frame: np.ndarray) -> QImage:
    """An (H, W, 3) uint8 RGB array as a QImage that owns its pixels."""
    frame = np.ascontiguousarray(frame)
    h, w = frame.shape[:2]
    return QImage(frame.data, w, h, frame.strides[0], QImage.Format.Format_RGB888).copy()


class VideoPane(Canvas):
    """Frame display with zoom and pan, the control points and their trails."""

    selection_changed = Signal(object)  # point id or None
    frame_painted = Signal(int)

    def __init__(self, document: Document, cursor: FrameCursor, editor: PointEditor,
                 parent=None) -> None:
        super().__init__(parent)
        self.document = document
        self.cursor = cursor
        self.tool = ControlPointTool(self, editor)
        self.outline_tool: OutlineTool | None = None  # set while the outline pen is on
        self.video_outline: np.ndarray | None = None  # the mapping's outline, to show
        self.video = None
        self.empty_text = "No video yet.\nChoose File ▸ New Project… or drop a video here."
        self.selected: int | None = None
        self.marked: set[int] = set()  # the points of the note the user clicked
        self.hovered: int | None = None
        self.preview_tracks: dict[int, Track] = {}
        self._image: QImage | None = None
        self._image_frame = -1
        self._unsubscribe = None
        cursor.changed.connect(self._frame_changed)
        self.set_document(document)

    # -------------------------------------------------------------- model wiring
    def set_document(self, document: Document) -> None:
        if self._unsubscribe is not None:
            self._unsubscribe()
        self.document = document
        self.selected = None
        self.preview_tracks = {}
        self._unsubscribe = document.events.subscribe(
            self._model_changed, ("project", "motions", "points", "keyframes", "tracks"))
        self.update()

    def _model_changed(self, event) -> None:
        motion = self.motion()
        if self.selected is not None and (
                motion is None or all(p.id != self.selected for p in motion.points)):
            self.select(None)
        self.update()

    def motion(self) -> Motion | None:
        motions = self.document.project.motions
        return motions[0] if motions else None

    def set_video(self, video) -> None:
        """Show ``video`` (a VideoSource) or nothing (None)."""
        self.video = video
        self._image = None
        self._image_frame = -1
        if video is None:
            self.set_scene_size(0, 0)
        else:
            self.set_scene_size(video.width, video.height)
        self.update()

    @property
    def frame(self) -> int:
        return self.cursor.frame

    def has_frame(self) -> bool:
        return self.video is not None

    def _frame_changed(self, frame: int) -> None:
        self.update()

    def _current_image(self) -> QImage | None:
        if self.video is None:
            return None
        frame = self.cursor.frame
        if frame != self._image_frame:
            try:
                self._image = frame_to_qimage(self.video.frame(frame))
            except (VideoError, IndexError) as exc:
                self._image = None
                self.empty_text = f"This frame could not be shown:\n{exc}"
            self._image_frame = frame
        return self._image

    # -------------------------------------------------------------- geometry helpers
    def inside_frame(self, x: float, y: float) -> bool:
        r = self.scene_rect()
        return self.has_scene() and r.left() <= x <= r.right() and r.top() <= y <= r.bottom()

    def clamp_to_frame(self, x: float, y: float) -> tuple[float, float]:
        if not self.has_scene():
            return x, y
        r = self.scene_rect()
        return (min(max(x, 0.0), r.right() - 0.5), min(max(y, 0.0), r.bottom() - 0.5))

    def _points(self) -> list[ControlPoint]:
        motion = self.motion()
        return [] if motion is None else motion.points

    def shown_point(self, point_id: int) -> ShownPoint:
        return self._shown(next(p for p in self._points() if p.id == point_id))

    def _shown(self, point: ControlPoint) -> ShownPoint:
        return shown_position(point, self.cursor.frame, self.preview_tracks.get(point.id))

    def point_at(self, pos: QPointF, radius: float) -> int | None:
        """The point nearest ``pos`` (widget px) within ``radius`` screen px, or None."""
        best, best_d = None, radius + POINT_RADIUS
        for p in self._points():
            shown = self._shown(p)
            w = self.to_widget(shown.x, shown.y)
            d = math.hypot(w.x() - pos.x(), w.y() - pos.y())
            if d <= best_d:
                best, best_d = p.id, d
        return best

    def mark(self, point_ids) -> None:
        """Select the first of ``point_ids`` and ring them all (a note's points)."""
        ids = [i for i in point_ids if any(p.id == i for p in self._points())]
        self.select(ids[0] if ids else None)
        self.marked = set(ids)
        self.update()

    def select(self, point_id: int | None) -> None:
        if point_id not in self.marked:
            self.marked = set()
        if point_id != self.selected:
            self.selected = point_id
            self.selection_changed.emit(point_id)
            self.update()

    def hover(self, pos: QPointF, radius: float) -> None:
        hit = self.point_at(pos, radius) if self.has_frame() else None
        if hit != self.hovered:
            self.hovered = hit
            self.setCursor(Qt.CursorShape.PointingHandCursor if hit is not None
                           else Qt.CursorShape.CrossCursor)
            self.update()

    def pointer_event(self, event: PointerEvent) -> None:
        if self.outline_tool is not None:
            self.outline_tool.handle(event)
        else:
            self.tool.handle(event)

    def set_outline_tool(self, tool: OutlineTool | None) -> None:
        """Switch the outline pen on (a tool) or off (None)."""
        self.outline_tool = tool
        self.update()

    def _paint_outline(self, painter: QPainter) -> None:
        motion = self.motion()
        drawn = motion.outline if motion is not None else None
        shown = drawn if drawn is not None else self.video_outline
        if self.outline_tool is None and self.video_outline is None and drawn is None:
            return
        if shown is not None and self.cursor.frame == self.document.project.reference_frame:
            pen = QPen(QColor("#ff8c00"), 2.0 / max(self.zoom, 1e-6),
                       Qt.PenStyle.SolidLine if drawn is not None else Qt.PenStyle.DashLine)
            painter.setPen(pen)
            painter.setBrush(Qt.BrushStyle.NoBrush)
            painter.drawPolygon([QPointF(float(x), float(y)) for x, y in shown])
        path = self.outline_tool.path if self.outline_tool is not None else None
        if path and len(path) > 1:
            painter.setPen(QPen(QColor("#ffea00"), 3.0 / max(self.zoom, 1e-6)))
            painter.drawPolyline([QPointF(x, y) for x, y in path])

    # -------------------------------------------------------------- painting
    def paintEvent(self, event) -> None:  # noqa: N802 - Qt's name
        super().paintEvent(event)
        self.frame_painted.emit(self._image_frame)

    def paint_scene(self, painter: QPainter) -> None:
        image = self._current_image()
        if image is not None:
            painter.setRenderHint(QPainter.RenderHint.SmoothPixmapTransform, self.zoom < 2)
            painter.drawImage(self.scene_rect(), image)
        if self.video is None:
            return  # no frame to lay the trails on (a project opened without its video)
        frame = self.cursor.frame
        for p in self._points():
            track = self.preview_tracks.get(p.id, p.track)
            if track is not None:
                draw_trail(painter, track.positions, track.visible, frame, QColor(p.color),
                           self.zoom)
        self._paint_outline(painter)

    def paint_overlay(self, painter: QPainter) -> None:
        if self.video is None or self._image is None:
            painter.setPen(QColor("#d0d0d0"))
            painter.setFont(QFont(painter.font().family(), 13))
            painter.drawText(self.rect(), Qt.AlignmentFlag.AlignCenter, self.empty_text)
            if self.video is None:
                return
        drag = self.tool.drag
        font = QFont(painter.font())
        font.setBold(True)
        font.setPointSizeF(9.5)
        painter.setFont(font)
        for p in self._points():
            shown = self._shown(p)
            x, y = shown.x, shown.y
            if drag is not None and drag.point_id == p.id and drag.moved:
                x, y = drag.x, drag.y
            self._draw_point(painter, p, self.to_widget(x, y), shown.state)
        if drag is not None and drag.point_id is None:
            ghost = ControlPoint(self.motion().next_point_id()) if self.motion() else None
            if ghost is not None:
                self._draw_point(painter, ghost, self.to_widget(drag.x, drag.y), KEYFRAME)

    def hint_text(self) -> str:
        """One line telling a newcomer what to do next, from what the project holds."""
        points = self._points()
        if self.video is None:
            return ""
        if self.outline_tool is not None:
            return ("Outline pen: trace around the object on this frame (the reference "
                    "frame); then Map Points.")
        if self.selected is not None and any(p.id == self.selected for p in points):
            p = next(p for p in points if p.id == self.selected)
            # "Point 12 “Point 12”" said the default name twice.
            called = "" if p.name == f"Point {p.label}" else f" “{p.name}”"
            return (f"Point {p.label}{called} selected: drag to move, Delete removes it, "
                    "double-click renames.")
        if not points:
            return "Click (or tap) on the moving object to add control points."
        if all(p.track is None for p in points):
            return ("Add more points, then press Track All Points. Diamonds mark where you "
                    "placed a point; drag one to move it.")
        return ("Trails: solid = past, faint = future, dashed = hidden. Where a point drifts, "
                "drag it back: its whole track is re-solved.")

    def _draw_point(self, painter: QPainter, point: ControlPoint, at: QPointF,
                    state: str) -> None:
        color = QColor(point.color)
        r = POINT_RADIUS
        painter.setBrush(Qt.BrushStyle.NoBrush)
        if point.id == self.selected or point.id in self.marked:
            painter.setPen(QPen(QColor("#000000"), 6.0))
            painter.drawEllipse(at, r + 6, r + 6)
            painter.setPen(QPen(SELECTED_RING, 4.0))
            painter.drawEllipse(at, r + 6, r + 6)
        elif point.id == self.hovered:
            halo = QColor("#ffffff")
            halo.setAlphaF(0.45)
            painter.setPen(QPen(halo, 3.0))
            painter.drawEllipse(at, r + 5, r + 5)
        outline = QPen(QColor("#000000"), 1.5)
        if state in (OCCLUDED, UNTRACKED):
            outline = QPen(color, 2.0, Qt.PenStyle.DashLine)
            painter.setBrush(QBrush(QColor(0, 0, 0, 110)))
        else:
            painter.setBrush(QBrush(color))
        painter.setPen(outline)
        if state == KEYFRAME:
            # Keyframes are diamonds: the user pinned the point on this frame.
            painter.drawPolygon([at + QPointF(0, -r - 2), at + QPointF(r + 2, 0),
                                 at + QPointF(0, r + 2), at + QPointF(-r - 2, 0)])
        else:
            painter.drawEllipse(at, r, r)
        text = QColor(label_color(color.name()))
        painter.setPen(text if state != UNTRACKED else color)
        font = painter.font()
        if len(point.label) > 1:  # two digits spilled out of the marker at the full size
            small = QFont(font)
            small.setPointSizeF(font.pointSizeF() * 0.78)
            painter.setFont(small)
        painter.drawText(QRectF(at.x() - r, at.y() - r, 2 * r, 2 * r),
                         Qt.AlignmentFlag.AlignCenter, point.label)
        painter.setFont(font)
