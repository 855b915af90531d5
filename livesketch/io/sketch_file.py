"""Open a drawing file of any supported kind, chosen by its ending."""

from __future__ import annotations

import os
from pathlib import Path

from livesketch.core.errors import SketchError
from livesketch.core.model import Sketch
from livesketch.io.quickdraw import load_ndjson
from livesketch.io.svg_import import load_svg

SKETCH_SUFFIXES = (".svg", ".ndjson")


def load_sketch(path: str | os.PathLike[str], record: int = 0, tolerance: float = 0.25) -> Sketch:
    """Load an SVG (``tolerance`` applies) or a Quick, Draw! ``.ndjson`` (``record`` applies).

    Raises
    ------
    SketchError
        An unsupported ending, or whatever the format's loader rejects.
    """
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix == ".svg":
        return load_svg(p, tolerance=tolerance)
    if suffix == ".ndjson":
        return load_ndjson(p, record=record)
    raise SketchError(
        f"{p} could not be imported as a drawing: the ending {suffix or '(none)'!r} is not "
        f"supported; use one of {', '.join(SKETCH_SUFFIXES)}"
    )
