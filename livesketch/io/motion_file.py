"""Writing and reading ``motion.json``, the tracks (output of ``livesketch track``).

Format (DESIGN.md)::

    {"format": "livesketch.motion", "version": 1,
     "video": {"path": "bird.mp4", "fps": 24.0, "width": 854, "height": 480, "frames": 50},
     "points": [{"id": 0, "name": "left wing", "keyframes": {"0": [120.5, 88.0]},
                 "track": [[120.5, 88.0], ...], "visible": [true, ...], "cost": 12.7}]}

Writing is atomic (a temporary file renamed into place), so an interrupted run never
leaves a file that looks complete.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from livesketch.core.atomic import atomic_write_text
from livesketch.core.errors import PointsError
from livesketch.core.json_input import MB, read_json_file
from livesketch.io.points_file import MAX_CONTROL_POINTS, MAX_ID

FORMAT = "livesketch.motion"
VERSION = 1
#: About 25 bytes a tracked position: 200 points over 40,000 frames (docs/formats.md).
MAX_FILE_BYTES = 256 * MB


@dataclass
class MotionTrack:
    """One point's result: positions (T, 2), visible (T,), keyframes ``{frame: (x, y)}``."""

    id: int
    positions: np.ndarray
    visible: np.ndarray
    cost: float
    keyframes: dict[int, tuple[float, float]] = field(default_factory=dict)
    name: str | None = None


@dataclass
class MotionFile:
    """The whole document: the video description and the tracks."""

    video: dict
    points: list[MotionTrack]


def motion_document(motion: MotionFile) -> dict:
    """The JSON-ready dict of a :class:`MotionFile` (checks every track has T frames)."""
    n_frames = int(motion.video["frames"])
    points = []
    for tr in motion.points:
        pos = np.asarray(tr.positions, dtype=np.float64).reshape(-1, 2)
        vis = np.asarray(tr.visible, dtype=bool).reshape(-1)
        if len(pos) != n_frames or len(vis) != n_frames:
            raise ValueError(f"point {tr.id}: the track has {len(pos)} frames, the video "
                             f"{n_frames}")
        entry = {"id": int(tr.id)}
        if tr.name is not None:
            entry["name"] = tr.name
        entry["keyframes"] = {str(f): [float(x), float(y)]
                              for f, (x, y) in sorted(tr.keyframes.items())}
        entry["track"] = [[round(float(x), 4), round(float(y), 4)] for x, y in pos]
        entry["visible"] = [bool(v) for v in vis]
        entry["cost"] = float(tr.cost)
        points.append(entry)
    video = {"path": str(motion.video.get("path", "")), "fps": float(motion.video["fps"]),
             "width": int(motion.video["width"]), "height": int(motion.video["height"]),
             "frames": n_frames}
    return {"format": FORMAT, "version": VERSION, "video": video, "points": points}


def write_motion(path: str | os.PathLike[str], motion: MotionFile) -> None:
    """Write ``motion.json`` atomically."""
    text = json.dumps(motion_document(motion), indent=None, separators=(",", ":"))
    atomic_write_text(path, text + "\n")


def _fail(source: str, where: str, why: str) -> PointsError:
    return PointsError(f"{source}: {where}: {why}")


def parse_motion(doc: object, source: str = "motion file") -> MotionFile:
    """Validate a parsed motion document.

    Raises
    ------
    PointsError
        Naming the entry that is wrong.
    """
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise PointsError(f'{source}: not a motion file (expected "format": "{FORMAT}")')
    version = doc.get("version")
    if not isinstance(version, int) or isinstance(version, bool):
        raise PointsError(f"{source}: the version must be an integer")
    if version > VERSION:
        raise PointsError(f"{source}: version {version} is newer than this program reads "
                          f"({VERSION}); update Live Sketch")
    video = doc.get("video")
    if not isinstance(video, dict):
        raise _fail(source, "video", "expected an object")
    for key in ("fps", "width", "height", "frames"):
        val = video.get(key)
        if isinstance(val, bool) or not isinstance(val, int | float) or not math.isfinite(val) \
                or val <= 0:
            raise _fail(source, f"video.{key}", f"expected a positive number, got {val!r}")
    n_frames = int(video["frames"])
    entries = doc.get("points")
    if not isinstance(entries, list):
        raise _fail(source, "points", "expected a list")
    if len(entries) > MAX_CONTROL_POINTS:
        raise _fail(source, "points", f"{len(entries)} tracks; at most {MAX_CONTROL_POINTS}")
    tracks = []
    for n, e in enumerate(entries):
        where = f"points[{n}]"
        if not isinstance(e, dict):
            raise _fail(source, where, "expected an object")
        pid = e.get("id")
        if not isinstance(pid, int) or isinstance(pid, bool) or not 0 <= pid <= MAX_ID:
            raise _fail(source, f"{where}.id", f"expected a whole number from 0 to {MAX_ID}")
        try:
            pos = np.asarray(e.get("track"), dtype=np.float64)
        except (TypeError, ValueError):
            raise _fail(source, f"{where}.track", "expected a list of [x, y]") from None
        if pos.shape != (n_frames, 2) or not np.all(np.isfinite(pos)):
            raise _fail(source, f"{where}.track",
                        f"expected {n_frames} finite [x, y] pairs (one per frame)")
        vis = e.get("visible")
        if not isinstance(vis, list) or len(vis) != n_frames or \
                not all(isinstance(v, bool) for v in vis):
            raise _fail(source, f"{where}.visible", f"expected {n_frames} true/false values")
        cost = e.get("cost", 0.0)
        if isinstance(cost, bool) or not isinstance(cost, int | float):
            raise _fail(source, f"{where}.cost", "expected a number")
        kfs = {}
        raw_kf = e.get("keyframes", {})
        if not isinstance(raw_kf, dict):
            raise _fail(source, f"{where}.keyframes", "expected an object {frame: [x, y]}")
        for f, xy in raw_kf.items():
            try:
                frame = int(f)
                x, y = (float(v) for v in xy)
            except (TypeError, ValueError):
                raise _fail(source, f"{where}.keyframes[{f!r}]", "expected [x, y]") from None
            if not (0 <= frame < n_frames and math.isfinite(x) and math.isfinite(y)):
                raise _fail(source, f"{where}.keyframes[{f!r}]",
                            f"expected a frame from 0 to {n_frames - 1} and a finite [x, y]")
            kfs[frame] = (x, y)
        name = e.get("name")
        if name is not None and not isinstance(name, str):
            raise _fail(source, f"{where}.name", "expected text")
        tracks.append(MotionTrack(pid, pos, np.asarray(vis, bool), float(cost), kfs, name))
    return MotionFile(video=dict(video), points=tracks)


def read_motion(path: str | os.PathLike[str]) -> MotionFile:
    """Read and validate ``motion.json``."""
    p = Path(path)
    doc = read_json_file(p, PointsError, f"motion file {p}", MAX_FILE_BYTES)
    return parse_motion(doc, f"motion file {p}")
