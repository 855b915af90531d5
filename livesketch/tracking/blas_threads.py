"""One BLAS thread while tracking.

The tracker makes thousands of small matrix products per frame (descriptor passes,
descriptor distances, the shortest-path steps). With a multithreaded OpenBLAS (numpy's
default) each of them wakes the BLAS threads, which then spin; on a 2-core machine that
made cold tracking three times slower (0.096 against 0.032 s per frame for 20 points at
854x480 in ``benchmarks/bench_tracking.py``). :func:`single_blas_thread` switches every
BLAS loaded in the process to one thread for the duration of a solve and restores it
after (it is process-wide: other BLAS work during a solve also runs on one thread).

numpy, scipy and OpenCV each bring their own OpenBLAS, and which is mapped first depends
on import order: switching only the first one found left numpy's on its default threads
whenever scipy was imported first, and its idle threads spun on the second core, which
the tracker's prefetching thread needs (goat 854x480, 20 points: 0.040 s per frame with
every library on one thread, 0.055-0.067 with numpy's left spinning). The libraries are
found by threadpoolctl; where it finds none this does nothing.
"""

from __future__ import annotations

import contextlib
import threading
from collections.abc import Iterator

from threadpoolctl import ThreadpoolController

from livesketch.tracking.one_thread import OneThread

_switch: list[OneThread] | None = None
_switch_lock = threading.Lock()


def _find() -> list[tuple]:
    """(setter, getter) of every BLAS library loaded in the process."""
    return [(lib.set_num_threads, lambda lib=lib: lib.num_threads)
            for lib in ThreadpoolController().select(user_api="blas").lib_controllers]


@contextlib.contextmanager
def single_blas_thread() -> Iterator[None]:
    """Run the body with every loaded BLAS on one thread (nesting and threads are
    counted). The libraries are looked up on the first call: the tracker's imports have
    loaded them all by then."""
    global _switch
    with _switch_lock:  # one switch per library, however many threads solve at once
        if _switch is None:
            _switch = [OneThread(getter, setter) for setter, getter in _find()]
    with contextlib.ExitStack() as stack:
        for switch in _switch:
            stack.enter_context(switch())
        yield
