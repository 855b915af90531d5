"""Distortion measures of a deformation: stroke shape residual and triangle MIPS."""

from __future__ import annotations

import numpy as np


def procrustes_residual(rest: np.ndarray, deformed: np.ndarray) -> float:
    """RMS distance after the best similarity fit of ``rest`` onto ``deformed``, over length.

    Parameters
    ----------
    rest, deformed : ndarray, shape (n, 2)
        One stroke's points at rest and deformed.

    Returns
    -------
    float
        ``sqrt(mean |s R p_i + t - q_i|^2) / length(rest)``: 0 when the stroke only moved,
        turned and scaled; larger the more its shape changed.
    """
    P = np.asarray(rest, dtype=np.float64)
    Q = np.asarray(deformed, dtype=np.float64)
    length = float(np.linalg.norm(np.diff(P, axis=0), axis=1).sum()) if len(P) > 1 else 0.0
    if len(P) < 3 or length <= 0:
        return 0.0
    Pc, Qc = P - P.mean(0), Q - Q.mean(0)
    # complex form of the 2-D similarity: q = z p with z = <p, q> / <p, p>
    p = Pc[:, 0] + 1j * Pc[:, 1]
    q = Qc[:, 0] + 1j * Qc[:, 1]
    z = np.vdot(p, q) / max(np.vdot(p, p).real, 1e-300)
    return float(np.sqrt(np.mean(np.abs(z * p - q) ** 2)) / length)


def mips(V: np.ndarray, F: np.ndarray, U: np.ndarray) -> np.ndarray:
    """MIPS energy ``s0/s1 + s1/s0`` of each triangle's map from ``V`` to ``U``: (m,).

    2 for a similarity, growing with anisotropic stretch; ``inf`` for a collapsed or
    flipped triangle.
    """
    P, Q = V[F], U[F]
    A = np.stack([P[:, 1] - P[:, 0], P[:, 2] - P[:, 0]], axis=2)  # columns are edges
    B = np.stack([Q[:, 1] - Q[:, 0], Q[:, 2] - Q[:, 0]], axis=2)
    J = B @ np.linalg.inv(A)
    s = np.linalg.svd(J, compute_uv=False)
    det = np.linalg.det(J)
    with np.errstate(divide="ignore"):
        out = s[:, 0] / s[:, 1] + s[:, 1] / s[:, 0]
    out[(det <= 0) | ~np.isfinite(out)] = np.inf
    return out
