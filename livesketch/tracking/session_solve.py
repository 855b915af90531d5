"""The solve stage of a tracker session: Eq. 1 and Eq. 2.

The common motion the velocity term is measured against, the ambiguity groups, the
shortest path of each point (one batched dynamic programme), the alternative paths and
joint selection of a group (Eq. 2), and the crossing check after it.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from livesketch.tracking.ambiguity import (
    alternative_paths,
    appearance_groups,
    crossing_swaps,
    follow_path,
    joint_selection,
)
from livesketch.tracking.appearance import APPEARANCE_SIZE, appearance_at
from livesketch.tracking.descriptors import squared_distances
from livesketch.tracking.session_state import TrackResult, _Chain
from livesketch.tracking.shortest_path import (
    interpolate_hidden,
    path_energy,
    shortest_paths,
    via_nodes,
)


class SolveStage:
    """Eq. 1-2 for :class:`~livesketch.tracking.session.TrackerSession` (a mixin)."""

    def _chain_motion(self, pids: list[int]) -> np.ndarray:
        """Cumulative median motion of the points' Lucas-Kanade chains, (T, 2).

        An addition to the paper (its velocity term is ``||x_t - x_{t+1}||^2``, which
        charges every pixel of motion): the points a user clicks on one object move
        together, so the velocity term is measured relative to their common motion. Per
        frame step t -> t+1 we take the median, over every chain step of every point,
        of the local tracker's displacement (0 where no chain covers the step, which is
        the paper's term), and accumulate it into a reference path ``R`` with
        ``R[0] = 0``. An edge's velocity term is then the smaller of the paper's and the
        one relative to ``R`` (:func:`livesketch.tracking.shortest_path.shortest_paths`):
        a candidate moving with the points pays nothing for that motion, and one standing
        still pays nothing either (chains can all drift onto a panning background, as on
        DAVIS libby, so the reference alone is not trusted). With ``coherent_motion`` off
        the paper's term is used alone. (Each point's own chains as a second reference
        made every bench row worse: following a chain became free wherever Lucas-Kanade
        stalled or jumped; synthetic delta_avg 0.900 -> 0.840.)
        """
        n = self.n_frames
        p = self.params
        ref = np.zeros((n, 2))
        if not p.coherent_motion or n < 2:
            return ref
        starts, steps, wheres = [], [], []
        for pid in pids:
            for chain in self._points[pid].chains.values():
                if chain.motion is None:
                    chain.motion = self._steady_steps(chain, self._points[pid].kf_desc)
                starts.append(chain.motion[0])
                steps.append(chain.motion[1])
                wheres.append(chain.motion[2])
        if not starts:
            return ref
        first = np.concatenate(starts)
        step = np.concatenate(steps)
        where = np.concatenate(wheres)
        order = np.argsort(first, kind="stable")
        first, step, where = first[order], step[order], where[order]
        bounds = np.searchsorted(first, np.arange(n))
        bounds = np.append(bounds, len(first))
        tolerance = p.flow_tolerance * self.motion_scale
        med = _step_medians(first, step, bounds, n)
        # A common motion is one that two places share: chains within half a Lucas-Kanade
        # window of each other follow one patch (two look-alikes' chains once one has
        # jumped onto the other), which is no more than a chain of its own; and the
        # median of two chains that disagree is a motion neither has.
        share = np.sum((step - med[first]) ** 2, axis=1) <= (0.5 * tolerance) ** 2
        hi = np.full((n - 1, 2), -np.inf)
        lo = np.full((n - 1, 2), np.inf)
        np.maximum.at(hi, first[share], where[share])
        np.minimum.at(lo, first[share], where[share])
        med[~((hi - lo).max(axis=1) >= 0.5 * p.lk_window)] = 0.0
        ref[1:] = np.cumsum(med, axis=0)
        return ref

    def _steady_steps(self, chain: _Chain, kf_desc: dict[int, np.ndarray]) -> tuple:
        """A chain's steps whose patch stays steady: first frames (S,), steps (S, 2) from
        frame t to t + 1, positions on frame t (S, 2)."""
        direction, kf, xy = chain.key[:3]
        frames = np.concatenate([[kf], chain.frames])
        pos = np.concatenate([np.asarray(xy, dtype=np.float64)[None], chain.pos])
        desc = np.concatenate([kf_desc[kf][None], chain.desc])
        step = np.diff(pos, axis=0)
        # A step whose patch changes a lot (the point covered, the flow jumping to an
        # occluder's edge) says nothing about the object's motion.
        steady = np.sum((desc[1:] - desc[:-1]) ** 2, axis=1) <= self.params.steady_update
        first, where = frames[:-1], pos[:-1]
        if direction == "b":  # frames descend: the step t+1 -> t, reversed
            first, step, where = frames[1:], -step, pos[1:]
        return first[steady], step[steady], where[steady]

    def _groups(self, snapshot: dict[int, dict]) -> list[list[int]]:
        pids = sorted(snapshot)
        if not pids:
            return []
        desc = np.stack([self._points[p].kf_desc[min(snapshot[p])] for p in pids])
        return [[pids[i] for i in g]
                for g in appearance_groups(desc, self.params.group_threshold)]

    def _group_of(self, point_id: int) -> list[int]:
        pids = [p for p, pt in self._points.items() if pt.kf_desc]
        if point_id not in pids:
            return [point_id]
        snap = {p: {min(self._points[p].kf_desc): None} for p in pids}
        for g in self._groups(snap):
            if point_id in g:
                return g
        return [point_id]

    def _dp_args(self) -> dict:
        """Weights of Eq. 1 for the solvers, with the common-motion reference (1, T, 2)
        (the same for every point; the solvers broadcast it over a batch)."""
        p = self.params
        ref = self._reference[None] if p.coherent_motion else None
        return dict(lambda_d=p.lambda_d, lambda_u=p.lambda_u, lambda_o=p.lambda_o,
                    skip=p.skip, motion_scale=self.motion_scale, reference=ref)

    def _solve_group(self, group: list[int], snapshot: dict[int, dict],
                     versions: dict[int, int]) -> dict[int, TrackResult]:
        p = self.params
        graphs: dict[int, tuple] = {}

        def graph(pid: int) -> tuple:
            # Built on first use: a point whose best path is current and that meets no
            # other member needs none.
            if pid not in graphs:
                graphs[pid] = self._graph(pid, snapshot[pid])
            return graphs[pid]

        need = [pid for pid in group if self._points[pid].best is None
                or self._points[pid].best_version != versions[pid]]
        if need:
            kmax = max(graph(pid)[2].shape[1] for pid in need)
            stacked = [_pad_graph(graph(pid), kmax) for pid in need]
            res = shortest_paths(np.stack([s[0] for s in stacked]),
                                 np.stack([s[1] for s in stacked]),
                                 np.stack([s[2] for s in stacked]),
                                 np.stack([s[3] for s in stacked]), **self._dp_args())
            for b, pid in enumerate(need):
                pt = self._points[pid]
                pt.best = TrackResult(res.positions[b], res.visible[b], float(res.cost[b]))
                pt.best_version = versions[pid]
        if len(group) == 1:
            pt = self._points[group[0]]
            return {group[0]: pt.best}
        starts = {}
        for pid in group:
            others = [self._points[q].best for q in group if q != pid]
            starts[pid] = _first_encounter(self._points[pid].best, others,
                                           p.ambiguity_radius)
        # Alternatives are looked for only with more than one path per point.
        meeting = [pid for pid in group if starts[pid] is not None] if p.n_paths > 1 else []
        vias = dict(zip(meeting, via_nodes([graph(pid) for pid in meeting],
                                           **self._dp_args()), strict=True))
        options = []
        for pid in group:
            pt = self._points[pid]
            start = starts[pid]
            if start is None:
                options.append([(pt.best.cost, pt.best.positions, pt.best.visible)])
                continue
            pos, desc, node_w, kf = graph(pid)
            options.append(alternative_paths(
                pos, desc, node_w, kf, pt.best.positions, pt.best.visible, pt.best.cost,
                n_paths=p.n_paths,
                max_overlap=p.max_overlap_fraction * (self.n_frames - start),
                max_cost_ratio=p.max_cost_ratio, overlap_radius=p.overlap_radius,
                start=start, via=vias.get(pid), **self._dp_args()))
        unit = max(p.lambda_o, 1e-9) * self.n_frames / p.skip
        choice = joint_selection(options, self.n_frames, p.beta, p.overlap_radius, unit)
        out = {}
        for pid, opts, c in zip(group, options, choice, strict=True):
            cost, positions, visible = opts[c]
            out[pid] = TrackResult(positions, visible, cost)
        if p.untangle_crossings:
            self._untangle(group, out, snapshot, graph)
        return out

    def _untangle(self, group: list[int], out: dict[int, TrackResult],
                  snapshot: dict[int, dict], graph: Callable[[int], tuple]) -> None:
        """Exchange the tails of two tracks that met and turned back (see
        :func:`livesketch.tracking.ambiguity.crossing_swaps`, an addition to the paper),
        when the exchanged pair's E_tr stays within ``max_cost_ratio`` of the kept one;
        failing that, each point's cheapest path along its new tail, on the same test.
        With ``crossing_by_looks`` the exchanged tails must also not look less like
        their points than the kept ones (:meth:`_look_worse`): two look-alikes that meet
        and turn back (a bounce) must keep their identities. ``graph(point)`` is the
        point's candidate graph (:meth:`_graph`), built once per group solve."""
        p = self.params
        tracks = [(out[pid].positions, out[pid].visible) for pid in group]
        # Two tracks meet where their Lucas-Kanade windows share most of their pixels
        # (within half a window, as in _chain_motion): there the local tracker cannot
        # tell the two parts apart. Both tracks can lag their parts into a meeting and
        # turn back without coming within ambiguity_radius (a 160x120 look-alike pair,
        # discs of 6.7 px radius: 8.1 px at the closest, then swapped).
        for i, j, frame in crossing_swaps(tracks, 0.5 * p.lk_window):
            if max(snapshot[group[i]]) >= frame or max(snapshot[group[j]]) >= frame:
                continue  # a keyframe after the meeting already decides the tails
            a, b = out[group[i]], out[group[j]]
            new_a = _exchange(a, b, frame)
            new_b = _exchange(b, a, frame)
            new_a.cost = self._energy(group[i], new_a, snapshot[group[i]])
            new_b.cost = self._energy(group[j], new_b, snapshot[group[j]])
            if not new_a.cost + new_b.cost <= p.max_cost_ratio * (a.cost + b.cost):
                # Each point's own path along its new tail (where joining the two hidden
                # stretches makes one longer than a skip, or costlier than its own path).
                new_a = self._follow(graph(group[i]), new_a)
                new_b = self._follow(graph(group[j]), new_b)
            if not new_a.cost + new_b.cost <= p.max_cost_ratio * (a.cost + b.cost):
                continue
            if p.crossing_by_looks and self._look_worse(
                    frame, [(group[i], a, new_a), (group[j], b, new_b)], snapshot, graph):
                continue
            out[group[i]], out[group[j]] = new_a, new_b

    def _look_worse(self, frame: int, pairs: list, snapshot: dict[int, dict],
                    graph: Callable[[int], tuple]) -> bool:
        """Whether exchanged tails look less like their points than the kept ones do.

        ``pairs`` holds ``(point, kept track, exchanged track)`` for both points. On each
        frame from ``frame`` on where a point is seen both ways, the look of the part
        each tail is on (:meth:`_part_looks`) is compared, exchanged against kept; the
        exchange looks worse where more of those frames say so than say otherwise.
        A vote, not a sum: a kept track a few px off its part on some frames (it lagged
        into the meeting) must not outweigh every frame on which it sits on its own part.
        """
        diffs = []
        for pid, kept, new in pairs:
            both = kept.visible & new.visible
            both[:frame] = False
            if both.any():
                diffs.append(self._part_looks(pid, new, snapshot[pid], both, graph(pid))
                             - self._part_looks(pid, kept, snapshot[pid], both, graph(pid)))
        if not diffs:
            return False
        diff = np.concatenate(diffs)
        return int(np.sum(diff > 0)) > int(np.sum(diff < 0))

    def _part_looks(self, pid: int, track: TrackResult, keyframes: dict[int, tuple],
                    frames: np.ndarray, graph: tuple) -> np.ndarray:
        """How much the part a track is on looks like the point, on ``frames`` (T,) bool:
        the least ``min_k a`` of the track's own position and of the point's candidates
        (``graph``, see :meth:`_graph`) within ``ambiguity_radius`` of it, (F,).

        Not the track's position alone: Eq. 1's velocity term holds a fast point back,
        so both tails of a meeting can lag their parts by most of a part's radius, and
        then the look at the position says more about the lag than about the part
        (bounce clip at 192x144, the discs' centres half a radius apart at the meeting:
        the tails lag 5 px of an 8 px radius, and the exchanged ones looked better on
        every frame after the meeting although they sit on the other disc).
        """
        at = np.flatnonzero(frames)
        own = self._appearance(pid, track, keyframes, at)[1]
        pos, node_w = graph[0][at], graph[2][at]  # node_w is inf on empty slots
        r = self.params.ambiguity_radius
        near = np.sum((pos - track.positions[at, None]) ** 2, axis=-1) <= r * r
        return np.minimum(own, np.where(near, node_w, np.inf).min(axis=1, initial=np.inf))

    def _appearance(self, pid: int, track: TrackResult, keyframes: dict[int, tuple],
                    at: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Descriptors (F, D) of a track's positions on frames ``at`` (F,), and their
        ``min_k a`` against the point's ``keyframes`` (F,)."""
        pt = self._points[pid]
        if not len(at):
            return np.zeros((0, APPEARANCE_SIZE), np.float32), np.zeros(0)
        desc = appearance_at([self.cache.get(int(f)) for f in at], track.positions[at])
        q = np.stack([pt.kf_desc[f] for f in sorted(keyframes)])
        return desc, squared_distances(desc, q).min(axis=1)

    def _follow(self, graph: tuple, track: TrackResult) -> TrackResult:
        """A point's cheapest path along ``track`` on its candidate ``graph`` (see
        :func:`livesketch.tracking.ambiguity.follow_path`)."""
        cost, positions, visible = follow_path(
            *graph, track.positions, track.visible,
            self.params.ambiguity_radius, **self._dp_args())
        return TrackResult(positions, visible, cost)

    def _energy(self, pid: int, track: TrackResult, keyframes: dict[int, tuple]) -> float:
        """E_tr of a given track of a point (descriptors read at its visible positions)."""
        frames = np.flatnonzero(track.visible)
        desc = np.zeros((self.n_frames, APPEARANCE_SIZE), np.float32)
        node_w = np.zeros(self.n_frames)
        desc[frames], node_w[frames] = self._appearance(pid, track, keyframes, frames)
        return path_energy(track.positions, track.visible, desc, node_w,
                           **self._dp_args())


def _step_medians(first: np.ndarray, step: np.ndarray, bounds: np.ndarray,
                  n: int) -> np.ndarray:
    """Per frame step t -> t + 1, the median over the chain steps starting on frame t,
    (n - 1, 2), 0 where there are none: ``np.median(step[bounds[t]:bounds[t + 1]],
    axis=0)`` for every t at once (the middle value or half the sum of the two middle
    ones, the same figures). ``first`` (S,) is sorted and ``bounds`` (n + 1,) holds where
    each frame's steps begin in it. A median call per frame took 2-3 ms per re-solve."""
    med = np.zeros((n - 1, 2))
    start = bounds[:n - 1]
    count = bounds[1:n] - start
    have = count > 0
    if not np.isfinite(step).all():
        for t in np.flatnonzero(have):  # NaN propagates as np.median has it
            med[t] = np.median(step[bounds[t]:bounds[t + 1]], axis=0)
        return med
    lo = (start + (count - 1) // 2)[have]
    hi = (start + count // 2)[have]
    for c in range(2):
        # Sorted by frame, then by value: each frame's steps keep their place in order.
        ordered = step[np.lexsort((step[:, c], first)), c]
        med[have, c] = 0.5 * (ordered[lo] + ordered[hi])
    return med


def _exchange(head: TrackResult, tail: TrackResult, frame: int) -> TrackResult:
    """``head`` up to ``frame - 1`` followed by ``tail`` from ``frame`` on (cost unset)."""
    positions = np.concatenate([head.positions[:frame], tail.positions[frame:]])
    visible = np.concatenate([head.visible[:frame], tail.visible[frame:]])
    # Hidden frames around the exchange lie between a seen frame of each track.
    positions = interpolate_hidden(positions[None], visible[None])[0]
    return TrackResult(positions, visible, float("nan"))


def _first_encounter(track: TrackResult, others: list[TrackResult],
                     radius: float) -> int | None:
    """First frame where ``track`` comes within ``radius`` px of another track (hidden
    stretches included: a look-alike passing behind another is the typical encounter)."""
    first = None
    for other in others:
        near = np.sum((track.positions - other.positions) ** 2, axis=1) < radius * radius
        hits = np.flatnonzero(near)
        if len(hits) and (first is None or hits[0] < first):
            first = int(hits[0])
    return first


def _pad_graph(graph, kmax: int):
    pos, desc, node_w, kf = graph
    extra = kmax - node_w.shape[1]
    if extra <= 0:
        return graph
    pos = np.concatenate([pos, np.zeros((pos.shape[0], extra, 2))], axis=1)
    desc = np.concatenate([desc, np.zeros((desc.shape[0], extra, desc.shape[2]),
                                          np.float32)], axis=1)
    node_w = np.concatenate([node_w, np.full((node_w.shape[0], extra), np.inf)], axis=1)
    return pos, desc, node_w, kf
