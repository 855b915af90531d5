"""Quick, Draw! ``.ndjson`` import: one drawing per line, the commonest public sketch data.

Each line is a JSON record whose ``drawing`` is a list of strokes ``[[x0, x1, ...],
[y0, y1, ...]]`` (the raw, unsimplified data adds a third list of times, ignored here).
The simplified data lives in a 256 x 256 box, so that is the sketch's size unless a
drawing reaches beyond it.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from livesketch.core.errors import SketchError
from livesketch.core.json_input import parse_json
from livesketch.core.model import Sketch, Stroke

#: Canvas of the simplified Quick, Draw! data.
QUICKDRAW_BOX = 256.0
#: Stroke width matching the Quick, Draw! SVG renderings (3 units in the 256 box).
QUICKDRAW_WIDTH = 3.0
#: A longer line is not a drawing record (the largest real ones are a few kilobytes).
MAX_LINE_BYTES = 16 * 2**20


def _fail(path: Path, why: str) -> SketchError:
    return SketchError(f"{path} could not be imported as Quick, Draw! data: {why}")


def _open(path: Path):
    if not path.is_file():
        raise _fail(path, "there is no such file")
    return open(path, "rb")


def count_records(path: str | os.PathLike[str]) -> int:
    """Number of records (non-blank lines) in an ``.ndjson`` file."""
    p = Path(path)
    with _open(p) as fh:
        return sum(1 for line in fh if line.strip())


def _stroke_points(stroke: object, where: str, path: Path) -> np.ndarray:
    if not (isinstance(stroke, list) and len(stroke) in (2, 3)
            and all(isinstance(c, list) for c in stroke)):
        raise _fail(path, f"{where} is not a pair of coordinate lists [[x...], [y...]]")
    xs, ys = stroke[0], stroke[1]
    if len(xs) != len(ys) or not xs:
        raise _fail(path, f"{where} has {len(xs)} x and {len(ys)} y values; they must match "
                          "and not be empty")
    try:
        pts = np.column_stack([np.asarray(xs, dtype=np.float64),
                               np.asarray(ys, dtype=np.float64)])
    except (TypeError, ValueError):
        raise _fail(path, f"{where} holds values that are not numbers") from None
    if not np.all(np.isfinite(pts)):
        raise _fail(path, f"{where} holds non-finite coordinates")
    return pts


def load_ndjson(path: str | os.PathLike[str], record: int = 0) -> Sketch:
    """Import record ``record`` (0-based line among the non-blank ones) of an ``.ndjson``.

    Parameters
    ----------
    path : path-like
        A Quick, Draw! ``.ndjson`` file.
    record : int
        Which drawing to import.

    Returns
    -------
    Sketch
        One open stroke per Quick, Draw! stroke (closed when it ends where it began).

    Raises
    ------
    SketchError
        Missing file, record out of range, a line that is not a drawing record.
    """
    p = Path(path)
    if isinstance(record, bool) or not isinstance(record, int) or record < 0:
        raise _fail(p, f"the record index must be a whole number >= 0, got {record!r}")
    line, line_no, index = None, 0, -1
    with _open(p) as fh:
        for line_no, raw in enumerate(fh, start=1):
            if len(raw) > MAX_LINE_BYTES:
                raise _fail(p, f"line {line_no} is {len(raw) // 2**20} MB long; not a drawing")
            if raw.strip():
                index += 1
                if index == record:
                    line = raw
                    break
    if line is None:
        raise _fail(p, f"it has {index + 1} records, so there is no record {record} "
                       f"(records count from 0)")
    data = parse_json(line, SketchError, f"{p} could not be imported as a drawing: line "
                                         f"{line_no}")
    if not isinstance(data, dict) or not isinstance(data.get("drawing"), list):
        raise _fail(p, f"line {line_no} has no 'drawing' list")
    strokes = []
    for s, raw_stroke in enumerate(data["drawing"]):
        pts = _stroke_points(raw_stroke, f"line {line_no}, stroke {s}", p)
        keep = np.ones(len(pts), dtype=bool)
        keep[1:] = np.any(np.diff(pts, axis=0) != 0, axis=1)  # repeated samples add nothing
        pts = pts[keep]
        closed = len(pts) > 2 and bool(np.all(pts[-1] == pts[0]))
        if closed:
            pts = pts[:-1]
        strokes.append(Stroke(len(strokes), pts, width=QUICKDRAW_WIDTH, closed=closed))
    if not strokes:
        raise _fail(p, f"the drawing on line {line_no} has no strokes")
    extent = np.concatenate([st.points for st in strokes]).max(axis=0)
    width = max(QUICKDRAW_BOX, math.ceil(extent[0]))
    height = max(QUICKDRAW_BOX, math.ceil(extent[1]))
    word = data.get("word")
    source = f"{p} record {record}" + (f" ({word})" if isinstance(word, str) else "")
    return Sketch(width=float(width), height=float(height), strokes=strokes, source=source)
