"""Draw one animation frame of strokes onto a QImage.

Coordinates follow SVG: a sketch point ``(x, y)`` lands at the continuous image position
``(x * scale, y * scale)``, the same place a browser puts it when it plays our SVG, so
raster and vector exports line up pixel for pixel.
"""

from __future__ import annotations

import math

import numpy as np
from PySide6.QtCore import QByteArray, QDataStream, QIODevice, QRectF, Qt
from PySide6.QtGui import QColor, QImage, QPainter, QPen, QPolygonF

from livesketch.core.animation import AnimationGeometry
from livesketch.render.colors import parse_color
from livesketch.render.qt_app import ensure_gui_app

Background = str | tuple[int, int, int, int] | None

#: Largest image side: a bigger QImage silently comes out null (Qt caps it by memory),
#: and one frame would take gigabytes. The export options refuse the same limit.
MAX_SIDE_PX = 16384


def render_size(
    geometry: AnimationGeometry, *, scale: float | None = None, width: int | None = None
) -> tuple[int, int, float]:
    """Pixel size of a render and the sketch-to-pixel scale.

    Parameters
    ----------
    geometry : AnimationGeometry
    scale : float, optional
        Pixels per sketch unit (1.0 when neither ``scale`` nor ``width`` is given).
    width : int, optional
        Output width in pixels; the height follows the canvas aspect ratio.

    Returns
    -------
    (width, height, scale) : (int, int, float)
    """
    if width is not None:
        if width <= 0:
            raise ValueError(f"the output width must be positive, not {width}")
        scale = width / float(geometry.width)
    scale = 1.0 if scale is None else float(scale)
    if not (scale > 0 and math.isfinite(scale)):
        raise ValueError(f"the output scale must be a positive number, not {scale}")
    w = max(1, int(round(float(geometry.width) * scale)))
    h = max(1, int(round(float(geometry.height) * scale)))
    _check_side(w, h)
    return w, h, scale


def _check_side(w: int, h: int) -> None:
    if max(w, h) > MAX_SIDE_PX:
        raise ValueError(
            f"the output would be {w} x {h} pixels, too large: at most {MAX_SIDE_PX} "
            f"pixels a side (choose a smaller width or scale)"
        )


def _polygons(points: np.ndarray, offsets: np.ndarray) -> list[QPolygonF]:
    """Build one QPolygonF per stroke from a (N, 2) array in a single deserialisation.

    Making a QPointF per point from Python is ~4x slower; QDataStream reads the same
    big-endian ``count, x0, y0, x1, y1, ...`` layout Qt writes for a QPolygonF.
    """
    counts = np.diff(offsets).astype(">u4")
    coords = np.ascontiguousarray(points, dtype=">f8")
    parts = []
    for s in range(len(counts)):
        parts.append(counts[s : s + 1].tobytes())  # a 0-d scalar would be native-endian
        parts.append(coords[offsets[s] : offsets[s + 1]].tobytes())
    data = QByteArray(b"".join(parts))  # kept referenced: the stream does not own it
    stream = QDataStream(data, QIODevice.OpenModeFlag.ReadOnly)
    polys = []
    for _ in range(len(counts)):
        poly = QPolygonF()
        stream >> poly
        polys.append(poly)
    return polys


def _pens(geometry: AnimationGeometry, scale: float) -> list[QPen]:
    pens = []
    for color, width in zip(geometry.colors, np.asarray(geometry.widths, float), strict=True):
        pen = QPen(QColor(*parse_color(color)))
        pen.setWidthF(max(float(width) * scale, 0.01))
        pen.setCapStyle(Qt.PenCapStyle.RoundCap)
        pen.setJoinStyle(Qt.PenJoinStyle.RoundJoin)
        pens.append(pen)
    return pens


def _draw_strokes(
    painter: QPainter, geometry: AnimationGeometry, points: np.ndarray, pens: list[QPen]
) -> None:
    offsets = np.asarray(geometry.stroke_offsets, dtype=np.int64)
    closed = np.asarray(geometry.closed, dtype=bool)
    for s, poly in enumerate(_polygons(points, offsets)):
        painter.setPen(pens[s])
        if poly.size() == 1:
            painter.drawPoint(poly[0])  # a round-capped dot
        elif closed[s]:
            painter.drawPolygon(poly)
        else:
            painter.drawPolyline(poly)


def _fill_background(image: QImage, background: Background) -> None:
    if background is None:
        image.fill(Qt.GlobalColor.transparent)
        return
    rgba = parse_color(background) if isinstance(background, str) else tuple(background)
    image.fill(QColor(*rgba))


def _draw_video(painter: QPainter, video_frame: np.ndarray, w: int, h: int) -> None:
    frame = np.ascontiguousarray(video_frame, dtype=np.uint8)
    if frame.ndim != 3 or frame.shape[2] not in (3, 4):
        raise ValueError(f"video_frame must be (H, W, 3) or (H, W, 4) uint8, not {frame.shape}")
    fmt = QImage.Format.Format_RGB888 if frame.shape[2] == 3 else QImage.Format.Format_RGBA8888
    img = QImage(frame.data, frame.shape[1], frame.shape[0], frame.strides[0], fmt)
    # The video is stretched over the canvas: it is a visual check, not a measurement.
    painter.drawImage(QRectF(0, 0, w, h), img)


