"""The outer outline of a drawing: its strokes rasterised, thickened, closed and filled.

Chosen over the paper's alternative, an active contour (scikit-image snake) shrunk onto
the strokes, by measurement on the OpenMoji and Quick, Draw! sketches
(``benchmarks/bench_transfer.py``): against the OpenMoji silhouettes the raster outline
had the higher IoU on all 9 drawings (mean 0.76 against 0.63), it needs no initial curve
or tuning per drawing, and it takes about 0.2 s where the snake takes about 4 s.
"""

from __future__ import annotations

import cv2
import numpy as np
from scipy.ndimage import distance_transform_edt

from livesketch.core.errors import TransferError

#: Long side of the raster the outline is traced on, pixels.
RESOLUTION = 512


class OpenDrawingError(TransferError):
    """The drawing's strokes enclose no region (a stick figure, a squiggle, a zig-zag)."""


def ink_hull(
    strokes: list[np.ndarray], widths: np.ndarray | list[float] | None = None
) -> np.ndarray:
    """The convex hull of a drawing's stroke points, shape (n, 2).

    The outline an open drawing (a stick figure) is given when the user will place
    the points by hand: the automatic placement then only needs a closed shape of the
    drawing's extent to start from. The strokes of a straight line have no area between
    them, so its hull is that of the ink: each point grown by half its stroke's width.

    Parameters
    ----------
    strokes : list of ndarray, each shape (n_s, 2)
        Polylines in sketch coordinates.
    widths : array_like, shape (S,), optional
        Line widths in sketch units (default 2).

    Raises
    ------
    TransferError
        When even the ink spans no area (hairline strokes along one line, or one point).
    """
    polylines, widths, _ = _usable_strokes(strokes, widths, None)
    if not polylines:
        raise TransferError("the sketch has no strokes to take an outline from")
    pts = np.vstack(polylines)
    hull = _hull(pts)
    if hull is None:
        half = np.repeat(0.5 * widths, [len(q) for q in polylines])
        corners = np.array([[-1.0, -1.0], [-1.0, 1.0], [1.0, -1.0], [1.0, 1.0]])
        hull = _hull((pts[:, None, :] + half[:, None, None] * corners).reshape(-1, 2))
    if hull is None:
        raise TransferError("the drawing's strokes span no area: nothing to place points on")
    return hull


def _hull(pts: np.ndarray) -> np.ndarray | None:
    """Convex hull (n, 2) of points (m, 2), or None when it has no area."""
    hull = cv2.convexHull(pts.astype(np.float32))[:, 0, :]
    if len(hull) < 3 or abs(cv2.contourArea(hull)) <= 1e-9:
        return None
    return hull.astype(np.float64)


