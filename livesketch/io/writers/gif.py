"""Animated GIF with Pillow: one shared palette fitted to the frames, no dithering.

Antialiased strokes are ramps between a few stroke colours and the background; a single
256-colour palette fitted to a sample of the frames covers those ramps closely, so edges
neither band nor flicker from frame to frame (which per-frame palettes and dithering do).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import GifImagePlugin, Image

from livesketch.core.animation import AnimationGeometry
from livesketch.io.writers import common
from livesketch.io.writers.common import Cancel, Progress
from livesketch.io.writers.options import ExportOptions, FramePlan, plan_frames
from livesketch.io.writers.raster import iter_rgba_frames
from livesketch.render.colors import parse_color

TRANSPARENT_INDEX = 255
_PALETTE_SAMPLES = 12  # frames the palette is fitted to: enough to see every stroke colour


MIN_DELAY_CS = 2  # browsers play GIF delays under 2 cs (20 ms) as 10 cs (100 ms)
MAX_FPS = 100.0 / MIN_DELAY_CS


def gif_schedule(n_frames: int, fps: float) -> tuple[np.ndarray, list[int]]:
    """Which of the frames a GIF shows and each one's delay in ms (multiples of 10).

    GIF counts delays in centiseconds, and a delay under 2 cs is played as 10 cs, so
    above 50 fps a GIF cannot show every frame at its time: frames are then dropped
    evenly, the shown ones lasting 2 cs or more, and the whole loop keeps the intended
    duration (to the nearest 10 ms). Raising every delay to 20 ms instead would make
    a 60 fps export play 20% slow and a 1000 fps one 20 times too slow.

    Rounding the running total rather than each frame keeps the loop exact at any rate:
    24 fps becomes 40, 40, 40, 50, 40, 40 ... ms instead of a uniform 40 ms (4% fast).

    Parameters
    ----------
    n_frames : int
        Frames planned, ``n_frames >= 1``.
    fps : float
        Playback frames per second (speed included).

    Returns
    -------
    shown : ndarray of int, shape (M,)
        Indices of the planned frames the GIF holds, increasing; all of them (M = n)
        up to 50 fps.
    delays_ms : list of int, length M
        Each shown frame's delay; their sum is the duration rounded to 10 ms (at least
        20 ms).
    """
    ends = np.rint(np.arange(1, n_frames + 1) * (100.0 / fps)).astype(np.int64)
    cs = np.diff(np.concatenate([[0], ends]))
    if cs.min() >= MIN_DELAY_CS:
        return np.arange(n_frames), (cs * 10).tolist()
    total = max(int(ends[-1]), MIN_DELAY_CS)
    m = max(1, min(n_frames, total // MIN_DELAY_CS))
    # Output frame j starts at j/m of the loop and shows the frame planned for that time.
    shown = (np.arange(m) * n_frames) // m
    out_ends = np.rint(np.arange(1, m + 1) * (total / m)).astype(np.int64)
    delays = np.diff(np.concatenate([[0], out_ends]))
    return shown, (delays * 10).tolist()


def gif_durations_ms(n_frames: int, fps: float) -> list[int]:
    """Per-frame delays in ms of the frames a GIF shows (see :func:`gif_schedule`).

    Parameters
    ----------
    n_frames : int
    fps : float
        Playback frames per second (speed included).

    Returns
    -------
    list of int
        Length ``n_frames`` up to 50 fps; fewer above, as frames are dropped.
    """
    return gif_schedule(n_frames, fps)[1]


def _key_colors(geometry: AnimationGeometry, options: ExportOptions) -> list[tuple[int, ...]]:
    """Colours that must be exact: the background and every stroke's full-coverage colour."""
    bg = (255, 255, 255) if options.transparent else parse_color(options.background)[:3]
    keys = [] if options.transparent else [tuple(bg)]
    for color in geometry.colors:
        r, g, b, a = parse_color(color)
        alpha = 1.0 if options.transparent else a / 255  # transparent GIFs store straight RGB
        mixed = tuple(int(round(alpha * c + (1 - alpha) * d)) for c, d in zip((r, g, b), bg,
                                                                              strict=True))
        if mixed not in keys:
            keys.append(mixed)
    return keys


