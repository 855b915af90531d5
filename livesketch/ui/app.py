"""Starting the app: ``livesketch [PROJECT]`` and ``livesketch --example``."""

from __future__ import annotations

import sys
import weakref
from pathlib import Path

from livesketch.core.document import Document
from livesketch.core.errors import LiveSketchError


def example_document():
    """The bundled example as a new, unsaved project: the fish clip, its sketch and its
    points (keyframes on frame 0); returns ``(document, opened video)``."""
    from livesketch.examples import example_paths
    from livesketch.io.video import open_video
    from livesketch.project_builder import example_project

    project = example_project()
    return Document(project), open_video(example_paths()["video"])


def build_main_window(document: Document | None = None, video=None, **options):
    """The main window over ``document`` (tests pass settings / dialogs / autosave_dir)."""
    from livesketch.ui.main_window import MainWindow

    return MainWindow(document, video, **options)


def run_app(project_path: str | None = None, example: bool = False) -> int:
    """Create the QApplication, open the main window and run the event loop.

    Parameters
    ----------
    project_path : str, optional
        A project to open; without one (and without ``example``) the last open project
        is reopened when it still exists.
    example : bool
        Open the bundled example (as an unsaved project).

    Returns
    -------
    int
        The exit status (0 after a normal quit).
    """
    from PySide6.QtCore import QTimer
    from PySide6.QtWidgets import QApplication

    from livesketch.ui.main_window import APP_NAME, excepthook

    app = QApplication.instance() or QApplication(sys.argv[:1])
    app.setApplicationName("livesketch")
    app.setOrganizationName("LiveSketch")
    app.setApplicationDisplayName(APP_NAME)
    window = build_main_window()
    sys.excepthook = excepthook(weakref.ref(window))
    window.show()

    def start() -> None:
        if example:
            try:
                document, video = example_document()
            except LiveSketchError as exc:
                window.error("Could not open the example", str(exc))
            else:
                window.install(document, video, modified=False)
                window.status("The example: a fish and its drawing. Press Track, then play.")
            return
        if project_path:
            window.projects.open_project(project_path, ask_to_save=False)
            return
        if window.projects.offer_unsaved_restore():
            return
        last = str(window.settings.value("last_project", "") or "")
        if last and Path(last).is_file():
            window.projects.open_project(last, ask_to_save=False)

    QTimer.singleShot(0, start)
    return int(app.exec())
