"""libigl-style entry points: ``precompute(V, F, handles) -> rig``, ``solve(rig, targets) -> U``."""

from __future__ import annotations

import numpy as np

from livesketch.deform.layers import GAMMA_LINK, GAMMA_SKETCH, LayeredRig, LayerMesh
from livesketch.deform.strokes import SAMPLE_SPACING_EDGES, resample_stroke


def mean_edge_length(V: np.ndarray, F: np.ndarray) -> float:
    """Mean length of the mesh's triangle edges."""
    if len(F) == 0:
        return 0.0
    P = V[F]
    return float(np.mean(np.linalg.norm(P - np.roll(P, 1, axis=1), axis=2)))


def precompute(
    V: np.ndarray,
    F: np.ndarray,
    handles: np.ndarray,
    strokes: list[np.ndarray] | None = None,
    closed: list[bool] | None = None,
    rigidity: np.ndarray | None = None,
    sample_spacing: float | None = None,
    gamma_link: float = GAMMA_LINK,
    gamma_sketch: float = GAMMA_SKETCH,
    contact_radius: float | None = None,
) -> LayeredRig:
    """Build and factor the ARAP rig of one mesh.

    Parameters
    ----------
    V : ndarray, shape (n, 2)
        Mesh vertices.
    F : ndarray of int, shape (m, 3)
    handles : ndarray, shape (k, 2)
        Control point rest positions, anywhere inside the mesh (barycentric constraints,
        met exactly). ``k == 0``: the result is the rest mesh; ``k == 1``: the rest mesh
        translated with the handle.
    strokes : list of ndarray, each shape (n_i, 2), optional
        Strokes to preserve (Eq. 3-4). None gives plain ARAP on the mesh.
    closed : list of bool, optional
    rigidity : ndarray, shape (S,), optional
        Per-stroke rigidity multiplier (>= 1); above 1 it also weights the stroke's
        coarse sketch triangles (see :mod:`livesketch.deform.layers`).
    sample_spacing : float, optional
        Stroke sample spacing; default ``SAMPLE_SPACING_EDGES`` mean mesh edge lengths.
    contact_radius : float, optional
        Strokes this close are tied together by contact triangles (see
        :func:`~livesketch.deform.strokes.contact_triangles`); default two mean mesh edge
        lengths, about the dilation radius of a :func:`build_mesh` mesh; 0 ties none.

    Returns
    -------
    rig : LayeredRig
    """
    V = np.asarray(V, dtype=np.float64)
    F = np.asarray(F, dtype=np.int64)
    edge = mean_edge_length(V, F)
    samples, ids, cl = [], [], []
    if strokes:
        h = sample_spacing or SAMPLE_SPACING_EDGES * edge
        closed = closed or [False] * len(strokes)
        for s, (p, c) in enumerate(zip(strokes, closed, strict=True)):
            samples.append(resample_stroke(p, h, c))
            ids.append(s)
            cl.append(bool(c))
    contact = 2.0 * edge if contact_radius is None else float(contact_radius)
    layer = LayerMesh(V, F, samples, ids, cl, contact=contact)
    return LayeredRig([layer], handles, rigidity=rigidity, gamma_link=gamma_link,
                      gamma_sketch=gamma_sketch)


def solve(rig: LayeredRig, targets: np.ndarray) -> np.ndarray:
    """Deformed mesh vertices ``U (n, 2)`` of a one-mesh rig for handle targets ``(k, 2)``."""
    return rig.solve(targets)[0][: rig.layers[0].n_mesh]
