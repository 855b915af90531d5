"""The incremental tracker behind the motion-extraction UI and ``livesketch track``.

A :class:`TrackerSession` owns every cache of one video: per-frame features (bounded
LRU, :mod:`livesketch.tracking.frame_cache`), each point's appearance candidates (found
once, against the keyframes the point had then), the local-tracker chains from each of
its keyframes (forward to the next keyframe, backward to the previous one), and each
point's candidate trajectories for ambiguity handling. An edit (a keyframe set or
removed) recomputes only that point's chains next to the edited frame, its node weights
(``min_k a`` over the new keyframe set) and its shortest path, then re-runs the joint
selection of its ambiguity group: the other groups are not touched.

Two additions to the paper, each switchable in :class:`TrackerParams`: the velocity term
may also be measured relative to the points' common motion (``coherent_motion``, see
``_chain_motion``), and after the joint selection two tracks of a group that meet and
turn back have their tails exchanged (``untangle_crossings``, see
:func:`livesketch.tracking.ambiguity.crossing_swaps`).

Threading: ``solve`` may run in a worker thread (one at a time) while other threads edit
points or read finished tracks; edits made during a solve mark the point for the next
solve, and ``track``/``tracks`` return copies of the last published results.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

import numpy as np

from livesketch.core.errors import Cancelled, TrackingError
from livesketch.tracking import candidates as cand
from livesketch.tracking.ambiguity import (
    alternative_paths,
    appearance_groups,
    crossing_swaps,
    follow_path,
    joint_selection,
)
from livesketch.tracking.blas_threads import single_blas_thread
from livesketch.tracking.cv_threads import single_cv_thread
from livesketch.tracking.dense_flow import FlowFields
from livesketch.tracking.descriptors import (
    DESCRIPTOR_SIZE,
    descriptors_at,
    squared_distances,
)
from livesketch.tracking.drift import drift_corrected
from livesketch.tracking.frame_cache import FrameCache
from livesketch.tracking.graph import assemble, chain_block
from livesketch.tracking.params import TrackerParams
from livesketch.tracking.shortest_path import interpolate_hidden, path_energy, shortest_paths
from livesketch.tracking.visibility import (
    bridge_skips,
    neighbour_check,
    neighbour_fill,
    steps_agree,
    verified_visibility,
)

#: Previous-frame candidates of a point carried forward by Lucas-Kanade each frame.
CARRIED = 2
#: Blurred frames held at once while the visibility check computes descriptors.
VERIFY_BATCH_BYTES = 64 * 1024 * 1024


@dataclass
class TrackResult:
    """A point's trajectory: positions (T, 2), visible (T,) bool, cost E_tr (Eq. 1).

    ``cost`` is E_tr of the path that Eq. 1 (and the ambiguity selection) chose, on that
    path's own positions and skip edges: the figure the joint selection and the
    crossing exchange compare. It is not recomputed after the visibility check and the
    neighbour fill (``TrackerParams.verify_visibility``, ``fill_hidden``), which hide
    frames and move the hidden ones' positions: for such a track it is the energy of
    the path before them, not of ``positions`` and ``visible`` as reported.
    """

    positions: np.ndarray
    visible: np.ndarray
    cost: float


@dataclass
class _Chain:
    """Lucas-Kanade chain from a keyframe: frames ``frames`` (L,), pos (L, 2), desc (L, D)."""

    key: tuple
    frames: np.ndarray
    pos: np.ndarray
    desc: np.ndarray
    # Its steady steps for the common motion, (first frames, steps, positions), computed
    # once (see TrackerSession._chain_motion): a chain is replaced, never changed.
    motion: tuple | None = None
    # The longer chain this one was cut from when a keyframe came in its way: when that
    # keyframe goes again, the chain grows back from it instead of being run again
    # (a run on crops differs from the first pass's on whole frames by a few 0.01 px).
    longer: _Chain | None = None


@dataclass
class _Point:
    keyframes: dict[int, tuple[float, float]]
    name: str | None = None
    version: int = 0
    kf_desc: dict[int, np.ndarray] = field(default_factory=dict)
    kf_xy: dict[int, tuple] = field(default_factory=dict)
    searched: set = field(default_factory=set)  # (frame, xy) templates already searched
    # (frame, xy) of a keyframe added after the candidates were generated -> (stamp, lo,
    # hi, app_pos[lo:hi], app_desc[lo:hi]) as they were before its search merged new
    # candidates in; ``refreshes`` counts the searches. Removing (or moving) the newest
    # searched keyframe puts its rows back, so undoing an edit gives the track before it.
    before_refresh: dict = field(default_factory=dict)
    refreshes: int = 0
    app_pos: np.ndarray | None = None  # (T, Ka, 2), NaN where empty
    app_desc: np.ndarray | None = None  # (T, Ka, D)
    chains: dict[tuple, _Chain] = field(default_factory=dict)
    # The same starts and ends followed through the dense flow (direction "F" / "B").
    flow_chains: dict[tuple, _Chain] = field(default_factory=dict)
    # Chain starts (direction, frame, xy) whose first Lucas-Kanade step failed: they give
    # no chain whatever their end, so they are not re-run on every solve.
    dead_chains: set = field(default_factory=set)
    best_version: int = -1
    best: TrackResult | None = None
    # Evidence for the visibility check of the last track, keyed by rounded positions:
    # (t, xy) -> descriptor, (t, xy_prev, xy) -> flow step agrees.
    seen_desc: dict = field(default_factory=dict)
    seen_step: dict = field(default_factory=dict)
    # (a, b, xy_a, xy_b) -> the flow's positions across a skip edge, or None (no bridge).
    seen_bridge: dict = field(default_factory=dict)
    # Frames of the last track verified by the first pass of the check (the neighbour
    # tests of the other points count it there only).
    voter_frames: np.ndarray | None = None
    # (chain key, target keyframe xy) -> (chain, its drift-corrected copy).
    corrected: dict = field(default_factory=dict)


class TrackerSession:
    """Interactive tracking of control points through one video.

    Parameters
    ----------
    video : VideoSource-like
        ``len(video)``, ``video.width``, ``video.height`` and ``video.frame(k) -> (H, W, 3)
        uint8 RGB`` (thread-safe reads), e.g. :class:`livesketch.io.video.ArrayVideo`.
    params : TrackerParams, optional
    """

    def __init__(self, video, params: TrackerParams | None = None) -> None:
        self.video = video
        self.params = params or TrackerParams()
        self.n_frames = int(len(video))
        if self.n_frames < 1:
            raise TrackingError("the video has no frames to track")
        self.width = int(video.width)
        self.height = int(video.height)
        p = self.params
        self.cache = FrameCache(video, p.cache_bytes)
        self.flow = FlowFields(lambda k: self.cache.get(int(k)).gray, self.n_frames,
                               self.width, self.height, p.flow_cache_bytes)
        self.motion_scale = p.scale_for(self.width, self.height)
        self._points: dict[int, _Point] = {}
        self._published: dict[int, TrackResult] = {}
        self._dirty: set[int] = set()
        self._lock = threading.RLock()
        self._solve_lock = threading.Lock()
        self._removed: set[int] = set()
        self._reference = np.zeros((self.n_frames, 2))

    # ----------------------------------------------------------------- editing
    def _check_keyframe(self, point_id: int, frame: int, x: float, y: float) -> None:
        if not 0 <= int(frame) < self.n_frames:
            raise TrackingError(
                f"point {point_id}: frame {frame} is outside the video (frames 0 to "
                f"{self.n_frames - 1})")
        if not (np.isfinite(x) and np.isfinite(y) and 0 <= x <= self.width - 1
                and 0 <= y <= self.height - 1):
            raise TrackingError(
                f"point {point_id}: position ({x}, {y}) on frame {frame} is outside the "
                f"{self.width}x{self.height} frame")

    def add_point(self, point_id: int, keyframes: dict[int, tuple[float, float]],
                  name: str | None = None) -> None:
        """Add a point with at least one keyframe ``{frame: (x, y)}``."""
        if not keyframes:
            raise TrackingError(f"point {point_id} needs at least one keyframe")
        for frame, (x, y) in keyframes.items():
            self._check_keyframe(point_id, frame, x, y)
        with self._lock:
            if point_id in self._points:
                raise TrackingError(f"point {point_id} already exists")
            self._points[point_id] = _Point(
                keyframes={int(f): (float(x), float(y)) for f, (x, y) in keyframes.items()},
                name=name)
            self._dirty.add(point_id)

    def remove_point(self, point_id: int) -> None:
        """Forget a point; the rest of its ambiguity group is re-solved next time."""
        with self._lock:
            self._require(point_id)
            group = self._group_of(point_id)
            if self._solve_lock.locked():
                # A solve in a worker thread may still read it: drop it when that ends.
                self._removed.add(point_id)
            else:
                del self._points[point_id]
            self._published.pop(point_id, None)
            self._dirty.discard(point_id)
            self._dirty.update(g for g in group if g != point_id and g not in self._removed)

    def set_keyframe(self, point_id: int, frame: int, x: float, y: float) -> None:
        """Pin ``point_id`` to ``(x, y)`` on ``frame`` (a hard constraint)."""
        self._check_keyframe(point_id, frame, x, y)
        with self._lock:
            pt = self._require(point_id)
            pt.keyframes[int(frame)] = (float(x), float(y))
            pt.version += 1
            self._dirty.add(point_id)

    def remove_keyframe(self, point_id: int, frame: int) -> None:
        """Drop a keyframe; a point keeps at least one."""
        with self._lock:
            pt = self._require(point_id)
            if int(frame) not in pt.keyframes:
                raise TrackingError(f"point {point_id} has no keyframe on frame {frame}")
            if len(pt.keyframes) == 1:
                raise TrackingError(f"point {point_id}: its only keyframe cannot be removed")
            del pt.keyframes[int(frame)]
            pt.kf_desc.pop(int(frame), None)
            pt.version += 1
            self._dirty.add(point_id)

    def _require(self, point_id: int) -> _Point:
        pt = self._points.get(point_id)
        if pt is None or point_id in self._removed:
            raise TrackingError(f"there is no point {point_id}")
        return pt

    # ----------------------------------------------------------------- reading
    @property
    def point_ids(self) -> list[int]:
        with self._lock:
            return sorted(set(self._points) - self._removed)

    def keyframes(self, point_id: int) -> dict[int, tuple[float, float]]:
        with self._lock:
            return dict(self._require(point_id).keyframes)

    def name(self, point_id: int) -> str | None:
        with self._lock:
            return self._require(point_id).name

    def track(self, point_id: int) -> TrackResult | None:
        """The last solved track of a point (a copy), or None before its first solve."""
        with self._lock:
            res = self._published.get(point_id)
            if res is None:
                return None
            return TrackResult(res.positions.copy(), res.visible.copy(), res.cost)

    def tracks(self) -> dict[int, TrackResult]:
        with self._lock:
            return {pid: self.track(pid) for pid in self._published}

    def candidates(self, point_id: int, sources: Iterable[str] | None = None) -> np.ndarray:
        """The positions the last solve could choose from for a point, (T, K, 2), NaN
        where a slot holds none (keyframe frames hold the keyframe only): what the
        candidate stage offered Eq. 1, for judging its recall. ``sources`` names the
        candidate sources to include (see :mod:`livesketch.tracking.graph`)."""
        with self._lock:
            pt = self._require(point_id)
            if pt.app_pos is None:
                raise TrackingError(f"point {point_id} has not been solved yet")
            pos, _, node_w, _ = self._graph(point_id, dict(pt.keyframes), sources)
            return np.where(np.isfinite(node_w)[..., None], pos, np.nan)

    @property
    def dirty(self) -> set[int]:
        """Points whose published track is out of date."""
        with self._lock:
            return set(self._dirty)

    # ----------------------------------------------------------------- solving
    def solve(self, point_ids: Iterable[int] | None = None,
              progress: Callable[[float, float], None] | None = None,
              cancel: Callable[[], bool] | threading.Event | None = None,
              ) -> dict[int, TrackResult]:
        """Bring tracks up to date: the given points (default: every changed point) and
        their ambiguity groups.

        Parameters
        ----------
        point_ids : iterable of int, optional
        progress : callable ``(done, total)``, optional
        cancel : callable returning True, or threading.Event, optional
            Checked every frame; when set, :class:`Cancelled` is raised and the published
            tracks stay as they were.

        Returns
        -------
        tracks : dict of int to TrackResult
            The re-solved points.
        """
        check = _cancel_checker(cancel)
        try:
            with self._solve_lock, single_blas_thread():
                return self._solve_locked(point_ids, progress, check)
        finally:
            with self._lock:
                for pid in self._removed:
                    self._points.pop(pid, None)
                self._removed.clear()

    def _solve_locked(self, point_ids, progress, check) -> dict[int, TrackResult]:
        with self._lock:
            wanted = set(self._dirty) if point_ids is None else set(point_ids)
            for pid in wanted:
                self._require(pid)
            live = {pid: pt for pid, pt in self._points.items() if pid not in self._removed}
            versions = {pid: pt.version for pid, pt in live.items()}
            snapshot = {pid: dict(pt.keyframes) for pid, pt in live.items()}
        if not wanted:
            return {}
        need_gen = [pid for pid in sorted(snapshot) if self._points[pid].app_pos is None]
        total = (self.n_frames if need_gen else 0) + 1.0
        report = progress or (lambda done, tot: None)
        report(0.0, total)
        if need_gen:
            self._generate(need_gen, snapshot, check,
                           lambda done: report(float(done), total))
        # What follows an edit is small OpenCV calls, cheaper on one thread (see
        # livesketch.tracking.cv_threads); the first pass above keeps OpenCV's threads
        # for its whole-frame searches.
        with single_cv_thread():
            results = self._update_and_solve(wanted, snapshot, versions, check)
        with self._lock:
            for pid, res in results.items():
                pt = self._points.get(pid)
                if pt is None or pid in self._removed:
                    continue
                self._published[pid] = res
                if pt.version == versions.get(pid):
                    self._dirty.discard(pid)
        report(total, total)
        return results

    def _update_and_solve(self, wanted: set[int], snapshot: dict[int, dict],
                          versions: dict[int, int], check) -> dict[int, TrackResult]:
        """Chains to the keyframes, Eq. 1 and the ambiguity selection of the groups of
        ``wanted``, and the visibility check: the re-solved tracks."""
        for pid in sorted(snapshot):
            self._update_keyframes(pid, snapshot[pid], check)
        self._reference = self._chain_motion(list(snapshot))
        groups = self._groups(snapshot)
        affected = [g for g in groups if wanted & set(g)]
        results: dict[int, TrackResult] = {}
        for group in affected:
            check()
            results.update(self._solve_group(group, snapshot, versions))
        if self.params.verify_visibility and results:
            results = self._verify(results, snapshot, check)
        return results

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

    # ------------------------------------------------------ candidate generation
    def _kf_descriptors(self, pid: int, keyframes: dict[int, tuple]) -> list[int]:
        """Descriptors of new or moved keyframes; returns their frames."""
        pt = self._points[pid]
        changed = []
        for f, xy in keyframes.items():
            if f not in pt.kf_desc or pt.kf_xy.get(f) != xy:
                feat = self.cache.get(f)
                pt.kf_desc[f] = descriptors_at(feat.blurred, feat.shape, np.array([xy]))[0]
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
        per_run = max(1, VERIFY_BATCH_BYTES // self.cache.get(int(frames[0])).blurred.nbytes)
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
        app_desc = np.zeros((len(pids), self.n_frames, n_app, DESCRIPTOR_SIZE), np.float32)
        # Forward chains being extended: pid index -> (key, frames, positions, descs).
        chains: dict[int, list] = {}
        prev_feat = None
        for t in range(self.n_frames):
            check()
            feat = self.cache.get(t)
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
            lk_desc = descriptors_at(feat.blurred, feat.shape, moved) if len(moved) else \
                np.zeros((0, DESCRIPTOR_SIZE), np.float32)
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
            prev_feat = feat
            report(t + 1)
        for i in list(chains):
            self._close_chain(pids[i], chains.pop(i), snapshot[pids[i]])
        for i, pid in enumerate(pids):
            pt = self._points[pid]
            pt.app_pos = app_pos[i]
            pt.app_desc = app_desc[i]
            pt.searched = set(snapshot[pid].items())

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
                desc = descriptors_at([self.cache.get(int(f)).blurred for f in frames],
                                      (self.height, self.width), pos)
                chain = _Chain(key, frames, pos, desc)
            chains[key] = chain
        pt.flow_chains = chains

    def _run_chain(self, base: tuple, end: int, check) -> _Chain | None:
        direction, start, xy = base
        step = 1 if direction == "f" else -1
        p = self.params
        frames, pos, blurred = [], [], []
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
            blurred.append(feat.blurred)
            prev = feat
            t += step
        if not frames:
            return None
        pos = np.asarray(pos)
        desc = descriptors_at(blurred, (self.height, self.width), pos)
        return _Chain((*base, end), np.asarray(frames), pos, desc)

    # --------------------------------------------------------------- the graph
    def candidate_sources(self, pid: int, keyframes: dict[int, tuple]) -> dict[str, list]:
        """The point's candidates by source (see :mod:`livesketch.tracking.graph`):
        name -> list of blocks (pos (T, k, 2), desc (T, k, D), valid (T, k))."""
        pt = self._points[pid]
        n = self.n_frames
        app = [(np.nan_to_num(pt.app_pos), pt.app_desc, np.isfinite(pt.app_pos[:, :, 0]))]
        sources = {
            "appearance": app,
            "lk": [chain_block(c.frames, c.pos, c.desc, n) for c in pt.chains.values()],
            "flow": [chain_block(c.frames, c.pos, c.desc, n)
                     for c in pt.flow_chains.values()],
        }
        if self.params.drift_correction:
            sources["corrected"] = [chain_block(c.frames, c.pos, c.desc, n)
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
        node_w = _appearance_gate(node_w, self.params.max_appearance, self.params.skip)
        for f in keyframes:  # the gate must not reopen a keyframe frame's other slots
            node_w[f, 1:] = np.inf
        return pos, desc, node_w, kf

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
                desc = descriptors_at([self.cache.get(int(f)).blurred for f in chain.frames],
                                      (self.height, self.width), pos)
                got = (chain, _Chain(ckey, chain.frames, pos, desc))
            keep[ckey] = got
            out.append(got[1])
        pt.corrected = keep
        return out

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
        options = []
        for pid in group:
            pt = self._points[pid]
            others = [self._points[q].best for q in group if q != pid]
            start = _first_encounter(pt.best, others, p.ambiguity_radius)
            if start is None:
                options.append([(pt.best.cost, pt.best.positions, pt.best.visible)])
                continue
            pos, desc, node_w, kf = graph(pid)
            options.append(alternative_paths(
                pos, desc, node_w, kf, pt.best.positions, pt.best.visible, pt.best.cost,
                n_paths=p.n_paths,
                max_overlap=p.max_overlap_fraction * (self.n_frames - start),
                max_cost_ratio=p.max_cost_ratio, overlap_radius=p.overlap_radius,
                start=start, **self._dp_args()))
        unit = max(p.lambda_o, 1e-9) * self.n_frames / p.skip
        choice = joint_selection(options, self.n_frames, p.beta, p.overlap_radius, unit)
        out = {}
        for pid, opts, c in zip(group, options, choice, strict=True):
            cost, positions, visible = opts[c]
            out[pid] = TrackResult(positions, visible, cost)
        if p.untangle_crossings:
            self._untangle(group, out, snapshot)
        return out

    def _verify(self, results: dict[int, TrackResult], snapshot: dict[int, dict],
                check) -> dict[int, TrackResult]:
        """Tracks with only the frames the evidence supports visible (see
        :mod:`livesketch.tracking.visibility`); costs are kept (those of the paths, see
        :class:`TrackResult`), positions too unless ``fill_hidden`` moves hidden ones.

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
        # Few calls for many frames (descriptors_at takes a blurred frame per position),
        # in batches of frames bounded in bytes: holding every blurred frame of a long
        # 1080p clip at once would take gigabytes.
        for frames in self._frame_batches(sorted(need_desc)):
            check()
            blurred = {t: self.cache.get(int(t)).blurred for t in frames}
            jobs = [(t, pid, dk) for t in frames for pid, dk in need_desc[t]]
            desc = descriptors_at([blurred[t] for t, _, _ in jobs], (self.height, self.width),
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
            desc = np.zeros((self.n_frames, DESCRIPTOR_SIZE), np.float32)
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
        with self._lock:
            rest = {pid: r for pid, r in self._published.items()
                    if pid not in results and pid in self._points and pid not in self._removed}
        order = list(results) + list(rest)
        positions = np.stack([results[q].positions if q in results else rest[q].positions
                              for q in order])
        # The neighbours as verified without the tests; the points not re-solved by their
        # voter frames there, and as published for the fill.
        checked = np.stack([first[q] if q in results else self._voter_frames(q, rest[q])
                            for q in order])
        visible = np.stack([first[q] if q in results else rest[q].visible for q in order])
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
        if p.fill_hidden:
            # Only the re-solved tracks are filled: the published ones keep theirs.
            positions = neighbour_fill(positions, visible, radius,
                                       rows=np.arange(len(results)))
        return {pid: TrackResult(positions[row], visible[row], res.cost)
                for row, (pid, res) in enumerate(results.items())}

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
            edges = np.diff(np.concatenate([[1], vis.astype(np.int8), [1]]))
            spans[pid] = []
            for start, stop in zip(np.flatnonzero(edges == -1), np.flatnonzero(edges == 1),
                                   strict=True):
                a, b = int(start) - 1, int(stop)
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

    def _untangle(self, group: list[int], out: dict[int, TrackResult],
                  snapshot: dict[int, dict]) -> None:
        """Exchange the tails of two tracks that met and turned back (see
        :func:`livesketch.tracking.ambiguity.crossing_swaps`, an addition to the paper),
        when the exchanged pair's E_tr stays within ``max_cost_ratio`` of the kept one;
        failing that, each point's cheapest path along its new tail, on the same test."""
        p = self.params
        tracks = [(out[pid].positions, out[pid].visible) for pid in group]
        for i, j, frame in crossing_swaps(tracks, p.ambiguity_radius):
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
                new_a = self._follow(group[i], new_a, snapshot[group[i]])
                new_b = self._follow(group[j], new_b, snapshot[group[j]])
            if new_a.cost + new_b.cost <= p.max_cost_ratio * (a.cost + b.cost):
                out[group[i]], out[group[j]] = new_a, new_b

    def _follow(self, pid: int, track: TrackResult, keyframes: dict[int, tuple]) -> TrackResult:
        """The point's cheapest path along ``track`` (see
        :func:`livesketch.tracking.ambiguity.follow_path`)."""
        cost, positions, visible = follow_path(
            *self._graph(pid, keyframes), track.positions, track.visible,
            self.params.ambiguity_radius, **self._dp_args())
        return TrackResult(positions, visible, cost)

    def _energy(self, pid: int, track: TrackResult, keyframes: dict[int, tuple]) -> float:
        """E_tr of a given track of a point (descriptors read at its visible positions)."""
        pt = self._points[pid]
        frames = np.flatnonzero(track.visible)
        desc = np.zeros((self.n_frames, DESCRIPTOR_SIZE), np.float32)
        desc[frames] = descriptors_at([self.cache.get(int(f)).blurred for f in frames],
                                      (self.height, self.width), track.positions[frames])
        q = np.stack([pt.kf_desc[f] for f in sorted(keyframes)])
        node_w = np.zeros(self.n_frames)
        node_w[frames] = squared_distances(desc[frames], q).min(axis=1)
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


def _xy_key(xy) -> tuple:
    """A position as a cache key (rounded to 1/1000 px)."""
    return (round(float(xy[0]), 3), round(float(xy[1]), 3))


def _exchange(head: TrackResult, tail: TrackResult, frame: int) -> TrackResult:
    """``head`` up to ``frame - 1`` followed by ``tail`` from ``frame`` on (cost unset)."""
    positions = np.concatenate([head.positions[:frame], tail.positions[frame:]])
    visible = np.concatenate([head.visible[:frame], tail.visible[frame:]])
    # Hidden frames around the exchange lie between a seen frame of each track.
    positions = interpolate_hidden(positions[None], visible[None])[0]
    return TrackResult(positions, visible, float("nan"))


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
    edges = np.diff(np.concatenate([[0], empty.astype(np.int8), [0]]))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    rows = np.arange(node_w.shape[0])
    for a, b in zip(starts, ends, strict=True):
        if b - a > skip - 1:
            r = rows[a:b]
            best = np.argmin(node_w[r], axis=1)
            gated[r, best] = node_w[r, best]
    return gated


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


def _cancel_checker(cancel) -> Callable[[], None]:
    if cancel is None:
        return lambda: None
    is_set = cancel.is_set if hasattr(cancel, "is_set") else cancel

    def check() -> None:
        if is_set():
            raise Cancelled("tracking was cancelled")

    return check
