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

import math

import cv2
import numpy as np

from livesketch.tracking.appearance import APPEARANCE_SIZE, appearance_at, appearance_grid
from livesketch.tracking.descriptors import pixel_of, squared_distances
from livesketch.tracking.frame_cache import FrameFeatures

#: Pixel grid radius searched around each proposal on the full-resolution frame.
REFINE_RADIUS = 2


def _cut(padded: np.ndarray, shape: tuple[int, int], cx: float, cy: float,
         radius: int) -> np.ndarray:
    x = int(np.clip(np.rint(cx), 0, shape[1] - 1))
    y = int(np.clip(np.rint(cy), 0, shape[0] - 1))
    return padded[y:y + 2 * radius + 1, x:x + 2 * radius + 1].copy()


def quarter_radius(radius: int) -> int:
    """Template half size at quarter resolution for a half-resolution one of ``radius``."""
    return max(2, (radius + 1) // 2)


def make_template(feat: FrameFeatures, position: np.ndarray,
                  radius: int) -> tuple[np.ndarray, np.ndarray]:
    """Correlation templates centred at a full-res position: half and quarter resolution.

    Parameters
    ----------
    feat : FrameFeatures
        The keyframe's frame.
    position : ndarray, shape (2,)
        Full-resolution ``(x, y)``.
    radius : int
        Half size of the half-resolution template.

    Returns
    -------
    half_template : ndarray, shape (2r+1, 2r+1), float32
    quarter_template : ndarray, shape (2q+1, 2q+1), float32
        ``q = quarter_radius(r)``.
    """
    rq = quarter_radius(radius)
    half = _cut(feat.padded("half", radius), feat.half.shape, (position[0] - 0.5) / 2.0,
                (position[1] - 0.5) / 2.0, radius)
    quarter = _cut(feat.padded("quarter", rq), feat.quarter.shape,
                   (position[0] - 1.5) / 4.0, (position[1] - 1.5) / 4.0, rq)
    return half, quarter


def _best_score(region: np.ndarray, templates: list[np.ndarray]) -> np.ndarray:
    score = None
    for tmpl in templates:
        s = cv2.matchTemplate(region, tmpl, cv2.TM_CCOEFF_NORMED)
        score = s if score is None else np.maximum(score, s)
    # OpenCV's normalised correlation is finite on finite images (flat windows give 0);
    # a NaN could only come from the frame itself. patchNaNs works in place, at a tenth
    # of np.nan_to_num's cost on these small arrays (tens of thousands per pass).
    cv2.patchNaNs(score, -1.0)
    return score


def _whole_frame_score(feat: FrameFeatures, level: str,
                       templates: list[np.ndarray]) -> np.ndarray:
    """:func:`_best_score` over the whole padded ``level`` image, computed as a filter.

    ``cv2.matchTemplate``'s normalised correlation goes through the DFT and recomputes
    the frame's window sums for every template; with 7x7 templates over a whole quarter
    frame that was most of a proposal's time (0.8 ms of 1.3 ms at 854x480). Here the
    numerator is a direct correlation (``cv2.filter2D``, 0.09 ms) and the frame's
    window normalisation is computed once per frame (:meth:`FrameFeatures.window_scale`).
    Flat windows score 0 and rounding is clipped to [-1, 1], as OpenCV does; the scores
    agree with ``matchTemplate`` to 1e-3 (its DFT runs in float32). (h, w) float32.
    """
    img = feat.half if level == "half" else feat.quarter
    scale = feat.window_scale(level, templates[0].shape[0] // 2)
    score = None
    for tmpl in templates:
        centred = tmpl.astype(np.float64) - tmpl.mean(dtype=np.float64)
        norm = float(np.sqrt(np.sum(centred * centred)))
        num = cv2.filter2D(img, cv2.CV_32F, centred.astype(np.float32),
                           borderType=cv2.BORDER_REFLECT_101)
        s = cv2.multiply(num, scale, scale=1.0 / norm if norm > 0 else 0.0)
        np.clip(s, -1.0, 1.0, out=s)
        score = s if score is None else np.maximum(score, s)
    return score


def _peaks(score: np.ndarray, n: int, size: int) -> np.ndarray:
    """Flat indices of the ``n`` best local maxima (``size`` x ``size`` neighbourhoods)."""
    peaks = score >= cv2.dilate(score, np.ones((size, size), np.uint8))
    flat = np.flatnonzero(peaks)
    if len(flat) > n:
        flat = flat[np.argpartition(-score.ravel()[flat], n - 1)[:n]]
    return flat[np.argsort(-score.ravel()[flat])]


def propose(feat: FrameFeatures, templates: list[tuple[np.ndarray, np.ndarray]], n: int,
            center: np.ndarray | None = None, radius: float | None = None) -> np.ndarray:
    """Full-resolution positions of the ``n`` best local maxima of template correlation.

    Over the whole frame the search is coarse to fine: correlation at quarter resolution
    proposes ``2n`` maxima, each re-scored at half resolution within +-3 px. In a window
    (``center`` and ``radius`` given) it correlates at half resolution directly.

    Parameters
    ----------
    feat : FrameFeatures
    templates : list of (half, quarter) templates
        One pair per keyframe (:func:`make_template`); scores are maxima over them.
    n : int
    center : ndarray, shape (2,), optional
        Full-res centre of the search window.
    radius : float, optional
        Full-res half size of the window; None searches the whole frame.

    Returns
    -------
    positions : ndarray, shape (n', 2), n' <= n
        Full-resolution ``(x, y)`` of the maxima, best first.
    """
    halves = [t[0] for t in templates]
    r = halves[0].shape[0] // 2
    h, w = feat.half.shape
    if center is not None and radius is not None and np.all(np.isfinite(center)):
        hr = radius / 2.0
        cx, cy = (center[0] - 0.5) / 2.0, (center[1] - 0.5) / 2.0
        x0, x1 = int(max(0, cx - hr)), int(min(w, cx + hr + 1))
        y0, y1 = int(max(0, cy - hr)), int(min(h, cy + hr + 1))
        if x1 - x0 >= 3 and y1 - y0 >= 3:
            padded = feat.padded("half", r)
            score = _best_score(padded[y0:y1 + 2 * r, x0:x1 + 2 * r], halves)
            rows, cols = np.divmod(_peaks(score, n, 5), score.shape[1])
            return np.column_stack([2.0 * (cols + x0) + 0.5, 2.0 * (rows + y0) + 0.5])
    quarters = [t[1] for t in templates]
    score_q = _whole_frame_score(feat, "quarter", quarters)
    rows, cols = np.divmod(_peaks(score_q, 2 * n, 3), score_q.shape[1])
    found, scores = _rescore_half(feat, halves, rows, cols)
    if not len(found):
        return np.zeros((0, 2))
    order = np.argsort(-np.asarray(scores), kind="stable")
    keep = dedupe(found[order], -np.asarray(scores)[order], n, radius=2.0)
    return found[order][keep]


#: Half-resolution pixels searched on each side of a quarter-resolution peak.
_RESCORE_STEP = 3


def warm(feat: FrameFeatures, radius: int) -> FrameFeatures:
    """Compute ahead what a whole-frame :func:`propose` with half-resolution templates of
    ``radius`` reads from ``feat`` (pads and window sums), so a prefetching thread can
    prepare the next frame while this one is searched. Returns ``feat``."""
    feat.padded("half", radius + _RESCORE_STEP + 1)
    feat.window_scale("quarter", quarter_radius(radius))
    return feat


def _rescore_half(feat: FrameFeatures, halves: list[np.ndarray], rows: np.ndarray,
                  cols: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Best half-resolution correlation near each quarter-resolution peak.

    Quarter pixel (qr, qc) covers half pixels 2qr..2qr+1; the positions within
    ``_RESCORE_STEP`` of those (inside the frame) are scored. The windows of all peaks are
    cut out side by side into one strip and correlated in one ``matchTemplate`` call per
    template: one call per window (12 per point and frame) spent most of cold tracking
    in call overhead on 8x8 outputs. Each output still reads only its own window.

    Returns full-resolution positions (N, 2) and their scores (N,).
    """
    if not len(rows):
        return np.zeros((0, 2)), np.zeros(0)
    h, w = feat.half.shape
    r = halves[0].shape[0] // 2
    step = _RESCORE_STEP
    span = 2 * step + 2
    # A window may reach past the frame (the reflected pad covers r px): pad further so
    # every window is whole; the positions outside the frame are masked below.
    extra = step + 1
    padded = feat.padded("half", r + extra)
    size = span + 2 * r
    ys = 2 * rows.astype(np.int64) - step
    xs = 2 * cols.astype(np.int64) - step
    strip = np.concatenate([padded[y + extra:y + extra + size, x + extra:x + extra + size]
                            for y, x in zip(ys.tolist(), xs.tolist(), strict=True)], axis=0)
    score = None
    for tmpl in halves:
        s = cv2.matchTemplate(strip, tmpl, cv2.TM_CCOEFF_NORMED)
        score = s if score is None else np.maximum(score, s)
    cv2.patchNaNs(score, -1.0)
    # Window k's outputs are rows k*size .. k*size + span - 1 of the strip's.
    idx = (np.arange(len(ys))[:, None] * size + np.arange(span)[None, :])
    win = score[idx]  # (N, span, span)
    off = np.arange(span)
    inside = (((ys[:, None] + off) >= 0) & ((ys[:, None] + off) < h))[:, :, None] & \
        (((xs[:, None] + off) >= 0) & ((xs[:, None] + off) < w))[:, None, :]
    win = np.where(inside, win, -np.inf).reshape(len(ys), -1)
    best = np.argmax(win, axis=1)  # row-major first maximum, as cv2.minMaxLoc
    ly, lx = np.divmod(best, span)
    found = np.column_stack([2.0 * (xs + lx) + 0.5, 2.0 * (ys + ly) + 0.5])
    return found, win[np.arange(len(ys)), best].astype(np.float64)


def refine(feat: FrameFeatures | list[FrameFeatures], proposals: np.ndarray,
           owner: np.ndarray,
           kf_desc: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Snap proposals to the SIFT-distance minimum of a 5x5 pixel grid, with sub-pixel fit.

    Parameters
    ----------
    feat : FrameFeatures, or list of N of them
        The frame of the proposals, or each proposal's own frame (frames of one size):
        one call for the proposals of many frames does the numpy work once, with the
        same result per proposal as a call per frame.
    proposals : ndarray, shape (N, 2)
        Full-res positions (any point's).
    owner : ndarray, shape (N,), int
        Index into ``kf_desc`` of the point each proposal belongs to.
    kf_desc : list of ndarray, each (k_i, APPEARANCE_SIZE)
        Keyframe descriptors of each point.

    Returns
    -------
    positions : ndarray, shape (N, 2)
        Refined ``(x, y)``.
    desc : ndarray, shape (N, APPEARANCE_SIZE)
        Appearance vector at the best pixel.
    appearance : ndarray, shape (N,)
        ``min_k a(p, c_k)`` at the best pixel.
    """
    n = len(proposals)
    if n == 0:
        return np.zeros((0, 2)), np.zeros((0, APPEARANCE_SIZE), np.float32), np.zeros(0)
    shape = feat.shape if isinstance(feat, FrameFeatures) else feat[0].shape
    g = REFINE_RADIUS
    side = 2 * g + 1
    centers = pixel_of(proposals, shape)
    height, width = shape
    centers[:, 0] = np.clip(centers[:, 0], g, width - 1 - g)
    centers[:, 1] = np.clip(centers[:, 1], g, height - 1 - g)
    grid = appearance_grid(feat, centers, g).reshape(n, side * side, -1)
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
    desc = appearance_at(feat, positions)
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
    moved, fb, ok = lk_flow(prev.gray, nxt.gray, points, window, levels,
                            backward=fb_threshold is not None)
    if fb_threshold is not None:
        ok &= fb <= fb_threshold
    return moved, ok


#: Lucas-Kanade's stopping rule: 30 iterations or a step under 0.01 px.
_LK_CRITERIA = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 30, 0.01)


def lk_flow(prev_gray: np.ndarray, next_gray: np.ndarray, points: np.ndarray, window: int,
            levels: int, backward: bool = True) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pyramidal Lucas-Kanade flow of many points and its forward-backward error.

    Parameters
    ----------
    prev_gray, next_gray : ndarray, shape (H, W), uint8
    points : ndarray, shape (N, 2)
    window, levels : int
    backward : bool
        Also track the moved points back to ``prev_gray``; False leaves ``fb`` at 0.

    Returns
    -------
    moved : ndarray, shape (N, 2)
    fb : ndarray, shape (N,)
        Distance in px between a point and its backward flow's end.
    ok : ndarray of bool, shape (N,)
        The flow (and the backward flow) converged and ``moved`` lies inside the frame.
    """
    if len(points) == 0:
        return np.zeros((0, 2)), np.zeros(0), np.zeros(0, bool)
    pts = np.ascontiguousarray(points, dtype=np.float32).reshape(-1, 1, 2)
    moved, status, _ = cv2.calcOpticalFlowPyrLK(
        prev_gray, next_gray, pts, None, winSize=(window, window), maxLevel=levels,
        criteria=_LK_CRITERIA)
    ok = status.ravel() == 1
    fb = np.zeros(len(pts))
    if backward:
        back, status_b, _ = cv2.calcOpticalFlowPyrLK(
            next_gray, prev_gray, moved, None, winSize=(window, window), maxLevel=levels,
            criteria=_LK_CRITERIA)
        fb = np.linalg.norm((back - pts).reshape(-1, 2), axis=1).astype(np.float64)
        ok &= status_b.ravel() == 1
    moved = moved.reshape(-1, 2).astype(np.float64)
    height, width = next_gray.shape
    ok &= np.all(np.isfinite(moved), axis=1) & np.isfinite(fb)
    ok &= (moved[:, 0] >= 0) & (moved[:, 0] <= width - 1)
    ok &= (moved[:, 1] >= 0) & (moved[:, 1] <= height - 1)
    return moved, fb, ok


def lk_step_local(prev: FrameFeatures, nxt: FrameFeatures, point: np.ndarray, window: int,
                  levels: int, fb_threshold: float | None = None,
                  reach: int = 128) -> tuple[np.ndarray, bool]:
    """:func:`lk_step` for one point on crops of ``2*reach+1`` px around it.

    Lucas-Kanade builds image pyramids on every call; for one point (a chain re-run after
    an edit) building them on a crop instead of the whole frame is many times faster and
    gives the same flow as long as the point moves less than ``reach`` minus the
    pyramid's support (~100 px for a 21 px window over 3 levels) per frame.

    Returns ``moved`` (2,) and ``ok``.
    """
    mx, my, fb, ok = lk_flow_crop(prev.gray, nxt.gray, float(point[0]), float(point[1]),
                                  reach, window, levels, backward=fb_threshold is not None)
    if fb_threshold is not None:
        ok = ok and fb <= fb_threshold
    return np.array([mx, my]), ok


def lk_flow_crop(prev_gray: np.ndarray, next_gray: np.ndarray, x: float, y: float,
                 reach: int, window: int, levels: int,
                 backward: bool = True) -> tuple[float, float, float, bool]:
    """:func:`lk_flow_one` of ``(x, y)`` on crops of the frames, up to ``reach`` px on
    each side of the point: ``(moved_x, moved_y, fb, ok)`` in frame coordinates.

    A step leaving the crop counts as failed (``ok`` False): no trustworthy step moves
    that far.
    """
    height, width = next_gray.shape
    x0 = int(max(0, x - reach))
    y0 = int(max(0, y - reach))
    x1 = int(min(width, x + reach + 1))
    y1 = int(min(height, y + reach + 1))
    mx, my, fb, ok = lk_flow_one(prev_gray[y0:y1, x0:x1], next_gray[y0:y1, x0:x1],
                                 x - x0, y - y0, window, levels, backward=backward)
    return mx + x0, my + y0, fb, ok


def lk_flow_one(prev_gray: np.ndarray, next_gray: np.ndarray, x: float, y: float,
                window: int, levels: int,
                backward: bool = True) -> tuple[float, float, float, bool]:
    """:func:`lk_flow` of one point ``(x, y)``: ``(moved_x, moved_y, fb, ok)``, the same
    figures.

    The chains re-run after an edit and the flow tests of a moved track are hundreds of
    one-point calls on crops; ``lk_flow``'s array bookkeeping around the two OpenCV calls
    cost about 45 us of each one's 160-330 us. The crops may be views of a frame (OpenCV
    reads them by their row stride).
    """
    pts = np.array([[[x, y]]], dtype=np.float32)
    win = (window, window)
    moved, status, _ = cv2.calcOpticalFlowPyrLK(prev_gray, next_gray, pts, None,
                                                winSize=win, maxLevel=levels,
                                                criteria=_LK_CRITERIA)
    ok = int(status[0, 0]) == 1
    fb = 0.0
    if backward:
        back, status_b, _ = cv2.calcOpticalFlowPyrLK(next_gray, prev_gray, moved, None,
                                                     winSize=win, maxLevel=levels,
                                                     criteria=_LK_CRITERIA)
        # float32 as lk_flow's norm of the float32 difference.
        dx, dy = back[0, 0] - pts[0, 0]
        fb = float(np.sqrt(dx * dx + dy * dy))
        ok = ok and int(status_b[0, 0]) == 1
    mx, my = float(moved[0, 0, 0]), float(moved[0, 0, 1])
    height, width = next_gray.shape
    ok = (ok and math.isfinite(mx) and math.isfinite(my) and math.isfinite(fb)
          and 0 <= mx <= width - 1 and 0 <= my <= height - 1)
    return mx, my, fb, bool(ok)


def dedupe(positions: np.ndarray, scores: np.ndarray, limit: int,
           radius: float = 1.0) -> np.ndarray:
    """Indices of the best-scoring positions, at most ``limit``, none within ``radius`` of a
    better one. (N, 2), (N,) -> (n',) int, best first."""
    order = np.argsort(scores, kind="stable")
    order = order[np.isfinite(scores[order])]
    # Every pair's gap at once: the greedy pass below then only reads a table (a numpy
    # call per position cost more than the rest of the keyframe refresh after an edit).
    diff = positions[:, None, :] - positions[None, :, :]
    close = (np.sum(diff * diff, axis=-1) < radius * radius).tolist()
    keep: list[int] = []
    for i in order.tolist():
        row = close[i]
        if any(row[k] for k in keep):
            continue
        keep.append(i)
        if len(keep) >= limit:
            break
    return np.asarray(keep, dtype=np.int64)
