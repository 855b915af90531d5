"""What a :class:`~livesketch.tracking.session.TrackerSession` keeps per point: its
keyframes, candidates, chains, best path and the evidence of its last visibility check."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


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

    def copy(self) -> TrackResult:
        """The same track in arrays of its own."""
        return TrackResult(self.positions.copy(), self.visible.copy(), self.cost)


@dataclass
class CheckedPath:
    """A path a point was checked from and what the check made of it: its keyframes
    then, the path before the check, the track it was checked and filled into, and the
    frames it verified (T,) and let vote (T,) (``TrackerParams.keep_untouched``)."""

    keyframes: dict
    path: TrackResult
    track: TrackResult
    verified: np.ndarray
    voter_frames: np.ndarray | None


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
    # (a, b, xy_a) -> the position on frame a carried by the flow to frames toward b
    # (the fill of unverified frames, ``fill_by_flow``).
    seen_carry: dict = field(default_factory=dict)
    # Frames of the last track verified by the first pass of the check (the neighbour
    # tests of the other points count it there only).
    voter_frames: np.ndarray | None = None
    # Frames of the last track the check verified (T,), before ``report_consistent``
    # adds the ones it reports visible on the path's and the neighbours' word: the fill
    # of the other points anchors on these, so what is reported does not move positions.
    verified: np.ndarray | None = None
    # The last few paths checked, oldest first (``TrackerParams.keep_untouched``).
    checked_paths: list[CheckedPath] = field(default_factory=list)
    # The last track the point was given for each keyframe set it had, oldest first
    # (solved for its own sake, or adopted; see ``session_keep``).
    given: list[CheckedPath] = field(default_factory=list)
    # (chain key, target keyframe xy) -> (chain, its drift-corrected copy).
    corrected: dict = field(default_factory=dict)


def _xy_key(xy) -> tuple:
    """A position as a cache key (rounded to 1/1000 px)."""
    return (round(float(xy[0]), 3), round(float(xy[1]), 3))
