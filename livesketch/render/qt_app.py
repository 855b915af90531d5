"""The one QGuiApplication that QPainter needs, created on first use."""

from __future__ import annotations

import os

from PySide6.QtGui import QGuiApplication

_app: QGuiApplication | None = None


def ensure_gui_app() -> QGuiApplication:
    """Return the running QGuiApplication, creating an offscreen one if there is none.

    Drawing into an image needs no display, and Qt aborts the whole process when it
    cannot open its platform plugin (a DISPLAY that names no running X server did, after
    all the work of an export), so an application made here for rendering is always
    ``offscreen`` unless QT_QPA_PLATFORM asks for another plugin. A process that will
    also show widgets must create its QApplication before the first render: Qt allows
    one application object, and a QGuiApplication cannot host widgets.
    """
    global _app
    app = QGuiApplication.instance()
    if app is not None:
        return app  # the app's own, or a test's (pytest-qt)
    if not os.environ.get("QT_QPA_PLATFORM"):  # unset or empty
        os.environ["QT_QPA_PLATFORM"] = "offscreen"
    _app = QGuiApplication([])
    return _app
