"""``livesketch track``: track clicked control points through a video (paper Eq. 1-2)."""

from __future__ import annotations

import argparse
from pathlib import Path

NAME = "track"
HELP = "track control points (points.json) through a video and write motion.json"
ORDER = 20
DESCRIPTION = """\
Track the control points of POINTS.json through VIDEO and write their tracks to
MOTION.json. POINTS.json holds the clicks; several entries of one id are that point's
keyframes (hard constraints), on any frames:

  {"points": [{"id": 0, "frame": 0, "x": 120.5, "y": 88.0, "name": "left wing"},
              {"id": 0, "frame": 40, "x": 180.0, "y": 95.5}]}

MOTION.json has one [x, y] per frame for each point, "visible" false where the point
is occluded (positions there are interpolated) and the track's energy as "cost".
Nothing is written if tracking fails or is interrupted, and an existing MOTION.json is
replaced only with --overwrite (or when you say yes at the terminal).
"""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from livesketch.commands.overwrite import add_overwrite_argument
    from livesketch.tracking.params import TrackerParams

    d = TrackerParams()
    parser.add_argument("video", metavar="VIDEO", help="the video (file, GIF or image folder)")
    parser.add_argument("--points", required=True, metavar="POINTS.json",
                        help="the clicked points and keyframes")
    parser.add_argument("--out", required=True, metavar="MOTION.json", help="output file")
    parser.add_argument("--max-candidates", type=int, default=d.max_candidates, metavar="N",
                        help=f"appearance candidates per frame and point (default "
                             f"{d.max_candidates})")
    parser.add_argument("--skip", type=int, default=d.skip, metavar="M",
                        help=f"longest occlusion one edge can jump, in frames (default {d.skip})")
    parser.add_argument("--lambda-d", type=float, default=d.lambda_d, metavar="W",
                        help=f"weight of the velocity term (default {d.lambda_d})")
    parser.add_argument("--lambda-u", type=float, default=d.lambda_u, metavar="W",
                        help=f"weight of the appearance-change term (default {d.lambda_u})")
    parser.add_argument("--lambda-o", type=float, default=d.lambda_o, metavar="W",
                        help=f"cost of one occlusion skip (default {d.lambda_o})")
    add_overwrite_argument(parser)
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.add_argument("--search-radius", type=float, default=None, metavar="PX",
                        help="search for a point only this far from where it is predicted "
                             "(default: the whole frame)")


#: What a note on a point not found asks of the user here (there is nothing to drag).
KEYFRAME = ('give it a keyframe there (an entry with its id and "frame": {frame0} in '
            "the points file)")
#: After KEYFRAME where the tracks came from a motion file (``animate --motion``): it
#: holds the old keyframes, and animate refuses one that differs from the points file.
RETRACK = ", then track again (livesketch track, or animate without --motion {motion})"


def points_file_label(point) -> str:
    """A point as the command-line notes name it: its number as the app shows it, and
    the id the points file gives it ("4 (id 3)")."""
    return f"{point.id + 1} (id {point.id})"


def run(args: argparse.Namespace) -> int:
    from livesketch.commands.outputs import check_writable, keep_result
    from livesketch.commands.overwrite import check_outputs
    from livesketch.commands.progress import ProgressBar
    from livesketch.core.errors import PointsError, TrackingError, describe_os_error
    from livesketch.io.motion_file import MotionFile, MotionTrack, write_motion
    from livesketch.io.points_file import check_fits_video, read_points
    from livesketch.io.video import open_video
    from livesketch.pipeline import print_notes
    from livesketch.tracking.frame_cache import to_gray
    from livesketch.tracking.lost import lost_note
    from livesketch.tracking.params import TrackerParams
    from livesketch.tracking.session import TrackerSession
    from livesketch.tracking.trackability import smooth_hint, smooth_keyframes

    try:
        params = TrackerParams(max_candidates=args.max_candidates, skip=args.skip,
                               lambda_d=args.lambda_d, lambda_u=args.lambda_u,
                               lambda_o=args.lambda_o, search_radius=args.search_radius)
    except ValueError as exc:
        raise TrackingError(str(exc)) from None
    out = Path(args.out)
    check_writable(out, PointsError)  # not after minutes of tracking
    # Before the tracking, which can take minutes: never onto the clicks or the video,
    # and an existing motion file only with consent.
    check_outputs([out], [args.video, args.points], overwrite=args.overwrite)
    points = read_points(args.points)
    with open_video(args.video) as video:
        check_fits_video(points, len(video), video.width, video.height)
        session = TrackerSession(video, params)
        for spec in points:
            session.add_point(spec.id, spec.keyframes, spec.name)
        results = session.solve(progress=None if args.quiet else ProgressBar("tracking"))
        smooth = smooth_keyframes(lambda k: to_gray(video.frame(k)),
                                  {spec.id: spec.keyframes for spec in points},
                                  params.lk_window)
        tracks = [MotionTrack(spec.id, results[spec.id].positions, results[spec.id].visible,
                              results[spec.id].cost, spec.keyframes, spec.name)
                  for spec in points]
        info = {"path": str(args.video), "fps": video.fps, "width": video.width,
                "height": video.height, "frames": len(video)}
    motion = MotionFile(video=info, points=tracks)
    try:
        write_motion(out, motion)
    except OSError as exc:
        kept = keep_result(lambda p: write_motion(p, motion), out.name)
        where = (f"the tracks were kept in {kept}: copy that file where you want it"
                 if kept else "the tracks could not be kept anywhere either")
        raise PointsError(f"cannot write {out}: {describe_os_error(exc)}; {where}") from None
    if smooth:
        # Numbered from 1 as the app and `animate` number them, with the id the user wrote.
        hint = smooth_hint([f"{pid + 1} (id {pid})" for pid in smooth]).rstrip(".")
        print_notes([f"{args.points}: {hint}"])
    # Where points were not found for a while, the longest stretch first: where to look.
    lost = [note for note in (lost_note(points_file_label(t), t.visible,
                                        advice=KEYFRAME) for t in tracks)
            if note is not None]
    print_notes([f"{out}: {text}" for text, _, _ in sorted(lost, key=lambda n: -n[2])])
    return 0
