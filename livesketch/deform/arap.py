"""Two-step as-rigid-as-possible deformation (Igarashi, Moscovich & Hughes 2005), solver core.

The system is any set of rest points ``X`` and triangles over them (a mesh, plus the
sketch and link triangles of stroke preservation), each triangle in a weight group (the
gamma of Eq. 3 times a stroke's rigidity) and with a fixed factor of its own (1, or the
normalisation of a coarse sketch triangle), and point constraints ``C @ U = D``: each row
of ``C`` is a barycentric combination of unknowns (a control point inside a triangle) or
the difference of two (a joint shared by two layers).

Constraints are met **exactly** through Lagrange multipliers on a positive definite
matrix: ``K = E + C^T C``, where ``E`` is the energy's matrix; the added ``C^T C`` vanishes
on the feasible set, so it changes nothing there but makes ``K`` factorable by sparse
Cholesky. With ``Z = K^-1 C^T`` and ``S = C Z`` precomputed, a frame costs one
back-substitution (step 2) plus small dense products: step 1 has no right-hand side but
the constraints, so its whole solve is one precomputed dense map ``U1 = Z S^-1 D``.

Changing group weights (a rigidity slider) never rebuilds anything from the geometry:
the per-group matrix entries are cached, and a change confined to one stroke's sketch
and coarse sketch triangles is an exact low-rank (Woodbury) update of the cached factors
on that stroke's sample unknowns; other changes re-sum the entries and re-factor.

Jitter under targets that fold over. Step 2 takes each triangle's rotation from the
direction of its Procrustes sums ``(c, s)``, which turns by up to pi where the sums pass
near zero (step 1 mapping a triangle through a reflection or a collapse). Measured on
the heart driven by the crossing tracks of pillow.mp4 (targets folded on 129 of 147
frames; mean second difference of the stroke points over the targets', the issue-5
smoothness ratio): step 1 alone 1.048, both steps 1.254, plain ARAP on the mesh 1.055.
The excess is the sketch triangles: step 1 compresses the inner outline to 0.85 of its
length (median on fold frames) and step 2 gives it back its rest length, so it buckles,
and a buckle follows the jitter with a gain. Fading a triangle's rotation as its sums
vanish (``(c, s) / max(|(c, s)|, f)``) bounds that gain: 1.241 with ``f`` half the sums'
length for a similarity onto the triangle's current size (reflections only), 1.202 /
1.160 with ``f`` 0.25 / 0.5 of the frame's scale (collapses too). The first gains 1 %;
the second raised the benchmark fish's wave stroke residual from 5.2e-3 to 7.4e-3 /
6.3e-3 (a rigid stroke shrinks where step 1 collapses it); neither is used. Minimising
the paper's energy further (local-global iterations from the two-step result) raises
the ratio to 1.61 after 30: the amplification belongs to Eq. 3 meeting folded targets,
not to the solver.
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
    """Sparse matrix ``sum_g w_g M_g`` on a fixed pattern, re-summed in one bincount.

    Each group's entries are summed once, all groups in one scipy COO to CSC conversion
    (group ``g``'s rows stacked at ``g * n``, so duplicates sum within a group only), then
    placed in the union pattern, so a re-weighting is one ``bincount`` over the reduced
    entries.
    """

    def __init__(self, n: int, rows, cols, vals, groups, n_groups: int) -> None:
        m = sp.csc_matrix((vals, (groups * n + rows, cols)), shape=(n_groups * n, n))
        m.sum_duplicates()
        grp, row = np.divmod(m.indices.astype(np.int64), n)
        col_of = np.repeat(np.arange(n, dtype=np.int64), np.diff(m.indptr))
        keys_all = col_of * n + row
        pattern = np.unique(keys_all)  # column-major order = CSC order
        self.red_pos = np.searchsorted(pattern, keys_all)
        self.red_val, self.red_grp = m.data, grp
        self.indices = (pattern % n).astype(np.int32)
        self.indptr = np.searchsorted(pattern // n, np.arange(n + 1)).astype(np.int32)
        self.cols = (pattern // n).astype(np.int32)
        self.n, self.nnz = n, pattern.size

    def block(self, groups, index: np.ndarray, n: int) -> _Block:
        """The entries of ``groups`` on rows and columns ``index``, for re-weighting them."""
        sel = np.nonzero(np.isin(self.red_grp, groups))[0]
        local = np.full(n, -1, dtype=np.int64)
        local[index] = np.arange(index.size)
        pos = self.red_pos[sel]
        i, j = local[self.indices[pos]], local[self.cols[pos]]
        keep = (i >= 0) & (j >= 0)  # always true: the groups touch only these unknowns
        return _Block(i[keep] * index.size + j[keep], self.red_val[sel][keep],
                      self.red_grp[sel][keep], index.size)

    def matrix(self, weights: np.ndarray) -> sp.csc_matrix:
        data = np.bincount(self.red_pos, weights=self.red_val * weights[self.red_grp],
                           minlength=self.nnz)
        return sp.csc_matrix((data, self.indices, self.indptr), shape=(self.n, self.n))


class _Block:
    """A few groups' entries of a weighted pattern on a small index set, as a dense matrix."""

    def __init__(self, flat: np.ndarray, vals: np.ndarray, grp: np.ndarray, k: int) -> None:
        self.flat, self.vals, self.grp, self.k = flat, vals, grp, k

    def dense(self, weights: np.ndarray) -> np.ndarray:
        """``sum_g weights[g] M_g`` restricted to the index set: (k, k)."""
        out = np.bincount(self.flat, weights=self.vals * weights[self.grp],
                          minlength=self.k * self.k)
        return out.reshape(self.k, self.k)


class _Prepared:
    """What a low-rank re-weighting of some groups needs from the current factors.

    ``Y = K^-1 P^T`` for the selection ``P`` of the unknowns ``I`` the groups touch
    (steps 1 and 2), its rows ``Y[I]``, and the groups' entries on ``I x I``.
    """

    def __init__(self, I1, I2, Y1, Y2, block1: _Block, block2: _Block) -> None:
        self.I1, self.I2, self.Y1, self.Y2 = I1, I2, Y1, Y2
        self.Y1I, self.Y2I = Y1[I1], Y2[I2]
        self.block1, self.block2 = block1, block2


def _degenerate(P: np.ndarray, tol: float = 1e-6) -> np.ndarray:
    """Triangles (m, 3, 2) with two (nearly) coincident corners.

    Such a triangle has no rest coordinates ``(x, y)`` in Igarashi's step 1. A triangle
    whose corners are distinct but collinear (three samples on a straight segment, a
    sample on a mesh edge) is kept: its coordinates are well defined (``y = 0``) and it
    is what keeps a straight part of a stroke straight. The paper drops those "on line
    segments"; with polyline strokes that leaves every straight run without any stroke
    term, so a rigidity multiplier would change nothing there.
    """
    lengths = np.linalg.norm(P - np.roll(P, 1, axis=1), axis=2)
    return ~(lengths.min(axis=1) > tol * np.maximum(lengths.max(axis=1), 1e-300))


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
        Weight of each group (>= 0). A group may weigh 0 (a stroke's coarse sketch
        triangles at rigidity 1): its triangles stay in the matrix pattern and add
        nothing, so a later weight change keeps the pattern and the low-rank path.
    C : scipy.sparse matrix, shape (c, N)
        Point constraints: row r asks ``C[r] @ U == D[r]``.
    names : list of str, length c, optional
        How to name each constraint in error messages.
    tri_scale : ndarray, shape (m,), optional
        A fixed factor on each triangle's weight (default 1): triangle ``t`` weighs
        ``weights[groups[t]] * tri_scale[t]``.

    Notes
    -----
    With no constraint the result is the rest shape; with one it is the rest shape
    translated by that constraint's displacement (step 1 is singular below two points,
    so these cases are answered directly). Otherwise every constraint row's rest
    position must be distinct (checked), and the triangles must connect all unknowns.
    """

    def __init__(self, X, tris, groups, weights, C, names=None, tri_scale=None) -> None:
        X = np.asarray(X, dtype=np.float64)
        tris = np.asarray(tris, dtype=np.int64).reshape(-1, 3)
        groups = np.asarray(groups, dtype=np.int64).reshape(-1)
        scale = (np.ones(len(tris)) if tri_scale is None
                 else np.asarray(tri_scale, dtype=np.float64).reshape(-1))
        keep = ~_degenerate(X[tris]) if len(tris) else np.zeros(0, dtype=bool)
        self.tris, self.groups, self.tri_scale = tris[keep], groups[keep], scale[keep]
        self.X = X
        self.N = len(X)
        self.C = sp.csr_matrix(C, shape=(C.shape[0], self.N))
        self.c = self.C.shape[0]
        # The regulariser in K stays C0^T C0 for good: a constraint row moved later is an
        # exact low-rank correction of K relative to C0, always recomputed from C0 (no drift).
        self._C0 = self.C.copy()
        self._moved = np.zeros(0, dtype=np.int64)  # rows of C that differ from C0
        self._move_I = np.zeros(0, dtype=np.int64)  # unknowns those rows touch, old or new
        self._move_Y = None  # (Y1, Y2) = K^-1 on _move_I for the current factors
        self.names = list(names) if names is not None else [str(i) for i in range(self.c)]
        self.n_groups = int(len(weights))
        P = X[self.tris]
        centred = P - P.mean(axis=1, keepdims=True)
        self._rest_centred_xy = (centred[:, :, 0].copy(), centred[:, :, 1].copy())
        edges = np.stack([P[:, j] - P[:, i] for i, j in _EDGES], axis=1)
        self._rest_edges_xy = (edges[:, :, 0].copy(), edges[:, :, 1].copy())
        self._build_patterns()
        e = np.array(_EDGES)
        ei, ej = self.tris[:, e[:, 0]].ravel(), self.tris[:, e[:, 1]].ravel()
        m3 = ei.size
        m = len(self.tris)
        # Step 2b right-hand side: B^T (w_e * fitted edge), B the (edge x vertex) incidence.
        self._Bt = sp.csr_matrix(
            (np.concatenate([-np.ones(m3), np.ones(m3)]),
             (np.concatenate([ei, ej]), np.concatenate([np.arange(m3)] * 2))),
            shape=(self.N, m3),
        )
        # Per frame, everything after step 1 is linear in each triangle's (cos, sin):
        # the Procrustes sums c = sum(p . q), s = sum(p x q) are linear in U1 because the
        # rest triangle is centred, and the fitted edges R e enter the right-hand side
        # linearly. So a frame is two sparse products around a normalisation.
        px, py = self._rest_centred_xy
        rows = np.repeat(np.arange(m), 3)
        cols = self.tris.ravel()
        Mx = sp.csr_matrix((px.ravel(), (rows, cols)), shape=(m, self.N))
        My = sp.csr_matrix((py.ravel(), (rows, cols)), shape=(m, self.N))
        self._CS = sp.bmat([[Mx, My], [-My, Mx]], format="csr")  # [c; s] = CS @ [Ux; Uy]
        ex, ey = self._rest_edges_xy
        to_edges = sp.csr_matrix((np.ones(m3), (np.arange(m3), np.repeat(np.arange(m), 3))),
                                 shape=(m3, m))
        self._E0x = (self._Bt @ sp.diags(ex.ravel()) @ to_edges).tocsc()
        self._E0y = (self._Bt @ sp.diags(ey.ravel()) @ to_edges).tocsc()
        self._base_w = None  # the weights of the last full factorisation (none below 2 rows)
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
                vals1.append((self.tri_scale[:, None, None] * cf[:, :, None]
                              * cf[:, None, :]).reshape(-1))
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
            sc = self.tri_scale
            vals2 += [sc, sc, -sc, -sc]
            grp2 += [self.groups] * 4
        self._K2 = _WeightedPattern(
            N,
            np.concatenate(rows2 + [CtC.row]), np.concatenate(cols2 + [CtC.col]),
            np.concatenate(vals2 + [CtC.data]),
            np.concatenate(grp2 + [np.full(CtC.row.size, G)]), G + 1,
        )

    def set_weights(self, weights, low_rank: bool = True) -> None:
        """Re-weight the triangle groups (the rigidity slider path).

        Parameters
        ----------
        weights : ndarray, shape (G,)
            Weight of each group (>= 0; the energy must still hold every unknown).
        low_rank : bool
            When only a few small groups differ from the weights of the last full
            factorisation (one stroke's rigidity), apply the change as an exact low-rank
            (Woodbury) update of the cached factors instead of re-factoring: the
            matrices change only on that stroke's sample unknowns. The update is exact,
            so it can stay in place indefinitely (a frame then costs one small dense
            product more). With the groups prepared (:meth:`prepare_groups`) a change is
            small dense work; otherwise the first change prepares them (one solve per
            sample unknown). False, or a change touching more than ``LOW_RANK_MAX``
            unknowns, re-factors from scratch.
        """
        w = np.asarray(weights, dtype=np.float64).reshape(-1)
        if w.size != self.n_groups or not np.all(np.isfinite(w)) or np.any(w < 0):
            raise DeformError("triangle group weights must be numbers >= 0")
        self.weights = w
        self._tri_w = w[self.groups] * self.tri_scale  # (m,): what each triangle weighs
        if self.c < 2:
            return
        if low_rank and self._base_w is not None:
            changed = np.nonzero(w != self._base_w)[0]
            if changed.size == 0:
                self._apply(w, None)
                return
            if self._low_rank(w, changed):
                return
        self._refactor(w)

    LOW_RANK_MAX = 800

    def _refactor(self, w: np.ndarray) -> None:
        wg = np.append(w, 1.0)
        if not hasattr(self, "_C1t"):
            Ct = self._C0.T.tocsc()
            self._C1t = sp.block_diag([Ct, Ct]).toarray()
            self._Ctd = Ct.toarray()
            self._use_constraints(self.C)
        try:
            self._K1f = SparseCholesky(self._K1.matrix(wg))
            self._Z1b = self._quarter_turned(self._K1f.solve(self._C1t[:, : self.c]))
            self._K2f = SparseCholesky(self._K2.matrix(wg))
            self._Z2b = self._K2f.solve(self._Ctd)
        except (RuntimeError, ValueError) as exc:
            raise DeformError(
                "the mesh cannot be factored with these control points; "
                "check that every part of the drawing is connected"
            ) from exc
        self._base_w = w.copy()
        self._prepared: dict[tuple, _Prepared] = {}
        self._move_Y = None
        self._apply(w, None)

    def _use_constraints(self, C: sp.csr_matrix) -> None:
        self.C = C
        self._C1 = sp.block_diag([C, C]).tocsr()
        self._Ct = C.T.tocsr()

    def _quarter_turned(self, Yx: np.ndarray) -> np.ndarray:
        """``K1^-1 [Ex, Ey]`` from ``Yx = K1^-1 Ex``, where ``Ey`` is ``Ex`` moved to y.

        The step-1 energy is invariant under similarities, so its matrix commutes with
        the quarter turn ``J (x, y) = (-y, x)`` of every unknown (it is a complex
        Hermitian matrix written in real form), and so does its inverse: the solution
        for a y-unit right-hand side is the quarter turn of the one for x. This halves
        the step-1 solves of a factorisation and of a slider preparation.
        """
        N = self.N
        return np.hstack([Yx, np.vstack([-Yx[N:], Yx[:N]])])

    def prepare_groups(self, groups) -> bool:
        """Get ready for a fast change of these groups' weights (a slider about to move).

        Computes ``K^-1 P^T`` on the unknowns the groups touch and where the groups'
        matrix entries sit in that block: the part of a low-rank update that does not
        depend on the new weights, so every later :meth:`set_weights` changing only these
        groups is small dense work. Groups whose weights already differ from the last
        full factorisation (an earlier slider) are prepared together with them, so the
        earlier change stays in the update. Preparations are cached per group set until
        the next full factorisation. Returns False when the groups touch too many
        unknowns (changes will re-factor).
        """
        if self.c < 2 or self._base_w is None:
            return False
        earlier = np.nonzero(self.weights != self._base_w)[0]
        key = tuple(np.union1d(np.asarray(groups, dtype=np.int64), earlier).tolist())
        if self._find_prepared(np.asarray(key, dtype=np.int64)) is not None:
            return True
        I2 = np.unique(self.tris[np.isin(self.groups, key)])
        if I2.size == 0 or I2.size > self.LOW_RANK_MAX:
            return False
        I1 = np.concatenate([I2, I2 + self.N])
        E1 = _unit_columns(2 * self.N, I2)
        self._prepared[key] = _Prepared(
            I1, I2, self._quarter_turned(self._K1f.solve(E1)), self._K2f.solve(E1[: self.N]),
            self._K1.block(key, I1, 2 * self.N), self._K2.block(key, I2, self.N),
        )
        return True

    def _find_prepared(self, changed: np.ndarray):
        for key, prep in self._prepared.items():
            if np.isin(changed, key).all():
                return prep
        return None

    def _low_rank(self, w: np.ndarray, changed: np.ndarray) -> bool:
        prep = self._find_prepared(changed)
        if prep is None:
            if not self.prepare_groups(changed):
                return False
            prep = self._find_prepared(changed)
        self._apply(w, prep)
        return True

    def _apply(self, w: np.ndarray, prep: _Prepared | None) -> None:
        """Solve maps for weights ``w`` and the current constraints from the base factors.

        Both kinds of change are exact low-rank corrections of ``K`` on a few unknowns:
        re-weighted groups (``prep``, the slider) and moved constraint rows (``C^T C -
        C0^T C0`` on the unknowns those rows touch). They are stacked into one Woodbury
        update ``(K + P^T D P)^-1 = K^-1 - Y (I + D P Y)^-1 D Y^T`` with ``Y = K^-1 P^T``.
        """
        parts1, parts2 = [], []
        if prep is not None:
            dw = np.zeros(self.n_groups + 1)
            changed = np.nonzero(w != self._base_w)[0]
            dw[changed] = w[changed] - self._base_w[changed]
            parts1.append((prep.I1, prep.Y1, prep.block1.dense(dw)))
            parts2.append((prep.I2, prep.Y2, prep.block2.dense(dw)))
        Zb1, Zb2 = self._Z1b, self._Z2b
        if self._moved.size:
            I2 = self._move_I
            if self._move_Y is None:
                E1 = _unit_columns(2 * self.N, I2)
                self._move_Y = (self._quarter_turned(self._K1f.solve(E1)),
                                self._K2f.solve(E1[: self.N]))
            Y1, Y2 = self._move_Y
            rows = self._moved
            new = self.C[rows][:, I2].toarray()  # (r, nI): the moved rows live on I2
            old = self._C0[rows][:, I2].toarray()
            D2 = new.T @ new - old.T @ old
            parts1.append((np.concatenate([I2, I2 + self.N]), Y1, sla.block_diag(D2, D2)))
            parts2.append((I2, Y2, D2))
            # K^-1 C^T for the moved rows: their rows are combinations of the unit columns.
            Zb1, Zb2 = Zb1.copy(), Zb2.copy()
            n = I2.size
            Zb1[:, rows] = Y1[:, :n] @ new.T
            Zb1[:, rows + self.c] = Y1[:, n:] @ new.T
            Zb2[:, rows] = Y2 @ new.T
        if not parts2:
            self._update = None
            self._finish(Zb1, Zb2)
            return
        I1, Y1, W1 = self._woodbury(parts1)
        I2, Y2, W2 = self._woodbury(parts2)
        Z1 = Zb1 - Y1 @ (W1 @ Zb1[I1])
        Z2 = Zb2 - Y2 @ (W2 @ Zb2[I2])
        self._update = (I2, Y2, W2)
        self._finish(Z1, Z2)

    @staticmethod
    def _woodbury(parts):
        """Stack ``(I, Y, D)`` corrections; returns ``I, Y, W = (I + D Y[I])^-1 D``."""
        I = np.concatenate([p[0] for p in parts])
        Y = np.hstack([p[1] for p in parts]) if len(parts) > 1 else parts[0][1]
        D = sla.block_diag(*[p[2] for p in parts])
        W = np.linalg.solve(np.eye(I.size) + D @ Y[I], D)
        return I, Y, W

    def move_constraints(self, rows, C_rows) -> None:
        """Replace constraint rows (a control point dropped elsewhere) without re-factoring.

        Parameters
        ----------
        rows : ndarray of int, shape (r,)
            Which constraints change.
        C_rows : scipy.sparse matrix, shape (r, N)
            Their new rows (a barycentric combination, or a difference of two).

        The result is the system built with these rows from the start (to rounding): the
        factors keep ``C0^T C0`` and the difference is an exact low-rank correction on the
        few unknowns the moved rows touch, old and new, recomputed from ``C0`` every time
        so any number of moves stays exact. Costs a few back-substitutions and
        ``(c, c)``-sized dense work. Raises DeformError (leaving the system unchanged)
        when the new rows over-constrain the mesh.
        """
        rows = np.asarray(rows, dtype=np.int64).reshape(-1)
        C_rows = sp.csr_matrix(C_rows, shape=(rows.size, self.N))
        C = self.C.tolil()
        C[rows] = C_rows
        C = C.tocsr()
        C.eliminate_zeros()
        prep = None
        if self.c >= 2 and self._base_w is not None:
            changed = np.nonzero(self.weights != self._base_w)[0]
            prep = self._find_prepared(changed) if changed.size else None
            if changed.size and prep is None:
                self._refactor(self.weights)  # a slider change not prepared: fold it first
        saved = {k: getattr(self, k, None) for k in (
            "C", "_C1", "_Ct", "_moved", "_move_I", "_move_Y", "_update", "_Z2", "_M1",
            "_S2inv", "_G1")}
        diff = abs(C - self._C0).max(axis=1).toarray().ravel() > 0
        moved = np.nonzero(diff)[0]
        touched = np.union1d(C[moved].indices, self._C0[moved].indices)
        if not np.array_equal(touched, self._move_I):
            self._move_Y = None
        self._moved, self._move_I = moved, touched.astype(np.int64)
        self._use_constraints(C)
        if self.c < 2 or self._base_w is None:
            return
        try:
            self._apply(self.weights, prep)
        except (DeformError, np.linalg.LinAlgError) as exc:
            for k, v in saved.items():
                setattr(self, k, v)
            if isinstance(exc, DeformError):
                raise
            raise DeformError("the control points over-constrain the mesh; move them apart"
                              ) from exc

    def _finish(self, Z1: np.ndarray, Z2: np.ndarray) -> None:
        """Per-frame maps from the constraint solves ``Z = K^-1 C^T`` of both steps."""
        self._Z2 = Z2
        self._M1 = Z1 @ self._inverse(self._C1 @ Z1)
        self._S2inv = self._inverse(self.C @ Z2)
        if not (np.all(np.isfinite(self._M1)) and np.all(np.isfinite(self._Z2))):
            raise DeformError("the mesh cannot be factored with these control points")
        self._G1 = self._CS @ self._M1  # (2m, 2c): targets -> Procrustes sums
        if not hasattr(self, "_RHS0"):
            self._RHS0 = sp.bmat([[self._E0x, -self._E0y], [self._E0y, self._E0x]],
                                 format="csr")  # [cos; sin] -> [bx; by] at unit weights
            self._RHS = self._RHS0.copy()
        wt = np.tile(self._tri_w, 2)
        self._RHS.data = self._RHS0.data * wt[self._RHS0.indices]

    def _solve2(self, b: np.ndarray) -> np.ndarray:
        """``K2^-1 b`` with the current weights (factor plus any low-rank update)."""
        x = self._K2f.solve(b)
        if self._update is not None:
            I2, Y2, W2 = self._update
            x -= Y2 @ (W2 @ x[I2])
        return x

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

    def _targets(self, D) -> tuple[np.ndarray, np.ndarray | None]:
        """Checked targets ``(c, 2)``, and the result itself when 0 or 1 constraints fix it."""
        D = self._check(D)
        if self.c == 0:
            return D, self.X.copy()
        if self.c == 1:
            return D, self.X + (D[0] - self.C @ self.X)[0]
        return D, None

    def step1(self, D) -> np.ndarray:
        """Scale-free similarity solve: ``U1 (N, 2)`` for targets ``D (c, 2)``."""
        D, few = self._targets(D)
        if few is not None:
            return few
        u = self._M1 @ np.concatenate([D[:, 0], D[:, 1]])
        return np.column_stack([u[: self.N], u[self.N :]])

    def solve(self, D) -> np.ndarray:
        """Both steps: the deformed positions ``U (N, 2)`` for targets ``D (c, 2)``."""
        D, few = self._targets(D)
        if few is not None:
            return few
        cs = self._G1 @ np.concatenate([D[:, 0], D[:, 1]])
        m = cs.size // 2
        cs = np.concatenate(_unit_rotations(cs[:m], cs[m:]))
        b = (self._RHS @ cs).reshape(2, self.N).T + self._Ct @ D
        y = self._solve2(b)
        lam = self._S2inv @ (self.C @ y - D)
        return y - self._Z2 @ lam

    def _fit(self, U1: np.ndarray) -> np.ndarray:
        """Step 2a: each rest triangle rotated onto the step-1 result; its edges (3m, 2)."""
        qx, qy = U1[:, 0][self.tris], U1[:, 1][self.tris]
        qx = qx - qx.mean(axis=1, keepdims=True)
        qy = qy - qy.mean(axis=1, keepdims=True)
        px, py = self._rest_centred_xy
        # best rotation of the centred rest triangle onto the centred result (2-D Procrustes)
        c, s = _unit_rotations((px * qx + py * qy).sum(axis=1), (px * qy - py * qx).sum(axis=1))
        c, s = c[:, None], s[:, None]
        ex, ey = self._rest_edges_xy
        return np.column_stack([(c * ex - s * ey).ravel(), (s * ex + c * ey).ravel()])

    def energy(self, U: np.ndarray) -> float:
        """Step-2 energy ``sum_t w_t sum_edges |(u_j - u_i) - R_t (x_j - x_i)|^2`` of ``U``.

        ``R_t`` is each triangle's best rotation onto ``U`` itself (the ARAP energy of
        Eq. 4 with the rotations re-fitted), so any ``U`` can be scored.
        """
        fitted = self._fit(np.asarray(U, dtype=np.float64))
        e = np.array(_EDGES)
        cur = (U[self.tris[:, e[:, 1]]] - U[self.tris[:, e[:, 0]]]).reshape(-1, 2)
        return float(np.sum(np.repeat(self._tri_w, 3)[:, None] * (cur - fitted) ** 2))


def _unit_rotations(c: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Scale ``(cos, sin)`` pairs, shapes (m,), to unit rotations.

    A triangle collapsed to a point (``|(c, s)| ~ 0``) has no direction; it keeps its
    rest turn (the identity).
    """
    r = np.hypot(c, s)
    flat = r < 1e-300
    r = np.where(flat, 1.0, r)
    return np.where(flat, 1.0, c / r), np.where(flat, 0.0, s / r)


def _unit_columns(n: int, I: np.ndarray) -> np.ndarray:
    """Dense ``(n, len(I))`` matrix whose column ``k`` is the unit vector of unknown ``I[k]``."""
    E = np.zeros((n, I.size))
    E[I, np.arange(I.size)] = 1.0
    return E
