"""Least-squares similarity transform between matched point sets (Umeyama 1991)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Similarity:
    """``y = scale * rotation @ x + translation``.

    Attributes
    ----------
    scale : float
    rotation : ndarray, shape (2, 2)
        Orthogonal: a rotation (determinant +1), or a rotation after a mirror
        (determinant -1) when the fit was allowed to mirror.
    translation : ndarray, shape (2,)
    """

    scale: float
    rotation: np.ndarray
    translation: np.ndarray

    @property
    def linear(self) -> np.ndarray:
        """The linear part ``scale * rotation``, shape (2, 2): what displacements see."""
        return self.scale * self.rotation

    @property
    def mirrored(self) -> bool:
        """True when the transform flips orientation (determinant -1)."""
        return bool(np.linalg.det(self.rotation) < 0)

    @property
    def angle(self) -> float:
        """Rotation angle in radians (in the x-right, y-down pixel axes)."""
        return float(np.arctan2(self.rotation[1, 0], self.rotation[0, 0]))

    def apply(self, points: np.ndarray) -> np.ndarray:
        """Transform points (..., 2)."""
        return np.asarray(points, dtype=np.float64) @ self.linear.T + self.translation

    @classmethod
    def identity(cls) -> Similarity:
        return cls(1.0, np.eye(2), np.zeros(2))


def fit_similarity(src: np.ndarray, dst: np.ndarray, allow_mirror: bool = False) -> Similarity:
    """The rotation, uniform scale and translation that best take ``src`` onto ``dst``.

    Parameters
    ----------
    src, dst : ndarray, shape (N, 2)
        Matched points, N >= 2 and ``src`` not all at one spot.
    allow_mirror : bool
        Let R be any orthogonal matrix (a drawing facing the other way than the video's
        object); by default R is a proper rotation.

    Returns
    -------
    Similarity
        Minimiser of ``sum ||dst_i - (s R src_i + t)||^2``.
    """
    x = np.asarray(src, dtype=np.float64)
    y = np.asarray(dst, dtype=np.float64)
    mx, my = x.mean(axis=0), y.mean(axis=0)
    xc, yc = x - mx, y - my
    var_x = float(np.sum(xc**2)) / len(x)
    if var_x <= 0.0:
        raise ValueError("the source points all lie at one spot; no similarity is defined")
    cov = yc.T @ xc / len(x)
    u, sig, vt = np.linalg.svd(cov)
    det = np.sign(np.linalg.det(u) * np.linalg.det(vt)) or 1.0
    flip = np.diag([1.0, 1.0 if allow_mirror else det])
    rot = u @ flip @ vt
    scale = float(np.sum(sig * np.diag(flip))) / var_x
    return Similarity(scale, rot, my - scale * rot @ mx)
