"""Drawing one frame of strokes to an image (QtGui only, works offscreen).

The same drawing serves the app's canvas preview (:func:`paint_frame` on the widget's
painter) and every raster export (:func:`render_frame` for GIF, MP4, PNG frames), so
what the user sees is what they get. Qt is loaded on first
use of a drawing function, so :mod:`livesketch.render.colors` stays importable without it.
"""

from livesketch.render.colors import parse_color

_FRAME_NAMES = ("image_to_array", "paint_frame", "render_frame", "render_frame_array",
                "render_size")

__all__ = ["parse_color", *_FRAME_NAMES]


def __getattr__(name: str):
    if name in _FRAME_NAMES:
        from livesketch.render import frame

        return getattr(frame, name)
    raise AttributeError(f"module 'livesketch.render' has no attribute {name!r}")
