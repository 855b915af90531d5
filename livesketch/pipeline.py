"""The whole job on a project: track -> transfer -> deform, ending in AnimationGeometry.

This is the adapter between the document model and the array algorithms of
:mod:`livesketch.tracking`, :mod:`livesketch.transfer` and :mod:`livesketch.deform`. Each
stage is its own function (the command line shows one progress bar per stage);
:func:`animation_from_project` runs them all with one progress callback.

Stages on a project, per motion (video):

1. tracking: control points without a track of the video's length are tracked from
   their keyframes (:class:`~livesketch.tracking.TrackerSession`); the tracks are
   written into the project.
2. transfer: the object outline on the reference frame (GrabCut from the points, or the
   outline the user drew), the outline of the strokes that motion drives, their
   shape-context match, and mean-value placement of the points on the drawing. Points
   the user placed by hand (``Binding.user_set``) keep their place.
3. retargeting: per-frame targets on the sketch with the motion's adjustment.
4. deformation: every frame of the drawing (stroke-preserving ARAP), all motions'
   points, the pins and the joints together.

Several motions may drive one drawing (each layer names its motion); their targets are
brought to one length by holding a shorter motion's last frame (or repeating it, when it
loops).
"""

from __future__ import annotations

import contextlib
import copy
import os
import re
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from livesketch.core.animation import AnimationGeometry, fit_canvas
from livesketch.core.errors import Cancelled, TrackingError, TransferError
from livesketch.core.model import ROLE_DECORATION, Binding, Motion, Project, Track
from livesketch.core.stroke_chains import stroke_continues
from livesketch.tracking.lost import DRAG, lost_note
from livesketch.transfer.folds import fold_report
from livesketch.transfer.mapping import PointTransfer, transfer_points
from livesketch.transfer.retarget import retarget
from livesketch.transfer.similarity import fit_similarity
from livesketch.transfer.sketch_contour import (
    OpenDrawingError,
    ink_hull,
    keep_on_drawing,
    sketch_contour,
)
from livesketch.transfer.video_contour import (
    ObjectContour,
    check_points_in_frame,
    drawn_contour,
    video_object_contour,
)

Progress = Callable[[float, float], None] | None
Cancel = Callable[[], bool] | None


@dataclass
class MotionTransfer:
    """What the transfer stage found for one motion.

    Attributes
    ----------
    motion_id : int
    point_ids : list of int
        Control points in the order of every array below.
    video_outline : ObjectContour
    sketch_outline : ndarray, shape (n, 2)
    mapping : PointTransfer
        The automatic placement (before the user's own placements override it).
    sketch_points : ndarray, shape (P, 2)
        Where each point sits on the sketch (the user's binding where there is one).
    moved_onto_drawing : list of int
        Points whose automatic place fell off the drawing and were moved onto it.
    sketch_note : str
        Empty, or what the user should know about the placement (an open drawing).
    """

    motion_id: int
    point_ids: list[int]
    video_outline: ObjectContour
    sketch_outline: np.ndarray
    mapping: PointTransfer
    sketch_points: np.ndarray
    moved_onto_drawing: list[int] = field(default_factory=list)
    sketch_note: str = ""


@dataclass
class PipelineResult:
    """The animation and what happened on the way (notes for the user, seconds per stage)."""

    geometry: AnimationGeometry
    transfers: list[MotionTransfer] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    seconds: dict[str, float] = field(default_factory=dict)
    canvas_offset: np.ndarray = field(default_factory=lambda: np.zeros(2))


@dataclass(frozen=True)
class Note:
    """One of the pipeline's notes, with what it is about (the app lists them and a click
    on one selects its points and shows its frame).

    Attributes
    ----------
    text : str
        The note as :func:`transfer_notes` words it (``"motion <id>: ..."``).
    motion_id : int
    point_ids : tuple of int
        The control points it names (none: the whole drawing or outline).
    frame : int or None
        The frame to look at (0-based), None when no frame is more telling than another.
    """

    text: str
    motion_id: int
    point_ids: tuple[int, ...] = ()
    frame: int | None = None


