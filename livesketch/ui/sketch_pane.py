"""The sketch-transfer pane: the drawing, its tools, the mapped points and the live preview.

In *edit* view it shows the drawing at rest as the tools see it: rigid strokes green,
decoration strokes grey and dashed, layers in their colours while the layer brush is on,
selected strokes with a halo; the mapped control points carry the same numbers and
colours as in the video pane, pins are squares and joints blue circles. The points tool
also shows the two outlines the mapping matched (the video object's, brought onto the
drawing by the mapping's similarity, and the drawing's own).

In *preview* view it paints the deformed drawing of the current frame through
:func:`~livesketch.render.frame.paint_frame`, the function the exporters render with,
so what plays here is what gets exported; the mesh can be drawn over it.
"""

from __future__ import annotations

import numpy as np
from PySide6.QtCore import QLineF, QPointF, QRectF, Qt, Signal
from PySide6.QtGui import QBrush, QColor, QFont, QPainter, QPen, QPolygonF

from livesketch.core.document import Document
from livesketch.core.model import ROLE_DECORATION
from livesketch.render.colors import parse_color
from livesketch.ui.canvas import Canvas
from livesketch.ui.point_display import label_color
from livesketch.ui.pointer import PointerEvent
from livesketch.ui.sketch_tools import (
    BRUSHES,
    DECORATION,
    DRAW,
    ERASE,
    JOINT,
    LAYER,
    PIN,
    POINTS,
    RIGID,
    SELECT,
    SketchTools,
)

PAPER = QColor("#ffffff")
RIGID_COLOR = QColor("#1a9e3a")
DECORATION_COLOR = QColor("#9a9a9a")
JOINT_COLOR = QColor("#1565ff")
PIN_COLOR = QColor("#202020")
SELECT_COLOR = QColor(255, 200, 0, 150)
VIDEO_OUTLINE_COLOR = QColor("#ff8c00")
SKETCH_OUTLINE_COLOR = QColor("#00a6d6")
POINT_RADIUS = 10.0
MARK_COLOR = QColor("#ffd400")  # the video pane's selection ring
EMPTY_TEXT = ("No sketch yet.\nDraw here with the Draw tool (pen, finger or mouse),\n"
              "or choose Import Sketch… (SVG or Quick, Draw! .ndjson), or drop an SVG here.")

HINTS = {
    DRAW: "Draw: drag to draw a stroke (pen pressure sets its width). Then Map Points.",
    ERASE: "Erase: drag over strokes to delete them.",
    SELECT: "Select: drag over strokes to select them (the rigidity slider acts on them).",
    POINTS: "Points: drag a numbered point to where it belongs on the drawing.",
    RIGID: "Rigidity brush: paint over the parts that should keep their shape (green); "
           "the slider sets how stiff. [ and ] size the brush.",
    DECORATION: "Decoration brush: paint over the parts that should stay still (grey); "
                "paint again to undo it. [ and ] size the brush.",
    LAYER: "Layer brush: paint parts of the drawing into the chosen layer (each layer its "
           "own colour). [ and ] size the brush.",
    PIN: "Pin: tap to add a point that stays put; drag to move; double tap removes it.",
    JOINT: "Joints (blue) tie layers together: drag to move, tap where two layers overlap "
           "to add, double tap removes.",
}


def qcolor(text: str) -> QColor:
    try:
        r, g, b, a = parse_color(text)
    except ValueError:
        return QColor("#000000")
    return QColor(r, g, b, a)


def mesh_edges(triangles: np.ndarray) -> np.ndarray:
    """Each edge of a triangle mesh once, shape (E, 2), from its triangles (F, 3): the
    mesh overlay draws a shared edge once, in one call, instead of a polygon per triangle."""
    F = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    edges = np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1)
    return np.unique(edges, axis=0)


def _polygon(points: np.ndarray) -> QPolygonF:
    return QPolygonF([QPointF(float(x), float(y)) for x, y in np.asarray(points)])


