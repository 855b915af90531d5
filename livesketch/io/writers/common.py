"""What every writer shares: input checks, progress, cancel, and turning OS errors into words."""

from __future__ import annotations

import contextlib
import errno
import os
import threading
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import BinaryIO

import numpy as np

from livesketch.core.animation import AnimationGeometry
from livesketch.core.atomic import atomic_path
from livesketch.core.errors import Cancelled, ExportError, describe_os_error

Progress = Callable[[float, float], None] | None
Cancel = Callable[[], bool] | threading.Event | None


def check_geometry(geometry: AnimationGeometry) -> None:
    """Refuse animations a writer cannot turn into a meaningful file.

    Raises
    ------
    ExportError
        No frames, no strokes, mismatched arrays, non-finite coordinates or canvas size.
    """
    offsets = np.asarray(geometry.stroke_offsets)
    frames = np.asarray(geometry.frames)
    if geometry.n_frames == 0 or frames.ndim != 3:
        raise ExportError("the animation has no frames: there is nothing to export")
    n_points = int(offsets[-1]) if len(offsets) else 0
    if geometry.n_strokes <= 0 or n_points == 0:
        raise ExportError("the drawing is empty: it has no strokes to export")
    if np.any(np.diff(offsets) < 1) or offsets[0] != 0:
        raise ExportError("the drawing has a stroke with no points (stroke_offsets must increase)")
    if frames.shape[1:] != (n_points, 2):
        raise ExportError(
            f"the frames hold {frames.shape[1]} points each but the strokes have {n_points}"
        )
    if len(geometry.colors) != geometry.n_strokes or len(geometry.widths) != geometry.n_strokes:
        raise ExportError("the drawing needs one colour and one width per stroke")
    bad = ~np.isfinite(frames).all(axis=(1, 2))
    if bad.any():
        raise ExportError(f"frame {int(np.argmax(bad))} has coordinates that are not numbers")
    w, h = float(geometry.width), float(geometry.height)
    if not (np.isfinite([w, h]).all() and w > 0 and h > 0):
        raise ExportError(f"the canvas size {w} x {h} is not a positive size")


def check_cancel(cancel: Cancel) -> None:
    """Raise :class:`Cancelled` if the user asked to stop (a callable or a threading.Event)."""
    if cancel is None:
        return
    stop = cancel.is_set() if isinstance(cancel, threading.Event) else cancel()
    if stop:
        raise Cancelled("export cancelled; nothing was written")


def report(progress: Progress, done: int, total: int) -> None:
    if progress is not None:
        progress(done, total)


def open_output(path: Path) -> BinaryIO:
    """Open a writer's (temporary) output file; tests swap this to simulate a full disk."""
    return open(path, "wb")


@contextlib.contextmanager
def output_file(path: Path) -> Iterator[BinaryIO]:
    """A binary file that is flushed and synced before it is closed, so a rename is durable."""
    fh = open_output(path)
    try:
        yield fh
        fh.flush()
        written = fh.tell()
        try:
            os.fsync(fh.fileno())
        except OSError as exc:
            # a full disk or an I/O error can first show here; a file system that cannot
            # sync at all (EINVAL) has still been given every byte
            if exc.errno not in (errno.EINVAL, errno.ENOTSUP):
                raise
        except (AttributeError, ValueError):  # not a real file (tests' stand-ins)
            pass
        fh.close()  # a close that fails (a network disk's deferred write) is a failure
        check_complete(path, written)
    finally:
        with contextlib.suppress(OSError):
            fh.close()


def check_complete(path: Path, expected_bytes: int | None) -> None:
    """Raise OSError unless ``path`` holds at least one byte (and ``expected_bytes``)."""
    size = os.stat(path).st_size
    if size == 0 or (expected_bytes is not None and size != expected_bytes):
        raise OSError(errno.EIO, f"{path} was not written completely ({size} bytes)")


@contextlib.contextmanager
def output_errors(path: str | os.PathLike[str]) -> Iterator[None]:
    """Turn OS errors while writing ``path`` into an :class:`ExportError` that says why."""
    try:
        yield
    except OSError as exc:
        folder = Path(path).parent
        if folder.exists() and not folder.is_dir():
            why = f"{folder} is a file, not a folder"
        elif not folder.is_dir():
            why = f"the folder {folder} does not exist"
        else:
            why = describe_os_error(exc)
        raise ExportError(f"cannot write {path}: {why}; nothing was written") from exc


def write_output(
    path: str | os.PathLike[str],
    write: Callable[[BinaryIO], None],
    *,
    total: int,
    progress: Progress = None,
    cancel: Cancel = None,
) -> Path:
    """Write one output file atomically, then report the export complete.

    The single-file writers (SVG, Lottie, GIF) build their content first and hand it
    over here: a last cancel check, the temporary name renamed only on success, OS
    errors turned into words, and the final progress step ``total`` of ``total``.

    Parameters
    ----------
    path : path-like
        Destination.
    write : callable(file)
        Writes the content to the open binary (temporary) file.
    total : int
        Progress steps of the whole export; the last one is reported here.
    progress, cancel : optional

    Returns
    -------
    Path
        ``path``.
    """
    dest = Path(path)
    with output_errors(dest), atomic_path(dest) as tmp:
        check_cancel(cancel)
        with output_file(tmp) as fh:
            write(fh)
    report(progress, total, total)
    return dest
