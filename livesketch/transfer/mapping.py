"""Carry control points from the video object's outline onto the sketch's outline."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from livesketch.core.errors import TransferError
from livesketch.transfer.contour_sampling import as_closed_contour, orient, resample_closed
from livesketch.transfer.mean_value import mean_value_coordinates
from livesketch.transfer.shape_context import Correspondence, match_contours
from livesketch.transfer.similarity import Similarity, fit_similarity

#: Samples per contour: enough to follow a limb, few enough that matching takes ~0.1 s.
DEFAULT_SAMPLES = 100


@dataclass
class PointTransfer:
    """Control points placed on the sketch, with the contour match that placed them.

    Attributes
    ----------
    sketch_points : ndarray, shape (P, 2)
        Each control point's position on the sketch (sketch coordinates).
    weights : ndarray, shape (P, N)
        Mean-value coordinates of the video points over ``video_samples``.
    video_samples : ndarray, shape (N, 2)
        Evenly spaced samples of the video outline (video pixels).
    sketch_samples : ndarray, shape (N, 2)
        The sketch-outline sample matched to each video sample (row i matches row i).
    correspondence : Correspondence
        The shape-context match (indices into the evenly sampled sketch outline).
    similarity : Similarity
        Least-squares similarity from ``video_samples`` onto ``sketch_samples``; its
        linear part maps video displacements into the sketch frame.
    """

    sketch_points: np.ndarray
    weights: np.ndarray
    video_samples: np.ndarray
    sketch_samples: np.ndarray
    correspondence: Correspondence
    similarity: Similarity


def transfer_points(
    video_contour: np.ndarray,
    sketch_contour: np.ndarray,
    video_points: np.ndarray,
    n_samples: int = DEFAULT_SAMPLES,
    rotation_invariant: bool = True,
) -> PointTransfer:
    """Place control points on the sketch by matching the two outlines.

    Parameters
    ----------
    video_contour : ndarray, shape (n, 2)
        Outline of the object in the reference frame (video pixels), closed.
    sketch_contour : ndarray, shape (m, 2)
        Outline of the drawing (sketch units), closed.
    video_points : ndarray, shape (P, 2)
        Control points on the reference frame.
    n_samples : int
        Samples taken evenly along each outline.
    rotation_invariant : bool
        Shape contexts measured from the contour tangent (see
        :func:`livesketch.transfer.shape_context.shape_context`).

    Returns
    -------
    PointTransfer

    Raises
    ------
    TransferError
        When an outline is not a usable polygon or there are no points.
    """
    if n_samples < 8:
        raise TransferError(f"at least 8 contour samples are needed, got {n_samples}")
    pts = np.asarray(video_points, dtype=np.float64).reshape(-1, 2)
    if len(pts) == 0:
        raise TransferError("there are no control points to place on the sketch")
    if not np.all(np.isfinite(pts)):
        raise TransferError("a control point has a non-numeric or infinite position")
    video = resample_closed(orient(as_closed_contour(video_contour, "video outline")), n_samples)
    sketch = resample_closed(
        orient(as_closed_contour(sketch_contour, "sketch outline")), n_samples
    )
    match = match_contours(video, sketch, rotation_invariant=rotation_invariant)
    matched = sketch[match.index]
    weights = mean_value_coordinates(video, pts)
    return PointTransfer(
        sketch_points=weights @ matched,
        weights=weights,
        video_samples=video,
        sketch_samples=matched,
        correspondence=match,
        similarity=fit_similarity(video, matched),
    )
