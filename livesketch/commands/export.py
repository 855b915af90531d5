"""``livesketch export INPUT OUT``: write an animation as SVG, Lottie, GIF, MP4, PNGs or npz."""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from livesketch.commands.export_options import (
    add_export_arguments,
    check_export_options,
    options_from_args,
)
from livesketch.commands.overwrite import add_overwrite_argument, check_outputs
from livesketch.core.errors import ExportError, LiveSketchError

NAME = "export"
HELP = "write an animation to .svg, .json (Lottie), .gif, .mp4, .npz or PNG frames"
DESCRIPTION = (
    "Export an animation. INPUT is a geometry file (.npz, as written by 'livesketch deform') "
    "or a project (.livesketch). The format follows OUT's ending: .svg (animated SVG), "
    ".json (Lottie), .gif, .mp4 (H.264), .npz (geometry), or PNG frames: OUT ending in '/' "
    "or an existing folder (frame_0000.png, ...), a pattern such as 'walk_%04d.png', or a "
    "single 'still.png' when one frame is exported. Nothing is left behind on error or "
    "Ctrl-C. An existing OUT is replaced only with --overwrite or when you answer yes "
    "(on a terminal); INPUT and the project's video are never replaced."
)
ORDER = 50


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("input", metavar="INPUT", help="geometry (.npz) or project (.livesketch)")
    parser.add_argument("output", metavar="OUT", help="output file; its ending picks the format")
    add_export_arguments(parser)
    add_overwrite_argument(parser)
    parser.add_argument("--quiet", action="store_true", help="no progress bar")


def _read_project(path: str | os.PathLike[str]):
    """The project at ``path``, or None for another input or one that cannot be read
    (its own error comes when :func:`load_animation_input` loads it)."""
    if Path(path).suffix.lower() != ".livesketch" or not Path(path).is_file():
        return None
    from livesketch.core.project_file import load_project

    try:
        return load_project(path)
    except LiveSketchError:
        return None


def project_videos(project) -> list[str]:
    """The videos a project reads (absolute paths); [] for None (a geometry file)."""
    if project is None:
        return []
    return [m.video.path for m in project.motions if m.video is not None and m.video.path]


def written_summary(geometry, out: str, options) -> str:
    """``(K frames, D s at F fps)`` as written: a GIF above 50 fps drops frames."""
    from livesketch.io.writers import plan_frames

    plan = plan_frames(geometry, options)
    n, fps = len(plan.indices), plan.playback_fps
    note = ""
    if out.lower().endswith(".gif"):
        from livesketch.io.writers.gif import MAX_FPS, gif_schedule

        shown = len(gif_schedule(n, fps)[0])
        if shown < n:
            note = (f"; {n - shown} of {n} frames dropped: a GIF plays at most "
                    f"{MAX_FPS:g} fps")
            n, fps = shown, round(shown / plan.duration, 2)
    return f"{n} frames, {plan.duration:.2f} s at {fps:g} fps{note}"


def load_animation_input(path: str | os.PathLike[str], project=None):
    """Read the AnimationGeometry to export from a geometry file or a project.

    Parameters
    ----------
    path : path-like
        ``.npz`` geometry, or ``.livesketch`` project (needs :mod:`livesketch.pipeline`).
    project : Project, optional
        The project at ``path`` already read (it is then not read again).

    Returns
    -------
    AnimationGeometry

    Raises
    ------
    ExportError
        Missing file, an input kind this command cannot read, or a missing module.
    """
    p = Path(path)
    if not p.exists():
        raise ExportError(f"cannot export {p}: the file does not exist")
    ending = p.suffix.lower()
    if ending == ".npz":
        from livesketch.core.animation import fit_canvas
        from livesketch.io.geometry_npz import load_npz

        # a geometry file carries no canvas: make one that holds every frame
        return fit_canvas(load_npz(p))[0]
    if ending == ".livesketch":
        from livesketch.pipeline import animation_from_project

        return animation_from_project(p if project is None else project)
    raise ExportError(
        f"cannot export {p}: INPUT must be a geometry file (.npz) or a project (.livesketch)"
    )


def run(args: argparse.Namespace) -> int:
    from livesketch.commands.app import export_options
    from livesketch.commands.interrupt import interrupt_between_frames
    from livesketch.commands.progress import ProgressBar
    from livesketch.io.writers import write_animation

    project = _read_project(args.input)  # read once: options, inputs and the animation
    # a project's saved choices (size, fps, background ...) unless given here
    saved = None if project is None else export_options(project.export)
    options = options_from_args(args, saved=saved)
    check_export_options(args.output, options)
    if not Path(args.input).exists():
        raise ExportError(f"cannot export {args.input}: the file does not exist")
    check_outputs([args.output], [args.input, *project_videos(project)],
                  overwrite=args.overwrite)
    geometry = load_animation_input(args.input, project)
    if project is not None:
        from livesketch.pipeline import lost_notes, print_notes

        # Where the tracks only estimate a point's place, the animation may be off: the
        # app is where it is fixed.
        print_notes(lost_notes(project, f"open {args.input} in the app and drag it where "
                                        "it is"), len(project.motions))
    progress = None if args.quiet else ProgressBar("exporting")
    with interrupt_between_frames() as stop:
        written = write_animation(geometry, args.output, options=options, progress=progress,
                                  cancel=stop, replace_frames=True)
    print(f"wrote {written} ({written_summary(geometry, args.output, options)})")
    return 0
