"""The ``livesketch`` command.

``livesketch [PROJECT]`` and ``livesketch --example`` are the main job (the app, or the
headless render where there is no display); ``livesketch SUBCOMMAND ...`` runs one stage
of the pipeline. Subcommands live one per module in :mod:`livesketch.commands`; each
module defines ``NAME``, ``HELP``, ``add_arguments(parser)`` and ``run(args) -> int`` and
must import without Qt, so the batch commands run where Qt cannot load.
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys
from types import ModuleType

from livesketch import __version__
from livesketch.core.errors import Cancelled, LiveSketchError


class _ParagraphFormatter(argparse.HelpFormatter):
    """Wraps each paragraph of a description, but keeps indented examples as written."""

    def _fill_text(self, text: str, width: int, indent: str) -> str:
        paragraphs = text.split("\n\n")
        out = []
        for para in paragraphs:
            if para.startswith((" ", "\t")) or "\n  " in para:
                out.append(para)  # an example: keep its layout
            else:
                out.append(super()._fill_text(para, width, indent))
        return "\n\n".join(out)


def _command_modules() -> dict[str, ModuleType]:
    import livesketch.commands as pkg

    found: dict[str, ModuleType] = {}
    for info in pkgutil.iter_modules(pkg.__path__):
        module = importlib.import_module(f"livesketch.commands.{info.name}")
        name = getattr(module, "NAME", None)
        if name and hasattr(module, "run"):
            found[name] = module
    return dict(sorted(found.items(), key=lambda kv: getattr(kv[1], "ORDER", 100)))


def build_parser(commands: dict[str, ModuleType]) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="livesketch",
        description=(
            "Bring a static drawing to life with the motion of a video. With no subcommand "
            "it opens the app (or, with no display, renders the project's animation to a "
            "file). Run 'livesketch SUBCOMMAND --help' for one stage of the pipeline."
        ),
    )
    parser.add_argument("--version", action="version", version=f"livesketch {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="SUBCOMMAND")
    for name, module in commands.items():
        description = getattr(module, "DESCRIPTION", module.HELP)
        p = sub.add_parser(name, help=module.HELP, description=description,
                           formatter_class=_ParagraphFormatter)
        module.add_arguments(p)
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    commands = _command_modules()
    if not argv or (argv[0] not in commands and argv[0] not in ("-h", "--help", "--version")):
        # No subcommand: the main job (``livesketch [PROJECT] [--example] ...``).
        argv = ["app", *argv]
    parser = build_parser(commands)
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 0
    try:
        return int(commands[args.command].run(args) or 0)
    except Cancelled as exc:
        print(f"livesketch: cancelled: {exc}", file=sys.stderr)
        return 130
    except KeyboardInterrupt:
        print("\nlivesketch: interrupted; nothing was written.", file=sys.stderr)
        return 130
    except SystemError as exc:
        # Ctrl-C inside a call into Qt or another C extension surfaces as a SystemError
        # whose context is the KeyboardInterrupt: an interrupt all the same
        if isinstance(exc.__context__ or exc.__cause__, KeyboardInterrupt):
            print("\nlivesketch: interrupted; nothing was written.", file=sys.stderr)
            return 130
        raise
    except LiveSketchError as exc:
        print(f"livesketch: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
