"""``livesketch animate``: the whole job, video + drawing + clicked points -> animation."""

from __future__ import annotations

import argparse
import contextlib
import os
import signal
import sys
import threading
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from livesketch.commands.export_options import (
    add_export_arguments,
    check_export_options,
    options_from_args,
)
from livesketch.commands.outputs import check_writable, keep_result
from livesketch.commands.overwrite import add_overwrite_argument, check_outputs
from livesketch.core.atomic import remove_stale_parts, temp_beside
from livesketch.core.errors import ExportError, PointsError, ProjectError, TransferError

NAME = "animate"
HELP = "track the points, carry them onto the drawing, deform it and write the animation"
ORDER = 40
DESCRIPTION = """\
Run the whole pipeline: track the control points of POINTS.json through VIDEO (unless
--motion gives the tracks already), find the moving object's outline on the first frame
(GrabCut from the points, or --outline), match it to the drawing's outline, place the
points on the drawing, retarget their motion and deform the drawing on every frame.
OUT ending in .gif, .svg, .mp4 or .json (Lottie) gets that animation, a folder OUT/ or
a pattern such as frame_%04d.png gets PNG frames, and .npz the raw geometry. --project
also saves the project it built, which the app opens (tracks and point placements
included). The animation and the project are written together: an error or Ctrl-C
before both are complete leaves both as they were; if one of them then cannot be put
in place, the error says which one was written. An existing OUT or project is replaced
only with --overwrite or when you answer yes (on a terminal); an input never is.

--outline OUTLINE.json replaces the automatic object outline: {"outline": [[x, y], ...]}
in video pixels on the first frame (or a bare list of [x, y]).
"""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--video", required=True, metavar="VIDEO", help="the video")
    parser.add_argument("--sketch", required=True, metavar="SKETCH.svg",
                        help="the drawing (.svg or Quick, Draw! .ndjson)")
    parser.add_argument("--points", required=True, metavar="POINTS.json",
                        help="the control points clicked on the video")
    parser.add_argument("--motion", metavar="MOTION.json",
                        help="tracks from 'livesketch track' (skips tracking)")
    parser.add_argument("--outline", metavar="OUTLINE.json",
                        help="the object's outline on the first frame, instead of GrabCut")
    parser.add_argument("--out", required=True, metavar="OUT", help="output animation file")
    parser.add_argument("--project", metavar="OUT.livesketch",
                        help="also save the project it built")
    add_export_arguments(parser)
    add_overwrite_argument(parser, "replace OUT and the project if they exist (an input "
                                   "is never replaced)")


def _check_out(out: str, options) -> None:
    # for OUT/ its parent: the PNG writer makes OUT/ itself
    check_writable(out.rstrip("/\\") if out.endswith(("/", "\\")) else out, ExportError)
    check_export_options(out, options)  # an unknown ending or a bad option: before any work


#: An outline is a few thousand [x, y] at most (docs/formats.md).
MAX_OUTLINE_BYTES = 16 * 2**20


def read_outline(path: str) -> np.ndarray:
    """Read OUTLINE.json: ``{"outline": [[x, y], ...]}`` or a bare list, shape (n, 2)."""
    from livesketch.core.json_input import read_json_file

    doc = read_json_file(path, PointsError, f"outline file {path}", MAX_OUTLINE_BYTES)
    pts = doc.get("outline") if isinstance(doc, dict) else doc
    try:
        arr = np.asarray(pts, dtype=np.float64)
    except (TypeError, ValueError):
        arr = np.zeros((0,))
    if arr.ndim != 2 or arr.shape[1] != 2 or len(arr) < 3 or not np.all(np.isfinite(arr)):
        raise PointsError(f"outline file {path}: expected a list of at least 3 [x, y] points")
    return arr


def apply_motion_file(project, motion_path: str) -> None:
    """Give the project's points the tracks of MOTION.json, after checking it fits.

    Raises
    ------
    TransferError
        The motion was tracked on a video of another size or length, or lacks a point.
    """
    from livesketch.core.model import Track
    from livesketch.io.motion_file import read_motion

    motion_file = read_motion(motion_path)
    ref = project.motions[0].video
    v = motion_file.video
    if (int(v["width"]), int(v["height"])) != (ref.width, ref.height):
        raise TransferError(
            f"the motion file {motion_path} was tracked on a {int(v['width'])} x "
            f"{int(v['height'])} video, but {Path(ref.path).name} is {ref.width} x "
            f"{ref.height}: it belongs to another video"
        )
    if int(v["frames"]) != ref.frames:
        raise TransferError(
            f"the motion file {motion_path} has {int(v['frames'])} frames, but "
            f"{Path(ref.path).name} has {ref.frames}: it belongs to another video"
        )
    by_id = {t.id: t for t in motion_file.points}
    motion = project.motions[0]  # --points is required: its points are here already
    for p in motion.points:
        if p.id not in by_id:
            raise TransferError(
                f"control point {p.id} of the points file has no track in {motion_path}"
            )
    extra = sorted(set(by_id) - {p.id for p in motion.points})
    if extra:
        raise TransferError(
            f"the motion file {motion_path} tracks point{'s' if len(extra) > 1 else ''} "
            f"{', '.join(map(str, extra))}, which the points file does not have: it belongs "
            f"to other clicks"
        )
    for p in motion.points:
        _check_keyframes(p, by_id[p.id], motion_path)
    for p in motion.points:
        t = by_id[p.id]
        p.track = Track(t.positions, t.visible, t.cost)
    recorded = Path(str(v.get("path", "")).replace("\\", "/")).name
    if recorded and recorded != Path(ref.path).name:
        print(f"note: the motion file {motion_path} was tracked on {recorded}, not on "
              f"{Path(ref.path).name}; the videos have the same size and length, so its "
              f"tracks are used", file=sys.stderr)


