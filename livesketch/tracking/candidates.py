"""Candidate positions of a point on one frame.

Two sources, as the paper asks ("positions with small appearance deviation from the
keyframes" plus "the positions a local tracker predicts"):

- appearance search: normalised cross-correlation of small half-resolution templates cut
  at the point's keyframes proposes local maxima over the whole frame (or a wide window),
  so a point that reappears after an occlusion is found again; each proposal is then
  re-ranked and refined on the full-resolution frame by the SIFT distance to the
  keyframes' descriptors over a 5x5 pixel grid, with a parabola fit through the best
  pixel and its neighbours for sub-pixel precision;
- local tracker: pyramidal Lucas-Kanade steps from the previous frame (chains from each
  keyframe, and the previous frame's best candidates).
"""

from __future__ import annotations

import cv2
import numpy as np

from livesketch.tracking.descriptors import (
    descriptor_grid,
    descriptors_at,
    pixel_of,
    squared_distances,
)
from livesketch.tracking.frame_cache import FrameFeatures

#: Pixel grid radius searched around each proposal on the full-resolution frame.
REFINE_RADIUS = 2


def make_template(half: np.ndarray, position: np.ndarray, radius: int) -> np.ndarray:
    """The half-resolution patch of side ``2*radius+1`` centred at a full-res position.

    Parameters
    ----------
    half : ndarray, shape (h, w), float32
    position : ndarray, shape (2,)
        Full-resolution ``(x, y)``.
    radius : int

    Returns
    -------
    template : ndarray, shape (2r+1, 2r+1), float32
    """
    padded = cv2.copyMakeBorder(half, radius, radius, radius, radius, cv2.BORDER_REFLECT_101)
    cx = int(np.clip(np.rint((position[0] - 0.5) / 2.0), 0, half.shape[1] - 1))
    cy = int(np.clip(np.rint((position[1] - 0.5) / 2.0), 0, half.shape[0] - 1))
    return padded[cy:cy + 2 * radius + 1, cx:cx + 2 * radius + 1].copy()


def propose(half: np.ndarray, templates: list[np.ndarray], n: int,
            center: np.ndarray | None = None, radius: float | None = None) -> np.ndarray:
    """Full-resolution positions of the ``n`` best local maxima of template correlation.

    Parameters
    ----------
    half : ndarray, shape (h, w), float32
        The half-resolution frame.
    templates : list of ndarray, each (2r+1, 2r+1)
        One per keyframe; the score is the best correlation over them.
    n : int
    center : ndarray, shape (2,), optional
        Full-res centre of the search window; the whole frame when None (or no radius).
    radius : float, optional
        Full-res half size of the window.

    Returns
    -------
    positions : ndarray, shape (n', 2), n' <= n
        Full-resolution ``(x, y)`` of the maxima, best first.
    """
    r = templates[0].shape[0] // 2
    h, w = half.shape
    x0, y0, x1, y1 = 0, 0, w, h
    if center is not None and radius is not None and np.all(np.isfinite(center)):
        hr = radius / 2.0
        cx, cy = (center[0] - 0.5) / 2.0, (center[1] - 0.5) / 2.0
        x0, x1 = int(max(0, cx - hr)), int(min(w, cx + hr + 1))
        y0, y1 = int(max(0, cy - hr)), int(min(h, cy + hr + 1))
        if x1 - x0 < 3 or y1 - y0 < 3:
            x0, y0, x1, y1 = 0, 0, w, h
    region = cv2.copyMakeBorder(half, r, r, r, r, cv2.BORDER_REFLECT_101)[y0:y1 + 2 * r,
                                                                          x0:x1 + 2 * r]
    score = None
    for tmpl in templates:
        s = cv2.matchTemplate(region, tmpl, cv2.TM_CCOEFF_NORMED)
        score = s if score is None else np.maximum(score, s)
    score = np.nan_to_num(score, nan=-1.0, posinf=-1.0, neginf=-1.0)
    peaks = score >= cv2.dilate(score, np.ones((5, 5), np.uint8))
    flat = np.flatnonzero(peaks)
    if len(flat) > n:
        flat = flat[np.argpartition(-score.ravel()[flat], n - 1)[:n]]
    flat = flat[np.argsort(-score.ravel()[flat])]
    rows, cols = np.divmod(flat, score.shape[1])
    return np.column_stack([2.0 * (cols + x0) + 0.5, 2.0 * (rows + y0) + 0.5])


