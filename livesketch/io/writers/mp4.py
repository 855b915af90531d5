"""H.264 MP4 through imageio-ffmpeg: yuv420p and even sides, so every player opens it."""

from __future__ import annotations

from pathlib import Path

from livesketch.core.animation import AnimationGeometry
from livesketch.core.atomic import atomic_path
from livesketch.io.writers import common
from livesketch.io.writers.common import Cancel, Progress, check_cancel, report
from livesketch.io.writers.options import ExportOptions, check_format_options, plan_frames
from livesketch.io.writers.raster import iter_rgba_frames, raster_size

CRF = 18  # visually lossless for line art; x264's default (23) smears thin strokes


def write_mp4(
    geometry: AnimationGeometry,
    path: str | Path,
    options: ExportOptions,
    progress: Progress = None,
    cancel: Cancel = None,
) -> Path:
    """Write an H.264 MP4 (yuv420p, even width and height, fast start for the web).

    Parameters
    ----------
    geometry : AnimationGeometry
    path : path-like
        Destination ``.mp4``.
    options : ExportOptions
        Size (odd sides are padded by one pixel of background), fps / speed (the video
        frame rate), background (must be opaque: MP4 has no alpha), loop (``n >= 2``
        writes the frames n times; 0 and 1 write them once, players loop on their own).
    progress, cancel : optional

    Returns
    -------
    Path
    """
    import imageio_ffmpeg

    check_format_options(str(path), options)
    plan = plan_frames(geometry, options)
    repeats = max(1, int(options.loop))
    total = len(plan.indices) * repeats + 1
    w, h, _ = raster_size(geometry, options, even=True)

    dest = Path(path)
    with common.output_errors(dest), atomic_path(dest) as tmp:
        writer = imageio_ffmpeg.write_frames(
            str(tmp), (w, h), fps=plan.playback_fps, codec="libx264", pix_fmt_in="rgb24",
            pix_fmt_out="yuv420p", quality=None, macro_block_size=1,
            ffmpeg_log_level="error",
            # The temporary name ends in .part, so the container is named explicitly.
            output_params=["-crf", str(CRF), "-preset", "veryfast", "-movflags", "+faststart",
                           "-f", "mp4"],
        )
        try:
            writer.send(None)  # start ffmpeg
            done = 0
            for _ in range(repeats):
                for rgba in iter_rgba_frames(geometry, plan, options, even=True,
                                             cancel=cancel):
                    writer.send(rgba[..., :3].tobytes())
                    done += 1
                    report(progress, done, total)
            check_cancel(cancel)
            writer.close()  # waits for ffmpeg to finish the file
        except (BrokenPipeError, RuntimeError) as exc:
            writer.close()  # a no-op once the generator is closed
            raise OSError(f"the video encoder stopped: {exc}") from exc
        except BaseException:
            writer.close()
            raise
    report(progress, total, total)
    return dest
