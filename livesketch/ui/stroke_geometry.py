"""Geometry of drawing and brushing on the sketch (numpy, no Qt).

A drawn stroke is the pointer's path, smoothed (hand and pen jitter would otherwise be
kept forever and bent by every frame of the animation) and thinned; its width follows
the pen's pressure. Brushes find the strokes a brush path passes over.
"""

from __future__ import annotations

import numpy as np

#: Drawn points closer than this (screen pixels) to the previous one are dropped.
MIN_STEP_PX = 1.5


def smooth_path(points: np.ndarray, strength: int = 2) -> np.ndarray:
    """Smooth a drawn path with a moving average that keeps its two ends in place.

    Parameters
    ----------
    points : ndarray, shape (n, 2)
    strength : int
        Half-width of the averaging window, in points.

    Returns
    -------
    ndarray, shape (n, 2)
    """
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    n = len(p)
    if n < 3 or strength <= 0:
        return p.copy()
    k = min(int(strength), (n - 1) // 2)
    # Pad by reflecting about the ends so the ends stay where the pen went down and up.
    pad_lo = 2 * p[0] - p[k:0:-1]
    pad_hi = 2 * p[-1] - p[-2:-k - 2:-1]
    padded = np.vstack([pad_lo, p, pad_hi])
    kernel = np.ones(2 * k + 1) / (2 * k + 1)
    out = np.column_stack([np.convolve(padded[:, d], kernel, mode="valid") for d in (0, 1)])
    out[0], out[-1] = p[0], p[-1]
    return out


def simplify_path(points: np.ndarray, tolerance: float) -> np.ndarray:
    """Drop points within ``tolerance`` of the line through their neighbours (Douglas-Peucker).

    Parameters
    ----------
    points : ndarray, shape (n, 2)
    tolerance : float
        In the points' units.

    Returns
    -------
    ndarray, shape (m, 2), m <= n, first and last points kept.
    """
    import cv2

    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if len(p) < 3:
        return p.copy()
    out = cv2.approxPolyDP(p.astype(np.float32).reshape(-1, 1, 2), float(tolerance), False)
    out = out.reshape(-1, 2).astype(np.float64)
    out[0], out[-1] = p[0], p[-1]
    return out


def finished_stroke(points: np.ndarray, pressures: np.ndarray, base_width: float,
                    px_per_unit: float) -> tuple[np.ndarray, float]:
    """Turn a drawn path into a stroke: smoothed, thinned, width from the pen's pressure.

    Parameters
    ----------
    points : ndarray, shape (n, 2)
        The path in sketch units.
    pressures : ndarray, shape (n,)
        0-1 per point (1 for mouse and finger).
    base_width : float
        The width chosen in the pane, sketch units, at full pressure.
    px_per_unit : float
        Screen pixels per sketch unit when drawn (tolerances are in screen pixels).

    Returns
    -------
    points : ndarray, shape (m, 2)
    width : float
        ``base_width`` scaled by the median pressure (0.35 .. 1 of it).
    """
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    pr = np.clip(np.asarray(pressures, dtype=np.float64).reshape(-1), 0.0, 1.0)
    width = float(base_width) * (0.35 + 0.65 * (float(np.median(pr)) if len(pr) else 1.0))
    if len(p) == 1:
        return p.copy(), width
    smooth = smooth_path(p, 2)
    return simplify_path(smooth, 0.35 / max(px_per_unit, 1e-9)), width


def segment_distances(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of every point to every segment.

    Parameters
    ----------
    points : ndarray, shape (P, 2)
    a, b : ndarray, shape (S, 2)
        Segment ends.

    Returns
    -------
    ndarray, shape (P, S)
    """
    p = np.asarray(points, dtype=np.float64)[:, None, :]
    d = (b - a)[None]
    length2 = np.maximum((d ** 2).sum(-1), 1e-18)
    t = np.clip(((p - a[None]) * d).sum(-1) / length2, 0.0, 1.0)
    nearest = a[None] + t[..., None] * d
    return np.linalg.norm(p - nearest, axis=-1)


def strokes_hit(stroke_points: list[np.ndarray], widths: list[float], path: np.ndarray,
                radius: float, closed: list[bool] | None = None) -> list[int]:
    """Indices of the strokes a brush of ``radius`` passes over along ``path``.

    Parameters
    ----------
    stroke_points : list of ndarray, each (n_s, 2)
    widths : list of float
        Stroke widths (half of it counts as part of the stroke).
    path : ndarray, shape (m, 2)
        The brush's positions (sketch units).
    radius : float
        Brush radius in sketch units.
    closed : list of bool, optional

    Returns
    -------
    list of int, ascending.
    """
    path = np.asarray(path, dtype=np.float64).reshape(-1, 2)
    if not len(path):
        return []
    hit = []
    for s, pts in enumerate(stroke_points):
        q = np.asarray(pts, dtype=np.float64).reshape(-1, 2)
        if closed is not None and closed[s] and len(q) > 2:
            q = np.vstack([q, q[:1]])
        reach = radius + 0.5 * float(widths[s])
        if len(q) == 1:
            near = np.linalg.norm(path - q[0], axis=1).min() <= reach
        else:
            near = segment_distances(path, q[:-1], q[1:]).min() <= reach
        if near:
            hit.append(s)
    return hit
