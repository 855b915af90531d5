"""A quality triangle mesh of the expanded region around a drawing's strokes.

The region is the union of the strokes dilated by a radius, rasterised on a grid fine
enough to resolve it (at least three pixels per radius), with every area the strokes
enclose filled: the drawing's inside is meshed, as one piece with its outline. A closed
outline meshed as a ring (its inside a hole) had nothing to keep its shape but the ring
itself: with control points on the rim only, as the control point transfer places them,
it folded and crumpled. A caller can still ask for holes (``max_fill_area``): then
larger enclosed areas are kept as holes unless a point that must be in the mesh lies in
them (``fill_points``).

Disconnected parts (a separate eye, a dot, a detached whisker) are **joined** into one
mesh by thin bridges along a minimum spanning tree of the parts: a part without its own
control point must still follow the drawing, and one connected mesh keeps every ARAP
solve well posed with two handles anywhere in it. The region's outline is traced with
marching squares, resampled evenly and triangulated with Shewchuk's ``triangle``
(conforming, minimum angle 30 degrees, a maximum area chosen from the vertex budget).
"""

from __future__ import annotations

import numpy as np
import triangle
from scipy import ndimage
from scipy.sparse.csgraph import minimum_spanning_tree
from scipy.spatial import cKDTree

from livesketch.core.errors import DeformError
from livesketch.deform.contours import iso_loops
from livesketch.deform.strokes import resample_stroke


