"""The Notes list: what the pipeline found worth checking, kept where the user finds it.

Warnings went to the status bar (gone after a few seconds, cut at the window's edge) or
were painted over the drawing. Here each stays in a list the user opens from the status
bar or View ▸ Notes, says which points and frame it is about, and a click on it selects
those points and shows that frame. Notes are view state of the shown project (they are
found again by the next Map Points or Track), so each source replaces its own.
"""

from __future__ import annotations

from dataclasses import dataclass

from PySide6.QtCore import Qt, Signal
from PySide6.QtWidgets import QDockWidget, QListWidget, QListWidgetItem, QPushButton

#: The sources of notes (each replaces its own list when it runs again).
MAPPING, TRACKING = "mapping", "tracking"


@dataclass(frozen=True)
class ShownNote:
    """A note as the list shows it: a sentence, the points (ids) and frame it is about."""

    text: str
    point_ids: tuple[int, ...] = ()
    frame: int | None = None
    motion_id: int = 0

    def about(self) -> str:
        """"Points 2, 3 · frame 4": what a click on it shows (numbers as the panes show)."""
        parts = []
        if self.point_ids:
            labels = ", ".join(str(i + 1) for i in self.point_ids)
            parts.append(f"Point{'s' if len(self.point_ids) > 1 else ''} {labels}")
        if self.frame is not None:
            parts.append(f"frame {self.frame + 1}")
        return " · ".join(parts)


def shown_notes(notes, n_motions: int) -> list[ShownNote]:
    """The pipeline's :class:`~livesketch.pipeline.Note` items as sentences for the list."""
    from livesketch.ui.sketch_workflow import readable_notes

    return [ShownNote(readable_notes([n.text], n_motions)[0], tuple(n.point_ids), n.frame,
                      n.motion_id) for n in notes]


class NotesPanel(QDockWidget):
    """The dockable Notes list of one main window.

    Signals
    -------
    chosen(note)
        The user clicked (tapped) a note: the window selects its points and frame.
    count_changed(n)
    """

    chosen = Signal(object)
    count_changed = Signal(int)

    def __init__(self, parent=None) -> None:
        super().__init__("Notes", parent)
        self.setObjectName("notes_dock")
        self.list = QListWidget()
        self.list.setWordWrap(True)
        self.list.setToolTip("Click a note to select its points and go to its frame")
        self.list.itemClicked.connect(self._clicked)
        self.setWidget(self.list)
        self._by_source: dict[str, list[ShownNote]] = {}
        self.toggleViewAction().setText("&Notes")
        self.toggleViewAction().setToolTip("Show or hide the notes on the mapping and tracks")

    def notes(self) -> list[ShownNote]:
        """Every source's notes, the tracks' first, each note once: where the tracks
        cross is found by Track All and by Map Points alike."""
        every = [n for source in (TRACKING, MAPPING) for n in self._by_source.get(source, [])]
        return list(dict.fromkeys(every))

    def set_notes(self, source: str, notes: list[ShownNote]) -> None:
        """Replace the notes of ``source`` (an empty list removes them)."""
        if self._by_source.get(source, []) == list(notes):
            return
        self._by_source[source] = list(notes)
        self._fill()

    def clear(self) -> None:
        self._by_source = {}
        self._fill()

    def _fill(self) -> None:
        self.list.clear()
        for note in self.notes():
            about = note.about()
            item = QListWidgetItem(f"{about}: {note.text}" if about else note.text)
            item.setData(Qt.ItemDataRole.UserRole, note)
            item.setToolTip(note.text)
            self.list.addItem(item)
        self.count_changed.emit(self.list.count())

    def _clicked(self, item: QListWidgetItem) -> None:
        self.chosen.emit(item.data(Qt.ItemDataRole.UserRole))


def notes_button(panel: NotesPanel) -> QPushButton:
    """The status bar's "Notes (n)" button: opens and closes the list, bold when it holds
    notes the user has not opened yet."""
    button = QPushButton("Notes")
    button.setToolTip("Open the notes on the mapping and the tracks")
    button.setMinimumHeight(30)
    button.setFocusPolicy(Qt.FocusPolicy.NoFocus)
    button.setCheckable(True)

    def counted(n: int) -> None:
        button.setText(f"Notes ({n})" if n else "Notes")
        font = button.font()
        font.setBold(bool(n) and not panel.isVisible())
        button.setFont(font)

    def shown(on: bool) -> None:
        button.setChecked(on)
        counted(panel.list.count())

    button.toggled.connect(lambda on: panel.setVisible(on))
    panel.visibilityChanged.connect(shown)
    panel.count_changed.connect(counted)
    return button
