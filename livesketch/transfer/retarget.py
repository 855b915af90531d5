"""Motion retargeting: video tracks to per-frame control-point targets on the sketch.

A point's target at frame t is its sketch position plus its video displacement since the
reference frame, mapped by the linear part of the similarity that takes the video outline
onto the sketch outline (DESIGN.md, "Motion retargeting"); then the user's adjustment:
scale and rotation of the displacements, a constant offset, a frame range, playback speed,
a loop blend and temporal smoothing.
"""

from __future__ import annotations

import numpy as np
from scipy.ndimage import gaussian_filter1d

from livesketch.core.errors import TransferError

#: Gaussian sigma, in frames, at smoothing strength 1.
MAX_SMOOTHING_SIGMA = 3.0


def displacement_matrix(
    linear: np.ndarray, scale: float = 1.0, rotation: float = 0.0
) -> np.ndarray:
    """The matrix applied to video displacements, shape (2, 2).

    Parameters
    ----------
    linear : ndarray, shape (2, 2)
        Linear part of the video-to-sketch similarity.
    scale : float
        User scale of the displacements.
    rotation : float
        User rotation in degrees, counter-clockwise as seen on screen (y down).
    """
    theta = np.deg2rad(rotation)
    c, s = np.cos(theta), np.sin(theta)
    # Counter-clockwise on a y-down screen is clockwise in the array's own axes.
    user = np.array([[c, s], [-s, c]])
    return scale * user @ np.asarray(linear, dtype=np.float64)


def retarget(
    tracks: np.ndarray,
    ref_frame: int,
    sketch_positions: np.ndarray,
    linear: np.ndarray,
    *,
    scale: float = 1.0,
    rotation: float = 0.0,
    offset: tuple[float, float] = (0.0, 0.0),
    start: int = 0,
    end: int = -1,
    speed: float = 1.0,
    loop: bool = False,
    loop_blend: int = 8,
    smoothing: float = 0.0,
) -> np.ndarray:
    """Per-frame sketch-space targets of the control points.

    Parameters
    ----------
    tracks : ndarray, shape (T, P, 2)
        Video positions of P points over T frames.
    ref_frame : int
        The frame on which the points were placed on the sketch.
    sketch_positions : ndarray, shape (P, 2)
        The points' positions on the sketch (mapped or dragged by the user).
    linear : ndarray, shape (2, 2)
        Linear part of the video-to-sketch similarity (``Similarity.linear``).
    scale, rotation : float
        User scale and rotation (degrees, counter-clockwise on screen) of displacements.
    offset : (float, float)
        Added to every target, sketch units.
    start, end : int
        Video frames used, inclusive; ``end = -1`` is the last frame.
    speed : float
        Playback speed: output frame k shows video time ``start + k * speed`` (linear
        interpolation between frames), so 2 gives half as many frames.
    loop : bool
        Bend the last ``loop_blend`` frames so the last frame flows into the first.
    loop_blend : int
        Frames over which the loop blend ramps in.
    smoothing : float
        Temporal smoothing strength in [0, 1]: a zero-phase Gaussian along time with sigma
        ``smoothing * 3`` frames (circular when looping). Its gain is at most 1 at every
        frequency, so it can only reduce jitter.

    Returns
    -------
    ndarray, shape (T', P, 2)
        Targets, ``T' = floor((end - start) / speed) + 1``.

    Raises
    ------
    TransferError
        On inconsistent shapes, non-finite tracks, or an adjustment out of range.
    """
    trk = np.asarray(tracks, dtype=np.float64)
    pos = np.asarray(sketch_positions, dtype=np.float64)
    if trk.ndim != 3 or trk.shape[2] != 2 or trk.shape[0] == 0:
        raise TransferError(f"tracks must have shape (frames, points, 2), got {trk.shape}")
    n_frames, n_points = trk.shape[:2]
    if pos.shape != (n_points, 2):
        raise TransferError(
            f"{n_points} tracked points but {len(pos)} positions on the sketch"
        )
    if not np.all(np.isfinite(trk)):
        raise TransferError("a track has missing (non-numeric) positions")
    if not 0 <= ref_frame < n_frames:
        raise TransferError(f"reference frame {ref_frame} is outside the video (0..{n_frames - 1})")
    last = n_frames - 1 if end == -1 else int(end)
    if not 0 <= start <= last <= n_frames - 1:
        raise TransferError(
            f"frame range {start}..{end} does not fit the motion's {n_frames} frames"
        )
    if not speed > 0:
        raise TransferError(f"speed must be positive, got {speed}")
    if not 0.0 <= smoothing <= 1.0:
        raise TransferError(f"smoothing strength must be between 0 and 1, got {smoothing}")

    matrix = displacement_matrix(linear, scale, rotation)
    disp = trk - trk[ref_frame]
    targets = pos + disp @ matrix.T + np.asarray(offset, dtype=np.float64)
    targets = resample_time(targets, start, last, speed)
    if loop:
        targets = loop_blend_end(targets, loop_blend)
    return smooth_time(targets, smoothing * MAX_SMOOTHING_SIGMA, circular=loop)


