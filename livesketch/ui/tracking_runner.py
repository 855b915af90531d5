"""Tracking off the UI thread: full runs, re-solves after a drag, and live previews.

The UI thread sends jobs with a *snapshot* of the keyframes (plain tuples), so tracking
never reads the model while the user edits it. Results come back as signals, which Qt
queues to the UI thread, with the snapshot they were computed from: the window applies a
result only if the point's keyframes still match (an undo meanwhile makes it stale).

Jobs run one at a time in submission order on a worker thread. For a video read from a
file the worker hands each job to a helper process (:mod:`livesketch.ui.tracking_jobs`),
so the tracker's long GIL-holding numpy calls never stall the UI; an in-memory video is
tracked in the worker thread itself. A newer preview replaces a pending one, and a preview
is cancelled as soon as a real job arrives, so dragging never queues up work.
"""

from __future__ import annotations

import itertools
import os
import queue
import subprocess
import sys
import threading
from dataclasses import dataclass, field
from pathlib import Path

from PySide6.QtCore import QObject, Signal

import livesketch
from livesketch.core.errors import Cancelled, LiveSketchError
from livesketch.core.model import Track
from livesketch.ui.tracking_jobs import (
    Keyframes,
    Serials,
    SessionMirror,
    Shown,
    read_message,
    run_job,
    write_message,
)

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
    shown: Shown = field(default_factory=dict)
    serials: Serials = field(default_factory=dict)


class _Helper:
    """The helper process and its pipes."""

    def __init__(self) -> None:
        env = dict(os.environ)
        root = str(Path(livesketch.__file__).resolve().parents[1])
        env["PYTHONPATH"] = os.pathsep.join(p for p in (root, env.get("PYTHONPATH")) if p)
        self.process = subprocess.Popen(
            [sys.executable, "-m", "livesketch.ui.tracking_jobs"], stdin=subprocess.PIPE,
            stdout=subprocess.PIPE, env=env)
        self.video_path: str | None = None
        # The runner's video generation the helper's session belongs to: a new document
        # on the same video file must not find the old document's session there.
        self.video_generation = -1
        self._lock = threading.Lock()

    def alive(self) -> bool:
        return self.process.poll() is None

    def send(self, message: tuple) -> bool:
        with self._lock:
            try:
                write_message(self.process.stdin, message)
                return True
            except (OSError, ValueError):
                return False

    def read(self) -> tuple | None:
        try:
            return read_message(self.process.stdout)
        except (OSError, ValueError, EOFError):
            return None

    def stop(self, timeout: float = 3.0) -> None:
        self.send(("quit",))
        try:
            self.process.wait(timeout)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait(timeout)


