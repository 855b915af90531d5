"""``livesketch info PATH``: a summary of a video, a sketch, a project or a points file."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from livesketch.core.errors import LiveSketchError

if TYPE_CHECKING:  # numpy is imported where it is used: `livesketch --help` stays quick
    import numpy as np

NAME = "info"
HELP = "summarise a video, sketch, project, points, motion, targets or geometry file"
DESCRIPTION = (
    "Print a short summary of PATH: for a video its frames (counted by decoding), fps and "
    "size; for a sketch (.svg, .ndjson) its size, strokes and points; for a project "
    "(.livesketch) its video, sketch, control points and tracks; for points.json / "
    "motion.json / targets.json the points they hold; for tracks (a project, motion.json) "
    "the points not found for five frames or more in a row, with the longest such "
    "stretch; for an animation's geometry (.npz) "
    "its frames, drawing and strokes."
)
ORDER = 10

SKETCH_ENDINGS = (".svg", ".ndjson")
PROJECT_ENDING = ".livesketch"


def add_arguments(parser) -> None:
    parser.add_argument("path", help="the file (or folder of numbered images) to describe")


def describe_video(path: Path) -> list[str]:
    from livesketch.io.video import open_video

    with open_video(path) as video:
        seconds = video.n_frames / video.fps if video.fps else 0.0
        return [
            f"video: {path}",
            f"  frames: {video.n_frames} (counted by decoding)",
            f"  fps: {video.fps:g}  duration: {seconds:.2f} s",
            f"  size: {video.width} x {video.height}",
        ]


def describe_sketch(path: Path) -> list[str]:
    from livesketch.io.sketch_file import load_sketch

    sketch = load_sketch(path)
    n_points = sum(len(s.points) for s in sketch.strokes)
    return [
        f"sketch: {path}",
        f"  size: {sketch.width:g} x {sketch.height:g}",
        f"  strokes: {len(sketch.strokes)}  points: {n_points}",
        f"  layers: {len(sketch.layers)}",
    ]


def not_found_lines(tracks: list[tuple[int, np.ndarray]], indent: str) -> list[str]:
    """Which of the tracked points were not found for a while
    (:data:`~livesketch.tracking.lost.LOST_FRAMES` frames or more in a row: where the
    lost-point notes would send a user), each with its longest such stretch.

    Parameters
    ----------
    tracks : list of (point id, visible)
        ``visible`` of shape (T,), bool.
    indent : str
        Put before each line (the lines nest under the file's or the video's).

    Returns
    -------
    lines : list of str
        A count of such points, then one line per point; nothing without tracks.
    """
    from livesketch.tracking.lost import LOST_FRAMES, longest_stretch

    if not tracks:
        return []
    lines = []
    for pid, visible in tracks:
        lost = longest_stretch(visible)
        if lost is None:
            continue
        more = (f", {lost.hidden} frames in all" if lost.hidden > lost.stop - lost.start
                else "")
        lines.append(f"{indent}  point {pid + 1} (id {pid}): frames {lost.start + 1} to "
                     f"{lost.stop}{more}")
    head = (f"{indent}not found for {LOST_FRAMES} frames or more in a row: {len(lines)} of "
            f"{len(tracks)} tracked points" + (" (the longest stretch, frames from 1)"
                                               if lines else ""))
    return [head, *lines]


def describe_project(path: Path) -> list[str]:
    from livesketch.core.project_file import load_project

    project = load_project(path)
    lines = [f"project: {path}"]
    for motion in project.motions:
        v = motion.video
        tracked = sum(p.track is not None for p in motion.points)
        exists = "" if Path(v.path).exists() else "  (missing: the video has moved?)"
        lines += [
            f"  video {motion.id}: {v.path}{exists}",
            f"    frames: {v.frames}  fps: {v.fps:g}  size: {v.width} x {v.height}",
            f"    control points: {len(motion.points)}  tracked: {tracked}",
        ]
        lines += not_found_lines([(p.id, p.track.visible) for p in motion.points
                                  if p.track is not None], "    ")
    s = project.sketch
    roles = sum(st.role == "decoration" for st in s.strokes)
    rigid = sum(st.rigidity > 1 for st in s.strokes)
    lines += [
        f"  sketch: {s.width:g} x {s.height:g}, {len(s.strokes)} strokes "
        f"({roles} decoration, {rigid} rigid), {len(s.layers)} layers",
        f"  mapped points: {len(project.bindings)}  pins: {len(project.pins)}  "
        f"joints: {len(project.joints)}",
    ]
    return lines


def describe_json(path: Path) -> list[str]:
    from livesketch.core.json_input import read_json_file
    from livesketch.io.motion_file import MAX_FILE_BYTES

    data = read_json_file(path, LiveSketchError, f"{path}", MAX_FILE_BYTES)
    if not isinstance(data, dict) or not isinstance(data.get("points"), list):
        raise LiveSketchError(f"{path} holds no 'points' list: not a points or motion file")
    entries = data["points"]
    ids = sorted({e.get("id") for e in entries if isinstance(e, dict)}, key=str)
    if data.get("format") == "livesketch.motion":
        kind = "motion"
    elif entries and all(isinstance(e, dict) and "rest" in e and "track" in e
                         for e in entries):
        kind = "targets"  # the input of `livesketch deform`: rest position + track each
    else:
        kind = "points"
    lines = [f"{kind} file: {path}", f"  control points: {len(ids)}  entries: {len(entries)}"]
    if kind == "motion" and isinstance(data.get("video"), dict):
        v = data["video"]
        lines.append(f"  video: {v.get('path')}  frames: {v.get('frames')}  fps: {v.get('fps')}")
    if kind == "motion":
        from livesketch.io.motion_file import parse_motion

        try:
            motion = parse_motion(data, f"motion file {path}")
        except LiveSketchError as exc:  # described as far as it goes, then why no more
            lines.append(f"  tracks: cannot be read: {exc}")
        else:
            lines += not_found_lines([(t.id, t.visible) for t in motion.points], "  ")
    if kind == "targets":
        lengths = {len(e["track"]) for e in entries if isinstance(e["track"], list)}
        frames = ", ".join(str(n) for n in sorted(lengths)) or "?"
        lines.append(f"  frames: {frames}  fps: {data.get('fps')}")
    return lines


def describe_geometry(path: Path) -> list[str]:
    import numpy as np

    from livesketch.io.geometry_npz import load_npz

    geo = load_npz(path)
    seconds = geo.n_frames / geo.fps if geo.fps else 0.0
    # The file holds no canvas size (docs/formats.md): say the drawing's own extent.
    pts = geo.rest_points
    lo, hi = (pts.min(axis=0), pts.max(axis=0)) if len(pts) else (np.zeros(2), np.zeros(2))
    return [
        f"animation geometry: {path}",
        f"  frames: {geo.n_frames}  fps: {geo.fps:g}  duration: {seconds:.2f} s",
        f"  drawing at rest: {hi[0] - lo[0]:.4g} x {hi[1] - lo[1]:.4g}, from "
        f"({lo[0]:.4g}, {lo[1]:.4g})",
        f"  strokes: {geo.n_strokes}  points: {len(geo.rest_points)}  "
        f"mesh vertices: {len(geo.mesh_vertices)}  control points: {len(geo.handle_vertices)}",
    ]


def describe(path: str | Path) -> list[str]:
    """Summary lines for ``path``; raises LiveSketchError subclasses on bad input."""
    path = Path(path)
    if not path.exists():
        raise LiveSketchError(f"there is no file or folder at {path}")
    ending = path.suffix.lower()
    if ending == PROJECT_ENDING:
        return describe_project(path)
    if ending in SKETCH_ENDINGS:
        return describe_sketch(path)
    if ending == ".json":
        return describe_json(path)
    if ending == ".npz":
        return describe_geometry(path)
    return describe_video(path)


def run(args) -> int:
    print("\n".join(describe(args.path)))
    return 0
