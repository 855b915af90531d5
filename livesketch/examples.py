"""Where the bundled example lives (a self-made fish clip, its sketch and its points)."""

from __future__ import annotations

from pathlib import Path

from livesketch.core.errors import LiveSketchError

EXAMPLE_DIR = Path(__file__).resolve().parent.parent / "examples" / "fish"
EXAMPLE_FILES = ("video.mp4", "sketch.svg", "points.json")


def example_paths() -> dict[str, Path]:
    """Paths of the example's video, sketch and points; a clear error when they are missing.

    The example ships in the source tree (``examples/fish``); an install from a wheel has
    no copy, which is why the README installs with ``pip install -e .``.
    """
    paths = {name.split(".")[0]: EXAMPLE_DIR / name for name in EXAMPLE_FILES}
    missing = [p.name for p in paths.values() if not p.is_file()]
    if missing:
        raise LiveSketchError(
            f"the bundled example is incomplete in {EXAMPLE_DIR} (missing {', '.join(missing)}); "
            "run 'python3 examples/make_example.py' in the source folder to make it again"
        )
    return paths
