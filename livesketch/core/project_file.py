"""Save and load ``*.livesketch`` project files (DESIGN.md "File formats").

One JSON document with ``"format": "livesketch.project"`` and an integer ``"version"``.
The video is referenced by a path relative to the project file, never embedded. Loading
validates every field and names the bad one (``sketch.strokes[3].points: expected a
list of [x, y]``); saving writes a temporary file and renames it over the old one.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from livesketch.core import export_limits as lim
from livesketch.core.atomic import atomic_write_text
from livesketch.core.errors import ProjectError, describe_os_error
from livesketch.core.json_input import read_json_file
from livesketch.core.model import (
    STROKE_ROLES,
    Binding,
    ControlPoint,
    ExportSettings,
    Joint,
    Keyframe,
    Layer,
    Motion,
    MotionAdjust,
    Pin,
    Project,
    Sketch,
    Stroke,
    Track,
    VideoRef,
)

FORMAT = "livesketch.project"
#: Version 2 (issue 16): a stroke may continue another (``continues``: the pieces of a
#: stroke a brush painted in part). Version 1 files are read as they are: none of their
#: strokes continues another, which is what they meant.
VERSION = 2
#: Project files larger than this are refused before parsing (a real one is a few MB).
MAX_BYTES = 256 * 2**20


# --------------------------------------------------------------------- writing


def _stroke_dict(st: Stroke, ids: set[int]) -> dict:
    out = {"id": st.id, "points": _round(st.points), "color": st.color, "width": st.width,
           "role": st.role, "rigidity": st.rigidity, "layer_id": st.layer_id,
           "closed": st.closed}
    if st.continues is not None and st.continues in ids and st.continues != st.id:
        out["continues"] = st.continues  # (a link to a stroke that is gone is no link)
    return out


def _round(values: np.ndarray, digits: int = 4) -> list:
    return np.round(np.asarray(values, dtype=np.float64), digits).tolist()


def _relative_video_path(video_path: str, project_path: Path) -> str:
    path = Path(video_path)
    if not path.is_absolute():
        return path.as_posix()
    try:
        return Path(os.path.relpath(path, project_path.parent.resolve())).as_posix()
    except ValueError:  # another drive on Windows: keep it absolute
        return path.as_posix()


def project_to_dict(project: Project, project_path: Path | None = None) -> dict[str, Any]:
    """The JSON-ready form of ``project``; video paths relative to ``project_path``'s folder."""

    def video_path(path: str) -> str:
        return path if project_path is None else _relative_video_path(path, Path(project_path))

    motions = []
    for m in project.motions:
        points = []
        for p in m.points:
            entry: dict[str, Any] = {
                "id": p.id, "name": p.name, "color": p.color,
                "keyframes": {str(k.frame): [k.x, k.y] for k in
                              sorted(p.keyframes.values(), key=lambda k: k.frame)},
            }
            if p.track is not None:
                entry["track"] = _round(p.track.positions)
                entry["visible"] = p.track.visible.tolist()
                entry["cost"] = float(p.track.cost)
                if p.track_is_stale():
                    entry["stale"] = True  # not made for these keyframes (a drag pending)
            points.append(entry)
        v = m.video
        entry = {
            "id": m.id,
            "video": {"path": video_path(v.path), "fps": v.fps, "width": v.width,
                      "height": v.height, "frames": v.frames},
            "points": points,
        }
        if m.outline is not None:
            entry["outline"] = _round(m.outline)
        motions.append(entry)
    s = project.sketch
    return {
        "format": FORMAT,
        "version": VERSION,
        "motions": motions,
        "sketch": {
            "width": s.width, "height": s.height, "source": s.source,
            "layers": [{"id": la.id, "name": la.name, "color": la.color, "z": la.z,
                        "motion_id": la.motion_id} for la in s.layers],
            "strokes": [_stroke_dict(st, {x.id for x in s.strokes}) for st in s.strokes],
        },
        "bindings": [{"motion_id": b.motion_id, "point_id": b.point_id, "x": b.x, "y": b.y,
                      "user_set": b.user_set} for b in project.bindings],
        "pins": [{"id": p.id, "x": p.x, "y": p.y} for p in project.pins],
        "joints": [{"id": j.id, "layer_a": j.layer_a, "layer_b": j.layer_b, "x": j.x, "y": j.y,
                    "auto": j.auto} for j in project.joints],
        "auto_joints": project.auto_joints,
        "adjust": {str(mid): {"scale": a.scale, "rotation": a.rotation, "offset": list(a.offset),
                              "start": a.start, "end": a.end, "speed": a.speed, "loop": a.loop,
                              "loop_blend": a.loop_blend, "smoothing": a.smoothing}
                   for mid, a in sorted(project.adjust.items())},
        "reference_frame": project.reference_frame,
        "export": vars(project.export).copy(),
    }


