"""From stroke and handle arrays to the per-frame geometry every export reads.

One call meshes each layer, places the joints, factors the rig and solves every frame.
The strokes are output with their own points plus their evenly spaced samples inserted
along them (so a long straight segment bends with the drawing and corners stay): with
stroke preservation each point rides on its nearest sample segment's frame (see
:mod:`livesketch.deform.strokes`); in plain ARAP it keeps its barycentric coordinates in
the mesh triangle under it. Decoration strokes are not meshed and stay at rest on every
frame.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from livesketch.core.animation import AnimationGeometry
from livesketch.core.errors import Cancelled, DeformError
from livesketch.core.stroke_chains import chains
from livesketch.deform.joints import auto_joints
from livesketch.deform.layers import GAMMA_LINK, GAMMA_SKETCH, LayeredRig, LayerMesh
from livesketch.deform.locate import nearest_in_mesh
from livesketch.deform.mesh import build_mesh
from livesketch.deform.rig import mean_edge_length
from livesketch.deform.simplify import (
    SAMPLES_PER_VERTEX,
    check_output_size,
    rides_mesh,
    within_sample_budget,
)
from livesketch.deform.strokes import (
    SAMPLE_SPACING_EDGES,
    apply_segment_frames,
    merge_with_samples,
    resample_stroke,
    segment_frames,
)

ROLES = ("normal", "decoration")


def build_rig(
    strokes: Sequence[np.ndarray],
    handles: np.ndarray,
    *,
    roles: Sequence[str] | None = None,
    rigidity: Sequence[float] | None = None,
    layers: Sequence[int] | None = None,
    widths: Sequence[float] | None = None,
    closed: Sequence[bool] | None = None,
    joints: str | np.ndarray | Sequence | None = "auto",
    handle_names: Sequence[str] | None = None,
    vertex_budget: int = 2000,
    preserve_strokes: bool = True,
    gamma_link: float = GAMMA_LINK,
    gamma_sketch: float = GAMMA_SKETCH,
    slider_strokes: Sequence[int] | None = None,
) -> tuple[LayeredRig, dict]:
    """Mesh the drawing's layers and precompute its rig (see :func:`deform_animation`).

    ``slider_strokes`` (stroke indices) are prepared for a fast rigidity slider once
    here (see :meth:`LayeredRig.prepare_rigidity`); the other arguments are those of
    :func:`deform_animation`.

    Returns
    -------
    rig : LayeredRig
    info : dict
        ``layer_ids`` (layer id of each rig layer, in z-order), ``deform`` (indices of
        the deformable strokes), ``mapping`` (per deformable stroke: how its drawn
        points follow the solve, and those points at rest: the stroke's own points with
        its samples inserted, see :func:`merge_with_samples`), ``joints`` (the joints
        used, ``(a, b, point)``).
    """
    n = len(strokes)
    if n == 0:
        raise DeformError("the sketch is empty: there are no strokes to deform")
    pts = [np.asarray(p, dtype=np.float64).reshape(-1, 2) for p in strokes]
    for s, p in enumerate(pts):
        if len(p) == 0 or not np.all(np.isfinite(p)):
            raise DeformError(f"stroke {s} has no points or has non-finite coordinates")
    roles = list(roles) if roles is not None else ["normal"] * n
    rig_r = np.ones(n) if rigidity is None else np.asarray(rigidity, dtype=np.float64)
    layer_of = np.zeros(n, dtype=np.int64) if layers is None else np.asarray(layers, np.int64)
    wid = np.full(n, 2.0) if widths is None else np.asarray(widths, dtype=np.float64)
    cl = np.zeros(n, dtype=bool) if closed is None else np.asarray(closed, dtype=bool)
    for name, arr in (("roles", roles), ("rigidity", rig_r), ("layers", layer_of),
                      ("widths", wid), ("closed", cl)):
        if len(arr) != n:
            raise DeformError(f"{name} has {len(arr)} entries for {n} strokes")
    bad = [s for s, r in enumerate(roles) if r not in ROLES]
    if bad:
        raise DeformError(f"stroke {bad[0]} has role {roles[bad[0]]!r}; use one of {ROLES}")
    handles = np.asarray(handles, dtype=np.float64).reshape(-1, 2)
    deform = [s for s in range(n) if roles[s] == "normal"]
    if not deform:
        return None, {"layer_ids": [], "deform": [], "mapping": {}, "joints": []}

    layer_ids = sorted({int(layer_of[s]) for s in deform})
    allp = np.concatenate([pts[s] for s in deform])
    diag = float(np.hypot(*(allp.max(0) - allp.min(0))))
    radius = max(float(wid[deform].max()), 0.025 * diag, 1e-3)
    total_len = {lid: 0.0 for lid in layer_ids}
    for s in deform:
        total_len[int(layer_of[s])] += _length(pts[s]) + radius
    # Every point that must ride on a mesh fills the enclosed area it sits in.
    fill = handles
    if joints is not None and not isinstance(joints, str):
        fill = np.vstack([handles, np.asarray(joints, dtype=np.float64).reshape(-1, 2)])
    meshes, mapping = [], {}
    for lid in layer_ids:
        members = [s for s in deform if layer_of[s] == lid]
        share = total_len[lid] / sum(total_len.values())
        budget = max(60, int(vertex_budget * share))
        # the rest of the drawing, so a layer that holds only part of an outline still
        # gets its share of the inside (decoration strokes close it but take none)
        others = [s for s in range(n) if s not in members]
        V, F = build_mesh([pts[s] for s in members], wid[members], budget, radius=radius,
                          fill_points=fill, closed=[bool(cl[s]) for s in members],
                          others=[pts[s] for s in others],
                          others_closed=[bool(cl[s]) for s in others],
                          others_meshed=[roles[s] == "normal" for s in others])
        edge = mean_edge_length(V, F)
        h = SAMPLE_SPACING_EDGES * edge
        shaped = [not rides_mesh(pts[s], bool(cl[s]), edge, rig_r[s]) for s in members]
        fits = within_sample_budget([_length(pts[s]) if k else 0.0
                                     for s, k in zip(members, shaped, strict=True)],
                                    [rig_r[s] > 1.0 for s in members], h,
                                    SAMPLES_PER_VERTEX * budget)
        samples, sampled, riding = [], [], []
        first = len(V)  # a layer's unknowns: its mesh vertices, then its strokes' samples
        for s, keeps_shape, fit in zip(members, shaped, fits, strict=True):
            smp = resample_stroke(pts[s], h, bool(cl[s]))
            drawn = merge_with_samples(pts[s], smp, bool(cl[s]))
            if preserve_strokes and keeps_shape and fit:
                samples.append(smp)
                sampled.append(s)
                seg, coords = segment_frames(drawn, smp, bool(cl[s]))
                mapping[s] = ("segments", len(meshes), (seg + first, coords), drawn)
                first += len(smp)
            else:
                riding.append((s, drawn))
        if riding:  # located together: one search over the mesh, not one per stroke
            t, b, _ = nearest_in_mesh(V, F, np.vstack([d for _, d in riding]))
            ends = np.cumsum([len(d) for _, d in riding])
            for (s, drawn), hi in zip(riding, ends, strict=True):
                lo = hi - len(drawn)
                mapping[s] = ("mesh", len(meshes), (F[t[lo:hi]], b[lo:hi]), drawn)
        meshes.append(LayerMesh(V, F, samples, sampled, [bool(cl[s]) for s in sampled],
                                contact=radius))

    if isinstance(joints, str):
        if joints != "auto":
            raise DeformError(f"joints must be 'auto', None or a list, not {joints!r}")
        joint_list = auto_joints([(L.V, L.F) for L in meshes])
    elif joints is None:
        joint_list = []
    else:
        joint_list = _user_joints(joints, meshes)
    rig = LayeredRig(
        meshes, handles, handle_names=handle_names, joints=joint_list,
        rigidity=rig_r, gamma_link=gamma_link, gamma_sketch=gamma_sketch,
        slider_strokes=[s for s in (slider_strokes or ())
                        if mapping.get(s, ("",))[0] == "segments"],
    )
    return rig, {"layer_ids": layer_ids, "deform": deform, "mapping": mapping,
                 "joints": joint_list}


def _length(p: np.ndarray) -> float:
    return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum()) if len(p) > 1 else 0.0


def _user_joints(joints, meshes):
    """Joints given as points (J, 2): each ties the two topmost layers that contain it."""
    from livesketch.deform.locate import locate

    out = []
    for j, p in enumerate(np.asarray(joints, dtype=np.float64).reshape(-1, 2)):
        inside = [li for li, L in enumerate(meshes) if locate(L.V, L.F, p[None])[0][0] >= 0]
        if len(inside) < 2:
            raise DeformError(
                f"joint {j} at ({p[0]:.1f}, {p[1]:.1f}) must lie where two layers overlap"
            )
        out.append((inside[-2], inside[-1], p))
    return out


class StrokeLayout:
    """Where each stroke's points go in the output: strokes in z-order, pieces joined.

    The pieces of a split stroke (``continues``, see :mod:`livesketch.core.stroke_chains`)
    are laid out one after the other as one output stroke: a piece's first point, where
    it meets the piece before at rest, is left out (that point is the previous piece's
    last), and so is a closed chain's last point; the line is then continuous on every
    frame, with one end at each end, whatever the pieces' roles.

    Parameters
    ----------
    pts : list of ndarray, each shape (n_s, 2)
        Each stroke's drawn points at rest.
    layer_of : sequence of int
    z : dict of layer id -> z
        A chain is drawn at its first piece's layer's z.
    continues : sequence of int, optional
        Index of the stroke each one continues, or -1.
    closed : sequence of bool, optional

    Attributes
    ----------
    chains : list of list of int
        Stroke indices of each output stroke, in drawing order.
    offsets : ndarray of int, shape (C + 1,)
        Output stroke ``c`` is ``rest[offsets[c]:offsets[c + 1]]``.
    rest : ndarray, shape (N, 2)
    slots : dict of int -> (int, int, int, int)
        Stroke ``s``'s points ``[lo:hi]`` go to output rows ``[a:b]``: ``(a, b, lo, hi)``.
    closed : ndarray of bool, shape (C,)
    """

    def __init__(self, pts, layer_of, z, continues=None, closed=None) -> None:
        n = len(pts)
        cont = [-1] * n if continues is None else [int(c) for c in continues]
        cl = [False] * n if closed is None else [bool(c) for c in closed]
        found = chains(cont)
        found.sort(key=lambda c: (z.get(int(layer_of[c[0][0]]), int(layer_of[c[0][0]])),
                                  c[0][0]))
        self.chains = [c for c, _ in found]
        self.slots: dict[int, tuple[int, int, int, int]] = {}
        rows, offsets, closed_out = 0, [0], []
        for order, ring in found:
            for k, s in enumerate(order):
                p = pts[s]
                lo = 1 if k and len(p) > 1 and np.allclose(p[0], pts[order[k - 1]][-1],
                                                           rtol=0, atol=1e-9) else 0
                hi = len(p)
                if (ring and k == len(order) - 1 and len(order) > 1 and hi - lo > 1
                        and np.allclose(p[-1], pts[order[0]][0], rtol=0, atol=1e-9)):
                    hi -= 1
                self.slots[s] = (rows, rows + hi - lo, lo, hi)
                rows += hi - lo
            offsets.append(rows)
            closed_out.append(ring or (len(order) == 1 and cl[order[0]]))
        self.offsets = np.asarray(offsets, dtype=np.int64)
        self.closed = np.asarray(closed_out, dtype=bool)
        self.rest = np.zeros((rows, 2))
        for s, (a, b, lo, hi) in self.slots.items():
            self.rest[a:b] = pts[s][lo:hi]

    def place(self, frame: np.ndarray, s: int, points: np.ndarray) -> None:
        """Write stroke ``s``'s points (n_s, 2) into one frame's rows (N, 2)."""
        a, b, lo, hi = self.slots[s]
        frame[a:b] = points[lo:hi]

    def first(self, values) -> list:
        """A per-stroke value for each output stroke: its first piece's."""
        return [values[c[0]] for c in self.chains]


