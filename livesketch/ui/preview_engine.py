"""The live preview's rig: built once per drawing, solved per frame on demand (no Qt).

The preview must look like the export and answer within a frame or two of a change, so
it keeps every stage's result and redoes only what a change touches:

* strokes, roles, layers, joints or the number of points changed -> the rig is rebuilt
  (:func:`~livesketch.deform.animate.build_rig`, a mesh and a factorisation, ~0.1-0.2 s);
* only mapped points, pins or user joints were dropped elsewhere, each still inside its
  layer's mesh (a joint: tying the same two layers) -> :meth:`LayeredRig.move_handle` /
  :meth:`LayeredRig.move_joint` (exact low-rank updates, a few milliseconds; the mesh is
  kept, as a rebuild would mesh it the same); anything else falls back to a rebuild;
* the motion adjustment changed -> only the per-frame targets are recomputed;
* a rigidity slider moves -> :meth:`LayeredRig.set_rigidity` (a low-rank update of the
  cached factors on the strokes :meth:`LayeredRig.prepare_rigidity` was told about);
* a frame is shown -> that frame is solved (back-substitution) unless it is cached.

Frames are written into an :class:`AnimationGeometry` laid out exactly as
:func:`~livesketch.deform.animate.deform_animation` lays it out, so the canvas paints it
with the exporters' own :func:`~livesketch.render.frame.paint_frame`.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from livesketch.core.animation import AnimationGeometry
from livesketch.core.errors import LiveSketchError
from livesketch.core.model import Project
from livesketch.core.stroke_chains import stroke_continues
from livesketch.pipeline import MotionTransfer, project_joints, project_targets


def with_current_bindings(project: Project, transfer: MotionTransfer) -> MotionTransfer:
    """``transfer`` with its sketch points taken from the project's bindings (user drags)."""
    pts = np.array(transfer.sketch_points, dtype=np.float64, copy=True)
    for k, pid in enumerate(transfer.point_ids):
        b = project.binding(transfer.motion_id, pid)
        if b is not None:
            pts[k] = (b.x, b.y)
    return dataclasses.replace(transfer, sketch_points=pts)


def preview_frame_index(video_frame: int, n_frames: int, start: int, speed: float) -> int:
    """The animation frame shown beside ``video_frame`` (side by side, in sync).

    The animation's frame ``k`` is made from video frame ``start + k * speed``.
    """
    if n_frames <= 0:
        return 0
    k = int(round((video_frame - start) / max(speed, 1e-6)))
    return max(0, min(n_frames - 1, k))


