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
import shutil
import tempfile
from pathlib import Path

from PIL import Image

from livesketch.core.animation import AnimationGeometry
from livesketch.core.errors import ExportError
from livesketch.io.writers import common
from livesketch.io.writers.common import Cancel, Progress, check_cancel, report
from livesketch.io.writers.options import ExportOptions, plan_frames
from livesketch.io.writers.raster import iter_rgba_frames

DEFAULT_PATTERN = "frame_%04d.png"


def is_frames_target(path: str | os.PathLike[str]) -> bool:
    """Whether ``path`` asks for PNG frames (a folder, a ``%d`` pattern or a ``.png``)."""
    text = os.fspath(path)
    return (
        text.endswith(("/", os.sep))
        or Path(text).is_dir()
        or text.lower().endswith(".png")
    )


def _targets(path: str, n_frames: int) -> list[Path]:
    if path.endswith(("/", os.sep)) or Path(path).is_dir():
        folder = Path(path)
        return [folder / (DEFAULT_PATTERN % k) for k in range(n_frames)]
    if "%" in Path(path).name:
        try:
            names = [Path(path).name % k for k in range(n_frames)]
        except (TypeError, ValueError):
            raise ExportError(
                f"{path}: the frame name pattern must hold one number field such as %04d"
            ) from None
        if len(set(names)) != n_frames:
            raise ExportError(f"{path}: the pattern gives the same name to several frames")
        return [Path(path).parent / n for n in names]
    if n_frames == 1:
        return [Path(path)]
    raise ExportError(
        f"{path} names one picture but the export has {n_frames} frames: write a folder "
        f"(OUT/), a pattern (frame_%04d.png), or pick one frame with a frame range"
    )


def write_png_frames(
    geometry: AnimationGeometry,
    path: str | os.PathLike[str],
    options: ExportOptions,
    progress: Progress = None,
    cancel: Cancel = None,
) -> Path:
    """Write the planned frames as RGBA PNGs (transparent when the background is).

    Parameters
    ----------
    geometry : AnimationGeometry
    path : path-like
        Folder (trailing ``/`` or existing), ``%d`` pattern, or a single ``.png``.
    options : ExportOptions
    progress, cancel : optional

    Returns
    -------
    Path
        The folder the frames are in (or the single file).
    """
    text = os.fspath(path)
    plan = plan_frames(geometry, options)
    targets = _targets(text, len(plan.indices))
    folder = targets[0].parent
    make_folder = not folder.exists()
    if make_folder and folder.parent.is_dir():
        with common.output_errors(folder / "x"):
            folder.mkdir()
    total = len(plan.indices) + 1
    with common.output_errors(targets[0]):
        if not folder.is_dir():
            raise FileNotFoundError(f"the folder {folder} does not exist")
        staging = Path(tempfile.mkdtemp(prefix=".frames.", suffix=".part", dir=folder))
        try:
            frames = iter_rgba_frames(geometry, plan, options, progress=progress,
                                      cancel=cancel, total=total)
            for target, rgba in zip(targets, frames, strict=True):
                with common.output_file(staging / target.name) as fh:
                    Image.fromarray(rgba, mode="RGBA").save(fh, format="PNG", compress_level=3)
            check_cancel(cancel)
            for target in targets:
                os.replace(staging / target.name, target)
        except BaseException:
            shutil.rmtree(staging, ignore_errors=True)
            if make_folder:
                with contextlib.suppress(OSError):
                    folder.rmdir()  # only when still empty: nothing of the user's is lost
            raise
        shutil.rmtree(staging, ignore_errors=True)
    report(progress, total, total)
    return folder if len(targets) > 1 else targets[0]
