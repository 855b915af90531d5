"""A factored symmetric positive definite sparse matrix: cholespy, or scipy when it is missing.

The ARAP rig factors its matrices once and then only back-substitutes, so the factor is
the one piece of state worth wrapping.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

try:  # cholespy is a declared dependency; the fallback keeps a broken wheel from stopping us
    from cholespy import CholeskySolverD, MatrixType

    HAVE_CHOLESPY = True
except ImportError:  # pragma: no cover - exercised only where cholespy cannot load
    HAVE_CHOLESPY = False


class SparseCholesky:
    """Factor a sparse SPD matrix once; solve for many right-hand sides.

    Parameters
    ----------
    matrix : scipy.sparse matrix, shape (n, n)
        Symmetric positive definite.
    """

    def __init__(self, matrix: sp.spmatrix) -> None:
        csc = sp.csc_matrix(matrix)
        csc.sum_duplicates()
        self.n = csc.shape[0]
        self.backend = "cholespy" if HAVE_CHOLESPY else "scipy-splu"
        if HAVE_CHOLESPY:
            self._solver = CholeskySolverD(
                self.n,
                np.ascontiguousarray(csc.indptr, dtype=np.int32),
                np.ascontiguousarray(csc.indices, dtype=np.int32),
                np.ascontiguousarray(csc.data, dtype=np.float64),
                MatrixType.CSC,
            )
        else:
            from scipy.sparse.linalg import splu

            self._lu = splu(csc)

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        """Return ``matrix^-1 @ rhs`` for ``rhs`` of shape (n,) or (n, r)."""
        b = np.ascontiguousarray(rhs, dtype=np.float64)
        if not HAVE_CHOLESPY:
            return self._lu.solve(b)
        x = np.empty_like(b)
        self._solver.solve(b, x)
        return x
