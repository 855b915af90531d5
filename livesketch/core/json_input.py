"""Reading one JSON document from a file with bounds: its size is checked before it is
read, and nesting too deep for the parser (a RecursionError) or a number too long for
Python's int (a ValueError) are said in words like any broken JSON.

Every JSON format the program reads (points, motion, targets, outline, project, the
Quick, Draw! lines) comes through :func:`parse_json` and, from a file,
:func:`read_json_file`; the limits are listed in ``docs/formats.md``.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from livesketch.core.errors import LiveSketchError

MB = 2**20


def parse_json(text: str | bytes, error: type[LiveSketchError], label: str) -> object:
    """Parse ``text``; any failure is ``error`` with a message that starts with ``label``.

    Raises
    ------
    LiveSketchError
        Of class ``error``: broken JSON (with its line), nesting too deep, a number too
        long, or text that is not UTF-8.
    """
    try:
        if isinstance(text, bytes):
            text = text.decode("utf-8-sig")
        return json.loads(text)
    except UnicodeDecodeError:
        raise error(f"{label}: not a text file (it is not UTF-8)") from None
    except json.JSONDecodeError as exc:
        raise error(f"{label}: not valid JSON ({exc.msg} at line {exc.lineno})") from None
    except RecursionError:
        raise error(f"{label}: not valid here: its lists or objects are nested too deeply"
                    ) from None
    except ValueError as exc:  # e.g. an integer of more digits than Python converts
        raise error(f"{label}: not valid here ({exc})") from None


def read_json_file(path: str | os.PathLike[str], error: type[LiveSketchError], label: str,
                   max_bytes: int, empty: str | None = None) -> object:
    """Read and parse the JSON document at ``path``, refusing one over ``max_bytes``
    before reading it.

    Parameters
    ----------
    path : path-like
    error : LiveSketchError subclass
        Raised for every problem.
    label : str
        How messages name the file, e.g. ``"points file pts.json"``.
    max_bytes : int
        The largest file this format takes.
    empty : str, optional
        The message for an empty file (default: "... is empty").
    """
    p = Path(path)
    try:
        size = p.stat().st_size
        if p.is_dir():
            raise error(f"{label}: is a folder, not a file")
        if size > max_bytes:
            raise error(f"{label}: the file is {size / MB:.1f} MB; this kind of file is at "
                        f"most {max_bytes / MB:g} MB")
        with open(p, "rb") as fh:
            raw = fh.read(max_bytes + 1)  # a file that grows meanwhile is still bounded
    except FileNotFoundError:
        raise error(f"{label}: no such file") from None
    except OSError as exc:
        raise error(f"{label}: cannot read it ({exc.strerror or exc})") from None
    if len(raw) > max_bytes:
        raise error(f"{label}: the file is larger than {max_bytes / MB:g} MB, the most this "
                    "kind of file takes")
    if not raw.strip():
        raise error(empty or f"{label}: the file is empty")
    return parse_json(raw, error, label)