#: How far (video pixels) a keyframe may differ between the points and the motion file:
#: the motion file rounds positions to 1e-4, a re-click lands pixels away.
KEYFRAME_TOLERANCE_PX = 0.5


def _check_keyframes(point, track, motion_path: str) -> None:
    """Refuse a track made from other clicks: same keyframe frames, within 0.5 px.

    A motion file without recorded keyframes is checked on its track instead, which
    passes through every keyframe (they are hard constraints).
    """
    mine = {int(f): (float(k.x), float(k.y)) for f, k in point.keyframes.items()}
    theirs = {int(f): (float(x), float(y)) for f, (x, y) in track.keyframes.items()}
    if not theirs:
        n = len(track.positions)
        theirs = {f: tuple(track.positions[f]) for f in mine if 0 <= f < n}
    if set(mine) != set(theirs):
        raise TransferError(
            f"control point {point.id} has keyframes on frames {sorted(mine)} in the points "
            f"file but on {sorted(theirs)} in the motion file {motion_path}: the tracks "
            f"were made from other clicks; track these points again"
        )
    for f in sorted(mine):
        gap = float(np.hypot(mine[f][0] - theirs[f][0], mine[f][1] - theirs[f][1]))
        if gap > KEYFRAME_TOLERANCE_PX:
            raise TransferError(
                f"control point {point.id} is at ({mine[f][0]:g}, {mine[f][1]:g}) on frame "
                f"{f} in the points file but at ({theirs[f][0]:g}, {theirs[f][1]:g}) in the "
                f"motion file {motion_path} ({gap:.1f} px apart): the tracks were made from "
                f"other clicks; track these points again"
            )


def export_settings(out: str, options):
    """The project's :class:`~livesketch.core.model.ExportSettings` for this run's options,
    so a later ``export`` of the project, the headless render and the app's Export dialog
    use them too (0 means "as drawn" / "the video's")."""
    from livesketch.core.model import ExportSettings

    return ExportSettings(
        path=str(out), scale=float(options.scale) if options.scale else 1.0,
        width=int(options.width or 0), fps=float(options.fps or 0.0),
        background=options.background, loop_count=int(options.loop),
        svg_precision=float(options.precision),
    )


def run(args: argparse.Namespace) -> int:
    from livesketch.commands.interrupt import interrupt_between_frames
    from livesketch.commands.progress import ProgressBar
    from livesketch.commands.track import KEYFRAME, RETRACK, points_file_label
    from livesketch.io.writers import write_animation
    from livesketch.pipeline import lost_notes, print_notes, run_pipeline
    from livesketch.project_builder import project_from_files

    options = options_from_args(args)
    _check_out(args.out, options)
    if args.project:
        if not args.project.endswith(".livesketch"):
            raise ExportError(f"the project file {args.project} must end in .livesketch")
        check_writable(args.project, ExportError)
    check_outputs([args.out, args.project],
                  [args.video, args.sketch, args.points, args.motion, args.outline],
                  overwrite=args.overwrite)
    outline = read_outline(args.outline) if args.outline else None
    project = project_from_files(args.video, args.sketch, args.points)
    # the animation has one frame per video frame: a frame range is checked before tracking
    check_export_options(args.out, options, n_frames=project.motions[0].video.frames or None,
                         canvas=(project.sketch.width, project.sketch.height))
    project.export = export_settings(args.out, options)
    if outline is not None:
        v = project.motions[0].video
        outside = ~((outline >= 0).all(axis=1) & (outline[:, 0] <= v.width)
                    & (outline[:, 1] <= v.height))
        if outside.any():
            x, y = outline[int(np.argmax(outside))]
            raise PointsError(
                f"outline file {args.outline}: the point ({x:g}, {y:g}) lies outside the "
                f"{v.width} x {v.height} video; give the outline in the video's pixels"
            )
        project.motions[0].outline = outline  # kept in the project it writes
    if args.motion:
        apply_motion_file(project, args.motion)
    bars: dict[str, ProgressBar] = {}

    def stage_bar(name: str) -> ProgressBar:
        return bars.setdefault(name, ProgressBar(name))

    result = run_pipeline(project, stage_progress=stage_bar)
    # Where points were not found, as `livesketch track` says it: the animation follows
    # their estimated places there, and a keyframe in the points file is the fix (with
    # --motion the tracks must then be made again: the motion file is checked against
    # the points file's keyframes).
    advice = KEYFRAME + (RETRACK.format(motion=args.motion) if args.motion else "")
    print_notes(result.notes + lost_notes(project, advice, points_file_label),
                len(project.motions))
    try:
        with interrupt_between_frames() as stop:
            written = write_outputs(
                lambda path: write_animation(result.geometry, path, options=options,
                                             progress=ProgressBar("writing"), cancel=stop,
                                             replace_frames=True),
                args.out, project, args.project,
            )
    except (ExportError, ProjectError) as exc:
        raise ExportError(f"{exc}; {_rescue(result.geometry, project, args)}") from None
    if args.project:
        print(Path(args.project).resolve())
    print(Path(written).resolve())
    return 0


