"""Ambiguity handling (paper "Ambiguity Handling", Eq. 2, Fig. 5).

Points that look alike are grouped; for each point of a group we collect a few candidate
trajectories (its shortest path and alternatives that overlap it, and each other, on at
most ``T/4`` frames and cost at most 4x as much); then we pick one trajectory per point
minimising ``sum_i E_tr(x_i)/T + beta * sum_{i<j} E_o(x_i, x_j)`` greedily.

Two choices the paper leaves open, decided here:

- ``E_tr`` enters Eq. 2 divided by the energy of a trajectory hidden throughout (one
  skip every m frames: ``lambda_o * T / m``), so both terms of Eq. 2 are fractions: 0
  for a perfect track, about 1 for giving up, and ``E_o`` the fraction of the frames
  two tracks share. The overall scale of Eq. 1 is otherwise arbitrary (scaling every
  weight scales E_tr), and this unit makes the paper's ``beta = 0.25`` weigh a collapse
  over the whole clip like a quarter of that worst energy.
- Alternatives are "via-node" paths: the cheapest path forced through a node away from
  the trajectories already taken (all such costs come from one forward and one backward
  pass of the dynamic programme), cheapest first, kept when they satisfy the overlap
  and cost limits. Keyframe frames, where every trajectory of a point coincides
  by construction, do not count as overlap.
- The overlap limit applies to the ambiguous stretch: from the frame where the point's
  best track first comes near another member's best track to the end of the clip (T in
  "T/4" is that stretch's length). Counting the frames before it would rule
  out exactly the alternatives that matter, those that agree until two look-alikes
  meet and differ afterwards. A point that never comes near another needs no
  alternatives.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components

from livesketch.tracking.descriptors import squared_distances
from livesketch.tracking.runs import true_runs
from livesketch.tracking.shortest_path import ViaNodes, shortest_paths, via_nodes


def appearance_groups(desc: np.ndarray, threshold: float) -> list[list[int]]:
    """Connected groups of points whose descriptors are within ``threshold``.

    Parameters
    ----------
    desc : ndarray, shape (P, 128)
        One descriptor per point (its first keyframe's).
    threshold : float
        Squared-distance limit for "similar appearance" (the ``u`` of Eq. 1).

    Returns
    -------
    groups : list of list of int
        Indices into ``desc``; every point is in exactly one group, sorted.
    """
    n = len(desc)
    if n == 0:
        return []
    close = squared_distances(desc, desc) < threshold
    _, labels = connected_components(csr_matrix(close), directed=False)
    groups: dict[int, list[int]] = {}
    for i, label in enumerate(labels):
        groups.setdefault(int(label), []).append(i)
    return sorted(groups.values())


def overlap_frames(pos_a: np.ndarray, vis_a: np.ndarray, pos_b: np.ndarray,
                   vis_b: np.ndarray, radius: float,
                   ignore: np.ndarray | None = None) -> np.ndarray:
    """Number of frames where two trajectories are both visible and within ``radius``.

    Parameters
    ----------
    pos_a, pos_b : ndarray, shape (..., T, 2)
        Broadcastable trajectories.
    vis_a, vis_b : ndarray of bool, shape (..., T)
    radius : float
    ignore : ndarray of bool, shape (T,), optional
        Frames not to count.

    Returns
    -------
    count : ndarray of int, shape (...)
    """
    near = np.sum((pos_a - pos_b) ** 2, axis=-1) < radius * radius
    both = near & vis_a & vis_b
    if ignore is not None:
        both = both & ~ignore
    return np.sum(both, axis=-1)


def alternative_paths(pos, desc, node_w, keyframes, best_positions,
                      best_visible, best_cost, *, n_paths: int, max_overlap: float,
                      max_cost_ratio: float, overlap_radius: float, start: int = 0,
                      via: ViaNodes | None = None, **dp) -> list:
    """Candidate trajectories of one point: its best path plus limited-overlap alternatives.

    Parameters
    ----------
    pos, desc, node_w, keyframes : ndarray
        One point's graph, shapes (T, K, 2), (T, K, D), (T, K), (T,).
    best_positions, best_visible : ndarray
        Its shortest path, (T, 2), (T,).
    best_cost : float
    n_paths : int
        At most this many trajectories in all.
    max_overlap : float
        Frames two trajectories may share (counted from ``start`` on).
    max_cost_ratio : float
    overlap_radius : float
    start : int
        First frame of the ambiguous stretch: before it, alternatives may coincide with
        the best path (and are not pushed away from it).
    via : ViaNodes, optional
        The graph's via-node tables, when computed already (:func:`via_nodes` builds
        those of a whole group in one pass).
    **dp
        ``lambda_d, lambda_u, lambda_o, skip, motion_scale`` of :func:`shortest_paths`.

    Returns
    -------
    paths : list of (cost, positions (T, 2), visible (T,))
        The best path first.
    """
    accepted = [(float(best_cost), best_positions, best_visible)]
    if n_paths <= 1:
        return accepted
    ignore = keyframes.copy()
    ignore[:start] = True
    limit_cost = max_cost_ratio * max(float(best_cost), 1e-9)
    if via is None:
        via = via_nodes([(pos, desc, node_w, keyframes)], **dp)[0]
    open_nodes = np.isfinite(via.cost) & (via.cost <= limit_cost)
    open_nodes[:start] = False
    open_nodes &= ~keyframes[:, None]
    r2 = overlap_radius**2
    for _attempt in range(8 * n_paths):
        far = open_nodes.copy()
        for _, apos, avis in accepted:
            near = np.sum((pos - apos[:, None, :]) ** 2, axis=-1) < r2
            far &= ~(near & avis[:, None])
        if not far.any():
            break
        t, k = np.unravel_index(np.argmin(np.where(far, via.cost, np.inf)), far.shape)
        nodes, positions, visible = via.path(int(t), int(k))
        # Whatever happens, do not try the nodes of this path again.
        hit = nodes >= 0
        open_nodes[np.flatnonzero(hit), nodes[hit]] = False
        shared = [overlap_frames(positions, visible, apos, avis, overlap_radius, ignore)
                  for _, apos, avis in accepted]
        if max(shared) > max_overlap:
            continue
        accepted.append((float(via.cost[t, k]), positions, visible))
        if len(accepted) >= n_paths:
            break
    return accepted


def joint_selection(options: list[list], n_frames: int, beta: float,
                    overlap_radius: float, energy_unit: float = 1.0) -> list[int]:
    """Greedy minimisation of Eq. 2 over one group.

    Parameters
    ----------
    options : list (one per point) of list of (cost, positions (T, 2), visible (T,))
        Candidate trajectories; the first of each is the point's best.
    n_frames : int
        T, which normalises the overlap duration.
    energy_unit : float
        E_tr is divided by this (see the module notes: the energy of a track hidden
        throughout, ``lambda_o * T / m``).
    beta : float
    overlap_radius : float

    Returns
    -------
    choice : list of int
        The selected trajectory index per point.
    """
    n = len(options)
    choice = [0] * n
    if n < 2:
        return choice
    costs = [np.array([o[0] for o in opts]) / energy_unit for opts in options]
    # Pairwise overlap energies between every option of i and every option of j.
    eo: dict[tuple[int, int], np.ndarray] = {}
    for i in range(n):
        pi = np.stack([o[1] for o in options[i]])[:, None]
        vi = np.stack([o[2] for o in options[i]])[:, None]
        for j in range(i + 1, n):
            pj = np.stack([o[1] for o in options[j]])[None]
            vj = np.stack([o[2] for o in options[j]])[None]
            eo[i, j] = overlap_frames(pi, vi, pj, vj, overlap_radius) / n_frames
            eo[j, i] = eo[i, j].T

    def point_energy(i: int, ci: int) -> float:
        return costs[i][ci] + beta * sum(eo[i, j][ci, choice[j]] for j in range(n) if j != i)

    for _ in range(4 * n * max(len(o) for o in options)):
        order = sorted(range(n), key=lambda i: -point_energy(i, choice[i]))
        improved = False
        for i in order:
            current = point_energy(i, choice[i])
            energies = [point_energy(i, c) for c in range(len(options[i]))]
            best = int(np.argmin(energies))
            if energies[best] < current - 1e-12:
                choice[i] = best
                improved = True
                break
        if not improved:
            break
    return choice


def crossing_swaps(tracks: list[tuple[np.ndarray, np.ndarray]], radius: float,
                   reach: int = 4) -> list[tuple[int, int, int]]:
    """Pairs of trajectories that meet and part the wrong way round (an addition to the
    paper's Eq. 2).

    Eq. 1 has no term for a change of direction, and E_o of Eq. 2 only sees two tracks
    on one spot: when two look-alikes cross, two tracks that each lag behind their part,
    meet and turn back (each ends on the other's part) overlap on as few frames as the
    right pair, and cost less (turning back is slower than crossing). So after each
    meeting we compare the pair's two ways of parting: as they are, and with their tails
    exchanged at the closest approach. The second-order term is the change of velocity
    from before the meeting to after it, summed over both tracks; the exchange is
    proposed when it is smaller.

    Two tracks can also meet while hidden: when one look-alike passes in front of the
    other, both tracks may skip the same frames (Fig. 4's skip edges) and come back on
    each other's part, the turn made out of sight and the tracks never near (at 320x240
    the benchmark's pair skip together while a disc radius, 13 px, apart). So over a
    hidden stretch a track is also continued with its velocity entering the stretch, and
    the tracks meet where either the tracks or these continuations come within
    ``radius`` on frames where both are hidden (a track seen there is where it is seen);
    the velocities are then compared on the frames where both are seen, before and after
    the hidden stretches around the meeting.

    Parameters
    ----------
    tracks : list of (positions (T, 2), visible (T,))
    radius : float
        Two tracks within this many px meet.
    reach : int
        Frames before and after the meeting over which the velocities are measured.

    Returns
    -------
    swaps : list of (i, j, frame)
        Exchange the tails of tracks ``i`` and ``j`` from ``frame`` on (the first frame
        after the closest approach), earliest meeting first.
    """
    out = []
    n_frames = len(tracks[0][0]) if tracks else 0
    ahead = [_continue_hidden(pos, vis, reach) for pos, vis in tracks]
    for i in range(len(tracks)):
        for j in range(i + 1, len(tracks)):
            pi, pj = tracks[i][0], tracks[j][0]
            gap = np.linalg.norm(pi - pj, axis=1)
            unseen = ~tracks[i][1] & ~tracks[j][1]
            gap[unseen] = np.minimum(gap[unseen],
                                     np.linalg.norm(ahead[i] - ahead[j], axis=1)[unseen])
            near = np.flatnonzero(gap < radius)
            if len(near) == 0:
                continue
            # Each run of frames where they are near is a meeting: the first one may be
            # two points clicked close together, or a near pass, and a later one the
            # crossing.
            breaks = np.flatnonzero(np.diff(near) > 1)
            seen = np.flatnonzero(tracks[i][1] & tracks[j][1])
            for run in np.split(near, breaks + 1):
                a, b = int(run[0]), int(run[-1])
                closest = a + int(np.argmin(gap[a:b + 1]))
                if unseen[a:b + 1].any():
                    # Met out of sight: widened to the frames where both are seen.
                    before, after = seen[seen <= a], seen[seen >= b]
                    if len(before) == 0 or len(after) == 0:
                        continue
                    a, b = int(before[-1]), int(after[0])
                lo, hi = a - reach, b + reach
                if lo < 0 or hi >= n_frames:
                    continue  # met at the clip's edge: no before or after to compare
                window = (lo, a, b, hi)
                kept = _turn(pi, pi, window) + _turn(pj, pj, window)
                exchanged = _turn(pi, pj, window) + _turn(pj, pi, window)
                if exchanged < kept:
                    out.append((i, j, closest + 1))
    return sorted(out, key=lambda s: s[2])


def _continue_hidden(positions: np.ndarray, visible: np.ndarray, reach: int) -> np.ndarray:
    """Positions (T, 2) with each hidden stretch after a seen frame continued at the
    velocity over the ``reach`` frames before it (seen frames unchanged)."""
    out = np.array(positions, dtype=np.float64, copy=True)
    for h0, h1 in true_runs(~np.asarray(visible, dtype=bool)):
        if h0 == 0:
            continue  # hidden from the start: no velocity to continue
        last = h0 - 1
        first = max(0, last - reach)
        v = (out[last] - out[first]) / max(last - first, 1)
        out[h0:h1] = out[last] + v * np.arange(1, h1 - h0 + 1)[:, None]
    return out


def follow_path(pos, desc, node_w, keyframes, target_positions, target_visible,
                radius: float, **dp) -> tuple[float, np.ndarray, np.ndarray]:
    """The cheapest trajectory of one point (Eq. 1) that stays within ``radius`` of a given
    track on the frames that track is seen, and is free on the others.

    An exchange of tails (:func:`crossing_swaps`) joins the hidden stretch of one track
    before the meeting to the other's after it; when the two together are longer than a
    skip can jump, the exchanged track is no path of the graph, and this finds the point's
    own path along it (its candidates through the stretch, e.g. the front look-alike,
    never hidden, seen while the other passes behind it).

    Parameters
    ----------
    pos, desc, node_w, keyframes : ndarray
        One point's graph, shapes (T, K, 2), (T, K, D), (T, K), (T,).
    target_positions : ndarray, shape (T, 2)
    target_visible : ndarray of bool, shape (T,)
    radius : float
    **dp
        As for :func:`shortest_paths`.

    Returns
    -------
    cost : float
        E_tr of the path (``inf`` when there is none).
    positions : ndarray, shape (T, 2)
    visible : ndarray of bool, shape (T,)
    """
    near = np.sum((pos - target_positions[:, None]) ** 2, axis=-1) < radius * radius
    keep = near | ~target_visible[:, None] | keyframes[:, None]
    res = shortest_paths(pos[None], desc[None], np.where(keep, node_w, np.inf)[None],
                         keyframes[None], **dp)
    return float(res.cost[0]), res.positions[0], res.visible[0]


def _turn(before: np.ndarray, after: np.ndarray, window: tuple[int, int, int, int]) -> float:
    """Squared change of velocity (px/frame) from ``before`` entering a meeting to
    ``after`` leaving it; ``window`` is (lo, a, b, hi): frames lo..a before, b..hi after."""
    lo, a, b, hi = window
    v_in = (before[a] - before[lo]) / max(a - lo, 1)
    v_out = (after[hi] - after[b]) / max(hi - b, 1)
    return float(np.sum((v_out - v_in) ** 2))
