"""Where PNG frames go: the frame files an OUT names, and those of its pattern already there.

Pure path logic (no image or Qt imports), so commands can check their outputs before any
work: ``OUT/`` (or an existing folder) holds ``frame_0000.png, ...``; ``walk_%04d.png``
names ``walk_0000.png, ...``; a plain ``still.png`` is one file.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

from livesketch.core.errors import ExportError

DEFAULT_PATTERN = "frame_%04d.png"
_FIELD = re.compile(r"%(0?)(\d*)d")


def is_frames_target(path: str | os.PathLike[str]) -> bool:
    """Whether ``path`` asks for PNG frames (a folder, a ``%d`` pattern or a ``.png``)."""
    return is_folder_target(path) or os.fspath(path).lower().endswith(".png")


def is_folder_target(path: str | os.PathLike[str]) -> bool:
    """Whether ``path`` names a folder of frames (trailing ``/`` or an existing folder)."""
    text = os.fspath(path)
    return text.endswith(("/", os.sep)) or Path(text).is_dir()


def frame_pattern(path: str | os.PathLike[str]) -> Path | None:
    """The ``folder/name_%04d.png`` pattern frames of ``path`` follow; None for one still."""
    text = os.fspath(path)
    if is_folder_target(text):
        return Path(text) / DEFAULT_PATTERN
    if "%" in Path(text).name:
        return Path(text)
    return None


def frame_targets(path: str | os.PathLike[str], n_frames: int) -> list[Path]:
    """The files ``n_frames`` frames exported to ``path`` are written to.

    Raises
    ------
    ExportError
        A pattern without exactly one number field, or a single ``.png`` for many frames.
    """
    text = os.fspath(path)
    pattern = frame_pattern(text)
    if pattern is not None:
        try:
            names = [pattern.name % k for k in range(n_frames)]
        except (TypeError, ValueError):
            raise ExportError(
                f"{text}: the frame name pattern must hold one number field such as %04d"
            ) from None
        if len(set(names)) != n_frames:
            raise ExportError(f"{text}: the pattern gives the same name to several frames")
        return [pattern.parent / n for n in names]
    if n_frames == 1:
        return [Path(text)]
    raise ExportError(
        f"{text} names one picture but the export has {n_frames} frames: write a folder "
        f"(OUT/), a pattern (frame_%04d.png), or pick one frame with a frame range"
    )


def existing_frames(path: str | os.PathLike[str]) -> list[Path]:
    """The files already at ``path``'s frame names, for any frame number, sorted.

    A file counts only when the pattern gives exactly its name for the number it holds
    (``frame_0007.png`` for ``frame_%04d.png``; not ``frame_7.png`` nor ``frame_0007.jpg``),
    so other files in the folder are never taken for frames.

    Returns
    -------
    list of Path
        For a single still, ``[path]`` when that file exists.
    """
    text = os.fspath(path)
    pattern = frame_pattern(text)
    if pattern is None:
        return [Path(text)] if Path(text).exists() else []
    folder = pattern.parent
    parts = _FIELD.split(pattern.name.replace("%%", "\0"))
    if len(parts) != 4 or not folder.is_dir():  # prefix, zero-flag, width, suffix
        return []
    prefix, suffix = parts[0].replace("\0", "%"), parts[3].replace("\0", "%")
    number = re.compile(re.escape(prefix) + r"(-?\d+)" + re.escape(suffix) + r"\Z")
    found = []
    with os.scandir(folder) as entries:
        for entry in entries:
            m = number.match(entry.name)
            if m and pattern.name % int(m.group(1)) == entry.name and entry.is_file():
                found.append(folder / entry.name)
    return sorted(found)


def existing_outputs(path: str | os.PathLike[str]) -> list[Path]:
    """The files already there that an export to ``path`` would replace.

    For PNG frames (``OUT/``, ``name_%04d.png``) these are the frames of the same name
    pattern, whatever their number (:func:`existing_frames`); for any other output,
    ``path`` itself when it exists.
    """
    if is_frames_target(path):
        return existing_frames(path)
    return [Path(path)] if Path(path).exists() else []
