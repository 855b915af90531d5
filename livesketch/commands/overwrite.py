"""Nothing is overwritten without asking: the output check every writing command makes.

Before any work a command calls :func:`check_outputs` with what it will write and what it
reads. An output that is one of the inputs is always refused (even with ``--overwrite``:
the input would be gone before it is read, or replaced by what was made from it). An
output that exists already is asked about on a terminal ("OUT exists: replace it?
[y/N]"), refused elsewhere (scripts, pipes) with a message naming ``--overwrite``, and
replaced with ``--overwrite``. The writers then replace it atomically as before.

PNG frames count as the files of their name pattern already in the folder
(``frame_0000.png, ...`` of ``OUT/``), so older frames of a longer export are asked
about too; with consent the writer removes the ones the new export does not write.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Iterable
from pathlib import Path
from typing import TextIO

from livesketch.core.errors import ExportError

OVERWRITE_HELP = "replace OUT if it exists (an input is never replaced)"


def add_overwrite_argument(parser: argparse.ArgumentParser, help: str = OVERWRITE_HELP) -> None:
    """The ``--overwrite`` flag (stored as ``args.overwrite``)."""
    parser.add_argument("--overwrite", action="store_true", help=help)


def _resolved(path: Path) -> Path:
    try:
        return path.resolve()
    except OSError:  # a loop of links: compare as written
        return path.absolute()


def same_file(a: str | os.PathLike[str], b: str | os.PathLike[str]) -> bool:
    """Whether ``a`` and ``b`` are one file (links and hard links included) or one path."""
    try:
        return os.path.samefile(a, b)
    except OSError:  # one of them does not exist yet: the paths decide
        return _resolved(Path(a)) == _resolved(Path(b))


def _inside(path: Path, folder: Path) -> bool:
    return _resolved(folder) in _resolved(path).parents


def output_files(out: str | os.PathLike[str]) -> list[Path]:
    """The files already there that writing ``out`` would replace.

    For PNG frames (``OUT/``, ``name_%04d.png``) these are the frames of the same name
    pattern, whatever their number; for any other output, ``out`` itself if it exists.
    """
    from livesketch.io.writers.frame_names import existing_outputs

    return existing_outputs(out)


def refuse_inputs(outputs: Iterable[str | os.PathLike[str]],
                  inputs: Iterable[str | os.PathLike[str] | None]) -> None:
    """Raise when an output is one of the inputs (or a frame file in an input folder).

    Raises
    ------
    ExportError
        Naming the output and the input it would replace; nothing has been written.
    """
    ins = [Path(i) for i in inputs if i]
    from livesketch.io.writers.frame_names import frame_pattern, is_frames_target

    for out in outputs:
        files = [Path(out), *output_files(out)]
        pattern = frame_pattern(out) if is_frames_target(out) else None
        for source in ins:
            clash = any(same_file(f, source) for f in files)
            if source.is_dir() and pattern is not None:
                # an image-folder video: new frames in it would become part of the input
                where = pattern.parent
                clash = clash or same_file(where, source) or _inside(where, source)
            if clash:
                raise ExportError(
                    f"cannot write {out}: it is the input {source}, which would be "
                    f"replaced; choose another output (nothing was written)"
                )


def confirm_replace(out: str | os.PathLike[str], existing: list[Path], *, overwrite: bool,
                    stdin: TextIO | None = None, stderr: TextIO | None = None) -> None:
    """Ask (terminal) or refuse (elsewhere) to replace ``existing``; pass with ``overwrite``.

    Parameters
    ----------
    out : path-like
        The output as the user wrote it (named in the question).
    existing : list of Path
        The files there already (:func:`output_files`); nothing is asked when empty.
    overwrite : bool
        ``--overwrite`` was given: replace without asking.
    stdin, stderr : text streams, optional
        Where the answer is read and the question written (default ``sys.stdin`` and
        ``sys.stderr``); asked only when ``stdin`` is a terminal.

    Raises
    ------
    ExportError
        The user did not answer yes, or there is no terminal to ask on.
    """
    if not existing or overwrite:
        return
    stdin = sys.stdin if stdin is None else stdin
    stderr = sys.stderr if stderr is None else stderr
    frames = len(existing) > 1 or Path(out) != existing[0]
    what = (f"{out} holds {len(existing)} frame file{'s' if len(existing) > 1 else ''} "
            f"({existing[0].name}{', ...' if len(existing) > 1 else ''})" if frames
            else f"{out} exists")
    interactive = stdin is not None and not getattr(stdin, "closed", False) and stdin.isatty()
    if interactive:
        stderr.write(f"{what}: replace {'them' if frames else 'it'}? [y/N] ")
        stderr.flush()
        if stdin.readline().strip().lower() in ("y", "yes"):
            return
        raise ExportError(f"{out} was kept: nothing was written")
    raise ExportError(
        f"{what}: add --overwrite to replace {'them' if frames else 'it'} (nothing was written)"
    )


def check_outputs(outputs: Iterable[str | os.PathLike[str] | None],
                  inputs: Iterable[str | os.PathLike[str] | None], *, overwrite: bool,
                  stdin: TextIO | None = None, stderr: TextIO | None = None) -> None:
    """The whole check, before any work: refuse inputs, then ask about existing outputs.

    Parameters
    ----------
    outputs : paths (None entries are skipped)
        Everything the command will write.
    inputs : paths (None entries are skipped)
        Everything the command reads.
    overwrite : bool
        ``args.overwrite``.
    stdin, stderr : optional
        See :func:`confirm_replace`.

    Raises
    ------
    ExportError
        An output is an input, or an existing output may not be replaced.

    Examples
    --------
    In a command's ``run`` (``track`` writes MOTION.json from VIDEO and POINTS.json)::

        check_outputs([args.out], [args.video, args.points], overwrite=args.overwrite)
    """
    outs = [o for o in outputs if o]
    ins = [i for i in inputs if i]
    refuse_inputs(outs, ins)
    for out in outs:
        confirm_replace(out, output_files(out), overwrite=overwrite, stdin=stdin,
                        stderr=stderr)
