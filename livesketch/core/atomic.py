"""Atomic file writing: a crash or a cancel never leaves half a file under the real name.

Temporary files are hidden beside their destination (``.NAME.xxxxxxxx<ending>.part``).
A kill leaves one behind (up to the size of the output); the next write of the same
output removes those no running writer holds. A writer holds its temporary file by an
``flock`` on it for as long as it writes, and the kernel drops that lock however the
process ends.
"""

from __future__ import annotations

import contextlib
import os
import re
import shutil
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path

try:
    import fcntl
except ImportError:  # Windows: no flock; stale files there are told by their age
    fcntl = None

#: Without locks (Windows), a temporary file untouched this long is a kill's leftover.
STALE_AFTER_S = 24 * 3600


def _read_umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


_UMASK = _read_umask()  # read once at import: os.umask is process-wide, not thread-safe


def _temp_pattern(name: str) -> re.Pattern[str]:
    # mkstemp's random part is 8 characters of [a-z0-9_]
    return re.compile(rf"^\.{re.escape(name)}\.[a-z0-9_]{{8}}.*\.part(\.[^.]*)?$")


def _try_lock(fd: int) -> bool:
    if fcntl is None:
        return True
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        return False
    return True


def _is_stale(path: Path) -> bool:
    """Whether no running writer holds ``path`` (a temporary file or staging folder)."""
    if fcntl is None:
        try:
            return path.stat().st_mtime < time.time() - STALE_AFTER_S
        except OSError:
            return False
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return False
    try:
        return _try_lock(fd)
    finally:
        os.close(fd)  # and with it the lock just taken


def remove_stale_parts(dest: str | os.PathLike[str]) -> list[Path]:
    """Remove the temporary files (and PNG staging folders) of ``dest`` that a killed
    writer left beside it; those of a writer still running are kept.

    Returns
    -------
    list of Path
        What was removed.
    """
    dest = Path(dest)
    folder = dest.parent if str(dest.parent) else Path(".")
    pattern = _temp_pattern(dest.name)
    removed = []
    try:
        entries = list(folder.iterdir())
    except OSError:
        return removed
    for entry in entries:
        if not pattern.match(entry.name) or not _is_stale(entry):
            continue
        try:
            if entry.is_dir() and not entry.is_symlink():
                shutil.rmtree(entry)
            else:
                entry.unlink()
        except OSError:
            continue
        removed.append(entry)
    return removed


@contextlib.contextmanager
def temp_beside(dest: Path, suffix: str) -> Iterator[Path]:
    """A new hidden file beside ``dest`` named to be found by :func:`remove_stale_parts`,
    held (locked) while in use and removed on leaving unless it was renamed by then."""
    fd, tmp_name = tempfile.mkstemp(prefix=f".{dest.name}.", suffix=suffix, dir=dest.parent)
    tmp = Path(tmp_name)
    try:
        _try_lock(fd)
        # mkstemp makes the file private (0600); the result is an ordinary file of the
        # user's (and os.replace keeps the temporary file's mode).
        os.chmod(tmp, 0o666 & ~_UMASK)
        yield tmp
    finally:
        os.close(fd)
        with contextlib.suppress(OSError):
            tmp.unlink()


@contextlib.contextmanager
def temp_folder_beside(dest: Path) -> Iterator[Path]:
    """A hidden staging folder beside ``dest`` (PNG frames), held while in use and
    removed with what it holds on leaving."""
    tmp = Path(tempfile.mkdtemp(prefix=f".{dest.name}.", suffix=".part", dir=dest.parent))
    fd = os.open(tmp, os.O_RDONLY)
    try:
        _try_lock(fd)
        yield tmp
    finally:
        os.close(fd)
        shutil.rmtree(tmp, ignore_errors=True)


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str], suffix: str | None = None) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; rename it over ``path`` only on success.

    The temporary file lives in the same folder so the final ``os.replace`` is atomic on
    every platform. On any exception (including :class:`~livesketch.core.errors.Cancelled`
    and ``KeyboardInterrupt``) the temporary file is removed and ``path`` is untouched.
    Temporary files of ``path`` that a killed run left behind are removed first.

    Parameters
    ----------
    path : path-like
        The final destination.
    suffix : str, optional
        Suffix of the temporary name (some writers pick the format from it); defaults to
        the destination's own suffix.
    """
    dest = Path(path)
    folder = dest.parent if str(dest.parent) else Path(".")
    if not folder.is_dir():
        raise FileNotFoundError(f"the folder {folder} does not exist")
    remove_stale_parts(dest)
    ending = dest.suffix if suffix is None else suffix
    with temp_beside(dest, ending + ".part") as tmp:
        yield tmp
        os.replace(tmp, dest)


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> None:
    """Write ``data`` to ``path`` atomically (temporary file, fsync, rename)."""
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())


def atomic_write_text(path: str | os.PathLike[str], text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    atomic_write_bytes(path, text.encode("utf-8"))