def named(point) -> str:
    """A point as the notes name it: its number, and the name the user gave it if any
    ("3 (left wing)"; a point named by default, "Point 3", is just "3")."""
    if point.name and point.name != f"Point {point.id + 1}":
        return f"{point.label} ({point.name})"
    return point.label


def needs_tracking(motion: Motion) -> list[int]:
    """Ids of the motion's points without a track of the video's length."""
    n = motion.video.frames
    return [p.id for p in motion.points
            if p.track is None or (n and len(p.track.positions) != n)]


def stale_tracks(motion: Motion) -> list[int]:
    """Ids of the motion's points whose track was made for other keyframes than they
    have (:meth:`ControlPoint.track_is_stale`; ``"stale"`` in the project file: saved
    before a drag's re-solve came). The app re-solves them when the video opens; the
    pipeline tracks them again rather than render the drag's one-frame jump."""
    return [p.id for p in motion.points if p.track_is_stale()]


def track_motion(motion: Motion, progress: Progress = None,
                 cancel: Cancel = None) -> str | None:
    """Track the motion's untracked points, and those with a stale track
    (:func:`stale_tracks`), through its video; tracks go into the model.

    Returns
    -------
    note : str or None
        A warning naming the tracked points clicked on smooth patches of the video
        (:mod:`livesketch.tracking.trackability`), where their tracks are likely to drift.

    Raises
    ------
    TrackingError, VideoError
        From the tracker and the video reader, with plain messages.
    """
    from livesketch.io.video import open_video
    from livesketch.tracking import TrackerSession
    from livesketch.tracking.frame_cache import to_gray
    from livesketch.tracking.trackability import smooth_hint, smooth_keyframes

    todo_set = set(needs_tracking(motion)) | set(stale_tracks(motion))
    todo = sorted(todo_set)
    if not todo:
        if progress is not None:
            progress(1.0, 1.0)
        return None
    with open_video(motion.video.path) as video:
        session = TrackerSession(video)
        for p in motion.points:
            if not p.keyframes:
                raise TransferError(
                    f"control point {p.label} ({p.name}) has no keyframe to track from"
                )
            session.add_point(p.id, p.keyframe_xy(), name=p.name)
        for p in motion.points:
            if p.id not in todo_set and p.track is not None:
                # The tracks kept are the ones the points were given, as the app's
                # session takes them (TrackerSession.adopt): a re-tracked point of their
                # look-alike group is solved beside them, and the two agree. A track that
                # does not fit is not adopted and fails nothing.
                with contextlib.suppress(TrackingError):
                    session.adopt(p.id, p.track.positions, p.track.visible)
        session.solve(todo, progress=progress, cancel=cancel)
        tracks = session.tracks()
        smooth = smooth_keyframes(lambda k: to_gray(video.frame(k)),
                                  {pid: session.keyframes(pid) for pid in todo},
                                  session.params.lk_window)
    for p in motion.points:
        if p.id in todo:
            r = tracks[p.id]
            p.track = Track(r.positions, r.visible, float(r.cost))
    if not smooth:
        return None
    labels = [named(motion.point(pid)) for pid in smooth]
    hint = smooth_hint(labels)
    return f"motion {motion.id}: control {hint[0].lower()}{hint[1:].rstrip('.')}"


def motion_tracks(motion: Motion) -> np.ndarray:
    """The motion's tracks as one array (T, P, 2), points in model order."""
    missing = needs_tracking(motion)
    if missing:
        raise TransferError(
            f"control point {missing[0] + 1} of motion {motion.id} has no track yet; "
            "track the video first"
        )
    if not motion.points:
        raise TransferError(f"motion {motion.id} has no control points")
    return np.stack([p.track.positions for p in motion.points], axis=1)


def fold_note(motion: Motion, ref_frame: int = 0) -> str | None:
    """A warning when the tracked points turn over each other (the drawing would fold).

    Tracks that cross are nearly always tracking mistakes (a point slid off a
    textureless object, or swapped with a look-alike); naming the points and frames
    tells the user where one drag on a keyframe will fix it.
    """
    note = fold_item(motion, ref_frame)
    return note.text if note is not None else None


