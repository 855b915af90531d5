"""The sketch-transfer workflow: Map Points, the live preview's rig, sketch edits.

:class:`SketchWorkflow` owns the :class:`~livesketch.ui.preview_engine.PreviewEngine`
and keeps it in step with the model: a change event marks what is stale and one
coalesced update runs when the event loop is next idle (an undo of ten steps rebuilds
once). A new rig (meshing and factoring, 0.1-0.3 s) is built from a copy of the model
in a worker thread while the old preview stays on screen; new targets (the motion
panel) and rigidity (the slider) are applied at once. "Map Points" runs the contour
mapping in a worker thread and lands as one :class:`~livesketch.core.commands.SetBindings`
step.
"""

from __future__ import annotations

import copy

import numpy as np
from PySide6.QtCore import QObject, QTimer, Signal

from livesketch.core.commands import Command, SetBindings
from livesketch.core.errors import LiveSketchError
from livesketch.core.flip_commands import FlipSketch
from livesketch.core.model import Project
from livesketch.pipeline import (
    MotionTransfer,
    needs_tracking,
    one_video_note,
    reference_frames,
    stored_transfer,
    transfer_motion,
    transfer_note_items,
)
from livesketch.ui.notes import ShownNote, shown_notes
from livesketch.ui.preview_engine import PreviewEngine, preview_frame_index
from livesketch.ui.tasks import run_in_background

Frames = tuple[np.ndarray, np.ndarray | None] | None


def _frames_of(frames: Frames, k: int) -> tuple[np.ndarray | None, np.ndarray | None]:
    # The window's video is the first motion's; the others are read from their files.
    return frames if k == 0 and frames is not None else (None, None)


def map_points(project: Project, frames: Frames = None, mirror: dict | None = None):
    """Run the transfer of every motion on a copy of ``project`` (worker thread).

    Parameters
    ----------
    project : Project
    frames : (reference frame, neighbour) of the first motion, optional
        From the window's video by :func:`~livesketch.pipeline.reference_frames`, so
        GrabCut gets the same motion seeds as on the command line; read from the video
        file when None.
    mirror : dict, optional
        ``{motion id: bool}``: match the drawing's mirror image (True) or not (False)
        for those motions, whatever the match costs say (the user took the other match).

    Returns
    -------
    (transfers, bindings, notes) : (list of MotionTransfer, list of Binding, list of Note)
        The mapping, the bindings it gives (the user's own placements kept) and the
        pipeline's notes on it (:func:`~livesketch.pipeline.transfer_note_items`).
    """
    work = copy.deepcopy(project)
    transfers, notes = [], []
    for k, motion in enumerate(work.motions):
        frame, neighbour = _frames_of(frames, k)
        # A stick figure encloses nothing: the app places the points roughly inside it
        # and says so, since the user can drag them (the command line refuses instead).
        mt = transfer_motion(work, motion, frame_rgb=frame, neighbour_rgb=neighbour,
                             video_outline=motion.outline, open_drawing=True,
                             mirror=(mirror or {}).get(motion.id))
        transfers.append(mt)
        notes.extend(transfer_note_items(work, motion, mt))
    return transfers, work.bindings, notes


def restored_transfers(project: Project, frames: Frames = None) -> list[MotionTransfer]:
    """The transfers of an opened project whose points are all placed (worker thread).

    The outline match is found again, the placements are the stored ones, unchanged
    (:func:`~livesketch.pipeline.stored_transfer`); ``project`` is not modified.
    """
    return [stored_transfer(project, motion, *_frames_of(frames, k))
            for k, motion in enumerate(project.motions)]


def all_placed(project: Project) -> bool:
    """Whether every motion is tracked and each of its points is placed on the drawing."""
    if not project.sketch.strokes or not project.motions:
        return False
    return all(m.points and not needs_tracking(m)
               and all(project.binding(m.id, p.id) is not None for p in m.points)
               for m in project.motions)


def readable_notes(notes: list[str], n_motions: int) -> list[str]:
    """The pipeline's notes as sentences for the app (no "motion 0:" with one video)."""
    out = []
    for note in notes:
        note = one_video_note(note, n_motions)
        note = note[:1].upper() + note[1:]
        out.append(note if note.endswith(".") else note + ".")
    return out


