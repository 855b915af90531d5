"""Animated GIF with Pillow: one shared palette fitted to the frames, no dithering.

Antialiased strokes are ramps between a few stroke colours and the background; a single
256-colour palette fitted to a sample of the frames covers those ramps closely, so edges
neither band nor flicker from frame to frame (which per-frame palettes and dithering do).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

from livesketch.core.animation import AnimationGeometry
from livesketch.core.atomic import atomic_path
from livesketch.io.writers import common
from livesketch.io.writers.common import Cancel, Progress, check_cancel, report
from livesketch.io.writers.options import ExportOptions, plan_frames
from livesketch.io.writers.raster import iter_rgba_frames

TRANSPARENT_INDEX = 255
_PALETTE_SAMPLES = 12  # frames the palette is fitted to: enough to see every stroke colour


def gif_durations_ms(n_frames: int, fps: float) -> list[int]:
    """Per-frame durations in ms, multiples of 10 (GIF counts centiseconds).

    Rounding the running total rather than each frame keeps the whole loop exact:
    24 fps becomes 40, 40, 50, 40, 40, 50 ... ms instead of a uniform 40 ms (4% fast).

    Parameters
    ----------
    n_frames : int
    fps : float
        Playback frames per second (speed included).

    Returns
    -------
    list of int, length n_frames
    """
    ends = np.rint(np.arange(1, n_frames + 1) * (100.0 / fps)).astype(np.int64)
    cs = np.diff(np.concatenate([[0], ends]))
    # Browsers play delays under 2 cs as 10 cs; clamp so a fast export stays fast.
    return (np.maximum(cs, 2) * 10).tolist()


def _fit_palette(frames: list[np.ndarray], colors: int) -> Image.Image:
    """A P-mode image whose palette has ``colors`` entries fitted to a sample of frames."""
    pick = np.linspace(0, len(frames) - 1, min(_PALETTE_SAMPLES, len(frames))).round()
    sample = np.concatenate([frames[int(i)][..., :3] for i in np.unique(pick)], axis=0)
    opaque = np.concatenate([frames[int(i)][..., 3] for i in np.unique(pick)], axis=0) >= 128
    if opaque.any():
        sample = sample[opaque][None, :, :]  # only colours that will be shown
    else:
        sample = sample.reshape(1, -1, 3)
    return Image.fromarray(np.ascontiguousarray(sample)).quantize(
        colors=colors, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE
    )


def write_gif(
    geometry: AnimationGeometry,
    path: str | Path,
    options: ExportOptions,
    progress: Progress = None,
    cancel: Cancel = None,
) -> Path:
    """Write an animated GIF that loops forever (or ``options.loop`` times).

    Parameters
    ----------
    geometry : AnimationGeometry
    path : path-like
        Destination ``.gif``.
    options : ExportOptions
        Size, fps / speed (frame durations), background (``"transparent"`` makes pixels
        under half coverage transparent: GIF has 1-bit alpha), loop count.
    progress, cancel : optional

    Returns
    -------
    Path
    """
    plan = plan_frames(geometry, options)
    n_out = len(plan.indices)
    total = n_out + 1
    frames = list(iter_rgba_frames(geometry, plan, options, progress=progress,
                                   cancel=cancel, total=total))
    check_cancel(cancel)
    transparent = options.transparent
    palette_img = _fit_palette(frames, 255 if transparent else 256)
    images = []
    for rgba in frames:
        check_cancel(cancel)
        p = Image.fromarray(np.ascontiguousarray(rgba[..., :3])).quantize(
            palette=palette_img, dither=Image.Dither.NONE
        )
        if transparent:
            idx = np.asarray(p).copy()
            idx[rgba[..., 3] < 128] = TRANSPARENT_INDEX
            p = Image.fromarray(idx, mode="P")
            pal = palette_img.getpalette()[: 3 * 255]
            p.putpalette(pal + [0, 0, 0] * (256 - len(pal) // 3))
        images.append(p)

    save_args: dict = {
        "format": "GIF", "save_all": True, "append_images": images[1:],
        "duration": gif_durations_ms(n_out, plan.playback_fps), "optimize": False,
    }
    # GIF loop extension: absent = play once, 0 = forever, n = n extra plays.
    if options.loop == 0:
        save_args["loop"] = 0
    elif options.loop > 1:
        save_args["loop"] = int(options.loop) - 1
    if transparent:
        # Disposal 2 clears each frame to transparent, so strokes never smear.
        save_args.update(transparency=TRANSPARENT_INDEX, disposal=2)

    dest = Path(path)
    with common.output_errors(dest), atomic_path(dest) as tmp:
        check_cancel(cancel)
        with common.output_file(tmp) as fh:
            images[0].save(fh, **save_args)
    report(progress, total, total)
    return dest
