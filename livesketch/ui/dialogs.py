"""Every dialog the app shows goes through one object, so tests can answer them.

The main window holds a :class:`Dialogs`; tests swap in their own object with the same
methods (answers scripted, messages recorded) and nothing ever blocks an offscreen run.
Messages are plain words: the caller passes ``str(error)`` of a LiveSketchError, never a
traceback.
"""

from __future__ import annotations

from PySide6.QtWidgets import QFileDialog, QInputDialog, QMessageBox, QWidget

VIDEO_FILTER = "Videos (*.mp4 *.m4v *.avi *.mov *.webm *.mkv *.gif);;All files (*)"
SKETCH_FILTER = "Sketches (*.svg *.ndjson);;All files (*)"
PROJECT_FILTER = "Live Sketch projects (*.livesketch);;All files (*)"


class Dialogs:
    """The real dialogs (modal Qt message boxes and file choosers)."""

    def error(self, parent: QWidget | None, title: str, message: str) -> None:
        QMessageBox.warning(parent, title, message)

    def info(self, parent: QWidget | None, title: str, message: str) -> None:
        QMessageBox.information(parent, title, message)

    def choose(self, parent: QWidget | None, title: str, message: str,
               choices: list[str], default: int = 0) -> int:
        """Ask the user to pick one of ``choices`` (button texts); returns its index.

        The last choice is the one Escape or closing the box picks (put "Cancel" there).
        """
        box = QMessageBox(parent)
        box.setIcon(QMessageBox.Icon.Question)
        box.setWindowTitle(title)
        box.setText(message)
        buttons = []
        for i, text in enumerate(choices):
            role = (QMessageBox.ButtonRole.RejectRole if i == len(choices) - 1
                    else QMessageBox.ButtonRole.AcceptRole)
            buttons.append(box.addButton(text, role))
        box.setDefaultButton(buttons[default])
        box.setEscapeButton(buttons[-1])
        box.exec()
        clicked = box.clickedButton()
        return buttons.index(clicked) if clicked in buttons else len(choices) - 1

    def open_file(self, parent: QWidget | None, caption: str, file_filter: str,
                  folder: str = "") -> str:
        """A file to open, or "" when the user cancels."""
        path, _ = QFileDialog.getOpenFileName(parent, caption, folder, file_filter)
        return path

    def save_file(self, parent: QWidget | None, caption: str, file_filter: str,
                  suggested: str = "") -> str:
        """A file to write, or "" when the user cancels."""
        path, _ = QFileDialog.getSaveFileName(parent, caption, suggested, file_filter)
        return path

    def text(self, parent: QWidget | None, title: str, label: str, value: str) -> str | None:
        """A line of text, or None when the user cancels."""
        text, ok = QInputDialog.getText(parent, title, label, text=value)
        return text if ok else None

    def number(self, parent: QWidget | None, title: str, label: str, value: int, low: int,
               high: int) -> int | None:
        """A whole number in ``low..high`` (a spin box: arrows work without a keyboard),
        or None when the user cancels."""
        number, ok = QInputDialog.getInt(parent, title, label, value, low, high)
        return int(number) if ok else None

    def open_folder(self, parent: QWidget | None, folder: str) -> None:
        """Show ``folder`` in the desktop's file manager."""
        from PySide6.QtCore import QUrl
        from PySide6.QtGui import QDesktopServices

        QDesktopServices.openUrl(QUrl.fromLocalFile(folder))
