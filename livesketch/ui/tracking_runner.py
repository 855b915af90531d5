"""Tracking in a worker thread: full runs, re-solves after a drag, and live previews.

The UI thread sends jobs with a *snapshot* of the keyframes (plain tuples), so the worker
never reads the model while the user edits it. Results come back as signals, which Qt
queues to the UI thread, with the snapshot they were computed from: the window applies a
result only if the point's keyframes still match (an undo meanwhile makes it stale).

Jobs run one at a time in submission order; a newer preview replaces a pending one, and a
preview is dropped as soon as a real job arrives, so dragging never queues up work.
"""

from __future__ import annotations

import itertools
import queue
import threading
from collections.abc import Callable
from dataclasses import dataclass, field

from PySide6.QtCore import QObject, Signal

from livesketch.core.errors import Cancelled, LiveSketchError
from livesketch.ui.tracker_adapter import Keyframes, SessionMirror

TRACK = "track"      # Track all / Track point: results shown as each point finishes
RESOLVE = "resolve"  # after a drag: one point's whole trajectory
PREVIEW = "preview"  # during a drag: the trail the drag would give, model untouched


@dataclass
class Job:
    kind: str
    keyframes: Keyframes
    point_ids: list[int]
    id: int = 0
    cancel: threading.Event = field(default_factory=threading.Event)


class TrackingRunner(QObject):
    """Runs tracker jobs on one worker thread.

    Signals
    -------
    progress(job_id, done, total)
        Work done so far (any unit; ``done / total`` is the fraction).
    tracks_ready(kind, job_id, tracks, keyframes)
        Finished tracks ``{point_id: Track}`` and the keyframe snapshot they used.
    job_finished(kind, job_id, status, message)
        ``status`` is ``"done"``, ``"cancelled"`` or ``"failed"`` (``message`` says why).
    """

    progress = Signal(int, int, int)
    tracks_ready = Signal(str, int, object, object)
    job_finished = Signal(str, int, str, str)

    def __init__(self, session_factory: Callable[[object], SessionMirror] = SessionMirror
                 ) -> None:
        super().__init__()
        self._factory = session_factory
        self._queue: queue.Queue[Job | None] = queue.Queue()
        self._ids = itertools.count(1)
        self._lock = threading.Lock()
        self._video = None
        self._video_generation = 0
        self._current: Job | None = None
        self._pending_preview: Job | None = None
        self._thread = threading.Thread(target=self._work, daemon=True, name="tracking")
        self._thread.start()

    # -------------------------------------------------------------- UI-thread side
    def set_video(self, video) -> None:
        """Track in ``video`` from now on (None: no video); cancels running jobs."""
        self.cancel_all()
        with self._lock:
            self._video = video
            self._video_generation += 1

    def submit(self, kind: str, keyframes: Keyframes, point_ids: list[int]) -> int:
        """Queue a job; returns its id. A preview replaces the pending preview, if any."""
        job = Job(kind, keyframes, list(point_ids), next(self._ids))
        with self._lock:
            if self._pending_preview is not None:
                self._pending_preview.cancel.set()
                self._pending_preview = None
            if kind == PREVIEW:
                self._pending_preview = job
            elif self._current is not None and self._current.kind == PREVIEW:
                self._current.cancel.set()
        self._queue.put(job)
        return job.id

    def cancel(self, job_id: int | None = None) -> None:
        """Cancel the running job (or the one with ``job_id``) at its next check."""
        with self._lock:
            current = self._current
        if current is not None and (job_id is None or current.id == job_id):
            current.cancel.set()

    def cancel_all(self) -> None:
        drained = []
        while True:
            try:
                drained.append(self._queue.get_nowait())
            except queue.Empty:
                break
        for job in drained:
            if job is not None:
                job.cancel.set()
                self.job_finished.emit(job.kind, job.id, "cancelled", "")
        self.cancel()

    def busy(self) -> bool:
        with self._lock:
            return self._current is not None or not self._queue.empty()

    def shutdown(self, timeout: float = 5.0) -> None:
        self.cancel_all()
        self._queue.put(None)
        self._thread.join(timeout)

    # -------------------------------------------------------------- worker side
    def _work(self) -> None:
        mirror: SessionMirror | None = None
        generation = -1
        while True:
            job = self._queue.get()
            if job is None:
                return
            with self._lock:
                if job is self._pending_preview:
                    self._pending_preview = None
                if job.cancel.is_set():
                    continue
                self._current = job
                video, video_generation = self._video, self._video_generation
            try:
                if video is None:
                    raise LiveSketchError("there is no video to track in; open one first")
                if mirror is None or generation != video_generation:
                    mirror = self._factory(video)
                    generation = video_generation
                self._run(job, mirror)
            except Cancelled:
                self.job_finished.emit(job.kind, job.id, "cancelled", "")
            except LiveSketchError as exc:
                self.job_finished.emit(job.kind, job.id, "failed", str(exc))
            except Exception as exc:  # noqa: BLE001 - a tracker bug reaches the user in words
                mirror = None  # its state is unknown now: start a fresh session next time
                self.job_finished.emit(job.kind, job.id, "failed",
                                       f"tracking failed unexpectedly ({type(exc).__name__}: "
                                       f"{exc})")
            else:
                status = "cancelled" if job.cancel.is_set() else "done"
                self.job_finished.emit(job.kind, job.id, status, "")
            finally:
                with self._lock:
                    self._current = None

    def _run(self, job: Job, mirror: SessionMirror) -> None:
        mirror.sync(job.keyframes)
        todo = [pid for pid in job.point_ids if pid in job.keyframes]
        total = len(todo)
        done: set[int] = set()
        for index, pid in enumerate(todo):
            if pid in done:
                continue
            if job.cancel.is_set():
                raise Cancelled("tracking was cancelled")

            def progress(d: float, t: float, index: int = index) -> None:
                self.progress.emit(job.id, index * 1000 + int(1000 * d / max(t, 1)),
                                   total * 1000)

            tracks = mirror.solve([pid], progress, job.cancel.is_set)
            # The session may re-solve a point's ambiguity group with it; those count too.
            fresh = {p: t for p, t in tracks.items() if p in job.keyframes and p not in done}
            done.update(fresh)
            self.progress.emit(job.id, (index + 1) * 1000, total * 1000)
            if fresh:
                self.tracks_ready.emit(job.kind, job.id, fresh, job.keyframes)
