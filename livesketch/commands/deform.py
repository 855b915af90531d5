"""``livesketch deform``: drive a drawing with control-point tracks and write the animation."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

from livesketch.commands.export_options import (
    add_export_arguments,
    check_export_options,
    options_from_args,
)
from livesketch.commands.overwrite import add_overwrite_argument, check_outputs
from livesketch.core.errors import ExportError, PointsError, SketchError

NAME = "deform"
HELP = "deform an SVG drawing with handle tracks (targets.json) and write the animation"
ORDER = 30
DESCRIPTION = """\
Deform SKETCH.svg so its control points follow TARGETS.json, keeping the strokes' shape
(stroke-preserving ARAP), and write the result. TARGETS.json, in sketch coordinates:

  {"fps": 24, "points": [{"id": 0, "rest": [x, y], "track": [[x, y], ...]}, ...]}

Every track has one [x, y] per frame, all of one length. ROLES.json (optional) sets
stroke roles by stroke index (0-based, in the SVG's drawing order), plus pins and joints:

  {"strokes": [{"index": 3, "role": "decoration"},
               {"index": 5, "rigidity": 10},
               {"index": 7, "layer": 1}],
   "pins": [[x, y], ...],
   "joints": "auto"}

"role" is "normal" or "decoration" (stays still), "rigidity" a number >= 1, "layer" an
integer layer id (one mesh per layer; higher ids are drawn later). "joints" is "auto"
(one at the centre of each overlap of two layers, the default), "none", or a list of
[x, y]. OUT ending in .npz gets the raw geometry arrays; other endings (.svg, .gif,
.mp4, .json Lottie, PNG frames) go to the export writers, on a canvas enlarged to hold
the drawing wherever it moves. An existing OUT is replaced only with --overwrite or when
you answer yes (on a terminal); an input never is.
"""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("sketch", metavar="SKETCH.svg", help="the drawing")
    parser.add_argument("--targets", required=True, metavar="TARGETS.json",
                        help="control point rest positions and tracks in sketch coordinates")
    parser.add_argument("--out", required=True, metavar="OUT", help="output file")
    parser.add_argument("--roles", metavar="ROLES.json",
                        help="stroke roles, rigidity and layers by stroke index; pins; joints")
    parser.add_argument("--vertex-budget", type=int, default=2000, metavar="N",
                        help="most mesh vertices over all layers (default 2000)")
    parser.add_argument("--plain", action="store_true",
                        help="plain ARAP on the mesh, without stroke preservation")
    add_export_arguments(parser)
    add_overwrite_argument(parser)


#: A targets file holds one [x, y] per frame for each handle (docs/formats.md).
MAX_TARGETS_BYTES = 256 * 2**20
MAX_HANDLES = 1000
MAX_ROLES_BYTES = 64 * 2**20


def _read_json(path: str, what: str, max_bytes: int = MAX_TARGETS_BYTES) -> object:
    from livesketch.core.json_input import read_json_file

    return read_json_file(path, PointsError, f"{what} {path}", max_bytes)


def _xy(value, where: str) -> list[float]:
    if (not isinstance(value, list | tuple) or len(value) != 2
            or not all(isinstance(v, int | float) and not isinstance(v, bool) for v in value)
            or not all(math.isfinite(v) for v in value)):
        raise PointsError(f"{where}: expected [x, y] of two finite numbers, got {value!r}")
    return [float(value[0]), float(value[1])]


def load_targets(path: str) -> tuple[float, list[int], np.ndarray, np.ndarray]:
    """Read TARGETS.json: ``(fps, ids, rest (H, 2), tracks (T, H, 2))``.

    Raises
    ------
    PointsError
        Malformed file, naming the point and field (NaN, wrong track length, ...).
    """
    doc = _read_json(path, "targets file")
    if not isinstance(doc, dict):
        raise PointsError(f"{path}: expected an object with 'fps' and 'points'")
    fps = doc.get("fps", 24)
    if not isinstance(fps, int | float) or isinstance(fps, bool) or not (fps > 0) \
            or not math.isfinite(fps):
        raise PointsError(f"{path}: fps must be a positive number, got {fps!r}")
    points = doc.get("points")
    if not isinstance(points, list) or not points:
        raise PointsError(f"{path}: 'points' must be a non-empty list of control points")
    if len(points) > MAX_HANDLES:
        raise PointsError(f"{path}: {len(points)} control points; at most {MAX_HANDLES}")
    ids, rest, tracks = [], [], []
    for k, p in enumerate(points):
        if not isinstance(p, dict):
            raise PointsError(f"{path}: points[{k}] must be an object")
        pid = p.get("id", k)
        if not isinstance(pid, int) or isinstance(pid, bool) or not 0 <= pid < 2**31:
            raise PointsError(f"{path}: points[{k}].id must be a whole number from 0 to "
                              f"{2**31 - 1}, got {pid!r}")
        if pid in ids:
            raise PointsError(f"{path}: point id {pid} appears twice")
        where = f"{path}: point {pid}"
        rest.append(_xy(p.get("rest"), f"{where} rest"))
        track = p.get("track")
        if not isinstance(track, list) or not track:
            raise PointsError(f"{where}: 'track' must be a non-empty list of [x, y]")
        tracks.append([_xy(v, f"{where} track[{t}]") for t, v in enumerate(track)])
        ids.append(pid)
    lengths = {len(t) for t in tracks}
    if len(lengths) > 1:
        first = len(tracks[0])
        bad = next(i for i, t in zip(ids, tracks, strict=True) if len(t) != first)
        raise PointsError(
            f"{path}: point {bad} has a track of {len(tracks[ids.index(bad)])} frames but "
            f"point {ids[0]} has {first}; every track needs one [x, y] per frame"
        )
    return float(fps), ids, np.array(rest), np.transpose(np.array(tracks), (1, 0, 2))


def load_roles(path: str | None, n_strokes: int) -> dict:
    """Read ROLES.json into per-stroke overrides, pins (P, 2) and the joints setting."""
    out = {"role": {}, "rigidity": {}, "layer": {}, "pins": np.zeros((0, 2)), "joints": "auto"}
    if path is None:
        return out
    doc = _read_json(path, "roles file", MAX_ROLES_BYTES)
    if not isinstance(doc, dict):
        raise PointsError(f"{path}: expected an object with 'strokes'")
    for k, entry in enumerate(doc.get("strokes", [])):
        where = f"{path}: strokes[{k}]"
        if not isinstance(entry, dict) or not isinstance(entry.get("index"), int):
            raise PointsError(f"{where}: expected an object with an integer 'index'")
        i = entry["index"]
        if not 0 <= i < n_strokes:
            raise PointsError(f"{where}: stroke index {i} is out of range (0..{n_strokes - 1})")
        if "role" in entry:
            if entry["role"] not in ("normal", "decoration"):
                raise PointsError(f"{where}: role must be 'normal' or 'decoration'")
            out["role"][i] = entry["role"]
        if "rigidity" in entry:
            r = entry["rigidity"]
            if not isinstance(r, int | float) or isinstance(r, bool) or not (r >= 1) \
                    or not math.isfinite(r):
                raise PointsError(f"{where}: rigidity must be a number >= 1, got {r!r}")
            out["rigidity"][i] = float(r)
        if "layer" in entry:
            if not isinstance(entry["layer"], int) or isinstance(entry["layer"], bool):
                raise PointsError(f"{where}: layer must be an integer")
            out["layer"][i] = entry["layer"]
    pins = doc.get("pins", [])
    if not isinstance(pins, list):
        raise PointsError(f"{path}: 'pins' must be a list of [x, y]")
    pin_xy = [_xy(p, f"{path}: pins[{k}]") for k, p in enumerate(pins)]
    out["pins"] = np.array(pin_xy, dtype=np.float64).reshape(-1, 2)
    joints = doc.get("joints", "auto")
    if joints == "auto":
        out["joints"] = "auto"
    elif joints == "none":
        out["joints"] = None
    elif isinstance(joints, list):
        out["joints"] = np.array([_xy(p, f"{path}: joints[{k}]")
                                  for k, p in enumerate(joints)]).reshape(-1, 2)
    else:
        raise PointsError(f"{path}: 'joints' must be \"auto\", \"none\" or a list of [x, y]")
    return out


def _check_output(out: str, options) -> None:
    """Refuse an unknown ending, a bad option or a missing folder before any work is done."""
    folder = Path(out).parent
    if str(folder) and not folder.is_dir():
        raise ExportError(f"cannot write {out}: the folder {folder} does not exist")
    if out.lower().endswith(".npz"):
        return
    check_export_options(out, options)


def run(args: argparse.Namespace) -> int:
    from livesketch.commands.progress import ProgressBar
    from livesketch.deform.animate import deform_animation

    options = options_from_args(args)
    _check_output(args.out, options)
    check_outputs([args.out], [args.sketch, args.targets, args.roles],
                  overwrite=args.overwrite)
    fps, ids, rest, tracks = load_targets(args.targets)
    from livesketch.io.svg_import import load_svg

    sketch = load_svg(args.sketch)
    if not args.out.lower().endswith(".npz"):
        check_export_options(args.out, options, n_frames=len(tracks),
                             canvas=(getattr(sketch, "width", 0) or 0,
                                     getattr(sketch, "height", 0) or 0))
    strokes = list(sketch.strokes)
    if not strokes:
        raise SketchError(f"{args.sketch}: the drawing has no strokes")
    roles = load_roles(args.roles, len(strokes))
    role = [roles["role"].get(i, getattr(s, "role", "normal")) for i, s in enumerate(strokes)]
    rigidity = [roles["rigidity"].get(i, float(getattr(s, "rigidity", 1.0)))
                for i, s in enumerate(strokes)]
    layers = [roles["layer"].get(i, int(getattr(s, "layer_id", 0))) for i, s in enumerate(strokes)]
    # a layer the drawing does not list is drawn at z = its id (deform_animation's default)
    layer_z = {int(layer.id): int(layer.z) for layer in getattr(sketch, "layers", [])}
    geometry = deform_animation(
        [np.asarray(s.points, dtype=np.float64) for s in strokes], rest, tracks,
        roles=role, rigidity=rigidity, layers=layers, layer_z=layer_z,
        widths=[float(s.width) for s in strokes], colors=[s.color for s in strokes],
        closed=[bool(getattr(s, "closed", False)) for s in strokes],
        pins=roles["pins"], joints=roles["joints"], handle_names=[str(i) for i in ids],
        fps=fps, width=getattr(sketch, "width", None), height=getattr(sketch, "height", None),
        vertex_budget=args.vertex_budget, preserve_strokes=not args.plain,
        progress=ProgressBar("deforming"),
    )
    if args.out.lower().endswith(".npz"):
        from livesketch.io.geometry_npz import save_npz

        try:
            save_npz(geometry, args.out)
        except OSError as exc:
            raise ExportError(f"cannot write {args.out}: {exc.strerror or exc}") from None
    else:
        from livesketch.core.animation import fit_canvas
        from livesketch.io.writers import write_animation
        from livesketch.pipeline import canvas_note, print_notes

        # As 'animate' does: a drawing that moves off its canvas is not cut off.
        drawn = geometry
        geometry, _offset = fit_canvas(drawn)
        if geometry is not drawn:  # grown on any side (the offset is zero for right/bottom)
            print_notes([canvas_note(drawn, geometry)])
        from livesketch.commands.interrupt import interrupt_between_frames

        with interrupt_between_frames() as stop:
            write_animation(geometry, args.out, options=options,
                            progress=ProgressBar("writing"), cancel=stop, replace_frames=True)
    return 0