def paint_frame(
    painter: QPainter, geometry: AnimationGeometry, frame: int, *, onion_skin: int = 0
) -> None:
    """Paint frame ``frame``'s strokes with ``painter``, in sketch units.

    The painter's own transform maps sketch units to its device, so a canvas widget can
    draw exactly what :func:`render_frame` exports under its zoom and pan.

    Parameters
    ----------
    painter : QPainter
        An active painter; antialiasing is switched on, its opacity is restored.
    geometry : AnimationGeometry
    frame : int
        0-based frame index.
    onion_skin : int
        How many previous frames to draw faded underneath (0 = none).
    """
    n_frames = geometry.n_frames
    if not 0 <= frame < n_frames:
        raise IndexError(f"frame {frame} is out of range: the animation has {n_frames} frames")
    painter.setRenderHint(QPainter.RenderHint.Antialiasing, True)
    opacity = painter.opacity()
    pens = _pens(geometry, 1.0)
    # Pens are in sketch units so widths scale with the drawing (not cosmetic).
    for k in range(min(int(onion_skin), frame), 0, -1):
        painter.setOpacity(opacity * 0.45 * (1.0 - (k - 1) / max(int(onion_skin), 1)))
        _draw_strokes(painter, geometry, np.asarray(geometry.frames[frame - k]), pens)
    painter.setOpacity(opacity)
    _draw_strokes(painter, geometry, np.asarray(geometry.frames[frame]), pens)


def render_frame(
    geometry: AnimationGeometry,
    frame: int,
    *,
    size: tuple[int, int] | None = None,
    scale: float | None = None,
    background: Background = "#ffffff",
    onion_skin: int = 0,
    video_frame: np.ndarray | None = None,
) -> QImage:
    """Draw frame ``frame`` of the animation: antialiased, round caps and joins.

    Parameters
    ----------
    geometry : AnimationGeometry
        Strokes, their per-frame points ``frames (T, N, 2)``, colours and widths.
    frame : int
        0-based frame index.
    size : (int, int), optional
        Image ``(width, height)`` in pixels. Without ``scale`` the drawing is fitted into
        it (uniform scale, top-left anchored); with ``scale`` the extra room is background.
    scale : float, optional
        Pixels per sketch unit; 1.0 when neither ``size`` nor ``scale`` is given.
    background : str, (r, g, b, a) or None
        A colour (``"#rrggbb"``, ``"#rrggbbaa"``, a name), or None / ``"transparent"``.
    onion_skin : int
        How many previous frames to draw faded underneath (0 = none).
    video_frame : ndarray, shape (H, W, 3) or (H, W, 4), uint8, optional
        RGB(A) video frame drawn behind the strokes, stretched over the canvas.

    Returns
    -------
    QImage
        ``Format_ARGB32_Premultiplied`` image; see :func:`image_to_array`.
    """
    ensure_gui_app()
    n_frames = geometry.n_frames
    if not 0 <= frame < n_frames:
        raise IndexError(f"frame {frame} is out of range: the animation has {n_frames} frames")
    if size is None:
        w, h, scale = render_size(geometry, scale=scale)
    else:
        w, h = int(size[0]), int(size[1])
        if w <= 0 or h <= 0:
            raise ValueError(f"the image size must be positive, not {size}")
        _check_side(w, h)
        if scale is None:
            scale = min(w / float(geometry.width), h / float(geometry.height))

    image = QImage(w, h, QImage.Format.Format_ARGB32_Premultiplied)
    _fill_background(image, background)
    painter = QPainter(image)
    try:
        painter.setRenderHint(QPainter.RenderHint.Antialiasing, True)
        if video_frame is not None:
            _draw_video(painter, video_frame, w, h)
        painter.scale(scale, scale)
        paint_frame(painter, geometry, frame, onion_skin=onion_skin)
    finally:
        painter.end()
    return image


def image_to_array(image: QImage) -> np.ndarray:
    """Copy a QImage into an (H, W, 4) uint8 RGBA array (straight, not premultiplied alpha).

    Parameters
    ----------
    image : QImage

    Returns
    -------
    ndarray, shape (H, W, 4), uint8
        Row ``i``, column ``j`` is the pixel at image row ``i``, column ``j``.
    """
    rgba = image.convertToFormat(QImage.Format.Format_RGBA8888)
    h, w, bpl = rgba.height(), rgba.width(), rgba.bytesPerLine()
    buf = np.frombuffer(rgba.constBits(), dtype=np.uint8, count=h * bpl)
    return buf.reshape(h, bpl)[:, : 4 * w].reshape(h, w, 4).copy()


def render_frame_array(geometry: AnimationGeometry, frame: int, **kwargs) -> np.ndarray:
    """:func:`render_frame` as an (H, W, 4) uint8 RGBA array; same keyword arguments."""
    return image_to_array(render_frame(geometry, frame, **kwargs))
