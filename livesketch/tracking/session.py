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

The stages live in their own files, mixed into the session class:
:mod:`~livesketch.tracking.session_candidates` (appearance search and chains, the graph's
candidate blocks), :mod:`~livesketch.tracking.session_solve` (Eq. 1-2, the crossing
check), :mod:`~livesketch.tracking.session_verify` (the visibility check) and
:mod:`~livesketch.tracking.session_state` (what is kept per point). This file holds the
edits, the published results and the solve's order and locking.

Threading: ``solve`` may run in a worker thread (one at a time) while other threads edit
points or read finished tracks; edits made during a solve mark the point for the next
solve, and ``track``/``tracks`` return copies of the last published results.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Iterable
from dataclasses import replace

import numpy as np

from livesketch.core.errors import Cancelled, TrackingError
from livesketch.tracking.blas_threads import single_blas_thread
from livesketch.tracking.cv_threads import single_cv_thread
from livesketch.tracking.dense_flow import FlowFields
from livesketch.tracking.frame_cache import FrameCache
from livesketch.tracking.params import TrackerParams
from livesketch.tracking.session_candidates import CandidateStage
from livesketch.tracking.session_keep import give, remember, untouched_keeps
from livesketch.tracking.session_solve import SolveStage
from livesketch.tracking.session_state import CheckedPath, TrackResult, _Point
from livesketch.tracking.session_verify import VerifyStage

__all__ = ["TrackResult", "TrackerSession"]


#: Paths per point whose checked tracks a re-solve remembers (see ``keep_untouched``).
CHECKED_PATHS = 8


