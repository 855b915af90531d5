"""Tracking jobs, runnable in the app's worker thread or in a helper process (no Qt here).

The tracker's numpy code holds the GIL for up to a few hundred milliseconds at a time, so
tracking in a thread of the app's own process can stall the UI thread that long. The app
therefore runs tracking in a helper process (``python -m livesketch.ui.tracking_jobs``):
the UI process only sends keyframe snapshots and receives tracks, and its event loop
never waits for the tracker. :func:`run_job` is the same work in either place.

Protocol (pickles with a length prefix): the app writes ``("video", path)``,
``("job", id, keyframes, point_ids, shown, provisional, serials)``, ``("cancel", id)``
and ``("quit",)``; the helper
writes ``("progress", id, done, total)``, ``("tracks", id, {pid: (positions, visible,
cost)})`` and ``("finished", id, status, message)``.
"""

from __future__ import annotations

import contextlib
import os
import pickle
import queue
import struct
import sys
import threading
from collections.abc import Callable
from typing import BinaryIO

import numpy as np

from livesketch.core.errors import Cancelled, LiveSketchError, TrackingError
from livesketch.core.model import Track

#: What the app sends the tracker: ``{point_id: {frame: (x, y)}}``.
Keyframes = dict[int, dict[int, tuple[float, float]]]
#: The tracks the app shows: ``{point_id: (positions (T, 2), visible (T,), keyframes
#: they were made for)}``.
Shown = dict[int, tuple[np.ndarray, np.ndarray, dict]]
#: Which point each id is: ``{point_id: ControlPoint.serial}``.
Serials = dict[int, int]

_HEADER = struct.Struct("<I")
#: The helper's decoded-frame cache: the tracker keeps its own per-frame features, so a
#: small one suffices and the two processes together stay within a laptop's memory.
HELPER_VIDEO_CACHE_BYTES = 128 * 2**20


class SessionMirror:
    """A tracker session over one video and the keyframes it holds (one thread only).

    Each job tells the session only what changed since the last one, so the session keeps
    its descriptor and candidate caches between jobs.
    """

    def __init__(self, video) -> None:
        from livesketch.tracking.session import TrackerSession

        self.session = TrackerSession(video)
        self.synced: Keyframes = {}
        self.serials: Serials = {}

    def sync(self, wanted: Keyframes, shown: Shown | None = None,
             serials: Serials | None = None) -> None:
        """Make the session hold exactly the points and keyframes of ``wanted``.

        A point new to the session takes the track the app shows for it (``shown``) as
        the one it was given for the keyframes that track was made for
        (:meth:`TrackerSession.adopt`): after a reopened project, or a restart of the
        helper, a drag must not move the points the user did not touch because this
        session never saw the edits that made their tracks; and an undo of a drag made
        since brings back a track it knows.

        A point whose ``serials`` entry differs from the one it came with is another
        point with the same id (the last one deleted, a new one added): the session
        drops the old one's candidates and chains and starts the new one afresh (it had
        tracked the new point against the old one's appearance: 10.5 px from the truth
        in the median on the limb clip, 0.1 px afresh)."""
        s = self.session
        serials = serials or {}
        for pid in [p for p in self.synced if p not in wanted or (
                p in serials and self.serials.get(p, serials[p]) != serials[p])]:
            s.remove_point(pid)
            del self.synced[pid]
            self.serials.pop(pid, None)
        for pid, keys in wanted.items():
            have = self.synced.get(pid)
            if have is None:
                s.add_point(pid, dict(keys))
                have = self.synced[pid] = dict(keys)
                if pid in serials:
                    self.serials[pid] = serials[pid]
                track = (shown or {}).get(pid)
                if track is not None:
                    # A track that does not fit is not adopted, and fails nothing: the
                    # point is solved afresh with its group, as any point new here.
                    with contextlib.suppress(TrackingError):
                        s.adopt(pid, track[0], track[1], track[2])
            for frame, xy in keys.items():
                if have.get(frame) != xy:
                    s.set_keyframe(pid, frame, *xy)
                    have[frame] = xy
            for frame in [f for f in have if f not in keys]:
                s.remove_keyframe(pid, frame)
                del have[frame]

    def solve(self, point_ids: list[int], progress: Callable[[float, float], None],
              cancel: Callable[[], bool], provisional: bool = False) -> dict[int, Track]:
        """Solve ``point_ids`` (and whatever the session re-solves with them, e.g. their
        ambiguity group); returns the tracks by point id. ``provisional``: a live
        preview's solve (see :meth:`TrackerSession.solve`)."""
        results = self.session.solve(point_ids=point_ids, progress=progress, cancel=cancel,
                                     provisional=provisional)
        return {int(pid): Track(np.asarray(r.positions, dtype=np.float64),
                                np.asarray(r.visible, dtype=bool), float(r.cost))
                for pid, r in results.items()}


