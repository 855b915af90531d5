"""The sketch pane's tools: what a press, drag and release do with each one.

Every tool works the same with a mouse, a pen or one finger (it receives
:class:`~livesketch.ui.pointer.PointerEvent`). A drag is previewed without touching the
model and becomes *one* command on release, so one drag is one undo step:

* draw: a stroke (smoothed, width from pen pressure) -> AddStroke
* erase: strokes under the path -> EraseStrokes
* select: strokes under the path become the selection (view state, no command)
* points: drag a mapped control point -> SetBinding
* rigid: the spans of strokes under the brush get the slider's rigidity -> SplitStroke
  where a stroke is covered in part, then SetStrokeRigidity on the covered pieces
* decoration: the spans under the brush stay still (painting decoration spans again
  makes them normal) -> SplitStroke, SetStrokeRole
* layer: the spans under the brush move to the current layer -> SplitStroke, SetStrokeLayer
* pin: tap adds a pin, drag moves one, double tap or right click removes it
* joint: drag moves a joint, tap where two layers overlap adds one, double tap or right
  click removes it (automatic joints become the user's list on the first edit)
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from livesketch.core.commands import (
    AddJoint,
    AddPin,
    AddStroke,
    EraseStrokes,
    Macro,
    MoveJoint,
    MovePin,
    RemoveJoint,
    RemovePin,
    SetBinding,
    SetStrokeLayer,
    SetStrokeRigidity,
    SetStrokeRole,
    SplitStroke,
)
from livesketch.core.model import ROLE_DECORATION, ROLE_NORMAL
from livesketch.ui.pointer import CANCEL, MOVE, PRESS, RELEASE, PointerEvent
from livesketch.ui.stroke_geometry import MIN_STEP_PX, brush_cuts, finished_stroke, strokes_hit

DRAW, ERASE, SELECT, POINTS = "draw", "erase", "select", "points"
RIGID, DECORATION, LAYER, PIN, JOINT = "rigid", "decoration", "layer", "pin", "joint"
BRUSHES = (ERASE, SELECT, RIGID, DECORATION, LAYER)
#: Brushes that give their role to the span under them, not the whole stroke.
SPAN_BRUSHES = (RIGID, DECORATION, LAYER)
TOOLS = (DRAW, ERASE, SELECT, POINTS, RIGID, DECORATION, LAYER, PIN, JOINT)

#: Default brush radius in screen pixels (the pane shows it as a circle at the cursor;
#: [ and ] change it), and its range.
BRUSH_PX = 10.0
BRUSH_PX_RANGE = (2.0, 80.0)


@dataclass
class Drag:
    """The press in progress: the path so far (sketch units) and what it grabbed."""

    tool: str
    path: list[tuple[float, float]] = field(default_factory=list)
    pressures: list[float] = field(default_factory=list)
    target: tuple | None = None  # ("binding", motion, point) | ("pin", id) | ("joint", ...)
    radius_px: float = BRUSH_PX
    moved: bool = False


class SketchTools:
    """Turns pointer input on the sketch pane into commands.

    Parameters
    ----------
    pane : SketchPane
        For coordinates, hit tests and repaints.
    panel : object
        Gives ``push(*commands, text=)``, ``status(text)`` and the tool settings:
        ``color``, ``width``, ``rigidity``, ``layer_id``.
    """

    def __init__(self, pane, panel) -> None:
        self.pane = pane
        self.panel = panel
        self.tool = DRAW
        self.drag: Drag | None = None
        self.selection: set[int] = set()
        self.last_painted: list[int] = []
        self.brush_px = BRUSH_PX
        self.hover = None  # where the pointer is, widget coordinates (the brush circle)

    @property
    def project(self):
        return self.pane.document.project

    def set_tool(self, tool: str) -> None:
        if tool not in TOOLS:
            raise ValueError(f"unknown sketch tool {tool!r}")
        self.cancel()
        self.tool = tool
        self.pane.tool_changed()

    def cancel(self) -> None:
        self.drag = None
        self.pane.update()

    def set_brush_px(self, px: float) -> None:
        """The brush radius in screen pixels (clamped to ``BRUSH_PX_RANGE``)."""
        lo, hi = BRUSH_PX_RANGE
        self.brush_px = float(min(max(px, lo), hi))
        self.pane.update()

    def brush_radius_px(self, event: PointerEvent) -> float:
        """The radius a brush press uses: the set one; a finger at least 0.6 of its hit
        radius (the circle is shown while it paints, since a finger has no hover)."""
        if event.kind == "touch":
            return max(self.brush_px, event.hit_radius * 0.6)
        return self.brush_px

    # -------------------------------------------------------------- input
    def handle(self, event: PointerEvent) -> None:
        if event.phase == CANCEL:
            self.cancel()
            return
        x, y = self.pane.to_scene(event.pos)
        if self.tool in BRUSHES and event.phase in (PRESS, MOVE):
            self.hover = event.pos
            if self.drag is None:
                self.pane.update()  # the brush circle follows the pointer
        if event.phase == PRESS:
            if event.secondary or event.double:
                self._remove_at(x, y, event)
                return
            self._press(x, y, event)
        elif event.phase == MOVE and self.drag is not None:
            self._move(x, y, event)
        elif event.phase == RELEASE and self.drag is not None:
            self._move(x, y, event)
            drag, self.drag = self.drag, None
            self._release(drag)
            self.pane.update()

    def _press(self, x: float, y: float, event: PointerEvent) -> None:
        tool = self.tool
        if not self.project.sketch.strokes and tool not in (DRAW,):
            self.panel.status("There is no drawing yet: pick Draw, or import one.")
            return
        drag = Drag(tool, [(x, y)], [event.pressure], radius_px=self.brush_radius_px(event))
        if tool == POINTS:
            drag.target = self.pane.binding_at(event.pos, event.hit_radius)
            if drag.target is None:
                self.panel.status("Drag one of the numbered points to move it.")
                return
        elif tool == PIN:
            hit = self.pane.pin_at(event.pos, event.hit_radius)
            drag.target = ("pin", hit) if hit is not None else None
        elif tool == JOINT:
            drag.target = self.pane.joint_at(event.pos, event.hit_radius)
        self.drag = drag
        self.pane.update()

    def _move(self, x: float, y: float, event: PointerEvent) -> None:
        drag = self.drag
        last = drag.path[-1]
        step_px = np.hypot(x - last[0], y - last[1]) * self.pane.zoom
        if step_px < MIN_STEP_PX and event.phase == MOVE:
            return
        if step_px >= MIN_STEP_PX:
            drag.moved = True
        if drag.tool in (POINTS, PIN, JOINT):
            drag.path[-1:] = [drag.path[0], (x, y)] if len(drag.path) == 1 else [(x, y)]
        else:
            drag.path.append((x, y))
            drag.pressures.append(event.pressure)
        self.pane.update()

    # -------------------------------------------------------------- results
    def brushed(self, drag: Drag) -> list[int]:
        """Ids of the strokes the drag's brush passed over."""
        strokes = self.project.sketch.strokes
        radius = drag.radius_px / max(self.pane.zoom, 1e-9)
        hit = strokes_hit([s.points for s in strokes], [s.width for s in strokes],
                          np.array(drag.path), radius, [s.closed for s in strokes])
        return [strokes[k].id for k in hit]

    def _release(self, drag: Drag) -> None:
        tool, p = drag.tool, self.panel
        end = drag.path[-1]
        if tool == DRAW:
            points, width = finished_stroke(np.array(drag.path), np.array(drag.pressures),
                                            p.width, self.pane.zoom)
            p.push(AddStroke(points, color=p.color, width=width, layer_id=p.layer_id))
            return
        if tool in SPAN_BRUSHES:
            splits, painted = self.brushed_spans(drag)
            if not painted:
                p.status("The brush touched no stroke: paint over the lines of the drawing.")
                return
            self._span_brush(tool, splits, painted)
            return
        if tool in BRUSHES:
            ids = self.brushed(drag)
            if not ids:
                p.status("The brush touched no stroke: paint over the lines of the drawing.")
                return
            self._brush(tool, ids)
            return
        if tool == POINTS:
            _, motion_id, point_id = drag.target
            if drag.moved:
                x, y, snapped = self.onto_drawing(motion_id, end)
                if p.push(SetBinding(point_id, x, y, motion_id=motion_id),
                          text=f"Move mapped point {point_id + 1}") and snapped:
                    p.status(f"Point {point_id + 1} was dropped beside the drawing and was "
                             "put on its nearest part (a point must sit on the drawing).")
            return
        if tool == PIN:
            if drag.target is None:
                p.push(AddPin(end[0], end[1]))
            elif drag.moved:
                p.push(MovePin(drag.target[1], end[0], end[1]))
            return
        if tool == JOINT:
            self._joint_release(drag, end)

    def brushed_spans(self, drag: Drag) -> tuple[list[SplitStroke], dict[int, list[int]]]:
        """What the brush covers, span by span: the splits that give each covered span
        its own piece (new ids chosen here, so the pieces can be named before the split
        runs), and per stroke touched the ids of its covered pieces."""
        sketch = self.project.sketch
        radius = drag.radius_px / max(self.pane.zoom, 1e-9)
        path = np.array(drag.path)
        next_id = sketch.next_stroke_id()
        splits, painted = [], {}
        for stroke in sketch.strokes:
            found = brush_cuts(stroke.points, stroke.width, path, radius, stroke.closed)
            if found is None:
                continue
            at, covered = found
            if not at:
                painted[stroke.id] = [stroke.id]
                continue
            ids = (stroke.id, *range(next_id, next_id + len(covered) - 1))
            next_id += len(covered) - 1
            splits.append(SplitStroke(stroke.id, tuple(float(a) for a in at), ids[1:]))
            painted[stroke.id] = [i for i, c in zip(ids, covered, strict=True) if c]
        return splits, painted

    def _span_brush(self, tool: str, splits: list, painted: dict[int, list[int]]) -> None:
        """One undo step: split the strokes covered in part, then set the role on the
        covered pieces (a piece keeps the role of the stroke it was cut from)."""
        p = self.panel
        sketch = self.project.sketch
        ids = tuple(i for pieces in painted.values() for i in pieces)
        n = len(painted)
        if tool == RIGID:
            command = SetStrokeRigidity(ids, float(p.rigidity))
            text = f"Rigidity {p.rigidity:g} on {n} stroke(s)"
        elif tool == DECORATION:
            all_decoration = all(sketch.stroke(i).role == ROLE_DECORATION for i in painted)
            role = ROLE_NORMAL if all_decoration else ROLE_DECORATION
            command = SetStrokeRole(ids, role)
            text = f"Mark {n} stroke(s) {role}"
        else:
            keep = [i for i in painted if sketch.stroke(i).layer_id != p.layer_id]
            if not keep:
                return
            splits = [c for c in splits if c.stroke_id in keep]
            ids = tuple(i for s in keep for i in painted[s])
            command = SetStrokeLayer(ids, p.layer_id)
            text = f"Move {len(keep)} stroke(s) to {sketch.layer(p.layer_id).name}"
        if p.push(Macro([*splits, command], text=text), text=text) and tool == RIGID:
            self.last_painted = list(ids)
            p.selection_changed(list(ids))

    def _brush(self, tool: str, ids: list[int]) -> None:
        """The whole-stroke brushes: erase and select."""
        p = self.panel
        if tool == ERASE:
            p.push(EraseStrokes(tuple(ids)), text=f"Erase {len(ids)} stroke(s)")
            self.selection -= set(ids)
        elif tool == SELECT:
            self.selection = set(ids)
            p.selection_changed(sorted(self.selection))

    def onto_drawing(self, motion_id: int, at) -> tuple[float, float, bool]:
        """``at`` moved onto the nearest part of the strokes the motion drives, if off them.

        The deformation can only carry a point that lies on its mesh (the strokes, grown
        a little, and what they enclose); one dropped beside the drawing is snapped.
        """
        from livesketch.pipeline import driven_strokes
        from livesketch.transfer.sketch_contour import keep_on_drawing

        strokes = driven_strokes(self.project, motion_id)
        if not strokes:
            return float(at[0]), float(at[1]), False
        placed, moved = keep_on_drawing(np.array([at], dtype=np.float64),
                                        [s.points for s in strokes], [s.width for s in strokes],
                                        [s.closed for s in strokes])
        return float(placed[0, 0]), float(placed[0, 1]), bool(moved[0])

    # -------------------------------------------------------------- joints and pins
    def _materialise_auto(self) -> list:
        """Commands that turn the automatic joints into the user's list (first edit)."""
        project = self.project
        if project.joints or not project.auto_joints:
            return []
        return [AddJoint(a, b, float(pt[0]), float(pt[1]), auto=True, joint_id=k)
                for k, (a, b, pt) in enumerate(self.pane.engine_joints(current=True))]

    def _joint_release(self, drag: Drag, end) -> None:
        p = self.panel
        first = self._materialise_auto()
        target = drag.target
        if target is not None and drag.moved:
            p.push(Macro(first + [MoveJoint(target[1], end[0], end[1])], text="Move joint"))
            return
        if target is not None:
            return
        layers = self.pane.layers_at(end[0], end[1])
        if len(layers) < 2:
            p.status("A joint goes where two layers overlap: tap inside both layers' shapes.")
            return
        p.push(Macro(first + [AddJoint(layers[-2], layers[-1], end[0], end[1])],
                     text="Add joint"))

    def _remove_at(self, x: float, y: float, event: PointerEvent) -> None:
        p = self.panel
        if self.tool == PIN:
            hit = self.pane.pin_at(event.pos, event.hit_radius)
            if hit is not None:
                p.push(RemovePin(hit))
        elif self.tool == JOINT:
            hit = self.pane.joint_at(event.pos, event.hit_radius)
            if hit is not None:
                first = self._materialise_auto()
                p.push(Macro(first + [RemoveJoint(hit[1])], text="Delete joint"))
