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

from livesketch.tracking.appearance import APPEARANCE_SIZE
from livesketch.tracking.descriptors import squared_distances


def chain_block(frames: np.ndarray, pos: np.ndarray,
                desc: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One chain as a one-column block, kept sparse: (frames (L,), pos (L, 2), desc (L, D)).

    :func:`assemble` writes it into its column directly; a dense (T, 1, D) copy per chain
    would be made and copied again on every solve of every point."""
    return np.asarray(frames), np.asarray(pos), np.asarray(desc)


def assemble(blocks: list[tuple[np.ndarray, np.ndarray, np.ndarray]], n_frames: int,
             keyframes: dict[int, tuple], kf_desc: dict[int, np.ndarray]):
    """The graph of Eq. 1 from candidate blocks.

    Parameters
    ----------
    blocks : list of dense blocks (pos (T, k, 2), desc (T, k, D), valid (T, k)) and
        sparse one-column blocks of :func:`chain_block` (frames (L,), pos, desc)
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
    dense = [b for b in blocks if b[0].ndim == 3]
    sparse = [b for b in blocks if b[0].ndim == 1]
    k = sum(b[0].shape[1] for b in dense) + len(sparse)
    pos = np.zeros((n_frames, max(k, 1), 2))
    desc = np.zeros((n_frames, max(k, 1), APPEARANCE_SIZE), np.float32)
    valid = np.zeros((n_frames, max(k, 1)), bool)
    c = 0
    for p, d, v in dense:
        w = p.shape[1]
        pos[:, c:c + w] = np.where(v[..., None], p, 0.0)
        desc[:, c:c + w] = d
        valid[:, c:c + w] = v
        c += w
    for frames, p, d in sparse:
        pos[frames, c] = p
        desc[frames, c] = d
        valid[frames, c] = True
        c += 1
    k = pos.shape[1]
    q = np.stack([kf_desc[f] for f in sorted(keyframes)])
    node_w = squared_distances(desc.reshape(-1, APPEARANCE_SIZE), q).min(axis=1)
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