def save_project(project: Project, path: str | os.PathLike[str]) -> None:
    """Write ``project`` to ``path`` atomically (a crash never leaves half a file).

    Raises
    ------
    ProjectError
        When the file cannot be written (the old file, if any, is untouched).
    """
    path = Path(path)
    text = json.dumps(project_to_dict(project, path), indent=1, allow_nan=False)
    try:
        atomic_write_text(path, text)
    except OSError as exc:
        raise ProjectError(f"could not save the project to {path}: {describe_os_error(exc)}"
                           ) from exc


# --------------------------------------------------------------------- reading


class _Reader:
    """Typed access to a JSON value that names the field in every error."""

    def __init__(self, value: Any, where: str) -> None:
        self.value = value
        self.where = where

    def fail(self, why: str) -> ProjectError:
        return ProjectError(f"{self.where}: {why}")

    def __getitem__(self, key: str) -> _Reader:
        if not isinstance(self.value, dict):
            raise self.fail("expected an object")
        if key not in self.value:
            raise ProjectError(f"{self._join(key)}: missing")
        return _Reader(self.value[key], self._join(key))

    def get(self, key: str, default: Any) -> _Reader:
        if not isinstance(self.value, dict):
            raise self.fail("expected an object")
        return _Reader(self.value.get(key, default), self._join(key))

    def _join(self, key: str) -> str:
        return key if not self.where else f"{self.where}.{key}"

    def items(self) -> list[_Reader]:
        if not isinstance(self.value, list):
            raise self.fail("expected a list")
        return [_Reader(v, f"{self.where}[{i}]") for i, v in enumerate(self.value)]

    def mapping(self) -> dict[str, _Reader]:
        if not isinstance(self.value, dict):
            raise self.fail("expected an object")
        return {k: _Reader(v, f"{self.where}.{k}") for k, v in self.value.items()}

    def int(self, minimum: int | None = None, maximum: int | None = None) -> int:
        v = self.value
        if isinstance(v, bool) or not isinstance(v, int):
            raise self.fail(f"expected a whole number, got {json.dumps(v)[:40]}")
        if minimum is not None and v < minimum:
            raise self.fail(f"must be at least {minimum}, got {v}")
        if maximum is not None and v > maximum:
            raise self.fail(f"must be at most {maximum}, got {v}")
        return v

    def float(self, minimum: float | None = None, positive: bool = False,
              maximum: float | None = None) -> float:
        v = self.value
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
            raise self.fail(f"expected a finite number, got {json.dumps(v)[:40]}")
        if positive and v <= 0:
            raise self.fail(f"must be positive, got {v}")
        if minimum is not None and v < minimum:
            raise self.fail(f"must be at least {minimum}, got {v}")
        if maximum is not None and v > maximum:
            raise self.fail(f"must be at most {maximum:g}, got {v:g}")
        return float(v)

    def export_fps(self) -> float:
        """0 (the animation's own rate) or a rate an export can write."""
        v = self.float(minimum=0.0, maximum=lim.MAX_FPS)
        if 0 < v < lim.MIN_FPS:
            raise self.fail(f"must be 0 (the video's rate) or at least {lim.MIN_FPS:g}, "
                            f"got {v:g}")
        return v

    def str(self) -> str:
        if not isinstance(self.value, str):
            raise self.fail(f"expected text, got {json.dumps(self.value)[:40]}")
        return self.value

    def bool(self) -> bool:
        if not isinstance(self.value, bool):
            raise self.fail(f"expected true or false, got {json.dumps(self.value)[:40]}")
        return self.value

    def xy(self) -> tuple[float, float]:
        v = self.value
        if not (isinstance(v, list) and len(v) == 2):
            raise self.fail("expected [x, y]")
        x, y = _Reader(v[0], self.where).float(), _Reader(v[1], self.where).float()
        return x, y

    def points(self, min_count: int = 0) -> np.ndarray:
        v = self.value
        try:
            arr = np.asarray(v, dtype=np.float64)
        except (TypeError, ValueError):
            arr = None
        bad_shape = arr is None or (arr.size > 0 and (arr.ndim != 2 or arr.shape[1] != 2))
        if not isinstance(v, list) or bad_shape:
            raise self.fail("expected a list of [x, y]")
        arr = arr.reshape(-1, 2)
        if not np.isfinite(arr).all():
            raise self.fail("every coordinate must be a finite number")
        if len(arr) < min_count:
            raise self.fail(f"expected at least {min_count} points")
        return arr


