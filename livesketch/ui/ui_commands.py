"""Edits the app makes that the core command set does not have yet.

They follow the core :class:`~livesketch.core.commands.Command` contract (``do`` /
``undo``, ids not positions, an event per change) so the undo stack treats them alike.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field

from livesketch.core.commands import Command
from livesketch.core.document import Document
from livesketch.core.model import Sketch, VideoRef


@dataclass
class ReplaceSketch(Command):
    """Import a drawing in place of the current one (mapped points are kept)."""

    sketch: Sketch
    _old: Sketch | None = field(default=None, repr=False)
    text = "Import sketch"

    def do(self, doc: Document) -> None:
        self._old = doc.project.sketch
        doc.project.sketch = copy.deepcopy(self.sketch)
        doc.events.emit("strokes")
        doc.events.emit("layers")

    def undo(self, doc: Document) -> None:
        doc.project.sketch = self._old
        doc.events.emit("strokes")
        doc.events.emit("layers")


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
