"""Which mesh triangle a point falls in, and its barycentric coordinates there."""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree


def barycentric(points: np.ndarray, V: np.ndarray, F: np.ndarray, tri: np.ndarray) -> np.ndarray:
    """Barycentric coordinates of ``points`` in triangles ``tri``.

    Parameters
    ----------
    points : ndarray, shape (k, 2)
    V : ndarray, shape (n, 2)
    F : ndarray of int, shape (m, 3)
    tri : ndarray of int, shape (k,)

    Returns
    -------
    bary : ndarray, shape (k, 3)
        Weights summing to 1 with ``bary @ V[F[tri]] == points``; negative outside.
    """
    a, b, c = V[F[tri, 0]], V[F[tri, 1]], V[F[tri, 2]]
    e1, e2, d = b - a, c - a, points - a
    det = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    det = np.where(np.abs(det) < 1e-300, 1e-300, det)
    l1 = (d[:, 0] * e2[:, 1] - d[:, 1] * e2[:, 0]) / det
    l2 = (e1[:, 0] * d[:, 1] - e1[:, 1] * d[:, 0]) / det
    return np.column_stack([1.0 - l1 - l2, l1, l2])


def locate(
    V: np.ndarray, F: np.ndarray, points: np.ndarray, tol: float = 1e-9
) -> tuple[np.ndarray, np.ndarray]:
    """Find the triangle containing each point.

    Parameters
    ----------
    V : ndarray, shape (n, 2)
    F : ndarray of int, shape (m, 3)
    points : ndarray, shape (k, 2)
    tol : float
        Barycentric slack, so points on an edge or vertex are found.

    Returns
    -------
    tri : ndarray of int, shape (k,)
        Containing triangle, or -1 for a point outside the mesh.
    bary : ndarray, shape (k, 3)
        Its barycentric coordinates (zeros where ``tri`` is -1).
    """
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if len(points) == 0 or len(F) == 0:
        return np.full(len(points), -1, dtype=np.int64), np.zeros((len(points), 3))
    centroids = V[F].mean(axis=1)
    return _locate(V, F, points, tol, centroids, cKDTree(centroids))


def _locate(V, F, points, tol, centroids, tree) -> tuple[np.ndarray, np.ndarray]:
    """:func:`locate` with the triangle centroids ``(m, 2)`` and their KD-tree given."""
    k = len(points)
    tri = np.full(k, -1, dtype=np.int64)
    bary = np.zeros((k, 3))
    nn = min(12, len(F))
    _, cand = tree.query(points, k=nn)
    cand = cand.reshape(k, nn)
    for c in range(nn):
        todo = np.nonzero(tri < 0)[0]
        if todo.size == 0:
            break
        t = cand[todo, c]
        w = barycentric(points[todo], V, F, t)
        ok = w.min(axis=1) >= -tol
        tri[todo[ok]] = t[ok]
        bary[todo[ok]] = w[ok]
    # Long thin triangles can hide from the nearest centroids: test the rest against every
    # triangle whose centroid is within the largest centroid-to-vertex distance.
    todo = np.nonzero(tri < 0)[0]
    if todo.size:
        reach = float(np.max(np.linalg.norm(V[F] - centroids[:, None], axis=2)))
        near = tree.query_ball_point(points[todo], r=reach * (1 + 1e-9))
        counts = np.array([len(c) for c in near])
        if counts.sum():
            p_idx = np.repeat(todo, counts)
            t_idx = np.concatenate([np.asarray(c, dtype=np.int64) for c in near if len(c)])
            w = barycentric(points[p_idx], V, F, t_idx)
            ok = np.nonzero(w.min(axis=1) >= -tol)[0][::-1]  # reversed: first hit wins below
            tri[p_idx[ok]] = t_idx[ok]
            bary[p_idx[ok]] = w[ok]
    return tri, bary


def nearest_in_mesh(
    V: np.ndarray, F: np.ndarray, points: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Locate points, snapping those just outside onto the closest triangle.

    Used for stroke samples, which the meshing keeps inside the region up to a fraction
    of a raster pixel: a snapped sample gets the clamped barycentrics of the closest
    point of the nearest triangle.

    Returns
    -------
    tri : ndarray of int, shape (k,)
    bary : ndarray, shape (k, 3)
    distance : ndarray, shape (k,)
        How far each point was from the mesh (0 inside).
    """
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if len(points) == 0:
        return np.zeros(0, dtype=np.int64), np.zeros((0, 3)), np.zeros(0)
    centroids = V[F].mean(axis=1)
    tree = cKDTree(centroids)
    tri, bary = _locate(V, F, points, 1e-9, centroids, tree)
    dist = np.zeros(len(tri))
    out = np.nonzero(tri < 0)[0]
    if out.size:
        _, cand = tree.query(points[out], k=min(12, len(F)))
        cand = cand.reshape(out.size, -1)
        best = np.full(out.size, np.inf)
        for c in range(cand.shape[1]):
            t = cand[:, c]
            q, w = _closest_on_triangle(points[out], V[F[t]])
            d = np.linalg.norm(q - points[out], axis=1)
            better = d < best
            best[better] = d[better]
            tri[out[better]] = t[better]
            bary[out[better]] = w[better]
        dist[out] = best
    return tri, bary, dist


def _closest_on_triangle(p: np.ndarray, tri_pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Closest point of each triangle (k, 3, 2) to each point (k, 2) and its barycentrics."""
    best_q = np.empty_like(p)
    best_w = np.zeros((len(p), 3))
    best_d = np.full(len(p), np.inf)
    for i, j in ((0, 1), (1, 2), (2, 0)):
        a, b = tri_pts[:, i], tri_pts[:, j]
        e = b - a
        ee = np.maximum(np.einsum("ij,ij->i", e, e), 1e-300)
        t = np.clip(np.einsum("ij,ij->i", p - a, e) / ee, 0, 1)
        q = a + t[:, None] * e
        d = np.linalg.norm(q - p, axis=1)
        better = d < best_d
        best_d[better], best_q[better] = d[better], q[better]
        w = np.zeros((len(p), 3))
        w[:, i], w[:, j] = 1 - t, t
        best_w[better] = w[better]
    return best_q, best_w


def in_hole(V: np.ndarray, F: np.ndarray, point: np.ndarray) -> bool:
    """Whether a point outside every triangle is surrounded by the mesh (sits in a hole).

    The mesh's boundary edges, oriented by its counter-clockwise triangles, form loops:
    outer loops counter-clockwise, hole loops clockwise. A point outside the triangles
    lies in a hole exactly when some outer loop winds around it.

    Parameters
    ----------
    V : ndarray, shape (n, 2)
    F : ndarray of int, shape (m, 3), counter-clockwise
    point : ndarray, shape (2,)
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    if len(F) == 0:
        return False
    e = np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])
    n = len(V)
    key = e[:, 0] * n + e[:, 1]
    boundary = e[~np.isin(key, e[:, 1] * n + e[:, 0])]
    if len(boundary) == 0:
        return False
    graph = coo_matrix((np.ones(len(boundary)), (boundary[:, 0], boundary[:, 1])), shape=(n, n))
    _, comp = connected_components(graph, directed=False)
    a = V[boundary[:, 0]] - point
    b = V[boundary[:, 1]] - point
    angle = np.arctan2(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0], np.einsum("ij,ij->i", a, b))
    winding = np.bincount(comp[boundary[:, 0]], weights=angle) / (2 * np.pi)
    return bool(np.any(winding > 0.5))
