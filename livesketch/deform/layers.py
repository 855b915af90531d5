"""Stroke-preserving ARAP over one or several layer meshes tied by joints.

Each layer is its own mesh; its unknowns are the mesh vertices followed by the samples of
its deformable strokes. Triangle weight groups are global: group 0 the mesh (E0), group 1
the link triangles (gamma_l), group ``2 + s`` the sketch triangles of stroke ``s``
(gamma_s times that stroke's rigidity ``r_s``), group ``2 + S`` the contact triangles that
tie touching strokes of a layer together (gamma_s times ``CONTACT_WEIGHT``), and group
``3 + S + s`` the coarse sketch triangles of stroke ``s`` (gamma_s times ``r_s - 1``).

Rigidity beyond the paper. The paper multiplies gamma_s of a rigidity stroke by the
slider's factor. Its sketch triangles join consecutive samples only, so they resist
local bends, and a long stroke still bends as a whole through many small turns: on the
benchmark heart (its outline of 41 samples around a folding interior) x10 left 84 % of
plain ARAP's residual and x100 still 19 %. Measured on that case (x10, residual over
plain ARAP's): dropping the contact triangles or taking the step-1 result instead of
step 2 changed it by under 2 % (not the cause); stiffening the mesh triangles under the
stroke x10 (those holding its samples, or a band of one or two dilation radii) gave
0.84-0.87 and up to 2.7 times the flipped triangles; dividing the stroke's link weight
by ``r`` gave 0.47 (no margin, and it loosens the stroke from the mesh everywhere).
What works is to give the stroke's energy its shape at every scale: coarse sketch
triangles on samples 2, 4, 8, ... apart
(:func:`~livesketch.deform.strokes.coarse_sketch_triangles`), weighted
``gamma_s (r - 1) / d^2`` for span ``d``. The ``1 / d^2`` makes a triangle's energy the
squared turn over its span whatever the span (Igarashi's energy grows with the squared
edge length), so a bend costs the same at every scale and a whole-stroke bend costs far
more than at one scale alone: x10 then leaves 0.4-4 % of plain ARAP's residual on every
benchmark case and x2 3-27 %, a graded slider. Without the ``1 / d^2`` x2 already left
0.1-2 % (the slider would act as a switch); with ``1 / d^4`` (each scale only as stiff
as the consecutive one) x10 still left 48 % on the heart. The weight is 0 at ``r = 1``,
so the default is exactly the paper's Eq. 3, and the triangles are built for every
stroke from the start, so the matrix pattern never changes with the slider and a drag
stays an exact low-rank update on that stroke's samples.

Solve order (the paper's "all layers can be deformed together"). Layers tied by joints
form groups; every group is solved in one system, in which a joint is one shared
constraint (the two layers' barycentric points must coincide), so a layer pulls on its
neighbours as they pull on it. A joint alone fixes a point, not a turn: a layer held by
one joint and nothing else would be free to spin about it (step 1 singular). So each
joint also ties the overlap region it sits in: every vertex of the upper layer's mesh in
that region (the overlap's connected part holding the joint) is linked to the lower
layer's triangle under it by three link triangles, as a stroke sample is linked to the
mesh (Fig. 8), at gamma_l. A rigid motion costs them nothing, so a layer held by one
joint takes its neighbour's rigid motion exactly, and at gamma_l they barely resist a
layer that its own control points swing about the joint. A group held by fewer than two
control points in all is moved by translation with its one point (or stays at rest).
Before, layers held by two points of their own were solved first and the others after,
with their joints fixed: they could not push back, and a one-joint layer only
translated (a goat-to-horse leg layer kicked out flat).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from livesketch.core.errors import DeformError
from livesketch.deform.arap import ArapSystem
from livesketch.deform.locate import in_hole, locate, nearest_in_mesh
from livesketch.deform.strokes import (
    coarse_sketch_triangles,
    contact_triangles,
    link_triangles,
    sketch_triangles,
)

GAMMA_LINK = 0.01
GAMMA_SKETCH = 1.0
#: Weight of the contact triangles between touching strokes, in units of gamma_s: as
#: stiff as a stroke of rigidity 1, so a junction keeps its shape as well as its strokes.
CONTACT_WEIGHT = 1.0


@dataclass
class LayerMesh:
    """One layer's mesh and the evenly spaced samples of its deformable strokes.

    Attributes
    ----------
    V : ndarray, shape (n, 2)
    F : ndarray of int, shape (m, 3)
    samples : list of ndarray, each shape (k_i, 2)
        Samples of each deformable stroke of this layer (empty for plain ARAP).
    stroke_ids : list of int
        Global index of each of those strokes (its rigidity and sketch group).
    closed : list of bool
    contact : float
        Samples of different strokes closer than this are tied by contact triangles
        (:func:`~livesketch.deform.strokes.contact_triangles`); 0 ties none. Also how
        far outside the mesh a control point may lie and still drive its nearest point
        (build_rig sets it to the dilation radius the mesh was built with).
    """

    V: np.ndarray
    F: np.ndarray
    samples: list[np.ndarray] = field(default_factory=list)
    stroke_ids: list[int] = field(default_factory=list)
    closed: list[bool] = field(default_factory=list)
    contact: float = 0.0

    @property
    def n_mesh(self) -> int:
        return len(self.V)

    @property
    def n_samples(self) -> int:
        return int(sum(len(s) for s in self.samples))


@dataclass
class _Anchor:
    layer: int
    verts: np.ndarray  # (3,) layer-local vertex ids
    bary: np.ndarray  # (3,)

    def position(self, U: np.ndarray) -> np.ndarray:
        return self.bary @ U[self.verts]


@dataclass
class _Tier:
    layers: list[int]
    system: ArapSystem | None
    offsets: dict[int, int]
    rows: list[tuple]  # ("handle", h) | ("pair", j) | ("none",)


class LayeredRig:
    """Precomputed stroke-preserving ARAP for layers, control points and joints.

    Parameters
    ----------
    layers : list of LayerMesh
        In z-order (first drawn first).
    handles : ndarray, shape (H, 2)
        Rest positions of control points and pins (pins are handles whose target never
        changes; the caller gives them constant targets).
    handle_names : list of str, length H
        Used in error messages ("control point 3").
    joints : list of (layer_a, layer_b, point (2,))
        Points tying two layers together; each must be inside both meshes.
    handle_layers : ndarray of int, shape (H,), optional
        Layer of each handle; by default the topmost layer whose mesh contains it.
    rigidity : ndarray, shape (S,), optional
        Rigidity multiplier ``r >= 1`` of every stroke, by global stroke index: its
        sketch triangles weigh ``gamma_s r`` (the paper) and its coarse sketch triangles
        ``gamma_s (r - 1) / d^2`` (an addition, zero at 1: see the module notes).
    gamma_link, gamma_sketch : float
        Weights of Eq. 3.
    slider_strokes : list of int, optional
        Strokes whose rigidity slider should be fast from the start: each is prepared
        (:meth:`prepare_rigidity`) once here, so no drag event pays for it.

    Raises
    ------
    DeformError
        A handle outside every mesh (named), a joint outside one of its layers, handles
        that over-constrain the mesh, or a rigidity below 1.
    """

    def __init__(self, layers, handles, handle_names=None, joints=(), handle_layers=None,
                 rigidity=None, gamma_link=GAMMA_LINK, gamma_sketch=GAMMA_SKETCH,
                 slider_strokes=None) -> None:
        self.layers = list(layers)
        self.handles = np.asarray(handles, dtype=np.float64).reshape(-1, 2)
        H = len(self.handles)
        self.names = list(handle_names) if handle_names is not None else [str(i) for i in range(H)]
        n_strokes = 1 + max([s for L in self.layers for s in L.stroke_ids], default=-1)
        self.gamma_link, self.gamma_sketch = float(gamma_link), float(gamma_sketch)
        self.rigidity = np.ones(n_strokes)
        if rigidity is not None:
            self.rigidity = self._check_rigidity(rigidity, n_strokes)
        if not np.all(np.isfinite(self.handles)):
            raise DeformError("control point rest positions must be finite numbers")
        self._build_layers()
        self._handle_layers = None if handle_layers is None else np.asarray(handle_layers)
        self.anchors = [self._anchor_handle(h, self.handles[h], self._handle_layers)
                        for h in range(H)]
        self._snap_offsets()
        self.joints = [self._anchor_joint(j, a, b, p) for j, (a, b, p) in enumerate(joints)]
        self.joint_points = [np.asarray(p, dtype=np.float64) for _, _, p in joints]
        self.couplings = [self._coupling(ja, jb) for ja, jb in self.joints]
        self._schedule()
        for stroke in slider_strokes or ():
            self.prepare_rigidity([stroke])

    # -- construction ---------------------------------------------------------------
    def _check_rigidity(self, rigidity, n_strokes) -> np.ndarray:
        r = np.asarray(rigidity, dtype=np.float64).reshape(-1)
        if r.size < n_strokes:
            raise DeformError(f"expected a rigidity for each of {n_strokes} strokes, got {r.size}")
        if not np.all(np.isfinite(r)) or np.any(r < 1.0):
            bad = np.nonzero(~(np.isfinite(r) & (r >= 1.0)))[0]
            raise DeformError(f"stroke rigidity must be a number >= 1 (strokes {bad.tolist()})")
        return r

    def _weights(self) -> np.ndarray:
        # groups: mesh, links, one per stroke, the contact triangles of every layer, the
        # coarse sketch triangles of each stroke (weight 0 at rigidity 1: the paper), then
        # the joints' overlap links (links, so gamma_l)
        return np.concatenate([[1.0, self.gamma_link], self.gamma_sketch * self.rigidity,
                               [self.gamma_sketch * CONTACT_WEIGHT],
                               self.gamma_sketch * (self.rigidity - 1.0), [self.gamma_link]])

    def _stroke_groups(self, strokes) -> list[int]:
        """The weight groups a stroke's rigidity sets: its sketch and coarse triangles."""
        S = len(self.rigidity)
        return [g for s in strokes for g in (2 + int(s), 3 + S + int(s))]

    def _build_layers(self) -> None:
        self._X, self._tris, self._groups, self._sample_loc = [], [], [], []
        self._scale = []
        n_strokes = len(self.rigidity)
        for L in self.layers:
            X = [L.V]
            tris = [L.F]
            groups = [np.zeros(len(L.F), dtype=np.int64)]
            scale = [np.ones(len(L.F))]
            if L.samples:
                S = np.vstack(L.samples)
                t, b, _ = nearest_in_mesh(L.V, L.F, S)
                self._sample_loc.append((t, b))
                X.append(S)
                link = link_triangles(t, L.F, L.n_mesh)
                tris.append(link)
                groups.append(np.ones(len(link), dtype=np.int64))
                counts = np.array([len(s) for s in L.samples])
                cl = np.asarray(L.closed, dtype=bool)
                ids = np.asarray(L.stroke_ids, dtype=np.int64)
                st, owner = sketch_triangles(counts, cl)
                tris.append(st + L.n_mesh)
                groups.append(2 + ids[owner])
                ct = contact_triangles(L.samples, list(L.closed), L.contact)
                tris.append(ct + L.n_mesh)
                groups.append(np.full(len(ct), 2 + n_strokes, dtype=np.int64))
                co, owner, span = coarse_sketch_triangles(counts, cl, S)
                tris.append(co + L.n_mesh)
                groups.append(3 + n_strokes + ids[owner])
                # 1 / d^2: the energy of the turn over a span, whatever the span (see above)
                scale += [np.ones(len(link) + len(st) + len(ct)), 1.0 / span.astype(float) ** 2]
            else:
                self._sample_loc.append(None)
            self._X.append(np.vstack(X))
            self._tris.append(np.vstack(tris))
            self._groups.append(np.concatenate(groups))
            self._scale.append(np.concatenate(scale))

    def _anchor_handle(self, h: int, point: np.ndarray, handle_layers) -> _Anchor:
        p = np.asarray(point, dtype=np.float64).reshape(1, 2)
        order = range(len(self.layers) - 1, -1, -1)
        if handle_layers is not None:
            order = [int(handle_layers[h])]
        for layer in order:
            L = self.layers[layer]
            t, b = locate(L.V, L.F, p)
            if t[0] >= 0:
                return _Anchor(layer, L.F[t[0]], b[0])
        x, y = p[0]
        where = "its layer's mesh" if handle_layers is not None else "every mesh"
        if any(in_hole(self.layers[layer].V, self.layers[layer].F, p[0]) for layer in order):
            raise DeformError(
                f"control point {self.names[h]} at ({x:.1f}, {y:.1f}) lies in an enclosed "
                f"area that {where} leaves open (a hole); build the mesh with this point "
                "among its fill points (build_mesh(..., fill_points=...)) so the area is "
                "filled"
            )
        # Just outside: a layer's mesh is its own strokes dilated, so a point inside the
        # drawing can fall between two layers (a body layer whose outline the tail layer
        # closes leaves the body's inside to neither). Within one dilation radius of a
        # mesh (``contact``, the radius build_rig dilates by) it drives that mesh's
        # nearest point, as a stroke sample just outside does.
        best = None
        for layer in order:
            L = self.layers[layer]
            t, b, d = nearest_in_mesh(L.V, L.F, p)
            if d[0] <= L.contact and (best is None or d[0] < best[0]):
                best = (d[0], layer, L.F[t[0]], b[0])
        if best is not None:
            return _Anchor(best[1], best[2], best[3])
        raise DeformError(
            f"control point {self.names[h]} at ({x:.1f}, {y:.1f}) lies outside {where}; "
            "move it onto the drawing"
        )

    def _snap_offsets(self) -> None:
        """Where each handle's anchor rests relative to the handle itself, (H, 2): zero
        inside a mesh, the snap for one just outside. A target is moved by it, so a
        translation of every handle is still given back exactly."""
        self._offsets = np.array([a.position(self.layers[a.layer].V) - self.handles[h]
                                  for h, a in enumerate(self.anchors)]).reshape(-1, 2)

    def _anchor_joint(self, j, a, b, p):
        p = np.asarray(p, dtype=np.float64).reshape(1, 2)
        out = []
        for layer in (a, b):
            L = self.layers[layer]
            t, w = locate(L.V, L.F, p)
            if t[0] < 0:
                raise DeformError(
                    f"joint {j} at ({p[0, 0]:.1f}, {p[0, 1]:.1f}) is not inside "
                    f"layer {layer}'s mesh"
                )
            out.append(_Anchor(layer, L.F[t[0]], w[0]))
        return tuple(out)

    def _coupling(self, ja: _Anchor, jb: _Anchor) -> tuple[np.ndarray, np.ndarray]:
        """The overlap links of a joint: upper-layer vertices and the lower-layer
        triangles under them, ``(verts (k,), tri_verts (k, 3))`` in layer-local indices.

        The vertices are those of the upper layer's mesh inside the lower layer's, in the
        connected part of that overlap holding the joint: two layers that overlap in two
        places with a joint in one only stay free in the other. Where the overlap holds
        no vertex of the upper mesh (a sliver), the corners of the joint's own triangle
        are linked to the lower mesh's nearest triangles.
        """
        lower, upper = self.layers[ja.layer], self.layers[jb.layer]
        t, _ = locate(lower.V, lower.F, upper.V)
        inside = t >= 0
        E = np.concatenate([upper.F[:, [0, 1]], upper.F[:, [1, 2]], upper.F[:, [2, 0]]])
        E = E[inside[E[:, 0]] & inside[E[:, 1]]]
        n = upper.n_mesh
        graph = sp.coo_matrix((np.ones(len(E)), (E[:, 0], E[:, 1])), shape=(n, n))
        _, label = connected_components(graph, directed=False)
        seeds = jb.verts[inside[jb.verts]]
        if seeds.size:
            verts = np.nonzero(inside & np.isin(label, label[seeds]))[0]
        else:
            verts = np.zeros(0, dtype=np.int64)
        if verts.size < 3:
            verts = np.unique(np.concatenate([verts, jb.verts]))
            t = t.copy()
            t[verts] = nearest_in_mesh(lower.V, lower.F, upper.V[verts])[0]
        return verts, lower.F[t[verts]]

    def _schedule(self) -> None:
        """One tier per group of layers tied by joints (see the module notes)."""
        n = len(self.layers)
        own = np.bincount([a.layer for a in self.anchors], minlength=n)
        ties = sp.coo_matrix((np.ones(len(self.joints)),
                              ([ja.layer for ja, _ in self.joints],
                               [jb.layer for _, jb in self.joints])), shape=(n, n))
        _, group = connected_components(ties, directed=False)
        self.tiers: list[_Tier] = []
        for g in dict.fromkeys(group.tolist()):  # groups in order of their first layer
            layers = [layer for layer in range(n) if group[layer] == g]
            if own[layers].sum() >= 2:
                self.tiers.append(self._arap_tier(layers))
            else:
                self.tiers.append(self._translate_tier(layers))

    def _arap_tier(self, layers: list[int]) -> _Tier:
        offsets, start = {}, 0
        for layer in layers:
            offsets[layer] = start
            start += len(self._X[layer])
        X = np.vstack([self._X[layer] for layer in layers])
        tris = [self._tris[layer] + offsets[layer] for layer in layers]
        groups = [self._groups[layer] for layer in layers]
        scale = [self._scale[layer] for layer in layers]
        rows, cr, cc, cv, names = [], [], [], [], []

        def add(r, anchor, sign=1.0):
            cr.extend([r] * 3)
            cc.extend((anchor.verts + offsets[anchor.layer]).tolist())
            cv.extend((sign * anchor.bary).tolist())

        for h, a in enumerate(self.anchors):
            if a.layer in offsets:
                add(len(rows), a)
                rows.append(("handle", h))
                names.append(f"control point {self.names[h]}")
        coupling_group = len(self._weights()) - 1
        for j, (ja, jb) in enumerate(self.joints):
            if ja.layer not in offsets:
                continue
            add(len(rows), ja)
            add(len(rows), jb, -1.0)
            rows.append(("pair", j))
            names.append(f"joint {j}")
            verts, under = self.couplings[j]
            link = link_triangles(np.arange(len(verts)), under + offsets[ja.layer], 0)
            link[:, 0] = verts[np.tile(np.arange(len(verts)), 3)] + offsets[jb.layer]
            tris.append(link)
            groups.append(np.full(len(link), coupling_group, dtype=np.int64))
            scale.append(np.ones(len(link)))
        C = sp.csr_matrix((cv, (cr, cc)), shape=(len(rows), len(X)))
        system = ArapSystem(X, np.vstack(tris), np.concatenate(groups), self._weights(), C,
                            names, tri_scale=np.concatenate(scale))
        return _Tier(layers, system, offsets, rows)

    def _translate_tier(self, layers: list[int]) -> _Tier:
        """Layers held by one control point in all (translated with it) or by none."""
        for h, a in enumerate(self.anchors):
            if a.layer in layers:
                return _Tier(layers, None, {}, [("handle", h)])
        return _Tier(layers, None, {}, [("none",)])

    # -- moving a handle ------------------------------------------------------------
    def move_handle(self, index: int, new_rest_xy) -> None:
        """Drop control point (or pin) ``index`` at a new rest position, without a rebuild.

        Only that handle's barycentric constraint row changes (same or another triangle
        of its layer's mesh); each tier's factors stay and the change is an exact
        low-rank correction (:meth:`ArapSystem.move_constraints`), so the rig solves
        exactly as one built with the handle there on the same meshes.

        Raises
        ------
        DeformError
            The new position is outside the meshes or in a hole (the message
            precompute gives), or a rebuild would put the handle on another layer (the
            solve order would change: rebuild the rig); the rig is then unchanged.
        """
        h, p = _checked_move(index, len(self.handles), new_rest_xy, "control point",
                             "control point rest positions")
        old = self.anchors[h]
        new = self._anchor_handle(h, p, self._handle_layers)
        if new.layer != old.layer:
            raise DeformError(
                f"control point {self.names[h]} moved from layer {old.layer} to layer "
                f"{new.layer}; the rig must be rebuilt for that"
            )
        for tier in self.tiers:
            if tier.system is None or ("handle", h) not in tier.rows:
                continue
            r = tier.rows.index(("handle", h))
            _move_row(tier, r, new.verts + tier.offsets[new.layer], new.bary)
        self.handles = self.handles.copy()
        self.handles[h] = p
        old.verts, old.bary = new.verts, new.bary  # in place: tiers hold this anchor
        self._snap_offsets()

    def move_joint(self, index: int, new_xy) -> None:
        """Move joint ``index`` to a new point of the same two layers, without a rebuild.

        The joint's constraint row (the two layers' barycentric points coincide) changes
        as in :meth:`move_handle`; the result is that of a rig built with the joint there
        on the same meshes.

        Raises
        ------
        DeformError
            The point is outside one of the joint's two layers (the message precompute
            gives), it over-constrains the mesh, or it lies in another part of the two
            layers' overlap (its overlap links would change: rebuild the rig); the rig is
            then unchanged.
        """
        j, p = _checked_move(index, len(self.joints), new_xy, "joint", "joint positions")
        ja, jb = self.joints[j]
        na, nb = self._anchor_joint(j, ja.layer, jb.layer, p)
        verts, under = self._coupling(na, nb)
        old_verts, old_under = self.couplings[j]
        if not (np.array_equal(verts, old_verts) and np.array_equal(under, old_under)):
            raise DeformError(
                f"joint {j} moved to another part of its layers' overlap; the rig must be "
                "rebuilt for that"
            )
        name = f"joint {j}"
        for tier in self.tiers:
            if tier.system is None or name not in tier.system.names:
                continue
            r = tier.system.names.index(name)
            _move_row(tier, r, np.concatenate([a.verts + tier.offsets[a.layer] for a in (na, nb)]),
                      np.concatenate([na.bary, -nb.bary]))
        self.joint_points[j] = p
        ja.verts, ja.bary = na.verts, na.bary  # in place: tiers hold these anchors
        jb.verts, jb.bary = nb.verts, nb.bary

    # -- per frame -----------------------------------------------------------------
    def set_rigidity(self, rigidity) -> None:
        """Change stroke rigidity multipliers (>= 1): a fast exact update of each tier.

        A change of one stroke (a slider drag) is applied as an exact low-rank update of
        the cached factors (see :meth:`ArapSystem.set_weights`); with the stroke prepared
        (:meth:`prepare_rigidity`, or ``slider_strokes`` at construction) every drag event,
        the first included, is small dense work. Nothing needs to follow the drag: the
        updated solve is exact (:meth:`refactor` only trims a small per-frame product).
        """
        self.rigidity = self._check_rigidity(rigidity, len(self.rigidity))
        for tier in self.tiers:
            if tier.system is not None:
                tier.system.set_weights(self._weights())

    def prepare_rigidity(self, strokes) -> None:
        """Warm the fast path for a rigidity slider on ``strokes`` (global indices).

        Call it when the user picks the strokes, before the drag (or pass them as
        ``slider_strokes`` when the rig is built): every following :meth:`set_rigidity`
        that changes only them (and strokes already moved away from the last full
        factorisation) is then a small dense update. Cached per stroke set.
        """
        groups = self._stroke_groups(np.atleast_1d(strokes))
        for tier in self.tiers:
            if tier.system is not None:
                tier.system.prepare_groups(groups)

    def refactor(self) -> None:
        """Fold low-rank rigidity updates into fresh factors.

        Optional (an idle moment): results are the same to rounding either way; it
        drops the per-frame low-rank correction and the prepared slider caches.
        """
        for tier in self.tiers:
            if tier.system is not None:
                tier.system.set_weights(self._weights(), low_rank=False)

    def solve(self, targets: np.ndarray, step1_only: bool = False) -> list[np.ndarray]:
        """Deform every layer for one frame of handle targets.

        Parameters
        ----------
        targets : ndarray, shape (H, 2)
        step1_only : bool
            Return the scale-free similarity solve (step 1) instead of the final result.

        Returns
        -------
        U : list of ndarray, one per layer, shape (n_mesh + n_samples, 2)
            Each layer's deformed mesh vertices followed by its deformed stroke samples.
        """
        T = np.asarray(targets, dtype=np.float64)
        if T.shape != self.handles.shape:
            raise DeformError(
                f"expected targets for {len(self.handles)} control points, got shape {T.shape}"
            )
        bad = np.nonzero(~np.isfinite(T).all(axis=1))[0]
        if bad.size:
            raise DeformError(
                "targets are not finite numbers for control points "
                + ", ".join(self.names[i] for i in bad)
            )
        T = T + self._offsets  # where each anchor goes (a snapped one keeps its offset)
        out: list[np.ndarray | None] = [None] * len(self.layers)
        for tier in self.tiers:
            if tier.system is None:
                shift = np.zeros(2)
                if tier.rows[0][0] == "handle":
                    h = tier.rows[0][1]
                    shift = T[h] - self.anchors[h].position(self.layers[self.anchors[h].layer].V)
                for layer in tier.layers:
                    out[layer] = self._X[layer] + shift
                continue
            D = np.zeros((len(tier.rows), 2))  # a joint's row asks for 0: both sides meet
            for r, row in enumerate(tier.rows):
                if row[0] == "handle":
                    D[r] = T[row[1]]
            U = tier.system.step1(D) if step1_only else tier.system.solve(D)
            for layer in tier.layers:
                a = tier.offsets[layer]
                out[layer] = U[a : a + len(self._X[layer])]
        return out

    def joint_gaps(self, U: list[np.ndarray]) -> np.ndarray:
        """Distance between the two sides of every joint for a solve result: (J,)."""
        return np.array([np.linalg.norm(ja.position(U[ja.layer]) - jb.position(U[jb.layer]))
                         for ja, jb in self.joints])

    def handle_positions(self, U: list[np.ndarray]) -> np.ndarray:
        """Where each handle's barycentric point ended up: (H, 2)."""
        return np.array([a.position(U[a.layer]) for a in self.anchors]).reshape(-1, 2)


def _checked_move(index, count: int, xy, what: str, where: str) -> tuple[int, np.ndarray]:
    """``(index, point (2,))`` of a handle or joint move, or DeformError for bad input."""
    i = int(index)
    if not 0 <= i < count:
        raise DeformError(f"there is no {what} {index} to move")
    p = np.asarray(xy, dtype=np.float64).reshape(2)
    if not np.all(np.isfinite(p)):
        raise DeformError(f"{where} must be finite numbers")
    return i, p


def _move_row(tier, r: int, cols: np.ndarray, vals: np.ndarray) -> None:
    """Replace constraint row ``r`` of ``tier``'s system by ``vals`` at columns ``cols``."""
    row = sp.csr_matrix((vals, (np.zeros(cols.size, dtype=np.int64), cols)),
                        shape=(1, tier.system.N))
    tier.system.move_constraints([r], row)