def _rescue(geometry, project, args) -> str:
    """Keep a result whose write failed: the project (tracks and placements: the slow
    part) and the animation's geometry, in the rescue folder; says where, in words."""
    from livesketch.core.project_file import save_project
    from livesketch.io.geometry_npz import save_npz

    name = Path(args.project).name if args.project else Path(args.out).stem + ".livesketch"
    kept_project = keep_result(lambda p: save_project(project, p), name)
    kept_geometry = keep_result(lambda p: save_npz(geometry, p), Path(args.out).stem + ".npz")
    if kept_project is None and kept_geometry is None:
        return "the result could not be kept anywhere either"
    parts = []
    if kept_project is not None:
        parts.append(f"the project was kept in {kept_project} (the app opens it)")
    if kept_geometry is not None:
        parts.append(f"the animation in {kept_geometry} (write it again with "
                     f"'livesketch export {kept_geometry} {args.out}')")
    return "; ".join(parts)


def write_outputs(write, out: str, project, project_path: str | None) -> Path:
    """Write the animation (``write(path)``) and the project: both, or neither.

    Each goes first to a hidden name beside its destination; the two are renamed into
    place only when both are complete, with Ctrl-C held off during the renames. An error
    or Ctrl-C before then removes both hidden files, so files already at ``out`` and
    ``project_path`` are untouched and nothing new appears. PNG frames (many files) are
    moved into place by their own writer, all or nothing, with the project renamed just
    after.

    Parameters
    ----------
    write : callable(path) -> path or None
        Writes the animation to the path it is given, in the format ``out``'s ending names.
    out : str
        The animation's destination.
    project : Project
        Saved to ``project_path`` when that is given.
    project_path : str, optional
        The project file's destination.

    Returns
    -------
    Path
        What was written for the animation (a folder for PNG frames).
    """
    from livesketch.core.project_file import save_project
    from livesketch.io.writers.png_frames import is_frames_target

    with contextlib.ExitStack() as stack:
        renames: list[tuple[Path, Path]] = []
        already: list[Path] = []  # written in place before the renames (PNG frames)
        if project_path:
            project_tmp = stack.enter_context(_hidden_beside(Path(project_path)))
            try:
                save_project(project, project_tmp)
            except ProjectError as exc:  # named by its destination, not the hidden name
                raise ProjectError(str(exc).replace(str(project_tmp), project_path)) from None
            renames.append((project_tmp, Path(project_path)))
        if is_frames_target(out):
            written = write(out)
            written = Path(out) if written is None else Path(written)
            already.append(written)
        else:
            out_tmp = stack.enter_context(_hidden_beside(Path(out)))
            write(out_tmp)
            renames.insert(0, (out_tmp, Path(out)))
            written = Path(out)
        _rename_all(renames, already)
    return written


@contextlib.contextmanager
def _hidden_beside(dest: Path) -> Iterator[Path]:
    """A hidden temporary name beside ``dest`` with its ending (writers choose the format
    by it); the file is removed on leaving unless it was renamed onto ``dest`` by then.
    Those a killed run left beside ``dest`` are removed first."""
    remove_stale_parts(dest)
    with temp_beside(dest, ".part" + dest.suffix) as tmp:
        yield tmp


def _rename_all(renames: list[tuple[Path, Path]], already: list[Path]) -> None:
    """Rename each temporary file onto its destination, Ctrl-C held off until all are.

    A Ctrl-C that arrives during the renames finds the job complete: it is not raised
    afterwards, so the program reports what it wrote.
    """
    held = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN) if held else None
    try:
        for k, (tmp, dest) in enumerate(renames):
            try:
                os.replace(tmp, dest)
            except OSError as exc:
                done = ", ".join(str(d) for d in [*already, *(d for _, d in renames[:k])])
                raise ExportError(
                    f"cannot write {dest}: {exc.strerror or exc}"
                    + (f"; {done} was written" if done else "; nothing was written")
                ) from exc
    finally:
        if held:
            signal.signal(signal.SIGINT, previous)
