"""Writing project files in a helper process (no Qt here).

Turning a large project into JSON builds millions of small Python objects; done in a
thread of the app, the garbage collector's passes over them hold the GIL for hundreds of
milliseconds and the UI stalls. The app pickles a snapshot (fast: the arrays go as
buffers) and a short-lived ``python -m livesketch.ui.save_worker`` writes the file with
:func:`~livesketch.core.project_file.save_project` (atomic, as always).
"""

from __future__ import annotations

import os
import pickle
import subprocess
import sys
from pathlib import Path

import livesketch
from livesketch.core.errors import LiveSketchError, ProjectError
from livesketch.core.model import Project

#: How the helper reports back on stdout.
OK = b"ok\n"


def snapshot(project: Project, path: Path, autosave_of: Path | None | bool = False) -> bytes:
    """What the helper needs, pickled now (on the UI thread: a consistent copy).

    ``autosave_of`` False writes a project file; otherwise a side file (autosave) that
    belongs to the project file ``autosave_of`` (None: an unsaved project).
    """
    owner = autosave_of if autosave_of is False else str(autosave_of or "")
    return pickle.dumps((project, str(path), owner), protocol=pickle.HIGHEST_PROTOCOL)


def write_in_helper(payload: bytes, timeout: float = 600.0) -> None:
    """Run the helper on ``payload`` (from :func:`snapshot`) and wait for it.

    Raises
    ------
    ProjectError
        With the helper's plain-words message when the file could not be written.
    """
    env = dict(os.environ)
    root = str(Path(livesketch.__file__).resolve().parents[1])
    env["PYTHONPATH"] = os.pathsep.join(p for p in (root, env.get("PYTHONPATH")) if p)
    try:
        done = subprocess.run([sys.executable, "-m", "livesketch.ui.save_worker"],
                              input=payload, capture_output=True, env=env, timeout=timeout)
    except (OSError, subprocess.TimeoutExpired) as exc:
        raise ProjectError(f"could not start writing the file ({exc})") from None
    if done.stdout != OK:
        message = done.stdout.decode("utf-8", "replace").strip()
        raise ProjectError(message or "writing the file stopped unexpectedly")


def main() -> int:
    project, path, owner = pickle.loads(sys.stdin.buffer.read())
    try:
        if owner is False:
            from livesketch.core.project_file import save_project

            save_project(project, path)
        else:
            from livesketch.ui.autosave import autosave_text, write_autosave

            write_autosave(autosave_text(project, Path(owner) if owner else None), Path(path))
    except LiveSketchError as exc:
        sys.stdout.write(str(exc) + "\n")
        return 1
    except OSError as exc:
        sys.stdout.write(f"could not write {path}: {exc.strerror or exc}\n")
        return 1
    sys.stdout.buffer.write(OK)
    return 0


if __name__ == "__main__":
    sys.exit(main())
