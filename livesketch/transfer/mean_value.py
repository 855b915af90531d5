"""Mean-value coordinates of points with respect to a closed polygon.

Floater, "Mean value coordinates" (CAGD 2003), in the signed-angle form of Hormann &
Floater, "Mean value coordinates for arbitrary planar polygons" (ACM TOG 2006): the
weights are defined everywhere off the boundary, inside or outside the polygon and for
non-convex polygons, and always reproduce affine maps exactly (linear precision). That is
what makes them right for carrying a control point from the video outline to the sketch
outline: if the sketch outline is a similarity (or any affine) image of the video outline,
the mapped point is exactly the image of the point.

Points outside the polygon (a point clicked just beyond the segmented object) keep that
exactness; their weights can be negative, so far outside, dissimilar outlines extrapolate
more freely. Points on an edge get the linear interpolation of its two end vertices, and a
point on a vertex gets that vertex.
"""

from __future__ import annotations

import numpy as np

#: Relative tolerance under which a point counts as lying on the polygon's boundary.
_ON_BOUNDARY = 1e-12


def mean_value_coordinates(polygon: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Mean-value coordinates of ``points`` with respect to ``polygon``.

    Parameters
    ----------
    polygon : ndarray, shape (N, 2)
        Closed polygon vertices in order (last joins first), no repeated vertices.
    points : ndarray, shape (P, 2)
        Query points.

    Returns
    -------
    ndarray, shape (P, N)
        Weights ``w`` with ``w.sum(1) == 1`` and ``w @ polygon == points`` (to rounding),
        for points anywhere in the plane.
    """
    v = np.asarray(polygon, dtype=np.float64)
    x = np.atleast_2d(np.asarray(points, dtype=np.float64))
    d = v[None, :, :] - x[:, None, :]  # (P, N, 2): from each point to each vertex
    d_next = np.roll(d, -1, axis=1)
    r = np.hypot(d[..., 0], d[..., 1])
    r_next = np.roll(r, -1, axis=1)
    area2 = d[..., 0] * d_next[..., 1] - d[..., 1] * d_next[..., 0]  # r r' sin(alpha)
    dot = np.sum(d * d_next, axis=2)  # r r' cos(alpha)
    scale = np.maximum(np.max(r, axis=1, keepdims=True), 1e-300)
    tol = _ON_BOUNDARY * scale

    # tan(alpha / 2) = (r r' - dot) / area2; an edge seen edge-on from outside (alpha = 0)
    # contributes 0, from on the edge (alpha = pi) the point is on the boundary (below).
    collinear = np.abs(area2) <= tol * scale
    safe_area = np.where(collinear, 1.0, area2)
    tan_half = np.where(collinear, 0.0, (r * r_next - dot) / safe_area)
    with np.errstate(divide="ignore", invalid="ignore"):
        w = (np.roll(tan_half, 1, axis=1) + tan_half) / r
    weights = np.empty_like(r)
    normal = np.ones(len(x), dtype=bool)

    on_vertex = r <= tol
    on_edge = collinear & (dot < 0)
    hit_vertex = on_vertex.any(axis=1)
    hit_edge = on_edge.any(axis=1) & ~hit_vertex
    normal &= ~(hit_vertex | hit_edge)

    ws = w[normal]
    weights[normal] = ws / ws.sum(axis=1, keepdims=True)

    if hit_vertex.any():
        weights[hit_vertex] = 0.0
        p_idx, v_idx = np.nonzero(on_vertex[hit_vertex])
        first = np.unique(p_idx, return_index=True)[1]
        weights[np.flatnonzero(hit_vertex)[p_idx[first]], v_idx[first]] = 1.0
    if hit_edge.any():
        rows = np.flatnonzero(hit_edge)
        edge = np.argmax(on_edge[rows], axis=1)
        t = r[rows, edge] / (r[rows, edge] + r_next[rows, edge])
        weights[rows] = 0.0
        weights[rows, edge] = 1.0 - t
        weights[rows, (edge + 1) % len(v)] = t
    return weights
