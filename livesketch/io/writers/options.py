"""Export options shared by every writer, and the frame plan they imply."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from livesketch.core import export_limits as lim
from livesketch.core.animation import AnimationGeometry
from livesketch.core.errors import ExportError
from livesketch.core.export_limits import MAX_OUTPUT_PX


@dataclass
class ExportOptions:
    """What the user can choose for any export.

    Attributes
    ----------
    scale : float, optional
        Output pixels per sketch unit (raster size, SVG/Lottie width and height).
    width : int, optional
        Output width in pixels (the height follows); exclusive with ``scale``.
    fps : float, optional
        Output frame rate. The animation keeps its duration: frames are picked (or
        repeated) from the source frames at the new rate. Default: the geometry's fps.
    start, stop : int, optional
        Source frame range ``[start, stop)``, 0-based like a Python slice.
    speed : float
        Playback speed factor (2.0 plays twice as fast). Without ``fps`` the frames are
        the same, shown ``speed`` times as fast; with it, they are picked at ``fps``.
    background : str
        ``"#rrggbb"``, ``"#rrggbbaa"``, a basic colour name, or ``"transparent"``.
    loop : int
        How many times the animation plays: 0 = forever (the default).
    precision : float
        Rounding step of SVG / Lottie coordinates, in sketch units (default 0.1).
    """

    scale: float | None = None
    width: int | None = None
    fps: float | None = None
    start: int | None = None
    stop: int | None = None
    speed: float = 1.0
    background: str = "#ffffff"
    loop: int = 0
    precision: float = 0.1

    @property
    def transparent(self) -> bool:
        return self.background.strip().lower() in ("transparent", "none")


@dataclass
class FramePlan:
    """Which source frames the output shows, and how fast.

    Attributes
    ----------
    indices : ndarray of int, shape (K,)
        Source frame of each output frame.
    playback_fps : float
        Output frames per second, speed included.
    """

    indices: np.ndarray
    playback_fps: float

    @property
    def duration(self) -> float:
        """Seconds one pass of the animation lasts."""
        return len(self.indices) / self.playback_fps


def _positive(value: float, what: str) -> float:
    if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
        raise ExportError(f"{what} must be a positive number, not {value!r}")
    return float(value)


def _in_range(value: float, low: float, high: float, what: str) -> float:
    value = _positive(value, what)
    if not low <= value <= high:
        raise ExportError(f"{what} must be from {low:g} to {high:g}, not {value:g}")
    return value


def validate_options(options: ExportOptions) -> None:
    """Raise :class:`ExportError` naming the first option that makes no sense or lies
    outside what the formats can hold (:mod:`livesketch.core.export_limits`)."""
    if options.scale is not None and options.width is not None:
        raise ExportError("give either an output scale or an output width, not both")
    if options.scale is not None:
        _in_range(options.scale, lim.MIN_SCALE, lim.MAX_SCALE, "the output scale")
    if options.width is not None and (int(options.width) != options.width or options.width < 1):
        raise ExportError(
            f"the output width must be a whole number of pixels >= 1, not {options.width!r}"
        )
    if options.width is not None and options.width > MAX_OUTPUT_PX:
        raise ExportError(
            f"the output width {int(options.width)} px is too large: at most "
            f"{MAX_OUTPUT_PX} px"
        )
    if options.fps is not None:
        _in_range(options.fps, lim.MIN_FPS, lim.MAX_FPS, "the frame rate (fps)")
    _in_range(options.speed, lim.MIN_SPEED, lim.MAX_SPEED, "the speed")
    _in_range(options.precision, lim.MIN_PRECISION, lim.MAX_PRECISION,
              "the coordinate precision")
    if (isinstance(options.loop, bool) or not isinstance(options.loop, int | float)
            or not math.isfinite(options.loop) or int(options.loop) != options.loop
            or options.loop < 0):
        raise ExportError(
            f"the loop count must be 0 (forever) or a whole number of plays, not {options.loop!r}"
        )
    if options.loop > lim.MAX_LOOP:
        raise ExportError(f"the loop count must be at most {lim.MAX_LOOP} (or 0: forever), "
                          f"not {int(options.loop)}")
    from livesketch.render.colors import parse_color  # pure Python, no Qt

    try:
        parse_color(options.background)
    except ValueError as exc:
        raise ExportError(f"background: {exc}") from None


def check_format_options(path: str, options: ExportOptions) -> None:
    """Raise :class:`ExportError` for an option the format ``path`` ends in cannot hold."""
    if options.transparent and str(path).lower().endswith(".mp4"):
        raise ExportError(
            "an MP4 video cannot be transparent: choose a background colour, or export "
            ".gif, .svg, .json or PNG frames for transparency"
        )


def output_scale(geometry: AnimationGeometry, options: ExportOptions) -> float:
    """Output units per sketch unit: ``options.width`` over the canvas width, else ``scale``.

    The vector writers size their document with it (the raster writers go through
    :func:`livesketch.render.render_size`, which rounds to whole pixels).
    """
    if options.width is not None:
        return options.width / float(geometry.width)
    return 1.0 if options.scale is None else float(options.scale)


def frame_range(options: ExportOptions, n_frames: int) -> tuple[int, int]:
    """The source frames ``[start, stop)`` the options ask for out of ``n_frames``.

    Raises
    ------
    ExportError
        The range is not inside the animation's frames.
    """
    start = 0 if options.start is None else int(options.start)
    stop = n_frames if options.stop is None else int(options.stop)
    if not (0 <= start < stop <= n_frames):
        raise ExportError(
            f"the frame range {start}:{stop} is not inside the animation's frames "
            f"0:{n_frames}"
        )
    return start, stop


def check_frame_count(n_out: float) -> None:
    """Refuse an export of more than :data:`~livesketch.core.export_limits.MAX_OUTPUT_FRAMES`."""
    if not n_out <= lim.MAX_OUTPUT_FRAMES:
        raise ExportError(
            f"the export would have {n_out:.0f} frames; at most {lim.MAX_OUTPUT_FRAMES} "
            "are written: choose a lower fps, a higher speed, fewer frames or fewer plays")


def plan_frames(geometry: AnimationGeometry, options: ExportOptions) -> FramePlan:
    """Turn the frame range, fps override and speed into output frames.

    Parameters
    ----------
    geometry : AnimationGeometry
        Source animation with ``T`` frames at ``geometry.fps``.
    options : ExportOptions

    Returns
    -------
    FramePlan
    """
    n = geometry.n_frames
    src_fps = _positive(float(geometry.fps), "the animation's frame rate (fps)")
    start, stop = frame_range(options, n)
    count = stop - start
    speed = float(options.speed)
    if options.fps is None:
        # Every source frame, played ``speed`` times as fast.
        playback = src_fps * speed
        if not lim.MIN_FPS <= playback <= lim.MAX_PLAYBACK_FPS:
            raise ExportError(
                f"the animation would play at {playback:g} fps ({src_fps:g} fps at speed "
                f"{speed:g}); an export plays from {lim.MIN_FPS:g} to "
                f"{lim.MAX_PLAYBACK_FPS:g} fps: choose another speed or give --fps")
        check_frame_count(count)
        return FramePlan(indices=np.arange(start, stop, dtype=np.int64),
                         playback_fps=playback)
    # The rate asked for is the rate written: the frames are picked (or repeated) so
    # that the animation lasts its duration over ``speed`` at ``fps`` (the speed used to
    # multiply the fps given, and "--fps 30 --speed 0.5" wrote 15 fps).
    out_fps = float(options.fps)
    step = src_fps * speed / out_fps  # source frames per output frame
    # The small epsilon keeps exact ratios (24 -> 12) exact.
    n_out = count / step
    check_frame_count(n_out)  # before any array of that size is made
    n_out = max(1, int(math.ceil(n_out - 1e-9)))
    picks = np.floor(np.arange(n_out) * step + 1e-9).astype(np.int64)
    indices = start + np.minimum(picks, count - 1)
    return FramePlan(indices=indices, playback_fps=out_fps)
