"""The candidate stage of a tracker session (paper Fig. 4, the green circles).

For each point and frame: positions that look like its keyframes (template search over
the frame, refined by SIFT distance), and chains of a local tracker from each keyframe
forward to the next one and backward to the previous one (Lucas-Kanade, optionally dense
DIS flow, optionally drift-corrected between two keyframes). The first pass computes them
for every point over the whole clip at once; an edit updates one point's chains and
searches the frames near the edit with the new keyframe's template. The blocks go to
:mod:`livesketch.tracking.graph`, which assembles the graph Eq. 1 is solved on.
"""

from __future__ import annotations

from collections.abc import Iterable
from concurrent.futures import Future, ThreadPoolExecutor

import numpy as np

from livesketch.tracking import candidates as cand
from livesketch.tracking.appearance import APPEARANCE_SIZE, appearance_at
from livesketch.tracking.descriptors import squared_distances
from livesketch.tracking.drift import drift_corrected
from livesketch.tracking.graph import assemble, chain_block
from livesketch.tracking.malloc_arenas import one_malloc_arena
from livesketch.tracking.runs import true_runs
from livesketch.tracking.session_state import _Chain, _Point

#: Previous-frame candidates of a point carried forward by Lucas-Kanade each frame.
CARRIED = 2
#: Blurred frames held at once while descriptors are computed in batches.
VERIFY_BATCH_BYTES = 64 * 1024 * 1024
#: Frames decoded and prepared ahead of the one the first pass searches.
PREFETCH = 2


