"""The one QGuiApplication that QPainter needs, created on first use."""

from __future__ import annotations

import os

from PySide6.QtGui import QGuiApplication

_app: QGuiApplication | None = None


def ensure_gui_app() -> QGuiApplication:
    """Return the running QGuiApplication, creating an offscreen one if there is none.

    Batch exports run where there is no display; Qt aborts the whole process when it
    cannot open its platform plugin, so without a display we ask for ``offscreen`` first.
    A process that will also show widgets must create its QApplication before the first
    render: Qt allows one application object, and a QGuiApplication cannot host widgets.
    """
    global _app
    app = QGuiApplication.instance()
    if app is not None:
        return app  # the app's own, or a test's (pytest-qt)
    has_display = os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
    if not has_display and os.name != "nt" and "QT_QPA_PLATFORM" not in os.environ:
        os.environ["QT_QPA_PLATFORM"] = "offscreen"
    _app = QGuiApplication([])
    return _app
