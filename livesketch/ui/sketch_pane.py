"""The sketch-transfer pane: the drawing and where the control points sit on it.

In this part of the app it shows the project's strokes and mapped points read-only
(the sketch tools, point mapping and the live preview of the animation come with the
second app issue); with no sketch it says how to get one.
"""

from __future__ import annotations

from PySide6.QtCore import QPointF, QRectF, Qt
from PySide6.QtGui import QBrush, QColor, QFont, QPainter, QPen, QPolygonF

from livesketch.core.document import Document
from livesketch.render.colors import parse_color
from livesketch.ui.canvas import Canvas

PAPER = QColor("#ffffff")
EMPTY_TEXT = ("No sketch yet.\nChoose File ▸ Import Sketch… (an SVG drawing)\n"
              "or drop an SVG file here.")


def _qcolor(text: str) -> QColor:
    try:
        r, g, b, a = parse_color(text)
    except ValueError:
        return QColor("#000000")
    return QColor(r, g, b, a)


class SketchPane(Canvas):
    """The drawing, zoomable and pannable, redrawn on stroke and binding changes."""

    def __init__(self, document: Document, parent=None) -> None:
        super().__init__(parent)
        self._unsubscribe = None
        self.set_document(document)

    def set_document(self, document: Document) -> None:
        if self._unsubscribe is not None:
            self._unsubscribe()
        self.document = document
        self._unsubscribe = document.events.subscribe(
            self._model_changed, ("project", "strokes", "layers", "bindings", "points"))
        self._model_changed(None)

    def _model_changed(self, event) -> None:
        sketch = self.document.project.sketch
        if sketch.strokes:
            self.set_scene_size(sketch.width, sketch.height)
        else:
            self.set_scene_size(0, 0)
        self.update()

    def scene_rect(self) -> QRectF:
        # Sketch coordinates are continuous (SVG user units): the canvas starts at 0.
        sketch = self.document.project.sketch
        return QRectF(0.0, 0.0, sketch.width, sketch.height)

    def paint_scene(self, painter: QPainter) -> None:
        sketch = self.document.project.sketch
        if not sketch.strokes:
            return
        painter.fillRect(self.scene_rect(), PAPER)
        order = {layer.id: layer.z for layer in sketch.layers}
        for stroke in sorted(sketch.strokes, key=lambda s: order.get(s.layer_id, 0)):
            pen = QPen(_qcolor(stroke.color), stroke.width)
            pen.setCapStyle(Qt.PenCapStyle.RoundCap)
            pen.setJoinStyle(Qt.PenJoinStyle.RoundJoin)
            painter.setPen(pen)
            polygon = QPolygonF([QPointF(x, y) for x, y in stroke.points])
            if stroke.closed:
                painter.setBrush(Qt.BrushStyle.NoBrush)
                painter.drawPolygon(polygon)
            else:
                painter.drawPolyline(polygon)

    def paint_overlay(self, painter: QPainter) -> None:
        project = self.document.project
        if not project.sketch.strokes:
            painter.setPen(QColor("#d0d0d0"))
            painter.setFont(QFont(painter.font().family(), 13))
            painter.drawText(self.rect(), Qt.AlignmentFlag.AlignCenter, EMPTY_TEXT)
            return
        colors = {(m.id, p.id): (p.color, p.label) for m in project.motions for p in m.points}
        font = QFont(painter.font())
        font.setBold(True)
        painter.setFont(font)
        for b in project.bindings:
            color, label = colors.get((b.motion_id, b.point_id), ("#808080", "?"))
            at = self.to_widget(b.x, b.y)
            painter.setPen(QPen(QColor("#000000"), 1.5))
            painter.setBrush(QBrush(QColor(color)))
            painter.drawEllipse(at, 9.0, 9.0)
            painter.setPen(QColor("#ffffff"))
            painter.drawText(QRectF(at.x() - 9, at.y() - 9, 18, 18),
                             Qt.AlignmentFlag.AlignCenter, label)
