"""Iso-contours of a raster as closed polylines (marching squares), for meshing a region.

Deformation may not depend on OpenCV or scikit-image (DESIGN.md), and the mesh needs
only closed loops at sub-pixel accuracy, so this is a small vectorised marching-squares
pass followed by chaining the segments through the grid edges they share.
"""

from __future__ import annotations

import numpy as np

# Edge codes inside one cell: 0 top, 1 right, 2 bottom, 3 left. Corner bits: tl=8, tr=4,
# br=2, bl=1. Each case lists the edge pairs its segments join; the saddles 5 and 10 are
# resolved below from the cell centre.
_CASES: dict[int, list[tuple[int, int]]] = {
    1: [(3, 2)], 2: [(2, 1)], 3: [(3, 1)], 4: [(0, 1)], 6: [(0, 2)], 7: [(0, 3)],
    8: [(0, 3)], 9: [(0, 2)], 11: [(0, 1)], 12: [(3, 1)], 13: [(2, 1)], 14: [(3, 2)],
}
_SADDLE = {  # (case, centre above level) -> segments
    (5, True): [(0, 3), (2, 1)], (5, False): [(3, 2), (0, 1)],
    (10, True): [(0, 1), (3, 2)], (10, False): [(0, 3), (2, 1)],
}


def iso_loops(field: np.ndarray, level: float = 0.5) -> list[np.ndarray]:
    """Closed iso-contours of ``field`` at ``level``.

    Parameters
    ----------
    field : ndarray, shape (H, W)
        Values on the pixel grid; pixel ``(row i, col j)`` sits at ``(x, y) = (j, i)``.
    level : float
        The contour value. The field is padded with ``-inf``-like values so every loop
        closes.

    Returns
    -------
    loops : list of ndarray, each shape (n, 2)
        ``(x, y)`` points of each closed loop in pixel coordinates (first point not
        repeated at the end).
    """
    f = np.pad(np.asarray(field, dtype=np.float64), 1, constant_values=level - 1.0)
    h, w = f.shape
    above = f > level
    tl, tr = above[:-1, :-1], above[:-1, 1:]
    br, bl = above[1:, 1:], above[1:, :-1]
    case = tl * 8 + tr * 4 + br * 2 + bl * 1
    centre = 0.25 * (f[:-1, :-1] + f[:-1, 1:] + f[1:, 1:] + f[1:, :-1]) > level
    ii, jj = np.nonzero((case != 0) & (case != 15))

    def edge_id(i: np.ndarray, j: np.ndarray, code: int) -> np.ndarray:
        # horizontal grid edge (i, j)-(i, j+1) -> i*w + j; vertical (i, j)-(i+1, j) -> h*w + i*w + j
        if code == 0:
            return i * w + j
        if code == 2:
            return (i + 1) * w + j
        if code == 3:
            return h * w + i * w + j
        return h * w + i * w + j + 1

    seg_a: list[np.ndarray] = []
    seg_b: list[np.ndarray] = []
    c = case[ii, jj]
    cen = centre[ii, jj]
    for key, pairs in list(_CASES.items()) + list(_SADDLE.items()):
        if isinstance(key, tuple):
            sel = (c == key[0]) & (cen == key[1])
        else:
            sel = c == key
        if not sel.any():
            continue
        si, sj = ii[sel], jj[sel]
        for ea, eb in pairs:
            seg_a.append(edge_id(si, sj, ea))
            seg_b.append(edge_id(si, sj, eb))
    if not seg_a:
        return []
    a = np.concatenate(seg_a)
    b = np.concatenate(seg_b)
    points = _edge_points(f, level, np.concatenate([a, b]), h, w)
    return [points[loop] - 1.0 for loop in _chain(a, b)]


def _edge_points(f: np.ndarray, level: float, ids: np.ndarray, h: int, w: int) -> dict:
    """Interpolated crossing point of every grid edge in ``ids`` as an (n, 2) lookup."""
    uniq = np.unique(ids)
    horiz = uniq < h * w
    out = np.empty((uniq.size, 2))
    hi, hj = np.divmod(uniq[horiz], w)
    v0, v1 = f[hi, hj], f[hi, hj + 1]
    t = (level - v0) / (v1 - v0)
    out[horiz] = np.column_stack([hj + t, hi])
    vi, vj = np.divmod(uniq[~horiz] - h * w, w)
    v0, v1 = f[vi, vj], f[vi + 1, vj]
    t = (level - v0) / (v1 - v0)
    out[~horiz] = np.column_stack([vj, vi + t])
    return _Lookup(uniq, out)


class _Lookup:
    """Index crossing points by edge id: ``lookup[edge_ids] -> (n, 2)``."""

    def __init__(self, ids: np.ndarray, points: np.ndarray) -> None:
        self.ids, self.points = ids, points

    def __getitem__(self, edge_ids: np.ndarray) -> np.ndarray:
        return self.points[np.searchsorted(self.ids, edge_ids)]


def _chain(a: np.ndarray, b: np.ndarray) -> list[np.ndarray]:
    """Chain segments (edge a, edge b) into closed loops of edge ids.

    Every crossed grid edge is shared by exactly two segments on a closed contour, so
    each edge has two neighbours and the walk is unambiguous.
    """
    edges = np.concatenate([a, b])
    other = np.concatenate([b, a])
    order = np.argsort(edges, kind="stable")
    edges, other = edges[order], other[order]
    # neighbours[k] = the two edges adjacent to unique edge k
    uniq, start = np.unique(edges, return_index=True)
    nb0 = other[start]
    nb1 = other[np.minimum(start + 1, edges.size - 1)]
    n0 = np.searchsorted(uniq, nb0)
    n1 = np.searchsorted(uniq, nb1)
    seen = np.zeros(uniq.size, dtype=bool)
    loops: list[np.ndarray] = []
    for s in range(uniq.size):
        if seen[s]:
            continue
        loop = [s]
        seen[s] = True
        prev, cur = -1, s
        while True:
            nxt = n0[cur] if n0[cur] != prev else n1[cur]
            if nxt == s or seen[nxt]:
                break
            seen[nxt] = True
            loop.append(int(nxt))
            prev, cur = cur, int(nxt)
        loops.append(uniq[np.asarray(loop)])
    return loops
