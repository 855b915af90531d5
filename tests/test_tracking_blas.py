"""The tracker runs every loaded BLAS on one thread during a solve and restores it after."""

import numpy as np
import pytest
import scipy.linalg  # noqa: F401  (scipy's own OpenBLAS, mapped beside numpy's)

from livesketch.tracking import blas_threads


def test_single_blas_thread_sets_and_restores():
    functions = blas_threads._find()
    if not functions:
        pytest.skip("numpy is not linked to an OpenBLAS this helper can reach")
    before = [getter() for _setter, getter in functions]
    for setter, _getter in functions:
        setter(3)  # not 1, so the restore is seen
    try:
        with blas_threads.single_blas_thread():
            assert [g() for _s, g in functions] == [1] * len(functions)
            with blas_threads.single_blas_thread():
                assert [g() for _s, g in functions] == [1] * len(functions)
            # the outer context still holds them
            assert [g() for _s, g in functions] == [1] * len(functions)
        assert [g() for _s, g in functions] == [3] * len(functions)
    finally:
        for (setter, _getter), n in zip(functions, before, strict=True):
            setter(n)


def test_numpys_own_openblas_is_switched():
    """numpy's OpenBLAS is among those switched, whichever library was mapped first
    (only the first was switched before, scipy's when it was imported first)."""
    np.dot(np.ones((64, 64)), np.ones((64, 64)))  # numpy's BLAS is loaded and used
    try:  # found here independently of the helper: the libraries mapped into the process
        with open("/proc/self/maps", encoding="utf-8") as fh:
            paths = {line.split()[-1] for line in fh if "openblas" in line}
    except OSError:
        pytest.skip("no /proc/self/maps to find numpy's OpenBLAS in")
    numpy_libs = sorted(p for p in paths if "numpy.libs" in p or "numpy/" in p)
    if not numpy_libs:
        pytest.skip("numpy is not linked to a separate OpenBLAS here")
    import ctypes
    lib = ctypes.CDLL(numpy_libs[0])
    getter = next((getattr(lib, n) for n in ("scipy_openblas_get_num_threads64_",
                                             "openblas_get_num_threads64_",
                                             "scipy_openblas_get_num_threads",
                                             "openblas_get_num_threads")
                   if hasattr(lib, n)), None)
    if getter is None:
        pytest.skip("numpy's OpenBLAS has no thread count to read")
    with blas_threads.single_blas_thread():
        assert getter() == 1