class TrackingRunner(QObject):
    """Runs tracker jobs on one worker thread (and, for video files, a helper process).

    Parameters
    ----------
    use_process : bool
        Track videos read from files in a helper process (the default; the UI never
        stalls). False tracks in the worker thread of the app's own process.
    prewarm : bool
        Start the helper and open the video in it as soon as a video is shown, so the
        first Track does not wait for it.

    Signals
    -------
    progress(job_id, done, total)
        Work done so far (``done / total`` is the fraction).
    tracks_ready(kind, job_id, tracks, keyframes)
        Finished tracks ``{point_id: Track}`` and the keyframe snapshot they used.
    job_finished(kind, job_id, status, message)
        ``status`` is ``"done"``, ``"cancelled"`` or ``"failed"`` (``message`` says why).
    """

    progress = Signal(int, int, int)
    tracks_ready = Signal(str, int, object, object)
    job_finished = Signal(str, int, str, str)

    def __init__(self, use_process: bool = True, prewarm: bool = True) -> None:
        super().__init__()
        self.use_process = use_process
        self.prewarm = prewarm
        self._queue: queue.Queue[Job | None] = queue.Queue()
        self._ids = itertools.count(1)
        self._lock = threading.Lock()
        self._video = None
        self._video_generation = 0
        self._current: Job | None = None
        self._waiting: dict[int, Job] = {}  # submitted jobs the worker has not taken yet
        self._pending_preview: Job | None = None
        self._helper: _Helper | None = None
        self._thread = threading.Thread(target=self._work, daemon=True, name="tracking")
        self._thread.start()

    # -------------------------------------------------------------- UI-thread side
    def set_video(self, video) -> None:
        """Track in ``video`` from now on (None: no video); cancels running jobs."""
        self.cancel_all()
        with self._lock:
            self._video = video
            self._video_generation += 1
        if self.prewarm and self._video_path(video) is not None:
            self._queue.put(Job("video", {}, []))  # the worker starts the helper early

    def _video_path(self, video) -> str | None:
        path = getattr(video, "path", None)
        return str(path) if (self.use_process and path is not None) else None

    def submit(self, kind: str, keyframes: Keyframes, point_ids: list[int],
               shown: Shown | None = None, serials: Serials | None = None) -> int:
        """Queue a job; returns its id. A preview replaces the pending preview, if any.
        ``shown``: the tracks the app shows, for a session that has not seen the points
        yet; ``serials``: which point each id is (see :meth:`SessionMirror.sync`)."""
        job = Job(kind, keyframes, list(point_ids), next(self._ids), shown=dict(shown or {}),
                  serials=dict(serials or {}))
        with self._lock:
            if self._pending_preview is not None:
                self._pending_preview.cancel.set()
                self._pending_preview = None
            if kind == PREVIEW:
                self._pending_preview = job
            self._waiting[job.id] = job
            current = self._current
        if kind != PREVIEW and current is not None and current.kind == PREVIEW:
            self._cancel_job(current)
        self._queue.put(job)
        return job.id

    def cancel(self, job_id: int | None = None) -> None:
        """Cancel the running job (or the one with ``job_id``) at its next check.

        A job with ``job_id`` still waiting in the queue (the worker busy opening the
        video) is cancelled at once: it will not start, and it finishes "cancelled" now.
        """
        with self._lock:
            current = self._current
            waiting = self._waiting.pop(job_id, None) if job_id is not None else None
            if waiting is not None:
                waiting.cancel.set()  # under the lock: the worker skips it when taken
        if waiting is not None:
            self.job_finished.emit(waiting.kind, waiting.id, "cancelled", "")
        elif current is not None and (job_id is None or current.id == job_id):
            self._cancel_job(current)

    def _cancel_job(self, job: Job) -> None:
        job.cancel.set()
        helper = self._helper
        if helper is not None:
            helper.send(("cancel", job.id))

    def cancel_all(self) -> None:
        drained = []
        while True:
            try:
                drained.append(self._queue.get_nowait())
            except queue.Empty:
                break
        with self._lock:  # a job cancel() already finished is not finished twice
            drained = [job for job in drained
                       if job is not None and self._waiting.pop(job.id, None) is job]
        for job in drained:
            if job.kind != "video":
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
        if self._helper is not None:
            self._helper.stop()
            self._helper = None

    # -------------------------------------------------------------- worker side
    def _work(self) -> None:
        mirror: SessionMirror | None = None
        generation = -1
        while True:
            job = self._queue.get()
            if job is None:
                return
            with self._lock:
                self._waiting.pop(job.id, None)
                if job is self._pending_preview:
                    self._pending_preview = None
                if job.cancel.is_set():
                    continue
                self._current = job
                video, video_generation = self._video, self._video_generation
            try:
                path = self._video_path(video)
                if job.kind == "video":
                    if path is not None:
                        self._ensure_helper(path, video_generation)
                    continue
                if video is None:
                    raise LiveSketchError("there is no video to track in; open one first")
                if path is not None:
                    self._run_in_helper(job, path, video_generation)
                else:
                    if mirror is None or generation != video_generation:
                        mirror = SessionMirror(video)
                        generation = video_generation
                    self._run_here(job, mirror)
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
                if job.kind != "video":
                    status = "cancelled" if job.cancel.is_set() else "done"
                    self.job_finished.emit(job.kind, job.id, status, "")
            finally:
                with self._lock:
                    self._current = None

    def _run_here(self, job: Job, mirror: SessionMirror) -> None:
        run_job(mirror, job.keyframes, job.point_ids,
                lambda d, t: self.progress.emit(job.id, d, t),
                lambda tracks: self.tracks_ready.emit(job.kind, job.id, tracks, job.keyframes),
                job.cancel.is_set, job.shown, job.kind == PREVIEW, job.serials)

    def _ensure_helper(self, path: str, generation: int) -> _Helper:
        helper = self._helper
        if helper is None or not helper.alive():
            try:
                helper = self._helper = _Helper()
            except OSError as exc:
                raise LiveSketchError(f"could not start the tracking process ({exc})") from None
        if helper.video_path != path or helper.video_generation != generation:
            # A new session there (the same file reopened too), as in this process.
            helper.send(("video", path))
            helper.video_path, helper.video_generation = path, generation
        return helper

    def _run_in_helper(self, job: Job, path: str, generation: int) -> None:
        helper = self._ensure_helper(path, generation)
        if not helper.send(("job", job.id, job.keyframes, job.point_ids, job.shown,
                            job.kind == PREVIEW, job.serials)):
            self._helper = None
            raise LiveSketchError("the tracking process stopped; try again")
        if job.cancel.is_set():
            helper.send(("cancel", job.id))
        while True:
            message = helper.read()
            if message is None:
                self._helper = None
                raise LiveSketchError("the tracking process stopped unexpectedly; try again")
            kind, job_id = message[0], message[1]
            if job_id != job.id:
                continue
            if kind == "progress":
                self.progress.emit(job.id, message[2], message[3])
            elif kind == "tracks":
                tracks = {p: Track(pos, vis, cost) for p, (pos, vis, cost) in message[2].items()}
                self.tracks_ready.emit(job.kind, job.id, tracks, job.keyframes)
            elif kind == "finished":
                status, text = message[2], message[3]
                if status == "cancelled":
                    raise Cancelled("tracking was cancelled")
                if status == "failed":
                    raise LiveSketchError(text)
                return