def _fit_palette(frames: list[np.ndarray], keys: list[tuple[int, ...]], colors: int) -> Image.Image:
    """A P-mode palette image: the exact ``keys`` plus median-cut colours of sample frames.

    Median cut alone averages each box, so even the background would come out a shade
    off (254, 252, 252 for white); the key colours are therefore put in as they are.
    """
    sample = np.concatenate(frames, axis=0).reshape(-1, 4)
    sample = sample[sample[:, 3] >= 128, :3]  # only colours that will be shown
    keys = keys[: colors - 1]
    if keys:
        # The key colours are in the palette already; most pixels are background, and
        # leaving them out makes the median cut ~10x cheaper and spends it on the edges.
        packed = sample.astype(np.int32) @ np.array([1, 256, 65536], dtype=np.int32)
        key_ids = np.array([k[0] + 256 * k[1] + 65536 * k[2] for k in keys], dtype=np.int32)
        sample = sample[~np.isin(packed, key_ids)]
    fitted: list[int] = []
    if len(sample):
        mc = Image.fromarray(np.ascontiguousarray(sample[None])).quantize(
            colors=colors - len(keys), method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE
        )
        used = len(mc.getcolors(colors) or [])
        fitted = mc.getpalette()[: 3 * max(used, 1)]
    entries = [c for key in keys for c in key] + fitted
    entries = entries[: 3 * colors]
    palette = Image.new("P", (1, 1))
    palette.putpalette(entries + entries[:3] * (256 - len(entries) // 3))
    return palette


class _PaletteMapper:
    """Exact nearest-palette-colour lookup for RGB frames, cached over all frames.

    Pillow's own palette conversion looks colours up in a coarse colour cube, which turns
    white into (254, 252, 252) and bands antialiased shades; here every distinct colour
    gets its true nearest entry once, then a table lookup maps whole frames.

    Parameters
    ----------
    palette : ndarray of int, shape (K, 3)
        Usable palette entries (the transparent index, if any, is left out).
    """

    def __init__(self, palette: np.ndarray) -> None:
        self.palette = palette
        self.table = np.full(1 << 24, -1, dtype=np.int16)

    def __call__(self, rgba: np.ndarray) -> np.ndarray:
        """Map an (H, W, 4) uint8 RGBA frame's colours to (H, W) uint8 palette indices."""
        # One 32-bit view per pixel is the colour key (R in the low byte); alpha masked off.
        keys = np.ascontiguousarray(rgba).view(np.uint32)[..., 0] & np.uint32(0xFFFFFF)
        idx = self.table[keys]
        missing = idx < 0
        if missing.any():
            new = np.unique(keys[missing]).astype(np.int64)
            cols = np.stack([new & 255, (new >> 8) & 255, new >> 16], axis=1)
            for a in range(0, len(cols), 4096):  # bounded memory: 4096 x K distances
                d = ((cols[a : a + 4096, None, :] - self.palette[None]) ** 2).sum(axis=2)
                self.table[new[a : a + 4096]] = np.argmin(d, axis=1)
            idx = self.table[keys]
        return idx.astype(np.uint8)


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
    shown, delays = gif_schedule(len(plan.indices), plan.playback_fps)
    # Frames a GIF cannot show in time (above 50 fps) are left out, not slowed down.
    plan = FramePlan(indices=plan.indices[shown], playback_fps=len(shown) / plan.duration)
    n_out = len(plan.indices)
    total = n_out + 1
    transparent = options.transparent
    usable = 255 if transparent else 256
    # Two passes: a sample of frames for the palette, then every frame, each encoded and
    # written as it is drawn, so memory does not grow with the number of frames.
    picks = np.unique(np.linspace(0, n_out - 1, min(_PALETTE_SAMPLES, n_out)).round())
    sample_plan = FramePlan(indices=plan.indices[picks.astype(np.int64)],
                            playback_fps=plan.playback_fps)
    sample = list(iter_rgba_frames(geometry, sample_plan, options, cancel=cancel))
    palette_img = _fit_palette(sample, _key_colors(geometry, options), usable)
    del sample
    palette = palette_img.getpalette()[: 3 * 256]
    to_index = _PaletteMapper(np.asarray(palette, dtype=np.int64).reshape(-1, 3)[:usable])

    def indexed_frames():
        for rgba in iter_rgba_frames(geometry, plan, options, progress=progress,
                                     cancel=cancel, total=total):
            idx = to_index(rgba)
            if transparent:
                idx[rgba[..., 3] < 128] = TRANSPARENT_INDEX
            p = Image.fromarray(idx, mode="P")
            p.putpalette(palette)
            yield p

    frame_args: dict = {}
    if transparent:
        # Disposal 2 clears each frame to transparent, so strokes never smear.
        frame_args.update(transparency=TRANSPARENT_INDEX, disposal=2)
    # GIF loop extension: absent = play once, 0 = forever, n = n extra plays.
    header_args: dict = {"optimize": False}
    if options.loop == 0:
        header_args["loop"] = 0
    elif options.loop > 1:
        header_args["loop"] = int(options.loop) - 1

    def write(fh) -> None:
        # Each frame is encoded and written as soon as it is drawn: Pillow's save_all
        # keeps every frame until the end (a 1000-frame GIF at 2560 px hit 10 GB).
        for k, (frame, delay) in enumerate(zip(indexed_frames(), delays, strict=True)):
            if k == 0:
                header, _ = GifImagePlugin.getheader(frame, bytes(palette), dict(header_args))
                fh.write(b"".join(header))
            fh.write(b"".join(GifImagePlugin.getdata(frame, duration=delay, **frame_args)))
        fh.write(b";")  # the GIF trailer

    return common.write_output(path, write, total=total, progress=progress, cancel=cancel)
