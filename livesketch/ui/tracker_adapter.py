"""The one place the app talks to the tracker session (``livesketch.tracking``).

The runner keeps a :class:`SessionMirror` in its worker thread: a tracker session plus
the keyframes it was last given, so each job only tells the session what changed since
(the session keeps its descriptor and candidate caches between jobs).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from livesketch.core.model import Track

#: What the app sends the tracker: ``{point_id: {frame: (x, y)}}``.
Keyframes = dict[int, dict[int, tuple[float, float]]]


class SessionMirror:
    """A tracker session over one video and the keyframes it holds (worker thread only)."""

    def __init__(self, video) -> None:
        from livesketch.tracking.session import TrackerSession

        self.session = TrackerSession(video)
        self.synced: Keyframes = {}

    def sync(self, wanted: Keyframes) -> None:
        """Make the session hold exactly the points and keyframes of ``wanted``."""
        s = self.session
        for pid in [p for p in self.synced if p not in wanted]:
            s.remove_point(pid)
            del self.synced[pid]
        for pid, keys in wanted.items():
            have = self.synced.get(pid)
            if have is None:
                s.add_point(pid, dict(keys))
                have = self.synced[pid] = dict(keys)
            for frame, xy in keys.items():
                if have.get(frame) != xy:
                    s.set_keyframe(pid, frame, *xy)
                    have[frame] = xy
            for frame in [f for f in have if f not in keys]:
                s.remove_keyframe(pid, frame)
                del have[frame]

    def solve(self, point_ids: list[int], progress: Callable[[float, float], None],
              cancel: Callable[[], bool]) -> dict[int, Track]:
        """Solve ``point_ids`` (and whatever the session re-solves with them, e.g. their
        ambiguity group); returns the tracks by point id."""
        results = self.session.solve(point_ids=point_ids, progress=progress, cancel=cancel)
        return {int(pid): _as_track(r) for pid, r in results.items()}


def _as_track(result) -> Track:
    if isinstance(result, Track):
        return result
    return Track(np.asarray(result.positions, dtype=np.float64),
                 np.asarray(result.visible, dtype=bool), float(getattr(result, "cost", 0.0)))