def refine(feat: FrameFeatures, proposals: np.ndarray, owner: np.ndarray,
           kf_desc: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Snap proposals to the SIFT-distance minimum of a 5x5 pixel grid, with sub-pixel fit.

    Parameters
    ----------
    feat : FrameFeatures
    proposals : ndarray, shape (N, 2)
        Full-res positions (any point's).
    owner : ndarray, shape (N,), int
        Index into ``kf_desc`` of the point each proposal belongs to.
    kf_desc : list of ndarray, each (k_i, 128)
        Keyframe descriptors of each point.

    Returns
    -------
    positions : ndarray, shape (N, 2)
        Refined ``(x, y)``.
    desc : ndarray, shape (N, 128)
        Descriptor at the best pixel.
    appearance : ndarray, shape (N,)
        ``min_k a(p, c_k)`` at the best pixel.
    """
    n = len(proposals)
    if n == 0:
        return np.zeros((0, 2)), np.zeros((0, 128), np.float32), np.zeros(0)
    g = REFINE_RADIUS
    side = 2 * g + 1
    centers = pixel_of(proposals, feat.shape)
    height, width = feat.shape
    centers[:, 0] = np.clip(centers[:, 0], g, width - 1 - g)
    centers[:, 1] = np.clip(centers[:, 1], g, height - 1 - g)
    grid = descriptor_grid(feat.blurred, feat.shape, centers, g).reshape(n, side * side, -1)
    dist = np.empty((n, side * side))
    for i in np.unique(owner):
        sel = owner == i
        dist[sel] = squared_distances(grid[sel], kf_desc[i]).min(axis=-1)
    best = np.argmin(dist, axis=1)
    by, bx = np.divmod(best, side)
    surface = dist.reshape(n, side, side)
    rows = np.arange(n)

    def vertex(minus, mid, plus):
        # Parabola through three samples; the offset of its vertex, kept within half a pixel.
        curv = minus - 2.0 * mid + plus
        with np.errstate(divide="ignore", invalid="ignore"):
            off = np.where(curv > 1e-12, 0.5 * (minus - plus) / curv, 0.0)
        return np.clip(off, -0.5, 0.5)

    inner_x = (bx > 0) & (bx < side - 1)
    inner_y = (by > 0) & (by < side - 1)
    bxm, bxp = np.clip(bx - 1, 0, side - 1), np.clip(bx + 1, 0, side - 1)
    bym, byp = np.clip(by - 1, 0, side - 1), np.clip(by + 1, 0, side - 1)
    off_x = np.where(inner_x, vertex(surface[rows, by, bxm], surface[rows, by, bx],
                                     surface[rows, by, bxp]), 0.0)
    off_y = np.where(inner_y, vertex(surface[rows, bym, bx], surface[rows, by, bx],
                                     surface[rows, byp, bx]), 0.0)
    positions = np.column_stack([centers[:, 0] + bx - g + off_x,
                                 centers[:, 1] + by - g + off_y]).astype(np.float64)
    # Descriptor and appearance at the sub-pixel vertex itself.
    desc = descriptors_at(feat.blurred, feat.shape, positions)
    appearance = np.empty(n)
    for i in np.unique(owner):
        sel = owner == i
        appearance[sel] = squared_distances(desc[sel], kf_desc[i]).min(axis=-1)
    return positions, desc, appearance


def lk_step(prev: FrameFeatures, nxt: FrameFeatures, points: np.ndarray, window: int,
            levels: int, fb_threshold: float | None = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """One pyramidal Lucas-Kanade step for many points, with a forward-backward check.

    Parameters
    ----------
    prev, nxt : FrameFeatures
    points : ndarray, shape (N, 2)
    window, levels : int
    fb_threshold : float or None
        A step whose backward flow does not return within this many pixels of the start
        is rejected: that is how a point being covered (or dragged along by an occluder's
        edge) shows, and such a step must not become a candidate.

    Returns
    -------
    moved : ndarray, shape (N, 2)
    ok : ndarray of bool, shape (N,)
        False where the flow failed, was inconsistent or left the frame.
    """
    if len(points) == 0:
        return np.zeros((0, 2)), np.zeros(0, bool)
    pts = np.ascontiguousarray(points, dtype=np.float32).reshape(-1, 1, 2)
    crit = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 30, 0.01)
    moved, status, _ = cv2.calcOpticalFlowPyrLK(
        prev.gray, nxt.gray, pts, None, winSize=(window, window), maxLevel=levels,
        criteria=crit)
    ok = status.ravel() == 1
    if fb_threshold is not None:
        back, status_b, _ = cv2.calcOpticalFlowPyrLK(
            nxt.gray, prev.gray, moved, None, winSize=(window, window), maxLevel=levels,
            criteria=crit)
        fb = np.linalg.norm((back - pts).reshape(-1, 2), axis=1)
        ok &= (status_b.ravel() == 1) & (fb <= fb_threshold)
    moved = moved.reshape(-1, 2).astype(np.float64)
    height, width = nxt.shape
    ok &= np.all(np.isfinite(moved), axis=1)
    ok &= (moved[:, 0] >= 0) & (moved[:, 0] <= width - 1)
    ok &= (moved[:, 1] >= 0) & (moved[:, 1] <= height - 1)
    return moved, ok


def dedupe(positions: np.ndarray, scores: np.ndarray, limit: int,
           radius: float = 1.0) -> np.ndarray:
    """Indices of the best-scoring positions, at most ``limit``, none within ``radius`` of a
    better one. (N, 2), (N,) -> (n',) int, best first."""
    order = np.argsort(scores, kind="stable")
    keep: list[int] = []
    for i in order:
        if not np.isfinite(scores[i]):
            continue
        if keep:
            gap = np.sum((positions[keep] - positions[i]) ** 2, axis=1)
            if np.any(gap < radius * radius):
                continue
        keep.append(int(i))
        if len(keep) >= limit:
            break
    return np.asarray(keep, dtype=np.int64)
