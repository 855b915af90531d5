"""The candidate graph of one point (paper Fig. 4), assembled from interchangeable sources.

Every candidate source gives a block of the same shape: positions (T, k, 2), descriptors
(T, k, D) and a validity mask (T, k). The sources (see
:meth:`livesketch.tracking.session.TrackerSession.candidate_sources`) are

- ``appearance``: positions that look like the keyframes (template search, SIFT-refined);
- ``lk``: pyramidal Lucas-Kanade chains from each keyframe;
- ``flow``: chains through OpenCV's dense DIS flow (:mod:`livesketch.tracking.dense_flow`);
- ``corrected``: chains that reach the next keyframe, with their drift spread out
  (:mod:`livesketch.tracking.drift`).

The graph's nodes are the blocks side by side; node weights are the paper's
``min_k a(p_t, c_k)``; keyframe frames hold the keyframe alone (a hard constraint).
Benchmarks read each block alone to say what each source adds (candidate recall).
"""

from __future__ import annotations

import numpy as np

from livesketch.tracking.descriptors import DESCRIPTOR_SIZE, squared_distances


def chain_block(frames: np.ndarray, pos: np.ndarray, desc: np.ndarray,
                n_frames: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One chain as a one-column block: (T, 1, 2), (T, 1, D), (T, 1) valid on ``frames``."""
    p = np.zeros((n_frames, 1, 2))
    d = np.zeros((n_frames, 1, DESCRIPTOR_SIZE), np.float32)
    v = np.zeros((n_frames, 1), bool)
    p[frames, 0] = pos
    d[frames, 0] = desc
    v[frames, 0] = True
    return p, d, v


def assemble(blocks: list[tuple[np.ndarray, np.ndarray, np.ndarray]], n_frames: int,
             keyframes: dict[int, tuple], kf_desc: dict[int, np.ndarray]):
    """The graph of Eq. 1 from candidate blocks.

    Parameters
    ----------
    blocks : list of (pos (T, k, 2), desc (T, k, D), valid (T, k))
    n_frames : int
    keyframes : dict of int to (x, y)
    kf_desc : dict of int to ndarray, shape (D,)
        The keyframes' descriptors.

    Returns
    -------
    pos : ndarray, shape (T, K, 2)
    desc : ndarray, shape (T, K, D)
    node_w : ndarray, shape (T, K)
        ``min_k a``; ``inf`` where a slot holds no candidate.
    kf : ndarray of bool, shape (T,)
    """
    blocks = [b for b in blocks if b[0].shape[1]] or \
        [(np.zeros((n_frames, 1, 2)), np.zeros((n_frames, 1, DESCRIPTOR_SIZE), np.float32),
          np.zeros((n_frames, 1), bool))]
    pos = np.concatenate([b[0] for b in blocks], axis=1)
    desc = np.concatenate([b[1] for b in blocks], axis=1)
    valid = np.concatenate([b[2] for b in blocks], axis=1)
    pos = np.where(valid[..., None], pos, 0.0)
    k = pos.shape[1]
    q = np.stack([kf_desc[f] for f in sorted(keyframes)])
    node_w = squared_distances(desc.reshape(-1, DESCRIPTOR_SIZE), q).min(axis=1)
    node_w = node_w.reshape(n_frames, k).astype(np.float64)
    node_w[~valid] = np.inf
    kf = np.zeros(n_frames, bool)
    for f, xy in keyframes.items():
        kf[f] = True
        pos[f, 0] = xy
        desc[f, 0] = kf_desc[f]
        node_w[f] = np.inf
        node_w[f, 0] = 0.0
    return pos, desc, node_w, kf
