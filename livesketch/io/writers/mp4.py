"""H.264 MP4 through the ffmpeg of imageio-ffmpeg: yuv420p and even sides, so every
player opens it.

ffmpeg runs as our own child process (not imageio-ffmpeg's ``write_frames``, which does
not look at ffmpeg's exit status): a full disk while the trailer is written is only seen
there, and a file without its trailer ("moov atom not found") opens nowhere. The result
is then decoded and its frames counted before it replaces anything.
"""

from __future__ import annotations

import errno
import subprocess
import tempfile
from pathlib import Path

from livesketch.core.animation import AnimationGeometry
from livesketch.core.atomic import atomic_path
from livesketch.io.writers import common
from livesketch.io.writers.common import Cancel, Progress, check_cancel, report
from livesketch.io.writers.options import (
    ExportOptions,
    check_format_options,
    check_frame_count,
    plan_frames,
)
from livesketch.io.writers.raster import iter_rgba_frames, raster_size

CRF = 18  # visually lossless for line art; x264's default (23) smears thin strokes


class EncoderFailed(OSError):
    """ffmpeg stopped or wrote an incomplete file; the message is ffmpeg's last words."""


def encoder_command(size: tuple[int, int], fps: float, out: Path) -> list[str]:
    """The ffmpeg command that reads raw RGB frames on stdin and writes ``out``
    (its last element, so tests can point it elsewhere)."""
    import imageio_ffmpeg

    w, h = size
    return [
        imageio_ffmpeg.get_ffmpeg_exe(), "-y", "-nostdin", "-loglevel", "error",
        "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", f"{w}x{h}", "-r", repr(float(fps)),
        "-i", "-", "-an", "-c:v", "libx264", "-pix_fmt", "yuv420p", "-crf", str(CRF),
        "-preset", "veryfast", "-movflags", "+faststart",
        # the temporary name ends in .part, so the container is named explicitly
        "-f", "mp4", str(out),
    ]


def _last_words(log) -> str:
    log.seek(0)
    lines = [ln.strip() for ln in log.read().decode("utf-8", "replace").splitlines()]
    return next((ln for ln in reversed(lines) if ln), "no message")


def _fail(message: str, log) -> EncoderFailed:
    words = _last_words(log)
    if "No space left" in words:  # so that the user reads "the disk is full"
        return EncoderFailed(errno.ENOSPC, f"{message}: {words}")
    return EncoderFailed(f"{message}: {words}")


def decoded_frames(path: Path) -> int | None:
    """How many frames ffmpeg decodes from ``path``; None when it cannot read it."""
    import imageio_ffmpeg

    try:
        return imageio_ffmpeg.count_frames_and_secs(str(path))[0]
    except (RuntimeError, OSError, ValueError):
        return None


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

    Raises
    ------
    ExportError
        When ffmpeg fails (a full disk included) or the file it wrote does not decode to
        every frame; the old file at ``path`` is then untouched.
    """
    check_format_options(str(path), options)
    plan = plan_frames(geometry, options)
    repeats = max(1, int(options.loop))
    n_out = len(plan.indices) * repeats
    check_frame_count(n_out)  # the loop count repeats the frames in the file
    total = n_out + 1
    w, h, _ = raster_size(geometry, options, even=True)

    dest = Path(path)
    with (common.output_errors(dest), atomic_path(dest) as tmp,
          tempfile.TemporaryFile() as log):
        # its own session: a Ctrl-C at the terminal is ours to take between frames (and
        # then to stop the encoder), not the encoder's to die of mid-file
        proc = subprocess.Popen(encoder_command((w, h), plan.playback_fps, tmp),
                                stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, stderr=log,
                                start_new_session=True)
        try:
            done = 0
            for _ in range(repeats):
                for rgba in iter_rgba_frames(geometry, plan, options, even=True,
                                             cancel=cancel):
                    proc.stdin.write(rgba[..., :3].tobytes())
                    done += 1
                    report(progress, done, total)
            check_cancel(cancel)
            proc.stdin.close()
            status = proc.wait()
        except BrokenPipeError:
            proc.kill()
            proc.wait()
            raise _fail("the video encoder stopped", log) from None
        except BaseException:
            proc.kill()
            proc.wait()
            raise
        if status != 0:
            raise _fail(f"the video encoder failed (exit status {status})", log)
        got = decoded_frames(tmp)
        if got != n_out:
            raise EncoderFailed(
                f"the video written is incomplete ({got if got is not None else 'no'} of "
                f"{n_out} frames decode)")
    report(progress, total, total)
    return dest
