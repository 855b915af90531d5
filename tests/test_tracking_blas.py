"""The tracker runs OpenBLAS on one thread during a solve and restores it after."""

import pytest

from livesketch.tracking import blas_threads


def test_single_blas_thread_sets_and_restores():
    functions = blas_threads._find()
    if functions is None:
        pytest.skip("numpy is not linked to an OpenBLAS this helper can reach")
    setter, getter = functions
    before = getter()
    setter(3)  # not 1, so the restore is seen
    try:
        with blas_threads.single_blas_thread():
            assert getter() == 1
            with blas_threads.single_blas_thread():
                assert getter() == 1
            assert getter() == 1  # the outer context still holds it
        assert getter() == 3
    finally:
        setter(before)
