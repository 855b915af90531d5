"""One QUndoStack over the core commands.

Each undo step is a :class:`CoreUndoCommand` holding one or more core commands
(:mod:`livesketch.core.commands`); ``redo`` calls their ``do`` (so pushing applies the
edit) and ``undo`` their ``undo`` in reverse. The UI previews a drag without touching the
model and pushes one command on release: one drag is one step.

A drag on a tracked point is followed by a background re-solve of that point's track.
The result is *merged* into the drag's step (while it is still the newest step), so one
undo takes back both the keyframe and the trajectory it produced. Flip Drawing maps the
points again in the background the same way: the new placements merge into the flip.
"""

from __future__ import annotations

from collections.abc import Callable

from PySide6.QtGui import QUndoCommand, QUndoStack

from livesketch.core.commands import Command, SetBindings, SetTrack
from livesketch.core.document import Document

#: QUndoCommand ids: a re-solve result merges into the drag step waiting for it.
RESOLVE_MERGE_ID = 7001


class CoreUndoCommand(QUndoCommand):
    """An undo step made of core commands, applied in order.

    Parameters
    ----------
    document : Document
        The document the commands edit.
    commands : list of Command
        Applied by ``redo`` in order, taken back by ``undo`` in reverse.
    text : str, optional
        The Edit-menu text; the first command's ``text`` by default.
    already_done : bool
        True when the commands have been applied already (tracker results shown as they
        arrived): the first ``redo`` that QUndoStack.push makes is then skipped.
    awaiting_track_of : int, optional
        Id of a point whose re-solve result may still merge into this step.
    """

    def __init__(self, document: Document, commands: list[Command], text: str = "",
                 already_done: bool = False, awaiting_track_of: int | None = None) -> None:
        super().__init__(text or commands[0].text)
        self.document = document
        self.commands = list(commands)
        self._skip_redo = already_done
        self.awaiting_track_of = awaiting_track_of
        self.awaiting_motion_id = 0
        self.awaiting_mapping = False  # a Map Points result may still merge into this step

    def redo(self) -> None:
        if self._skip_redo:
            self._skip_redo = False
            return
        done: list[Command] = []
        try:
            for command in self.commands:
                command.do(self.document)
                done.append(command)
        except Exception:
            for command in reversed(done):
                command.undo(self.document)
            raise

    def undo(self) -> None:
        for command in reversed(self.commands):
            command.undo(self.document)

    def id(self) -> int:  # noqa: A003 - Qt's name
        return RESOLVE_MERGE_ID

    def mergeWith(self, other: QUndoCommand) -> bool:  # noqa: N802 - Qt's name
        """Take in a re-solve result for the point this drag step is waiting on, or the
        placements of the Map Points a flip started."""
        if not isinstance(other, CoreUndoCommand):
            return False
        if self.awaiting_mapping and other.commands and all(
                isinstance(c, SetBindings) for c in other.commands):
            self.commands.extend(other.commands)
            self.awaiting_mapping = False
            return True
        if self.awaiting_track_of is None:
            return False
        if other.awaiting_track_of is not None:
            return False
        results = other.commands
        if not all(isinstance(c, SetTrack) and c.motion_id == self.awaiting_motion_id
                   for c in results):
            return False
        # A re-solve may bring the point's ambiguity group along; it must bring the point.
        if not any(c.point_id == self.awaiting_track_of for c in results):
            return False
        self.commands.extend(results)
        self.awaiting_track_of = None
        return True


class UndoController:
    """Pushes core commands onto one QUndoStack; reports failures as plain words.

    Parameters
    ----------
    document : Document
    stack : QUndoStack
    on_error : callable
        ``on_error(message)`` when a command refuses (its ValueError / KeyError message).
    """

    def __init__(self, document: Document, stack: QUndoStack,
                 on_error: Callable[[str], None]) -> None:
        self.document = document
        self.stack = stack
        self.on_error = on_error

    def push(self, *commands: Command, text: str = "",
             awaiting_track_of: int | None = None, motion_id: int = 0,
             awaiting_mapping: bool = False) -> bool:
        """Apply ``commands`` as one undo step; False (and a message) when one refuses.

        The commands are applied here, before the push: an exception raised inside a Qt
        virtual (``redo`` called by ``QUndoStack.push``) would not reach us, and a refused
        edit must leave neither a change nor an undo step behind.
        """
        done: list[Command] = []
        try:
            for command in commands:
                command.do(self.document)
                done.append(command)
        except (ValueError, KeyError, IndexError) as exc:
            for command in reversed(done):
                command.undo(self.document)
            message = exc.args[0] if exc.args else str(exc)
            self.on_error(str(message))
            return False
        step = CoreUndoCommand(self.document, list(commands), text, already_done=True,
                               awaiting_track_of=awaiting_track_of)
        step.awaiting_motion_id = motion_id
        step.awaiting_mapping = awaiting_mapping
        self.stack.push(step)
        return True

    def stop_awaiting_mapping(self) -> None:
        """The mapping a step waited for ended (or failed): later ones are steps of their
        own."""
        for i in range(self.stack.count()):
            step = self.stack.command(i)
            if isinstance(step, CoreUndoCommand):
                step.awaiting_mapping = False

    def push_applied(self, commands: list[Command], text: str) -> None:
        """Record commands that were applied as they arrived (a tracking run) as one step."""
        if commands:
            self.stack.push(CoreUndoCommand(self.document, commands, text, already_done=True))

    def push_resolve(self, commands: list[SetTrack]) -> None:
        """Re-solve results: they merge into the drag step that asked for them while it is
        the newest step; otherwise they become a step of their own."""
        for command in commands:
            command.do(self.document)
        self.stack.push(CoreUndoCommand(self.document, list(commands), "Re-track point",
                                        already_done=True))
