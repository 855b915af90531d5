"""The export options every command that writes an animation takes (export, animate, deform)."""

from __future__ import annotations

import argparse


def _frame_range(text: str) -> tuple[int | None, int | None]:
    """Parse ``A:B``, ``A:`` or ``:B`` (0-based, end excluded, like a Python slice)."""
    if ":" not in text:
        raise argparse.ArgumentTypeError(f"{text!r}: write a frame range as START:STOP, e.g. 0:48")
    a, b = text.split(":", 1)
    try:
        return (int(a) if a.strip() else None, int(b) if b.strip() else None)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{text!r}: START and STOP must be whole frame numbers, e.g. 0:48"
        ) from None


def add_export_arguments(parser: argparse.ArgumentParser) -> None:
    """Output size, fps, frame range, speed, background, loop count and SVG precision."""
    group = parser.add_argument_group("export options")
    size = group.add_mutually_exclusive_group()
    size.add_argument("--scale", type=float, help="output pixels per sketch unit (default 1)")
    size.add_argument("--width", type=int, help="output width in pixels (height follows)")
    group.add_argument("--fps", type=float,
                       help="output frame rate; frames are picked so the animation lasts "
                            "its duration over --speed (default: the animation's rate "
                            "times --speed, every frame kept)")
    group.add_argument("--frames", type=_frame_range, metavar="START:STOP",
                       help="export only frames START..STOP-1 (0-based)")
    group.add_argument("--speed", type=float, default=1.0,
                       help="playback speed factor (2 = twice as fast; default 1)")
    # None = not given: a project's saved choices, else the defaults named in the help
    group.add_argument("--background", default=None,
                       help="'#rrggbb', '#rrggbbaa', a colour name, or 'transparent' "
                            "(default white)")
    group.add_argument("--loop", type=int, default=None,
                       help="times the animation plays; 0 = forever (default)")
    group.add_argument("--precision", type=float, default=None,
                       help="SVG / Lottie coordinate rounding in sketch units (default 0.1)")


def options_from_args(args: argparse.Namespace, saved=None):
    """The :class:`~livesketch.io.writers.ExportOptions` the parsed arguments ask for.

    Parameters
    ----------
    args : argparse.Namespace
        From a parser given :func:`add_export_arguments`.
    saved : ExportOptions, optional
        The choices a project was saved with: they fill in what the command line leaves
        out (a size given either way replaces both scale and width).
    """
    from livesketch.io.writers import ExportOptions

    base = ExportOptions() if saved is None else saved
    start, stop = args.frames if args.frames else (None, None)
    sized = args.scale is not None or args.width is not None
    return ExportOptions(
        scale=args.scale if sized else base.scale, width=args.width if sized else base.width,
        fps=args.fps if args.fps is not None else base.fps, start=start, stop=stop,
        speed=args.speed,
        background=args.background if args.background is not None else base.background,
        loop=args.loop if args.loop is not None else base.loop,
        precision=args.precision if args.precision is not None else base.precision,
    )


def check_export_options(out: str, options, n_frames: int | None = None,
                         canvas: tuple[float, float] | None = None) -> None:
    """Refuse, before any work, export options the writer for ``out`` would refuse.

    Parameters
    ----------
    out : str
        The output; its ending picks the writer (an unknown ending is refused).
    options : ExportOptions
    n_frames : int, optional
        Frames the animation will have (a video's frame count), to check ``--frames``.
    canvas : (width, height), optional
        The drawing's canvas in sketch units. The export's canvas is at least this big
        (it only grows to hold the motion), so a scale or width that makes it larger
        than :data:`~livesketch.io.writers.options.MAX_OUTPUT_PX` is refused now.

    Raises
    ------
    ExportError
        The first option that does not fit, in the writer's own words.
    """
    from livesketch.core.errors import ExportError
    from livesketch.io.writers import writer_for
    from livesketch.io.writers.options import (
        check_format_options,
        frame_range,
        validate_options,
    )

    writer_for(out)
    validate_options(options)
    check_format_options(out, options)
    if canvas is not None and canvas[0] > 0 and canvas[1] > 0:
        from livesketch.io.writers.options import MAX_OUTPUT_PX

        w, h = float(canvas[0]), float(canvas[1])
        scale = options.width / w if options.width is not None else (options.scale or 1.0)
        if max(w, h) * scale > MAX_OUTPUT_PX:
            raise ExportError(
                f"the output would be at least {w * scale:.0f} x {h * scale:.0f} pixels, too "
                f"large: at most {MAX_OUTPUT_PX} pixels a side (choose a smaller width or "
                f"scale)"
            )
    if n_frames is not None:
        frame_range(options, n_frames)
