"""Frames on which the control points' motion folds over itself.

A drawing can follow its control points only while they keep their arrangement: when one
point crosses the line through two of its neighbours (a track jumped to another part of a
textureless object, or the object folded in front of the camera), every deformation of
the drawing that meets the targets must fold too, and the animated strokes tangle. This
module finds such frames from the targets alone, so the pipeline can say which points
and frames to check instead of showing a scribble.

The arrangement is the Delaunay triangulation of the points on the reference frame; a
frame folds where one of its triangles has turned over (its signed area changed sign).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import Delaunay, QhullError

from livesketch.core.errors import TransferError

#: Reference triangles whose height over their longest side is below this fraction of
#: that side are ignored. On the bundled fish, whose tracks are exact, the belly's
#: mouth / pectoral fin / lower tail lobe triangle (ratio 0.012) turns over with every
#: tail beat; every other triangle of it is above 0.03, and points that really cross
#: (a swap, a track jumping across the object) turn fat triangles over.
THIN_RATIO = 0.03


@dataclass
class FoldReport:
    """Where the control points' arrangement turns over.

    Attributes
    ----------
    folded : ndarray of bool, shape (T,)
        True on frames where at least one reference triangle of points has turned over.
    triangles : ndarray of int, shape (K, 3)
        The reference triangulation (point indices).
    turned : ndarray of bool, shape (T, K)
        Which triangle is turned over on which frame.
    """

    folded: np.ndarray
    triangles: np.ndarray
    turned: np.ndarray

    @property
    def n_folded(self) -> int:
        return int(np.count_nonzero(self.folded))

    def points_involved(self) -> np.ndarray:
        """Indices of the points in any turned-over triangle, sorted."""
        hit = self.turned.any(axis=0)
        return np.unique(self.triangles[hit]) if hit.any() else np.zeros(0, dtype=np.int64)


def fold_report(positions: np.ndarray, ref_frame: int = 0) -> FoldReport:
    """Find the frames on which the points' arrangement folds over.

    Parameters
    ----------
    positions : ndarray, shape (T, P, 2)
        Point positions per frame (video tracks or sketch targets: a similarity between
        the two does not change the answer).
    ref_frame : int
        The frame whose arrangement counts as unfolded.

    Returns
    -------
    FoldReport
        Without a triangulation (fewer than three points, or all on one line) nothing can
        fold and every frame is reported unfolded.

    Raises
    ------
    TransferError
        On a shape that is not (T, P, 2), non-finite positions or a reference frame
        outside the motion.
    """
    pos = np.asarray(positions, dtype=np.float64)
    if pos.ndim != 3 or pos.shape[2] != 2 or pos.shape[0] == 0:
        raise TransferError(f"positions must have shape (frames, points, 2), got {pos.shape}")
    if not np.all(np.isfinite(pos)):
        raise TransferError("a track has missing (non-numeric) positions")
    if not 0 <= ref_frame < len(pos):
        raise TransferError(
            f"reference frame {ref_frame} is outside the motion (0..{len(pos) - 1})"
        )
    n_frames, n_points = pos.shape[:2]
    empty = FoldReport(np.zeros(n_frames, bool), np.zeros((0, 3), np.int64),
                       np.zeros((n_frames, 0), bool))
    if n_points < 3:
        return empty
    ref = pos[ref_frame]
    try:
        tri = Delaunay(ref).simplices.astype(np.int64)
    except QhullError:
        return empty  # collinear or repeated points: no area to turn over
    area = _signed_areas(pos, tri)  # (T, K)
    # A thin triangle at rest (its height over the longest side below THIN_RATIO of that
    # side: three points nearly in a line, as the mouth, a fin and the tail lobe along a
    # fish's belly) turns over under a legitimate bend or from tracking noise alone; it
    # says nothing about the arrangement, so only the others count.
    rest = area[ref_frame]
    keep = np.abs(rest) > THIN_RATIO * _longest_side(ref, tri) ** 2
    tri, area, rest = tri[keep], area[:, keep], rest[keep]
    turned = np.sign(area) != np.sign(rest)[None, :]
    return FoldReport(turned.any(axis=1), tri, turned)


def _longest_side(points: np.ndarray, tri: np.ndarray) -> np.ndarray:
    """Length of each triangle's longest side, (P, 2), (K, 3) -> (K,)."""
    corners = points[tri]  # (K, 3, 2)
    sides = np.linalg.norm(corners - np.roll(corners, 1, axis=1), axis=2)
    return sides.max(axis=1)


def _signed_areas(pos: np.ndarray, tri: np.ndarray) -> np.ndarray:
    """Twice the signed area of each triangle on each frame, shape (T, K)."""
    a = pos[:, tri[:, 1]] - pos[:, tri[:, 0]]
    b = pos[:, tri[:, 2]] - pos[:, tri[:, 0]]
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
