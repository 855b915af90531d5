"""Project-level edits: replace the sketch, relocate a moved video, pick a layer's
motion, resize the canvas.

They follow the :class:`~livesketch.core.commands.Command` contract (``do`` / ``undo``,
ids not positions, an event per change); kept apart from ``commands.py`` so each file
stays readable in one sitting.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field

from livesketch.core.commands import Command
from livesketch.core.document import Document
from livesketch.core.model import Sketch, VideoRef


@dataclass
class ReplaceSketch(Command):
    """Import a drawing in place of the current one.

    The placements of the points on the old drawing (bindings, dragged ones too), its
    pins and its joints go with it: they are positions on a drawing that is no longer
    there (kept, a save and reopen put the old swan's points onto the new kite, and Map
    Points kept the dragged ones). Undo brings them all back.
    """

    sketch: Sketch
    _old: Sketch | None = field(default=None, repr=False)
    _old_places: tuple = field(default=(), repr=False)
    text = "Import sketch"

    def do(self, doc: Document) -> None:
        p = doc.project
        self._old = p.sketch
        self._old_places = (p.bindings, p.pins, p.joints)
        p.sketch = copy.deepcopy(self.sketch)
        p.bindings, p.pins, p.joints = [], [], []
        self._emit(doc)

    def undo(self, doc: Document) -> None:
        p = doc.project
        p.sketch = self._old
        p.bindings, p.pins, p.joints = (list(x) for x in self._old_places)
        self._emit(doc)

    @staticmethod
    def _emit(doc: Document) -> None:
        for kind in ("strokes", "layers", "bindings", "pins", "joints"):
            doc.events.emit(kind)


@dataclass
class RelocateVideo(Command):
    """Point a motion at the video's new place (the user located a moved file)."""

    video: VideoRef
    motion_id: int = 0
    _old: VideoRef | None = field(default=None, repr=False)
    text = "Locate video"

    def do(self, doc: Document) -> None:
        motion = doc.project.motion(self.motion_id)
        self._old, motion.video = motion.video, copy.copy(self.video)
        doc.events.emit("motions", (self.motion_id,))

    def undo(self, doc: Document) -> None:
        doc.project.motion(self.motion_id).video = self._old
        doc.events.emit("motions", (self.motion_id,))


@dataclass
class SetLayerMotion(Command):
    """Choose which motion (video) drives a layer, when the project has several."""

    layer_id: int
    motion_id: int
    _old: int | None = field(default=None, repr=False)
    text = "Choose the layer's motion"

    def do(self, doc: Document) -> None:
        doc.project.motion(self.motion_id)  # KeyError names a motion that does not exist
        layer = doc.project.sketch.layer(self.layer_id)
        self._old, layer.motion_id = layer.motion_id, int(self.motion_id)
        doc.events.emit("layers", (self.layer_id,))

    def undo(self, doc: Document) -> None:
        doc.project.sketch.layer(self.layer_id).motion_id = self._old
        doc.events.emit("layers", (self.layer_id,))


@dataclass
class SetCanvas(Command):
    """Resize the drawing's canvas and move the drawing on it by ``(dx, dy)``.

    Everything placed on the drawing (strokes, mapped points, pins, joints) moves with it,
    so the animation keeps its shape and only its frame changes. Undo restores the exact
    old coordinates (not a shift back, which would round).
    """

    width: float
    height: float
    dx: float = 0.0
    dy: float = 0.0
    _old: tuple | None = field(default=None, repr=False)
    text = "Change the canvas"

    def do(self, doc: Document) -> None:
        if not (self.width > 0 and self.height > 0):
            raise ValueError(f"the canvas must have a positive size, not {self.width} x "
                             f"{self.height}")
        project = doc.project
        sketch = project.sketch
        placed = (*project.bindings, *project.pins, *project.joints)
        self._old = (sketch.width, sketch.height, [s.points for s in sketch.strokes],
                     [(item.x, item.y) for item in placed])
        sketch.width, sketch.height = float(self.width), float(self.height)
        if self.dx or self.dy:
            for s in sketch.strokes:
                s.points = s.points + (self.dx, self.dy)
            for item in placed:
                item.x, item.y = item.x + self.dx, item.y + self.dy
        self._emit(doc)

    def undo(self, doc: Document) -> None:
        project = doc.project
        sketch = project.sketch
        sketch.width, sketch.height, points, places = self._old
        for s, p in zip(sketch.strokes, points, strict=True):
            s.points = p
        for item, (x, y) in zip((*project.bindings, *project.pins, *project.joints), places,
                                strict=True):
            item.x, item.y = x, y
        self._emit(doc)

    @staticmethod
    def _emit(doc: Document) -> None:
        for kind in ("strokes", "bindings", "pins", "joints"):
            doc.events.emit(kind)
