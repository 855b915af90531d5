"""The motion-extraction workflow: point edits from the video pane, and tracking runs.

:class:`PointWorkflow` is the video pane's :class:`~livesketch.ui.point_tool.PointEditor`:
it turns the tool's requests into core commands on the undo stack and hands tracking to
the :class:`~livesketch.ui.tracking_runner.TrackingRunner`, then applies the tracks that
come back (only when the point's keyframes still match the ones tracked).
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
from PySide6.QtCore import QObject, QPointF, Signal
from PySide6.QtWidgets import QMenu

from livesketch.core.commands import (
    AddPoint,
    Command,
    DeletePoint,
    RemoveKeyframe,
    RenamePoint,
    SetKeyframe,
    SetTrack,
)
from livesketch.core.errors import LiveSketchError
from livesketch.core.model import Motion
from livesketch.pipeline import fold_item, lost_items, needs_tracking, stale_tracks
from livesketch.tracking.frame_cache import to_gray
from livesketch.tracking.lost import longest_stretch
from livesketch.tracking.params import TrackerParams
from livesketch.tracking.trackability import smooth_hint, smooth_points
from livesketch.ui.notes import TRACKING, shown_notes
from livesketch.ui.tracking_jobs import Keyframes, Serials, Shown
from livesketch.ui.tracking_runner import PREVIEW, RESOLVE, TRACK, TrackingRunner


def keyframe_snapshot(motion: Motion) -> Keyframes:
    """``{point_id: {frame: (x, y)}}`` of every point: what the tracker is given."""
    return {p.id: p.keyframe_xy() for p in motion.points}


def point_serials(motion: Motion) -> Serials:
    """``{point_id: serial}``: which point each id is, so a tracker session tells a new
    point from a deleted one with the same id."""
    return {p.id: p.serial for p in motion.points}


def shown_tracks(motion: Motion) -> Shown:
    """``{point_id: (positions, visible, keyframes it was made for)}`` of every point
    with a track: what the user sees, which a tracker session new
    to the points keeps for the keyframes it was made for (those a drag does not
    reach, and those an undo brings back). A track whose keyframes are not known
    (``Track.solved_for`` None) is taken as made for its point's keyframes now; one made
    for none (patched at a drag until its re-solve comes, or left so by a failed one)
    is not sent. Copies: the session holds them while the model may change."""
    return {p.id: (p.track.positions.copy(), p.track.visible.copy(),
                   p.keyframe_xy() if p.track.solved_for is None else dict(p.track.solved_for))
            for p in motion.points if p.track is not None and p.track.solved_for != {}}


class PointWorkflow(QObject):
    """Point edits and tracking for the window's current document.

    Signals
    -------
    tracking_started(text)
        A Track run began (the window shows a progress bar with Cancel, locks editing).
    tracking_progress(fraction)
    tracking_finished(message)
        The run ended; ``message`` is for the status bar.
    """

    tracking_started = Signal(str)
    tracking_progress = Signal(float)
    tracking_finished = Signal(str)

    def __init__(self, window, runner: TrackingRunner) -> None:
        super().__init__()
        self.window = window
        self.runner = runner
        self.track_job: int | None = None
        self.track_text = ""
        self.applied: list[Command] = []
        # job id -> (point ids, why, for the status bar when it is done)
        self.resolve_jobs: dict[int, tuple[list[int], str]] = {}
        self.preview_job: int | None = None
        self.preview_point: int | None = None
        self.menu: QMenu | None = None
        runner.progress.connect(self._progress)
        runner.tracks_ready.connect(self._tracks_ready)
        runner.job_finished.connect(self._job_finished)

    # -------------------------------------------------------------- shortcuts to the window
    @property
    def document(self):
        return self.window.document

    @property
    def pane(self):
        return self.window.video_pane

    def motion(self) -> Motion | None:
        motions = self.document.project.motions
        return motions[0] if motions else None

    def push(self, *commands: Command, **kwargs) -> bool:
        return self.window.undo.push(*commands, **kwargs)

    # -------------------------------------------------------------- PointEditor
    def editing_locked(self) -> bool:
        return self.track_job is not None or self.motion() is None

    def add_point(self, frame: int, x: float, y: float) -> None:
        motion = self.motion()
        if motion is None or self.editing_locked():
            return
        command = AddPoint(frame, x, y, motion_id=motion.id)
        if self.push(command):
            self.pane.select(command.point_id)
            label = motion.point(command.point_id).label
            hint = self._smooth_hint(label, frame, x, y)
            self.window.status(f"Added point {label} on frame {frame + 1}. "
                               + (hint or "Add more, then Track."), 12000 if hint else 8000)

    def point_tapped(self, point_id: int, distance_px: float) -> None:
        """A tap that hit point ``point_id`` without dragging it: it is selected."""
        motion = self.motion()
        if motion is None:
            return
        label = motion.point(point_id).label
        if distance_px < 4:
            where = "tapped"
        else:
            where = (f"the tap was {distance_px:.0f} px from it; tap farther away to add a "
                     "new point")
        self.window.status(f"Point {label} selected ({where}). Drag it to move it, Delete "
                           "removes it.", 12000)

    def refresh_tracking_notes(self, *_args) -> str:
        """Refresh the Notes list's tracking notes (after every change of the tracks:
        Track All, a re-solve, an undo): where the tracks cross over each other (the
        pipeline's fold note, once every point is tracked) and where points were not
        found for a while (:func:`livesketch.pipeline.lost_items`), so the user knows
        which frames to correct (paper: correcting the tracks is the user's part).
        Returns what the status bar says of them ("" for nothing)."""
        motion = self.motion()
        if motion is None:
            self.window.notes_panel.set_notes(TRACKING, [])
            return ""
        fold = None if needs_tracking(motion) else fold_item(
            motion, self.document.project.reference_frame)
        lost = lost_items(motion)
        n_motions = len(self.document.project.motions)
        # Kept in the Notes list: the status bar drops its message after a while.
        self.window.notes_panel.set_notes(TRACKING, shown_notes(([fold] if fold else [])
                                                                + lost, n_motions))
        if fold:
            return shown_notes([fold], n_motions)[0].text
        if lost:
            many = len(lost) > 1
            return (f"{len(lost)} point{'s were' if many else ' was'} not found on some "
                    "frames: the Notes (the button below) say where to look.")
        return ""

    def _still_lost(self, point_ids: list[int]) -> str:
        """After one point's re-solve: where it is still not found for a while (its
        longest such stretch), so the next frame to check is named; "" elsewhere. The
        user's loop is drag, look, drag: this is the look."""
        motion = self.motion()
        if motion is None or len(point_ids) != 1:
            return ""
        point = next((p for p in motion.points if p.id == point_ids[0]), None)
        if point is None or point.track is None:
            return ""
        lost = longest_stretch(point.track.visible)
        if lost is None:
            return ""
        more = ", and on others" if lost.stretches > 1 else ""
        return (f" It is still not found on frames {lost.start + 1} to {lost.stop}{more} "
                "(N and Shift+N go to each such stretch).")

    def _smooth_hint(self, label: str, frame: int, x: float, y: float) -> str:
        """The warning for a click on a smooth patch of the frame ("" elsewhere)."""
        video = self.pane.video
        if video is None:
            return ""
        try:
            gray = to_gray(video.frame(frame))
        except LiveSketchError:
            return ""  # the pane says the frame cannot be read
        smooth = smooth_points(gray, np.array([[x, y]]), TrackerParams().lk_window)
        return smooth_hint([label]) if smooth[0] else ""

    def move_point(self, point_id: int, frame: int, x: float, y: float) -> None:
        motion = self.motion()
        self.end_preview()
        if motion is None or self.editing_locked():
            return
        tracked = motion.point(point_id).track is not None
        command = SetKeyframe(point_id, frame, x, y, motion_id=motion.id)
        if self.push(command, text=f"Move point {point_id + 1}",
                     awaiting_track_of=point_id if tracked else None, motion_id=motion.id):
            if tracked:
                self.resolve(point_id)

    def preview_move(self, point_id: int, frame: int, x: float, y: float) -> None:
        """While dragging a tracked point: solve its trail with the drag as a keyframe."""
        motion = self.motion()
        if motion is None or self.window.video is None:
            return
        if motion.point(point_id).track is None:
            return
        keys = keyframe_snapshot(motion)
        keys[point_id] = {**keys[point_id], frame: (float(x), float(y))}
        self.preview_point = point_id
        # The dragged point's track too: made for its keyframes before the drag, which
        # an undo brings back.
        self.preview_job = self.runner.submit(PREVIEW, keys, [point_id], shown_tracks(motion),
                                              point_serials(motion))

    def end_preview(self) -> None:
        if self.preview_job is not None:
            self.runner.cancel(self.preview_job)
        self.preview_job = None
        self.preview_point = None
        if self.pane.preview_tracks:
            self.pane.preview_tracks = {}
            self.pane.update()

    def rename_point(self, point_id: int) -> None:
        motion = self.motion()
        if motion is None:
            return
        point = motion.point(point_id)
        name = self.window.dialogs.text(self.window, "Rename point",
                                        f"Name of point {point.label}:", point.name)
        if name is not None and name.strip() and name.strip() != point.name:
            self.push(RenamePoint(point_id, name.strip(), motion_id=motion.id))

    def delete_point(self, point_id: int | None = None) -> None:
        motion = self.motion()
        point_id = self.pane.selected if point_id is None else point_id
        if motion is None or point_id is None or self.editing_locked():
            return
        if self.push(DeletePoint(point_id, motion_id=motion.id),
                     text=f"Delete point {point_id + 1}"):
            # The status bar may still be saying "Added point N": say what happened now.
            self.window.status(f"Deleted point {point_id + 1}. Undo brings it back.")

    def remove_keyframe_here(self, point_id: int) -> None:
        motion = self.motion()
        if motion is None or self.editing_locked():
            return
        frame = self.window.cursor.frame
        tracked = motion.point(point_id).track is not None
        if self.push(RemoveKeyframe(point_id, frame, motion_id=motion.id),
                     awaiting_track_of=point_id if tracked else None, motion_id=motion.id):
            if tracked:
                self.resolve(point_id)

    def point_menu(self, point_id: int | None, pos: QPointF) -> None:
        if point_id is None:
            return
        motion = self.motion()
        menu = QMenu(self.pane)
        menu.addAction("Rename…", lambda: self.rename_point(point_id))
        track = menu.addAction("Track this point", lambda: self.track([point_id]))
        remove = menu.addAction("Remove keyframe on this frame",
                                lambda: self.remove_keyframe_here(point_id))
        point = motion.point(point_id)
        remove.setEnabled(self.window.cursor.frame in point.keyframes
                          and len(point.keyframes) > 1 and not self.editing_locked())
        track.setEnabled(not self.editing_locked() and self.window.video is not None)
        menu.addSeparator()
        delete = menu.addAction("Delete point", lambda: self.delete_point(point_id))
        delete.setEnabled(not self.editing_locked())
        self.menu = menu  # kept: a popup without an owner would be collected at once
        menu.popup(self.pane.mapToGlobal(pos.toPoint()))

    # -------------------------------------------------------------- tracking
    def track(self, point_ids: list[int] | None = None) -> None:
        """Track ``point_ids`` (all points when None) in the background."""
        motion = self.motion()
        if motion is None or self.window.video is None or self.track_job is not None:
            return
        ids = [p.id for p in motion.points] if point_ids is None else list(point_ids)
        if not ids:
            self.window.status("Add control points on the video first (click on it), "
                               "then Track.")
            return
        self.end_preview()
        self.applied = []
        self.track_text = (f"Track {len(ids)} points" if len(ids) > 1
                           else f"Track point {ids[0] + 1}")
        self.track_job = self.runner.submit(TRACK, keyframe_snapshot(motion), ids,
                                            shown_tracks(motion), point_serials(motion))
        self.tracking_started.emit(self.track_text)

    def cancel_tracking(self) -> None:
        if self.track_job is not None:
            self.runner.cancel(self.track_job)

    def resolve(self, point_id: int) -> None:
        self._resolve([point_id])

    def _resolve(self, point_ids: list[int], why: str = "") -> None:
        """Re-solve ``point_ids`` in one job: one undo step when it comes. ``why``
        ends the status bar's message then."""
        motion = self.motion()
        if motion is None or self.window.video is None or not point_ids:
            return
        job = self.runner.submit(RESOLVE, keyframe_snapshot(motion), list(point_ids),
                                 shown_tracks(motion), point_serials(motion))
        self.resolve_jobs[job] = (list(point_ids), why)
        self.window.status(f"Re-tracking {_points_text(point_ids)}…")

    def resolve_stale(self) -> None:
        """Re-solve, in one job, the points whose tracks were made for other keyframes
        than they have (:func:`livesketch.pipeline.stale_tracks`: saved before a drag's
        re-solve came): until then the project shows the drag's one-frame jump, and its
        export would carry it. The re-solved tracks are one undo step, and the project
        is then modified (its file still holds the stale tracks)."""
        motion = self.motion()
        if motion is not None:
            stale = stale_tracks(motion)
            self._resolve(stale, ": the project was saved before "
                          + ("its drag was" if len(stale) == 1 else "their drags were")
                          + " re-tracked")

    def resolving(self) -> set[int]:
        """Points whose re-solve is running."""
        return {pid for pids, _why in self.resolve_jobs.values() for pid in pids}

    def forget_jobs(self) -> None:
        """A new document: results of earlier jobs no longer apply."""
        self.runner.cancel_all()
        if self.track_job is not None:
            self.track_job = None
            self.tracking_finished.emit("Tracking stopped.")
        self.applied = []
        self.resolve_jobs.clear()
        self.preview_job = None
        self.preview_point = None

    def _still_current(self, point_id: int, keyframes: Keyframes) -> bool:
        motion = self.motion()
        if motion is None or all(p.id != point_id for p in motion.points):
            return False
        now = keyframe_snapshot(motion).get(point_id)
        return now == keyframes.get(point_id)

    def _progress(self, job_id: int, done: int, total: int) -> None:
        if job_id == self.track_job and total > 0:
            self.tracking_progress.emit(done / total)

    def _tracks_ready(self, kind: str, job_id: int, tracks: dict, keyframes: Keyframes) -> None:
        motion = self.motion()
        if motion is None:
            return
        if kind == PREVIEW:
            # Solved with the drag as a keyframe the model does not hold yet: show as is.
            if job_id == self.preview_job and self.pane.tool.drag is not None:
                ids = {p.id for p in motion.points}
                self.pane.preview_tracks = {p: t for p, t in tracks.items() if p in ids}
                self.pane.update()
            return
        fresh = {pid: t for pid, t in tracks.items() if self._still_current(pid, keyframes)}
        if not fresh:
            return
        for pid, t in fresh.items():
            t.solved_for = dict(keyframes[pid])
        commands = [SetTrack(pid, t, motion_id=motion.id) for pid, t in sorted(fresh.items())]
        if kind == TRACK and job_id == self.track_job:
            for command in commands:
                command.do(self.document)  # shown at once; one undo step when the run ends
            self.applied.extend(commands)
            self.window.refresh_frame_marks()  # the strip shows each track as it comes
        elif kind == RESOLVE and job_id in self.resolve_jobs:
            self.window.undo.push_resolve(commands)

    def _job_finished(self, kind: str, job_id: int, status: str, message: str) -> None:
        if kind == TRACK and job_id == self.track_job:
            self.track_job = None
            applied, self.applied = self.applied, []
            if applied:
                n = len({c.point_id for c in applied})
                text = self.track_text if status == "done" else f"{self.track_text} ({n} done)"
                self.window.undo.push_applied(applied, text)
            if status == "done":
                note = "Tracking finished. " + (
                    self.refresh_tracking_notes()
                    or "Scrub the timeline; drag a point that drifts.")
            elif status == "cancelled":
                note = (f"Tracking cancelled; {len(applied)} finished tracks kept." if applied
                        else "Tracking cancelled; the tracks are as they were.")
            else:
                note = "Tracking failed."
                self.window.error("Tracking failed", message)
            self.tracking_finished.emit(note)
        elif kind == RESOLVE and job_id in self.resolve_jobs:
            point_ids, why = self.resolve_jobs.pop(job_id)
            if status == "failed":
                self.window.error("Re-tracking failed", message)
            elif status == "done":
                text = _points_text(point_ids)
                self.window.status(f"{text[0].upper()}{text[1:]} re-tracked{why}."
                                   + self._still_lost(point_ids), 12000)
        elif kind == PREVIEW and job_id == self.preview_job:
            self.preview_job = None


def stale_warning(project, has_video: bool, pending: Iterable[int] = ()) -> str:
    """What the user is told while tracks made for other keyframes than their points
    have are used (:func:`livesketch.pipeline.stale_tracks`: a drag's re-solve still to
    come, or the project saved before it came): the animation can jump there until they
    are re-tracked, which needs the video. ``pending``: points whose re-solve is running.
    "" when no track is stale."""
    stale = [pid for motion in project.motions for pid in stale_tracks(motion)]
    if not stale:
        return ""
    one = len(stale) == 1
    it = "it" if one else "them"
    text = (f"{_points_text(stale).capitalize()} {'has' if one else 'have'} not been "
            f"re-tracked since {'its' if one else 'their'} keyframes changed: the "
            "animation can jump there. ")
    if not has_video:
        return text + f"Locate the video (File ▸ Locate Video…) to re-track {it}."
    if set(stale) <= set(pending):
        return text + (f"{'It is' if one else 'They are'} being re-tracked; the animation "
                       "is computed again when that is done.")
    return text + f"Track All Points re-tracks {it}."


def _points_text(point_ids: list[int]) -> str:
    """"point 3" or "points 1, 4", as the status bar names them (numbers from 1)."""
    if len(point_ids) == 1:
        return f"point {point_ids[0] + 1}"
    return "points " + ", ".join(str(p + 1) for p in point_ids)
