"""Where a command's results go: a folder checked writable before minutes of work, and a
rescue folder for a result whose write failed all the same (a disk that filled up)."""

from __future__ import annotations

import contextlib
import os
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

from livesketch.core.errors import LiveSketchError, describe_os_error

#: Environment variable naming the rescue folder (default ``~/.livesketch/rescued``).
RESCUE_ENV = "LIVESKETCH_RESCUE_DIR"


def check_writable(path: str | os.PathLike[str], error: type[LiveSketchError]) -> None:
    """Refuse ``path`` before any work unless a file can be created beside it.

    The folder must exist, be a folder, and take a new file: a read-only folder or disk,
    one that is not the user's, or a pseudo-file system such as ``/proc/self/`` fails
    here, not after the work.

    Raises
    ------
    LiveSketchError
        Of class ``error``, saying why in words.
    """
    out = Path(path)
    folder = out.parent if str(out.parent) else Path(".")
    if folder.exists() and not folder.is_dir():
        raise error(f"cannot write {out}: {folder} is a file, not a folder")
    if not folder.is_dir():
        raise error(f"cannot write {out}: the folder {folder} does not exist")
    if out.is_dir():
        return  # PNG frames into an existing folder: the folder itself is checked next
    try:
        fd, probe = tempfile.mkstemp(prefix=f".{out.name}.", suffix=".probe", dir=folder)
    except OSError as exc:
        raise error(f"cannot write {out}: {describe_os_error(exc)}") from None
    os.close(fd)
    with contextlib.suppress(OSError):
        os.unlink(probe)


def rescue_dir() -> Path:
    return Path(os.environ.get(RESCUE_ENV) or Path.home() / ".livesketch" / "rescued")


def keep_result(write: Callable[[Path], object], name: str) -> Path | None:
    """Write a result that could not go where the user asked into the rescue folder (or,
    failing that, the system's temporary folder); None when neither takes it.

    Parameters
    ----------
    write : callable(path)
        Writes the result to the path it is given.
    name : str
        The file name the user asked for; the kept copy is ``<stem>-<time><ending>``.
    """
    stem, ending = Path(name).stem, Path(name).suffix
    stamp = time.strftime("%Y%m%d-%H%M%S")
    for folder in (rescue_dir(), Path(tempfile.gettempdir())):
        target = folder / f"{stem}-{stamp}{ending}"
        try:
            folder.mkdir(parents=True, exist_ok=True)
            write(target)
        except (OSError, LiveSketchError):
            continue
        return target
    return None
