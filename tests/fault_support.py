"""Real small disks for the fault tests: a tmpfs of a few hundred KB, mounted where the
test runs as root (CI does), so a full disk or a read-only folder is the kernel's own."""

from __future__ import annotations

import contextlib
import os
import shutil
import subprocess
import uuid
from collections.abc import Iterator
from pathlib import Path

import pytest


def _mount(point: Path, size_kb: int, options: str = "") -> bool:
    if os.name != "posix" or os.geteuid() != 0 or shutil.which("mount") is None:
        return False
    opts = f"size={size_kb}k" + (f",{options}" if options else "")
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", opts, "tmpfs", str(point)],
                          capture_output=True)
    return done.returncode == 0


@contextlib.contextmanager
def small_disk(base: Path, size_kb: int = 300) -> Iterator[Path]:
    """A fresh tmpfs of ``size_kb`` KB at a new folder under ``base``; skip if impossible."""
    point = base / f"disk-{uuid.uuid4().hex[:8]}"
    point.mkdir()
    if not _mount(point, size_kb):
        pytest.skip("a small tmpfs cannot be mounted here (needs root and mount)")
    try:
        yield point
    finally:
        subprocess.run(["umount", "-l", str(point)], capture_output=True)


def fill_disk(disk: Path, leave_bytes: int = 4096) -> None:
    """Fill ``disk`` until about ``leave_bytes`` are free."""
    free = shutil.disk_usage(disk).free
    if free > leave_bytes:
        with open(disk / "filler", "wb") as fh:
            fh.write(b"\0" * (free - leave_bytes))


def remount_read_only(disk: Path) -> None:
    subprocess.run(["mount", "-o", "remount,ro", str(disk)], check=True, capture_output=True)


def mp4_frame_count(path: Path) -> int | None:
    """Frames ffmpeg decodes from ``path``; None when it is not a readable video."""
    import imageio_ffmpeg

    try:
        return imageio_ffmpeg.count_frames_and_secs(str(path))[0]
    except RuntimeError:
        return None