def build_mesh(
    strokes: list[np.ndarray],
    widths: np.ndarray | None = None,
    vertex_budget: int = 2000,
    radius: float | None = None,
    max_fill_area: float | None = None,
    fill_points: np.ndarray | None = None,
    raster_size: int = 640,
    closed: list[bool] | np.ndarray | None = None,
    others: list[np.ndarray] | None = None,
    others_closed: list[bool] | np.ndarray | None = None,
    others_meshed: list[bool] | np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Triangulate the dilated union of ``strokes``, with the inside they bound.

    Parameters
    ----------
    strokes : list of ndarray, each shape (n_i, 2)
        Stroke polylines in sketch units; a single point is a dot.
    widths : ndarray, shape (S,), optional
        Stroke widths; the dilation radius is at least the widest stroke.
    vertex_budget : int
        Upper bound on the number of mesh vertices (the mesh is coarsened to fit).
    radius : float, optional
        Dilation radius in sketch units. Default ``max(max(widths), 2.5% of the drawing's
        diagonal)``: wide enough to enclose every stroke with room for the motion.
    max_fill_area : float, optional
        Enclosed areas up to this size (sketch units squared) are filled, larger ones
        kept as holes. Default: every enclosed area is filled.
    fill_points : ndarray, shape (p, 2), optional
        Points that must be inside the mesh: an enclosed area holding one is filled
        whatever its size (matters only with ``max_fill_area``).
    raster_size : int
        Long side of the raster grid in pixels (raised if needed so the radius spans at
        least three pixels).
    closed : list of bool, optional
        Per stroke: whether it returns to its start. A closed stroke's closing segment
        (last point to first) is part of the region, so the area it encloses is an
        enclosed area (filled), not open to the outside through the gap between its ends.
    others : list of ndarray, each shape (n_j, 2), optional
        The rest of the drawing (other layers' strokes, decoration strokes), when
        ``strokes`` are one layer of it. A layer's strokes may be only part of an
        outline (the layer brush painted a span of it), so they enclose nothing on their
        own: the drawing's inside, as all strokes together enclose it, is shared out
        instead, each part of it to the layer whose strokes are nearest (a decoration
        stroke closes the inside but takes no part of it). With the default
        ``max_fill_area`` only.
    others_closed : list of bool, optional
    others_meshed : list of bool, optional
        Per other stroke, whether it belongs to another layer's mesh (True) or to none
        (a decoration stroke, False). Default all True.

    Returns
    -------
    V : ndarray, shape (n, 2)
        Mesh vertices, ``n <= vertex_budget``.
    F : ndarray of int, shape (m, 3)
        Triangles, counter-clockwise in (x, y) with y down.

    Raises
    ------
    DeformError
        There are no stroke points, or the budget is too small for the drawing.
    """
    pts = [np.asarray(s, dtype=np.float64).reshape(-1, 2) for s in strokes]
    if closed is not None:
        if len(closed) != len(pts):
            raise DeformError(f"closed has {len(closed)} entries for {len(pts)} strokes")
        pts = [np.vstack([p, p[:1]]) if c and len(p) > 2 else p
               for p, c in zip(pts, closed, strict=True)]
    pts = [p for p in pts if len(p)]
    if not pts or not np.isfinite(np.concatenate(pts)).all():
        raise DeformError("the drawing has no stroke points to build a mesh from")
    if vertex_budget < 10:
        raise DeformError(f"a vertex budget of {vertex_budget} is too small (at least 10)")
    allp = np.concatenate(pts)
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    diag = max(float(np.hypot(*(hi - lo))), 1e-6)
    wmax = float(np.max(widths)) if widths is not None and len(widths) else 0.0
    r = float(radius) if radius is not None else max(wmax, 0.025 * diag, 1e-3)
    fill_area = np.inf if max_fill_area is None else float(max_fill_area)

    rest = _closed_strokes(others or [], others_closed)
    if rest and max_fill_area is None:
        every = np.concatenate([allp, *rest])
        region, origin, px, near_own = _rasterise(pts, every.min(axis=0), every.max(axis=0),
                                                  r, raster_size)
        region |= _inside_share(rest, others_meshed, origin, px, region.shape, r, near_own)
    else:
        region, origin, px, _ = _rasterise(pts, lo, hi, r, raster_size)
    must = _to_pixels(np.zeros((0, 2)) if fill_points is None else fill_points, origin, px)
    region, holes = _fill_holes(region, fill_area / px**2, must)
    region = _join_parts(region, max(1.5, 0.5 * r / px))
    region, holes = _fill_holes(region, fill_area / px**2, must)

    field = ndimage.gaussian_filter(region.astype(np.float64), 0.8)
    loops = [origin + px * loop for loop in iso_loops(field, 0.5)]
    area = float(region.sum()) * px**2
    # Equilateral triangles of side h: about 2 * area / (sqrt(3)/2 h^2) / 2 vertices inside.
    h = np.sqrt(2.0 * area / (np.sqrt(3.0) * 0.7 * vertex_budget))
    hole_seeds = origin + px * np.asarray(holes, dtype=np.float64).reshape(-1, 2)
    for _attempt in range(6):
        V, F = _triangulate(loops, hole_seeds, min(h, r), h)
        if len(V) <= vertex_budget:
            return V, F
        h *= 1.15 * np.sqrt(len(V) / vertex_budget)
    raise DeformError(
        f"cannot mesh the drawing within {vertex_budget} vertices; raise the vertex budget"
    )


def _rasterise(pts, lo, hi, r, raster_size):
    """Boolean region of points within ``r`` of a stroke, its origin and pixel size, and
    every pixel's distance to the strokes."""
    pad = 2.0 * r
    span = float(max(hi[0] - lo[0], hi[1] - lo[1])) + 2 * pad
    px = min(span / raster_size, r / 3.0)
    origin = lo - pad
    shape = (int(np.ceil((hi[1] - lo[1] + 2 * pad) / px)) + 1,
             int(np.ceil((hi[0] - lo[0] + 2 * pad) / px)) + 1)
    dist = _distance(pts, origin, px, shape)
    return dist <= r, origin, px, dist


def _distance(pts, origin, px, shape) -> np.ndarray:
    """Distance (sketch units) of every pixel of the grid to the nearest stroke."""
    seed = np.zeros(shape, dtype=bool)
    for p in pts:
        dense = resample_stroke(p, 0.5 * px)
        c = np.rint((dense - origin) / px).astype(np.int64)
        c = np.clip(c, 0, [shape[1] - 1, shape[0] - 1])
        seed[c[:, 1], c[:, 0]] = True
    if not seed.any():
        return np.full(shape, np.inf)
    return ndimage.distance_transform_edt(~seed) * px


def _closed_strokes(strokes, closed) -> list[np.ndarray]:
    pts = [np.asarray(s, dtype=np.float64).reshape(-1, 2) for s in strokes]
    if closed is not None:
        pts = [np.vstack([p, p[:1]]) if c and len(p) > 2 else p
               for p, c in zip(pts, closed, strict=True)]
    return [p for p in pts if len(p) and np.isfinite(p).all()]


def _inside_share(rest, meshed, origin, px, shape, r, near_own) -> np.ndarray:
    """The part of the whole drawing's inside nearer to this layer's strokes (distance
    ``near_own``) than to any other layer's: pixels of the grid, boolean."""
    meshed = [True] * len(rest) if meshed is None else [bool(m) for m in meshed]
    near_rest = _distance(rest, origin, px, shape)
    drawing = np.minimum(near_own, near_rest) <= r
    inside = ndimage.binary_fill_holes(drawing) & ~drawing
    rivals = [p for p, m in zip(rest, meshed, strict=True) if m]
    near_rival = _distance(rivals, origin, px, shape) if rivals else np.full(shape, np.inf)
    return inside & (near_own <= near_rival)


def _to_pixels(points, origin, px) -> np.ndarray:
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    return (points - origin) / px


def _fill_holes(region: np.ndarray, max_pixels: float, must: np.ndarray):
    """Fill enclosed background areas that are small or hold a must-fill point.

    Returns the new region and one seed point (col, row) deep inside each kept hole.
    """
    labels, n = ndimage.label(~region)
    if n == 0:
        return region, []
    border = np.unique(np.concatenate([labels[0], labels[-1], labels[:, 0], labels[:, -1]]))
    sizes = np.bincount(labels.ravel(), minlength=n + 1)
    fill = sizes <= max_pixels
    if len(must):
        c = np.clip(np.rint(must).astype(np.int64), 0, [region.shape[1] - 1, region.shape[0] - 1])
        fill[labels[c[:, 1], c[:, 0]]] = True
    fill[border] = False
    fill[0] = False
    out = region | fill[labels]
    keep = ~fill
    keep[0] = keep[border] = False  # label 0 is the region itself
    kept = np.flatnonzero(keep)
    if not kept.size:
        return out, []
    # the deepest pixel of each kept hole: well inside it after the outline is resampled
    inside = ndimage.distance_transform_edt(labels > 0)
    return out, [(col, row) for row, col in ndimage.maximum_position(inside, labels, kept)]


def _join_parts(region: np.ndarray, half_width: float) -> np.ndarray:
    """Bridge the connected parts of ``region`` along a minimum spanning tree."""
    labels, n = ndimage.label(region)
    if n <= 1:
        return region
    edge = region & ~ndimage.binary_erosion(region)
    rows, cols = np.nonzero(edge)
    part = labels[rows, cols]
    xy = np.column_stack([cols, rows]).astype(np.float64)
    trees = [cKDTree(xy[part == k]) for k in range(1, n + 1)]
    members = [xy[part == k] for k in range(1, n + 1)]
    dist = np.zeros((n, n))
    pairs = {}
    for a in range(n):
        for b in range(a + 1, n):
            d, j = trees[b].query(members[a])
            i = int(np.argmin(d))
            dist[a, b] = d[i] + 1e-9
            pairs[(a, b)] = (members[a][i], members[b][j[i]])
    mst = minimum_spanning_tree(dist).tocoo()
    out = region.copy()
    yy, xx = np.mgrid[0 : region.shape[0], 0 : region.shape[1]]
    for a, b in zip(mst.row, mst.col, strict=True):
        p, q = pairs[(min(a, b), max(a, b))]
        lo = np.floor(np.minimum(p, q) - half_width - 1).astype(int).clip(0)
        hi = np.ceil(np.maximum(p, q) + half_width + 2).astype(int)
        sx, sy = xx[lo[1] : hi[1], lo[0] : hi[0]], yy[lo[1] : hi[1], lo[0] : hi[0]]
        e = q - p
        t = np.clip(((sx - p[0]) * e[0] + (sy - p[1]) * e[1]) / max(e @ e, 1e-12), 0, 1)
        d = np.hypot(sx - p[0] - t * e[0], sy - p[1] - t * e[1])
        out[lo[1] : hi[1], lo[0] : hi[0]] |= d <= half_width
    return out


def _resample_loop(loop: np.ndarray, step: float) -> np.ndarray:
    closed = np.vstack([loop, loop[:1]])
    seg = np.linalg.norm(np.diff(closed, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    n = int(np.floor(s[-1] / step))
    if n < 3:
        return np.zeros((0, 2))
    t = np.arange(n) * (s[-1] / n)
    return np.column_stack([np.interp(t, s, closed[:, 0]), np.interp(t, s, closed[:, 1])])


def _triangulate(loops, hole_seeds, boundary_step, h):
    verts, segs = [], []
    count = 0
    for loop in loops:
        ring = _resample_loop(loop, boundary_step)
        if len(ring) < 3:
            continue
        idx = np.arange(len(ring)) + count
        verts.append(ring)
        segs.append(np.column_stack([idx, np.roll(idx, -1)]))
        count += len(ring)
    if not verts:
        raise DeformError("the drawing's region is too small to mesh")
    data = {"vertices": np.vstack(verts), "segments": np.vstack(segs)}
    if len(hole_seeds):
        data["holes"] = hole_seeds
    max_area = np.sqrt(3.0) / 4.0 * h * h
    out = triangle.triangulate(data, f"pq30a{max_area:.10f}Q")
    V = np.asarray(out["vertices"], dtype=np.float64)
    F = np.asarray(out["triangles"], dtype=np.int64)
    return _drop_unused(V, F)


def _drop_unused(V: np.ndarray, F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    used = np.zeros(len(V), dtype=bool)
    used[F.ravel()] = True
    remap = np.cumsum(used) - 1
    F = remap[F]
    # Orient every triangle counter-clockwise in (x, y) so signed areas are positive.
    a, b, c = V[used][F[:, 0]], V[used][F[:, 1]], V[used][F[:, 2]]
    cross = (b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0]
    F[cross < 0] = F[cross < 0][:, [0, 2, 1]]
    return V[used], F
