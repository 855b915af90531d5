"""Shape context descriptors and cyclic-order-preserving contour correspondence.

Belongie, Malik & Puzicha, "Shape Matching and Object Recognition Using Shape Contexts"
(PAMI 2002): each sample point gets a log-polar histogram of where the other samples lie;
two samples correspond when their histograms are close in the chi-square sense. The
minimum-cost assignment alone may cross over (a point of the tail matched between two
points of the head), which would fold the mean-value mapping, so the correspondence used
is the cheapest map that walks both contours in the same cyclic order.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

#: Radial bin edges in units of the mean pairwise distance (Belongie et al.: 1/8 .. 2).
R_INNER, R_OUTER = 0.125, 2.0


def shape_context(
    points: np.ndarray,
    n_radial: int = 5,
    n_angular: int = 12,
    rotation_invariant: bool = True,
    tangent_step: int = 2,
) -> np.ndarray:
    """Log-polar shape context histograms of sample points on a closed contour.

    Parameters
    ----------
    points : ndarray, shape (N, 2)
        Samples in contour order (evenly spaced by arc length).
    n_radial, n_angular : int
        Bins: log-spaced radii from 1/8 to 2 mean distances, equal angular sectors.
    rotation_invariant : bool
        Measure angles from each sample's tangent (the chord between its neighbours
        ``tangent_step`` samples away) instead of the x axis, so a rotated copy of the
        contour has the same descriptors.
    tangent_step : int
        Half-width, in samples, of the chord that estimates the tangent; more than one
        sample so pixel staircase noise does not swing the frame.

    Returns
    -------
    ndarray, shape (N, n_radial * n_angular)
        Histograms normalised to sum 1 (radial-major bin order). Normalising distances by
        their mean makes the descriptor scale-invariant.
    """
    pts = np.asarray(points, dtype=np.float64)
    n = len(pts)
    diff = pts[None, :, :] - pts[:, None, :]  # (N, N, 2): from sample i to sample j
    dist = np.hypot(diff[..., 0], diff[..., 1])
    off_diag = ~np.eye(n, dtype=bool)
    mean_dist = dist[off_diag].mean()
    r = dist / mean_dist
    angle = np.arctan2(diff[..., 1], diff[..., 0])
    if rotation_invariant:
        chord = np.roll(pts, -tangent_step, axis=0) - np.roll(pts, tangent_step, axis=0)
        angle = angle - np.arctan2(chord[:, 1], chord[:, 0])[:, None]
    angle = np.mod(angle, 2.0 * np.pi)

    r_edges = np.logspace(np.log10(R_INNER), np.log10(R_OUTER), n_radial + 1)
    # Everything nearer than the first edge counts in the innermost bin.
    r_bin = np.clip(np.searchsorted(r_edges, r, side="right") - 1, 0, None)
    a_bin = np.minimum((angle * (n_angular / (2.0 * np.pi))).astype(np.int64), n_angular - 1)
    inside = off_diag & (r_bin < n_radial)
    flat = r_bin * n_angular + a_bin
    rows = np.broadcast_to(np.arange(n)[:, None], (n, n))
    hist = np.zeros((n, n_radial * n_angular))
    np.add.at(hist, (rows[inside], flat[inside]), 1.0)
    return hist / np.maximum(hist.sum(axis=1, keepdims=True), 1.0)


def chi2_costs(hist_a: np.ndarray, hist_b: np.ndarray) -> np.ndarray:
    """Chi-square distance between every pair of histograms.

    Parameters
    ----------
    hist_a : ndarray, shape (N, K)
    hist_b : ndarray, shape (M, K)

    Returns
    -------
    ndarray, shape (N, M)
        ``0.5 * sum_k (a_k - b_k)^2 / (a_k + b_k)`` (empty bins contribute 0), in [0, 1].
    """
    a = hist_a[:, None, :]
    b = hist_b[None, :, :]
    num = (a - b) ** 2
    den = a + b
    return 0.5 * np.sum(np.divide(num, den, out=np.zeros_like(num), where=den > 0), axis=2)


@dataclass
class Correspondence:
    """Sample ``i`` of contour A corresponds to sample ``index[i]`` of contour B.

    Attributes
    ----------
    index : ndarray of int, shape (N,)
        Cyclic-order-preserving map from A's samples to B's samples.
    cost : float
        Mean chi-square cost along the map (0 for identical shapes).
    assignment : ndarray of int, shape (N,)
        The unconstrained minimum-cost assignment (``linear_sum_assignment``).
    agreement : float
        Fraction of samples where the ordered map and the free assignment agree within one
        sample: near 1 the two shapes match unambiguously; low values mean the outlines are
        dissimilar and the mapped points deserve a look.
    """

    index: np.ndarray
    cost: float
    assignment: np.ndarray
    agreement: float


def match_contours(
    samples_a: np.ndarray,
    samples_b: np.ndarray,
    rotation_invariant: bool = True,
    step_penalty: float = 0.02,
) -> Correspondence:
    """Correspond two equally sampled closed contours in the same orientation.

    Parameters
    ----------
    samples_a, samples_b : ndarray, shape (N, 2)
        Evenly spaced samples of each contour, both traversed in the same rotational
        sense (see :func:`livesketch.transfer.contour_sampling.orient`).
    rotation_invariant : bool
        Passed to :func:`shape_context`.
    step_penalty : float
        Extra cost of advancing 0 or 2 samples on B for one sample on A (instead of 1),
        so that among maps of equal descriptor cost the evenly spaced one wins.

    Returns
    -------
    Correspondence

    Notes
    -----
    The ordered map minimises ``sum_i C[i, f(i)]`` over maps ``f`` that advance 0, 1 or 2
    samples on B per sample on A and go round B exactly once, from every cyclic start
    (dynamic programming, vectorised over the N starts: O(N^2) work per row).
    """
    a = np.asarray(samples_a, dtype=np.float64)
    b = np.asarray(samples_b, dtype=np.float64)
    if a.shape != b.shape:
        raise ValueError(f"both contours need the same number of samples ({a.shape}, {b.shape})")
    costs = chi2_costs(
        shape_context(a, rotation_invariant=rotation_invariant),
        shape_context(b, rotation_invariant=rotation_invariant),
    )
    _, assignment = linear_sum_assignment(costs)
    index, mean_cost = _cyclic_ordered_map(costs, step_penalty)
    n = len(a)
    gap = np.abs((index - assignment + n // 2) % n - n // 2)
    return Correspondence(
        index=index, cost=mean_cost, assignment=assignment.astype(np.int64),
        agreement=float(np.mean(gap <= 1)),
    )


def _cyclic_ordered_map(costs: np.ndarray, step_penalty: float) -> tuple[np.ndarray, float]:
    """Cheapest monotone cyclic map with steps {0, 1, 2}; see :func:`match_contours`."""
    n, m = costs.shape
    starts = np.arange(m)
    # Unrolled column j of start s is B's sample (s + j) % m; column m closes the loop.
    cols = (starts[:, None] + np.arange(m + 1)[None, :]) % m  # (S, m + 1)
    inf = np.inf
    total = np.full((m, m + 1), inf)
    total[:, 0] = costs[0, starts]
    choice = np.zeros((n, m, m + 1), dtype=np.int8)  # 0, 1, 2 = step taken into (i, j)
    for i in range(1, n):
        stay = total + step_penalty
        one = np.full_like(total, inf)
        one[:, 1:] = total[:, :-1]
        two = np.full_like(total, inf)
        two[:, 2:] = total[:, :-2] + step_penalty
        options = np.stack([stay, one, two])
        best = np.argmin(options, axis=0)
        choice[i] = best
        total = np.take_along_axis(options, best[None], axis=0)[0] + costs[i][cols]
    # Closing step from the last sample back to column m (the start, one turn later).
    closing = np.stack([
        total[:, m] + step_penalty, total[:, m - 1], total[:, m - 2] + step_penalty,
    ])
    s_best, last_step = np.unravel_index(np.argmin(closing.T), (m, 3))
    j = m - last_step
    path = np.empty(n, dtype=np.int64)
    for i in range(n - 1, -1, -1):
        path[i] = j
        j -= int(choice[i, s_best, j])
    mapped = (s_best + path) % m
    return mapped, float(costs[np.arange(n), mapped].mean())
