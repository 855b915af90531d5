"""The visibility check of a tracker session (an addition to the paper).

After the paths are chosen, a frame is reported visible only where the evidence supports
it: skip edges that a chain of agreeing flow steps crosses are bridged, then
:func:`livesketch.tracking.visibility.verified_visibility` keeps the frames an unbroken
run of agreeing flow steps from a keyframe, or a re-acquisition that looks like the point
and moves with its neighbours, verifies; hidden frames may follow the neighbours' motion.
"""

from __future__ import annotations

import numpy as np

from livesketch.tracking import candidates as cand
from livesketch.tracking.appearance import APPEARANCE_SIZE, appearance_at
from livesketch.tracking.descriptors import squared_distances
from livesketch.tracking.runs import true_runs
from livesketch.tracking.session_state import TrackResult, _xy_key
from livesketch.tracking.visibility import (
    bridge_skips,
    flow_fill,
    neighbour_check,
    neighbour_fill,
    patch_correlation,
    steps_agree,
    verified_visibility,
)


class VerifyStage:
    """The visibility check of :class:`~livesketch.tracking.session.TrackerSession`
    (a mixin)."""

    def _verify(self, results: dict[int, TrackResult], snapshot: dict[int, dict],
                check, kept: dict | None = None) -> dict[int, TrackResult]:
        """Tracks with only the frames the evidence supports visible (see
        :mod:`livesketch.tracking.visibility`); costs are kept (those of the paths, see
        :class:`TrackResult`), positions too unless ``fill_hidden`` moves hidden ones.

        ``kept`` {point: :class:`~livesketch.tracking.session_state.CheckedPath`}: points
        not re-checked that take back an earlier track (``keep_untouched``); the others
        are checked against that track and its verified frames, not the published ones.

        The flow tests and descriptors of every track position are cached per point, so
        a re-solve computes them only where the track changed; the work left is gathered
        by frame and done in one pass over the frames, for all points at once.
        """
        p = self.params
        if p.bridge_skips:
            results = self._bridge(results, check)
        need_desc: dict[int, list] = {}
        need_step: dict[int, list] = {}
        plans = {}
        for pid, res in results.items():
            pt = self._points[pid]
            vis = res.visible
            keys = [_xy_key(xy) for xy in res.positions]
            desc_keys = [(t, keys[t]) for t in np.flatnonzero(vis)]
            both = np.flatnonzero(vis[1:] & vis[:-1]) + 1
            step_keys = [(t, keys[t - 1], keys[t]) for t in both]
            plans[pid] = (desc_keys, step_keys)
            for dk in desc_keys:
                if dk not in pt.seen_desc:
                    need_desc.setdefault(dk[0], []).append((pid, dk))
            for sk in step_keys:
                if sk not in pt.seen_step:
                    need_step.setdefault(sk[0], []).append((pid, sk))
        # Few calls for many frames (appearance_at takes a frame per position),
        # in batches of frames bounded in bytes: holding every blurred frame of a long
        # 1080p clip at once would take gigabytes.
        for frames in self._frame_batches(sorted(need_desc)):
            check()
            feats = {t: self.cache.get(int(t)) for t in frames}
            jobs = [(t, pid, dk) for t in frames for pid, dk in need_desc[t]]
            desc = appearance_at([feats[t] for t, _, _ in jobs],
                                 np.array([results[pid].positions[t] for t, pid, _ in jobs]))
            for (_, pid, dk), d in zip(jobs, desc, strict=True):
                self._points[pid].seen_desc[dk] = d
        for t in sorted(need_step):
            check()
            items = need_step[t]
            starts = np.array([results[pid].positions[t - 1] for pid, _ in items])
            ends = np.array([results[pid].positions[t] for pid, _ in items])
            ok = steps_agree(self.cache.get(int(t) - 1).gray, self.cache.get(int(t)).gray,
                             starts, ends, window=p.lk_window, levels=p.lk_levels,
                             tolerance=p.flow_tolerance * self.motion_scale)
            for (pid, sk), o in zip(items, ok, strict=True):
                self._points[pid].seen_step[sk] = bool(o)
        evidence = {}
        for pid, res in results.items():
            pt = self._points[pid]
            desc_keys, step_keys = plans[pid]
            # Keep only this track's evidence: the caches stay the size of one track.
            pt.seen_desc = {dk: pt.seen_desc[dk] for dk in desc_keys}
            pt.seen_step = {sk: pt.seen_step[sk] for sk in step_keys}
            q = np.stack([pt.kf_desc[f] for f in sorted(snapshot[pid])])
            desc = np.zeros((self.n_frames, APPEARANCE_SIZE), np.float32)
            appearance = np.zeros(self.n_frames)
            if desc_keys:
                rows = [dk[0] for dk in desc_keys]
                desc[rows] = np.stack([pt.seen_desc[dk] for dk in desc_keys])
                appearance[rows] = squared_distances(desc[rows], q).min(axis=1)
            for f in snapshot[pid]:
                desc[f] = pt.kf_desc[f]
                appearance[f] = 0.0
            step_ok = np.zeros(self.n_frames, bool)
            for sk in step_keys:
                step_ok[sk[0]] = pt.seen_step[sk]
            kf = np.zeros(self.n_frames, bool)
            kf[list(snapshot[pid])] = True
            evidence[pid] = (res.visible, appearance, desc, step_ok, kf)

        def verify(pid, coherent=None, relock=None):
            return verified_visibility(*evidence[pid], ratio=p.reacquire_ratio,
                                       limit=p.reacquire_limit,
                                       update_limit=p.reacquire_update,
                                       memory=p.appearance_memory, coherent=coherent,
                                       relock=relock)

        asked: set[int] = set()

        def note(pid, answer):
            # Records that a neighbour test was asked for: only those tracks need the
            # second pass; the others are final after the first.
            def test(t0, t1):
                asked.add(pid)
                return answer
            return test

        # First pass: no re-lock by the flow (its answer is False), so the neighbours
        # the second pass compares with are verified without it; with ``flow_voters``
        # no re-acquisition either, only the runs of agreeing flow steps from keyframes.
        first = {pid: verify(pid, note(pid, not p.flow_voters)
                             if p.coherence_radius is not None else None,
                             note(pid, False) if p.relock_radius is not None else None)
                 for pid in results}
        for pid in results:
            self._points[pid].voter_frames = first[pid]
        # Every point's track for the neighbour test and the fill: the new ones and the
        # published ones of the points not re-solved.
        kept = kept or {}
        with self._lock:
            rest = {pid: r for pid, r in self._published.items()
                    if pid not in results and pid in self._points and pid not in self._removed}
        rest.update({pid: entry.track for pid, entry in kept.items() if pid in rest})
        order = list(results) + list(rest)
        positions = np.stack([results[q].positions if q in results else rest[q].positions
                              for q in order])

        def voters(q):
            if q in kept and kept[q].voter_frames is not None:
                return kept[q].voter_frames
            return self._voter_frames(q, rest[q])

        def verified(q):
            return kept[q].verified if q in kept else self._verified(q, rest[q])

        # The neighbours as verified without the tests; the points not re-solved by their
        # voter frames there, and as published for the fill.
        checked = np.stack([first[q] if q in results else voters(q) for q in order])
        visible = np.stack([first[q] if q in results else verified(q) for q in order])
        radius = (p.coherence_radius or 1.0) * self.motion_scale
        if asked:
            for row, pid in enumerate(results):
                if pid in asked:
                    coherent = relock = None
                    if p.coherence_radius is not None:
                        coherent = neighbour_check(row, positions, checked, radius)
                    if p.relock_radius is not None:
                        relock = neighbour_check(row, positions, checked,
                                                 p.relock_radius * self.motion_scale,
                                                 grow=False, alone=False)
                    visible[row] = verify(pid, coherent, relock)
        reported = visible.copy()
        if p.fill_hidden:
            # Only the re-solved tracks are filled: the published ones keep theirs.
            positions, agreed = neighbour_fill(positions, visible, radius,
                                               rows=np.arange(len(results)),
                                               with_agreement=True)
            if p.fill_by_flow is not None:
                positions = self._flow_fill(list(results), positions, visible,
                                            p.fill_by_flow * self.motion_scale, check)
            if p.report_consistent:
                # A frame the check could not vouch for is still seen where the path
                # has a position of its own (a candidate of Eq. 1, or a bridge's flow
                # position across a skip) and its neighbours' motion agrees with it
                # there, so it keeps that position (the fills copy the positions they
                # keep: the equality is exact). Hidden is then where Eq. 1 skipped or
                # the object's motion contradicts the path, not wherever a run of
                # agreeing flow steps broke.
                for row, res in enumerate(results.values()):
                    unmoved = np.all(positions[row] == res.positions, axis=1)
                    reported[row] |= res.visible & agreed[row] & unmoved
        for row, pid in enumerate(results):
            self._points[pid].verified = visible[row].copy()
        return {pid: TrackResult(positions[row], reported[row], res.cost)
                for row, (pid, res) in enumerate(results.items())}

    def _flow_fill(self, pids: list[int], positions: np.ndarray, visible: np.ndarray,
                   radius: float, check) -> np.ndarray:
        """:func:`~livesketch.tracking.visibility.flow_fill` of the re-solved points (the
        first ``len(pids)`` rows); each carried stretch is cached per point by its start
        frame, end frame and start position, so a re-solve after a drag runs the flow
        only where that point's verified ends moved."""
        used: dict[int, set] = {pid: set() for pid in pids}

        def carry(row: int, a: int, b: int) -> np.ndarray:
            check()
            pt = self._points[pids[row]]
            key = (a, b, _xy_key(positions[row, a]))
            used[pids[row]].add(key)
            chain = pt.seen_carry.get(key)
            if chain is None:
                chain = self._carried(positions[row, a], a, b)
                pt.seen_carry[key] = chain
            return chain

        out = flow_fill(positions, visible, carry, radius, self.params.overlap_radius,
                        rows=np.arange(len(pids)))
        for pid in pids:
            pt = self._points[pid]
            pt.seen_carry = {k: pt.seen_carry[k] for k in used[pid]}
        return out

    def _carried(self, xy: np.ndarray, a: int, b: int) -> np.ndarray:
        """``xy`` on frame ``a`` carried by Lucas-Kanade to frames a+s .. b, (|b-a|, 2).

        A failed step leaves the position where it was and the next frame is tried from
        there (plain KLT's behaviour: stopping for good at the first failure lost a third
        of the gain on the labelled clips). A step whose patch changes its look
        (normalised correlation of the 15x15 patches before and after the step below
        ``fill_flow_ncc``) ends the carry, NaN from there: something came over the
        point, and the flow would ride it (the synthetic clip's sweeping bar).
        """
        p = self.params
        s = 1 if b > a else -1
        out = np.full((abs(b - a), 2), np.nan)
        here = np.asarray(xy, dtype=np.float64)
        for n, t in enumerate(range(a, b, s)):
            prev, nxt = self.cache.get(t), self.cache.get(t + s)
            moved, ok = cand.lk_step_local(prev, nxt, here, p.lk_window, p.lk_levels)
            if ok:
                if patch_correlation(prev.gray, here, nxt.gray, moved) < p.fill_flow_ncc:
                    break
                here = moved
            out[n] = here
        return out

    def _verified(self, pid: int, published: TrackResult) -> np.ndarray:
        """The frames the check verified on a point not re-solved (the fill's anchors):
        its published visible frames without those ``report_consistent`` added."""
        frames = self._points[pid].verified
        return published.visible if frames is None else frames

    def _voter_frames(self, pid: int, published: TrackResult) -> np.ndarray:
        """The frames on which a point not re-solved votes in the neighbour tests: those
        of its first verification pass (see ``_verify``), or its published visible frames
        where it has none (visibility checked with other switches)."""
        frames = self._points[pid].voter_frames
        return published.visible if frames is None else frames

    def _bridge(self, results: dict[int, TrackResult], check) -> dict[int, TrackResult]:
        """The tracks with the skip edges that the flow crosses made visible, on the
        flow's positions (see :func:`livesketch.tracking.visibility.bridge_skips`); their
        steps are recorded as agreeing flow steps for the check. Cached per point by the
        skip's ends, so a re-solve runs the flow only across skips that changed."""
        p = self.params
        tol = p.flow_tolerance * self.motion_scale
        spans: dict[int, list] = {}
        todo = []
        for pid, res in results.items():
            pt = self._points[pid]
            vis = res.visible
            spans[pid] = []
            for start, stop in true_runs(~vis):
                a, b = start - 1, stop
                if a < 0 or b >= self.n_frames:
                    continue  # no skip edge: the path starts or ends hidden
                k = (a, b, _xy_key(res.positions[a]), _xy_key(res.positions[b]))
                spans[pid].append(k)
                if k not in pt.seen_bridge:
                    todo.append((pid, k))
        found = bridge_skips(lambda t: self.cache.get(int(t)).gray,
                             [(k[0], k[1], results[pid].positions[k[0]],
                               results[pid].positions[k[1]]) for pid, k in todo],
                             window=p.lk_window, levels=p.lk_levels, tolerance=tol,
                             check=check)
        for (pid, k), chain in zip(todo, found, strict=True):
            self._points[pid].seen_bridge[k] = chain
        out = {}
        for pid, res in results.items():
            pt = self._points[pid]
            pt.seen_bridge = {k: pt.seen_bridge[k] for k in spans[pid]}
            positions = res.positions.copy()
            visible = res.visible.copy()
            for k in spans[pid]:
                chain = pt.seen_bridge[k]
                if chain is None:
                    continue
                a, b = k[0], k[1]
                positions[a + 1:b] = chain
                visible[a + 1:b] = True
                for t in range(a + 1, b + 1):
                    pt.seen_step[(t, _xy_key(positions[t - 1]), _xy_key(positions[t]))] = True
            out[pid] = TrackResult(positions, visible, res.cost)
        return out