def fold_item(motion: Motion, ref_frame: int = 0) -> Note | None:
    """:func:`fold_note` with the points that cross and the first frame they fold on."""
    if len(motion.points) < 3:
        return None
    report = fold_report(motion_tracks(motion), ref_frame=ref_frame)
    if report.n_folded == 0:
        return None
    involved = [motion.points[i] for i in report.points_involved()]
    labels = ", ".join(named(p) for p in involved)
    first = int(np.argmax(report.folded))
    return Note(
        f"motion {motion.id}: control points {labels} cross over each other on "
        f"{report.n_folded} of {len(report.folded)} frames (from frame {first + 1}); the "
        "drawing folds there: check those tracks and drag the points back where they drift",
        motion.id, tuple(p.id for p in involved), first)


def lost_items(motion: Motion, advice: str = DRAG, label=named) -> list[Note]:
    """Where the motion's points were not found for a while
    (:func:`livesketch.tracking.lost.lost_note`), the longest stretch first: the frames a
    user should look at first.

    Parameters
    ----------
    motion : Motion
    advice : str
        What the note asks of the user there (:func:`~livesketch.tracking.lost.lost_note`):
        the app's drag by default.
    label : callable(ControlPoint) -> str
        How a note names a point (:func:`named` by default).
    """
    found = []
    for p in motion.points:
        if p.track is None:
            continue
        note = lost_note(label(p), p.track.visible, advice=advice)
        if note is not None:
            text, frame, length = note
            found.append((-length, p.id, Note(f"motion {motion.id}: {text}", motion.id,
                                              (p.id,), frame)))
    return [note for *_, note in sorted(found, key=lambda f: f[:2])]


def lost_notes(project: Project, advice: str, label=named) -> list[str]:
    """:func:`lost_items` of every motion of the project, for the commands with no Notes
    list to show them in (``livesketch animate``, ``livesketch export``): the frames
    where the animation may follow a point's estimated place rather than a seen one.

    Parameters
    ----------
    project : Project
    advice : str
        What each note asks of the user (see :func:`lost_items`).
    label : callable(ControlPoint) -> str
        How a note names a point.

    Returns
    -------
    notes : list of str
        Worded as the pipeline's other notes (``"motion <id>: control point ..."``), the
        longest stretch of each motion first.
    """
    return [note.text for motion in project.motions
            for note in lost_items(motion, advice, label)]


def driven_strokes(project: Project, motion_id: int) -> list:
    """The normal (non-decoration) strokes on layers this motion drives."""
    layers = {layer.id for layer in project.sketch.layers if layer.motion_id == motion_id}
    if len(project.motions) <= 1:
        layers = {s.layer_id for s in project.sketch.strokes}
    return [s for s in project.sketch.strokes
            if s.role != ROLE_DECORATION and s.layer_id in layers]


def reference_frames(video, ref: int) -> tuple[np.ndarray, np.ndarray | None]:
    """The reference frame and the one next to it, as the transfer's GrabCut seeding uses.

    Parameters
    ----------
    video : opened video
        Anything with ``frame(i)`` (an RGB array) and ``len()``: the command line's reader
        or the app's.
    ref : int
        The reference frame.

    Returns
    -------
    (frame, neighbour) : ndarray of uint8 (H, W, 3), and one of the same shape or None
        The neighbour is the next frame (the previous one at the end): the object moves
        against its surroundings between them (:mod:`livesketch.transfer.motion_seeds`).
        None for a one-frame video.
    """
    frame = np.asarray(video.frame(ref))
    n = len(video)
    if n <= 1:
        return frame, None
    return frame, np.asarray(video.frame(ref + 1 if ref + 1 < n else ref - 1))


