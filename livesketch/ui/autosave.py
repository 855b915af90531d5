"""Autosave to a side file, and finding what a crash left behind.

A saved project autosaves beside itself as ``<name>.livesketch.autosave``; an unsaved one
in the app's data folder as ``untitled-<process id>.livesketch.autosave``. A clean close
deletes the side file, so one that is still there on the next start means the app did
not close cleanly, and the user is offered to restore it. The side file is an ordinary
project file (video paths absolute) plus the path of the project it belongs to.
"""

from __future__ import annotations

import contextlib
import json
import os
from pathlib import Path

from livesketch.core.atomic import atomic_write_text
from livesketch.core.errors import ProjectError
from livesketch.core.model import Project
from livesketch.core.project_file import load_project, project_to_dict

SUFFIX = ".autosave"
UNSAVED_PATTERN = "untitled-*.livesketch" + SUFFIX
#: Key in the side file naming the project file it belongs to ("" for an unsaved one).
OWNER_KEY = "autosave_of"


def autosave_path(project_path: Path | None, unsaved_dir: Path) -> Path:
    """Where the side file of a project (or of an unsaved one) goes."""
    if project_path is not None:
        return Path(f"{project_path}{SUFFIX}")
    return unsaved_dir / f"untitled-{os.getpid()}.livesketch{SUFFIX}"


def autosave_text(project: Project, project_path: Path | None) -> str:
    """The side file's contents (built on the UI thread, written by a worker)."""
    data = project_to_dict(project, None)
    data[OWNER_KEY] = "" if project_path is None else str(project_path)
    return json.dumps(data, allow_nan=False)


def write_autosave(text: str, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(path, text)


def remove_autosave(path: Path) -> None:
    with contextlib.suppress(OSError):
        path.unlink()


def read_autosave(path: Path) -> tuple[Project, Path | None]:
    """The project in a side file and the project file it belongs to (None: unsaved).

    Raises
    ------
    ProjectError
        When the side file is unreadable or not a valid project.
    """
    project = load_project(path)  # validates, names the bad field
    try:
        owner = json.loads(path.read_text(encoding="utf-8")).get(OWNER_KEY, "")
    except (OSError, ValueError) as exc:
        raise ProjectError(f"could not read the autosaved copy {path}: {exc}") from None
    return project, (Path(owner) if owner else None)


def _still_running(side: Path) -> bool:
    """Whether the app that writes ``side`` (``untitled-<pid>...``) is still running: a
    second window's live side file is not a crash."""
    if os.name != "posix":  # os.kill(pid, 0) only tests a process on POSIX
        return False
    try:
        pid = int(side.name.split("-", 1)[1].split(".", 1)[0])
    except (IndexError, ValueError):
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def leftover_unsaved(unsaved_dir: Path) -> list[Path]:
    """Side files of unsaved projects from sessions that did not close cleanly."""
    if not unsaved_dir.is_dir():
        return []
    mine = autosave_path(None, unsaved_dir)
    found = [p for p in unsaved_dir.glob(UNSAVED_PATTERN)
             if p != mine and not _still_running(p)]
    return sorted(found, key=lambda p: p.stat().st_mtime, reverse=True)


def leftover_for(project_path: Path) -> Path | None:
    """The side file of ``project_path`` if it is newer than the project (a crash)."""
    side = autosave_path(project_path, Path())
    try:
        if side.stat().st_mtime >= project_path.stat().st_mtime:
            return side
    except OSError:
        return None
    return None

