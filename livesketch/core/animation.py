"""The per-frame stroke geometry that deformation produces and every export writer reads.

This is the contract between ``deform`` (producer) and ``render`` / ``io`` writers
(consumers). Its arrays are the ``*.npz`` geometry export of DESIGN.md; the styles
(colour, width) come from the sketch and are carried alongside.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class AnimationGeometry:
    """Deformed strokes for every frame, plus the mesh that carried them.

    Attributes
    ----------
    rest_points : ndarray, shape (N, 2)
        All stroke points at rest, strokes concatenated in z-order (first drawn first).
    stroke_offsets : ndarray of int, shape (S + 1,)
        Stroke ``s`` is ``rest_points[stroke_offsets[s]:stroke_offsets[s + 1]]``.
    frames : ndarray, shape (T, N, 2)
        The deformed stroke points per frame.
    fps : float
        Frames per second of ``frames``.
    width, height : float
        Canvas size in sketch units (the SVG viewBox size).
    colors : list of str, length S
        Stroke colours as ``"#rrggbb"`` or ``"#rrggbbaa"``.
    widths : ndarray, shape (S,)
        Stroke widths in sketch units.
    closed : ndarray of bool, shape (S,)
        Whether each stroke is a closed loop.
    mesh_vertices : ndarray, shape (V, 2)
    mesh_triangles : ndarray of int, shape (F, 3)
    mesh_frames : ndarray, shape (T, V, 2)
    handle_vertices : ndarray of int, shape (H,)
        Mesh vertex nearest to each handle (handles may sit inside triangles).
    handle_targets : ndarray, shape (T, H, 2)
    """

    rest_points: np.ndarray
    stroke_offsets: np.ndarray
    frames: np.ndarray
    fps: float
    width: float
    height: float
    colors: list[str] = field(default_factory=list)
    widths: np.ndarray = field(default_factory=lambda: np.zeros(0))
    closed: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool))
    mesh_vertices: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    mesh_triangles: np.ndarray = field(default_factory=lambda: np.zeros((0, 3), dtype=np.int64))
    mesh_frames: np.ndarray = field(default_factory=lambda: np.zeros((0, 0, 2)))
    handle_vertices: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    handle_targets: np.ndarray = field(default_factory=lambda: np.zeros((0, 0, 2)))

    def __post_init__(self) -> None:
        n_strokes = len(self.stroke_offsets) - 1
        if not self.colors:
            self.colors = ["#000000"] * n_strokes
        if len(self.widths) == 0:
            self.widths = np.full(n_strokes, 2.0)
        if len(self.closed) == 0:
            self.closed = np.zeros(n_strokes, dtype=bool)

    @property
    def n_frames(self) -> int:
        return int(self.frames.shape[0])

    @property
    def n_strokes(self) -> int:
        return len(self.stroke_offsets) - 1

    def stroke(self, s: int, frame: int | None = None) -> np.ndarray:
        """Points of stroke ``s`` at ``frame`` (rest shape when ``frame`` is None), (n, 2)."""
        a, b = int(self.stroke_offsets[s]), int(self.stroke_offsets[s + 1])
        src = self.rest_points if frame is None else self.frames[frame]
        return src[a:b]


def fit_canvas(
    geometry: AnimationGeometry, margin: float | None = None
) -> tuple[AnimationGeometry, np.ndarray]:
    """Grow the canvas so every frame of the animation is inside it.

    A drawing that swims, flies or jumps leaves its sketch's canvas; exports would cut
    it off. The new canvas is the union of the old one, ``[0, width] x [0, height]``,
    and the bounding box of all stroke points on all frames (grown by half the widest
    stroke plus ``margin``). Every coordinate is shifted so the canvas starts at (0, 0)
    again. A geometry that already fits comes back unchanged (the same object) with a
    zero offset.

    Parameters
    ----------
    geometry : AnimationGeometry
    margin : float, optional
        Extra room around the animation, in sketch units; defaults to 2 % of the
        larger canvas side.

    Returns
    -------
    fitted : AnimationGeometry
    offset : ndarray, shape (2,)
        What was added to every coordinate (to place the UI's overlays the same way).
    """
    if margin is None:
        margin = 0.02 * max(geometry.width, geometry.height)
    pts = geometry.frames.reshape(-1, 2) if geometry.frames.size else geometry.rest_points
    if pts.size == 0:
        return geometry, np.zeros(2)
    pad = margin + 0.5 * float(np.max(geometry.widths, initial=0.0))
    lo = np.minimum(pts.min(axis=0) - pad, 0.0)
    hi = np.maximum(pts.max(axis=0) + pad, (geometry.width, geometry.height))
    if np.all(lo >= 0.0) and hi[0] <= geometry.width and hi[1] <= geometry.height:
        return geometry, np.zeros(2)
    shift = -lo

    def moved(a: np.ndarray) -> np.ndarray:
        return a + shift if a.size else a

    fitted = AnimationGeometry(
        rest_points=moved(geometry.rest_points),
        stroke_offsets=geometry.stroke_offsets,
        frames=moved(geometry.frames),
        fps=geometry.fps,
        width=float(hi[0] - lo[0]),
        height=float(hi[1] - lo[1]),
        colors=list(geometry.colors),
        widths=geometry.widths,
        closed=geometry.closed,
        mesh_vertices=moved(geometry.mesh_vertices),
        mesh_triangles=geometry.mesh_triangles,
        mesh_frames=moved(geometry.mesh_frames),
        handle_vertices=geometry.handle_vertices,
        handle_targets=moved(geometry.handle_targets),
    )
    return fitted, shift
