"""Which members of a re-solved look-alike group keep the tracks they have
(``TrackerParams.keep_untouched``, an addition to the paper).

A drag re-solves the dragged point's whole group (Eq. 2). A member the user did not
touch keeps its track:

- where its chosen path is one its track was checked from before, with the same
  keyframes (the last few paths are remembered per point: the app's live preview solves
  the group at each position a drag passes, and a path can change on the way and come
  back);
- else, the last track it was given for its keyframes (by a final solve, not a live
  preview's, or adopted from a saved project, see ``TrackerSession.adopt``), unless a
  path or track of another member now runs into it: the dragged point has taken its
  place, and Eq. 2 must decide it again.

A path that passes near a track on a frame or two has not taken its place: it runs into
the track only where the two share (come within ``overlap_radius``, both seen) more than
``max_overlap_fraction`` of the frames either is seen on, the share beyond which
Eq. 2's alternatives of one point count as one trajectory
(:func:`~livesketch.tracking.ambiguity.alternative_paths`). On BADJA dog, after
reopening, a hind paw's drag passed within 4 px of the other hind paw on one frame of 60;
counting that frame, re-solving moved the other paw on 42 frames by up to 71 px.
"""

from __future__ import annotations

import numpy as np

from livesketch.tracking.ambiguity import overlap_frames
from livesketch.tracking.session_state import CheckedPath, TrackResult, _Point


def runs_into(path: TrackResult, track: TrackResult, radius: float, fraction: float) -> bool:
    """Whether ``path`` and ``track`` share (within ``radius`` px, both seen) more than
    ``fraction`` of the frames either is seen on: a short path sitting on a long track
    has taken its place as much as a long one does."""
    shared = overlap_frames(path.positions, path.visible, track.positions, track.visible,
                            radius)
    seen = min(int(np.sum(path.visible)), int(np.sum(track.visible)))
    return bool(shared > fraction * seen)


def checked_before(pt: _Point, path: TrackResult, keyframes: dict) -> CheckedPath | None:
    """The remembered check of ``path`` made with the same ``keyframes``, or None."""
    for entry in reversed(pt.checked_paths):
        if (entry.keyframes == keyframes
                and np.array_equal(entry.path.positions, path.positions)
                and np.array_equal(entry.path.visible, path.visible)):
            return entry
    return None


def given_for(pt: _Point, keyframes: dict) -> CheckedPath | None:
    """The last track the point was given for ``keyframes``, or None."""
    for entry in reversed(pt.given):
        if entry.keyframes == keyframes:
            return entry
    return None


def untouched_keeps(points: dict[int, _Point], results: dict[int, TrackResult],
                    wanted: set[int], snapshot: dict[int, dict], radius: float,
                    fraction: float) -> dict[int, CheckedPath]:
    """The members of ``results`` (re-solved paths by point) not in ``wanted`` that keep
    a track, and the entry each keeps (see the module notes).

    A given track is given up where another member's outgoing track (its kept one, or
    its new path) runs into it, until none does: giving one up sends its new path out
    instead, which may run into another.
    """
    kept: dict[int, CheckedPath] = {}
    by_given: set[int] = set()
    for pid, res in results.items():
        if pid in wanted:
            continue
        entry = checked_before(points[pid], res, snapshot[pid])
        if entry is None:
            entry = given_for(points[pid], snapshot[pid])
            if entry is not None:
                by_given.add(pid)
        if entry is not None:
            kept[pid] = entry
    changed = True
    while changed:
        changed = False
        for pid in sorted(by_given & set(kept)):
            track = kept[pid].track
            others = [kept[q].track if q in kept else res
                      for q, res in results.items() if q != pid]
            if any(runs_into(o, track, radius, fraction) for o in others):
                del kept[pid]
                changed = True
    return kept


def remember(pt: _Point, keyframes: dict, path: TrackResult, track: TrackResult,
             final: bool, asked: bool, limit: int) -> None:
    """Record a point's checked path and track (copies: the arrays are views of whole
    batches, held for a while). The track becomes the one given for ``keyframes`` when
    the solve is ``final`` (what the user is shown and keeps: a member re-solved because
    a drag ran into it has this track now), or when the point has none for them yet and
    was not ``asked`` for. A live preview's solve is not final: a drag passes over
    points and leaves them, and the dragged point's passing keyframes would push out
    the tracks an undo brings back. At most ``limit`` of each are kept."""
    entry = CheckedPath(dict(keyframes), path.copy(), track.copy(), pt.verified.copy(),
                        None if pt.voter_frames is None else pt.voter_frames.copy())
    pt.checked_paths.append(entry)
    del pt.checked_paths[:max(0, len(pt.checked_paths) - limit)]
    if final or (not asked and given_for(pt, keyframes) is None):
        give(pt, entry, limit)


def give(pt: _Point, entry: CheckedPath, limit: int) -> None:
    """Make ``entry`` the track given for its keyframes (replacing the one before)."""
    pt.given = [e for e in pt.given if e.keyframes != entry.keyframes] + [entry]
    del pt.given[:max(0, len(pt.given) - max(limit, 1))]