def transfer_motion(
    project: Project,
    motion: Motion,
    frame_rgb: np.ndarray | None = None,
    video_outline: np.ndarray | None = None,
    sketch_outline: np.ndarray | None = None,
    open_drawing: bool = False,
    neighbour_rgb: np.ndarray | None = None,
    mirror: bool | None = None,
) -> MotionTransfer:
    """Place one motion's control points on the drawing and update the bindings.

    Parameters
    ----------
    project : Project
    motion : Motion
        Tracked (see :func:`track_motion`).
    frame_rgb : ndarray of uint8, shape (H, W, 3), optional
        The reference frame; read from the video, with its neighbour, when not given
        (:func:`reference_frames`; pass both from an opened video to get the same outline).
    video_outline : ndarray, shape (n, 2), optional
        An outline the user drew on the reference frame, used instead of GrabCut.
    sketch_outline : ndarray, shape (m, 2), optional
        An outline of the drawing the user drew, used instead of the traced one.
    open_drawing : bool
        When the drawing encloses no region (a stick figure), place the points inside
        its convex hull (:func:`ink_hull`; ``MotionTransfer.sketch_note`` says so) instead
        of refusing: for the app, where the user then drags them where they belong. A
        drawing whose points are all placed by the user never needs an outline.
    neighbour_rgb : ndarray of uint8, shape (H, W, 3), optional
        The frame next to ``frame_rgb`` (:func:`reference_frames`): GrabCut's seeds from
        the object's motion. Without it the outline is found from colour alone, which
        fails where the object and its surroundings share colours.
    mirror : bool, optional
        Match the drawing's mirror image (True) or the drawing itself (False) whatever
        the match costs say; None lets them decide
        (:func:`~livesketch.transfer.mapping.transfer_points`).

    Returns
    -------
    MotionTransfer

    Raises
    ------
    TransferError
        Points outside the frame, a drawing without a closed outline (unless
        ``open_drawing`` or every point is placed by hand), no strokes.
    """
    tracks = motion_tracks(motion)
    ref = int(project.reference_frame)
    if not 0 <= ref < len(tracks):
        raise TransferError(
            f"the reference frame {ref} is outside motion {motion.id}'s {len(tracks)} frames"
        )
    pts = tracks[ref]
    width, height = motion.video.width, motion.video.height
    neighbour = neighbour_rgb
    if frame_rgb is None and video_outline is None:
        from livesketch.io.video import open_video

        with open_video(motion.video.path) as video:
            frame_rgb, neighbour = reference_frames(video, ref)
    if frame_rgb is not None:
        height, width = frame_rgb.shape[:2]
    check_points_in_frame(pts, width, height)
    if video_outline is not None:
        outline = drawn_contour(video_outline, width, height)
    else:
        outline = video_object_contour(frame_rgb, pts, neighbour_frame=neighbour)
    strokes = driven_strokes(project, motion.id)
    sketch_note = ""
    if sketch_outline is None:
        try:
            sketch_outline = drawing_outline(project, motion.id)
        except OpenDrawingError:
            # Every point placed by hand: the outline only seeds placements not used.
            by_hand = all(placed_by_hand(project, motion.id, [p.id for p in motion.points]))
            if not (open_drawing or by_hand):
                raise
            sketch_outline = ink_hull([s.points for s in strokes], [s.width for s in strokes])
            if not by_hand:
                sketch_note = (
                    "The drawing has no closed outline, so the points were placed inside "
                    "its extent only roughly: drag each one where it belongs."
                )
    mapping = transfer_points(outline.contour, sketch_outline, pts, mirror=mirror)
    placed, moved = keep_on_drawing(mapping.sketch_points, [s.points for s in strokes],
                                    [s.width for s in strokes], [s.closed for s in strokes])
    for k, p in enumerate(motion.points):
        b = project.binding(motion.id, p.id)
        if b is not None and b.user_set:
            placed[k] = (b.x, b.y)
            moved[k] = False  # the user's place, not the automatic one, is used
        elif b is not None:
            b.x, b.y = float(placed[k, 0]), float(placed[k, 1])
        else:
            project.bindings.append(Binding(motion.id, p.id, float(placed[k, 0]),
                                            float(placed[k, 1])))
    return MotionTransfer(motion.id, [p.id for p in motion.points], outline,
                          np.asarray(sketch_outline, dtype=np.float64), mapping, placed,
                          [p.id for p, m in zip(motion.points, moved, strict=True) if m],
                          sketch_note)