class PreviewEngine:
    """The deformed drawing of a project, frame by frame.

    Attributes
    ----------
    transfers : dict of int -> MotionTransfer
        "Map points" results by motion id (the preview needs them: they hold the outline
        similarity that turns video displacements into sketch displacements). For an
        opened project the workflow rebuilds them from the stored placements
        (:func:`~livesketch.pipeline.stored_transfer`); the bindings always win over
        their ``sketch_points`` (:func:`with_current_bindings`).
    geometry : AnimationGeometry or None
        The animation; only frames in ``solved`` hold deformed points.
    message : str
        Why there is no preview (plain words), when ``geometry`` is None.
    """

    def __init__(self, vertex_budget: int = 2000) -> None:
        self.vertex_budget = int(vertex_budget)
        self.transfers: dict[int, MotionTransfer] = {}
        self.geometry: AnimationGeometry | None = None
        self.rig = None
        self.info: dict = {}
        self.targets: np.ndarray | None = None  # (T, H, 2), control points then pins
        self.target_keys: list[tuple[int, int]] = []  # (motion id, point id) of those points
        self.solved = np.zeros(0, dtype=bool)
        self.message = "Press Map Points to place the video's points on the drawing."
        self._rigidity = np.zeros(0)
        self._order: list[list[int]] = []  # stroke indices of each output stroke
        self._stroke_layout = None  # where each stroke's points go (StrokeLayout)
        self._offsets = np.zeros(1, dtype=np.int64)
        self._n_pins = 0
        self._built_from: tuple | None = None  # what the rig was built from, but handles
        self._handles = np.zeros((0, 2))  # the handle rest positions the rig has now
        self._joint_points = np.zeros((0, 2))  # and the user's joints (none when automatic)

    # -------------------------------------------------------------- state
    @property
    def ready(self) -> bool:
        return self.geometry is not None

    def set_transfers(self, transfers: list[MotionTransfer]) -> None:
        self.transfers = {t.motion_id: t for t in transfers}

    def current_transfers(self, project: Project) -> list[MotionTransfer]:
        """The transfers of the project's motions, with the bindings as they are now."""
        out = []
        for m in project.motions:
            t = self.transfers.get(m.id)
            if t is None or [p.id for p in m.points] != t.point_ids:
                continue
            if any(project.binding(m.id, pid) is None for pid in t.point_ids):
                continue  # Map Points was undone: no preview until it is mapped again
            out.append(with_current_bindings(project, t))
        return out

    def clear(self, message: str) -> None:
        self.geometry = None
        self.rig = None
        self._built_from = None
        self.targets = None
        self.solved = np.zeros(0, dtype=bool)
        self.message = message

    # -------------------------------------------------------------- building
    def rebuild(self, project: Project) -> None:
        """Mesh and factor the drawing and compute the targets; frames are solved later.

        When only mapped points, pins or user joints moved since the last build, they
        are moved on the rig instead (:meth:`move_points`): the same result, no new mesh.
        """
        if not project.sketch.strokes:
            self.clear("Draw or import a drawing to see it move.")
            return
        transfers = self.current_transfers(project)
        if not transfers or len(transfers) != len(project.motions):
            self.clear("Press Map Points to place the video's points on the drawing.")
            return
        handles, names = self._handles_of(project, transfers)
        built_from = self._build_inputs(project, names)
        if self._move_handles(project, built_from, handles):
            return
        self._build(project, handles, names, built_from)

    def move_points(self, project: Project) -> bool:
        """Bring the rig up to date by the fast path only, when it applies.

        True when only mapped points, pins or joints moved (each still inside its mesh)
        and the rig now has them there (a few milliseconds, no new mesh); False when a
        :meth:`rebuild` is needed. Meant for the UI thread before starting a rebuild.
        """
        transfers = self.current_transfers(project)
        if self.rig is None or not transfers or len(transfers) != len(project.motions):
            return False
        handles, names = self._handles_of(project, transfers)
        return self._move_handles(project, self._build_inputs(project, names), handles)

    @staticmethod
    def _handles_of(project: Project, transfers) -> tuple[np.ndarray, list[str]]:
        """Rest positions (H, 2) of the mapped points then the pins, and their names."""
        rest = np.vstack([t.sketch_points for t in transfers])
        names = [project.motion(t.motion_id).point(pid).label for t in transfers
                 for pid in t.point_ids]
        pins = np.array([[p.x, p.y] for p in project.pins], dtype=np.float64).reshape(-1, 2)
        names += [f"pin {i + 1}" for i in range(len(pins))]
        return np.vstack([rest, pins]), names

    def _build(self, project: Project, handles: np.ndarray, names: list[str],
               built_from: tuple) -> None:
        from livesketch.deform.animate import build_rig

        strokes = project.sketch.strokes
        n_pins = len(project.pins)
        try:
            rig, info = build_rig(
                [s.points for s in strokes], handles, roles=[s.role for s in strokes],
                rigidity=[s.rigidity for s in strokes], layers=[s.layer_id for s in strokes],
                widths=[s.width for s in strokes], closed=[s.closed for s in strokes],
                joints=project_joints(project), handle_names=names,
                vertex_budget=self.vertex_budget,
            )
        except LiveSketchError as exc:
            self.clear(f"The drawing cannot be deformed: {exc}")
            return
        self.rig, self.info = rig, info
        self._built_from, self._handles = built_from, handles.copy()
        self._joint_points = self._user_joints(project)
        self._n_pins = n_pins
        self._rigidity = np.array([s.rigidity for s in strokes], dtype=np.float64)
        self._layout(project)
        self.message = ""
        self.retarget(project)

    def _build_inputs(self, project: Project, names: list[str]) -> tuple:
        """Everything the rig is built from except the handles' rest positions."""
        strokes = project.sketch.strokes
        joints = project_joints(project)
        return (
            tuple(np.asarray(s.points, dtype=np.float64).tobytes() for s in strokes),
            tuple((s.role, s.layer_id, float(s.width), bool(s.closed), s.continues)
                  for s in strokes),
            joints if joints is None or isinstance(joints, str) else ("points", len(joints)),
            tuple(names), self.vertex_budget,
        )

    def _move_handles(self, project: Project, built_from: tuple, handles: np.ndarray) -> bool:
        """The fast path: only handles moved, each inside its layer's mesh. Done or not.

        The mesh is kept: a rebuild meshes the same region, since a point inside the mesh
        fills no new hole. A point dropped outside, in a hole, or onto another layer
        needs a new mesh or solve order: False, and the caller rebuilds.
        """
        from livesketch.deform.layers import LayeredRig

        rig = self.rig
        if (not isinstance(rig, LayeredRig) or built_from != self._built_from
                or handles.shape != self._handles.shape):
            return False
        moved = np.nonzero(np.any(handles != self._handles, axis=1))[0]
        joints = self._user_joints(project)
        moved_joints = np.nonzero(np.any(joints != self._joint_points, axis=1))[0]
        try:
            for h in moved:
                rig.move_handle(int(h), handles[h])
                self._handles[h] = handles[h]
            for j in moved_joints:
                self._move_joint(int(j), joints[j])
            wanted = np.array([s.rigidity for s in project.sketch.strokes], dtype=np.float64)
            if not np.array_equal(wanted, self._rigidity):
                rig.set_rigidity(wanted)  # exact, as a rebuild with these values
                self._rigidity = wanted
        except LiveSketchError:
            self._built_from = None  # some handles moved: this rig is left for a rebuild
            return False
        self._layout(project)
        self.message = ""
        self.retarget(project)
        return True

    @staticmethod
    def _user_joints(project: Project) -> np.ndarray:
        joints = project_joints(project)
        if joints is None or isinstance(joints, str):
            return np.zeros((0, 2))
        return joints

    def _move_joint(self, j: int, p: np.ndarray) -> None:
        """Move a user joint on the rig, if a rebuild would tie the same two layers there."""
        from livesketch.core.errors import DeformError
        from livesketch.deform.locate import locate

        a, b, _ = self.info["joints"][j]
        inside = [li for li, L in enumerate(self.rig.layers)
                  if locate(L.V, L.F, p[None])[0][0] >= 0]
        if inside[-2:] != [a, b]:
            raise DeformError(f"joint {j} now ties other layers: the rig must be rebuilt")
        self.rig.move_joint(j, p)
        self.info["joints"][j] = (a, b, p.copy())
        self._joint_points[j] = p

    def _layout(self, project: Project) -> None:
        """Strokes in z-order with their drawn points (samples inserted), the pieces of
        a split stroke joined: as the export (:class:`~livesketch.deform.animate.StrokeLayout`)."""
        from livesketch.deform.animate import StrokeLayout

        sketch = project.sketch
        pts = [s.points for s in sketch.strokes]
        for s, entry in self.info.get("mapping", {}).items():
            pts[s] = entry[3]
        z = {layer.id: layer.z for layer in sketch.layers}
        layout = StrokeLayout(pts, [s.layer_id for s in sketch.strokes], z,
                              stroke_continues(sketch), [s.closed for s in sketch.strokes])
        self._stroke_layout = layout
        self._order = layout.chains
        self._offsets = layout.offsets
        self._rest = layout.rest
        if self.rig is not None:
            V = np.vstack([L.V for L in self.rig.layers])
            v_off = np.concatenate([[0], np.cumsum([L.n_mesh for L in self.rig.layers])])
            F = np.vstack([L.F + v_off[i] for i, L in enumerate(self.rig.layers)])
        else:
            V, F = np.zeros((0, 2)), np.zeros((0, 3), dtype=np.int64)
        self._mesh = (V, F)
        strokes = layout.first(sketch.strokes)
        self._styles = ([s.color for s in strokes], np.array([s.width for s in strokes]),
                        layout.closed)

    def retarget(self, project: Project, adjust: dict | None = None) -> None:
        """Recompute the per-frame targets (the adjustment changed); frames re-solve lazily.

        Parameters
        ----------
        adjust : dict of motion id -> MotionAdjust, optional
            Adjustments to use instead of the project's (a panel value not yet committed).
        """
        if self.rig is None and not self._order:
            return
        transfers = self.current_transfers(project)
        saved = dict(project.adjust)
        try:
            if adjust:
                project.adjust.update(adjust)
            targets = project_targets(project, transfers)
        except LiveSketchError as exc:
            self.clear(f"The motion cannot be used: {exc}")
            return
        finally:
            project.adjust.clear()
            project.adjust.update(saved)
        pins = np.array([[p.x, p.y] for p in project.pins], dtype=np.float64).reshape(-1, 2)
        T = len(targets)
        self.targets = np.concatenate([targets, np.broadcast_to(pins, (T, *pins.shape))], axis=1)
        self.target_keys = [(t.motion_id, pid) for t in transfers for pid in t.point_ids]
        first = project.motion(transfers[0].motion_id)
        V, F = self._mesh
        colors, widths, closed = self._styles
        self.geometry = AnimationGeometry(
            rest_points=self._rest, stroke_offsets=self._offsets,
            frames=np.broadcast_to(self._rest, (T, *self._rest.shape)).copy(),
            fps=float(first.video.fps or 24.0), width=float(project.sketch.width),
            height=float(project.sketch.height), colors=colors, widths=widths, closed=closed,
            mesh_vertices=V, mesh_triangles=F,
            mesh_frames=np.broadcast_to(V, (T, *V.shape)).copy(),
            handle_targets=self.targets,
        )
        self.solved = np.zeros(T, dtype=bool)

    # -------------------------------------------------------------- per frame
    def frame(self, t: int) -> int:
        """Make sure frame ``t`` (clamped) is solved; returns the clamped index."""
        from livesketch.deform.animate import stroke_points

        g = self.geometry
        if g is None:
            raise LiveSketchError(self.message or "there is no preview")
        t = max(0, min(int(t), g.n_frames - 1))
        if self.solved[t] or self.rig is None:
            self.solved[t] = True
            return t
        U = self.rig.solve(self.targets[t])
        g.mesh_frames[t] = np.vstack([U[i][: L.n_mesh] for i, L in enumerate(self.rig.layers)])
        for s in self.info["deform"]:
            self._stroke_layout.place(g.frames[t], s, stroke_points(self.rig, self.info, U, s))
        self.solved[t] = True
        return t

    def extent(self) -> tuple[float, float, float, float]:
        """The canvas the export will have: (x, y, width, height) in sketch units.

        Solves every frame (about a millisecond each) and grows the canvas over where the
        drawing goes, as :func:`~livesketch.core.animation.fit_canvas` does for exports.
        """
        from livesketch.core.animation import fit_canvas

        g = self.geometry
        if g is None:
            raise LiveSketchError(self.message or "there is no preview")
        for t in np.flatnonzero(~self.solved):
            self.frame(int(t))
        fitted, offset = fit_canvas(g)
        return (-float(offset[0]), -float(offset[1]), float(fitted.width),
                float(fitted.height))

    def prepare_rigidity(self, stroke_indices: list[int]) -> None:
        """Warm the low-rank path for a slider on these strokes (indices in sketch order)."""
        if self.rig is not None and stroke_indices:
            self.rig.prepare_rigidity([s for s in stroke_indices if s < len(self._rigidity)])

    def set_rigidity(self, stroke_indices: list[int], value: float) -> None:
        """A slider value on these strokes: update the factors, forget the solved frames."""
        if self.rig is None or not stroke_indices:
            return
        r = self._rigidity.copy()
        r[list(stroke_indices)] = max(1.0, float(value))
        self.rig.set_rigidity(r)
        self._rigidity = r
        self.solved[:] = False

    def finish_rigidity(self) -> None:
        """The slider was released: fold the low-rank updates into fresh factors."""
        if self.rig is not None:
            self.rig.refactor()
            self.solved[:] = False

    def layer_ids(self) -> list[int]:
        """Model layer id of each rig layer (in the rig's order)."""
        return list(self.info.get("layer_ids", []))

    def joints(self) -> list[tuple[int, int, np.ndarray]]:
        """The joints the rig uses: (layer id a, layer id b, point (2,))."""
        ids = self.layer_ids()
        return [(ids[a], ids[b], np.asarray(p, dtype=np.float64))
                for a, b, p in self.info.get("joints", [])]

    def layers_at(self, x: float, y: float) -> list[int]:
        """Model layer ids whose mesh contains (x, y), bottom first."""
        from livesketch.deform.locate import locate

        if self.rig is None:
            return []
        ids = self.layer_ids()
        p = np.array([[x, y]], dtype=np.float64)
        return [ids[i] for i, L in enumerate(self.rig.layers) if locate(L.V, L.F, p)[0][0] >= 0]