def resample_time(x: np.ndarray, start: int, end: int, speed: float) -> np.ndarray:
    """Frames ``start..end`` of ``x`` (T, ...) played at ``speed``, linearly interpolated.

    Returns
    -------
    ndarray, shape (floor((end - start) / speed) + 1, ...)
    """
    n_out = int(np.floor((end - start) / speed + 1e-9)) + 1
    t = start + np.arange(n_out) * speed
    lo = np.minimum(np.floor(t).astype(int), end)
    hi = np.minimum(lo + 1, end)
    frac = (t - lo).reshape((-1,) + (1,) * (x.ndim - 1))
    return (1.0 - frac) * x[lo] + frac * x[hi]


def loop_blend_end(x: np.ndarray, blend: int) -> np.ndarray:
    """Bend the end of a motion so that playing it in a loop has no jump.

    The last ``blend`` frames are shifted by a smoothly ramped (smoothstep) correction so
    that the last frame lands where the motion would be one step before the first frame:
    ``x[0] - (v_first + v_last) / 2``, with ``v_first``, ``v_last`` the first and last
    per-frame steps. The wrap from the last frame to the first is then an ordinary step.

    Parameters
    ----------
    x : ndarray, shape (T, P, 2)
    blend : int
        Frames of the ramp (clipped to T - 1); frames before it are untouched.

    Returns
    -------
    ndarray, shape (T, P, 2)
    """
    n = len(x)
    blend = min(int(blend), n - 1)
    if n < 3 or blend < 1:
        return x.copy()
    v_first = x[1] - x[0]
    v_last = x[-1] - x[-2]
    correction = x[-1] - (x[0] - 0.5 * (v_first + v_last))
    u = np.arange(blend + 1) / blend
    ramp = (3.0 * u**2 - 2.0 * u**3)[:, None, None]
    out = x.copy()
    out[n - 1 - blend:] -= ramp * correction
    return out


def smooth_time(x: np.ndarray, sigma: float, circular: bool = False) -> np.ndarray:
    """Zero-phase Gaussian smoothing along axis 0 of ``x`` (T, ...); sigma in frames.

    ``circular`` wraps the ends together (for loops). Otherwise the motion is extended
    past each end by point reflection (``2 x[0] - x[k]``), so a steadily moving point
    keeps its speed up to the last frame instead of being pulled to a stop.
    """
    if sigma <= 0.0 or len(x) < 2:
        return x.copy()
    if circular:
        return gaussian_filter1d(x, sigma, axis=0, mode="wrap")
    pad = min(len(x) - 1, int(np.ceil(4.0 * sigma)))
    head = 2.0 * x[:1] - x[pad:0:-1]
    tail = 2.0 * x[-1:] - x[-2:-pad - 2:-1]
    padded = np.concatenate([head, x, tail], axis=0)
    return gaussian_filter1d(padded, sigma, axis=0, mode="nearest")[pad:pad + len(x)]
