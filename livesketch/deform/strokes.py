"""Stroke samples, sketch triangles and link triangles for stroke-preserving ARAP (Fig. 8).

Each deformable stroke is resampled evenly by arc length (``SAMPLE_SPACING_EDGES`` mean
mesh edges apart by default). Every three consecutive samples make a sketch triangle;
each sample is linked to the three vertices of the mesh triangle it falls in by three
link triangles. The solver drops triangles with coincident corners; collinear ones are
kept (see :func:`livesketch.deform.arap._degenerate` for why this departs from the paper).
Strokes that touch or nearly touch are also tied to each other by contact triangles
(:func:`contact_triangles`), an addition to the paper: with links as weak as gamma_l =
0.01 two separately drawn strokes that meet would otherwise slide apart at the junction.
Each stroke also gets coarse sketch triangles on samples 2, 4, 8, ... apart
(:func:`coarse_sketch_triangles`), another addition: they weigh nothing at rigidity 1
and are what makes a rigidity multiplier keep a long stroke's shape as a whole (see
:mod:`livesketch.deform.layers`).

The output stroke keeps the user's own points: each original point is written in the
frame of its nearest sample segment, ``p = s_a + alpha * e + beta * R90 e`` with
``e = s_b - s_a``, and re-placed in that segment's deformed frame. A point on the
sampled polyline is thus interpolated along it, and a corner the sampling cut keeps its
offset, turning and scaling with the segment.
"""

from __future__ import annotations

import numpy as np

#: Default stroke sample spacing, in mean mesh edge lengths. It was chosen with only the
#: paper's consecutive-sample sketch triangles: those see only the turn between two
#: neighbouring sample segments, so a stroke sampled much finer is a soft chain under the
#: link triangles (rigidity x10 cut the benchmark residuals to 0.2-0.94 of plain ARAP at
#: 1 edge, 0.01-0.84 at 4); much coarser loses the detail of the motion. The coarse
#: sketch triangles (:func:`coarse_sketch_triangles`) now give a rigid stroke its
#: long-range shape at any spacing; 4 edges is kept for the rigidity-1 result and for
#: the number of unknowns (the slider's low-rank update is sized by a stroke's samples).
SAMPLE_SPACING_EDGES = 4.0


