"""Running slow work off the UI thread and getting its result back on it.

A :class:`BackgroundTask` runs a function in a Python thread and reports through Qt
signals, which Qt queues to the UI thread; so the UI stays responsive while a video is
opened or a project is written, and the result is handled where widgets may be touched.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any

from PySide6.QtCore import QObject, Signal

from livesketch.core.errors import LiveSketchError


class BackgroundTask(QObject):
    """Run ``fn()`` in a thread; emit ``succeeded(result)`` or ``failed(message)`` after.

    ``failed`` carries plain words: a LiveSketchError's message as-is, anything else
    prefixed with what went wrong (never a traceback).
    """

    succeeded = Signal(object)
    failed = Signal(str)
    finished = Signal()

    #: Tasks still running, kept alive until they report (a task has no other owner).
    _running: set[BackgroundTask] = set()

    def __init__(self, fn: Callable[[], Any], what: str = "the operation") -> None:
        super().__init__()
        self._fn = fn
        self._what = what
        self._thread = threading.Thread(target=self._run, daemon=True, name=f"task: {what}")

    def start(self) -> BackgroundTask:
        BackgroundTask._running.add(self)
        self.finished.connect(lambda: BackgroundTask._running.discard(self))
        self._thread.start()
        return self

    def wait(self, timeout: float | None = None) -> None:
        """Block until the thread ends (for shutdown and tests; signals still queue)."""
        self._thread.join(timeout)

    def _run(self) -> None:
        # The work is done once: drop it, and with it what its closure holds (a preview
        # engine and its factored solvers, a project copy), while the task object may
        # live on in its owner's attribute.
        fn, self._fn = self._fn, None
        try:
            result = fn()
        except LiveSketchError as exc:
            self.failed.emit(str(exc))
        except MemoryError:
            self.failed.emit(f"{self._what} ran out of memory")
        except OSError as exc:
            self.failed.emit(f"{self._what} failed: {exc.strerror or exc}")
        except Exception as exc:  # noqa: BLE001 - a bug must still reach the user in words
            self.failed.emit(f"{self._what} failed unexpectedly ({type(exc).__name__}: {exc})")
        else:
            self.succeeded.emit(result)
        self.finished.emit()


def run_in_background(fn: Callable[[], Any], on_success: Callable[[Any], None],
                      on_failure: Callable[[str], None], what: str) -> BackgroundTask:
    """Start ``fn`` in a thread; call ``on_success`` / ``on_failure`` on the UI thread."""
    task = BackgroundTask(fn, what)
    task.succeeded.connect(on_success)
    task.failed.connect(on_failure)
    return task.start()