def sketch_contour(
    strokes: list[np.ndarray],
    widths: np.ndarray | list[float] | None = None,
    size: tuple[float, float] | None = None,
    closed: list[bool] | None = None,
    dilate: float = 0.01,
    close: float = 0.04,
    min_enclosed: float = 0.15,
    min_bounded: float = 0.05,
) -> np.ndarray:
    """Outer outline of the union of a drawing's strokes.

    Parameters
    ----------
    strokes : list of ndarray, each shape (n_s, 2)
        Polylines in sketch coordinates.
    widths : array_like, shape (S,), optional
        Line widths in sketch units (default 2).
    size : (float, float), optional
        Canvas width and height; gaps are bridged relative to its diagonal (default: the
        strokes' bounding box).
    closed : list of bool, optional
        Whether each stroke joins its last point to its first.
    dilate : float
        Strokes are thickened by this fraction of the diagonal before gaps are bridged
        (and thinned back after), so strokes that nearly touch join.
    close : float
        Gaps up to about this fraction of the diagonal between strokes are bridged
        (morphological closing), so a loosely drawn outline still encloses its inside.
    min_enclosed : float
        The outline must enclose more than this fraction of its area beyond the ink
        itself; a drawing that encloses nothing (a line, a zig-zag) has no outline.
    min_bounded : float
        And more than this fraction of its area must be space the strokes themselves
        bound: space behind a gap narrower than the space is (see :func:`bounded_space`).
        The closing fills the notches of a V or a zig-zag too, but nothing stands behind
        their openings, so they bound nothing and are refused.

    Returns
    -------
    ndarray, shape (n, 2)
        Closed outline in sketch coordinates.

    Raises
    ------
    TransferError
        When there are no strokes or they enclose no region.
    """
    polylines, widths, closed = _usable_strokes(strokes, widths, closed)
    if not polylines:
        raise TransferError("the sketch has no strokes to take an outline from")
    allpts = np.vstack(polylines)
    lo, hi = allpts.min(axis=0), allpts.max(axis=0)
    if size is not None:
        diag = float(np.hypot(*size))
    else:
        diag = float(np.hypot(*(hi - lo)))
    diag = max(diag, 1e-6)
    extent = max(float(np.max(hi - lo)), 1e-6)

    px = (RESOLUTION - 1) / extent  # raster pixels per sketch unit
    grow_px = max(1, int(round(dilate * diag * px)))
    close_px = max(1, int(round(close * diag * px)))
    pad = grow_px + 4 * close_px + int(np.ceil(widths.max() * px)) + 2
    ink, origin = rasterise_strokes(polylines, widths, closed, px, pad)
    grown = cv2.dilate(ink, _disc(grow_px))
    region = None
    # A loosely drawn figure (a bird whose tail does not meet its belly) encloses its inside
    # only once wider gaps are bridged: widen the closing until something is enclosed.
    for factor in (1, 2, 4):
        region = _enclosing_region(grown, _disc(factor * close_px), min_enclosed)
        if region is None:
            continue
        # The closing also fills notches (the inside of a V), which the strokes do not
        # enclose: the outline must hold space the strokes bound through gaps this closing
        # bridges, or it is a notch filled in, not an outline.
        needed = min_bounded * np.count_nonzero(region)
        # Stop at the first radius that shows enough: a drawing closed by its own ink
        # needs none of the distance transforms.
        if any(np.count_nonzero(bounded & region) > needed
               for bounded in _bounded_growing(grown, factor * close_px)):
            break
        region = None
    if region is None:
        raise OpenDrawingError(
            "the sketch has no closed outline: its strokes enclose no region, so control "
            "points cannot be placed on it automatically; place them by hand in the app "
            "(Map Points puts them inside the drawing's extent, then drag each one where "
            "it belongs and save the project), or add a closed outline to the drawing"
        )
    # Shrink back by the thickening, so the outline hugs the ink's outer edge: the video
    # outline is the object's edge too, and a margin here would bias the similarity scale.
    shrunk = cv2.erode(region, _disc(grow_px)) & 1
    if shrunk.any():
        region = shrunk
    contours, _ = cv2.findContours(region, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    outline = max(contours, key=cv2.contourArea)[:, 0, :].astype(np.float64)
    return outline / px + origin


def rasterise_strokes(
    polylines: list[np.ndarray], widths: np.ndarray, closed: list[bool], px: float, pad: int
) -> tuple[np.ndarray, np.ndarray]:
    """Draw polylines at ``px`` raster pixels per sketch unit with ``pad`` pixels around.

    Returns
    -------
    ink : ndarray of uint8, shape (H, W)
        1 on the strokes.
    origin : ndarray, shape (2,)
        Sketch position of pixel (0, 0): sketch = pixel / px + origin.
    """
    allpts = np.vstack(polylines)
    lo, hi = allpts.min(axis=0), allpts.max(axis=0)
    shape = (
        int(np.ceil((hi[1] - lo[1]) * px)) + 2 * pad + 1,
        int(np.ceil((hi[0] - lo[0]) * px)) + 2 * pad + 1,
    )
    origin = lo - pad / px
    ink = np.zeros(shape, np.uint8)
    for p, w, c in zip(polylines, widths, closed, strict=False):
        q = np.round((p - origin) * px).astype(np.int32)[:, None, :]
        cv2.polylines(ink, [q], bool(c), 1, max(1, int(round(w * px))), cv2.LINE_8)
    return ink, origin


def keep_on_drawing(
    points: np.ndarray,
    strokes: list[np.ndarray],
    widths: np.ndarray | list[float] | None = None,
    closed: list[bool] | None = None,
    reach: float = 0.01,
) -> tuple[np.ndarray, np.ndarray]:
    """Move points that fell off the drawing onto its nearest part.

    The mean-value map of a non-convex outline can throw a point into a notch the outline
    bridges (the cleft of a heart), where there is no drawing to move; the deformation
    mesh only covers the strokes, grown a little, and what they enclose.

    Parameters
    ----------
    points : ndarray, shape (P, 2)
        Sketch positions.
    strokes, widths, closed
        The drawing, as for :func:`sketch_contour`.
    reach : float
        The drawing's region is its ink grown by this fraction of its diagonal, with the
        areas it encloses; smaller than the mesh's own margin, so a point kept here is on
        the mesh.

    Returns
    -------
    points : ndarray, shape (P, 2)
        Unchanged where already on the region, else the nearest region pixel's centre.
    moved : ndarray of bool, shape (P,)
    """
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    polylines, widths, closed = _usable_strokes(strokes, widths, closed)
    if not polylines or len(pts) == 0:
        return pts.copy(), np.zeros(len(pts), dtype=bool)
    allpts = np.vstack(polylines)
    extent = max(float(np.max(np.ptp(allpts, axis=0))), 1e-6)
    px = (RESOLUTION - 1) / extent
    grow_px = max(1, int(round(reach * float(np.hypot(*np.ptp(allpts, axis=0))) * px)))
    # The region must reach every point, so pad the raster to hold them too.
    reach_out = np.max(np.concatenate([allpts.min(0) - pts.min(0), pts.max(0) - allpts.max(0)]))
    pad = grow_px + int(np.ceil(widths.max() * px)) + 2 + int(np.ceil(max(reach_out, 0) * px))
    ink, origin = rasterise_strokes(polylines, widths, closed, px, pad)
    region = _fill_holes(cv2.dilate(ink, _disc(grow_px)))
    ij = np.round((pts - origin) * px).astype(int)
    ij[:, 0] = np.clip(ij[:, 0], 0, region.shape[1] - 1)
    ij[:, 1] = np.clip(ij[:, 1], 0, region.shape[0] - 1)
    moved = region[ij[:, 1], ij[:, 0]] == 0
    if not moved.any():
        return pts.copy(), moved
    _, (rows, cols) = distance_transform_edt(region == 0, return_indices=True)
    out = pts.copy()
    r, c = rows[ij[moved, 1], ij[moved, 0]], cols[ij[moved, 1], ij[moved, 0]]
    out[moved] = np.column_stack([c, r]) / px + origin
    return out, moved


def bounded_space(ink: np.ndarray, max_gap: float, step: float = 2 ** 0.5) -> np.ndarray:
    """The space that ink bounds through gaps up to about ``2 * max_gap`` pixels wide.

    A space is bounded when it lies behind a gap narrower than itself: for some radius
    ``r <= max_gap`` a disc of radius ``r`` fits inside it but cannot slide out to the
    border without touching ink. A notch (a V, the bays of a zig-zag) narrows all the way
    from its opening, so every disc that fits in it slides out and it bounds nothing,
    however wide the closing that fills it.

    Parameters
    ----------
    ink : ndarray of uint8, shape (H, W)
        1 on the (thickened) strokes; the border must be free space wider than
        ``max_gap``.
    max_gap : float
        Largest disc radius tried, raster pixels.
    step : float
        Ratio between successive radii tried (1, ``step``, ``step**2`` ... ``max_gap``):
        a space counts when it is wider than its gap by about this ratio.

    Returns
    -------
    ndarray of uint8, shape (H, W)
        1 on the bounded space: the discs that cannot get out, and the holes of the ink.
    """
    *_, bounded = _bounded_growing(ink, max_gap, step)
    return bounded


def _bounded_growing(ink: np.ndarray, max_gap: float, step: float = 2 ** 0.5):
    """The bounded space of :func:`bounded_space` after each radius: first the ink's own
    holes, then growing by the discs trapped at each radius in turn (uint8 masks)."""
    free = (ink == 0).astype(np.uint8)
    bounded = _fill_holes(ink) & free  # what the ink closes off by itself
    yield bounded
    # Distance transforms cost O(pixels) per radius, where dilating with a large disc
    # costs O(pixels x radius).
    to_ink = cv2.distanceTransform(free, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    h, w = ink.shape
    n_radii = 1 + max(0, int(np.floor(np.log(max(max_gap, 1.0)) / np.log(step))))
    for r in np.unique(np.append(step ** np.arange(n_radii), max_gap)):
        centres = (to_ink > r).astype(np.uint8)  # where a disc of radius r fits
        # The centres a disc can reach from the border; 8-connected, so a disc squeezing
        # through diagonally counts as getting out.
        flood = centres.copy()
        cv2.floodFill(flood, np.zeros((h + 2, w + 2), np.uint8), (0, 0), 2, flags=8)
        trapped = (flood == 1).astype(np.uint8)
        if trapped.any():
            to_trapped = cv2.distanceTransform(1 - trapped, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
            bounded = bounded | (to_trapped <= r).astype(np.uint8)
            yield bounded


def _usable_strokes(strokes, widths, closed) -> tuple[list[np.ndarray], np.ndarray, list[bool]]:
    """The strokes as (n_s, 2) float arrays without empty or non-finite ones, with their
    widths (default 2) and closed flags (default open) kept in step."""
    polylines = [np.asarray(s, dtype=np.float64).reshape(-1, 2) for s in strokes]
    n = len(polylines)
    widths = np.full(n, 2.0) if widths is None else np.asarray(widths, dtype=np.float64)
    closed = [False] * n if closed is None else list(closed)
    keep = [k for k, p in enumerate(polylines) if len(p) > 0 and np.all(np.isfinite(p))]
    return [polylines[k] for k in keep], widths[keep], [closed[k] for k in keep]


def _enclosing_region(grown: np.ndarray, kernel: np.ndarray, min_enclosed: float):
    """Largest filled region after closing ``grown`` with ``kernel``, or None when it
    encloses no more than ``min_enclosed`` of its area beyond the thickened ink."""
    filled = _fill_holes(cv2.morphologyEx(grown, cv2.MORPH_CLOSE, kernel))
    n_parts, labels, stats, _ = cv2.connectedComponentsWithStats(filled, connectivity=8)
    if n_parts <= 1:
        return None
    biggest = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    region = (labels == biggest).astype(np.uint8)
    enclosed = int(np.count_nonzero(region & (1 - grown)))
    return region if enclosed > min_enclosed * int(np.count_nonzero(region)) else None


def _disc(radius: int) -> np.ndarray:
    return cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * radius + 1, 2 * radius + 1))


def _fill_holes(mask: np.ndarray) -> np.ndarray:
    """Fill every region of ``mask`` (uint8 0/1) not reachable from the border."""
    flood = mask.copy()
    h, w = mask.shape
    scratch = np.zeros((h + 2, w + 2), np.uint8)
    cv2.floodFill(flood, scratch, (0, 0), 2)  # the pad guarantees (0, 0) is outside
    return (flood != 2).astype(np.uint8)