def resample_stroke(points: np.ndarray, spacing: float, closed: bool = False) -> np.ndarray:
    """Evenly spaced samples along a polyline, end points included.

    Parameters
    ----------
    points : ndarray, shape (n, 2)
    spacing : float
        Target distance between samples (the last interval is adjusted to fit).
    closed : bool
        Whether the stroke returns to its start (the closing segment is sampled too and
        the start is not repeated).

    Returns
    -------
    samples : ndarray, shape (k, 2)
        ``k = 1`` for a dot or a stroke of zero length, otherwise ``k >= 2`` (``>= 3``
        for a closed stroke).
    """
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if closed and len(p) > 2:
        p = np.vstack([p, p[:1]])
    seg = np.linalg.norm(np.diff(p, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    if len(p) < 2 or s[-1] <= 1e-12:
        return p[:1].copy()
    n = max(3 if closed else 1, int(np.ceil(s[-1] / spacing)))
    t = np.linspace(0.0, s[-1], n + 1)
    out = np.column_stack([np.interp(t, s, p[:, 0]), np.interp(t, s, p[:, 1])])
    return out[:-1] if closed else out


def sketch_triangles(counts: np.ndarray, closed: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Triangles of every three consecutive samples, strokes' samples concatenated.

    Parameters
    ----------
    counts : ndarray of int, shape (S,)
        Samples per stroke.
    closed : ndarray of bool, shape (S,)

    Returns
    -------
    tris : ndarray of int, shape (m, 3)
        Indices into the concatenated samples.
    stroke : ndarray of int, shape (m,)
        The stroke each triangle belongs to.
    """
    tris, owner = [], []
    start = 0
    for s, (k, c) in enumerate(zip(counts, closed, strict=True)):
        k = int(k)
        if k >= 3:
            idx = np.arange(k) + start
            if c:
                t = np.column_stack([np.roll(idx, 1), idx, np.roll(idx, -1)])
            else:
                t = np.column_stack([idx[:-2], idx[1:-1], idx[2:]])
            tris.append(t)
            owner.append(np.full(len(t), s))
        start += k
    if not tris:
        return np.zeros((0, 3), dtype=np.int64), np.zeros(0, dtype=np.int64)
    return np.vstack(tris).astype(np.int64), np.concatenate(owner).astype(np.int64)


def coarse_sketch_triangles(
    counts: np.ndarray, closed: np.ndarray, points: np.ndarray | None = None,
    min_edge_ratio: float = 0.25,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Sketch triangles on samples ``d`` apart, ``d = 2, 4, 8, ...``: a stroke's long-range shape.

    A sketch triangle of three consecutive samples (Eq. 3-4) only sees the turn between
    two neighbouring segments, so a long stroke can still bend as a whole through many
    small turns that each cost little: on the benchmark's heart (an outline of 41
    samples driven by a folding interior) rigidity x10 cut its residual by only 16 %.
    Triangles ``(i, i + d, i + 2d)`` see the stroke's shape at every scale up to its
    length, so a stroke whose energy includes them keeps its shape globally, not just
    locally. Collinear ones are kept (they keep a straight stroke straight).

    Parameters
    ----------
    counts : ndarray of int, shape (S,)
        Samples per stroke.
    closed : ndarray of bool, shape (S,)
    points : ndarray, shape (sum(counts), 2), optional
        The concatenated samples. When given, triangles whose shortest edge is below
        ``min_edge_ratio`` of their longest are left out: where a stroke doubles back
        (a hairpin, a loop closing on itself) the span's two ends nearly meet, and
        Igarashi's coefficients, which divide by an edge's squared length, would make
        that one triangle far stiffer than the rest (an ill-conditioned matrix). The
        consecutive-sample triangles and the other scales still hold that part.
    min_edge_ratio : float

    Returns
    -------
    tris : ndarray of int, shape (m, 3)
        Indices into the concatenated samples. An open stroke of ``k`` samples gets
        scales ``d`` with ``2d <= k - 1``, ``k - 2d`` triangles each; a closed one
        scales with ``2d < k``, ``k`` triangles each (indices wrap around; ``d`` when
        ``k = 3d``, each triangle once), before the filter above.
    stroke : ndarray of int, shape (m,)
        The stroke each triangle belongs to.
    span : ndarray of int, shape (m,)
        Its scale ``d``, in sample spacings.
    """
    tris, owner, span = [], [], []
    start = 0
    for s, (k, c) in enumerate(zip(counts, closed, strict=True)):
        k = int(k)
        d = 2
        while (2 * d < k) if c else (2 * d <= k - 1):
            # closed with k = 3d: (i, i + d, i + 2d) for i, i + d and i + 2d is one
            # triangle, which would weigh that scale three times
            i = np.arange(k - 2 * d) if not c else np.arange(d if 3 * d == k else k)
            t = np.column_stack([i, (i + d) % k, (i + 2 * d) % k]) + start
            tris.append(t)
            owner.append(np.full(len(t), s))
            span.append(np.full(len(t), d))
            d *= 2
        start += k
    if not tris:
        empty = np.zeros(0, dtype=np.int64)
        return np.zeros((0, 3), dtype=np.int64), empty, empty.copy()
    tris = np.vstack(tris).astype(np.int64)
    owner = np.concatenate(owner).astype(np.int64)
    span = np.concatenate(span).astype(np.int64)
    if points is not None:
        P = np.asarray(points, dtype=np.float64)[tris]
        lengths = np.linalg.norm(P - np.roll(P, 1, axis=1), axis=2)
        keep = lengths.min(axis=1) >= min_edge_ratio * lengths.max(axis=1)
        tris, owner, span = tris[keep], owner[keep], span[keep]
    return tris, owner, span


def link_triangles(sample_tri: np.ndarray, F: np.ndarray, first_sample: int) -> np.ndarray:
    """Three link triangles per sample: the sample with each edge of its mesh triangle.

    Parameters
    ----------
    sample_tri : ndarray of int, shape (k,)
        Mesh triangle holding each sample.
    F : ndarray of int, shape (m, 3)
    first_sample : int
        Index of sample 0 among the unknowns (samples follow the mesh vertices).

    Returns
    -------
    tris : ndarray of int, shape (3k, 3)
    """
    s = np.arange(len(sample_tri)) + first_sample
    f = F[sample_tri]
    return np.vstack([
        np.column_stack([s, f[:, 0], f[:, 1]]),
        np.column_stack([s, f[:, 1], f[:, 2]]),
        np.column_stack([s, f[:, 2], f[:, 0]]),
    ]).astype(np.int64)


def segment_frames(points: np.ndarray, samples: np.ndarray, closed: bool = False):
    """Write each original point in the frame of its nearest sample segment.

    Parameters
    ----------
    points : ndarray, shape (n, 2)
        The stroke's own points.
    samples : ndarray, shape (k, 2)
        Its evenly spaced samples.
    closed : bool

    Returns
    -------
    seg : ndarray of int, shape (n, 2)
        Sample indices ``(a, b)`` of each point's segment (``a == b`` for a one-sample
        stroke: the point keeps its offset from that sample).
    coords : ndarray, shape (n, 2)
        ``(alpha, beta)`` with ``p = s_a + alpha e + beta R90 e``, ``e = s_b - s_a``, or the
        plain offset ``p - s_a`` when ``a == b``.
    """
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    k = len(samples)
    if k == 1:
        return np.zeros((len(p), 2), dtype=np.int64), p - samples[0]
    a = np.arange(k - 1)
    if closed:
        a = np.arange(k)
    b = (a + 1) % k
    sa, e = samples[a], samples[b] - samples[a]
    ee = np.maximum(np.einsum("ij,ij->i", e, e), 1e-300)
    # blocks of points, so the (points, segments, 2) arrays stay near 2^22 values
    block = max(1, 2**22 // (2 * len(a)))
    best = np.empty(len(p), dtype=np.int64)
    for lo in range(0, len(p), block):
        d = p[lo:lo + block, None, :] - sa[None]  # (block, segs, 2)
        t = np.clip(np.einsum("nsd,sd->ns", d, e) / ee, 0.0, 1.0)
        best[lo:lo + block] = np.argmin(np.linalg.norm(d - t[..., None] * e[None], axis=2),
                                        axis=1)
    dd, eb = p - sa[best], e[best]
    alpha = np.einsum("ij,ij->i", dd, eb) / ee[best]
    beta = (dd[:, 1] * eb[:, 0] - dd[:, 0] * eb[:, 1]) / ee[best]
    return np.column_stack([a[best], b[best]]), np.column_stack([alpha, beta])


def apply_segment_frames(
    samples_now: np.ndarray, seg: np.ndarray, coords: np.ndarray
) -> np.ndarray:
    """Re-place points (see :func:`segment_frames`) on deformed samples ``(k, 2)``: (n, 2)."""
    sa = samples_now[seg[:, 0]]
    e = samples_now[seg[:, 1]] - sa
    single = seg[:, 0] == seg[:, 1]
    out = sa + coords[:, :1] * e + coords[:, 1:] * np.column_stack([-e[:, 1], e[:, 0]])
    out[single] = sa[single] + coords[single]
    return out


def merge_with_samples(points: np.ndarray, samples: np.ndarray, closed: bool = False) -> np.ndarray:
    """The stroke's own points with its samples inserted in order along it.

    A polyline stroke with long straight segments (two points per segment, as SVG
    import gives) would otherwise be drawn as straight chords between its corners even
    where the mesh bends it; with the samples inserted it is drawn through its own
    deformed samples, and its corners are kept.

    Parameters
    ----------
    points : ndarray, shape (n, 2)
    samples : ndarray, shape (k, 2)
        From :func:`resample_stroke` with the same ``closed``.
    closed : bool

    Returns
    -------
    merged : ndarray, shape (n', 2)
        At rest the same polyline as ``points`` (samples lie on it), ``n' <= n + k``.
    """
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    k = len(samples)
    if k < 2 or len(p) < 2:
        return p.copy()
    ring = np.vstack([p, p[:1]]) if closed else p
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(ring, axis=0), axis=1))])
    length = s[-1]
    t = np.arange(k) * (length / (k if closed else k - 1))
    param = np.concatenate([s[: len(p)], t])
    pts = np.vstack([p, samples])
    is_sample = np.concatenate([np.zeros(len(p), bool), np.ones(k, bool)])
    order = np.lexsort((is_sample, param))
    param, pts, is_sample = param[order], pts[order], is_sample[order]
    # drop a sample that lands on one of the stroke's own points
    dup = np.zeros(len(param), dtype=bool)
    dup[1:] = (np.diff(param) <= 1e-9 * max(length, 1e-300)) & is_sample[1:]
    return pts[~dup]


