"""The raw geometry export (``*.npz``, DESIGN.md): save and load an :class:`AnimationGeometry`.

The file holds exactly these arrays::

    rest_points (N, 2)       stroke_offsets (S+1,)     frames (T, N, 2)
    mesh_vertices (V, 2)     mesh_triangles (F, 3)     mesh_frames (T, V, 2)
    handle_vertices (H,)     handle_targets (T, H, 2)  fps ()

Styles (colours, widths) and the canvas size are not part of it; :func:`load_npz` gives
default styles and the drawing's extent as the canvas.
"""

from __future__ import annotations

import os
import zipfile
from pathlib import Path

import numpy as np

from livesketch.core.animation import AnimationGeometry
from livesketch.core.atomic import atomic_path
from livesketch.core.errors import ExportError

ARRAYS = (
    "rest_points", "stroke_offsets", "frames", "mesh_vertices", "mesh_triangles",
    "mesh_frames", "handle_vertices", "handle_targets", "fps",
)


def geometry_arrays(geometry: AnimationGeometry) -> dict[str, np.ndarray]:
    """The export's arrays from ``geometry``, with their documented dtypes and shapes."""
    T = geometry.n_frames
    mesh_frames = np.asarray(geometry.mesh_frames, dtype=np.float64)
    targets = np.asarray(geometry.handle_targets, dtype=np.float64)
    V = np.asarray(geometry.mesh_vertices, dtype=np.float64).reshape(-1, 2)
    H = np.asarray(geometry.handle_vertices, dtype=np.int64).reshape(-1)
    return {
        "rest_points": np.asarray(geometry.rest_points, dtype=np.float64).reshape(-1, 2),
        "stroke_offsets": np.asarray(geometry.stroke_offsets, dtype=np.int64).reshape(-1),
        "frames": np.asarray(geometry.frames, dtype=np.float64),
        "mesh_vertices": V,
        "mesh_triangles": np.asarray(geometry.mesh_triangles, dtype=np.int64).reshape(-1, 3),
        "mesh_frames": mesh_frames.reshape(T, len(V), 2) if mesh_frames.size else
        np.zeros((T, len(V), 2)),
        "handle_vertices": H,
        "handle_targets": targets.reshape(T, len(H), 2) if targets.size else
        np.zeros((T, len(H), 2)),
        "fps": np.asarray(float(geometry.fps), dtype=np.float64),
    }


def _check(arrays: dict[str, np.ndarray], where: str) -> None:
    a = arrays
    N = len(a["rest_points"])
    T = a["frames"].shape[0] if a["frames"].ndim == 3 else -1
    problems = []
    off = a["stroke_offsets"]
    if off.ndim != 1 or len(off) < 1 or off[0] != 0 or off[-1] != N or np.any(np.diff(off) < 0):
        problems.append(f"stroke_offsets must rise from 0 to {N}")
    if a["frames"].ndim != 3 or a["frames"].shape[1:] != (N, 2):
        problems.append(f"frames must have shape (T, {N}, 2), not {a['frames'].shape}")
    nv = len(a["mesh_vertices"])
    if a["mesh_frames"].shape != (T, nv, 2):
        problems.append(f"mesh_frames must have shape ({T}, {nv}, 2), not {a['mesh_frames'].shape}")
    tri = a["mesh_triangles"]
    if tri.ndim != 2 or tri.shape[1] != 3 or (tri.size and (tri.min() < 0 or tri.max() >= nv)):
        problems.append("mesh_triangles must be (F, 3) indices of mesh_vertices")
    nh = len(a["handle_vertices"])
    if a["handle_targets"].shape != (T, nh, 2):
        problems.append(
            f"handle_targets must have shape ({T}, {nh}, 2), not {a['handle_targets'].shape}"
        )
    if a["fps"].shape != () or not np.isfinite(a["fps"]) or float(a["fps"]) <= 0:
        problems.append("fps must be one positive number")
    if problems:
        raise ExportError(f"{where}: " + "; ".join(problems))


def save_npz(geometry: AnimationGeometry, path: str | os.PathLike[str]) -> Path:
    """Write the geometry export of ``geometry`` to ``path`` atomically.

    Raises
    ------
    ExportError
        The geometry's arrays do not fit together (nothing is written).
    """
    arrays = geometry_arrays(geometry)
    _check(arrays, "cannot write the geometry export")
    with atomic_path(path, suffix=".npz") as tmp:
        with open(tmp, "wb") as fh:
            np.savez_compressed(fh, **arrays)
            fh.flush()
            os.fsync(fh.fileno())
    return Path(path)


#: The most the arrays of one geometry file may take once read (docs/formats.md): a
#: 1000-frame animation of 100,000 points is 1.6 GB.
MAX_ARRAY_BYTES = 2 * 2**30


def _check_sizes(path, where: str) -> None:
    """Refuse, before reading any array, a file whose arrays would not fit the bound
    (a compressed npz can unpack to far more than its size on disk)."""
    try:
        with zipfile.ZipFile(path) as zf:
            total = sum(info.file_size for info in zf.infolist())
    except FileNotFoundError:
        raise ExportError(f"{where}: no such file") from None
    except (OSError, zipfile.BadZipFile, EOFError, ValueError) as exc:
        raise ExportError(f"{where}: not a readable npz file ({exc or type(exc).__name__})"
                          ) from None
    if total > MAX_ARRAY_BYTES:
        raise ExportError(f"{where}: its arrays take {total / 2**30:.1f} GB once read; a "
                          f"geometry file may hold at most {MAX_ARRAY_BYTES / 2**30:g} GB")


def load_npz(path: str | os.PathLike[str]) -> AnimationGeometry:
    """Read a geometry export back into an :class:`AnimationGeometry`.

    Raises
    ------
    ExportError
        Missing file, not an npz, missing or inconsistent arrays (named).
    """
    where = f"{os.fspath(path)}"
    _check_sizes(path, where)
    try:
        with np.load(path, allow_pickle=False) as data:
            missing = [k for k in ARRAYS if k not in data.files]
            if missing:
                raise ExportError(f"{where}: not a geometry export (missing {', '.join(missing)})")
            arrays = {k: np.asarray(data[k]) for k in ARRAYS}
    except FileNotFoundError:
        raise ExportError(f"{where}: no such file") from None
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as exc:
        raise ExportError(f"{where}: not a readable npz file ({exc or type(exc).__name__})"
                          ) from None
    _check(arrays, where)
    rest = arrays["rest_points"]
    hi = rest.max(axis=0) if len(rest) else np.zeros(2)
    return AnimationGeometry(
        rest_points=rest.astype(np.float64),
        stroke_offsets=arrays["stroke_offsets"].astype(np.int64),
        frames=arrays["frames"].astype(np.float64),
        fps=float(arrays["fps"]),
        width=float(hi[0]),
        height=float(hi[1]),
        mesh_vertices=arrays["mesh_vertices"].astype(np.float64),
        mesh_triangles=arrays["mesh_triangles"].astype(np.int64),
        mesh_frames=arrays["mesh_frames"].astype(np.float64),
        handle_vertices=arrays["handle_vertices"].astype(np.int64),
        handle_targets=arrays["handle_targets"].astype(np.float64),
    )
