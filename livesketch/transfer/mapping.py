"""Carry control points from the video object's outline onto the sketch's outline."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import minimize_scalar

from livesketch.core.errors import TransferError
from livesketch.transfer.contour_sampling import (
    as_closed_contour,
    orient,
    points_at,
    resample_closed,
)
from livesketch.transfer.mean_value import mean_value_coordinates
from livesketch.transfer.shape_context import Correspondence, match_contours
from livesketch.transfer.similarity import Similarity, fit_similarity

#: Samples per contour: enough to follow a limb, few enough that matching takes ~0.1 s.
DEFAULT_SAMPLES = 100
#: A mirrored match must cost less than this fraction of the direct one to be used, so a
#: symmetric drawing (a heart) keeps its left on the video's left.
MIRROR_GAIN = 0.85
#: The rotation-invariant match replaces the upright one only when its similarity fit
#: leaves less than this fraction of the upright one's residual.
ROTATION_GAIN = 0.5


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
    mirrored : bool
        Whether the drawing's mirror image was matched (it faces the other way).
    costs : dict
        Mean descriptor cost of each match tried, by ``"direct"`` / ``"mirrored"``, of
        the orientation kind (upright or rotation-invariant) that was used.
    """

    sketch_points: np.ndarray
    weights: np.ndarray
    video_samples: np.ndarray
    sketch_samples: np.ndarray
    correspondence: Correspondence
    similarity: Similarity
    mirrored: bool = False
    costs: dict = field(default_factory=dict)

    @property
    def mirror_undecided(self) -> bool:
        """True when the direct and the mirrored match cost about the same (neither below
        ``MIRROR_GAIN`` times the other): the outline alone cannot tell which way the
        drawing faces, and the user should choose."""
        a, b = self.costs.get("direct"), self.costs.get("mirrored")
        if a is None or b is None:
            return False
        return MIRROR_GAIN * max(a, b) <= min(a, b)


