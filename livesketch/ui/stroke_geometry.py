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


def brush_cuts(points: np.ndarray, width: float, path: np.ndarray, radius: float,
               closed: bool = False) -> tuple[list[float], list[bool]] | None:
    """Where a brush covers a stroke: the cuts that give the covered span its own piece.

    The brush covers what lies within ``radius`` of its path (the circle swept along
    it); a stroke's line counts with half its width. The stroke is probed every eighth
    of the radius along its length, so a span's ends are found to a sixteenth of it;
    spans or gaps shorter than half the radius are absorbed (no sliver pieces, no cut
    within half a radius of an open stroke's end).

    Parameters
    ----------
    points : ndarray, shape (n, 2)
    width : float
    path : ndarray, shape (m, 2)
        The brush's positions, sketch units (one for a dab).
    radius : float
        Brush radius in sketch units.
    closed : bool

    Returns
    -------
    (at, painted) or None
        None when the brush misses the stroke. Otherwise the arc-length cut positions
        for :func:`~livesketch.core.stroke_chains.cut_polyline` (empty when the whole
        stroke is covered) and, per resulting piece in its order, whether it is under
        the brush.
    """
    from livesketch.core.stroke_chains import arc_lengths

    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    path = np.asarray(path, dtype=np.float64).reshape(-1, 2)
    closed = bool(closed) and len(p) > 2
    ring = np.vstack([p, p[:1]]) if closed else p
    s = arc_lengths(p, closed)
    length = float(s[-1])
    reach = float(radius) + 0.5 * float(width)
    if len(p) < 2 or length <= 1e-12:
        hit = np.linalg.norm(path - p[0], axis=1).min() <= reach
        return ([], [True]) if hit else None
    n = max(2, int(np.ceil(length / (0.125 * radius))) + 1)
    t = np.linspace(0.0, length, n)
    q = np.column_stack([np.interp(t, s, ring[:, 0]), np.interp(t, s, ring[:, 1])])
    if len(path) == 1:
        d = np.linalg.norm(q - path[0], axis=1)
    else:
        d = segment_distances(q, path[:-1], path[1:]).min(axis=1)
    inside = d <= reach
    if not inside.any():
        return None
    edges = np.flatnonzero(np.diff(inside.astype(np.int8)))  # between probe i and i + 1
    cuts = list(0.5 * (t[edges] + t[edges + 1]))  # half-way between the probes
    if not cuts:
        return [], [True]
    if closed:
        # runs between cuts, round from the first cut; the last one closes the loop
        bounds, states = cuts + [cuts[0] + length], [bool(inside[e + 1]) for e in edges]
    else:
        bounds = [0.0, *cuts, length]
        states = [bool(inside[0])] + [bool(inside[e + 1]) for e in edges]
    bounds, states = _absorb_short(bounds, states, 0.5 * radius)
    if len(states) == 1:
        return ([], [True]) if states[0] else None
    if not closed:
        return bounds[1:-1], states
    if states[0] == states[-1]:  # the first and last runs meet across the loop's seam
        bounds, states = bounds[1:], states[1:]
    at = [b % length for b in bounds[:-1]]
    k = int(np.argmin(at))  # the pieces go round from the smallest position
    return at[k:] + at[:k], states[k:] + states[:k]


def _absorb_short(bounds: list, states: list, shortest: float) -> tuple[list, list]:
    """Runs (``bounds[k]`` to ``bounds[k + 1]``, covered or not) shorter than
    ``shortest`` are merged into their neighbours, shortest first."""
    while len(states) > 1:
        lengths = np.diff(bounds)
        k = int(np.argmin(lengths))
        if lengths[k] >= shortest:
            break
        states[k] = not states[k]
        merged_b, merged_s = [bounds[0]], [states[0]]
        for b, st in zip(bounds[1:-1], states[1:], strict=False):
            if st != merged_s[-1]:
                merged_b.append(b)
                merged_s.append(st)
        bounds, states = merged_b + [bounds[-1]], merged_s
    return bounds, states