class SketchPane(Canvas):
    """The drawing, zoomable and pannable, with the sketch tools and the preview.

    Parameters
    ----------
    document : Document
    cursor : FrameCursor, optional
        The shared timeline's frame (the preview follows it).
    sketch_flow : SketchWorkflow, optional
        Owner of the preview rig (none: edit view only).
    panel : object, optional
        The tool settings and command sink (see :class:`SketchTools`).
    """

    frame_painted = Signal(int)

    def __init__(self, document: Document, cursor=None, sketch_flow=None, panel=None,
                 parent=None) -> None:
        super().__init__(parent)
        self._unsubscribe = None
        self.cursor = cursor
        self.flow = sketch_flow
        self.tools = SketchTools(self, panel if panel is not None else _NoPanel())
        self.preview = False
        self.show_mesh = False
        self.show_outlines = True
        self.shown_frame = -1
        self.marked: set[tuple[int, int]] = set()  # (motion, point) of a note clicked
        if cursor is not None:
            cursor.changed.connect(self._frame_changed)
        self._extent: QRectF | None = None  # the animation's canvas, while previewing
        self._extent_of = -1  # the rebuild it was computed for
        self._edges_of = None  # the mesh triangles ``_edges`` were taken from
        self._edges = np.zeros((0, 2), dtype=np.int64)
        if sketch_flow is not None:
            sketch_flow.preview_changed.connect(self._preview_changed)
        self.set_document(document)

    def set_document(self, document: Document) -> None:
        if self._unsubscribe is not None:
            self._unsubscribe()
        self.document = document
        self.tools.selection = set()
        self.marked = set()
        self.tools.drag = None
        self._unsubscribe = document.events.subscribe(
            self._model_changed, ("project", "strokes", "layers", "bindings", "points", "pins",
                                  "joints"))
        self._model_changed(None)

    def _model_changed(self, event) -> None:
        sketch = self.document.project.sketch
        ids = {s.id for s in sketch.strokes}
        self.tools.selection &= ids
        if sketch.strokes or self.tools.tool == DRAW:
            self.set_scene_size(sketch.width, sketch.height)
        else:
            self.set_scene_size(0, 0)
        self.update()

    def tool_changed(self) -> None:
        self._model_changed(None)

    def _frame_changed(self, frame: int) -> None:
        if self.preview:
            self.update()

    def set_preview(self, on: bool) -> None:
        self.preview = bool(on)
        self.tools.cancel()
        self._update_extent()

    def _preview_changed(self) -> None:
        # A rebuild may send the drawing elsewhere: grow the view to it (targets and
        # rigidity changes keep the view, so sliders stay fast).
        if self.preview and self.flow.rebuilds != self._extent_of:
            self._update_extent()
        self.update()

    def _update_extent(self) -> None:
        """While previewing, show the whole canvas the export will have (it grows to hold
        a drawing that swims out of its sketch's canvas); else the sketch's canvas."""
        old = self._extent
        self._extent = None
        self._extent_of = self.flow.rebuilds if self.flow is not None else 0
        if self.preview and self.flow is not None:
            if self.flow._stale:
                self.flow.refresh()
            if self.flow.engine.ready:
                self._extent = QRectF(*self.flow.engine.extent())
        if self._extent != old and self._fitted:
            self.fit()
        self.update()

    def scene_rect(self) -> QRectF:
        if self._extent is not None:
            return QRectF(self._extent)
        # Sketch coordinates are continuous (SVG user units): the canvas starts at 0.
        sketch = self.document.project.sketch
        return QRectF(0.0, 0.0, sketch.width, sketch.height)

    def has_scene(self) -> bool:
        sketch = self.document.project.sketch
        return bool(sketch.strokes) or self.tools.tool == DRAW

    # -------------------------------------------------------------- hit tests
    def points_placed(self) -> bool:
        """Whether the bindings are the drawing's placements now (see
        :meth:`SketchWorkflow.placed`): not after a new drawing was imported."""
        return self.flow is None or self.flow.placed()

    def mark(self, keys) -> None:
        """Ring the mapped points ``(motion id, point id)`` (a note's points)."""
        self.marked = set(keys)
        self.update()

    def binding_at(self, pos: QPointF, radius: float):
        best, best_d = None, radius + POINT_RADIUS
        if not self.points_placed():
            return None  # not on this drawing: nothing to drag until Map Points
        for b in self.document.project.bindings:
            at = self.to_widget(b.x, b.y)
            d = float(np.hypot(at.x() - pos.x(), at.y() - pos.y()))
            if d <= best_d:
                best, best_d = ("binding", b.motion_id, b.point_id), d
        return best

    def pin_at(self, pos: QPointF, radius: float) -> int | None:
        best, best_d = None, radius + POINT_RADIUS
        for p in self.document.project.pins:
            at = self.to_widget(p.x, p.y)
            d = float(np.hypot(at.x() - pos.x(), at.y() - pos.y()))
            if d <= best_d:
                best, best_d = p.id, d
        return best

    def shown_joints(self) -> list[tuple[int, float, float, bool]]:
        """(id, x, y, automatic) of the joints in use: the user's, or the rig's own."""
        project = self.document.project
        if project.joints:
            return [(j.id, j.x, j.y, j.auto) for j in project.joints]
        if not project.auto_joints:
            return []
        return [(k, float(p[0]), float(p[1]), True)
                for k, (_a, _b, p) in enumerate(self.engine_joints())]

    def engine_joints(self, current: bool = False) -> list:
        """The rig's joints; ``current``: bring the rig up to date first (an edit needs
        them exact, a paint shows the last ones while a rebuild runs)."""
        if self.flow is None:
            return []
        if current and (self.flow._stale or self.flow._building is not None):
            self.flow.refresh()
        return self.flow.engine.joints()

    def layers_at(self, x: float, y: float) -> list[int]:
        return self.flow.engine.layers_at(x, y) if self.flow is not None else []

    def joint_at(self, pos: QPointF, radius: float):
        best, best_d = None, radius + POINT_RADIUS
        for jid, x, y, _auto in self.shown_joints():
            at = self.to_widget(x, y)
            d = float(np.hypot(at.x() - pos.x(), at.y() - pos.y()))
            if d <= best_d:
                best, best_d = ("joint", jid), d
        return best

    def pointer_event(self, event: PointerEvent) -> None:
        if self.preview:
            if event.phase == "press" and not event.secondary:
                self.tools.panel.status("The preview is playing: switch Preview off to edit.")
            return
        self.tools.handle(event)

    # -------------------------------------------------------------- painting
    def paintEvent(self, event) -> None:  # noqa: N802 - Qt's name
        super().paintEvent(event)
        self.frame_painted.emit(self.shown_frame)

    def paint_scene(self, painter: QPainter) -> None:
        sketch = self.document.project.sketch
        if not sketch.strokes and self.tools.tool != DRAW:
            return
        painter.fillRect(self.scene_rect(), PAPER)
        self.shown_frame = -1
        if self.preview and self.flow is not None and self.cursor is not None:
            t = self.flow.animation_frame(self.cursor.frame)
            if t is not None:
                if self._extent is not None:  # where the sketch's own canvas was
                    painter.setPen(QPen(QColor(0, 0, 0, 40), 0, Qt.PenStyle.DashLine))
                    painter.setBrush(Qt.BrushStyle.NoBrush)
                    sketch = self.document.project.sketch
                    painter.drawRect(QRectF(0, 0, sketch.width, sketch.height))
                self._paint_preview(painter, t)
                return
        self._paint_rest(painter)
        if self.tools.tool == POINTS and self.show_outlines:
            self._paint_outlines(painter)
        drag = self.tools.drag
        if drag is not None and len(drag.path) > 1 and drag.tool in (DRAW, ERASE, SELECT, RIGID,
                                                                      DECORATION, LAYER):
            self._paint_drag(painter, drag)

    def _paint_preview(self, painter: QPainter, t: int) -> None:
        from livesketch.render.frame import paint_frame

        g = self.flow.engine.geometry
        paint_frame(painter, g, t)
        self.shown_frame = t
        if self.show_mesh and len(g.mesh_triangles):
            pen = QPen(QColor(30, 110, 220, 120), 0)
            painter.setPen(pen)
            painter.setBrush(Qt.BrushStyle.NoBrush)
            if self._edges_of is not g.mesh_triangles:  # the mesh's edges, once per rig
                self._edges_of = g.mesh_triangles
                self._edges = mesh_edges(g.mesh_triangles)
            ends = g.mesh_frames[t][self._edges].reshape(-1, 4)  # (E, 4): x0, y0, x1, y1
            painter.drawLines([QLineF(*row) for row in ends.tolist()])

    def _stroke_pen(self, stroke, layer_colors: dict) -> QPen:
        tool = self.tools.tool
        color = qcolor(stroke.color)
        style = Qt.PenStyle.SolidLine
        if stroke.role == ROLE_DECORATION:
            color = DECORATION_COLOR
            style = Qt.PenStyle.DashLine
        elif stroke.rigidity > 1.0:
            color = RIGID_COLOR
        # The layer brush and the joint tool are about layers: their colours come first.
        if tool == LAYER or len(layer_colors) > 1 and tool == JOINT:
            color = QColor(layer_colors.get(stroke.layer_id, "#000000"))
        pen = QPen(color, stroke.width, style)
        pen.setCapStyle(Qt.PenCapStyle.RoundCap)
        pen.setJoinStyle(Qt.PenJoinStyle.RoundJoin)
        return pen

    def _paint_rest(self, painter: QPainter) -> None:
        sketch = self.document.project.sketch
        order = {layer.id: layer.z for layer in sketch.layers}
        layer_colors = {layer.id: layer.color for layer in sketch.layers}
        selection = self.tools.selection
        for stroke in sorted(sketch.strokes, key=lambda s: order.get(s.layer_id, 0)):
            polygon = _polygon(stroke.points)
            if stroke.id in selection:
                halo = QPen(SELECT_COLOR, stroke.width + 8 / max(self.zoom, 1e-6))
                halo.setCapStyle(Qt.PenCapStyle.RoundCap)
                painter.setPen(halo)
                painter.drawPolyline(polygon)
            painter.setPen(self._stroke_pen(stroke, layer_colors))
            painter.setBrush(Qt.BrushStyle.NoBrush)
            if len(stroke.points) == 1:
                painter.drawPoint(polygon[0])
            elif stroke.closed:
                painter.drawPolygon(polygon)
            else:
                painter.drawPolyline(polygon)

    def _paint_outlines(self, painter: QPainter) -> None:
        if self.flow is None:
            return
        for t in self.flow.engine.transfers.values():
            sim = t.mapping.similarity
            video = t.video_outline.contour @ sim.linear.T + sim.translation
            pen = QPen(VIDEO_OUTLINE_COLOR, 0, Qt.PenStyle.DashLine)
            pen.setWidthF(2.0 / max(self.zoom, 1e-6))
            painter.setPen(pen)
            painter.drawPolygon(_polygon(video))
            pen = QPen(SKETCH_OUTLINE_COLOR, 2.0 / max(self.zoom, 1e-6))
            painter.setPen(pen)
            painter.drawPolygon(_polygon(t.sketch_outline))

    def _paint_drag(self, painter: QPainter, drag) -> None:
        panel = self.tools.panel
        if drag.tool == DRAW:
            pen = QPen(qcolor(panel.color), panel.width)
        else:
            color = {ERASE: QColor(220, 40, 40, 90), RIGID: QColor(26, 158, 58, 90),
                     LAYER: QColor(layer_color(self.document, panel.layer_id))}.get(
                         drag.tool, QColor(120, 120, 120, 90))
            if drag.tool == LAYER:
                color.setAlpha(90)
            pen = QPen(color, 2 * drag.radius_px / max(self.zoom, 1e-6))
        pen.setCapStyle(Qt.PenCapStyle.RoundCap)
        pen.setJoinStyle(Qt.PenJoinStyle.RoundJoin)
        painter.setPen(pen)
        painter.drawPolyline(_polygon(np.array(drag.path)))

    def keyPressEvent(self, event) -> None:  # noqa: N802 - Qt's name
        # [ and ] size the brush, as in most paint programs
        step = {Qt.Key.Key_BracketLeft: 1 / 1.25, Qt.Key.Key_BracketRight: 1.25}.get(
            Qt.Key(event.key()))
        if step is not None and self.tools.tool in BRUSHES:
            self.tools.set_brush_px(self.tools.brush_px * step)
            return
        super().keyPressEvent(event)

    def leaveEvent(self, event) -> None:  # noqa: N802 - Qt's name
        self.tools.hover = None  # no brush circle where the pointer is not
        self.update()
        super().leaveEvent(event)

    def _paint_brush_circle(self, painter: QPainter) -> None:
        """The brush's reach, in screen pixels: what a dab here would paint."""
        tools = self.tools
        if self.preview or tools.tool not in BRUSHES:
            return
        drag = tools.drag
        if drag is not None:
            at, r = self.to_widget(*drag.path[-1]), drag.radius_px
        elif tools.hover is not None:
            at, r = tools.hover, tools.brush_px
        else:
            return
        painter.setBrush(Qt.BrushStyle.NoBrush)
        for color, width in ((QColor(255, 255, 255, 200), 3.5), (QColor(0, 0, 0, 220), 1.5)):
            painter.setPen(QPen(color, width))
            painter.drawEllipse(QPointF(at), r, r)

    def paint_overlay(self, painter: QPainter) -> None:
        self._paint_brush_circle(painter)
        project = self.document.project
        if not project.sketch.strokes:
            # On the dark background, or on the paper the Draw tool shows.
            painter.setPen(QColor("#d0d0d0") if not self.has_scene() else QColor("#707070"))
            painter.setFont(QFont(painter.font().family(), 13))
            # Wrapped inside a margin: a narrow pane cut the long lines at both sides.
            painter.drawText(self.rect().adjusted(16, 0, -16, 0),
                             Qt.AlignmentFlag.AlignCenter | Qt.TextFlag.TextWordWrap,
                             EMPTY_TEXT)
            if self.tools.drag is None:
                return
        font = QFont(painter.font())
        font.setBold(True)
        painter.setFont(font)
        drag = self.tools.drag
        if not self.preview:
            for jid, x, y, auto in self.shown_joints():
                if drag is not None and drag.target == ("joint", jid) and drag.moved:
                    x, y = drag.path[-1]
                at = self.to_widget(x, y)
                painter.setPen(QPen(JOINT_COLOR, 3.0, Qt.PenStyle.DashLine if auto
                                    else Qt.PenStyle.SolidLine))
                painter.setBrush(QColor(21, 101, 255, 60))
                painter.drawEllipse(at, POINT_RADIUS + 2, POINT_RADIUS + 2)
            for pin in project.pins:
                x, y = pin.x, pin.y
                if drag is not None and drag.target == ("pin", pin.id) and drag.moved:
                    x, y = drag.path[-1]
                at = self.to_widget(x, y)
                painter.setPen(QPen(QColor("#ffffff"), 2))
                painter.setBrush(PIN_COLOR)
                painter.drawRect(QRectF(at.x() - 7, at.y() - 7, 14, 14))
            if drag is not None and drag.tool == PIN and drag.target is None:
                at = self.to_widget(*drag.path[-1])
                painter.setPen(QPen(QColor("#ffffff"), 2))
                painter.setBrush(QColor(32, 32, 32, 120))
                painter.drawRect(QRectF(at.x() - 7, at.y() - 7, 14, 14))
        self._paint_points(painter)

    def _paint_points(self, painter: QPainter) -> None:
        project = self.document.project
        if not self.points_placed():
            return  # placed on a drawing no longer shown: Map Points places them anew
        colors = {(m.id, p.id): (p.color, p.label) for m in project.motions for p in m.points}
        drag = self.tools.drag
        targets = None
        if self.preview and self.shown_frame >= 0:
            # The keys were recorded with the targets: no per-paint lookup of the bindings.
            engine = self.flow.engine
            targets = engine.targets[self.shown_frame]
            where = dict(zip(engine.target_keys, targets, strict=False))
        for b in project.bindings:
            color, label = colors.get((b.motion_id, b.point_id), ("#808080", "?"))
            x, y = b.x, b.y
            if targets is not None:
                x, y = where.get((b.motion_id, b.point_id), (x, y))
            elif drag is not None and drag.target == ("binding", b.motion_id, b.point_id):
                x, y = drag.path[-1]
            at = self.to_widget(x, y)
            r = POINT_RADIUS * (0.7 if self.preview else 1.0)
            if (b.motion_id, b.point_id) in self.marked:
                painter.setBrush(Qt.BrushStyle.NoBrush)
                painter.setPen(QPen(QColor("#000000"), 6.0))
                painter.drawEllipse(at, r + 5, r + 5)
                painter.setPen(QPen(MARK_COLOR, 4.0))
                painter.drawEllipse(at, r + 5, r + 5)
            painter.setPen(QPen(QColor("#000000"), 1.5))
            painter.setBrush(QBrush(QColor(color)))
            painter.drawEllipse(at, r, r)
            painter.setPen(QColor(label_color(QColor(color).name())))
            painter.drawText(QRectF(at.x() - r, at.y() - r, 2 * r, 2 * r),
                             Qt.AlignmentFlag.AlignCenter, label)

    def hint_text(self) -> str:
        """One line telling a newcomer what to do next."""
        project = self.document.project
        if self.preview:
            if self.flow is not None and not self.flow.engine.ready:
                return self.flow.engine.message
            return "Preview: press Play (or drag the timeline). Switch Preview off to edit."
        if project.sketch.strokes and (not project.bindings or not self.points_placed()):
            blocked = self.flow.can_map() if self.flow is not None else ""
            if blocked:
                return blocked
            return "Press Map Points to place the video's points on the drawing."
        if self.tools.tool == POINTS and self.flow is not None and self.flow.notes:
            # The notes themselves are in the Notes list (they covered the drawing here).
            n = len(self.flow.notes)
            return (f"{HINTS[POINTS]} {n} note{'s' if n > 1 else ''} on this mapping: see "
                    "Notes (View ▸ Notes, or the Notes button below).")
        return HINTS.get(self.tools.tool, "")


def layer_color(document: Document, layer_id: int) -> str:
    try:
        return document.project.sketch.layer(layer_id).color
    except KeyError:
        return "#808080"


class _NoPanel:
    """Tool settings for a pane shown without its tool panel (read-only use)."""

    color = "#000000"
    width = 3.0
    rigidity = 5.0
    layer_id = 0

    def push(self, *commands, text: str = "") -> bool:
        return False

    def status(self, text: str) -> None:
        pass

    def selection_changed(self, ids) -> None:
        pass
