"""Strokes at the resolution the mesh can show, and bounds on what a deformation holds.

The stroke-preserving solve adds unknowns for each stroke's samples, three link
triangles per sample, sketch triangles along it and contact triangles to every other
stroke within reach; all of it grows with the drawing, not with the mesh. Inside one
mesh triangle the motion is one affine map, so a stroke shorter than a mesh edge has no
shape of its own the mesh could keep or lose: it rides the mesh (barycentric in the
triangles under it), and 20,000 tiny strokes cost what their points cost. The samples of
all strokes are held to a budget (a few per mesh vertex): strokes past it ride the mesh
too, and an output that cannot fit is refused in words.
"""

from __future__ import annotations

import numpy as np

from livesketch.core.errors import DeformError

#: Samples over all strokes per mesh vertex of the budget: the solver's unknowns and
#: triangles then stay within a small multiple of the mesh's.
SAMPLES_PER_VERTEX = 2
#: Values of the output's per-frame stroke points (frames x points x 2, 8 bytes each):
#: 2^28 is 2 GB.
MAX_FRAME_VALUES = 2**28


def polyline_length(points: np.ndarray, closed: bool = False) -> float:
    """Length of a polyline ``(n, 2)`` (with its closing segment when ``closed``)."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if closed and len(p) > 2:
        p = np.vstack([p, p[:1]])
    return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum()) if len(p) > 1 else 0.0


def rides_mesh(points: np.ndarray, closed: bool, edge: float, rigidity: float = 1.0) -> bool:
    """Whether a stroke is below what the mesh resolves: shorter than one mesh edge
    (and not made rigid by the user, who asked for its shape to be kept)."""
    return rigidity <= 1.0 and polyline_length(points, closed) < edge


def within_sample_budget(lengths: list[float], rigid: list[bool], spacing: float,
                         budget: int) -> list[bool]:
    """Which strokes keep their shape (are sampled) within ``budget`` samples.

    A stroke at ``spacing`` costs about ``length / spacing + 1`` samples. Rigid strokes
    (the user asked for their shape) come first, then the others in drawing order; a
    stroke that no longer fits rides the mesh. Spacing the samples wider instead would
    tie samples far apart to each other, and the factorisation fills in (a 5,000-point
    scribble across the canvas took 90 s and 0.8 GB that way).

    Parameters
    ----------
    lengths : list of float
        Each stroke's length.
    rigid : list of bool
    spacing : float
        The sample spacing.
    budget : int

    Returns
    -------
    list of bool
        Per stroke, in the order given.
    """
    keep = [False] * len(lengths)
    used = 0
    order = sorted(range(len(lengths)), key=lambda i: (not rigid[i], i))
    for i in order:
        cost = int(np.ceil(lengths[i] / spacing)) + 1 if spacing > 0 else 1
        if used + cost <= budget:
            keep[i] = True
            used += cost
    return keep


def check_output_size(n_points: int, n_frames: int) -> None:
    """Refuse an animation whose per-frame points would not fit in memory.

    Raises
    ------
    DeformError
        Saying how large it would be and what to reduce.
    """
    values = 2 * int(n_points) * int(n_frames)
    if values > MAX_FRAME_VALUES:
        raise DeformError(
            f"the animation would hold {n_points} points on each of {n_frames} frames "
            f"({values * 8 / 2**30:.1f} GB); at most {MAX_FRAME_VALUES * 8 / 2**30:g} GB: "
            "simplify the drawing or deform fewer frames")