def run_job(mirror: SessionMirror, keyframes: Keyframes, point_ids: list[int],
            progress: Callable[[int, int], None],
            deliver: Callable[[dict[int, Track]], None],
            cancelled: Callable[[], bool], shown: Shown | None = None,
            provisional: bool = False, serials: Serials | None = None) -> None:
    """Track ``point_ids`` together in one solve, as ``livesketch track`` does.

    One solve, not one per point: the session's common motion, the visibility check's
    neighbour votes and the fill of hidden frames read every point being solved, so
    solving them one after another gave other tracks than the command line (the user
    test: up to 323 px apart on dance-twirl, 105 px on cat, from the same clicks).

    Parameters
    ----------
    mirror : SessionMirror
    keyframes : dict
        Every point's keyframes ``{point_id: {frame: (x, y)}}`` (the session holds all
        points, so ambiguity groups are found across them).
    point_ids : list of int
        The points to solve.
    progress : callable
        ``progress(done, total)`` in thousandths of a point.
    deliver : callable
        ``deliver({point_id: Track})`` once, with every solved point (and whatever the
        session re-solved with them, e.g. their ambiguity groups).
    cancelled : callable
        True when the job should stop; :class:`Cancelled` is raised then and nothing is
        delivered.
    shown : dict, optional
        The tracks the app shows ``{point_id: (positions, visible, keyframes they were
        made for)}``, taken by the points new to the session (see
        :meth:`SessionMirror.sync`).
    provisional : bool
        A live preview's solve (see :meth:`TrackerSession.solve`).
    serials : dict, optional
        ``{point_id: ControlPoint.serial}`` (see :meth:`SessionMirror.sync`).
    """
    mirror.sync(keyframes, shown, serials)
    todo = [pid for pid in point_ids if pid in keyframes]
    if not todo:
        return
    total = len(todo) * 1000
    if cancelled():
        raise Cancelled("tracking was cancelled")

    def solve_progress(d: float, t: float) -> None:
        progress(int(total * d / max(t, 1e-9)), total)

    tracks = mirror.solve(todo, solve_progress, cancelled, provisional)
    progress(total, total)
    fresh = {p: t for p, t in tracks.items() if p in keyframes}
    if fresh:
        deliver(fresh)


# --------------------------------------------------------------------- the wire


def write_message(stream: BinaryIO, message: tuple) -> None:
    data = pickle.dumps(message, protocol=pickle.HIGHEST_PROTOCOL)
    stream.write(_HEADER.pack(len(data)) + data)
    stream.flush()


def read_message(stream: BinaryIO) -> tuple | None:
    """The next message, or None at the end of the stream."""
    header = stream.read(_HEADER.size)
    if len(header) < _HEADER.size:
        return None
    size = _HEADER.unpack(header)[0]
    data = stream.read(size)
    if len(data) < size:
        return None
    return pickle.loads(data)


# --------------------------------------------------------------------- the helper process


def serve(inbox: BinaryIO, outbox: BinaryIO) -> None:
    """The helper's main loop: jobs run in order; cancels arrive while a job runs."""
    jobs: queue.Queue[tuple | None] = queue.Queue()
    cancelled: set[int] = set()
    lock = threading.Lock()

    def send(message: tuple) -> None:
        with lock:
            write_message(outbox, message)

    def read_inbox() -> None:
        while True:
            message = read_message(inbox)
            if message is None or message[0] == "quit":
                jobs.put(None)
                return
            if message[0] == "cancel":
                cancelled.add(message[1])
            else:
                jobs.put(message)

    threading.Thread(target=read_inbox, daemon=True).start()
    mirror: SessionMirror | None = None
    video = None
    video_path = None
    while True:
        message = jobs.get()
        if message is None:
            return
        if message[0] == "video":
            path = message[1]
            mirror = None  # a new document: a new session, even on the same file
            if path != video_path:
                if video is not None:
                    video.close()
                video, video_path = None, path
                with contextlib.suppress(LiveSketchError):
                    from livesketch.io.video import open_video

                    # Opened now, while the user clicks points.
                    video = open_video(path, cache_bytes=HELPER_VIDEO_CACHE_BYTES)
            continue
        _, job_id, keyframes, point_ids, shown, provisional, serials = message
        try:
            if job_id in cancelled:
                raise Cancelled("tracking was cancelled")
            if video is None:
                from livesketch.io.video import open_video

                video = open_video(video_path, cache_bytes=HELPER_VIDEO_CACHE_BYTES)
            if mirror is None:
                mirror = SessionMirror(video)
            run_job(mirror, keyframes, point_ids,
                    lambda d, t, job_id=job_id: send(("progress", job_id, d, t)),
                    lambda tracks, job_id=job_id: send(("tracks", job_id, {
                        p: (t.positions, t.visible, t.cost) for p, t in tracks.items()})),
                    lambda job_id=job_id: job_id in cancelled, shown, provisional, serials)
        except Cancelled:
            send(("finished", job_id, "cancelled", ""))
        except LiveSketchError as exc:
            send(("finished", job_id, "failed", str(exc)))
        except Exception as exc:  # noqa: BLE001 - a tracker bug reaches the user in words
            mirror = None  # its state is unknown now
            send(("finished", job_id, "failed",
                  f"tracking failed unexpectedly ({type(exc).__name__}: {exc})"))
        else:
            send(("finished", job_id, "cancelled" if job_id in cancelled else "done", ""))
        cancelled.discard(job_id)


def main() -> None:
    # Messages go out on the original stdout; anything a library prints goes to stderr.
    outbox = os.fdopen(os.dup(1), "wb")
    os.dup2(2, 1)
    serve(sys.stdin.buffer, outbox)


if __name__ == "__main__":
    main()
