"""The sketch side of the window: the tool bar over the sketch pane and its side panel.

:class:`SketchArea` puts the tool buttons (draw, erase, select, points, the Fig. 3
brushes, pins, joints), Map Points, Preview and Mesh above the
:class:`~livesketch.ui.sketch_pane.SketchPane`, and a panel beside it with the
drawing's colour and width, the rigidity slider, the layers, the canvas and the motion
adjustment. It is also the tools' settings and command sink (see
:class:`~livesketch.ui.sketch_tools.SketchTools`). Every button is large enough for a
finger and has a tooltip; nothing needs a keyboard, and every field takes typed values.
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np
from PySide6.QtCore import Qt, QTimer
from PySide6.QtGui import QColor
from PySide6.QtWidgets import (
    QBoxLayout,
    QButtonGroup,
    QCheckBox,
    QColorDialog,
    QComboBox,
    QDoubleSpinBox,
    QFormLayout,
    QFrame,
    QGridLayout,
    QGroupBox,
    QHBoxLayout,
    QLabel,
    QPushButton,
    QScrollArea,
    QSizePolicy,
    QSlider,
    QSpinBox,
    QToolButton,
    QVBoxLayout,
    QWidget,
)

from livesketch.core.commands import AddLayer, SetAdjustment, SetStrokeRigidity
from livesketch.core.model import MotionAdjust
from livesketch.core.project_commands import SetCanvas, SetLayerMotion
from livesketch.ui.hint_bar import with_hint_bar
from livesketch.ui.outline_tool import OutlineTool
from livesketch.ui.panel_input import typed_fields
from livesketch.ui.point_display import label_color
from livesketch.ui.sketch_pane import SketchPane
from livesketch.ui.sketch_tools import (
    DECORATION,
    DRAW,
    ERASE,
    JOINT,
    LAYER,
    PIN,
    POINTS,
    RIGID,
    SELECT,
)

TOOL_BUTTONS = (
    (DRAW, "Draw", "Draw strokes with a pen, a finger or the mouse"),
    (ERASE, "Erase", "Drag over strokes to delete them"),
    (SELECT, "Select", "Drag over strokes to select them"),
    (POINTS, "Points", "Drag the mapped control points; shows the matched outlines "
                       "(orange: video object, blue: drawing)"),
    (RIGID, "Rigid", "Rigidity brush: paint strokes that keep their shape (shown green)"),
    (DECORATION, "Decoration", "Decoration brush: paint strokes that stay still"),
    (LAYER, "Layer", "Layer brush: paint strokes into the layer chosen on the right"),
    (PIN, "Pin", "Pin points: tap to add a point that does not move"),
    (JOINT, "Joint", "Joints (blue circles) attach layers: move, add, delete"),
)
MAX_RIGIDITY = 40
ADJUST_DELAY_MS = 450
#: The side panel folds away by itself when it would leave the drawing narrower than
#: this (at 1024 x 640 it left 160 px); the Panel button brings it back.
MIN_DRAWING_PX = 260


def _finger(widget, tip: str):
    widget.setToolTip(tip)
    widget.setMinimumHeight(34)
    widget.setFocusPolicy(Qt.FocusPolicy.NoFocus)
    return widget


class SketchArea(QWidget):
    """Tool bar, sketch pane and side panel for one main window."""

    def __init__(self, window, sketch_flow, parent=None) -> None:
        super().__init__(parent)
        self.window = window
        self.flow = sketch_flow
        self.color = "#000000"
        self.width = 3.0
        self.rigidity = 5.0
        self.layer_id = 0
        self.rigidity_targets: list[int] = []
        self.last_rigidity_update_s = 0.0
        self.pane = SketchPane(window.document, window.cursor, sketch_flow, self)

        column = QVBoxLayout(self)
        column.setContentsMargins(0, 0, 0, 0)
        column.setSpacing(2)
        column.addWidget(self._action_bar())
        body = QHBoxLayout()
        body.setSpacing(2)
        # The tools scroll where the pane is shorter than their column (at 1024 x 640
        # with the Notes list open the last one was cut off).
        tools = QWidget()
        tools.setLayout(self._tool_column())
        self.tool_scroll = QScrollArea()
        self.tool_scroll.setWidget(tools)
        self.tool_scroll.setWidgetResizable(True)
        self.tool_scroll.setFrameShape(QFrame.Shape.NoFrame)
        self.tool_scroll.setHorizontalScrollBarPolicy(Qt.ScrollBarPolicy.ScrollBarAlwaysOff)
        # As wide as the buttons: a scroll bar, when one is needed, goes over their edge.
        self.tool_scroll.setFixedWidth(tools.sizeHint().width())
        body.addWidget(self.tool_scroll)
        body.addWidget(with_hint_bar(self.pane), 1)
        scroll = self.panel_scroll = QScrollArea()
        scroll.setWidgetResizable(True)
        panel = self._side_panel()
        scroll.setWidget(panel)
        scroll.setMinimumWidth(215)
        scroll.setMaximumWidth(290)
        self._wheel_filter = typed_fields(panel, scroll)
        self._narrow: bool | None = None  # the width class last seen (see resizeEvent)
        body.addWidget(scroll)
        column.addLayout(body, 1)
        self._adjust_timer = QTimer(self)
        self._adjust_timer.setSingleShot(True)
        self._adjust_timer.setInterval(ADJUST_DELAY_MS)
        self._adjust_timer.timeout.connect(self.commit_adjust)
        self._unsubscribe = None
        self._beyond_canvas: set[int] = set()  # strokes reaching past the canvas
        sketch_flow.mapping_started.connect(lambda: self.map_button.setEnabled(False))
        sketch_flow.mapping_done.connect(self._mapping_done)
        sketch_flow.transfers_changed.connect(self._show_video_outline)

    # -------------------------------------------------------------- building
    def _tool_column(self) -> QVBoxLayout:
        row = QVBoxLayout()
        row.setContentsMargins(0, 0, 0, 0)
        row.setSpacing(2)
        self.tool_group = QButtonGroup(self)
        self.tool_buttons: dict[str, QToolButton] = {}
        for tool, text, tip in TOOL_BUTTONS:
            b = _finger(QToolButton(), tip)
            b.setText(text)
            b.setCheckable(True)
            b.setMinimumWidth(78)
            self.tool_group.addButton(b)
            self.tool_buttons[tool] = b
            b.clicked.connect(lambda _c=False, t=tool: self.set_tool(t))
            row.addWidget(b)
        self.tool_buttons[DRAW].setChecked(True)
        row.addStretch(1)
        return row

    def _action_bar(self) -> QWidget:
        """The buttons over the pane, on one row, or two where the area is narrow (one
        row of them held the area, and the drawing, at 650 px on a 1024 px screen)."""
        bar = QWidget()
        self._action_rows = QBoxLayout(QBoxLayout.Direction.LeftToRight, bar)
        self._action_rows.setContentsMargins(0, 0, 0, 0)
        self._action_rows.setSpacing(4)
        first, second = self._action_row()
        self._action_rows.addLayout(first)
        self._action_rows.addLayout(second, 1)
        bar.setSizePolicy(QSizePolicy.Policy.Ignored, QSizePolicy.Policy.Preferred)
        return bar

    def _action_row(self) -> tuple[QHBoxLayout, QHBoxLayout]:
        row, rest = QHBoxLayout(), QHBoxLayout()
        row.setSpacing(4)
        rest.setSpacing(4)
        self.import_button = _finger(QPushButton("Import Sketch…"),
                                     "Import an SVG drawing or a Quick, Draw! .ndjson file")
        self.import_button.clicked.connect(lambda: self.window.projects.import_sketch())
        self.map_button = _finger(QPushButton("Map Points"),
                                  "Place the tracked video points onto the drawing by "
                                  "matching the object's outline with the drawing's")
        self.map_button.clicked.connect(lambda: self.flow.map_points())
        self.other_match_button = _finger(
            QPushButton("Other Match"),
            "The drawing's outline matched the video about as well mirrored as not: map "
            "the points again with the other of the two matches")
        self.other_match_button.clicked.connect(lambda: self.flow.map_points(other_match=True))
        self.other_match_button.hide()
        self.preview_box = _finger(QCheckBox("Preview"),
                                   "Show the drawing moving with the video (follows the "
                                   "timeline: press Play)")
        self.preview_box.toggled.connect(self.set_preview)
        self.mesh_box = _finger(QCheckBox("Mesh"), "Draw the deformation mesh over the preview")
        self.mesh_box.toggled.connect(self._show_mesh)
        self.outline_button = _finger(QPushButton("Outline Pen"),
                                      "When the matched outline (orange) is wrong: trace the "
                                      "object on the video yourself, then Map Points again")
        self.outline_button.setCheckable(True)
        self.outline_button.toggled.connect(self.set_outline_pen)
        self.export_button = _finger(QPushButton("Export…"),
                                     "Save the animation as GIF, SVG, MP4, Lottie, PNG frames")
        self.export_button.clicked.connect(lambda: self.window.open_export_dialog())
        self.panel_button = _finger(QToolButton(), "Show or hide the panel of settings "
                                                    "(pen, rigidity, layers, motion, canvas)")
        self.panel_button.setText("Panel")
        self.panel_button.setCheckable(True)
        self.panel_button.setChecked(True)
        self.panel_button.toggled.connect(self.show_panel)
        for w in (self.import_button, self.map_button, self.other_match_button,
                  self.outline_button):
            row.addWidget(w)
        for w in (self.preview_box, self.mesh_box):
            rest.addWidget(w)
        rest.addStretch(1)
        rest.addWidget(self.export_button)
        rest.addWidget(self.panel_button)
        return row, rest

    def show_panel(self, on: bool) -> None:
        """Show or fold away the side panel (the drawing gets its width)."""
        if self.panel_button.isChecked() != on:
            self.panel_button.setChecked(on)  # comes back here through toggled
            return
        self.panel_scroll.setVisible(on)

    def resizeEvent(self, event) -> None:  # noqa: N802 - Qt's name
        # On a small screen the panel gives way to the drawing, as docked panels do in
        # drawing apps; crossing back opens it again. The button overrides either way.
        width = event.size().width()
        aside = self.panel_scroll.sizeHint().width() + self.tool_scroll.width()
        narrow = width - aside < MIN_DRAWING_PX
        if narrow != self._narrow:
            self._narrow = narrow
            self.show_panel(not narrow)
        rows = self._action_rows
        one_row = sum(rows.itemAt(i).layout().sizeHint().width() for i in range(rows.count()))
        rows.setDirection(QBoxLayout.Direction.LeftToRight if width >= one_row + 8
                          else QBoxLayout.Direction.TopToBottom)
        super().resizeEvent(event)

    def _side_panel(self) -> QWidget:
        panel = QWidget()
        column = QVBoxLayout(panel)
        column.setContentsMargins(4, 4, 4, 4)

        pen = QGroupBox("Pen")
        form = QFormLayout(pen)
        self.color_button = _finger(QPushButton(), "Colour of new strokes")
        self.color_button.clicked.connect(self.pick_color)
        self._show_color()
        self.width_spin = _finger(QDoubleSpinBox(), "Width of new strokes at full pen pressure")
        self.width_spin.setRange(0.5, 40.0)
        self.width_spin.setSingleStep(0.5)
        self.width_spin.setValue(self.width)
        self.width_spin.valueChanged.connect(lambda v: setattr(self, "width", float(v)))
        form.addRow("Colour", self.color_button)
        form.addRow("Width", self.width_spin)
        column.addWidget(pen)

        rigid = QGroupBox("Rigidity")
        grid = QGridLayout(rigid)
        self.rigidity_slider = _finger(QSlider(Qt.Orientation.Horizontal),
                                       "How stiff the painted (green) strokes are: drag and "
                                       "watch the preview")
        self.rigidity_slider.setRange(1, MAX_RIGIDITY)
        self.rigidity_slider.setValue(int(self.rigidity))
        self.rigidity_label = QLabel(f"×{self.rigidity:g}")
        self.rigidity_slider.sliderPressed.connect(self._rigidity_pressed)
        self.rigidity_slider.valueChanged.connect(self._rigidity_moved)
        self.rigidity_slider.sliderReleased.connect(self._rigidity_released)
        grid.addWidget(self.rigidity_slider, 0, 0)
        grid.addWidget(self.rigidity_label, 0, 1)
        self.rigidity_info = QLabel("Paint strokes with the Rigid brush, then drag.")
        self.rigidity_info.setWordWrap(True)
        grid.addWidget(self.rigidity_info, 1, 0, 1, 2)
        column.addWidget(rigid)

        layers = QGroupBox("Layers")
        lay = QGridLayout(layers)
        self.layer_combo = _finger(QComboBox(), "The layer the Layer brush paints into")
        self.layer_combo.currentIndexChanged.connect(self._layer_chosen)
        self.new_layer_button = _finger(QPushButton("New Layer"),
                                        "Add a layer; paint strokes into it with the Layer brush")
        self.new_layer_button.clicked.connect(self.new_layer)
        self.layer_motion_combo = _finger(QComboBox(), "The video whose motion drives this layer")
        self.layer_motion_combo.currentIndexChanged.connect(self._layer_motion_chosen)
        lay.addWidget(self.layer_combo, 0, 0)
        lay.addWidget(self.new_layer_button, 0, 1)
        self.layer_motion_label = QLabel("Motion")
        lay.addWidget(self.layer_motion_label, 1, 0)
        lay.addWidget(self.layer_motion_combo, 1, 1)
        column.addWidget(layers)

        column.addWidget(self._adjust_box())
        column.addWidget(self._canvas_box())
        column.addStretch(1)
        return panel

    def _spin(self, lo, hi, step, tip, decimals=2, integer=False):
        box = QSpinBox() if integer else QDoubleSpinBox()
        box.setRange(lo, hi)
        box.setSingleStep(step)
        if not integer:
            box.setDecimals(decimals)
        _finger(box, tip)
        return box

    def _adjust_box(self) -> QGroupBox:
        box = QGroupBox("Motion")
        form = QFormLayout(box)
        self.adjust_widgets = {
            "scale": self._spin(0.05, 10.0, 0.1, "Scale the motion (1 = as in the video)"),
            "rotation": self._spin(-180.0, 180.0, 5.0, "Rotate the motion, degrees", 1),
            "offset_x": self._spin(-5000.0, 5000.0, 5.0, "Shift the drawing sideways", 1),
            "offset_y": self._spin(-5000.0, 5000.0, 5.0, "Shift the drawing up or down", 1),
            # Frames counted from 1, as the timeline shows them ("Frame 1 / 50").
            "start": self._spin(1, 100000, 1, "First video frame used", integer=True),
            "end": self._spin(1, 100000, 1, "Last video frame used", integer=True),
            "speed": self._spin(0.1, 8.0, 0.25, "Playback speed of the motion"),
            "smoothing": self._spin(0.0, 1.0, 0.1, "Smooth the motion (0 = off)"),
        }
        self.loop_check = _finger(QCheckBox("Loop smoothly"),
                                  "Blend the end into the start so the animation loops")
        labels = {"scale": "Scale", "rotation": "Rotation", "offset_x": "Offset x",
                  "offset_y": "Offset y", "start": "From frame", "end": "To frame",
                  "speed": "Speed", "smoothing": "Smoothing"}
        for key, w in self.adjust_widgets.items():
            form.addRow(labels[key], w)
            w.valueChanged.connect(self._adjust_edited)
        form.addRow(self.loop_check)
        self.loop_check.toggled.connect(self._adjust_edited)
        self.adjust_box = box
        self._last_range = (1, 1)  # the From / To last taken (see _adjust_edited)
        return box

    def _canvas_box(self) -> QGroupBox:
        box = QGroupBox("Canvas")
        form = QFormLayout(box)
        self.canvas_w = self._spin(16, 10000, 10, "Canvas width (sketch units)", 0)
        self.canvas_h = self._spin(16, 10000, 10, "Canvas height (sketch units)", 0)
        self.canvas_dx = self._spin(-5000, 5000, 10, "Move the drawing right on its canvas", 0)
        self.canvas_dy = self._spin(-5000, 5000, 10, "Move the drawing down on its canvas", 0)
        apply = _finger(QPushButton("Apply"), "Resize the canvas and move the drawing on it")
        apply.clicked.connect(self.apply_canvas)
        self.flip_button = _finger(QPushButton("Flip Drawing"),
                                   "Mirror the drawing left to right (when it faces the other "
                                   "way than the video); the points are mapped again")
        self.flip_button.clicked.connect(lambda: self.flow.flip_drawing())
        form.addRow("Width", self.canvas_w)
        form.addRow("Height", self.canvas_h)
        form.addRow("Move x", self.canvas_dx)
        form.addRow("Move y", self.canvas_dy)
        form.addRow(apply)
        form.addRow(self.flip_button)
        return box

    def _mapping_done(self, _message: str) -> None:
        self.map_button.setEnabled(True)
        self.set_outline_pen(False)
        transfers = self._show_video_outline()
        if transfers and self.pane.tools.tool == DRAW:
            self.set_tool(POINTS)  # show the matched outlines and the draggable points

    def _show_video_outline(self) -> list:
        """The first motion's matched outline on the video (none without a mapping)."""
        # The other match is offered while the one in use was a guess between two.
        self.other_match_button.setVisible(bool(self.flow.undecided_mirror()))
        transfers = list(self.flow.engine.transfers.values())
        self.window.video_pane.video_outline = (transfers[0].video_outline.contour
                                                if transfers else None)
        self.window.video_pane.update()
        return transfers

    # -------------------------------------------------------------- document
    def set_document(self, document) -> None:
        if self._unsubscribe is not None:
            self._unsubscribe()
        self.pane.set_document(document)
        self._beyond_canvas = set()
        self._unsubscribe = document.events.subscribe(
            self._model_changed, ("project", "layers", "adjust", "motions", "strokes"))
        self._model_changed(None)

    def _model_changed(self, event) -> None:
        project = self.window.document.project
        self._fill_layers()
        self._show_adjust()
        sketch = project.sketch
        self._say_if_beyond_canvas(event)
        for w, v in ((self.canvas_w, sketch.width), (self.canvas_h, sketch.height),
                     (self.canvas_dx, 0), (self.canvas_dy, 0)):
            w.blockSignals(True)
            w.setValue(v)
            w.blockSignals(False)

    def _say_if_beyond_canvas(self, event) -> None:
        """A stroke just drawn past the canvas is said (it was drawn off it silently)."""
        sketch = self.window.document.project.sketch
        size = np.array([sketch.width, sketch.height])
        beyond = {s.id for s in sketch.strokes if len(s.points)
                  and (np.any(s.points < 0) or np.any(s.points > size))}
        new, self._beyond_canvas = beyond - self._beyond_canvas, beyond
        if event is not None and event.kind == "strokes" and new & set(event.ids or ()):
            self.status(f"The stroke reaches past the canvas ({sketch.width:g} x "
                        f"{sketch.height:g}, the white area): the export grows its canvas to "
                        "hold it. The Canvas box (Width, Height, Move) sets the canvas.")

    def _fill_layers(self) -> None:
        project = self.window.document.project
        layers = project.sketch.layers
        ids = [layer.id for layer in layers]
        if self.layer_id not in ids:
            self.layer_id = ids[-1] if ids else 0
        combo = self.layer_combo
        combo.blockSignals(True)
        combo.clear()
        for layer in layers:
            n = sum(1 for s in project.sketch.strokes if s.layer_id == layer.id)
            combo.addItem(f"{layer.name} ({n} strokes)", layer.id)
            combo.setItemData(combo.count() - 1, QColor(layer.color),
                              Qt.ItemDataRole.DecorationRole)
        combo.setCurrentIndex(ids.index(self.layer_id) if self.layer_id in ids else 0)
        combo.blockSignals(False)
        several = len(project.motions) > 1
        self.layer_motion_label.setVisible(several)
        self.layer_motion_combo.setVisible(several)
        mc = self.layer_motion_combo
        mc.blockSignals(True)
        mc.clear()
        for m in project.motions:
            mc.addItem(f"Video {m.id + 1}: {m.video.path.rsplit('/', 1)[-1]}", m.id)
        try:
            current = project.sketch.layer(self.layer_id).motion_id
            mc.setCurrentIndex(max(0, mc.findData(current)))
        except KeyError:
            pass
        mc.blockSignals(False)

    def _show_adjust(self) -> None:
        project = self.window.document.project
        self.adjust_box.setEnabled(bool(project.motions))
        if not project.motions:
            return
        motion = project.motions[0]
        a = project.adjust.get(motion.id, MotionAdjust())
        n = max(1, motion.video.frames)
        values = {"scale": a.scale, "rotation": a.rotation, "offset_x": a.offset[0],
                  "offset_y": a.offset[1], "start": a.start + 1,
                  "end": n if a.end == -1 else a.end + 1, "speed": a.speed,
                  "smoothing": a.smoothing}
        self.adjust_widgets["start"].setMaximum(n)
        self.adjust_widgets["end"].setMaximum(n)
        for key, w in self.adjust_widgets.items():
            w.blockSignals(True)
            w.setValue(values[key])
            w.blockSignals(False)
        self._last_range = (values["start"], values["end"])
        self.loop_check.blockSignals(True)
        self.loop_check.setChecked(a.loop)
        self.loop_check.blockSignals(False)

    # -------------------------------------------------------------- tools (SketchTools' panel)
    def set_tool(self, tool: str) -> None:
        self.pane.tools.set_tool(tool)
        self.tool_buttons[tool].setChecked(True)
        if self.preview_box.isChecked():
            self.preview_box.setChecked(False)

    def push(self, *commands, text: str = "") -> bool:
        return self.window.undo.push(*commands, text=text)

    def status(self, text: str) -> None:
        self.window.status(text)

    def selection_changed(self, ids) -> None:
        self.rigidity_targets = list(ids)
        n = len(ids)
        self.rigidity_info.setText(f"The slider acts on {n} stroke(s)." if n else
                                   "Paint strokes with the Rigid brush, then drag.")

    def pick_color(self) -> None:
        color = QColorDialog.getColor(QColor(self.color), self, "Stroke colour")
        if color.isValid():
            self.set_color(color.name())

    def set_color(self, name: str) -> None:
        self.color = name
        self._show_color()

    def _show_color(self) -> None:
        self.color_button.setText(self.color)
        self.color_button.setStyleSheet(
            f"background: {self.color}; color: {label_color(QColor(self.color).name())};")

    def set_preview(self, on: bool) -> None:
        if self.preview_box.isChecked() != on:
            self.preview_box.setChecked(on)
            return
        self.pane.set_preview(on)
        if on and not self.flow.engine.ready:
            self.flow.refresh()
            if not self.flow.engine.ready:
                self.status(self.flow.engine.message)

    def set_outline_pen(self, on: bool) -> None:
        """The video pane's outline pen on or off (it draws on the reference frame)."""
        if self.outline_button.isChecked() != on:
            self.outline_button.setChecked(on)
            return
        pane = self.window.video_pane
        if on:
            self.window.cursor.set(self.window.document.project.reference_frame)
            pane.set_outline_tool(OutlineTool(pane, lambda c: self.push(c), self.status))
            self.status("Trace around the object in the video pane.")
        else:
            pane.set_outline_tool(None)

    def _show_mesh(self, on: bool) -> None:
        self.pane.show_mesh = on
        self.pane.update()

    # -------------------------------------------------------------- rigidity slider
    def _stroke_indices(self, ids) -> list[int]:
        index = {s.id: k for k, s in enumerate(self.window.document.project.sketch.strokes)}
        return [index[i] for i in ids if i in index]

    def _rigidity_pressed(self) -> None:
        ids = self.rigidity_targets
        if ids:
            self.flow.refresh()
            self.flow.engine.prepare_rigidity(self._stroke_indices(ids))

    def _rigidity_moved(self, value: int) -> None:
        self.rigidity = float(value)
        self.rigidity_label.setText(f"×{value}")
        if not self.rigidity_targets:
            return
        if self.rigidity_slider.isSliderDown():
            t0 = time.perf_counter()
            self.flow.engine.set_rigidity(self._stroke_indices(self.rigidity_targets),
                                          self.rigidity)
            if self.pane.preview:
                self.pane.repaint()  # paint now: the user is watching while dragging
            self.last_rigidity_update_s = time.perf_counter() - t0
        else:
            self._commit_rigidity()

    def _rigidity_released(self) -> None:
        if self.rigidity_targets:
            self.flow.engine.finish_rigidity()
            self._commit_rigidity()

    def _commit_rigidity(self) -> None:
        ids = [i for i in self.rigidity_targets
               if self.window.document.project.sketch.stroke(i).rigidity != self.rigidity]
        if ids:
            self.push(SetStrokeRigidity(tuple(ids), self.rigidity),
                      text=f"Rigidity {self.rigidity:g} on {len(ids)} stroke(s)")

    # -------------------------------------------------------------- layers, canvas, motion
    def _layer_chosen(self, index: int) -> None:
        if index >= 0:
            self.layer_id = int(self.layer_combo.itemData(index))
            self._fill_layers()

    def new_layer(self) -> None:
        command = AddLayer()
        if self.push(command):
            self.layer_id = command.layer_id
            self._fill_layers()
            if self.pane.tools.tool != LAYER:
                self.set_tool(LAYER)
            self.status(f"{self.window.document.project.sketch.layer(command.layer_id).name} "
                        "added: paint strokes into it.")

    def _layer_motion_chosen(self, index: int) -> None:
        if index < 0:
            return
        motion_id = int(self.layer_motion_combo.itemData(index))
        layer = self.window.document.project.sketch.layer(self.layer_id)
        if layer.motion_id != motion_id:
            self.push(SetLayerMotion(self.layer_id, motion_id))

    def apply_canvas(self) -> None:
        sketch = self.window.document.project.sketch
        w, h = self.canvas_w.value(), self.canvas_h.value()
        dx, dy = self.canvas_dx.value(), self.canvas_dy.value()
        if (w, h, dx, dy) != (sketch.width, sketch.height, 0, 0):
            self.push(SetCanvas(w, h, dx, dy))

    def current_adjust(self) -> MotionAdjust:
        project = self.window.document.project
        motion = project.motions[0]
        base = project.adjust.get(motion.id, MotionAdjust())
        v = {k: w.value() for k, w in self.adjust_widgets.items()}
        n = max(1, motion.video.frames)
        end = int(v["end"]) - 1  # the boxes count from 1, the model from 0
        return dataclasses.replace(
            base, scale=float(v["scale"]), rotation=float(v["rotation"]),
            offset=(float(v["offset_x"]), float(v["offset_y"])), start=int(v["start"]) - 1,
            end=-1 if end >= n - 1 else end, speed=float(v["speed"]),
            smoothing=float(v["smoothing"]), loop=self.loop_check.isChecked())

    def _adjust_edited(self, *_args) -> None:
        project = self.window.document.project
        if not project.motions:
            return
        adjust = self.current_adjust()
        if adjust.end != -1 and adjust.end < adjust.start:
            self.status("The motion's last frame must not come before its first.")
            # The two boxes go back to the last range taken (the other boxes keep their
            # edits, which are still to be committed).
            for key, value in zip(("start", "end"), self._last_range, strict=True):
                box = self.adjust_widgets[key]
                box.blockSignals(True)
                box.setValue(value)
                box.blockSignals(False)
            return
        self._last_range = (self.adjust_widgets["start"].value(),
                            self.adjust_widgets["end"].value())
        self.flow.preview_adjust(project.motions[0].id, adjust)
        self._adjust_timer.start()

    def commit_adjust(self) -> None:
        """Push the panel's adjustment as one undo step (after the user paused)."""
        self._adjust_timer.stop()
        project = self.window.document.project
        if not project.motions:
            return
        adjust = self.current_adjust()
        motion_id = project.motions[0].id
        if adjust != project.adjust.get(motion_id, MotionAdjust()):
            self.push(SetAdjustment(adjust, motion_id=motion_id))
