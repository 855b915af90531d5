"""Autosave to a side file, and finding what a crash left behind.

A saved project autosaves beside itself as ``<name>.livesketch.autosave``; an unsaved one
in the app's data folder as ``untitled-<key>.livesketch.autosave``, ``key`` a random name
drawn once per window (never the process id: in a PID namespace, as in Flatpak or a
container, every run has the same pid, so a crashed run's file looked like our own). A
clean close deletes the side file, so one that is still there on the next start means the
app did not close cleanly, and the user is offered to restore it. The side file is an
ordinary project file (video paths absolute) plus the path of the project it belongs to.

Whether the window that writes a side file still runs is told by a lock: the window holds
an ``flock`` on ``untitled-<key>.lock`` beside it for as long as it lives, and the kernel
drops the lock when the process dies, however it dies.
"""

from __future__ import annotations

import contextlib
import json
import os
import uuid
from pathlib import Path

from livesketch.core.atomic import atomic_write_text
from livesketch.core.errors import ProjectError
from livesketch.core.json_input import read_json_file
from livesketch.core.model import Project
from livesketch.core.project_file import MAX_BYTES, load_project, project_to_dict

try:
    import fcntl
except ImportError:  # Windows: no flock; every other window's side file is offered
    fcntl = None

SUFFIX = ".autosave"
UNSAVED_PATTERN = "untitled-*.livesketch" + SUFFIX
#: Key in the side file naming the project file it belongs to ("" for an unsaved one).
OWNER_KEY = "autosave_of"


#: Open lock files of the side files this process holds, by side file.
_HELD: dict[Path, int] = {}


def new_key() -> str:
    """A name for one window's unsaved side file, unique to this run."""
    return uuid.uuid4().hex[:16]


_PROCESS_KEY = new_key()


def autosave_path(project_path: Path | None, unsaved_dir: Path, key: str | None = None) -> Path:
    """Where the side file of a project (or of an unsaved one, named by ``key``) goes."""
    if project_path is not None:
        return Path(f"{project_path}{SUFFIX}")
    return unsaved_dir / f"untitled-{key or _PROCESS_KEY}.livesketch{SUFFIX}"


def lock_path(side: Path) -> Path:
    return side.with_name(side.name.removesuffix(".livesketch" + SUFFIX) + ".lock")


def hold(side: Path) -> None:
    """Mark ``side`` as this process's, for as long as it runs (or until :func:`release`).

    A side file that is held is never offered as a crash's leftover, by any window of any
    process; one whose holder died is.
    """
    if fcntl is None or side in _HELD or not side.name.startswith("untitled-"):
        return  # a saved project's side file is found by its project, not by a lock
    try:
        side.parent.mkdir(parents=True, exist_ok=True)
        fd = os.open(lock_path(side), os.O_RDWR | os.O_CREAT, 0o644)
    except OSError:
        return  # without a lock the file is merely offered again: nothing is lost
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        os.close(fd)
        return
    _HELD[side] = fd


def release(side: Path) -> None:
    """Let go of ``side`` (what a crash does): it is a leftover from now on."""
    fd = _HELD.pop(side, None)
    if fd is not None:
        os.close(fd)


def is_held(side: Path) -> bool:
    """Whether a running window (of this process or another) holds ``side``."""
    if fcntl is None:
        return side in _HELD
    if side in _HELD:
        return True
    try:
        fd = os.open(lock_path(side), os.O_RDWR)
    except OSError:
        return False  # no lock file: its writer is gone (or wrote it before locks)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        return True
    finally:
        os.close(fd)  # closing drops the lock just taken
    return False


def autosave_text(project: Project, project_path: Path | None) -> str:
    """The side file's contents (built on the UI thread, written by a worker)."""
    data = project_to_dict(project, None)
    data[OWNER_KEY] = "" if project_path is None else str(project_path)
    return json.dumps(data, allow_nan=False)


def write_autosave(text: str, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(path, text)


def remove_autosave(path: Path) -> None:
    """Delete a side file (and its lock, when it is ours or nobody's)."""
    with contextlib.suppress(OSError):
        path.unlink()
    if path.name.startswith("untitled-") and (path in _HELD or not is_held(path)):
        release(path)
        with contextlib.suppress(OSError):
            lock_path(path).unlink()


def read_autosave(path: Path) -> tuple[Project, Path | None]:
    """The project in a side file and the project file it belongs to (None: unsaved).

    Raises
    ------
    ProjectError
        When the side file is unreadable or not a valid project.
    """
    project = load_project(path)  # validates, names the bad field
    doc = read_json_file(path, ProjectError, f"could not read the autosaved copy {path}",
                         MAX_BYTES)
    owner = doc.get(OWNER_KEY, "") if isinstance(doc, dict) else ""
    if not isinstance(owner, str):
        raise ProjectError(f"the autosaved copy {path} names no project file")
    return project, (Path(owner) if owner else None)


def leftover_unsaved(unsaved_dir: Path) -> list[Path]:
    """Side files of unsaved projects from sessions that did not close cleanly, newest
    first (a window that is still running holds its own and is left out)."""
    if not unsaved_dir.is_dir():
        return []
    found = [p for p in unsaved_dir.glob(UNSAVED_PATTERN) if not is_held(p)]
    return sorted(found, key=_mtime, reverse=True)


def _mtime(path: Path) -> float:
    try:
        return path.stat().st_mtime
    except OSError:
        return 0.0


def leftover_for(project_path: Path) -> Path | None:
    """The side file of ``project_path`` if it is newer than the project (a crash)."""
    side = autosave_path(project_path, Path())
    try:
        if side.stat().st_mtime >= project_path.stat().st_mtime:
            return side
    except OSError:
        return None
    return None