def transfer_points(
    video_contour: np.ndarray,
    sketch_contour: np.ndarray,
    video_points: np.ndarray,
    n_samples: int = DEFAULT_SAMPLES,
    rotation_invariant: bool = True,
    allow_mirror: bool = True,
    mirror: bool | None = None,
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
        Also try shape contexts measured from the contour tangent (see
        :func:`livesketch.transfer.shape_context.shape_context`), for a drawing rotated
        against the video; used when its fit residual is below ``ROTATION_GAIN`` times
        that of the upright match.
    allow_mirror : bool
        Also match the drawing's mirror image and use it when it matches clearly better
        (mean cost below ``MIRROR_GAIN`` times the direct one): a drawing facing the other
        way than the filmed creature. The similarity then includes the mirror.
    mirror : bool, optional
        Take the mirrored (True) or the direct (False) match whatever the costs say (the
        user's choice when :attr:`PointTransfer.mirror_undecided`); None decides by cost.
        Both costs are still measured.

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
    outline = as_closed_contour(sketch_contour, "sketch outline")
    flips = [np.array([1.0, 1.0])] + ([np.array([-1.0, 1.0])] if allow_mirror else [])
    # Upright first: video objects and drawings are usually both upright, and angles
    # from the x axis tell a circle's top from its bottom where tangent-relative ones
    # cannot. The rotation-invariant match is used only when it fits clearly better.
    if mirror is not None and not allow_mirror:
        raise TransferError("a mirrored match was asked for with allow_mirror=False")
    best = _best_match(video, outline, flips, False, n_samples, mirror)
    if rotation_invariant:
        alt = _best_match(video, outline, flips, True, n_samples, mirror)
        if alt[2] < ROTATION_GAIN * best[2]:
            best = alt
    match, matched, _residual, mirrored, costs = best
    weights = mean_value_coordinates(video, pts)
    return PointTransfer(
        sketch_points=weights @ matched,
        weights=weights,
        video_samples=video,
        sketch_samples=matched,
        correspondence=match,
        similarity=fit_similarity(video, matched, allow_mirror=True),
        mirrored=mirrored,
        costs=costs,
    )


def _best_match(
    video: np.ndarray, outline: np.ndarray, flips: list[np.ndarray], rotation_invariant: bool,
    n: int, mirror: bool | None = None,
) -> tuple:
    """Match against the outline (and its mirror image).

    Returns ``(match, matched, residual, mirrored, costs)``. The mirror is taken when its
    mean descriptor cost is below ``MIRROR_GAIN`` times the direct one (or when
    ``mirror`` says so). ``residual`` is the rms distance of the matched points from the
    fitted similarity image of the video samples, in sketch units; ``costs`` the mean
    descriptor cost of each match by ``"direct"`` / ``"mirrored"``.
    """
    tries = []
    for flip in flips:
        # Mirroring x turns a drawing that faces the other way into one that faces the
        # video's way; its matches are mirrored back afterwards.
        flipped = orient(outline * flip)
        match = match_contours(video, resample_closed(flipped, n),
                               rotation_invariant=rotation_invariant)
        tries.append((match, flipped, flip))
    costs = dict(zip(("direct", "mirrored"), (t[0].cost for t in tries), strict=False))
    if mirror is None:
        mirror = len(tries) > 1 and tries[1][0].cost < MIRROR_GAIN * tries[0][0].cost
    match, flipped, flip = tries[1] if mirror else tries[0]
    matched = _refine_matches(video, flipped, match.index, n) * flip
    sim = fit_similarity(video, matched, allow_mirror=True)
    residual = float(np.sqrt(np.mean(np.sum((sim.apply(video) - matched) ** 2, axis=1))))
    return match, matched, residual, bool(mirror), costs


def _refine_matches(
    video: np.ndarray, outline: np.ndarray, index: np.ndarray, n: int, iterations: int = 100
) -> np.ndarray:
    """The matched sketch points, each slid along the outline to where the similarity
    fit puts its video sample (at most 1.5 sample spacings from its match), in order.

    The evenly spaced samples of two outlines start at unrelated places and the
    descriptors of pixel outlines are noisy, so a correct match is still off by up to a
    sample spacing along the contour. One common slide (absorbing the start offset) and
    then alternating a similarity fit with this projection (a banded ICP) removes that:
    for a sketch outline that is a similarity image of the video outline the matched
    points converge to the exact images of the video samples; for dissimilar outlines
    the band keeps the shape-context match in charge.

    Returns
    -------
    ndarray, shape (N, 2)
    """
    closed = np.vstack([outline, outline[:1]])
    a, edge = closed[:-1], np.diff(closed, axis=0)
    seg = np.hypot(edge[:, 0], edge[:, 1])
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    length = cum[-1]
    band = 1.5 * length / n
    # Unwrapped, non-decreasing arc positions of the matches.
    steps = np.diff(np.concatenate([index, index[:1] + n])) % n
    arc = (index[0] + np.concatenate([[0], np.cumsum(steps[:-1])])) * (length / n)

    # First one common slide (the start offset), which the fit then locks onto quickly.
    def residual(delta: float) -> float:
        matched = points_at(outline, arc / length + delta / n)
        return float(np.sum((fit_similarity(video, matched).apply(video) - matched) ** 2))

    best = minimize_scalar(residual, bounds=(-0.5, 0.5), method="bounded",
                           options={"xatol": 1e-9})
    if residual(float(best.x)) < residual(0.0):
        arc = arc + float(best.x) * length / n
    m = len(seg)
    for _ in range(iterations):
        target = fit_similarity(video, points_at(outline, arc / length)).apply(video)
        # The edges within the band of each match (cyclically), padded to one width.
        lo = np.searchsorted(cum, (arc - band) % length, side="right") - 1
        hi = np.searchsorted(cum, (arc + band) % length, side="right") - 1
        count = (hi - lo) % m + 1
        e = (lo[:, None] + np.arange(int(count.max()))[None, :]) % m  # (N, K)
        valid = np.arange(e.shape[1])[None, :] < count[:, None]
        rel = target[:, None, :] - a[e]
        t = np.clip(np.sum(rel * edge[e], axis=2) / np.maximum(seg[e] ** 2, 1e-300), 0.0, 1.0)
        dist = np.sum((rel - t[..., None] * edge[e]) ** 2, axis=2)
        along = cum[e] + t * seg[e]  # arc position of each edge's closest point
        shift = (along - arc[:, None] + length / 2) % length - length / 2
        dist = np.where(valid & (np.abs(shift) <= band), dist, np.inf)
        best = np.argmin(dist, axis=1)
        new = arc + shift[np.arange(n), best]
        new = np.maximum.accumulate(new)  # keep the cyclic order
        moved = float(np.abs(new - arc).max())
        arc = new
        if moved < 1e-10 * length:
            break
    return points_at(outline, arc / length)
