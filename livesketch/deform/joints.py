"""Joints between layers: one at the centre of each region where two layers' meshes overlap."""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from livesketch.deform.locate import locate


def auto_joints(
    meshes: list[tuple[np.ndarray, np.ndarray]], grid: int = 160, min_fraction: float = 2e-3
) -> list[tuple[int, int, np.ndarray]]:
    """Place a joint at the centre of every overlap region of two layers' meshes.

    Parameters
    ----------
    meshes : list of (V (n, 2), F (m, 3))
        One mesh per layer, in z-order.
    grid : int
        Cells along the long side of each pair's overlap box (the overlap is found on
        this grid of cell centres).
    min_fraction : float
        Overlap regions smaller than this fraction of the overlap box are ignored (a
        sliver where two outlines graze each other is not a place to pin layers).

    Returns
    -------
    joints : list of (layer_a, layer_b, point (2,))
        ``layer_a < layer_b``; the point is the region's centroid, moved to the nearest
        cell of the region when the region is not convex enough to contain it, so it is
        inside both meshes.
    """
    out: list[tuple[int, int, np.ndarray]] = []
    boxes = [(V.min(axis=0), V.max(axis=0)) if len(V) else None for V, _ in meshes]
    for a in range(len(meshes)):
        for b in range(a + 1, len(meshes)):
            if boxes[a] is None or boxes[b] is None:
                continue
            lo = np.maximum(boxes[a][0], boxes[b][0])
            hi = np.minimum(boxes[a][1], boxes[b][1])
            if np.any(hi <= lo):
                continue
            step = float(np.max(hi - lo)) / grid
            nx, ny = int(np.ceil((hi[0] - lo[0]) / step)), int(np.ceil((hi[1] - lo[1]) / step))
            xs = lo[0] + (np.arange(nx) + 0.5) * step
            ys = lo[1] + (np.arange(ny) + 0.5) * step
            gx, gy = np.meshgrid(xs, ys)
            pts = np.column_stack([gx.ravel(), gy.ravel()])
            inside = locate(*meshes[a], pts)[0] >= 0
            inside[inside] = locate(*meshes[b], pts[inside])[0] >= 0
            mask = inside.reshape(ny, nx)
            labels, n = ndimage.label(mask, structure=np.ones((3, 3)))
            if n == 0:
                continue
            sizes = np.bincount(labels.ravel(), minlength=n + 1)
            for lab in range(1, n + 1):
                if sizes[lab] < max(4, min_fraction * nx * ny):
                    continue
                rows, cols = np.nonzero(labels == lab)
                cell = np.column_stack([xs[cols], ys[rows]])
                centre = cell.mean(axis=0)
                r = int(round((centre[1] - ys[0]) / step))
                c = int(round((centre[0] - xs[0]) / step))
                if not (0 <= r < ny and 0 <= c < nx and labels[r, c] == lab):
                    centre = cell[np.argmin(np.linalg.norm(cell - centre, axis=1))]
                out.append((a, b, centre))
    return out
