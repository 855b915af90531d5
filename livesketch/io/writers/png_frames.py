"""PNG frames: one file per output frame, into a folder or after a ``%d`` name pattern.

How to ask for it (``livesketch export IN OUT``):

- ``OUT`` ends in ``/`` or is an existing folder: ``OUT/frame_0000.png``, ... (the folder
  is created when its parent exists);
- ``OUT`` is a pattern such as ``shots/walk_%04d.png``: ``walk_0000.png``, ...;
- ``OUT`` is a plain ``name.png``: one still, allowed when the export has one frame
  (for example ``--frames 12:13``).

All frames are first written to a hidden staging folder beside them and moved into
place only when every frame is done, so a cancel or a full disk leaves no frames behind.
"""

from __future__ import annotations

import contextlib
import os
from pathlib import Path

from PIL import Image

from livesketch.core.animation import AnimationGeometry
from livesketch.core.atomic import remove_stale_parts, temp_folder_beside
from livesketch.io.writers import common
from livesketch.io.writers.common import Cancel, Progress, check_cancel, report
from livesketch.io.writers.frame_names import (
    DEFAULT_PATTERN,
    existing_frames,
    frame_targets,
    is_folder_target,
    is_frames_target,
)
from livesketch.io.writers.options import ExportOptions, plan_frames
from livesketch.io.writers.raster import iter_rgba_frames

# the names were defined here first; callers still import them from this module
__all__ = ["DEFAULT_PATTERN", "is_frames_target", "write_png_frames"]

def write_png_frames(
    geometry: AnimationGeometry,
    path: str | os.PathLike[str],
    options: ExportOptions,
    progress: Progress = None,
    cancel: Cancel = None,
    *,
    remove_stale: bool = False,
) -> Path:
    """Write the planned frames as RGBA PNGs (transparent when the background is).

    Parameters
    ----------
    geometry : AnimationGeometry
    path : path-like
        Folder (trailing ``/`` or existing), ``%d`` pattern, or a single ``.png``.
    options : ExportOptions
    progress, cancel : optional
    remove_stale : bool
        Once the new frames are in place, delete the files of the same name pattern
        that the export did not write (frames left from a longer export); other files
        in the folder are never touched. Only when the user agreed to replace them.

    Returns
    -------
    Path
        The folder the frames are in (a trailing ``/`` or existing folder), the name
        pattern (``walk_%04d.png``), or the single file.
    """
    text = os.fspath(path)
    plan = plan_frames(geometry, options)
    targets = frame_targets(text, len(plan.indices))
    folder = targets[0].parent
    make_folder = not folder.exists()
    # Only a folder asked for by name (OUT/) is made, as a pattern's or a file's folder is
    # not: a mistyped folder in a pattern is refused like every other output's.
    if make_folder and is_folder_target(text) and folder.parent.is_dir():
        with common.output_errors(folder / "x"):
            folder.mkdir()
    total = len(plan.indices) + 1
    with common.output_errors(targets[0]):
        if not folder.is_dir():
            raise FileNotFoundError(f"the folder {folder} does not exist")
        remove_stale_parts(targets[0])  # a killed export's staging folder
        try:
            with temp_folder_beside(targets[0]) as staging:
                frames = iter_rgba_frames(geometry, plan, options, progress=progress,
                                          cancel=cancel, total=total)
                for target, rgba in zip(targets, frames, strict=True):
                    with common.output_file(staging / target.name) as fh:
                        Image.fromarray(rgba, mode="RGBA").save(fh, format="PNG",
                                                                compress_level=3)
                check_cancel(cancel)
                for target in targets:
                    os.replace(staging / target.name, target)
        except BaseException:
            if make_folder:
                with contextlib.suppress(OSError):
                    folder.rmdir()  # only when still empty: nothing of the user's is lost
            raise
        if remove_stale:
            written = set(targets)
            for old in existing_frames(text):
                if old not in written:
                    old.unlink()
    report(progress, total, total)
    if is_folder_target(text):
        return folder
    return Path(text) if len(targets) > 1 else targets[0]
