"""A scripted app session for the kill -9 test: ``python crash_app.py work|restore DIR``.

``work``: a new project on DIR/clip; click a point, autosave, print ``AUTOSAVED k`` (k
points are in the autosave); after the third, Save As DIR/p.livesketch (``SAVED 3``) and
go on clicking and autosaving. ``restore``: offer back what a crash left (Restore), print
``RESTORED n`` with the points restored, then idle until killed (a second crash before
the next autosave). Each line is printed only once its step is complete on disk.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from PySide6.QtCore import QSettings
from PySide6.QtWidgets import QApplication
from test_ui_support import click

from livesketch.ui.app import build_main_window
from livesketch.ui.scripted_dialogs import ScriptedDialogs
from livesketch.ui.tracking_runner import TrackingRunner


def _idle(app, window, timeout=60.0) -> None:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        app.processEvents()
        if window._busy_count == 0 and not window.tasks_running():
            return
        time.sleep(0.005)
    raise SystemExit("timed out waiting for the window")


def main() -> int:
    mode, folder = sys.argv[1], Path(sys.argv[2])
    app = QApplication.instance() or QApplication([])
    dialogs = ScriptedDialogs()
    settings = QSettings(str(folder / f"settings-{mode}.ini"), QSettings.Format.IniFormat)
    window = build_main_window(None, None, settings=settings, dialogs=dialogs,
                               autosave_dir=folder / "autosave",
                               runner=TrackingRunner(prewarm=False))
    window.resize(1000, 640)
    window.show()
    project = folder / "p.livesketch"
    if mode == "work":
        window.projects.new_project(str(folder / "clip"))
        _idle(app, window)
        for k in range(1, 1000):
            click(window.video_pane, 10.0 + 7 * (k % 14), 10.0 + 5 * (k // 14))
            app.processEvents()
            window.projects.autosave_now()
            _idle(app, window)
            print(f"AUTOSAVED {k}", flush=True)
            if k == 3:
                dialogs.answer(file=project)
                window.save_action.trigger()
                _idle(app, window)
                print("SAVED 3", flush=True)
        return 0
    dialogs.answer(choice="Restore")
    if project.exists():
        window.projects.open_project(project, ask_to_save=False)
    else:
        window.projects.offer_unsaved_restore()
    _idle(app, window)
    points = window.document.project.motions[0].points if window.document.project.motions \
        else []
    print(f"RESTORED {len(points)}", flush=True)
    while True:  # until killed: a second crash before any autosave
        app.processEvents()
        time.sleep(0.01)


if __name__ == "__main__":
    sys.exit(main())
