"""One BLAS thread while tracking.

The tracker makes thousands of small matrix products per frame (descriptor passes,
descriptor distances, the shortest-path steps). With a multithreaded OpenBLAS (numpy's
default) each of them wakes the BLAS threads, which then spin; on a 2-core machine that
made cold tracking three times slower (0.096 against 0.032 s per frame for 20 points at
854x480 in ``benchmarks/bench_tracking.py``). :func:`single_blas_thread` switches the
OpenBLAS that numpy loaded to one thread for the duration of a solve and restores it after
(it is process-wide: other BLAS work during a solve also runs on one thread). It switches
every OpenBLAS loaded (numpy's, scipy's, OpenCV's); where none is found it does nothing.
"""

from __future__ import annotations

import contextlib
import ctypes
import glob
import os
import threading
from collections.abc import Iterator

from livesketch.tracking.one_thread import OneThread

_functions: list[tuple] | None = None
_switch: list[OneThread] | None = None
_switch_lock = threading.Lock()
_looked = False


def _loaded_openblas() -> list[str]:
    paths: list[str] = []
    try:
        with open("/proc/self/maps", encoding="utf-8") as fh:
            for line in fh:
                if "openblas" in line:
                    path = line.split()[-1]
                    if path not in paths:
                        paths.append(path)
    except OSError:
        pass
    if not paths:
        import numpy

        root = os.path.dirname(os.path.dirname(numpy.__file__))
        paths = glob.glob(os.path.join(root, "numpy.libs", "*openblas*"))
    return paths


def _find() -> list[tuple]:
    """(setter, getter) of every OpenBLAS loaded in the process.

    numpy and scipy each bring their own OpenBLAS (and OpenCV may bring a third); which
    of them is mapped first depends on import order. Switching only the first one found
    left numpy's on its default threads whenever scipy was imported first: its idle
    threads then spun on the second core, which the tracker's prefetching thread needs
    (goat 854x480, 20 points: 0.040 s per frame with every library on one thread,
    0.055-0.067 with numpy's left spinning)."""
    global _functions, _looked
    if _looked:
        return _functions or []
    _looked = True
    found = []
    for path in _loaded_openblas():
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        pair = None
        for prefix in ("scipy_openblas", "openblas"):
            for suffix in ("64_", ""):
                setter = getattr(lib, f"{prefix}_set_num_threads{suffix}", None)
                getter = getattr(lib, f"{prefix}_get_num_threads{suffix}", None)
                if setter is not None and getter is not None and pair is None:
                    pair = (setter, getter)
        if pair is not None:
            found.append(pair)
    _functions = found
    return found


@contextlib.contextmanager
def single_blas_thread() -> Iterator[None]:
    """Run the body with every loaded OpenBLAS on one thread (nesting and threads are
    counted)."""
    global _switch
    functions = _find()
    if not functions:
        yield
        return
    with _switch_lock:  # one switch per library, however many threads solve at once
        if _switch is None:
            _switch = [OneThread(getter, setter) for setter, getter in functions]
    with contextlib.ExitStack() as stack:
        for switch in _switch:
            stack.enter_context(switch())
        yield
