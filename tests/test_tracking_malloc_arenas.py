"""The tracking process keeps one glibc malloc arena: a thread that allocates then
shares the main one (malloc_stats lists the arenas), and without the switch it does not."""

import subprocess
import sys
import textwrap

import pytest

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"),
                                reason="glibc malloc arenas are a Linux matter")

_CHILD = textwrap.dedent("""
    import ctypes, sys, threading
    import numpy as np
    if sys.argv[1] == "one":
        from livesketch.tracking.malloc_arenas import one_malloc_arena
        assert one_malloc_arena()
    keep = []
    def work():
        for _ in range(200):
            keep.append(np.ones(1000))  # small blocks: from the thread's arena
    t = threading.Thread(target=work)
    t.start()
    t.join()
    ctypes.CDLL("libc.so.6").malloc_stats()  # one "Arena n:" block per arena, to stderr
""")


def _arenas(mode):
    out = subprocess.run([sys.executable, "-c", _CHILD, mode], capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    return out.stderr.count("Arena ")


def test_a_thread_shares_the_main_arena_after_the_switch():
    if _arenas("default") < 2:
        pytest.skip("this C library gives threads no arenas of their own")
    assert _arenas("one") == 1