def contact_triangles(
    samples: list[np.ndarray], closed: list[bool], reach: float
) -> np.ndarray:
    """Triangles tying strokes that touch or nearly touch, so they move as one.

    Each stroke is held to the mesh only by its link triangles, at the small weight
    gamma_l, while its sketch triangles keep its own shape; where two strokes meet (a
    tail drawn onto a body outline, a fin ending on it) each keeps its own shape and
    they slide apart along the mesh. A contact triangle fixes a sample of one stroke in
    the frame of the nearest sample segment of another (the same scale-free rigid
    term as a sketch triangle), so the junction keeps its shape as well as the strokes.

    Parameters
    ----------
    samples : list of ndarray, each shape (k_i, 2)
        Samples of each stroke, concatenated in this order among the unknowns.
    closed : list of bool
    reach : float
        Samples within this distance of another stroke's sample polyline are tied to it
        (the mesh's dilation radius: strokes that close share one piece of mesh).

    Returns
    -------
    tris : ndarray of int, shape (m, 3)
        Indices into the concatenated samples. A sample that coincides with a segment
        end of the other stroke (strokes sharing an end point) gets two triangles, it
        and that end each with the segment's other end and the sample's neighbour, so
        both keep one place.
    """
    from scipy.spatial import cKDTree

    counts = [len(s) for s in samples]
    if len(samples) < 2 or reach <= 0:
        return np.zeros((0, 3), dtype=np.int64)
    start = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
    P = np.vstack(samples)
    owner = np.repeat(np.arange(len(samples)), counts)
    sa, sb = [], []
    for s, (k, c) in enumerate(zip(counts, closed, strict=True)):
        if k < 2:
            continue
        a = np.arange(k - 1) if not (c and k > 2) else np.arange(k)
        sa.append(start[s] + a)
        sb.append(start[s] + (a + 1) % k)
    if not sa:
        return np.zeros((0, 3), dtype=np.int64)
    sa, sb = np.concatenate(sa), np.concatenate(sb)
    mid = 0.5 * (P[sa] + P[sb])
    half = 0.5 * float(np.max(np.linalg.norm(P[sb] - P[sa], axis=1)))
    near = cKDTree(mid).query_ball_point(P, r=reach + half)
    n_near = np.array([len(c) for c in near])
    if n_near.sum() == 0:
        return np.zeros((0, 3), dtype=np.int64)
    pi = np.repeat(np.arange(len(P)), n_near)
    si = np.concatenate([np.asarray(c, dtype=np.int64) for c in near if len(c)])
    other = owner[sa[si]]
    keep = other != owner[pi]
    pi, si, other = pi[keep], si[keep], other[keep]
    a, e = P[sa[si]], P[sb[si]] - P[sa[si]]
    ee = np.maximum(np.einsum("ij,ij->i", e, e), 1e-300)
    t = np.clip(np.einsum("ij,ij->i", P[pi] - a, e) / ee, 0.0, 1.0)
    d = np.linalg.norm(P[pi] - a - t[:, None] * e, axis=1)
    ok = d <= reach
    pi, si, other, d = pi[ok], si[ok], other[ok], d[ok]
    # the nearest segment of each other stroke, per sample
    order = np.lexsort((d, other, pi))
    pi, si, other = pi[order], si[order], other[order]
    first = np.ones(len(pi), dtype=bool)
    first[1:] = (pi[1:] != pi[:-1]) | (other[1:] != other[:-1])
    pi, si = pi[first], si[first]
    i, j = sa[si], sb[si]
    # Where the sample sits on a segment end (within a thousandth of the segment), the
    # plain triangle is degenerate: tie both to the other end and the sample's neighbour.
    seg_len = np.linalg.norm(P[j] - P[i], axis=1)
    gap_i = np.linalg.norm(P[pi] - P[i], axis=1)
    gap_j = np.linalg.norm(P[pi] - P[j], axis=1)
    on_i = gap_i <= 1e-3 * seg_len
    on_j = ~on_i & (gap_j <= 1e-3 * seg_len)
    plain = ~(on_i | on_j)
    tris = [np.column_stack([pi[plain], i[plain], j[plain]])]
    shared = on_i | on_j
    if shared.any():
        p = pi[shared]
        end = np.where(on_i[shared], i[shared], j[shared])
        far = np.where(on_i[shared], j[shared], i[shared])
        s_of = owner[p]
        nxt = p + 1
        last = nxt >= start[s_of + 1]
        nxt = np.where(last, p - 1, nxt)
        has_nb = np.asarray(counts)[s_of] >= 2
        p, end, far, nxt = p[has_nb], end[has_nb], far[has_nb], nxt[has_nb]
        tris += [np.column_stack([p, far, nxt]), np.column_stack([end, far, nxt])]
    return np.vstack(tris).astype(np.int64)
