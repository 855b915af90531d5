"""Reading ``points.json``, the user's clicks (input of ``livesketch track``).

Format (DESIGN.md)::

    {"points": [{"id": 0, "frame": 0, "x": 120.5, "y": 88.0, "name": "left wing"},
                {"id": 0, "frame": 40, "x": 180.0, "y": 95.5}]}

Several entries with one ``id`` are that point's keyframes. Errors name the entry
(``points[3]``) and say what is wrong, as :class:`~livesketch.core.errors.PointsError`.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

from livesketch.core.errors import PointsError
from livesketch.core.json_input import MB, read_json_file

#: A points file is the user's clicks: a few KB. These bounds keep a wrong file from
#: filling the memory or running tracking for hours (docs/formats.md).
MAX_FILE_BYTES = 16 * MB
MAX_ENTRIES = 20_000
MAX_CONTROL_POINTS = 200
#: Ids are stored as 32-bit integers by the app and the project file.
MAX_ID = 2**31 - 1


@dataclass
class PointSpec:
    """One control point: its id, optional name and keyframes ``{frame: (x, y)}``."""

    id: int
    name: str | None = None
    keyframes: dict[int, tuple[float, float]] = field(default_factory=dict)


def _integer(value, where: str, what: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise PointsError(f"{where}.{what}: expected an integer, got {value!r}")
    if isinstance(value, float) and not value.is_integer():
        raise PointsError(f"{where}.{what}: expected an integer, got {value!r}")
    return int(value)


def _number(value, where: str, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise PointsError(f"{where}.{what}: expected a finite number, got {value!r}")
    return float(value)


def parse_points(doc: object, source: str = "points file") -> list[PointSpec]:
    """Validate a parsed points document and group its entries by id.

    Parameters
    ----------
    doc : object
        The JSON value.
    source : str
        How to name the file in messages.

    Returns
    -------
    points : list of PointSpec
        Sorted by id.

    Raises
    ------
    PointsError
        Wrong structure or types, no points, or one id given twice on one frame.
    """
    if not isinstance(doc, dict) or "points" not in doc:
        raise PointsError(f'{source}: expected an object with a "points" list')
    entries = doc["points"]
    if not isinstance(entries, list):
        raise PointsError(f'{source}: "points" must be a list')
    if not entries:
        raise PointsError(f"{source}: there are no points; click at least one point to track")
    if len(entries) > MAX_ENTRIES:
        raise PointsError(f"{source}: {len(entries)} entries; at most {MAX_ENTRIES} are read")
    specs: dict[int, PointSpec] = {}
    seen: dict[tuple[int, int], int] = {}
    for n, entry in enumerate(entries):
        where = f"{source}: points[{n}]"
        if not isinstance(entry, dict):
            raise PointsError(f"{where}: expected an object with id, frame, x and y")
        for key in ("id", "frame", "x", "y"):
            if key not in entry:
                raise PointsError(f'{where}: "{key}" is missing')
        pid = _integer(entry["id"], where, "id")
        if not 0 <= pid <= MAX_ID:
            raise PointsError(f"{where}.id: ids are whole numbers from 0 to {MAX_ID}, "
                              f"got {pid}")
        frame = _integer(entry["frame"], where, "frame")
        if frame < 0:
            raise PointsError(f"{where}.frame: frames count from 0, got {frame}")
        x = _number(entry["x"], where, "x")
        y = _number(entry["y"], where, "y")
        name = entry.get("name")
        if name is not None and not isinstance(name, str):
            raise PointsError(f"{where}.name: expected text, got {name!r}")
        if (pid, frame) in seen:
            raise PointsError(
                f"{where}: point {pid} is given twice on frame {frame} (also "
                f"points[{seen[pid, frame]}]); keep one position per point and frame")
        seen[pid, frame] = n
        if pid not in specs and len(specs) == MAX_CONTROL_POINTS:
            raise PointsError(
                f"{where}: more than {MAX_CONTROL_POINTS} control points; a drawing moves "
                "well with a few dozen (tracking takes time for each)")
        spec = specs.setdefault(pid, PointSpec(pid))
        if name is not None and spec.name is None:
            spec.name = name
        spec.keyframes[frame] = (x, y)
    return [specs[k] for k in sorted(specs)]


def read_points(path: str | os.PathLike[str]) -> list[PointSpec]:
    """Read and validate ``points.json``; see :func:`parse_points`."""
    p = Path(path)
    doc = read_json_file(p, PointsError, f"points file {p}", MAX_FILE_BYTES,
                         empty=f"points file {p} is empty; click at least one point to track")
    return parse_points(doc, f"points file {p}")


def check_fits_video(points: list[PointSpec], n_frames: int, width: int, height: int) -> None:
    """Check every keyframe lies on a frame of the video and inside the picture.

    Raises
    ------
    PointsError
        Naming the point and frame.
    """
    for spec in points:
        for frame, (x, y) in sorted(spec.keyframes.items()):
            if frame >= n_frames:
                raise PointsError(
                    f"point {spec.id}: frame {frame} is beyond the last frame of the video "
                    f"(it has {n_frames} frames, 0 to {n_frames - 1})")
            if not (0 <= x <= width - 1 and 0 <= y <= height - 1):
                raise PointsError(
                    f"point {spec.id}: ({x:g}, {y:g}) on frame {frame} is outside the "
                    f"{width}x{height} frame (x from 0 to {width - 1}, y from 0 to {height - 1})")
