"""The cheapest trajectory through per-frame candidates (paper Eq. 1 and Fig. 4).

The graph is layered by frame: the nodes of frame t are that frame's candidate positions
(or the keyframe alone, a hard constraint). An edge t -> t+1 costs
``lambda_d * d + lambda_u * u``; a skip edge t -> t' (t+1 < t' <= t+m) costs
``lambda_o + lambda_d * d + (t' - t) * lambda_u * u`` and marks the frames in between
occluded. Node weights are ``min_k a(p_t, c_k)``. Because the graph is a DAG ordered by
frame, the shortest path is a dynamic programme over frames; every step is vectorised
over (predecessor frame, predecessor node, node) and over a batch of independent
problems (several points, or several penalty variants of one point).

A path may also start up to m-1 frames late or end up to m-1 frames early (the point is
hidden at the start or end of the clip), at the cost of one skip (``lambda_o``) per
hidden frame (:func:`hidden_end_cost`), but never skips a keyframe. An optional reference
motion (an addition to Eq. 1) lets the velocity term measure displacement relative to it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class PathResult:
    """Shortest paths of a batch of problems.

    Attributes
    ----------
    nodes : ndarray, shape (B, T), int
        Chosen candidate per frame, -1 where the frame is skipped (occluded).
    positions : ndarray, shape (B, T, 2)
        Track positions; occluded frames are linearly interpolated between the visible
        frames around them (held constant before the first / after the last).
    visible : ndarray of bool, shape (B, T)
    cost : ndarray, shape (B,)
        The path's energy E_tr (Eq. 1), excluding any extra node penalty.
    """

    nodes: np.ndarray
    positions: np.ndarray
    visible: np.ndarray
    cost: np.ndarray


def hidden_end_cost(hidden: np.ndarray, lambda_o: float) -> np.ndarray:
    """Cost of leaving ``hidden`` frames at the start or end of the clip hidden, (N,) -> (N,).

    Each such frame costs a whole skip, ``lambda_o``. A skip edge between two visible
    frames still pays the velocity term over the whole jump (``d`` of the total
    displacement, which for a moving point exceeds the sum of its per-frame terms), but a
    hidden end pays no velocity at all. At ``lambda_o / m`` per hidden frame (the earlier
    rule) a point moving faster than about ``sqrt(lambda_o / (m * lambda_d))`` motion
    scales per frame was cheaper hidden than followed: a disc moving 3 px/frame on a
    160x120 clip (motion scale 2 px) was held still and hidden after frame 0.
    """
    hidden = np.asarray(hidden, dtype=np.float64)
    return np.where(hidden > 0, lambda_o * hidden, 0.0)


def _forward_tables(pos, desc, weight, keyframes, lambda_d, lambda_u, lambda_o, skip,
                    motion_scale, reference=None):
    """Cost-to-come (B, T, K) of every node (its own weight included) and back pointers
    (predecessor frame, node; -1 for a path that starts there)."""
    n_batch, n_frames, n_cand = weight.shape
    m = max(1, int(skip))
    inv_scale2 = 1.0 / float(motion_scale) ** 2
    # The last keyframe strictly before each frame: no edge may jump over it.
    frame_idx = np.arange(n_frames)
    kf_at = np.where(keyframes, frame_idx[None, :], -1)
    last_kf_upto = np.maximum.accumulate(kf_at, axis=1)  # (B, T) last kf <= t
    last_kf_before = np.concatenate(
        [np.full((n_batch, 1), -1), last_kf_upto[:, :-1]], axis=1)

    cost = np.full((n_batch, n_frames, n_cand), np.inf)
    back_t = np.full((n_batch, n_frames, n_cand), -1, dtype=np.int64)
    back_k = np.full((n_batch, n_frames, n_cand), -1, dtype=np.int64)
    # A late start at frame t skips frames 0..t-1 (one skip, allowed if none is a keyframe).
    start_ok = (frame_idx[None, :] < m) & (last_kf_before < 0)
    start_cost = hidden_end_cost(frame_idx, lambda_o)[None, :]
    cost_start = np.where(start_ok, start_cost, np.inf)[:, :, None] + weight
    cost[:, 0] = cost_start[:, 0]
    desc_sq = np.sum(desc.astype(np.float64) ** 2, axis=-1)  # (B, T, K)
    bidx = np.arange(n_batch)[:, None]
    pos_x = np.ascontiguousarray(pos[..., 0])  # (B, T, K)
    pos_y = np.ascontiguousarray(pos[..., 1])
    for t in range(1, n_frames):
        lo = max(0, t - m)
        span = t - np.arange(lo, t)  # (S,)
        # Predecessor frames before the last keyframe are unreachable (a keyframe between).
        reach = np.arange(lo, t)[None, :] >= last_kf_before[:, t, None]  # (B, S)
        # x and y apart: the same sums as np.sum(diff * diff, axis=-1) (x^2 + y^2), without
        # the reduction machinery over a length-2 axis, which took a third of the loop.
        dx = pos_x[:, lo:t, :, None] - pos_x[:, t, None, None, :]  # (B, S, K, K)
        dy = pos_y[:, lo:t, :, None] - pos_y[:, t, None, None, :]
        d = dx * dx + dy * dy
        if reference is not None:
            # Moving with a reference motion is as cheap as standing still.
            shift = reference[:, :, t, None, :] - reference[:, :, lo:t]  # (B, R, S, 2)
            rx = dx[:, None] + shift[:, :, :, None, None, 0]
            ry = dy[:, None] + shift[:, :, :, None, None, 1]
            rel = rx * rx + ry * ry  # (B, R, S, K, K)
            d = np.minimum(d, rel[:, 0] if rel.shape[1] == 1 else rel.min(axis=1))
        d *= inv_scale2
        dots = np.einsum("bskd,bjd->bskj", desc[:, lo:t], desc[:, t])
        u = np.maximum(desc_sq[:, lo:t, :, None] + desc_sq[:, t, None, None, :] - 2.0 * dots,
                       0.0)
        edge = lambda_d * d + lambda_u * u * span[None, :, None, None]
        edge += np.where(span > 1, lambda_o, 0.0)[None, :, None, None]
        prev_cost = np.where(reach[:, :, None], cost[:, lo:t], np.inf)  # (B, S, K)
        total = (prev_cost[:, :, :, None] + edge).reshape(n_batch, -1, n_cand)
        best = np.argmin(total, axis=1)  # (B, K) flat index over (S, K_prev)
        best_val = total[bidx, best, np.arange(n_cand)[None, :]]
        via_edge = best_val + weight[:, t]
        use_start = cost_start[:, t] < via_edge
        cost[:, t] = np.where(use_start, cost_start[:, t], via_edge)
        back_t[:, t] = np.where(use_start, -1, lo + best // n_cand)
        back_k[:, t] = np.where(use_start, -1, best % n_cand)
    return cost, back_t, back_k


def shortest_paths(pos: np.ndarray, desc: np.ndarray, node_w: np.ndarray,
                   keyframes: np.ndarray, *, lambda_d: float, lambda_u: float,
                   lambda_o: float, skip: int, motion_scale: float,
                   reference: np.ndarray | None = None,
                   penalty: np.ndarray | None = None) -> PathResult:
    """Solve Eq. 1 for a batch of candidate graphs.

    Parameters
    ----------
    pos : ndarray, shape (B, T, K, 2)
        Candidate positions ``(x, y)``; padding entries may hold anything finite.
    desc : ndarray, shape (B, T, K, D)
        Unit descriptors of the candidates.
    node_w : ndarray, shape (B, T, K)
        Node weights ``min_k a(p_t, c_k)``; ``inf`` marks padding (no node).
    keyframes : ndarray of bool, shape (B, T)
        Frames that hold a keyframe: they cannot be skipped (their only finite node is
        the keyframe).
    lambda_d, lambda_u, lambda_o : float
        Weights of Eq. 1 and of the skip edges.
    skip : int
        m, the longest jump of an edge in frames.
    motion_scale : float
        Pixels that make a velocity term of 1.
    reference : ndarray, shape (R, T, 2) or (B, R, T, 2), optional
        Reference motion paths (an addition to Eq. 1): the velocity term of an edge is
        the smallest of the paper's ``||x_t - x_t'||^2`` and the same displacement
        measured relative to each reference's displacement over the edge, so a point
        moving like a reference is not charged for it. None is Eq. 1 as written.
    penalty : ndarray, shape (B, T, K), optional
        Extra node cost used to find alternative paths; not counted in ``cost``.

    Returns
    -------
    PathResult
    """
    pos = np.asarray(pos, dtype=np.float64)
    desc = np.asarray(desc, dtype=np.float32)
    node_w = np.asarray(node_w, dtype=np.float64)
    keyframes = np.asarray(keyframes, dtype=bool)
    n_batch, n_frames, n_cand = node_w.shape
    m = max(1, int(skip))
    weight = node_w if penalty is None else node_w + penalty
    if reference is not None:
        reference = np.asarray(reference, dtype=np.float64)
        reference = np.broadcast_to(reference, (n_batch, *reference.shape[-3:]))
    cost, back_t, back_k = _forward_tables(pos, desc, weight, keyframes, lambda_d, lambda_u,
                                           lambda_o, m, motion_scale, reference)
    frame_idx = np.arange(n_frames)
    # An early end at frame t skips t+1..T-1 (allowed if none of them is a keyframe).
    later_kf = np.flip(np.maximum.accumulate(np.flip(keyframes, axis=1), axis=1), axis=1)
    kf_after = np.concatenate([later_kf[:, 1:], np.zeros((n_batch, 1), bool)], axis=1)
    end_ok = (frame_idx[None, :] >= n_frames - m) & ~kf_after
    hidden_after = n_frames - 1 - frame_idx
    end_cost = hidden_end_cost(hidden_after, lambda_o)[None, :]
    final = cost + np.where(end_ok, end_cost, np.inf)[:, :, None]
    flat = final.reshape(n_batch, -1)
    best_end = np.argmin(flat, axis=1)
    total_cost = flat[np.arange(n_batch), best_end]

    nodes = np.full((n_batch, n_frames), -1, dtype=np.int64)
    path_pen = np.zeros(n_batch)
    for b in range(n_batch):
        if not np.isfinite(total_cost[b]):
            continue
        t, k = divmod(int(best_end[b]), n_cand)
        while t >= 0:
            nodes[b, t] = k
            if penalty is not None:
                path_pen[b] += penalty[b, t, k]
            t, k = int(back_t[b, t, k]), int(back_k[b, t, k])
    visible = nodes >= 0
    chosen = np.take_along_axis(pos, np.maximum(nodes, 0)[:, :, None, None], axis=2)[:, :, 0]
    positions = interpolate_hidden(chosen, visible)
    return PathResult(nodes=nodes, positions=positions, visible=visible,
                      cost=total_cost - path_pen)


def interpolate_hidden(positions: np.ndarray, visible: np.ndarray) -> np.ndarray:
    """Fill hidden frames by linear interpolation between visible ones.

    Parameters
    ----------
    positions : ndarray, shape (B, T, 2)
    visible : ndarray of bool, shape (B, T)

    Returns
    -------
    filled : ndarray, shape (B, T, 2)
        Hidden frames before the first / after the last visible frame take its position;
        a problem with no visible frame is all NaN.
    """
    out = np.array(positions, dtype=np.float64, copy=True)
    frames = np.arange(out.shape[1])
    for b in range(out.shape[0]):
        vis = visible[b]
        if not vis.any():
            out[b] = np.nan
            continue
        if vis.all():
            continue
        for axis in range(2):
            out[b, :, axis] = np.interp(frames, frames[vis], out[b, vis, axis])
    return out


#: Most bytes of candidate descriptors batched into one pass of :func:`via_nodes`.
VIA_BATCH_BYTES = 64 * 1024 * 1024


class ViaNodes:
    """Best paths forced through each node, for one candidate graph ("via-node" routes).

    With the cost-to-come of every node from a forward pass and its cost-to-go from the
    same dynamic programme run backwards in time, the cheapest path through node
    ``(t, k)`` costs ``cost[t, k]``, for every node at once; :meth:`path` recovers it.
    Built by :func:`via_nodes` (one graph or several in one batched pass).

    Parameters
    ----------
    pos : ndarray, shape (T, K, 2)
    node_w : ndarray, shape (T, K)
    fwd, rev : tuple of (cost, back_t, back_k), each (T, K)
        The forward tables and those of the same programme run backwards in time (its
        frame 0 is the clip's last).

    Attributes
    ----------
    cost : ndarray, shape (T, K)
        Energy of the best path through each node (``inf`` for padding).
    """

    def __init__(self, pos: np.ndarray, node_w: np.ndarray, fwd: tuple, rev: tuple) -> None:
        self.pos = pos
        self._fwd = (fwd[1], fwd[2])
        self._rev = (rev[1], rev[2])
        finite = np.isfinite(node_w)
        with np.errstate(invalid="ignore"):
            total = fwd[0] + rev[0][::-1] - np.where(finite, node_w, 0.0)
        self.cost = np.where(finite & np.isfinite(total), total, np.inf)

    def path(self, t: int, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Nodes (T,), positions (T, 2) and visibility (T,) of the best path via (t, k)."""
        n_frames = self.pos.shape[0]
        nodes = np.full(n_frames, -1, dtype=np.int64)
        back_t, back_k = self._fwd
        ft, fk = t, k
        while ft >= 0:
            nodes[ft] = fk
            ft, fk = int(back_t[ft, fk]), int(back_k[ft, fk])
        back_t, back_k = self._rev
        rt, rk = n_frames - 1 - t, k
        while rt >= 0:
            nodes[n_frames - 1 - rt] = rk
            rt, rk = int(back_t[rt, rk]), int(back_k[rt, rk])
        visible = nodes >= 0
        chosen = self.pos[np.arange(n_frames), np.maximum(nodes, 0)]
        positions = interpolate_hidden(chosen[None], visible[None])[0]
        return nodes, positions, visible


def via_nodes(graphs: list[tuple], **dp) -> list[ViaNodes]:
    """:class:`ViaNodes` of several graphs of one clip, their forward and backward passes
    batched into as few dynamic programmes as the byte budget allows.

    The passes are loops over frames of small array operations, so their time is mostly
    per-operation overhead: the via-node tables of a look-alike group of five, one pass
    each, took half of a re-solve after a drag (goat, 20 points: 0.16 of 0.31 s).
    Graphs with fewer candidates than the widest are padded with nodes of infinite
    weight, which no path takes: the tables are those of each graph alone.

    Parameters
    ----------
    graphs : list of (pos (T, K_i, 2), desc (T, K_i, D), node_w (T, K_i), keyframes (T,))
        Graphs of the same T and D.
    **dp
        ``lambda_d, lambda_u, lambda_o, skip, motion_scale`` and optionally
        ``reference`` (R, T, 2) or (1, R, T, 2), as for :func:`shortest_paths`.

    Returns
    -------
    list of ViaNodes, in the order of ``graphs``
    """
    ref = dp.pop("reference", None)
    if ref is not None:
        ref = np.asarray(ref, dtype=np.float64)
        ref = ref.reshape(ref.shape[-3:])  # (R, T, 2)
    out: list[ViaNodes] = []
    if not graphs:
        return out
    n_frames, _, dim = np.shape(graphs[0][1])
    kmax = max(np.shape(g[2])[1] for g in graphs)
    per_graph = 2 * n_frames * kmax * dim * 4
    per_batch = max(1, VIA_BATCH_BYTES // per_graph)
    for lo in range(0, len(graphs), per_batch):
        chunk = graphs[lo:lo + per_batch]
        n = len(chunk)
        pos = np.zeros((2 * n, n_frames, kmax, 2))
        desc = np.zeros((2 * n, n_frames, kmax, dim), np.float32)
        weight = np.full((2 * n, n_frames, kmax), np.inf)
        keyframes = np.zeros((2 * n, n_frames), bool)
        for i, (p, d, w, kf) in enumerate(chunk):
            k = np.shape(w)[1]
            # Row i runs forward in time, row n + i backward.
            pos[i, :, :k], pos[n + i, :, :k] = p, np.asarray(p)[::-1]
            desc[i, :, :k], desc[n + i, :, :k] = d, np.asarray(d)[::-1]
            weight[i, :, :k], weight[n + i, :, :k] = w, np.asarray(w)[::-1]
            keyframes[i], keyframes[n + i] = kf, np.asarray(kf)[::-1]
        reference = None
        if ref is not None:
            reference = np.concatenate([np.broadcast_to(ref, (n, *ref.shape)),
                                        np.broadcast_to(ref[:, ::-1], (n, *ref.shape))])
        cost, back_t, back_k = _forward_tables(pos, desc, weight, keyframes, **dp,
                                               reference=reference)
        for i, (p, _d, w, _kf) in enumerate(chunk):
            k = np.shape(w)[1]
            out.append(ViaNodes(
                np.asarray(p, dtype=np.float64), np.asarray(w, dtype=np.float64),
                (cost[i, :, :k], back_t[i, :, :k], back_k[i, :, :k]),
                (cost[n + i, :, :k], back_t[n + i, :, :k], back_k[n + i, :, :k])))
    return out


def path_energy(positions: np.ndarray, visible: np.ndarray, desc: np.ndarray,
                node_w: np.ndarray, *, lambda_d: float, lambda_u: float, lambda_o: float,
                skip: int, motion_scale: float,
                reference: np.ndarray | None = None) -> float:
    """E_tr (Eq. 1, with the skip edges and hidden ends of :func:`shortest_paths`) of one
    given trajectory.

    Parameters
    ----------
    positions : ndarray, shape (T, 2)
    visible : ndarray of bool, shape (T,)
    desc : ndarray, shape (T, D)
        Descriptors at the positions (only visible frames are read).
    node_w : ndarray, shape (T,)
        ``min_k a`` at the positions (only visible frames are read).
    reference : ndarray, shape (R, T, 2), optional
        As for :func:`shortest_paths`.

    Returns
    -------
    energy : float
        ``inf`` when the trajectory has no visible frame or jumps further than ``skip``.
    """
    parts = _path_parts(positions, visible, desc, node_w, lambda_d=lambda_d,
                        lambda_u=lambda_u, lambda_o=lambda_o, skip=skip,
                        motion_scale=motion_scale, reference=reference)
    if parts is None:
        return float("inf")
    velocity, update, skips, nodes, ends = parts
    return float((velocity + update + skips).sum() + nodes.sum() + ends.sum())


def energy_terms(positions: np.ndarray, visible: np.ndarray, desc: np.ndarray,
                 node_w: np.ndarray, **weights) -> dict[str, float]:
    """:func:`path_energy` split by term: ``appearance`` (the node weights ``min_k a``),
    ``velocity`` (``lambda_d d``), ``update`` (``lambda_u u``, times the span of a skip
    edge) and ``occlusion`` (``lambda_o`` per skip edge and per hidden end frame); they
    sum to :func:`path_energy`. All ``inf`` where that is. Arguments as for it."""
    parts = _path_parts(positions, visible, desc, node_w, **weights)
    if parts is None:
        return dict.fromkeys(("appearance", "velocity", "update", "occlusion"), float("inf"))
    velocity, update, skips, nodes, ends = parts
    return {"appearance": float(nodes.sum()), "velocity": float(velocity.sum()),
            "update": float(update.sum()), "occlusion": float(skips.sum() + ends.sum())}


def _path_parts(positions, visible, desc, node_w, *, lambda_d, lambda_u, lambda_o, skip,
                motion_scale, reference=None):
    """Per-edge velocity, update and skip costs, per-node weights and the hidden ends'
    costs of a trajectory, or None where it has no visible frame or jumps too far."""
    frames = np.flatnonzero(visible)
    if len(frames) == 0:
        return None
    span = np.diff(frames)
    if np.any(span > skip):
        return None
    pos = np.asarray(positions, dtype=np.float64)[frames]
    diff = np.diff(pos, axis=0)
    d = np.sum(diff * diff, axis=1)
    if reference is not None:
        ref = np.asarray(reference, dtype=np.float64)[:, frames]
        rel = diff[None] - np.diff(ref, axis=1)
        d = np.minimum(d, np.sum(rel * rel, axis=-1).min(axis=0))
    dv = np.asarray(desc, dtype=np.float64)[frames]
    u = np.sum(np.diff(dv, axis=0) ** 2, axis=1)
    ends = hidden_end_cost(np.array([frames[0], len(visible) - 1 - frames[-1]]), lambda_o)
    return (lambda_d * d / float(motion_scale) ** 2, lambda_u * u * span,
            np.where(span > 1, lambda_o, 0.0), np.asarray(node_w, dtype=np.float64)[frames],
            ends)