class CandidateStage:
    """Candidate generation of :class:`~livesketch.tracking.session.TrackerSession`
    (a mixin: it uses the session's cache, params and points)."""

    def _kf_descriptors(self, pid: int, keyframes: dict[int, tuple]) -> list[int]:
        """Descriptors of new or moved keyframes; returns their frames."""
        pt = self._points[pid]
        changed = []
        for f, xy in keyframes.items():
            if f not in pt.kf_desc or pt.kf_xy.get(f) != xy:
                feat = self.cache.get(f)
                pt.kf_desc[f] = appearance_at(feat, np.array([xy]))[0]
                pt.kf_xy[f] = xy
                changed.append(f)
        return changed

    def _refresh_appearance(self, pid: int, frame: int, keyframes: dict[int, tuple],
                            check) -> None:
        """After an edit, search the frames near it for positions that look like the new
        keyframe and merge them into the point's candidates (best by ``min_k a``).

        The proposals of all those frames are refined in one call (in batches of frames
        bounded in bytes, as in ``_verify``): a call per frame spent most of the re-solve
        after an edit in numpy's per-call overhead on a few proposals each.
        """
        pt = self._points[pid]
        p = self.params
        n_app = pt.app_pos.shape[1]
        tmpl = [cand.make_template(self.cache.get(frame), np.array(keyframes[frame]),
                                   p.template_radius)]
        q = np.stack([pt.kf_desc[f] for f in sorted(keyframes)])
        lo, hi = max(0, frame - p.refresh_window), min(self.n_frames, frame + p.refresh_window + 1)
        todo = [t for t in range(lo, hi) if t not in keyframes]
        saved = (pt.refreshes, lo, hi, pt.app_pos[lo:hi].copy(), pt.app_desc[lo:hi].copy())
        try:
            for frames in self._frame_batches(todo):
                batch = []  # (t, proposals, features)
                for t in frames:
                    check()
                    feat = self.cache.get(t)
                    # Look around where the track is now (the edit moves it near there).
                    center = pt.best.positions[t] if pt.best is not None else None
                    found = cand.propose(feat, tmpl, max(2, n_app // 2), center,
                                         p.refresh_radius if center is not None else None)
                    batch.append((t, found, feat))
                self._merge_refined(pt, batch, q, n_app)
        except BaseException:
            # Cancelled or failed part-way: no half-merged rows are left behind.
            pt.app_pos[lo:hi], pt.app_desc[lo:hi] = saved[3], saved[4]
            raise
        pt.before_refresh[(frame, keyframes[frame])] = saved
        pt.refreshes += 1

    @staticmethod
    def _undo_refreshes(pt: _Point, keyframes: dict[int, tuple]) -> None:
        """Put back the candidate rows of searched keyframes that are gone (removed, or
        moved elsewhere on their frame), newest first, as long as each is the newest
        search; an older one's rows were merged into since, so it only stops being
        remembered (and the point keeps its candidates, as before the undo existed)."""
        gone = [key for key in pt.before_refresh if keyframes.get(key[0]) != key[1]]
        for key in sorted(gone, key=lambda k: pt.before_refresh[k][0], reverse=True):
            stamp, lo, hi, app_pos, app_desc = pt.before_refresh.pop(key)
            pt.searched.discard(key)
            if stamp == pt.refreshes - 1:
                pt.app_pos[lo:hi], pt.app_desc[lo:hi] = app_pos, app_desc
                pt.refreshes -= 1

    def _frame_batches(self, frames: list[int]) -> list[list[int]]:
        """``frames`` in consecutive runs whose blurred frames take at most
        ``VERIFY_BATCH_BYTES`` together (at least one frame per run): the batched
        descriptor calls hold a run's frames at once, and every frame of a video has
        the same size."""
        if not frames:
            return []
        feat = self.cache.get(int(frames[0]))
        per_frame = feat.blurred.nbytes + (0 if feat.colour is None else feat.colour.nbytes)
        per_run = max(1, VERIFY_BATCH_BYTES // per_frame)
        return [frames[i:i + per_run] for i in range(0, len(frames), per_run)]

    def _merge_refined(self, pt: _Point, batch: list, q: np.ndarray, n_app: int) -> None:
        """Refine the proposals of ``batch`` (list of (t, proposals (N_t, 2), features)) in
        one call and keep, per frame, the best ``n_app`` of old and new candidates."""
        feats = [feat for _, found, feat in batch for _ in range(len(found))]
        found = np.concatenate([f for _, f, _ in batch])
        ref_pos, ref_desc, ref_a = cand.refine(feats, found, np.zeros(len(found), np.int64),
                                               [q])
        bounds = np.cumsum([0] + [len(f) for _, f, _ in batch])
        for b, (t, _, _) in enumerate(batch):
            rows = slice(bounds[b], bounds[b + 1])
            new_pos, new_desc, new_a = ref_pos[rows], ref_desc[rows], ref_a[rows]
            have = np.isfinite(pt.app_pos[t, :, 0])
            old_a = squared_distances(pt.app_desc[t][have], q).min(axis=1) if have.any() \
                else np.zeros(0)
            pool_pos = np.concatenate([pt.app_pos[t][have], new_pos])
            pool_desc = np.concatenate([pt.app_desc[t][have], new_desc])
            keep = cand.dedupe(pool_pos, np.concatenate([old_a, new_a]), n_app)
            pt.app_pos[t] = np.nan
            pt.app_desc[t] = 0.0
            pt.app_pos[t, :len(keep)] = pool_pos[keep]
            pt.app_desc[t, :len(keep)] = pool_desc[keep]

    def _generate(self, pids: list[int], snapshot: dict[int, dict], check, report) -> None:
        """One pass over the frames computing appearance candidates and forward chains."""
        p = self.params
        n_app = p.max_candidates
        for pid in pids:
            self._kf_descriptors(pid, snapshot[pid])
        templates = {}
        for pid in pids:
            templates[pid] = [cand.make_template(self.cache.get(f), np.array(xy),
                                                 p.template_radius)
                              for f, xy in sorted(snapshot[pid].items())]
        kf_desc = [np.stack([self._points[pid].kf_desc[f] for f in sorted(snapshot[pid])])
                   for pid in pids]
        app_pos = np.full((len(pids), self.n_frames, n_app, 2), np.nan)
        app_desc = np.zeros((len(pids), self.n_frames, n_app, APPEARANCE_SIZE), np.float32)
        # Forward chains being extended: pid index -> (key, frames, positions, descs).
        chains: dict[int, list] = {}
        prev_feat = None
        # Decoding a frame and deriving its features (blur, pyramids, window sums) take
        # a fifth of the pass and release the GIL: a second thread does them for the
        # next frames while this one is searched (goat 854x480, 20 points: ~10 ms of
        # ~55 ms per frame off the critical path on two cores).
        one_malloc_arena()  # before the thread starts: it then shares the main arena
        pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="livesketch-prefetch")
        ahead: dict[int, Future] = {}
        try:
            for t in range(self.n_frames):
                check()
                for k in range(t, min(t + PREFETCH + 1, self.n_frames)):
                    if k not in ahead:
                        ahead[k] = pool.submit(self._prepared_frame, k)
                feat = ahead.pop(t).result()
                self._generate_frame(t, feat, prev_feat, pids, snapshot, templates, kf_desc,
                                     app_pos, app_desc, chains)
                prev_feat = feat
                report(t + 1)
        finally:
            for future in ahead.values():
                future.cancel()
            pool.shutdown(wait=True)
        for i in list(chains):
            self._close_chain(pids[i], chains.pop(i), snapshot[pids[i]])
        for i, pid in enumerate(pids):
            pt = self._points[pid]
            pt.app_pos = app_pos[i]
            pt.app_desc = app_desc[i]
            pt.searched = set(snapshot[pid].items())

    def _prepared_frame(self, t: int):
        return cand.warm(self.cache.get(t), self.params.template_radius)

    def _generate_frame(self, t, feat, prev_feat, pids, snapshot, templates, kf_desc,
                        app_pos, app_desc, chains):
        """Frame ``t`` of the first pass: appearance candidates of every point and one
        step of the forward chains (``app_pos``, ``app_desc`` and ``chains`` are filled
        in place)."""
        p = self.params
        n_app = p.max_candidates
        # Local tracker: chains and the previous frame's best candidates, in one call.
        carried_idx, carried_pts = [], []
        for i in chains:
            carried_idx.append((i, -1))
            carried_pts.append(chains[i][2][-1])
        if prev_feat is not None:
            for i in range(len(pids)):
                for c in range(CARRIED):
                    if np.isfinite(app_pos[i, t - 1, c, 0]):
                        carried_idx.append((i, c))
                        carried_pts.append(app_pos[i, t - 1, c])
        moved = np.zeros((0, 2))
        ok = np.zeros(0, bool)
        if carried_pts and prev_feat is not None:
            moved, ok = cand.lk_step(prev_feat, feat, np.array(carried_pts), p.lk_window,
                                     p.lk_levels, p.lk_fb_threshold)
        # Appearance proposals around the chain's prediction (or anywhere).
        prop_pos, prop_owner = [], []
        for i, pid in enumerate(pids):
            center = None
            if p.search_radius is not None:
                center = self._window_center(i, t, chains, carried_idx, moved, ok,
                                             app_pos)
            found = cand.propose(feat, templates[pid], n_app, center,
                                 p.search_radius)
            prop_pos.append(found)
            prop_owner.append(np.full(len(found), i))
        prop_pos = np.concatenate(prop_pos) if prop_pos else np.zeros((0, 2))
        prop_owner = np.concatenate(prop_owner).astype(np.int64)
        ref_pos, ref_desc, ref_a = cand.refine(feat, prop_pos, prop_owner, kf_desc)
        # LK-carried positions are candidates too.
        lk_owner = np.array([i for (i, _c) in carried_idx], dtype=np.int64)
        lk_desc = appearance_at(feat, moved)
        lk_a = np.full(len(moved), np.inf)
        for i in np.unique(lk_owner) if len(lk_owner) else []:
            sel = (lk_owner == i) & ok
            if sel.any():
                lk_a[sel] = squared_distances(lk_desc[sel], kf_desc[i]).min(axis=1)
        for i in range(len(pids)):
            sel_r = prop_owner == i
            sel_l = (lk_owner == i) & ok
            pool_pos = np.concatenate([ref_pos[sel_r], moved[sel_l]])
            pool_desc = np.concatenate([ref_desc[sel_r], lk_desc[sel_l]])
            pool_a = np.concatenate([ref_a[sel_r], lk_a[sel_l]])
            keep = cand.dedupe(pool_pos, pool_a, n_app)
            app_pos[i, t, :len(keep)] = pool_pos[keep]
            app_desc[i, t, :len(keep)] = pool_desc[keep]
        # Extend or end the chains, then start new ones at keyframes of this frame.
        for n_idx, (i, c) in enumerate(carried_idx):
            if c != -1:
                continue
            if ok[n_idx]:
                chain = chains[i]
                chain[1].append(t)
                chain[2].append(moved[n_idx])
                chain[3].append(lk_desc[n_idx])
            else:
                self._close_chain(pids[i], chains.pop(i), snapshot[pids[i]])
        for i, pid in enumerate(pids):
            if t in snapshot[pid]:
                if i in chains:
                    last = chains.pop(i)
                    for lst in (last[1], last[2], last[3]):
                        lst.pop()  # the keyframe frame itself is not part of the chain
                    self._close_chain(pid, last, snapshot[pid])
                xy = snapshot[pid][t]
                key = ("f", t, xy)
                chains[i] = [key, [], [], []]
                chains[i][1].append(t)
                chains[i][2].append(np.array(xy, dtype=np.float64))
                chains[i][3].append(self._points[pid].kf_desc[t])

    def _window_center(self, i, t, chains, carried_idx, moved, ok, app_pos):
        for n_idx, (j, c) in enumerate(carried_idx):
            if j == i and c == -1 and ok[n_idx]:
                return moved[n_idx]
        if t > 0 and np.isfinite(app_pos[i, t - 1, 0, 0]):
            return app_pos[i, t - 1, 0]
        return None

    def _close_chain(self, pid: int, chain: list, keyframes: dict[int, tuple]) -> None:
        key, frames, pos, desc = chain
        later = [f for f in keyframes if f > key[1]]
        requested_end = (min(later) if later else self.n_frames) - 1
        # The chain's first entry is the keyframe itself; the graph holds it separately.
        frames, pos, desc = frames[1:], pos[1:], desc[1:]
        if not frames:
            return
        full_key = (*key, requested_end)
        self._points[pid].chains[full_key] = _Chain(
            full_key, np.asarray(frames), np.asarray(pos), np.asarray(desc))

    def _update_keyframes(self, pid: int, keyframes: dict[int, tuple], check) -> None:
        """Make the point's chains match its keyframes: forward from each keyframe to the
        next one, backward to the previous one (reusing those already computed)."""
        pt = self._points[pid]
        changed = self._kf_descriptors(pid, keyframes)
        for f in list(pt.kf_desc):
            if f not in keyframes:
                del pt.kf_desc[f]
                pt.kf_xy.pop(f, None)
        if pt.app_pos is not None:
            self._undo_refreshes(pt, keyframes)
            for f in changed:
                if (f, keyframes[f]) not in pt.searched:
                    self._refresh_appearance(pid, f, keyframes, check)
                    pt.searched.add((f, keyframes[f]))
        frames = sorted(keyframes)
        wanted = {}
        for n, f in enumerate(frames):
            xy = keyframes[f]
            nxt = frames[n + 1] if n + 1 < len(frames) else self.n_frames
            prv = frames[n - 1] if n > 0 else -1
            if nxt - f > 1:
                wanted[("f", f, xy)] = nxt - 1
            if f - prv > 1:
                wanted[("b", f, xy)] = prv + 1
        new_chains = {}
        for key, chain in pt.chains.items():
            base = key[:3]
            if base not in wanted:
                continue
            end = wanted[base]
            forward = base[0] == "f"
            chain = chain.longer or chain  # the longest run from this keyframe
            old_end = chain.key[3]
            last = int(chain.frames[-1])
            stopped_early = last < old_end if forward else last > old_end
            if (end <= old_end) if forward else (end >= old_end):
                sel = chain.frames <= end if forward else chain.frames >= end
            elif stopped_early:
                sel = np.ones(len(chain.frames), bool)  # the flow failed: more will not help
            else:
                continue
            if sel.all() and end == old_end:
                new_chains[chain.key] = chain
            elif sel.any():
                new_chains[(*base, end)] = _Chain((*base, end), chain.frames[sel],
                                                  chain.pos[sel], chain.desc[sel],
                                                  longer=chain)
        if self.params.flow_chains:
            self._update_flow_chains(pt, wanted, check)
        have = {key[:3] for key in new_chains}
        pt.dead_chains &= set(wanted)
        for base, end in wanted.items():
            if base in have or base in pt.dead_chains:
                continue
            check()
            chain = self._run_chain(base, end, check)
            if chain is not None:
                new_chains[chain.key] = chain
            else:
                pt.dead_chains.add(base)
        pt.chains = new_chains

    def _update_flow_chains(self, pt: _Point, wanted: dict, check) -> None:
        """Dense-flow chains for the same starts and ends as the Lucas-Kanade ones
        (``wanted``: (direction, frame, xy) -> last frame), reusing those computed."""
        chains = {}
        for (direction, start, xy), end in wanted.items():
            key = (direction.upper(), start, xy, end)
            chain = pt.flow_chains.get(key)
            if chain is None:
                frames, pos = self.flow.chain(start, end, xy, check)
                if not len(frames):
                    continue
                desc = appearance_at([self.cache.get(int(f)) for f in frames], pos)
                chain = _Chain(key, frames, pos, desc)
            chains[key] = chain
        pt.flow_chains = chains

    def _run_chain(self, base: tuple, end: int, check) -> _Chain | None:
        direction, start, xy = base
        step = 1 if direction == "f" else -1
        p = self.params
        frames, pos, seen = [], [], []
        cur = np.array([xy], dtype=np.float64)
        prev = self.cache.get(start)
        t = start + step
        while (t <= end) if step > 0 else (t >= end):
            check()
            feat = self.cache.get(t)
            moved, ok = cand.lk_step_local(prev, feat, cur[0], p.lk_window, p.lk_levels,
                                           p.lk_fb_threshold)
            if not ok:
                break
            cur = moved[None]
            frames.append(t)
            pos.append(moved)
            seen.append(feat)
            prev = feat
            t += step
        if not frames:
            return None
        pos = np.asarray(pos)
        desc = appearance_at(seen, pos)
        return _Chain((*base, end), np.asarray(frames), pos, desc)

    def candidate_sources(self, pid: int, keyframes: dict[int, tuple]) -> dict[str, list]:
        """The point's candidates by source (see :mod:`livesketch.tracking.graph`):
        name -> list of blocks: the appearance block dense, each chain sparse (see
        :func:`livesketch.tracking.graph.chain_block`)."""
        pt = self._points[pid]
        app = [(np.nan_to_num(pt.app_pos), pt.app_desc, np.isfinite(pt.app_pos[:, :, 0]))]
        sources = {
            "appearance": app,
            "lk": [chain_block(c.frames, c.pos, c.desc) for c in pt.chains.values()],
            "flow": [chain_block(c.frames, c.pos, c.desc)
                     for c in pt.flow_chains.values()],
        }
        if self.params.drift_correction:
            sources["corrected"] = [chain_block(c.frames, c.pos, c.desc)
                                    for c in self._corrected_chains(pid, keyframes)]
        return sources

    def _graph(self, pid: int, keyframes: dict[int, tuple], only: Iterable[str] | None = None):
        """The point's candidate graph: pos (T, K, 2), desc (T, K, D), node_w (T, K),
        keyframe mask (T,); ``only`` names the sources to take (default all)."""
        sources = self.candidate_sources(pid, keyframes)
        blocks = [b for name, bl in sources.items() if only is None or name in only
                  for b in bl]
        pos, desc, node_w, kf = assemble(blocks, self.n_frames, keyframes,
                                         self._points[pid].kf_desc)
        return pos, desc, _appearance_gate(node_w, self.params.max_appearance,
                                           self.params.skip), kf

    def _corrected_chains(self, pid: int, keyframes: dict[int, tuple]) -> list[_Chain]:
        """The point's chains that reach the next keyframe, with their drift taken out.

        A chain from keyframe a that runs to keyframe b misses b's position by the drift
        it gathered; spreading that miss linearly over the frames between (see
        :func:`livesketch.tracking.drift.drift_corrected`) gives a candidate track that
        agrees with both keyframes. This is what makes an edit carry: the user's drag on
        frame b corrects every frame back to a, not only the frames next to it. Cached
        per chain and target (a chain is replaced, never changed)."""
        pt = self._points[pid]
        out = []
        keep = {}
        for key, chain in [*pt.chains.items(), *pt.flow_chains.items()]:
            direction, kf, _xy, end = key
            step = 1 if direction in "fF" else -1
            target_frame = end + step
            if target_frame not in keyframes or len(chain.frames) == 0 \
                    or int(chain.frames[-1]) != end:
                continue
            target = keyframes[target_frame]
            ckey = (key, target)
            got = pt.corrected.get(ckey)
            if got is None or got[0] is not chain:
                p = self.params
                tip, ok = cand.lk_step_local(self.cache.get(end), self.cache.get(target_frame),
                                             chain.pos[-1], p.lk_window, p.lk_levels)
                if not ok:
                    tip = chain.pos[-1]
                pos = drift_corrected(chain.frames, chain.pos, kf, target_frame, tip,
                                      np.asarray(target, dtype=np.float64))
                desc = appearance_at([self.cache.get(int(f)) for f in chain.frames], pos)
                got = (chain, _Chain(ckey, chain.frames, pos, desc))
            keep[ckey] = got
            out.append(got[1])
        pt.corrected = keep
        return out


def _appearance_gate(node_w: np.ndarray, limit: float | None, skip: int) -> np.ndarray:
    """Drop candidates that do not look like the point (the paper's candidates have "small
    appearance deviation"): ``node_w > limit`` becomes no node. A frame left without any
    candidate can only be skipped, so where more than ``skip - 1`` frames in a row would be
    left empty (a point that changes appearance for long), their best candidate stays.

    (T, K) -> (T, K)
    """
    if limit is None:
        return node_w
    gated = np.where(node_w <= limit, node_w, np.inf)
    empty = ~np.isfinite(gated).any(axis=1)
    if not empty.any():
        return gated
    # Runs of empty frames longer than a skip edge can jump.
    rows = np.arange(node_w.shape[0])
    for a, b in true_runs(empty):
        if b - a > skip - 1:
            r = rows[a:b]
            best = np.argmin(node_w[r], axis=1)
            gated[r, best] = node_w[r, best]
    return gated