def _color(r: _Reader) -> str:
    """A ``#rrggbb`` / ``#rrggbbaa`` colour; "" (absent) lets the model pick its palette's."""
    c = r.str()
    if c == "":
        return c
    if not (c.startswith("#") and len(c) in (7, 9)):
        raise r.fail(f"expected a colour like #rrggbb, got {c!r}")
    try:
        int(c[1:], 16)
    except ValueError:
        raise r.fail(f"expected a colour like #rrggbb, got {c!r}") from None
    return c


def _read_point(r: _Reader, n_frames: int) -> ControlPoint:
    pid = r["id"].int(minimum=0)
    keyframes: dict[int, Keyframe] = {}
    for key, kr in r["keyframes"].mapping().items():
        try:
            frame = int(key)
        except ValueError:
            raise kr.fail("keyframes are keyed by frame number") from None
        if frame < 0 or (n_frames and frame >= n_frames):
            raise kr.fail(f"frame {frame} is outside the video's {n_frames} frames")
        x, y = kr.xy()
        keyframes[frame] = Keyframe(frame, x, y)
    if not keyframes:
        raise r["keyframes"].fail("a control point needs at least one keyframe")
    track = None
    if isinstance(r.value, dict) and "track" in r.value:
        positions = r["track"].points()
        visible_r = r["visible"]
        visible = visible_r.value
        if not (isinstance(visible, list) and all(isinstance(v, bool) for v in visible)):
            raise visible_r.fail("expected a list of true/false")
        if len(visible) != len(positions):
            raise visible_r.fail(f"expected {len(positions)} entries, one per track position")
        if n_frames and len(positions) != n_frames:
            raise r["track"].fail(f"expected {n_frames} positions, one per video frame")
        track = Track(positions, np.array(visible, dtype=bool), r.get("cost", 0.0).float())
    point = ControlPoint(pid, name=r.get("name", "").str(), color=_color(r.get("color", "")),
                         keyframes=keyframes, track=track)
    if track is not None:
        # Made for the point's keyframes saved with it, unless it was saved stale (a
        # drag's patch whose re-solve had not come): then for none.
        track.solved_for = {} if r.get("stale", False).bool() else point.keyframe_xy()
    return point


