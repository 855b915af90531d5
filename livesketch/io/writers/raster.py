"""Rendering the planned frames to RGBA arrays for the raster writers (GIF, MP4, PNG)."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from livesketch.core.animation import AnimationGeometry
from livesketch.core.errors import ExportError
from livesketch.io.writers.common import Cancel, Progress, check_cancel, report
from livesketch.io.writers.options import ExportOptions, FramePlan


def raster_size(
    geometry: AnimationGeometry, options: ExportOptions, *, even: bool = False
) -> tuple[int, int, float]:
    """Output ``(width, height, scale)`` in pixels; ``even`` pads odd sides by one pixel.

    The padding (rather than a resize) keeps the drawing at exactly the asked scale;
    H.264 in yuv420p needs both sides even.
    """
    from livesketch.render import render_size  # Qt loads only for raster exports

    try:
        w, h, scale = render_size(geometry, scale=options.scale, width=options.width)
    except ValueError as exc:
        raise ExportError(str(exc)) from None
    if even:
        w, h = w + w % 2, h + h % 2
    return w, h, scale


def iter_rgba_frames(
    geometry: AnimationGeometry,
    plan: FramePlan,
    options: ExportOptions,
    *,
    even: bool = False,
    progress: Progress = None,
    cancel: Cancel = None,
    total: int | None = None,
) -> Iterator[np.ndarray]:
    """Yield each planned frame as an (H, W, 4) uint8 RGBA array, checking cancel first.

    Parameters
    ----------
    geometry : AnimationGeometry
    plan : FramePlan
    options : ExportOptions
        Size and background.
    even : bool
        Pad to even width and height.
    progress, cancel : optional
    total : int, optional
        Steps the progress bar counts (default: the number of frames).
    """
    from livesketch.render import render_frame_array

    w, h, scale = raster_size(geometry, options, even=even)
    background = None if options.transparent else options.background
    total = len(plan.indices) if total is None else total
    for k, src in enumerate(plan.indices):
        check_cancel(cancel)
        yield render_frame_array(
            geometry, int(src), size=(w, h), scale=scale, background=background
        )
        report(progress, k + 1, total)
