"""A project being edited: the model, its change events and where it is saved."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from livesketch.core.events import EventEmitter
from livesketch.core.model import Project


@dataclass
class Document:
    """The project plus what editing needs: an event emitter and the file it lives in.

    Commands (:mod:`livesketch.core.commands`) take a Document, change ``project`` and
    emit events on ``events``; the UI's undo stack runs them.
    """

    project: Project = field(default_factory=Project)
    path: Path | None = None
    events: EventEmitter = field(default_factory=EventEmitter)
