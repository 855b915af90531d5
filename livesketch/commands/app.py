"""The main job: ``livesketch [PROJECT]`` and ``livesketch --example``.

With a display it opens the app. Without one (a server, CI, ``--headless``) it renders
the project's animation to a file and prints the path, so the same command shows a new
user what Live Sketch does wherever they run it.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from livesketch.core.errors import LiveSketchError

NAME = "app"
HELP = "open the app (the default when no subcommand is given)"
DESCRIPTION = (
    "Open Live Sketch with PROJECT, or with the bundled example (--example). Where there "
    "is no display, or with --headless, render the animation to a file instead and print "
    "its path."
)
ORDER = 0


def add_arguments(parser) -> None:
    parser.add_argument("project", nargs="?", help="a .livesketch project to open")
    parser.add_argument("--example", action="store_true",
                        help="open the bundled example (a swimming fish and its sketch)")
    parser.add_argument("--headless", action="store_true",
                        help="do not open a window: render the animation to a file")
    parser.add_argument("--out", default=None,
                        help="where the headless render goes (default: livesketch-example.gif "
                             "in the current folder, or PROJECT beside the project)")
    parser.add_argument("--overwrite", action="store_true",
                        help="replace the headless render's file if it exists (the example's "
                             "default livesketch-example.gif is always replaced)")


def has_display() -> bool:
    """True where a Qt window can be shown."""
    if os.environ.get("QT_QPA_PLATFORM", "") in ("offscreen", "minimal"):
        return False
    if sys.platform.startswith("linux"):
        if os.environ.get("WAYLAND_DISPLAY"):
            return True
        display = os.environ.get("DISPLAY", "")
        # Qt aborts the process when the X server named is not there (a stale DISPLAY
        # in a terminal, an Xvfb that ended): then render headless instead.
        return bool(display) and x_server_answers(display)
    return True


def x_server_answers(display: str, timeout: float = 0.5) -> bool:
    """Whether an X server accepts a connection at ``display`` (``:0``, ``host:10.0``).

    A local display is its socket ``/tmp/.X11-unix/X<n>`` (or the abstract socket of
    that name, which X servers on Linux also open); ``host:<n>`` is TCP port 6000 + n
    (ssh's X forwarding). A name of another form is left for Qt to judge (True).
    """
    import re
    import socket

    m = re.fullmatch(r"(?:unix/)?(?P<host>[^:/]*):(?P<num>\d+)(?:\.\d+)?", display)
    if m is None:
        return True
    host, num = m["host"], int(m["num"])
    if host in ("", "unix"):
        for address in (f"/tmp/.X11-unix/X{num}", f"\0/tmp/.X11-unix/X{num}"):
            with socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) as sock:
                sock.settimeout(timeout)
                try:
                    sock.connect(address)
                    return True
                except OSError:
                    continue
        return False
    try:
        with socket.create_connection((host, 6000 + num), timeout=timeout):
            return True
    except OSError:
        return False


def _default_out(args) -> Path:
    if args.out:
        return Path(args.out)
    if args.project:
        return Path(args.project).with_suffix(".gif")
    return Path.cwd() / "livesketch-example.gif"


def export_options(settings):
    """ExportOptions from a project's saved export settings (0 means "as drawn")."""
    from livesketch.io.writers import ExportOptions

    return ExportOptions(
        width=settings.width or None,
        scale=settings.scale if not settings.width and settings.scale != 1.0 else None,
        fps=settings.fps or None, background=settings.background or "#ffffff",
        loop=settings.loop_count, precision=settings.svg_precision,
    )


def run_headless(args) -> int:
    """Render the example (or the project) to a file and print its path."""
    from livesketch.commands.export import project_videos
    from livesketch.commands.overwrite import check_outputs
    from livesketch.commands.progress import ProgressBar
    from livesketch.io.writers import write_animation
    from livesketch.pipeline import animation_from_project
    from livesketch.project_builder import example_project

    out = _default_out(args)
    # The example's default file is the program's own: replaced each run, so the README's
    # first command can be run again. A file the user named follows the usual rule.
    own_file = not args.out and not args.project
    if args.project:
        from livesketch.core.project_file import load_project

        project = load_project(args.project)
        inputs = [args.project, *project_videos(project)]
    else:
        project, inputs = None, []
    check_outputs([out], inputs, overwrite=args.overwrite or own_file)
    if project is not None:
        print(f"Rendering {args.project} ...", file=sys.stderr)
    else:
        project = example_project()
        print("Rendering the bundled example (a swimming fish) ...", file=sys.stderr)
    geometry = animation_from_project(project, progress=ProgressBar("animating"))
    from livesketch.commands.interrupt import interrupt_between_frames

    with interrupt_between_frames() as stop:
        written = write_animation(geometry, out, options=export_options(project.export),
                                  progress=ProgressBar("writing"), cancel=stop,
                                  replace_frames=True)
    print(Path(written if written is not None else out).resolve())
    return 0


def run(args) -> int:
    if args.project and args.example:
        raise LiveSketchError("give either a project or --example, not both")
    if args.project and not Path(args.project).exists():
        raise LiveSketchError(f"there is no project file at {args.project}")
    if not args.example and not args.project and not has_display():
        args.example = True
    if args.headless or not has_display():
        return run_headless(args)
    from livesketch.ui.app import run_app

    return run_app(args.project, example=args.example)
