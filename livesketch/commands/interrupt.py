"""Ctrl-C while frames are drawn: taken between frames, never inside a Qt call.

A KeyboardInterrupt raised by Python's signal handler in the middle of a QImage call
comes out as a SystemError ("returned a result with an exception set") and a traceback.
While an export writes, Ctrl-C only sets an event that the writers poll before each
frame (their ``cancel``); they then stop, remove their temporary files and raise
:class:`~livesketch.core.errors.Cancelled`, which the command line ends with exit 130.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator


@contextlib.contextmanager
def interrupt_between_frames() -> Iterator[threading.Event]:
    """An event set by Ctrl-C (SIGINT) for the duration of the block; pass it as the
    writer's ``cancel``. Off the main thread (where no signal arrives) it is never set."""
    stop = threading.Event()
    if threading.current_thread() is not threading.main_thread():
        yield stop
        return

    def take(signum, frame) -> None:
        stop.set()

    previous = signal.signal(signal.SIGINT, take)
    try:
        yield stop
    finally:
        signal.signal(signal.SIGINT, previous)
