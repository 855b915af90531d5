"""Which pixels move with the control points and which move with the background.

GrabCut on one frame separates colours; where the object and its surroundings share
colours (a black swan and its dark reflection, a dancer in front of a crowd) it cannot
tell them apart. The next frame can: the object moves against its surroundings. This
module turns the dense optical flow between the reference frame and a neighbouring frame
into two masks for GrabCut's initial labels:

- *background-like*: the flow agrees with the background's flow (within ``tolerance``
  pixels) and clearly disagrees with the flow at the nearest control point;
- *object-like*: the flow is closer to the nearest control point's flow than to the
  background's, and departs from the background's.

The background's flow inside the object's box is not one global camera model: nearer
ground moves differently from far hills (parallax), so a homography fitted outside the
box mispredicts the ground at the object's feet. The flow outside the box is instead
filled smoothly into the box (inpainting each flow component), so every pixel is compared
with the background right around it.
"""

from __future__ import annotations

import cv2
import numpy as np

# Flow is smooth; the background fill runs on a quarter-resolution copy (16x fewer pixels).
_FILL_STEP = 4


def motion_masks(
    frame_rgb: np.ndarray,
    neighbour_rgb: np.ndarray,
    points: np.ndarray,
    box: tuple[int, int, int, int],
    tolerance: float = 0.75,
    separation: float = 2.0,
) -> tuple[np.ndarray, np.ndarray] | None:
    """Object-like and background-like pixels from the motion to a neighbouring frame.

    Parameters
    ----------
    frame_rgb : ndarray of uint8, shape (H, W, 3)
        The reference frame.
    neighbour_rgb : ndarray of uint8, shape (H, W, 3)
        A frame next to it (the one after, or before when the reference is the last).
    points : ndarray, shape (P, 2)
        Control points on the reference frame, (x, y) pixels, inside it.
    box : (x0, y0, x1, y1)
        The object's grown box (inclusive pixel bounds); the flow outside it is taken as
        the background's.
    tolerance : float
        Flow differences below this many pixels count as "moves the same".
    separation : float
        A pixel is background-like only when its flow differs from the nearest point's
        by more than ``separation`` x its difference from the background plus
        ``tolerance``.

    Returns
    -------
    (object_like, background_like) : two ndarrays of bool, shape (H, W), or None
        None when the frames differ in size or the points do not move against the
        background (a still object gives no motion evidence).
    """
    frame = np.asarray(frame_rgb)
    other = np.asarray(neighbour_rgb)
    if other.shape != frame.shape:
        return None
    h, w = frame.shape[:2]
    g0 = cv2.cvtColor(np.ascontiguousarray(frame, dtype=np.uint8), cv2.COLOR_RGB2GRAY)
    g1 = cv2.cvtColor(np.ascontiguousarray(other, dtype=np.uint8), cv2.COLOR_RGB2GRAY)
    flow = cv2.DISOpticalFlow_create(cv2.DISOPTICAL_FLOW_PRESET_MEDIUM).calc(g0, g1, None)

    x0, y0, x1, y1 = box
    hs, ws = max(1, h // _FILL_STEP), max(1, w // _FILL_STEP)
    small = cv2.resize(flow, (ws, hs), interpolation=cv2.INTER_AREA)
    unknown = np.zeros((hs, ws), np.uint8)
    unknown[y0 // _FILL_STEP:y1 // _FILL_STEP + 1, x0 // _FILL_STEP:x1 // _FILL_STEP + 1] = 1
    if unknown.all():
        # The box is the whole frame: no background is seen to compare with.
        return None
    filled = np.stack(
        [cv2.inpaint(np.ascontiguousarray(small[..., i]), unknown, 5, cv2.INPAINT_TELEA)
         for i in range(2)], axis=-1,
    )
    background = cv2.resize(filled, (w, h), interpolation=cv2.INTER_LINEAR)
    off_background = np.linalg.norm(flow - background, axis=-1)

    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    ij = np.clip(np.round(pts).astype(int), 0, [w - 1, h - 1])
    if np.median(off_background[ij[:, 1], ij[:, 0]]) <= 2.0 * tolerance:
        return None
    # Each pixel against the flow of its nearest control point (the object may bend, so
    # one object-wide motion would not fit).
    nearest = _nearest_point_labels(pts, w, h)
    off_points = np.linalg.norm(flow - flow[ij[:, 1], ij[:, 0]][nearest], axis=-1)
    in_box = np.zeros((h, w), dtype=bool)
    in_box[y0:y1 + 1, x0:x1 + 1] = True
    object_like = in_box & (off_points < off_background) & (off_background > tolerance)
    background_like = (
        in_box & (off_background < tolerance)
        & (off_points > separation * off_background + tolerance)
    )
    return object_like, background_like


def _nearest_point_labels(points: np.ndarray, width: int, height: int) -> np.ndarray:
    """Index (H, W) of the nearest point to every pixel (a discrete Voronoi diagram)."""
    seeds = np.ones((height, width), np.uint8)
    ij = np.clip(np.round(points).astype(int), 0, [width - 1, height - 1])
    seeds[ij[:, 1], ij[:, 0]] = 0
    # Each zero pixel gets its own label; map labels back to point indices (two points
    # on one pixel share it, and either is right).
    _, labels = cv2.distanceTransformWithLabels(
        seeds, cv2.DIST_L2, 5, labelType=cv2.DIST_LABEL_PIXEL
    )
    index = np.zeros(labels.max() + 1, dtype=np.int64)
    index[labels[ij[:, 1], ij[:, 0]]] = np.arange(len(points))
    return index[labels]
