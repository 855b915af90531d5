"""Two-step as-rigid-as-possible deformation (Igarashi, Moscovich & Hughes 2005), solver core.

The system is any set of rest points ``X`` and triangles over them (a mesh, plus the
sketch and link triangles of stroke preservation), each triangle in a weight group (the
gamma of Eq. 3 times a stroke's rigidity), and point constraints ``C @ U = D``: each row
of ``C`` is a barycentric combination of unknowns (a control point inside a triangle) or
the difference of two (a joint shared by two layers).

Constraints are met **exactly** through Lagrange multipliers on a positive definite
matrix: ``K = E + C^T C``, where ``E`` is the energy's matrix; the added ``C^T C`` vanishes
on the feasible set, so it changes nothing there but makes ``K`` factorable by sparse
Cholesky. With ``Z = K^-1 C^T`` and ``S = C Z`` precomputed, a frame costs one
back-substitution (step 2) plus small dense products: step 1 has no right-hand side but
the constraints, so its whole solve is one precomputed dense map ``U1 = Z S^-1 D``.

Changing group weights (a rigidity slider) re-sums cached per-group matrix entries and
re-factors; nothing is rebuilt from the geometry.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp

from livesketch.core.errors import DeformError
from livesketch.deform.cholesky import SparseCholesky

_ORDERINGS = ((0, 1, 2), (1, 2, 0), (2, 0, 1))
_EDGES = ((0, 1), (1, 2), (2, 0))


class _WeightedPattern:
    """Sparse matrix ``sum_g w_g M_g`` on a fixed pattern, re-summed in one bincount."""

    def __init__(self, n: int, rows, cols, vals, groups, n_groups: int) -> None:
        key = cols.astype(np.int64) * n + rows  # column-major order = CSC order
        pattern, pidx = np.unique(key, return_inverse=True)
        red_key = pidx.astype(np.int64) * n_groups + groups
        red, inv = np.unique(red_key, return_inverse=True)
        self.red_val = np.bincount(inv, weights=vals, minlength=red.size)
        self.red_pos = red // n_groups
        self.red_grp = red % n_groups
        self.indices = (pattern % n).astype(np.int32)
        pcols = pattern // n
        self.indptr = np.searchsorted(pcols, np.arange(n + 1)).astype(np.int32)
        self.n, self.nnz = n, pattern.size

    def matrix(self, weights: np.ndarray) -> sp.csc_matrix:
        data = np.bincount(self.red_pos, weights=self.red_val * weights[self.red_grp],
                           minlength=self.nnz)
        return sp.csc_matrix((data, self.indices, self.indptr), shape=(self.n, self.n))


def _degenerate(P: np.ndarray, tol: float = 1e-6) -> np.ndarray:
    """Triangles (m, 3, 2) whose area is negligible against their longest edge squared."""
    e1, e2 = P[:, 1] - P[:, 0], P[:, 2] - P[:, 0]
    cross = np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
    longest = np.max(np.linalg.norm(P - np.roll(P, 1, axis=1), axis=2), axis=1) ** 2
    return ~(cross > tol * np.maximum(longest, 1e-300))


class ArapSystem:
    """Precomputed two-step ARAP over rest points ``X`` with exact point constraints.

    Parameters
    ----------
    X : ndarray, shape (N, 2)
        Rest positions of all unknowns.
    tris : ndarray of int, shape (m, 3)
        Triangles over ``X``; degenerate ones are dropped here.
    groups : ndarray of int, shape (m,)
        Weight group of each triangle, in ``range(len(weights))``.
    weights : ndarray, shape (G,)
        Weight of each group (positive).
    C : scipy.sparse matrix, shape (c, N)
        Point constraints: row r asks ``C[r] @ U == D[r]``.
    names : list of str, length c, optional
        How to name each constraint in error messages.

    Notes
    -----
    With no constraint the result is the rest shape; with one it is the rest shape
    translated by that constraint's displacement (step 1 is singular below two points,
    so these cases are answered directly). Otherwise every constraint row's rest
    position must be distinct (checked), and the triangles must connect all unknowns.
    """

    def __init__(self, X, tris, groups, weights, C, names=None) -> None:
        X = np.asarray(X, dtype=np.float64)
        tris = np.asarray(tris, dtype=np.int64).reshape(-1, 3)
        groups = np.asarray(groups, dtype=np.int64).reshape(-1)
        keep = ~_degenerate(X[tris]) if len(tris) else np.zeros(0, dtype=bool)
        self.tris, self.groups = tris[keep], groups[keep]
        self.X = X
        self.N = len(X)
        self.C = sp.csr_matrix(C, shape=(C.shape[0], self.N))
        self.c = self.C.shape[0]
        self.names = list(names) if names is not None else [str(i) for i in range(self.c)]
        self.n_groups = int(len(weights))
        P = X[self.tris]
        self._rest_centred = P - P.mean(axis=1, keepdims=True)
        self._rest_edges = np.stack([P[:, j] - P[:, i] for i, j in _EDGES], axis=1)
        self._build_patterns()
        e = np.array(_EDGES)
        ei, ej = self.tris[:, e[:, 0]].ravel(), self.tris[:, e[:, 1]].ravel()
        m3 = ei.size
        # Step 2b right-hand side: B^T (w_e * fitted edge), B the (edge x vertex) incidence.
        self._Bt = sp.csr_matrix(
            (np.concatenate([-np.ones(m3), np.ones(m3)]),
             (np.concatenate([ei, ej]), np.concatenate([np.arange(m3)] * 2))),
            shape=(self.N, m3),
        )
        self.set_weights(weights)

    # -- precompute -------------------------------------------------------------------
    def _build_patterns(self) -> None:
        N, G = self.N, self.n_groups
        P = self.X[self.tris]
        rows1, cols1, vals1, grp1 = [], [], [], []
        for a_, b_, k_ in _ORDERINGS:
            i, j, k = self.tris[:, a_], self.tris[:, b_], self.tris[:, k_]
            e = P[:, b_] - P[:, a_]
            d = P[:, k_] - P[:, a_]
            ee = np.einsum("ij,ij->i", e, e)
            a = np.einsum("ij,ij->i", d, e) / ee
            b = (d[:, 1] * e[:, 0] - d[:, 0] * e[:, 1]) / ee  # d . R90 e, R90 e = (-e_y, e_x)
            one = np.ones_like(a)
            # residual_x = x_k + (a-1) x_i - a x_j + b y_j - b y_i
            # residual_y = y_k + (a-1) y_i - a y_j - b x_j + b x_i
            for idx, coef in (
                ((k, i, j, N + j, N + i), (one, a - 1, -a, b, -b)),
                ((N + k, N + i, N + j, j, i), (one, a - 1, -a, -b, b)),
            ):
                ix = np.stack(idx, axis=1)
                cf = np.stack(coef, axis=1)
                rows1.append(np.repeat(ix, 5, axis=1).ravel())
                cols1.append(np.tile(ix, (1, 5)).ravel())
                vals1.append((cf[:, :, None] * cf[:, None, :]).reshape(-1))
                grp1.append(np.repeat(self.groups, 25))
        # The constraint regulariser C^T C is one more group with fixed weight 1.
        CtC = (self.C.T @ self.C).tocoo()
        c1r = np.concatenate([CtC.row, CtC.row + N])
        c1c = np.concatenate([CtC.col, CtC.col + N])
        c1v = np.concatenate([CtC.data, CtC.data])
        self._K1 = _WeightedPattern(
            2 * N,
            np.concatenate(rows1 + [c1r]), np.concatenate(cols1 + [c1c]),
            np.concatenate(vals1 + [c1v]),
            np.concatenate(grp1 + [np.full(c1r.size, G)]), G + 1,
        )
        rows2, cols2, vals2, grp2 = [], [], [], []
        for i_, j_ in _EDGES:
            i, j = self.tris[:, i_], self.tris[:, j_]
            rows2 += [i, j, i, j]
            cols2 += [i, j, j, i]
            vals2 += [np.ones(i.size), np.ones(i.size), -np.ones(i.size), -np.ones(i.size)]
            grp2 += [self.groups] * 4
        self._K2 = _WeightedPattern(
            N,
            np.concatenate(rows2 + [CtC.row]), np.concatenate(cols2 + [CtC.col]),
            np.concatenate(vals2 + [CtC.data]),
            np.concatenate(grp2 + [np.full(CtC.row.size, G)]), G + 1,
        )

    def set_weights(self, weights) -> None:
        """Re-weight the groups and re-factor (the rigidity slider path)."""
        w = np.asarray(weights, dtype=np.float64).reshape(-1)
        if w.size != self.n_groups or not np.all(np.isfinite(w)) or np.any(w <= 0):
            raise DeformError("triangle group weights must be positive numbers")
        self.weights = w
        self._edge_w = np.repeat(w[self.groups], 3)[:, None]
        if self.c < 2:
            return
        wg = np.append(w, 1.0)
        Ct = self.C.T.tocsc()
        C1t = sp.block_diag([Ct, Ct]).toarray()
        try:
            K1 = SparseCholesky(self._K1.matrix(wg))
            Z1 = K1.solve(C1t)
            self._K2f = SparseCholesky(self._K2.matrix(wg))
            self._Z2 = self._K2f.solve(Ct.toarray())
        except (RuntimeError, ValueError) as exc:
            raise DeformError(
                "the mesh cannot be factored with these control points; "
                "check that every part of the drawing is connected"
            ) from exc
        S1 = sp.block_diag([self.C, self.C]) @ Z1
        S2 = self.C @ self._Z2
        self._M1 = Z1 @ self._inverse(S1)
        self._S2inv = self._inverse(S2)
        if not (np.all(np.isfinite(self._M1)) and np.all(np.isfinite(self._Z2))):
            raise DeformError("the mesh cannot be factored with these control points")

    def _inverse(self, S: np.ndarray) -> np.ndarray:
        S = 0.5 * (S + S.T)
        try:
            f = sla.cho_factor(S)
            inv = sla.cho_solve(f, np.eye(len(S)))
        except np.linalg.LinAlgError:
            inv = None
        if inv is None or np.linalg.cond(S) > 1e12:
            raise DeformError(
                "the control points over-constrain the mesh: several coincide or lie in one "
                f"small triangle (points {', '.join(self.names)}); move them apart"
            )
        return inv

    # -- per frame --------------------------------------------------------------------
    def _check(self, D) -> np.ndarray:
        D = np.asarray(D, dtype=np.float64)
        if D.shape != (self.c, 2):
            raise DeformError(
                f"expected {self.c} constraint targets of (x, y), got shape {D.shape}"
            )
        if not np.all(np.isfinite(D)):
            bad = [self.names[i] for i in np.nonzero(~np.isfinite(D).all(axis=1))[0]]
            raise DeformError(f"targets are not finite numbers for points {', '.join(bad)}")
        return D

    def _few(self, D) -> np.ndarray | None:
        if self.c == 0:
            return self.X.copy()
        if self.c == 1:
            return self.X + (D[0] - self.C @ self.X)[0]
        return None

    def step1(self, D) -> np.ndarray:
        """Scale-free similarity solve: ``U1 (N, 2)`` for targets ``D (c, 2)``."""
        D = self._check(D)
        few = self._few(D)
        if few is not None:
            return few
        u = self._M1 @ np.concatenate([D[:, 0], D[:, 1]])
        return np.column_stack([u[: self.N], u[self.N :]])

    def solve(self, D) -> np.ndarray:
        """Both steps: the deformed positions ``U (N, 2)`` for targets ``D (c, 2)``."""
        D = self._check(D)
        few = self._few(D)
        if few is not None:
            return few
        U1 = self.step1(D)
        fitted = self._fit(U1)
        b = self._Bt @ (self._edge_w * fitted) + self.C.T @ D
        y = self._K2f.solve(b)
        lam = self._S2inv @ (self.C @ y - D)
        return y - self._Z2 @ lam

    def _fit(self, U1: np.ndarray) -> np.ndarray:
        """Step 2a: each rest triangle rotated onto the step-1 result; its edges (3m, 2)."""
        Q = U1[self.tris]
        Q = Q - Q.mean(axis=1, keepdims=True)
        P = self._rest_centred
        c = np.einsum("tkd,tkd->t", P, Q)
        s = np.einsum("tk,tk->t", P[:, :, 0], Q[:, :, 1]) - np.einsum(
            "tk,tk->t", P[:, :, 1], Q[:, :, 0]
        )
        r = np.hypot(c, s)
        flat = r < 1e-300
        c = np.where(flat, 1.0, c / np.where(flat, 1.0, r))
        s = np.where(flat, 0.0, s / np.where(flat, 1.0, r))
        E = self._rest_edges
        fx = c[:, None] * E[:, :, 0] - s[:, None] * E[:, :, 1]
        fy = s[:, None] * E[:, :, 0] + c[:, None] * E[:, :, 1]
        return np.stack([fx.ravel(), fy.ravel()], axis=1)

    def energy(self, U: np.ndarray) -> float:
        """Step-2 energy ``sum_t w_t sum_edges |(u_j - u_i) - R_t (x_j - x_i)|^2`` of ``U``.

        ``R_t`` is each triangle's best rotation onto ``U`` itself (the ARAP energy of
        Eq. 4 with the rotations re-fitted), so any ``U`` can be scored.
        """
        fitted = self._fit(np.asarray(U, dtype=np.float64))
        e = np.array(_EDGES)
        cur = (U[self.tris[:, e[:, 1]]] - U[self.tris[:, e[:, 0]]]).reshape(-1, 2)
        return float(np.sum(self._edge_w * (cur - fitted) ** 2))
