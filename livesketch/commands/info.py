"""``livesketch info PATH``: a summary of a video, a sketch, a project or a points file."""

from __future__ import annotations

import json
from pathlib import Path

from livesketch.core.errors import LiveSketchError

NAME = "info"
HELP = "summarise a video, sketch, project, points or motion file"
DESCRIPTION = (
    "Print a short summary of PATH: for a video its frames (counted by decoding), fps and "
    "size; for a sketch (.svg, .ndjson) its size, strokes and points; for a project "
    "(.livesketch) its video, sketch, control points and tracks; for points.json / "
    "motion.json the points they hold."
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
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise LiveSketchError(f"{path} is not a readable JSON file ({exc})") from None
    if not isinstance(data, dict) or not isinstance(data.get("points"), list):
        raise LiveSketchError(f"{path} holds no 'points' list: not a points or motion file")
    entries = data["points"]
    ids = sorted({e.get("id") for e in entries if isinstance(e, dict)}, key=str)
    kind = "motion" if data.get("format") == "livesketch.motion" else "points"
    lines = [f"{kind} file: {path}", f"  control points: {len(ids)}  entries: {len(entries)}"]
    if kind == "motion" and isinstance(data.get("video"), dict):
        v = data["video"]
        lines.append(f"  video: {v.get('path')}  frames: {v.get('frames')}  fps: {v.get('fps')}")
    return lines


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
    return describe_video(path)


def run(args) -> int:
    print("\n".join(describe(args.path)))
    return 0
