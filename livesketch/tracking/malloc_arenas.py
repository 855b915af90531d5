"""One glibc malloc arena for the tracking process.

The first pass prepares the next frames' features in a second thread
(:mod:`livesketch.tracking.session_candidates`). glibc gives each thread that allocates
its own arena, and frame-sized arrays made in one thread and freed in another (the
cache evicts them from the main thread) are kept in the prefetching thread's arena
instead of going back to the system: tracking a generated 1000-frame 1080p video
(``benchmarks/bench_tracking.py``, memory section) peaked at 1062 MB of RSS with the
prefetch against 726 MB without it, and at 748 MB with one arena (0.066 s per frame,
against 0.085 with two). A fixed mmap threshold instead (``M_MMAP_THRESHOLD``) gave
704 MB at 0.180 s per frame: every large array then pays for fresh pages.

:func:`one_malloc_arena` asks glibc for one arena (``mallopt(M_ARENA_MAX, 1)``) for the
rest of the process; threads started afterwards share the main one. It is process-wide
and not undone: the tracking command and the app's tracking helper are processes of
their own. Where glibc is not the C library it does nothing.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import sys

#: glibc's ``M_ARENA_MAX`` option of ``mallopt``.
_M_ARENA_MAX = -8

_done = False


def one_malloc_arena() -> bool:
    """Limit glibc malloc to one arena; True when it was (or already is) set."""
    global _done
    if _done:
        return True
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        mallopt = libc.mallopt
    except (OSError, AttributeError):
        return False
    mallopt.argtypes = (ctypes.c_int, ctypes.c_int)
    mallopt.restype = ctypes.c_int
    _done = mallopt(_M_ARENA_MAX, 1) == 1
    return _done
