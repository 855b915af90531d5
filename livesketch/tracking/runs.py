"""Runs of a boolean mask: the stretches of hidden frames, unverified frames or frames
without candidates that several stages of the tracker walk over."""

from __future__ import annotations

import numpy as np


def true_runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """Every run of True entries of a 1-D mask, in order.

    Parameters
    ----------
    mask : ndarray of bool, shape (T,)

    Returns
    -------
    runs : list of (start, stop)
        ``mask[start:stop]`` all True, ``mask[start - 1]`` and ``mask[stop]`` False where
        they exist.
    """
    edges = np.diff(np.concatenate([[0], np.asarray(mask, dtype=np.int8), [0]]))
    return [(int(a), int(b)) for a, b in zip(np.flatnonzero(edges == 1),
                                             np.flatnonzero(edges == -1), strict=True)]