def transfer_notes(project: Project, motion: Motion, transfer: MotionTransfer) -> list[str]:
    """What the user should check after one motion's transfer, in plain words.

    The texts of :func:`transfer_note_items`.
    """
    return [note.text for note in transfer_note_items(project, motion, transfer)]


def transfer_note_items(project: Project, motion: Motion,
                        transfer: MotionTransfer) -> list[Note]:
    """What the user should check after one motion's transfer, with what each is about.

    Each note starts with ``motion <id>:``: GrabCut fell back to the points' hull, the
    tracks cross over each other (:func:`fold_note`), points landed off the drawing and
    were moved onto it, the two outlines differ a lot (unless the outline match goes
    unused). The command line prints them; the app shows them after Map Points.

    Parameters
    ----------
    project : Project
        With the bindings the transfer gave (``user_set`` says which the user placed).
    motion : Motion
        Tracked.
    transfer : MotionTransfer
        :func:`transfer_motion`'s result for ``motion``.
    """
    notes = []
    ref = int(project.reference_frame)
    if transfer.video_outline.fallback:
        notes.append(Note(f"motion {motion.id}: {transfer.video_outline.message}", motion.id,
                          frame=ref))
    folded = fold_item(motion, ref)
    if folded:
        notes.append(folded)
    if transfer.moved_onto_drawing:
        labels = ", ".join(named(motion.point(pid)) for pid in transfer.moved_onto_drawing)
        notes.append(Note(
            f"motion {motion.id}: control point(s) {labels} landed off the drawing and "
            "were moved onto its nearest part; check them", motion.id,
            tuple(transfer.moved_onto_drawing), ref))
    # With every point placed by hand and their own similarity (3 or more points,
    # motion_targets) the outline match is not used: nothing to warn about.
    by_hand = placed_by_hand(project, motion.id, transfer.point_ids)
    match_unused = all(by_hand) and len(by_hand) >= 3
    agreement = transfer.mapping.correspondence.agreement
    if not match_unused and agreement < 0.5:
        notes.append(Note(
            f"motion {motion.id}: the video object's outline and the drawing's outline "
            f"differ a lot (only {100 * agreement:.0f}% of the "
            "outline matches unambiguously); check where the points landed on the drawing",
            motion.id, tuple(transfer.point_ids), ref))
    if not match_unused and transfer.mapping.mirror_undecided:
        used = "mirrored" if transfer.mapping.mirrored else "direct"
        notes.append(Note(
            f"motion {motion.id}: the drawing's outline matches the video object's about as "
            f"well mirrored as it is (costs {transfer.mapping.costs['direct']:.3f} direct, "
            f"{transfer.mapping.costs['mirrored']:.3f} mirrored), so which way it faces is "
            f"a guess: the {used} match was used. If the head landed on the tail, use the "
            "other match or flip the drawing", motion.id, tuple(transfer.point_ids), ref))
    return notes


def stored_transfer(project: Project, motion: Motion, frame_rgb: np.ndarray | None = None,
                    neighbour_rgb: np.ndarray | None = None,
                    open_drawing: bool = True) -> MotionTransfer:
    """The transfer of a motion whose points are all placed, keeping the stored places.

    A saved project holds the placements (bindings) but not the outline match whose
    similarity turns video displacements into the drawing's (:func:`motion_targets`).
    The match is found again as :func:`transfer_motion` finds it (the same frames, the
    user's drawn outline if any), on a copy: the project and its bindings are left
    exactly as stored, and the result's ``sketch_points`` are those bindings.

    Parameters
    ----------
    project : Project
        Not modified.
    motion : Motion
        Tracked, every point bound.
    frame_rgb, neighbour_rgb : ndarray of uint8, shape (H, W, 3), optional
        As for :func:`transfer_motion` (read from the video when not given).
    open_drawing : bool
        As for :func:`transfer_motion`.

    Raises
    ------
    TransferError
        A point without a placement, and whatever :func:`transfer_motion` raises.
    """
    bindings = [project.binding(motion.id, p.id) for p in motion.points]
    missing = [p.label for p, b in zip(motion.points, bindings, strict=True) if b is None]
    if missing:
        raise TransferError(
            f"control point(s) {', '.join(missing)} of motion {motion.id} are not placed on "
            "the drawing yet; press Map Points"
        )
    def transfer(mirror: bool | None) -> MotionTransfer:
        work = copy.deepcopy(project)
        return transfer_motion(work, work.motion(motion.id), frame_rgb=frame_rgb,
                               video_outline=motion.outline, open_drawing=open_drawing,
                               neighbour_rgb=neighbour_rgb, mirror=mirror)

    mt = transfer(None)
    placed = np.array([[b.x, b.y] for b in bindings], dtype=np.float64).reshape(-1, 2)
    if mt.mapping.mirror_undecided:
        # The user may have taken the other match (Map Points offers both): the one whose
        # placements are the stored ones is the one in use, mirror and all.
        other = transfer(not mt.mapping.mirrored)
        if _distance(other.mapping.sketch_points, placed) < _distance(mt.mapping.sketch_points,
                                                                      placed):
            mt = other
    # The stored places are used as they are: nothing was moved or placed roughly now.
    return replace(mt, sketch_points=placed, moved_onto_drawing=[], sketch_note="")


