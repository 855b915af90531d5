"""Whether a clicked point can be tracked: the Shi-Tomasi test (an addition to the paper).

The paper leaves the choice of control points to the user and asks that they be "easy
to track in the video, such as image corners, which have large appearance dissimilarity
from their neighborhood" (R3), and names "smooth image regions" as where the system
fails. Nothing in its interface tells the user that a click landed on such a region, and
a novice cannot see it: a point on an even patch (velvet, a wall, clear sky) looks as
good as any until the tracks drift several seconds later. Shi & Tomasi ("Good Features
to Track", CVPR 1994) give the test: a window can be tracked when both eigenvalues of its
gradient structure tensor are large, since the smaller one bounds how well Lucas-Kanade
can place the window along its weakest direction. OpenCV's ``goodFeaturesToTrack`` keeps
corners whose smaller eigenvalue is at least ``qualityLevel`` times the frame's strongest
one, 0.01 in its documentation's examples; a point below that is one no feature
detector would have chosen.

Measured with the Lucas-Kanade window of the tracker (21 px) on frame 0: the eight
clicks of the benchmark's heart-on-pillow pair, on the pillow's even velvet, score
0.000-0.012 of the frame's strongest corner (6 of 8 below 0.01) and are lost by every
tracker tried (ours: no point verified after frame 17; OpenCV's KLT: tracks cross on
127 of 147 frames); the fish example's 8 points score 0.033-1.0. Of the 100 points the
transfer benchmark spreads over five DAVIS masks on frame 0 (farthest-point sampling,
blind to texture), 5 score below 0.01 (one on dance-twirl, four on libby); the tracking
benchmark's 100 points, picked by ``goodFeaturesToTrack`` inside the masks, have none
below.
"""

from __future__ import annotations

from collections.abc import Callable

import cv2
import numpy as np

#: A point whose smaller structure-tensor eigenvalue is below this fraction of the
#: frame's strongest corner is on a smooth patch (OpenCV's customary ``qualityLevel``).
SMOOTH_BELOW = 0.01
#: Sobel aperture of the gradients (OpenCV's ``cornerMinEigenVal`` default).
SOBEL_APERTURE = 3


def texture_strength(gray: np.ndarray, points: np.ndarray, window: int = 21) -> np.ndarray:
    """Shi-Tomasi strength of each point's window, relative to the frame's strongest.

    Parameters
    ----------
    gray : ndarray, shape (H, W), uint8 or float
        The frame the points were clicked on.
    points : ndarray, shape (N, 2)
        ``(x, y)`` positions in pixels; each is read at its nearest pixel, clamped into
        the frame.
    window : int
        Side of the window in px (the tracker's Lucas-Kanade window).

    Returns
    -------
    strength : ndarray, shape (N,)
        The smaller eigenvalue of the gradient structure tensor over the window
        around each point, divided by the largest such value anywhere in the frame: 1 at
        the frame's best corner, 0 on a flat patch; all 0 on a frame with no gradient.
    """
    gray = np.asarray(gray)
    if gray.ndim != 2 or gray.size == 0:
        raise ValueError(f"expected a grey (H, W) frame, got shape {gray.shape}")
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    src = gray.astype(np.float32) if gray.dtype != np.uint8 else gray
    eig = cv2.cornerMinEigenVal(src, int(window), SOBEL_APERTURE)
    strongest = float(eig.max())
    if len(points) == 0:
        return np.zeros(0)
    h, w = gray.shape
    cols = np.clip(np.rint(points[:, 0]).astype(int), 0, w - 1)
    rows = np.clip(np.rint(points[:, 1]).astype(int), 0, h - 1)
    if strongest <= 0.0:
        return np.zeros(len(points))
    return np.maximum(eig[rows, cols].astype(np.float64), 0.0) / strongest


def smooth_points(gray: np.ndarray, points: np.ndarray, window: int = 21) -> np.ndarray:
    """Which points lie on a patch too even to track (see the module docstring).

    Parameters
    ----------
    gray : ndarray, shape (H, W)
    points : ndarray, shape (N, 2)
    window : int

    Returns
    -------
    smooth : ndarray of bool, shape (N,)
        ``texture_strength < SMOOTH_BELOW``.
    """
    return texture_strength(gray, points, window) < SMOOTH_BELOW


def smooth_hint(labels: list[str]) -> str:
    """The words a user is shown for points on smooth patches (empty list: "")."""
    if not labels:
        return ""
    which = (f"Point {labels[0]} sits on a smooth, even patch" if len(labels) == 1
             else f"Points {', '.join(labels)} sit on smooth, even patches")
    return (f"{which} of the video, where trackers lose their way; a corner or a "
            "textured spot of the object nearby tracks better.")


def smooth_keyframes(gray: Callable[[int], np.ndarray],
                     keyframes: dict[int, dict[int, tuple[float, float]]],
                     window: int = 21) -> list[int]:
    """Ids of the points with a keyframe on a smooth patch, in the order given.

    Parameters
    ----------
    gray : callable ``frame -> ndarray (H, W)``
        The grey frame of a frame index (each frame with keyframes is read once).
    keyframes : dict
        ``{point_id: {frame: (x, y)}}``.
    window : int

    Returns
    -------
    ids : list of int
    """
    by_frame: dict[int, list[tuple[int, float, float]]] = {}
    for pid, keys in keyframes.items():
        for frame, (x, y) in keys.items():
            by_frame.setdefault(int(frame), []).append((pid, float(x), float(y)))
    flagged: set[int] = set()
    for frame, entries in sorted(by_frame.items()):
        xy = np.array([(x, y) for _, x, y in entries])
        for (pid, _, _), smooth in zip(entries, smooth_points(gray(frame), xy, window),
                                       strict=True):
            if smooth:
                flagged.add(pid)
    return [pid for pid in keyframes if pid in flagged]