class TrackerSession(CandidateStage, SolveStage, VerifyStage):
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
        self.cache = FrameCache(video, p.cache_bytes, p.colour_radius, p.colour_weight)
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

    def adopt(self, point_id: int, positions: np.ndarray, visible: np.ndarray,
              keyframes: dict[int, tuple[float, float]] | None = None) -> None:
        """Take a track made before, e.g. the one a saved project holds, as the track
        the point was given for ``keyframes`` (default: its current ones), as if this
        session had solved it.

        A re-solve of its look-alike group after an edit of another member then leaves
        it as it is, unless another member's path or track runs into it
        (:mod:`livesketch.tracking.session_keep`; with ``keep_untouched`` and
        ``verify_visibility``): a reopened project's drag must not move the points the
        user did not touch, though this session's candidates were found against other
        keyframes than the ones that made the track. Made for the current keyframes, it
        is published (its visible frames count as verified, the anchors of the other
        points' fill); made for others (a drag not yet re-solved), it is kept for them,
        which an undo brings back. Not while a solve runs.

        Parameters
        ----------
        positions : ndarray, shape (T, 2)
        visible : ndarray of bool, shape (T,)
        keyframes : dict, optional
            ``{frame: (x, y)}`` the track was made for.
        """
        positions = np.array(positions, dtype=np.float64)
        visible = np.array(visible, dtype=bool)
        if positions.shape != (self.n_frames, 2) or visible.shape != (self.n_frames,):
            raise TrackingError(
                f"point {point_id}: a track to adopt needs {self.n_frames} positions (x, y) "
                f"and as many visibility flags, one per frame (got positions of shape "
                f"{positions.shape} and flags of shape {visible.shape})")
        if not np.isfinite(positions).all():
            raise TrackingError(f"point {point_id}: the track to adopt has positions that "
                                f"are not numbers")
        with self._lock:
            pt = self._require(point_id)
            if self._solve_lock.locked():
                raise TrackingError(f"point {point_id}: a track cannot be adopted while "
                                    f"the tracker is solving")
            made_for = dict(pt.keyframes if keyframes is None else keyframes)
            track = TrackResult(positions, visible, float("nan"))
            give(pt, CheckedPath(made_for, track, track, visible.copy(), visible.copy()),
                 CHECKED_PATHS)
            if made_for == pt.keyframes:
                pt.verified, pt.voter_frames = visible.copy(), visible.copy()
                self._published[point_id] = track  # track() hands out copies
                self._dirty.discard(point_id)  # its published track is for these keyframes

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
            return res.copy()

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

    def graph(self, point_id: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """A point's candidate graph, for judging Eq. 1 itself: pos (T, K, 2), desc
        (T, K, D), node weights (T, K) (``inf`` where a slot holds no candidate) and the
        keyframe mask (T,); with :meth:`energy_weights`, the input of
        :func:`livesketch.tracking.shortest_path.shortest_paths`. Built from the point's
        keyframes and candidates now: call it after a solve, before the next edit."""
        with self._lock:
            pt = self._require(point_id)
            if pt.app_pos is None:
                raise TrackingError(f"point {point_id} has not been solved yet")
            return self._graph(point_id, dict(pt.keyframes))

    def energy_weights(self) -> dict:
        """The weights of Eq. 1 the last solve used (``lambda_d``, ``lambda_u``,
        ``lambda_o``, ``skip``, ``motion_scale``, and the common-motion ``reference``)."""
        with self._lock:
            args = self._dp_args()
            if args["reference"] is not None:
                args["reference"] = args["reference"].copy()  # not the session's own
            return args

    @property
    def dirty(self) -> set[int]:
        """Points whose published track is out of date."""
        with self._lock:
            return set(self._dirty)

    # ----------------------------------------------------------------- solving
    def solve(self, point_ids: Iterable[int] | None = None,
              progress: Callable[[float, float], None] | None = None,
              cancel: Callable[[], bool] | threading.Event | None = None,
              provisional: bool = False) -> dict[int, TrackResult]:
        """Bring tracks up to date: the given points (default: every changed point) and
        their ambiguity groups.

        Parameters
        ----------
        point_ids : iterable of int, optional
        progress : callable ``(done, total)``, optional
        cancel : callable returning True, or threading.Event, optional
            Checked every frame; when set, :class:`Cancelled` is raised and the published
            tracks stay as they were.
        provisional : bool
            A live preview's solve (the drag not yet released): its tracks are not the
            ones the points are given for their keyframes (see
            :mod:`livesketch.tracking.session_keep`), so a long drag does not push out
            those the points had before it, which an undo brings back.

        Returns
        -------
        tracks : dict of int to TrackResult
            The re-solved points.
        """
        check = _cancel_checker(cancel)
        try:
            with self._solve_lock, single_blas_thread():
                return self._solve_locked(point_ids, progress, check, provisional)
        finally:
            with self._lock:
                for pid in self._removed:
                    self._points.pop(pid, None)
                self._removed.clear()

    def _solve_locked(self, point_ids, progress, check,
                      provisional: bool = False) -> dict[int, TrackResult]:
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
            results = self._update_and_solve(wanted, snapshot, versions, check, provisional)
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
                          versions: dict[int, int], check,
                          provisional: bool = False) -> dict[int, TrackResult]:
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
            # A member the user did not touch keeps its track (session_keep): checking
            # and filling it again against the dragged point's new track moved points
            # the user did not touch (a paw's drag moved the dog's tail tip on 55
            # frames, its path unchanged), and so did Eq. 2's choosing another path for
            # it where the drag had not come near it (a drag on a hind paw moved the
            # nose and the right ear in an app trial).
            kept: dict[int, CheckedPath] = {}
            if self.params.keep_untouched:
                kept = untouched_keeps(self._points, results, wanted, snapshot,
                                       self.params.overlap_radius,
                                       self.params.max_overlap_fraction)
            fresh = {pid: res for pid, res in results.items() if pid not in kept}
            # The others are checked against the kept tracks, not the published ones
            # these replace.
            checked = self._verify(fresh, snapshot, check, kept) if fresh else {}
            # Recorded only once checked: a cancelled check records nothing.
            for pid, entry in kept.items():
                pt = self._points[pid]
                pt.verified, pt.voter_frames = entry.verified, entry.voter_frames
                if not provisional:  # what the user is shown and keeps now
                    give(pt, entry, CHECKED_PATHS)
            for pid, res in fresh.items():
                remember(self._points[pid], snapshot[pid], res, checked[pid],
                         not provisional, pid in wanted, CHECKED_PATHS)
            # A kept track goes out as a copy, with the cost of its path now: the
            # remembered arrays must not be changed by whoever holds the result.
            results = {pid: replace(kept[pid].track.copy(), cost=res.cost)
                       if pid in kept else checked[pid] for pid, res in results.items()}
        return results


def _cancel_checker(cancel) -> Callable[[], None]:
    if cancel is None:
        return lambda: None
    is_set = cancel.is_set if hasattr(cancel, "is_set") else cancel

    def check() -> None:
        if is_set():
            raise Cancelled("tracking was cancelled")

    return check