def _distance(a: np.ndarray, b: np.ndarray) -> float:
    """Mean distance between matching rows of two (P, 2) point sets."""
    return float(np.mean(np.hypot(*(np.asarray(a) - np.asarray(b)).T)))


def placed_by_hand(project: Project, motion_id: int, point_ids: list[int]) -> list[bool]:
    """For each point, whether the user placed it on the drawing (a ``user_set`` binding)."""
    return [(b := project.binding(motion_id, pid)) is not None and b.user_set
            for pid in point_ids]


def drawing_outline(project: Project, motion_id: int) -> np.ndarray:
    """The traced outline (m, 2) of the strokes motion ``motion_id`` drives.

    Raises
    ------
    TransferError
        No driven strokes; :class:`OpenDrawingError` when they enclose no region.
    """
    strokes = driven_strokes(project, motion_id)
    if not strokes:
        raise TransferError(
            f"no strokes of the drawing are driven by motion {motion_id}: nothing to "
            "place its control points on"
        )
    return sketch_contour(
        [s.points for s in strokes], [s.width for s in strokes],
        (project.sketch.width, project.sketch.height), [s.closed for s in strokes],
    )


def motion_targets(project: Project, transfer: MotionTransfer) -> np.ndarray:
    """Per-frame sketch targets (T', P, 2) of one motion with its adjustment."""
    motion = project.motion(transfer.motion_id)
    adj = project.adjustment(motion.id)
    # Displacements follow the outline similarity; with hand-placed points the points
    # themselves are the better evidence of how the drawing relates to the video.
    linear = transfer.mapping.similarity.linear
    tracks = motion_tracks(motion)
    by_hand = placed_by_hand(project, motion.id, transfer.point_ids)
    if any(by_hand) and len(by_hand) >= 3:
        ref = tracks[project.reference_frame]
        if np.ptp(ref, axis=0).max() > 0:
            linear = fit_similarity(ref, transfer.sketch_points).linear
    return retarget(
        tracks, int(project.reference_frame), transfer.sketch_points, linear,
        scale=adj.scale, rotation=adj.rotation, offset=tuple(adj.offset), start=adj.start,
        end=adj.end, speed=adj.speed, loop=adj.loop, loop_blend=adj.loop_blend,
        smoothing=adj.smoothing,
    )


def _common_length(parts: list[np.ndarray], loops: list[bool]) -> list[np.ndarray]:
    n = max(len(p) for p in parts)
    out = []
    for p, loop in zip(parts, loops, strict=True):
        idx = np.arange(n) % len(p) if loop else np.minimum(np.arange(n), len(p) - 1)
        out.append(p[idx])
    return out


def project_targets(project: Project, transfers: list[MotionTransfer]) -> np.ndarray:
    """All motions' per-frame sketch targets side by side, (T, H, 2), brought to one
    length (a shorter motion holds its last frame, or repeats when it loops)."""
    parts = [motion_targets(project, t) for t in transfers]
    loops = [project.adjustment(t.motion_id).loop for t in transfers]
    return np.concatenate(_common_length(parts, loops), axis=1)