class SketchWorkflow(QObject):
    """Keeps the preview current and runs Map Points for one main window.

    Signals
    -------
    preview_changed()
        The preview's geometry or a solved frame changed: repaint.
    mapping_done(message)
        Map Points ended (the message is for the status bar).
    transfers_changed()
        The outline matches in use changed (Map Points, an opened project's placements
        prepared, a new drawing imported, its undo).
    """

    preview_changed = Signal()
    notes_changed = Signal()
    mapping_started = Signal()
    mapping_done = Signal(str)
    transfers_changed = Signal()

    def __init__(self, window) -> None:
        super().__init__()
        self.window = window
        self.engine = PreviewEngine()
        self.mapping = False
        self.rebuilds = 0  # counts rig rebuilds (the pane refits its view after one)
        self.moves = 0  # counts handle moves done on the existing rig (no new mesh)
        self._unsubscribe = None
        self._stale = ""  # "" | "targets" | "rig"
        self._pending_adjust: dict = {}
        self._generation = 0  # bumped by every rebuild started; stale results are dropped
        self._building: int | None = None  # generation of the background rebuild, if any
        # The transfers belong to the drawing they were made for (an imported drawing
        # replaces the Sketch object; its undo brings the same object back), so one is
        # kept per drawing: undo and redo across an import find theirs again.
        self._mapped: dict[int, tuple] = {}  # id(Sketch) -> (Sketch, {motion id: transfer})
        self._restore_failed_for: tuple | None = None  # (drawing, video) a restore failed on
        self._restore_wanted = False  # an opened project's placements await their transfers
        self._restore_token: object | None = None  # the background restore running, if any
        # The last Map Points' notes (ui.notes.ShownNote), while its placements stand;
        # kept per drawing as the transfers are, so an undo and redo bring them back.
        self.note_items: list = []
        self._mapped_notes: dict[int, list] = {}  # id(Sketch) -> notes
        self._timer = QTimer(self)
        self._timer.setSingleShot(True)
        self._timer.setInterval(0)
        self._timer.timeout.connect(self._update_soon)

    @property
    def document(self):
        return self.window.document

    def set_document(self, document) -> None:
        if self._unsubscribe is not None:
            self._unsubscribe()
        self._generation += 1  # a rebuild of the last document must not land here
        self._building = None
        self.engine = PreviewEngine(self.engine.vertex_budget)
        self._mapped, self._restore_token, self._mapped_notes = {}, None, {}
        self._set_notes([])
        self._restore_failed_for = None
        # A saved project (or an autosave) holds placements but not the outline match
        # the preview needs: it is found again, the placements kept as stored.
        self._restore_wanted = True
        self.transfers_changed.emit()
        self._unsubscribe = document.events.subscribe(
            self._model_changed, ("project", "strokes", "layers", "bindings", "pins", "joints",
                                  "adjust", "points", "tracks", "motions"))
        self._mark("rig")

    def push(self, *commands: Command, text: str = "") -> bool:
        return self.window.undo.push(*commands, text=text)

    # -------------------------------------------------------------- staleness
    def _model_changed(self, event) -> None:
        self._sync_transfers()
        if event.kind == "adjust":
            self._pending_adjust = {}
            self._mark("targets")
        elif event.kind == "strokes" and event.info.get("attribute") == "rigidity":
            self._rigidity_changed(event.ids)
        else:
            self._mark("rig")

    def _rigidity_changed(self, stroke_ids) -> None:
        sketch = self.document.project.sketch
        e = self.engine
        if e.rig is None or len(e._rigidity) != len(sketch.strokes) or self._building:
            self._mark("rig")
            return
        wanted = np.array([s.rigidity for s in sketch.strokes])
        present = {s.id for s in sketch.strokes}
        if any(i in present for i in stroke_ids) and not np.array_equal(wanted, e._rigidity):
            # Set exactly (an undo may restore several values), then fresh factors.
            e.rig.set_rigidity(wanted)
            e._rigidity = wanted
            e.finish_rigidity()
        self.preview_changed.emit()

    def _sync_transfers(self) -> None:
        """Give the engine the transfers made for the drawing shown, or none.

        After a new drawing is imported the old placements do not describe it: the
        preview asks for Map Points and the pane shows the points as not placed.
        """
        wanted = self._mapping_for(self.document.project.sketch) or {}
        if not wanted and self._restore_token is None and all_placed(self.document.project) \
                and self._restore_failed_for != self._restore_key():
            # Placements this drawing holds but no match in memory for (an undo or redo
            # across an import or a Map Points): found again from the stored places.
            self._restore_wanted = True
        have = self.engine.transfers
        if have.keys() != wanted.keys() or any(have[k] is not t for k, t in wanted.items()):
            self.engine.transfers = dict(wanted)
            self.transfers_changed.emit()
        sketch = self.document.project.sketch
        placed = bool(wanted) and all_placed(self.document.project)
        self._set_notes(self._mapped_notes.get(id(sketch), []) if placed else [])

    @property
    def notes(self) -> list[str]:
        """The last Map Points' notes, as sentences."""
        return [n.text for n in self.note_items]

    def _set_notes(self, items: list) -> None:
        if items != self.note_items:
            self.note_items = list(items)
            self.notes_changed.emit()

    def placed(self) -> bool:
        """Whether the points' places on the drawing are in effect (mapped for this
        drawing, or an opened project's stored places being prepared)."""
        return bool(self.engine.transfers) or self._restoring()

    def _restoring(self) -> bool:
        return self._restore_token is not None or (
            self._restore_wanted and self._mapping_for_shown() is None
            and all_placed(self.document.project))

    def _mapping_for(self, sketch) -> dict | None:
        """The transfers kept for ``sketch`` (that very object), or None."""
        entry = self._mapped.get(id(sketch))
        return entry[1] if entry is not None and entry[0] is sketch else None

    def _mapping_for_shown(self) -> dict | None:
        return self._mapping_for(self.document.project.sketch)

    def _restore_key(self) -> tuple:
        return (id(self.document.project.sketch), id(self.window.video))

    def video_changed(self) -> None:
        """The window's video was set (opened, located): placements that could not be
        prepared without it are tried again."""
        self._restore_failed_for = None
        self._sync_transfers()
        self._mark("rig")

    # -------------------------------------------------------------- opened projects
    def _frames(self, project: Project) -> Frames:
        video = self.window.video
        if video is None or not project.motions:
            return None
        return reference_frames(video, int(project.reference_frame))

    def _start_restore(self) -> None:
        """Find the outline match of an opened project's placements in a worker thread."""
        self._restore_wanted = False
        project = self.document.project
        snapshot, sketch = copy.deepcopy(project), project.sketch
        frames = self._frames(project)
        token = self._restore_token = object()
        self.engine.clear("Preparing the preview of the saved placements…")
        self.preview_changed.emit()

        def done(transfers) -> None:
            if token is self._restore_token:
                self._restore_token = None
                self._restored(sketch, transfers)

        def failed(message: str) -> None:
            if token is self._restore_token:
                self._restore_token = None
                self._restore_failed(message)

        self._restore_task = run_in_background(
            lambda: restored_transfers(snapshot, frames), done, failed,
            "Preparing the preview")

    def _restore_now(self) -> None:
        """The same on this thread (refresh: the export dialog must not wait for it)."""
        self._restore_wanted, self._restore_token = False, None
        project = self.document.project
        try:
            transfers = restored_transfers(project, self._frames(project))
        except LiveSketchError as exc:
            self._restore_failed(str(exc))
            return
        self._restored(project.sketch, transfers)
        self._timer.stop()

    def _restored(self, sketch, transfers: list[MotionTransfer]) -> None:
        if self._mapping_for(sketch) is not None:
            return  # Map Points ran meanwhile: its result stands
        self._mapped[id(sketch)] = (sketch, {t.motion_id: t for t in transfers})
        self._sync_transfers()
        self._mark("rig")

    def _restore_failed(self, message: str) -> None:
        self._restore_failed_for = self._restore_key()  # not again until something changes
        self.engine.clear(f"The saved placements cannot be previewed: {message} Press Map "
                          "Points to place the points again.")
        self.preview_changed.emit()

    def _mark(self, what: str) -> None:
        if self._building is not None:
            what = "rig"  # the rebuild running started from the model before this change
        if what == "rig" or not self._stale:
            self._stale = what
        self._timer.start()

    def _update_soon(self) -> None:
        """The coalescing timer: a new rig is built in a worker thread (the old preview
        stays on screen and the window stays responsive meanwhile); targets at once."""
        if self._building is not None or self._restore_token is not None:
            return  # _built (or the restore) starts the next one
        if self._restore_wanted:
            if self._mapping_for_shown() is None and all_placed(self.document.project):
                self._start_restore()
                return
            self._restore_wanted = False
        if self._stale == "rig":
            # A dropped point, pin or joint that stays inside its mesh moves on the rig
            # we have (a few ms, exact); only a real change of the mesh waits for a worker.
            if self.engine.move_points(self.document.project):
                self._stale = ""
                self.moves += 1
                self.preview_changed.emit()
                return
            self._build_in_background()
        else:
            self.refresh()

    def _build_in_background(self) -> None:
        self._stale = ""
        self._generation += 1
        generation = self._generation
        snapshot = copy.deepcopy(self.document.project)
        engine = PreviewEngine(self.engine.vertex_budget)
        engine.transfers = dict(self.engine.transfers)
        self._building = generation

        def build() -> PreviewEngine:
            engine.rebuild(snapshot)
            return engine

        self._build_task = run_in_background(
            build, lambda e: self._built(e, generation),
            lambda m: self._built(None, generation, m), "Updating the preview")

    def _built(self, engine: PreviewEngine | None, generation: int, message: str = "") -> None:
        if generation != self._generation:
            return  # a later change or a refresh() made this one out of date
        self._building = None
        if engine is None:
            self.engine.clear(f"The preview could not be updated: {message}")
        else:
            self.engine = engine
            self._sync_transfers()  # the drawing may have been replaced meanwhile
        self.rebuilds += 1
        self.preview_changed.emit()
        if self._stale:
            self._timer.start()

    def refresh(self) -> None:
        """Bring the preview up to date now, on this thread (tests, the export dialog)."""
        self._timer.stop()
        if self._restoring():
            self._restore_now()
        stale, self._stale = self._stale, ""
        if self._building is not None:
            self._building = None  # its result is dropped: rebuild from the model as it is
            self._generation += 1
            stale = "rig"
        project = self.document.project
        if stale == "rig":
            self._generation += 1
            self.engine.rebuild(project)
            self.rebuilds += 1
        elif stale == "targets":
            self.engine.retarget(project, self._pending_adjust)
        if stale:
            self.preview_changed.emit()

    # -------------------------------------------------------------- preview frames
    def animation_frame(self, video_frame: int) -> int | None:
        """The solved animation frame shown beside ``video_frame``; None without a preview.

        New targets are applied first; a new rig is not waited for (the last one shows
        until the background rebuild lands)."""
        if self._stale == "targets" and self._building is None:
            self.refresh()
        e = self.engine
        if not e.ready:
            return None
        project = self.document.project
        motions = project.motions
        adj = None
        if motions:  # .get: reading must not add an adjustment to the project
            adj = project.adjust.get(motions[0].id)
            adj = self._pending_adjust.get(motions[0].id, adj)
        start = adj.start if adj is not None else 0
        speed = adj.speed if adj is not None else 1.0
        return e.frame(preview_frame_index(video_frame, e.geometry.n_frames, start, speed))

    def preview_adjust(self, motion_id: int, adjust) -> None:
        """Show an adjustment the panel has not committed yet (a spin box being changed)."""
        self._pending_adjust[motion_id] = adjust
        if self.engine.rig is not None and not self._stale and self._building is None:
            self.engine.retarget(self.document.project, self._pending_adjust)
            self.preview_changed.emit()
        else:
            self._mark("targets")

    # -------------------------------------------------------------- Map Points
    def can_map(self) -> str:
        """Empty when Map Points can run, else what to do first (plain words)."""
        project = self.document.project
        if not project.motions or not project.motions[0].points:
            return "Add control points on the video and track them first."
        if not project.sketch.strokes:
            return "Import or draw a drawing first."
        for m in project.motions:
            if needs_tracking(m):
                return "Track the control points first (Track All Points)."
        return ""

    def map_points(self, other_match: bool = False) -> None:
        """Place the control points on the drawing (in the background); one undo step.

        ``other_match``: where the last mapping could not tell whether the drawing faces
        the video's way (:meth:`undecided_mirror`), take the other of its two matches.
        """
        problem = self.can_map()
        if problem:
            self.window.status(problem)
            self.mapping_done.emit(problem)
            return
        if self.mapping:
            return
        mirror = {k: not m for k, m in self.undecided_mirror().items()} if other_match else None
        project = copy.deepcopy(self.document.project)
        frames = self._frames(project)
        self.mapping = True
        self.mapping_started.emit()
        self.window.begin_busy("Mapping points…")
        self._map_task = run_in_background(
            lambda: map_points(project, frames, mirror), self._map_done, self._map_failed,
            "Mapping points")

    def undecided_mirror(self) -> dict[int, bool]:
        """``{motion id: mirrored}`` of the mappings in use whose direct and mirrored
        matches cost about the same (Map Points then offers the other one)."""
        return {k: t.mapping.mirrored for k, t in self.engine.transfers.items()
                if t.mapping.mirror_undecided}

    def flip_drawing(self) -> None:
        """Mirror the drawing left to right (one undo step) and map the points again."""
        project = self.document.project
        if not project.sketch.strokes:
            self.window.status("Import or draw a drawing first.")
            return
        remap = bool(project.bindings) and not self.can_map() and not self.mapping
        if not self.window.undo.push(FlipSketch(), text="Flip drawing",
                                     awaiting_mapping=remap):
            return
        if remap:
            # The placements were made for the drawing facing the other way: the match
            # is found again, and its placements merge into the flip's undo step.
            self.window.status("Drawing flipped left to right; mapping the points again…")
            self.map_points()
        else:
            self.window.status("Drawing flipped left to right. Undo flips it back.")

    def _map_done(self, result) -> None:
        transfers, bindings, notes = result
        self.mapping = False
        self.window.end_busy()
        self._restore_wanted, self._restore_token = False, None
        sketch = self.document.project.sketch
        self._mapped[id(sketch)] = (sketch, {t.motion_id: t for t in transfers})
        self._mapped_notes[id(sketch)] = self._map_notes(transfers, notes)
        self._sync_transfers()
        self.push(SetBindings(bindings), text="Map points")
        self.window.undo.stop_awaiting_mapping()
        self._mark("rig")
        self.refresh()
        items = self.note_items
        message = ("Points mapped onto the drawing. Drag any that landed badly; press Play "
                   "to see it move.")
        if items:
            # The notes themselves go to the Notes list: the status bar lost them after a
            # few seconds and cut them at the window's edge.
            n = len(items)
            message += f" {n} note{'s' if n > 1 else ''} to check: see Notes."
        self.window.status(message, 15000)
        self.mapping_done.emit(message)

    def _map_notes(self, transfers, notes) -> list:
        """What the command line notes about the same mapping (folds, points moved onto
        the drawing, outlines that differ, GrabCut's fallback), then the open drawing."""
        items = shown_notes(notes, len(self.document.project.motions))
        for t in transfers:  # the open drawing's note, once
            if t.sketch_note and all(t.sketch_note != i.text for i in items):
                items.append(ShownNote(t.sketch_note, motion_id=t.motion_id))
        if any(t.video_outline.fallback for t in transfers):
            items.append(ShownNote("You can draw the outline on the video (Outline Pen)."))
        return items

    def _map_failed(self, message: str) -> None:
        self.mapping = False
        self.window.undo.stop_awaiting_mapping()
        self.window.end_busy()
        self.window.error("Map Points did not work", message)
        self.mapping_done.emit(message)
