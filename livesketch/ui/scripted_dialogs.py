"""Dialogs answered from a script, for tests, benchmarks and scripted demos.

Drop-in for :class:`~livesketch.ui.dialogs.Dialogs`: nothing opens, every message is
recorded in ``shown`` and every question takes the next scripted answer, so an
offscreen run never blocks on a modal box.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field


@dataclass
class Shown:
    kind: str  # "error", "info", "choose", "open_file", "save_file", "text", "open_folder"
    title: str
    message: str = ""
    choices: tuple[str, ...] = ()


@dataclass
class ScriptedDialogs:
    """Answers: ``choices`` (button text or index), ``files`` (paths; "" = Cancel) and
    ``texts`` (None = Cancel), each used in order. With no scripted answer, a question
    picks its last choice (Cancel) and a file chooser cancels."""

    choices: deque = field(default_factory=deque)
    files: deque = field(default_factory=deque)
    texts: deque = field(default_factory=deque)
    numbers: deque = field(default_factory=deque)
    shown: list[Shown] = field(default_factory=list)

    def answer(self, *, choice=None, file=None, text=None, number=None) -> ScriptedDialogs:
        if choice is not None:
            self.choices.append(choice)
        if file is not None:
            self.files.append(str(file))
        if text is not None:
            self.texts.append(text)
        if number is not None:
            self.numbers.append(number)
        return self

    def errors(self) -> list[Shown]:
        return [s for s in self.shown if s.kind == "error"]

    def error(self, parent, title: str, message: str) -> None:
        self.shown.append(Shown("error", title, message))

    def info(self, parent, title: str, message: str) -> None:
        self.shown.append(Shown("info", title, message))

    def choose(self, parent, title: str, message: str, choices: list[str],
               default: int = 0) -> int:
        self.shown.append(Shown("choose", title, message, tuple(choices)))
        if not self.choices:
            return len(choices) - 1
        wanted = self.choices.popleft()
        if isinstance(wanted, int):
            return wanted
        return choices.index(wanted)

    def open_file(self, parent, caption: str, file_filter: str, folder: str = "") -> str:
        self.shown.append(Shown("open_file", caption))
        return self.files.popleft() if self.files else ""

    def save_file(self, parent, caption: str, file_filter: str, suggested: str = "") -> str:
        self.shown.append(Shown("save_file", caption))
        return self.files.popleft() if self.files else ""

    def text(self, parent, title: str, label: str, value: str) -> str | None:
        self.shown.append(Shown("text", title, label))
        return self.texts.popleft() if self.texts else None

    def number(self, parent, title: str, label: str, value: int, low: int,
               high: int) -> int | None:
        """The next scripted number (None = Cancel); out-of-range answers are clamped as
        a spin box would."""
        self.shown.append(Shown("number", title, label))
        if not self.numbers:
            return None
        answer = self.numbers.popleft()
        return None if answer is None else max(low, min(high, int(answer)))

    def open_folder(self, parent, folder: str) -> None:
        self.shown.append(Shown("open_folder", folder))
