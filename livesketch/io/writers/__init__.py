"""Export writers, chosen by the output's ending.

``write_animation(geometry, path)`` writes:

========================  ==============================================
ending                    format
========================  ==============================================
``.svg``                  animated SVG (SMIL), a still first frame without SMIL
``.json``                 Lottie (lottie-web, LottieFiles)
``.gif``                  animated GIF
``.mp4``                  H.264 video (yuv420p)
``.npz``                  the raw geometry arrays (``livesketch.io.geometry_npz``)
``DIR/``, ``x_%04d.png``  PNG frames (see :mod:`livesketch.io.writers.png_frames`)
========================  ==============================================

Every file goes through a temporary name and is renamed only when complete: a cancel,
a full disk or any error leaves nothing half-written.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Callable
from pathlib import Path

import numpy as np

from livesketch.core.animation import AnimationGeometry
from livesketch.core.errors import ExportError
from livesketch.io.writers.common import (
    Cancel,
    Progress,
    check_cancel,
    check_geometry,
    output_errors,
    report,
)
from livesketch.io.writers.frame_names import is_frames_target
from livesketch.io.writers.options import ExportOptions, FramePlan, plan_frames, validate_options

SUPPORTED_ENDINGS: dict[str, str] = {
    ".svg": "animated SVG",
    ".json": "Lottie animation",
    ".gif": "animated GIF",
    ".mp4": "H.264 video",
    ".npz": "geometry arrays",
    ".png": "PNG frames: a folder OUT/ or a pattern such as frame_%04d.png",
}

__all__ = [
    "SUPPORTED_ENDINGS", "ExportOptions", "FramePlan", "plan_frames", "write_animation",
    "writer_for",
]


def _supported_text() -> str:
    return ", ".join(f"{end} ({what})" for end, what in SUPPORTED_ENDINGS.items())


def writer_for(path: str | os.PathLike[str]) -> Callable:
    """The writer function for ``path``'s ending.

    Raises
    ------
    ExportError
        For an ending no writer knows; the message lists the supported ones.
    """
    text = os.fspath(path)
    ending = Path(text).suffix.lower()
    if ending == ".svg":
        from livesketch.io.writers.svg import write_svg

        return write_svg
    if ending == ".json":
        from livesketch.io.writers.lottie import write_lottie

        return write_lottie
    if ending == ".gif":
        from livesketch.io.writers.gif import write_gif

        return write_gif
    if ending == ".mp4":
        from livesketch.io.writers.mp4 import write_mp4

        return write_mp4
    if ending == ".npz":
        return _write_npz
    if is_frames_target(text):
        from livesketch.io.writers.png_frames import write_png_frames

        return write_png_frames
    shown = ending or "no ending"
    raise ExportError(
        f"cannot export to {text}: {shown!s} is not a format this program writes; "
        f"supported are {_supported_text()}"
    )


def _select(geometry: AnimationGeometry, plan: FramePlan) -> AnimationGeometry:
    """The geometry restricted to the planned frames (for the raw npz export)."""
    idx = plan.indices

    def per_frame(a: np.ndarray) -> np.ndarray:  # mesh arrays may be empty: kept as they are
        return a[idx] if len(a) == geometry.n_frames else a

    return dataclasses.replace(
        geometry, frames=geometry.frames[idx], fps=plan.playback_fps,
        colors=list(geometry.colors), mesh_frames=per_frame(geometry.mesh_frames),
        handle_targets=per_frame(geometry.handle_targets),
    )


def _write_npz(geometry, path, options, progress=None, cancel=None) -> Path:
    from livesketch.io.geometry_npz import save_npz

    check_cancel(cancel)
    selected = _select(geometry, plan_frames(geometry, options))
    with output_errors(path):
        save_npz(selected, path)
    report(progress, 1, 1)
    return Path(path)


def write_animation(
    geometry: AnimationGeometry,
    path: str | os.PathLike[str],
    *,
    options: ExportOptions | None = None,
    progress: Progress = None,
    cancel: Cancel = None,
    replace_frames: bool = False,
) -> Path:
    """Write ``geometry`` to ``path`` in the format its ending names.

    Parameters
    ----------
    geometry : AnimationGeometry
        Per-frame stroke points ``frames (T, N, 2)`` with styles.
    path : path-like
        Destination; see the module docstring for endings.
    options : ExportOptions, optional
        Size, fps, frame range, speed, background, loop, precision.
    progress : callable(done, total), optional
        Called after each frame and once when the file is complete.
    cancel : callable returning bool, or threading.Event, optional
        Checked before each frame; when set, :class:`~livesketch.core.errors.Cancelled`
        is raised and nothing is written.
    replace_frames : bool
        PNG frames only: delete the frames of the same name pattern this export does not
        write (left from a longer export), once the new ones are in place. Pass it only
        when the user agreed to replace that folder's frames.

    Returns
    -------
    Path
        What was written (the folder for PNG frames).

    Raises
    ------
    ExportError
        Unknown ending, bad options, an empty animation, or a file that cannot be
        written (missing folder, full disk, permission), with the reason.
    Cancelled
        When ``cancel`` fired.
    """
    options = ExportOptions() if options is None else options
    writer = writer_for(path)
    validate_options(options)
    check_geometry(geometry)
    if replace_frames and is_frames_target(path):
        return writer(geometry, path, options, progress=progress, cancel=cancel,
                      remove_stale=True)
    return writer(geometry, path, options, progress=progress, cancel=cancel)
