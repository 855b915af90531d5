"""Flip the drawing horizontally (a drawing that faces the other way than the video).

Kept apart from ``commands.py`` and ``project_commands.py`` so it stays one small,
self-contained edit. It follows the :class:`~livesketch.core.commands.Command` contract.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field

from livesketch.core.commands import Command
from livesketch.core.document import Document
from livesketch.core.model import Sketch


def flipped_sketch(sketch: Sketch) -> Sketch:
    """A copy of ``sketch`` mirrored left to right within its canvas (x -> width - x)."""
    out = copy.deepcopy(sketch)
    for stroke in out.strokes:
        stroke.points = stroke.points * (-1.0, 1.0) + (sketch.width, 0.0)
    return out


@dataclass
class FlipSketch(Command):
    """Mirror the drawing left to right, with everything placed on it.

    The mapped points, pins and joints move with the parts of the drawing they sit on.
    Like :class:`~livesketch.core.project_commands.ReplaceSketch`, the flipped drawing is
    a new Sketch object and undo brings the old one back: what the app keeps per drawing
    (the outline match behind the preview) then finds its own drawing again. Undo
    restores the exact old coordinates (a second flip would round).
    """

    _old: tuple | None = field(default=None, repr=False)
    _new: tuple | None = field(default=None, repr=False)
    text = "Flip drawing"

    def do(self, doc: Document) -> None:
        p = doc.project
        self._old = (p.sketch, p.bindings, p.pins, p.joints)
        if self._new is None:  # redo puts back the very objects the first do made
            width = p.sketch.width

            def mirrored(items):
                items = copy.deepcopy(items)
                for item in items:
                    item.x = width - item.x
                return items

            self._new = (flipped_sketch(p.sketch), mirrored(p.bindings), mirrored(p.pins),
                         mirrored(p.joints))
        p.sketch, p.bindings, p.pins, p.joints = (self._new[0], *(list(x) for x in
                                                                  self._new[1:]))
        self._emit(doc)

    def undo(self, doc: Document) -> None:
        p = doc.project
        p.sketch, p.bindings, p.pins, p.joints = self._old
        self._emit(doc)

    @staticmethod
    def _emit(doc: Document) -> None:
        for kind in ("strokes", "layers", "bindings", "pins", "joints"):
            doc.events.emit(kind)
