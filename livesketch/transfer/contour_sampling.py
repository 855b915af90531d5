"""Closed contours as arrays: validation, orientation and even resampling by arc length."""

from __future__ import annotations

import numpy as np

from livesketch.core.errors import TransferError


def as_closed_contour(contour, what: str = "contour") -> np.ndarray:
    """Validate a closed polygon and drop repeated vertices.

    Parameters
    ----------
    contour : array_like, shape (n, 2)
        Polygon vertices in order; the last vertex joins the first (it need not repeat it).
    what : str
        Name used in error messages ("video outline", "sketch outline", ...).

    Returns
    -------
    ndarray, shape (m, 2), float64
        The vertices with consecutive duplicates (and a repeated closing vertex) removed.

    Raises
    ------
    TransferError
        When the polygon has fewer than 3 distinct vertices, non-finite values, or no area.
    """
    try:
        pts = np.asarray(contour, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise TransferError(f"the {what} is not a list of [x, y] points") from exc
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise TransferError(f"the {what} must be a list of [x, y] points, got shape {pts.shape}")
    if not np.all(np.isfinite(pts)):
        raise TransferError(f"the {what} contains non-numeric or infinite coordinates")
    # Consecutive duplicates give zero-length edges that break the arc-length parameter.
    keep = np.any(pts != np.roll(pts, 1, axis=0), axis=1) if len(pts) > 1 else np.ones(1, bool)
    pts = pts[keep]
    if len(pts) < 3:
        raise TransferError(f"the {what} needs at least 3 distinct points, it has {len(pts)}")
    if abs(signed_area(pts)) < 1e-9:
        raise TransferError(f"the {what} encloses no area (its points lie on one line)")
    return pts


def signed_area(polygon: np.ndarray) -> float:
    """Shoelace area of a closed polygon (n, 2); positive when counter-clockwise in x-right,
    y-up axes, which is clockwise on screen (y down)."""
    x, y = polygon[:, 0], polygon[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def orient(polygon: np.ndarray) -> np.ndarray:
    """Return the polygon (n, 2) traversed with positive signed area.

    Both contours are put in the same orientation so a similarity (no mirror) between
    them maps order to order and only the cyclic start has to be searched.
    """
    return polygon if signed_area(polygon) > 0 else polygon[::-1].copy()


def resample_closed(polygon: np.ndarray, n: int) -> np.ndarray:
    """Sample ``n`` points evenly by arc length along a closed polygon.

    Parameters
    ----------
    polygon : ndarray, shape (m, 2)
        Closed polygon, last vertex joining the first.
    n : int
        Number of samples.

    Returns
    -------
    ndarray, shape (n, 2)
        Sample ``k`` sits at arc length ``k * L / n`` from vertex 0 (L the perimeter), so a
        similarity transform of the polygon resamples to the transformed samples.
    """
    return points_at(polygon, np.arange(n) / n)


def points_at(polygon: np.ndarray, fractions: np.ndarray) -> np.ndarray:
    """Points of a closed polygon (m, 2) at arc-length ``fractions`` (k,) of its perimeter,
    measured from vertex 0 (taken modulo 1), shape (k, 2)."""
    closed = np.vstack([polygon, polygon[:1]])
    seg = np.linalg.norm(np.diff(closed, axis=0), axis=1)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    s = np.mod(np.asarray(fractions, dtype=np.float64), 1.0) * cum[-1]
    x = np.interp(s, cum, closed[:, 0])
    y = np.interp(s, cum, closed[:, 1])
    return np.column_stack([x, y])


def perimeter(polygon: np.ndarray) -> float:
    """Length of a closed polygon (n, 2)."""
    return float(np.linalg.norm(np.diff(np.vstack([polygon, polygon[:1]]), axis=0), axis=1).sum())