def project_joints(project: Project) -> str | np.ndarray | None:
    """The joints argument of the rig: "auto", the user's joints (J, 2), or None."""
    if project.auto_joints and not project.joints:
        return "auto"
    if project.joints:
        return np.array([[j.x, j.y] for j in project.joints], dtype=np.float64)
    return None


def deform_project(
    project: Project,
    transfers: list[MotionTransfer],
    progress: Progress = None,
    cancel: Cancel = None,
) -> AnimationGeometry:
    """Deform the drawing by every motion's targets, the pins and the joints."""
    from livesketch.deform.animate import deform_animation

    sketch = project.sketch
    if not sketch.strokes:
        raise TransferError("the drawing has no strokes to animate")
    targets = project_targets(project, transfers)
    rest = np.vstack([t.sketch_points for t in transfers])
    names = [f"{project.motion(t.motion_id).point(pid).label}" for t in transfers
             for pid in t.point_ids]
    pins = np.array([[p.x, p.y] for p in project.pins], dtype=np.float64).reshape(-1, 2)
    first = project.motion(transfers[0].motion_id)
    fps = first.video.fps or 24.0
    return deform_animation(
        [s.points for s in sketch.strokes], rest, targets,
        roles=[s.role for s in sketch.strokes], rigidity=[s.rigidity for s in sketch.strokes],
        layers=[s.layer_id for s in sketch.strokes],
        layer_z={layer.id: layer.z for layer in sketch.layers},
        widths=[s.width for s in sketch.strokes], colors=[s.color for s in sketch.strokes],
        closed=[s.closed for s in sketch.strokes], continues=stroke_continues(sketch),
        pins=pins, joints=project_joints(project),
        handle_names=names, fps=fps, width=sketch.width, height=sketch.height,
        progress=progress, cancelled=cancel,
    )