def stroke_points(rig: LayeredRig, info: dict, U: list[np.ndarray], s: int) -> np.ndarray:
    """Deformed points (n, 2) of deformable stroke ``s`` from a solve result ``U``."""
    kind, li, data, _drawn = info["mapping"][s]
    if kind == "segments":
        return apply_segment_frames(U[li], data[0], data[1])
    verts, bary = data
    return np.einsum("nk,nkd->nd", bary, U[li][verts])


def deform_animation(
    strokes: Sequence[np.ndarray],
    handle_rest: np.ndarray,
    handle_targets: np.ndarray,
    *,
    roles: Sequence[str] | None = None,
    rigidity: Sequence[float] | None = None,
    layers: Sequence[int] | None = None,
    layer_z: dict[int, int] | None = None,
    widths: Sequence[float] | None = None,
    colors: Sequence[str] | None = None,
    closed: Sequence[bool] | None = None,
    continues: Sequence[int] | None = None,
    pins: np.ndarray | None = None,
    joints: str | np.ndarray | None = "auto",
    handle_names: Sequence[str] | None = None,
    fps: float = 24.0,
    width: float | None = None,
    height: float | None = None,
    vertex_budget: int = 2000,
    preserve_strokes: bool = True,
    progress: Callable[[float, float], None] | None = None,
    cancelled: Callable[[], bool] | None = None,
) -> AnimationGeometry:
    """Deform a drawing for every frame of its handles' motion.

    Parameters
    ----------
    strokes : list of ndarray, each shape (n_s, 2)
        Stroke polylines in sketch units.
    handle_rest : ndarray, shape (H, 2)
        Control points on the drawing at rest.
    handle_targets : ndarray, shape (T, H, 2)
        Where each control point goes on each frame.
    roles : list of str, optional
        ``"normal"`` (deformed) or ``"decoration"`` (stays still) per stroke.
    rigidity : list of float, optional
        Rigidity multiplier (>= 1) per stroke.
    layers : list of int, optional
        Layer id per stroke; one mesh per layer.
    layer_z : dict, optional
        Layer id -> z (higher drawn later); default the layer id itself.
    widths, colors, closed : optional
        Stroke styles, carried to the output.
    continues : list of int, optional
        Per stroke, the index of the stroke it continues (a piece of a split stroke,
        see :class:`StrokeLayout`), or -1; the pieces come out as one stroke.
    pins : ndarray, shape (P, 2), optional
        Stationary control points (targets equal to their rest on every frame).
    joints : "auto", None or ndarray (J, 2)
        Joints between layers: placed at each overlap region's centre, none, or given.
    handle_names : list of str, optional
        Names for error messages; default the handle index.
    fps, width, height : float
        Carried to the output (width / height default to the drawing's extent).
    vertex_budget : int
        Mesh vertices over all layers.
    preserve_strokes : bool
        Stroke-preserving ARAP (Eq. 3-4) or plain ARAP on the mesh.
    progress : callable, optional
        ``progress(done, total)`` after each frame.
    cancelled : callable, optional
        Polled each frame; True raises :class:`Cancelled`.

    Returns
    -------
    AnimationGeometry
        Strokes in z-order (by layer z, then input order), the pieces of a split stroke
        joined into one (its first piece's style). A deformable stroke's points
        are its own points with its solver samples inserted along it (the same polyline
        at rest), so it is drawn through its deformed samples; decoration strokes keep
        exactly their points. ``handle_vertices`` and
        ``handle_targets`` list the control points and then the pins.
    """
    rest = np.asarray(handle_rest, dtype=np.float64).reshape(-1, 2)
    targets = np.asarray(handle_targets, dtype=np.float64)
    if targets.ndim != 3 or targets.shape[1:] != (len(rest), 2) or targets.shape[0] < 1:
        raise DeformError(
            f"handle targets must have shape (frames, {len(rest)}, 2), got {targets.shape}"
        )
    names = list(handle_names) if handle_names is not None else [str(i) for i in range(len(rest))]
    bad = np.argwhere(~np.isfinite(targets).all(axis=2))
    if bad.size:
        t, h = bad[0]
        raise DeformError(f"control point {names[h]} has a non-finite target on frame {t}")
    pins = np.zeros((0, 2)) if pins is None else np.asarray(pins, dtype=np.float64).reshape(-1, 2)
    all_rest = np.vstack([rest, pins])
    all_names = names + [f"pin {i}" for i in range(len(pins))]
    T = targets.shape[0]
    all_targets = np.concatenate([targets, np.broadcast_to(pins, (T, *pins.shape))], axis=1)

    rig, info = build_rig(
        strokes, all_rest, roles=roles, rigidity=rigidity, layers=layers, widths=widths,
        closed=closed, joints=joints, handle_names=all_names, vertex_budget=vertex_budget,
        preserve_strokes=preserve_strokes,
    )
    n = len(strokes)
    pts = [np.asarray(p, dtype=np.float64).reshape(-1, 2) for p in strokes]
    for s, entry in info["mapping"].items():
        pts[s] = entry[3]
    layer_of = np.zeros(n, dtype=np.int64) if layers is None else np.asarray(layers, np.int64)
    if continues is not None and len(continues) != n:
        raise DeformError(f"continues has {len(continues)} entries for {n} strokes")
    layout = StrokeLayout(pts, layer_of, layer_z or {}, continues, closed)
    check_output_size(len(layout.rest), T)  # before the (T, N, 2) frames are made
    rest_points = layout.rest
    frames = np.broadcast_to(rest_points, (T, *rest_points.shape)).copy()

    if rig is not None:
        mesh_V = np.vstack([L.V for L in rig.layers])
        v_off = np.concatenate([[0], np.cumsum([L.n_mesh for L in rig.layers])])
        mesh_F = np.vstack([L.F + v_off[i] for i, L in enumerate(rig.layers)])
        handle_vertices = np.array([
            v_off[a.layer] + a.verts[int(np.argmax(a.bary))] for a in rig.anchors
        ], dtype=np.int64)
    else:
        mesh_V, mesh_F = np.zeros((0, 2)), np.zeros((0, 3), dtype=np.int64)
        handle_vertices = np.full(len(all_rest), -1, dtype=np.int64)
    mesh_frames = np.broadcast_to(mesh_V, (T, *mesh_V.shape)).copy()
    for t in range(T):
        if cancelled is not None and cancelled():
            raise Cancelled("deformation cancelled")
        if rig is not None:
            U = rig.solve(all_targets[t])
            mesh_frames[t] = np.vstack([U[i][: L.n_mesh] for i, L in enumerate(rig.layers)])
            for s in info["deform"]:
                layout.place(frames[t], s, stroke_points(rig, info, U, s))
        if progress is not None:
            progress(t + 1, T)

    lo = rest_points.min(axis=0)
    hi = rest_points.max(axis=0)
    return AnimationGeometry(
        rest_points=rest_points,
        stroke_offsets=layout.offsets,
        frames=frames,
        fps=float(fps),
        width=float(width) if width is not None else float(hi[0] + max(lo[0], 0.0)),
        height=float(height) if height is not None else float(hi[1] + max(lo[1], 0.0)),
        colors=layout.first(colors) if colors is not None else [],
        widths=np.asarray(layout.first(widths)) if widths is not None else np.zeros(0),
        closed=layout.closed if closed is not None else np.zeros(0, bool),
        mesh_vertices=mesh_V,
        mesh_triangles=mesh_F,
        mesh_frames=mesh_frames,
        handle_vertices=handle_vertices,
        handle_targets=all_targets,
    )
