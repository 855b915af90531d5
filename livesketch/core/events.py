"""A small change-event mechanism: the model says what changed, the UI listens.

The UI never owns state; it subscribes to the document's events and redraws what the
event names. Kinds are plain strings (see :data:`KINDS`) so that code without Qt (tests,
batch jobs) can listen too.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

#: What can change. ``"project"`` means "everything, reload".
KINDS = (
    "project", "motions", "points", "keyframes", "tracks", "strokes", "layers",
    "bindings", "pins", "joints", "adjust", "export",
)


@dataclass(frozen=True)
class ChangeEvent:
    """One change: its ``kind``, the ids it touched (empty = unknown / all) and extras."""

    kind: str
    ids: tuple = ()
    info: dict[str, Any] = field(default_factory=dict)


Listener = Callable[[ChangeEvent], None]


class EventEmitter:
    """Subscribers by kind; ``emit`` calls them in subscription order."""

    def __init__(self) -> None:
        self._listeners: list[tuple[frozenset[str] | None, Listener]] = []

    def subscribe(
        self, listener: Listener, kinds: tuple[str, ...] | None = None
    ) -> Callable[[], None]:
        """Call ``listener(event)`` for events of ``kinds`` (all when None); returns unsubscribe."""
        if kinds is not None:
            unknown = set(kinds) - set(KINDS)
            if unknown:
                raise ValueError(f"unknown event kinds: {sorted(unknown)}")
        entry = (None if kinds is None else frozenset(kinds), listener)
        self._listeners.append(entry)

        def unsubscribe() -> None:
            if entry in self._listeners:
                self._listeners.remove(entry)

        return unsubscribe

    def emit(self, kind: str, ids: tuple | list = (), **info: Any) -> None:
        if kind not in KINDS:
            raise ValueError(f"unknown event kind {kind!r}")
        event = ChangeEvent(kind, tuple(ids), info)
        for kinds, listener in list(self._listeners):
            if kinds is None or kind in kinds:
                listener(event)