def run_pipeline(
    project: Project,
    progress: Progress = None,
    cancel: Cancel = None,
    stage_progress: Callable[[str], Progress] | None = None,
    video_outlines: dict[int, np.ndarray] | None = None,
    fit: bool = True,
) -> PipelineResult:
    """Track, transfer and deform a project; see the module docstring.

    Parameters
    ----------
    project : Project
        Modified in place: tracks and automatic bindings are filled in.
    progress : callable(done, total), optional
        Overall progress (tracking counts for 60%, deformation for 35%).
    cancel : callable returning bool, optional
        Polled during tracking and deformation; raises :class:`Cancelled`.
    stage_progress : callable(stage name) -> progress callable, optional
        A separate progress callback per stage ("tracking", "transfer", "deforming").
    video_outlines : dict of motion id -> ndarray (n, 2), optional
        Outlines drawn on the reference frames, instead of GrabCut; by default each
        motion's own ``outline`` (the one the user drew in the app), if any.
    fit : bool
        Grow the canvas to hold every frame (core.animation.fit_canvas); the geometry then
        sits ``result.canvas_offset`` away from sketch coordinates.
    """
    if not project.motions:
        raise TransferError("the project has no video motion to animate the drawing with")
    weights = {"tracking": (0.0, 0.6), "transfer": (0.6, 0.05), "deforming": (0.65, 0.35)}
    result_notes: list[str] = []
    seconds: dict[str, float] = {}

    def stage(name: str, part: float = 0.0, parts: int = 1) -> Progress:
        own = stage_progress(name) if stage_progress is not None else None
        lo, span = weights[name]

        def report(done: float, total: float) -> None:
            if cancel is not None and cancel():
                raise Cancelled(f"{name} cancelled")
            frac = 0.0 if total <= 0 else min(1.0, done / total)
            if own is not None:
                own((part + frac) / parts, 1.0)
            if progress is not None:
                progress(lo + span * (part + frac) / parts, 1.0)

        return report

    # A drawing that cannot take the points is refused before the long tracking stage;
    # the outlines are kept for the transfer (traced once). An open drawing whose points
    # are all placed by hand needs none: the transfer gives it its hull.
    drawing_outlines = {}
    for motion in project.motions:
        try:
            drawing_outlines[motion.id] = drawing_outline(project, motion.id)
        except OpenDrawingError:
            if not all(placed_by_hand(project, motion.id, [p.id for p in motion.points])):
                raise

    t0 = time.perf_counter()
    n = len(project.motions)
    for k, motion in enumerate(project.motions):
        smooth = track_motion(motion, progress=stage("tracking", k, n), cancel=cancel)
        if smooth:
            result_notes.append(smooth)
    seconds["tracking"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    transfers = []
    report = stage("transfer")
    for k, motion in enumerate(project.motions):
        given = (video_outlines or {}).get(motion.id)
        if given is None and all(project.binding(motion.id, p.id) is not None
                                 for p in motion.points):
            # A saved project with every point placed: its places are what the app
            # showed and previewed, so they are exported as they are, not mapped anew.
            mt = stored_transfer(project, motion)
        else:
            mt = transfer_motion(project, motion,
                                 video_outline=motion.outline if given is None else given,
                                 sketch_outline=drawing_outlines.get(motion.id))
        result_notes.extend(transfer_notes(project, motion, mt))
        transfers.append(mt)
        report(k + 1, n)
    seconds["transfer"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    geometry = deform_project(project, transfers, progress=stage("deforming"), cancel=cancel)
    seconds["deforming"] = time.perf_counter() - t0
    offset = np.zeros(2)
    drawn = geometry
    if fit:
        geometry, offset = fit_canvas(geometry)
    # The offset stays zero when the drawing leaves only on the right or the bottom.
    if geometry is not drawn:
        result_notes.append(canvas_note(drawn, geometry))
    if progress is not None:
        progress(1.0, 1.0)
    return PipelineResult(geometry, transfers, result_notes, seconds, offset)


def animation_from_project(
    project: Project | str | os.PathLike[str],
    progress: Progress = None,
    cancel: Cancel = None,
) -> AnimationGeometry:
    """The animation of a project (a :class:`Project` or the path of a ``.livesketch``).

    Tracks missing tracks, places unplaced points, deforms every frame, and grows the
    canvas when the drawing moves out of it (core.animation.fit_canvas). A Project passed in is
    updated in place (tracks, automatic bindings).

    The pipeline's notes (a GrabCut fallback, points moved onto the drawing, folds, an
    enlarged canvas) are printed to stderr (:func:`print_notes`): its callers have no
    window (the headless ``livesketch --example``, ``livesketch export``), and stdout
    stays for the path they print.
    """
    if not isinstance(project, Project):
        from livesketch.core.project_file import load_project

        project = load_project(Path(project))
    result = run_pipeline(project, progress=progress, cancel=cancel)
    print_notes(result.notes, len(project.motions))
    return result.geometry


def canvas_note(drawn: AnimationGeometry, fitted: AnimationGeometry) -> str:
    """The note for a canvas that :func:`fit_canvas` grew (sizes to 4 digits: a growth of
    less than a unit read "enlarged to 72 x 72" on a 72 x 72 drawing)."""
    return (f"the drawing moves beyond its canvas; the canvas was enlarged from "
            f"{drawn.width:.4g} x {drawn.height:.4g} to {fitted.width:.4g} x "
            f"{fitted.height:.4g} to keep it in view")


#: How the pipeline's notes begin: which of the project's videos they are about.
_MOTION_PREFIX = re.compile(r"motion \d+: ")


def one_video_note(note: str, n_motions: int | None) -> str:
    """``note`` without its ``"motion <id>: "`` where the project has one video (there is
    nothing to tell apart, and the id means nothing to a user); as it is otherwise."""
    prefix = _MOTION_PREFIX.match(note) if n_motions == 1 else None
    return note[prefix.end():] if prefix else note


def print_notes(notes: list[str], n_motions: int | None = None) -> None:
    """Print each of the pipeline's notes to stderr as ``note: ...`` (without the motion
    it is about when ``n_motions`` is 1: :func:`one_video_note`)."""
    for note in notes:
        print(f"note: {one_video_note(note, n_motions)}", file=sys.stderr)