def _unique(ids: list[int], r: _Reader, what: str) -> None:
    seen: set[int] = set()
    for i, x in enumerate(ids):
        if x in seen:
            raise ProjectError(f"{r.where}[{i}].id: {what} id {x} is used twice")
        seen.add(x)


def _continues(st: _Reader, version: int) -> int | None:
    """A stroke's ``continues`` (version 2 on; version 1 strokes continue nothing)."""
    if version < 2 or not isinstance(st.value, dict) or st.value.get("continues") is None:
        return None
    return st["continues"].int(0)


def project_from_dict(data: Any, project_path: Path | None = None) -> Project:
    """Validate ``data`` and build a Project; raises ProjectError naming the bad field."""
    root = _Reader(data, "")
    if not isinstance(data, dict):
        raise ProjectError("not a Live Sketch project: the file does not hold a JSON object")
    if data.get("format") != FORMAT:
        raise ProjectError(f"not a Live Sketch project: 'format' should be {FORMAT!r}")
    version = root["version"].int(minimum=1)
    if version > VERSION:
        raise ProjectError(
            f"this project was saved by a newer Live Sketch (file version {version}; this "
            f"program reads up to version {VERSION}). Update Live Sketch to open it."
        )
    base = Path(project_path).parent if project_path is not None else None

    motions = []
    for mr in root.get("motions", []).items():
        vr = mr["video"]
        path = vr["path"].str()
        if base is not None and not Path(path).is_absolute():
            path = os.path.normpath(base / path)
        video = VideoRef(path, vr.get("fps", 0.0).float(minimum=0), vr.get("width", 0).int(0),
                         vr.get("height", 0).int(0), vr.get("frames", 0).int(0))
        points_r = mr.get("points", [])
        points = [_read_point(pr, video.frames) for pr in points_r.items()]
        _unique([p.id for p in points], points_r, "control point")
        outline = None
        if isinstance(mr.value, dict) and mr.value.get("outline") is not None:
            outline = mr["outline"].points(min_count=3)
        motions.append(Motion(mr["id"].int(minimum=0), video, points, outline))
    _unique([m.id for m in motions], root.get("motions", []), "motion")

    sr = root["sketch"]
    layers_r = sr.get("layers", [{"id": 0}])
    layers = [Layer(lr["id"].int(0), name=lr.get("name", "").str(),
                    color=_color(lr.get("color", "")), z=lr.get("z", 0).int(),
                    motion_id=lr.get("motion_id", 0).int(0)) for lr in layers_r.items()]
    if not layers:
        raise layers_r.fail("a drawing needs at least one layer")
    _unique([la.id for la in layers], layers_r, "layer")
    layer_ids = {la.id for la in layers}
    strokes = []
    strokes_r = sr.get("strokes", [])
    for st in strokes_r.items():
        role = st.get("role", "normal").str()
        if role not in STROKE_ROLES:
            raise st["role"].fail(f"expected one of {', '.join(STROKE_ROLES)}, got {role!r}")
        layer_id = st.get("layer_id", layers[0].id).int()
        if layer_id not in layer_ids:
            raise st["layer_id"].fail(f"there is no layer {layer_id}")
        strokes.append(Stroke(
            st["id"].int(0), st["points"].points(min_count=1), _color(st.get("color", "#000000")),
            st.get("width", 2.0).float(positive=True), role,
            st.get("rigidity", 1.0).float(minimum=1.0), layer_id, st.get("closed", False).bool(),
            continues=_continues(st, version),
        ))
    _unique([s.id for s in strokes], strokes_r, "stroke")
    stroke_ids = {s.id for s in strokes}
    for st, stroke in zip(strokes_r.items(), strokes, strict=True):
        if stroke.continues is not None and (stroke.continues not in stroke_ids
                                             or stroke.continues == stroke.id):
            raise st["continues"].fail(f"there is no other stroke {stroke.continues}")
    sketch = Sketch(sr.get("width", 512.0).float(positive=True),
                    sr.get("height", 512.0).float(positive=True), strokes, layers,
                    sr.get("source", "").str())

    motion_ids = {m.id for m in motions}
    bindings = []
    for br in root.get("bindings", []).items():
        mid = br["motion_id"].int(0)
        if mid not in motion_ids:
            raise br["motion_id"].fail(f"there is no motion {mid}")
        pid = br["point_id"].int(0)
        if pid not in {p.id for p in next(m for m in motions if m.id == mid).points}:
            raise br["point_id"].fail(f"motion {mid} has no control point {pid}")
        bindings.append(Binding(mid, pid, br["x"].float(), br["y"].float(),
                                br.get("user_set", False).bool()))
    pins = [Pin(pr["id"].int(0), pr["x"].float(), pr["y"].float())
            for pr in root.get("pins", []).items()]
    joints = []
    for jr in root.get("joints", []).items():
        a, b = jr["layer_a"].int(), jr["layer_b"].int()
        for key, lid in (("layer_a", a), ("layer_b", b)):
            if lid not in layer_ids:
                raise jr[key].fail(f"there is no layer {lid}")
        joints.append(Joint(jr["id"].int(0), a, b, jr["x"].float(), jr["y"].float(),
                            jr.get("auto", True).bool()))
    adjust = {}
    for key, ar in root.get("adjust", {}).mapping().items():
        try:
            mid = int(key)
        except ValueError:
            raise ar.fail("adjustments are keyed by motion id") from None
        end = ar.get("end", -1).int()
        start = ar.get("start", 0).int(0)
        if end != -1 and end < start:
            raise ar["end"].fail(f"the frame range {start}..{end} is empty")
        adjust[mid] = MotionAdjust(
            ar.get("scale", 1.0).float(positive=True), ar.get("rotation", 0.0).float(),
            ar.get("offset", [0.0, 0.0]).xy(), start, end,
            ar.get("speed", 1.0).float(positive=True),
            ar.get("loop", False).bool(), ar.get("loop_blend", 8).int(0),
            min(1.0, ar.get("smoothing", 0.0).float(minimum=0.0)),
        )
    er = root.get("export", {})
    # in the ranges an export can write (core/export_limits.py), so that a project is
    # never one that `livesketch export` or the headless render fails on
    export = ExportSettings(
        er.get("path", "").str(),
        er.get("scale", 1.0).float(minimum=lim.MIN_SCALE, maximum=lim.MAX_SCALE),
        er.get("width", 0).int(0, lim.MAX_OUTPUT_PX), er.get("fps", 0.0).export_fps(),
        er.get("background", "#ffffff").str(), er.get("loop_count", 0).int(0, lim.MAX_LOOP),
        er.get("svg_precision", 0.1).float(minimum=lim.MIN_PRECISION,
                                           maximum=lim.MAX_PRECISION),
    )
    return Project(motions, sketch, bindings, pins, joints, root.get("auto_joints", True).bool(),
                   adjust, root.get("reference_frame", 0).int(0), export)


def load_project(path: str | os.PathLike[str]) -> Project:
    """Read and validate a project file.

    Raises
    ------
    ProjectError
        Missing or unreadable file, invalid JSON, a newer version, or any invalid field
        (the message names the field and says why).
    """
    path = Path(path)
    if path.is_dir():
        raise ProjectError(f"{path} is a folder, not a project file")
    if not path.exists():
        raise ProjectError(f"there is no project file at {path}")
    try:
        size = path.stat().st_size
    except OSError as exc:
        raise ProjectError(f"could not read {path}: {exc.strerror or exc}") from exc
    if size > MAX_BYTES:
        raise ProjectError(f"{path} is {size / 2**20:.0f} MB, too large to be a project file")
    data = read_json_file(path, ProjectError, f"{path} is not a valid project file",
                          MAX_BYTES)
    return project_from_dict(data, path)
