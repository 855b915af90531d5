"""Build a new Project from the files a user starts with: a video, a sketch, points.

Shared by ``livesketch animate --project``, the headless main job and the app's
"New project" and "--example", so every entry point makes the same project.
"""

from __future__ import annotations

import os
from pathlib import Path

from livesketch.core.errors import LiveSketchError
from livesketch.core.model import ControlPoint, Keyframe, Motion, Project, Sketch, VideoRef


def video_ref_of(path: str | os.PathLike[str], video) -> VideoRef:
    """A VideoRef for an opened video source (absolute path; saving makes it relative)."""
    return VideoRef(str(Path(path).resolve()), float(video.fps), int(video.width),
                    int(video.height), int(video.n_frames))


def control_points_from_specs(specs) -> list[ControlPoint]:
    """Model control points from :class:`livesketch.io.points_file.PointSpec` entries."""
    return [
        ControlPoint(s.id, name=s.name or "",
                     keyframes={f: Keyframe(f, x, y) for f, (x, y) in sorted(s.keyframes.items())})
        for s in specs
    ]


def project_from_files(
    video_path: str | os.PathLike[str],
    sketch_path: str | os.PathLike[str] | None = None,
    points_path: str | os.PathLike[str] | None = None,
) -> Project:
    """A new project over ``video_path`` with an optional sketch and points file.

    The video is opened once to learn its frames (counted by decoding), fps and size;
    the points are checked against it.

    Raises
    ------
    VideoError, SketchError, PointsError
        With plain-words messages, from the loaders.
    """
    from livesketch.io.points_file import check_fits_video, read_points
    from livesketch.io.sketch_file import load_sketch
    from livesketch.io.video import open_video

    with open_video(video_path) as video:
        ref = video_ref_of(video_path, video)
    sketch = load_sketch(sketch_path) if sketch_path is not None else Sketch()
    points: list[ControlPoint] = []
    if points_path is not None:
        specs = read_points(points_path)
        check_fits_video(specs, ref.frames, ref.width, ref.height)
        points = control_points_from_specs(specs)
    return Project(motions=[Motion(0, ref, points)], sketch=sketch)


def example_project() -> Project:
    """The bundled example (the fish clip, its sketch, its points on frame 0), unsaved."""
    from livesketch.examples import example_paths

    paths = example_paths()
    try:
        project = project_from_files(paths["video"], paths["sketch"], paths["points"])
    except LiveSketchError as exc:
        raise LiveSketchError(f"the bundled example could not be loaded: {exc}") from exc
    project.export.width = 640  # the sketch is small (270 units); show it at a useful size
    return project
