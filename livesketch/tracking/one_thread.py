"""A process-wide "one thread" switch for a thread pool, counted over nesting and threads.

The tracker runs OpenBLAS (:mod:`livesketch.tracking.blas_threads`) and OpenCV
(:mod:`livesketch.tracking.cv_threads`) on one thread while it solves: their pools cost
more than they save on the tracker's many small calls. Each pool has a getter and a
setter of its thread count; the first caller in saves the count and sets 1, the last one
out restores it, so nested solves and solves from two threads leave the pool as it was.
"""

from __future__ import annotations

import contextlib
import threading
from collections.abc import Callable, Iterator


class OneThread:
    """``with switch():`` runs the body with the pool on one thread.

    Parameters
    ----------
    getter, setter : callable
        Read and set the pool's number of threads.
    """

    def __init__(self, getter: Callable[[], int], setter: Callable[[int], object]) -> None:
        self.getter = getter
        self.setter = setter
        self._lock = threading.Lock()
        self._depth = 0
        self._saved = 1

    @contextlib.contextmanager
    def __call__(self) -> Iterator[None]:
        with self._lock:
            if self._depth == 0:
                self._saved = int(self.getter())
                self.setter(1)
            self._depth += 1
        try:
            yield
        finally:
            with self._lock:
                self._depth -= 1
                if self._depth == 0:
                    self.setter(self._saved)
