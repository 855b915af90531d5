"""Drift correction of a local-tracker chain between two keyframes.

A Lucas-Kanade chain started on keyframe ``a`` accumulates drift; where the point has
another keyframe ``b``, the chain's miss at ``b`` is known exactly. Removing it linearly
in time (the drift of a chain grows with the steps taken, to a first approximation) gives
positions that agree with both keyframes and keep the chain's frame-to-frame motion.
The classic correction of two-keyframe tracking (e.g. Buchanan and Fitzgibbon's
interactive feature tracking); it is a candidate source, so Eq. 1 still judges it.
"""

from __future__ import annotations

import numpy as np


def drift_corrected(frames: np.ndarray, positions: np.ndarray, start: int, target: int,
                    tip: np.ndarray, target_xy: np.ndarray) -> np.ndarray:
    """A chain's positions with its miss at the target keyframe spread linearly.

    Parameters
    ----------
    frames : ndarray, shape (L,), int
        The chain's frames (ascending for a forward chain, descending for a backward one),
        strictly between ``start`` and ``target``.
    positions : ndarray, shape (L, 2)
        The chain's positions on those frames.
    start, target : int
        The chain's keyframe and the keyframe it runs toward.
    tip : ndarray, shape (2,)
        Where the chain would be on ``target`` (one more local-tracker step).
    target_xy : ndarray, shape (2,)
        The keyframe's position on ``target``.

    Returns
    -------
    corrected : ndarray, shape (L, 2)
        ``positions + w * (target_xy - tip)`` with ``w = (frames - start) / (target -
        start)``: unchanged next to ``start``, meeting ``target_xy`` at ``target``.
    """
    span = float(target - start)
    w = (np.asarray(frames, dtype=np.float64) - start) / span
    miss = np.asarray(target_xy, dtype=np.float64) - np.asarray(tip, dtype=np.float64)
    return np.asarray(positions, dtype=np.float64) + w[:, None] * miss[None, :]
