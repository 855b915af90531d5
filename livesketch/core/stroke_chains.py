"""Strokes split into pieces that still make one line (numpy, no Qt).

A brush paints part of a stroke: the rigidity, decoration and layer brushes give their
role to the span under the brush only, so the stroke is cut there into pieces
(:func:`cut_polyline`), each an ordinary stroke with its own role. A piece records the
stroke it continues (``Stroke.continues``); :func:`chains` puts the pieces back in
order, so the deformation lays a chain out as one polyline (:mod:`livesketch.deform.animate`)
and every exporter draws it as one continuous line, without gaps or doubled ends.

Splitting keeps every later stage unchanged (the model, the rig and the exporters
already work per stroke); the alternative, a role per stroke point, would have had each
of them cut the stroke into runs itself.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def arc_lengths(points: np.ndarray, closed: bool = False) -> np.ndarray:
    """Arc length at each point of a polyline, shape (n,) (closed: (n + 1,), back to the start)."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if closed and len(p) > 2:
        p = np.vstack([p, p[:1]])
    return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])


def _point_at(ring: np.ndarray, s: np.ndarray, t: float) -> np.ndarray:
    return np.array([np.interp(t, s, ring[:, 0]), np.interp(t, s, ring[:, 1])])


def _between(ring: np.ndarray, s: np.ndarray, a: float, b: float) -> np.ndarray:
    """The polyline from arc length ``a`` to ``b`` (a < b), its own points kept inside."""
    inside = (s > a) & (s < b)
    return np.vstack([_point_at(ring, s, a), ring[inside], _point_at(ring, s, b)])


def cut_polyline(points: np.ndarray, closed: bool, at: Sequence[float]) -> list[np.ndarray]:
    """Cut a polyline at arc-length positions into pieces that share their cut points.

    Parameters
    ----------
    points : ndarray, shape (n, 2)
    closed : bool
        A closed polyline is cut into ``len(at)`` open pieces going round from
        ``at[0]``, the last ending where the first starts; an open one into
        ``len(at) + 1`` pieces from its start to its end.
    at : sequence of float
        Strictly increasing positions, inside ``(0, length)`` for an open polyline,
        ``[0, length)`` for a closed one.

    Returns
    -------
    pieces : list of ndarray, each shape (m_i, 2), m_i >= 2
        Consecutive pieces share an end point (exactly: the same interpolated point).
        At rest, drawn one after the other, they are the same line as ``points``.
    """
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    ring = np.vstack([p, p[:1]]) if closed and len(p) > 2 else p
    s = arc_lengths(p, closed)
    at = [float(a) for a in at]
    if any(b <= a for a, b in zip(at, at[1:], strict=False)):
        raise ValueError("cut positions must be strictly increasing")
    length = float(s[-1])
    lo_ok = (lambda a: 0.0 <= a < length) if closed else (lambda a: 0.0 < a < length)
    if not at or not all(lo_ok(a) for a in at):
        raise ValueError(f"cut positions must lie along the stroke (length {length:g})")
    if not closed:
        ends = [0.0, *at, length]
        return [_between(ring, s, a, b) for a, b in zip(ends, ends[1:], strict=False)]
    pieces = [_between(ring, s, a, b) for a, b in zip(at, at[1:], strict=False)]
    # the last piece goes from the last cut round through the start to the first cut
    last = _between(ring, s, at[-1], length)
    if at[0] > 0.0:
        last = np.vstack([last[:-1], _between(ring, s, 0.0, at[0])])
    return pieces + [last]


def chains(continues: Sequence[int]) -> list[tuple[list[int], bool]]:
    """Strokes in chains of pieces, each chain in order along its line.

    Parameters
    ----------
    continues : sequence of int, length S
        For each stroke, the index of the stroke it continues, or -1 (a stroke that
        starts a line, or whose predecessor is gone: erased).

    Returns
    -------
    chains : list of (list of int, bool)
        Stroke indices of each chain in order, and whether the chain is closed (its
        pieces continue each other round a cycle). Chains are listed by their first
        piece's index; every stroke is in exactly one. Where two strokes continue the
        same one, the first of them does, the other starts a line of its own.
    """
    n = len(continues)
    nxt = np.full(n, -1, dtype=np.int64)
    starts = []
    for s, prev in enumerate(continues):
        prev = int(prev)
        if 0 <= prev < n and prev != s and nxt[prev] < 0:
            nxt[prev] = s
        else:
            starts.append(s)
    seen = np.zeros(n, dtype=bool)
    out = []

    def walk(first):
        order, s = [], first
        while s >= 0 and not seen[s]:
            seen[s] = True
            order.append(int(s))
            s = nxt[s]
        return order, bool(s == first)

    for first in starts:
        order, _ = walk(first)
        out.append((order, False))
    for first in range(n):  # what is left lies on cycles: closed lines
        if not seen[first]:
            order, closed = walk(first)
            out.append((order, closed))
    out.sort(key=lambda c: min(c[0]))
    return out


def stroke_continues(sketch) -> list[int]:
    """For each stroke of a Sketch, the index of the stroke it continues, or -1."""
    index = {st.id: k for k, st in enumerate(sketch.strokes)}
    return [index.get(st.continues, -1) if st.continues is not None else -1
            for st in sketch.strokes]
