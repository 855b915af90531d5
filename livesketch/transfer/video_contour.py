"""The outline of the moving object on the reference frame (GrabCut from the control points).

Paper, "Control Point Transfer": GrabCut (Rother et al. 2004) initialised with the bounding
box of the tracking points; the points are spread over the whole object (requirement R1),
so the box grown by a margin covers it. The points themselves are also given to GrabCut as
sure-foreground seeds: they were clicked on the object, and seeds stop GrabCut from
dropping a thin part (a wing, a leg) that carries a point. When GrabCut finds no object
(flat colours, object filling the box) the outline falls back to the grown convex hull of
the points, and the result says so, so the user knows to draw the outline instead.

Given the frame next to the reference, the outline also uses motion
(:mod:`livesketch.transfer.motion_seeds`): inside the box, pixels that move with the
background start as sure background and pixels that move with the points as probably
object, instead of the points' hull. Colour alone cannot separate an object from
look-alike surroundings (a black swan from its dark reflection, a dancer from the crowd
behind her); motion can.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from scipy.sparse.csgraph import minimum_spanning_tree
from scipy.spatial.distance import cdist

from livesketch.core.errors import TransferError
from livesketch.transfer.contour_sampling import as_closed_contour
from livesketch.transfer.motion_seeds import motion_masks


@dataclass
class ObjectContour:
    """An object outline on a video frame.

    Attributes
    ----------
    contour : ndarray, shape (n, 2)
        Closed outline, (x, y) video pixels.
    mask : ndarray of bool, shape (H, W)
        The object region the outline bounds (filled outline for a fallback or a drawn
        outline).
    fallback : bool
        True when segmentation found no object and the outline is the points' grown hull.
    message : str
        Plain words on how the outline was made (shown to the user).
    """

    contour: np.ndarray
    mask: np.ndarray
    fallback: bool
    message: str


def check_points_in_frame(points: np.ndarray, width: int, height: int) -> np.ndarray:
    """Validate control points against a frame of ``width`` x ``height`` pixels.

    Parameters
    ----------
    points : array_like, shape (P, 2)

    Returns
    -------
    ndarray, shape (P, 2), float64

    Raises
    ------
    TransferError
        When there are no points, a coordinate is not finite, or a point lies outside.
    """
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if len(pts) == 0:
        raise TransferError("there are no control points on the reference frame")
    bad = ~np.all(np.isfinite(pts), axis=1)
    if bad.any():
        raise TransferError(f"control point {int(np.argmax(bad)) + 1} has no valid position")
    # Pixel centres run from 0 to W-1; allow the half pixel around them.
    outside = (
        (pts[:, 0] < -0.5) | (pts[:, 0] > width - 0.5)
        | (pts[:, 1] < -0.5) | (pts[:, 1] > height - 0.5)
    )
    if outside.any():
        i = int(np.argmax(outside))
        x, y = pts[i]
        raise TransferError(
            f"control point {i + 1} at ({x:.1f}, {y:.1f}) lies outside the video frame "
            f"({width} x {height} pixels)"
        )
    return pts


def video_object_contour(
    frame_rgb: np.ndarray,
    points: np.ndarray,
    margin: float = 0.15,
    iterations: int = 5,
    seed_radius: float | None = None,
    min_area_fraction: float = 0.02,
    hull_margin: float = 0.1,
    neighbour_frame: np.ndarray | None = None,
) -> ObjectContour:
    """Segment the object that carries the control points and return its outline.

    Parameters
    ----------
    frame_rgb : ndarray of uint8, shape (H, W, 3)
        The reference frame, RGB.
    points : ndarray, shape (P, 2)
        Control points on that frame, (x, y) pixels, all inside the frame.
    margin : float
        The points' bounding box is grown by this fraction of its size on every side
        (at least 10 pixels) before GrabCut, so the box covers the object.
    iterations : int
        GrabCut iterations.
    seed_radius : float, optional
        Radius in pixels of the sure-foreground disc at each point; defaults to 1% of the
        frame's smaller side (at least 2). 0 disables seeding.
    min_area_fraction : float
        A segmentation smaller than this fraction of the grown box counts as no object
        (and so does one covering more than 95% of it: nothing was separated).
    hull_margin : float
        The points' convex hull, grown by this fraction of their spread, starts as
        "probably object"; the rest of the box as "probably background".
    neighbour_frame : ndarray of uint8, shape (H, W, 3), optional
        The video frame right after the reference frame (or before it, when the
        reference is the last). With it, pixels moving with the background are sure
        background and, within the hull, only pixels moving with the points start as
        "probably object". Ignored when its size differs or the points do not move
        against the background.

    Returns
    -------
    ObjectContour

    Raises
    ------
    TransferError
        On a frame that is not an RGB image or points outside it.
    """
    frame = np.asarray(frame_rgb)
    if frame.ndim != 3 or frame.shape[2] != 3 or frame.shape[0] < 2 or frame.shape[1] < 2:
        raise TransferError(f"the reference frame must be an RGB image, got shape {frame.shape}")
    h, w = frame.shape[:2]
    pts = check_points_in_frame(points, w, h)
    x0, y0, x1, y1 = _grown_box(pts, margin, w, h)
    radius = max(2.0, 0.01 * min(h, w)) if seed_radius is None else float(seed_radius)

    # Inside the box everything is "probably background" except the points' grown hull,
    # "probably object": the colour models then start from the object's own colours
    # instead of the whole box's (which matters when background fills the box's corners).
    box = np.zeros((h, w), dtype=bool)
    box[y0:y1 + 1, x0:x1 + 1] = True
    mask = np.full((h, w), cv2.GC_BGD, dtype=np.uint8)
    mask[box] = cv2.GC_PR_BGD
    hull_region = box & polygon_mask(points_hull(pts, hull_margin, w, h), w, h)
    motion = None
    if neighbour_frame is not None:
        motion = motion_masks(frame, neighbour_frame, pts, (x0, y0, x1, y1))
    if motion is None:
        mask[hull_region] = cv2.GC_PR_FGD
    else:
        object_like, background_like = motion
        mask[hull_region & object_like] = cv2.GC_PR_FGD
        mask[background_like] = cv2.GC_BGD
    if radius > 0:
        for x, y in np.round(pts).astype(int):
            cv2.circle(mask, (int(x), int(y)), int(round(radius)), cv2.GC_FGD, -1)
    mask_seeds = (mask == cv2.GC_FGD).astype(np.uint8)
    image = np.ascontiguousarray(frame[..., ::-1], dtype=np.uint8)  # OpenCV wants BGR
    bgd = np.zeros((1, 65), np.float64)
    fgd = np.zeros((1, 65), np.float64)
    box_area = (x1 - x0 + 1) * (y1 - y0 + 1)
    # GrabCut seeds its colour models with k-means on OpenCV's global generator; fixing
    # it makes the same clicks give the same outline every time.
    cv2.setRNGSeed(0)
    try:
        cv2.grabCut(image, mask, None, bgd, fgd, int(iterations), cv2.GC_INIT_WITH_MASK)
        fg = (mask == cv2.GC_FGD) | (mask == cv2.GC_PR_FGD)
    except cv2.error:
        # GrabCut needs both a background and a foreground sample; without them it has
        # found nothing to separate.
        fg = np.zeros((h, w), dtype=bool)
    region = _seeded_region(fg, pts, max(radius, 2.0))
    # What GrabCut added to the seeds it was given; only that is evidence of an object
    # (on a flat image it returns the seed discs and nothing else).
    found = int(np.count_nonzero(region & fg & (mask_seeds == 0)))

    contour = _largest_outer_contour(region)
    area = 0.0 if contour is None else float(cv2.contourArea(contour.astype(np.float32)))
    # A result filling (nearly) the whole box means GrabCut separated nothing.
    if (
        contour is None
        or found < min_area_fraction * box_area
        or area > 0.95 * box_area
    ):
        hull = points_hull(pts, margin, w, h)
        return ObjectContour(
            contour=hull,
            mask=polygon_mask(hull, w, h),
            fallback=True,
            message=(
                "GrabCut found no object around the control points; using the points' "
                "outline grown by a margin instead. Draw the object's outline for a "
                "better match."
            ),
        )
    filled = np.zeros((h, w), np.uint8)
    cv2.drawContours(filled, [contour.astype(np.int32)[:, None, :]], -1, 1, -1)
    return ObjectContour(
        contour=contour,
        mask=filled.astype(bool),
        fallback=False,
        message=(
            f"object outline found by GrabCut{' and motion' if motion is not None else ''} "
            f"({len(contour)} points, {area:.0f} px²)"
        ),
    )


def drawn_contour(outline: np.ndarray, width: int, height: int) -> ObjectContour:
    """Use an outline the user drew instead of the segmentation.

    Parameters
    ----------
    outline : array_like, shape (n, 2)
        Closed outline on the reference frame, (x, y) pixels.
    width, height : int
        Frame size.

    Returns
    -------
    ObjectContour
    """
    pts = as_closed_contour(outline, "drawn outline")
    return ObjectContour(
        contour=pts,
        mask=polygon_mask(pts, width, height),
        fallback=False,
        message=f"outline drawn by the user ({len(pts)} points)",
    )


def points_hull(points: np.ndarray, margin: float, width: int, height: int) -> np.ndarray:
    """Convex hull of the points grown by a margin, clipped to the frame.

    Each point is replaced by a disc of radius ``margin`` x the points' spread (at least
    10 pixels), so one or two points still give a proper region.

    Returns
    -------
    ndarray, shape (n, 2)
        Closed outline in pixels.
    """
    spread = float(np.max(np.ptp(points, axis=0))) if len(points) > 1 else 0.0
    radius = max(10.0, margin * spread)
    angles = np.linspace(0.0, 2.0 * np.pi, 24, endpoint=False)
    ring = radius * np.column_stack([np.cos(angles), np.sin(angles)])
    cloud = (points[:, None, :] + ring[None, :, :]).reshape(-1, 2)
    cloud[:, 0] = np.clip(cloud[:, 0], 0, width - 1)
    cloud[:, 1] = np.clip(cloud[:, 1], 0, height - 1)
    return cv2.convexHull(cloud.astype(np.float32))[:, 0, :].astype(np.float64)


def polygon_mask(polygon: np.ndarray, width: int, height: int) -> np.ndarray:
    """Filled polygon (n, 2) as a boolean (height, width) mask."""
    out = np.zeros((height, width), np.uint8)
    cv2.fillPoly(out, [np.round(polygon).astype(np.int32)[:, None, :]], 1)
    return out.astype(bool)


def _grown_box(pts: np.ndarray, margin: float, w: int, h: int) -> tuple[int, int, int, int]:
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    grow = np.maximum(margin * (hi - lo), 10.0)
    x0, y0 = np.floor(lo - grow).astype(int)
    x1, y1 = np.ceil(hi + grow).astype(int)
    return max(0, x0), max(0, y0), min(w - 1, x1), min(h - 1, y1)


def _seeded_region(fg: np.ndarray, pts: np.ndarray, bridge: float) -> np.ndarray:
    """The parts of a segmentation that carry control points, joined into one region.

    A clutter blob elsewhere in the box can be larger than the object, so the parts kept
    are those holding a point; parts cut apart by a thin occluder or a narrow joint (a
    leg behind a fence) are bridged along the points' minimum spanning tree, so every
    control point ends up inside the one outline.
    """
    n_parts, labels = cv2.connectedComponents(fg.astype(np.uint8), connectivity=8)
    if n_parts <= 1:
        return fg
    ij = np.round(pts).astype(int)
    ij[:, 0] = np.clip(ij[:, 0], 0, fg.shape[1] - 1)
    ij[:, 1] = np.clip(ij[:, 1], 0, fg.shape[0] - 1)
    part_of = labels[ij[:, 1], ij[:, 0]]
    seeded = np.setdiff1d(part_of, [0])
    if len(seeded) == 0:
        return np.zeros_like(fg)
    keep = np.isin(labels, seeded).astype(np.uint8)
    if len(seeded) > 1:
        tree = minimum_spanning_tree(cdist(pts, pts)).tocoo()
        thickness = max(1, int(round(2 * bridge)))
        for a, b in zip(tree.row, tree.col, strict=True):
            if part_of[a] != part_of[b]:
                cv2.line(keep, tuple(map(int, ij[a])), tuple(map(int, ij[b])), 1, thickness)
    return keep.astype(bool)


def _largest_outer_contour(mask: np.ndarray) -> np.ndarray | None:
    """Largest outer boundary of a boolean mask, (n, 2) pixel coordinates, or None."""
    if not mask.any():
        return None
    contours, _ = cv2.findContours(
        mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE
    )
    if not contours:
        return None
    best = max(contours, key=cv2.contourArea)
    if len(best) < 3:
        return None
    return best[:, 0, :].astype(np.float64)
