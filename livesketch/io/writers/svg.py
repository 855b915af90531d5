"""Animated SVG: one ``<path>`` per stroke whose ``d`` is animated with SMIL ``<animate>``.

Coordinates are written as whole multiples of the precision step inside a
``transform="scale(step)"`` group, the first point absolute and the rest relative
(``M x y l dx dy ...``), and points within half a step of their neighbours' chord are
left out: that keeps 100 frames of a 50-stroke drawing under 1 MB at 0.1 px.
The path's own ``d`` is the first frame, so viewers without SMIL show a still picture.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from livesketch.core.animation import AnimationGeometry
from livesketch.io.writers import common
from livesketch.io.writers.common import Cancel, Progress, check_cancel, report
from livesketch.io.writers.numbers import format_number, grid_integers, join_signed
from livesketch.io.writers.options import ExportOptions, output_scale, plan_frames
from livesketch.render.colors import parse_color


def redundant_points(points: np.ndarray, offsets: np.ndarray, tolerance: float) -> np.ndarray:
    """Points that can be left out because they lie within ``tolerance`` of their chord.

    Only every other interior point of a stroke is a candidate and its neighbours are
    always kept, so the drawn line moves by at most ``tolerance`` (half the precision
    step: below what the rounding itself allows). Densely sampled strokes lose up to half
    their points, which is what keeps large drawings within the SVG size budget.

    Parameters
    ----------
    points : ndarray, shape (N, 2)
    offsets : ndarray of int, shape (S + 1,)
    tolerance : float

    Returns
    -------
    ndarray of bool, shape (N,)
        True where the point may be dropped.
    """
    n = len(points)
    local = np.arange(n) - np.repeat(offsets[:-1], np.diff(offsets))
    length = np.repeat(np.diff(offsets), np.diff(offsets))
    candidate = (local % 2 == 1) & (local <= length - 2)
    i = np.nonzero(candidate)[0]
    a, b, p = points[i - 1], points[i + 1], points[i]
    ab = b - a
    denom = np.maximum((ab**2).sum(axis=1), 1e-300)
    t = np.clip(((p - a) * ab).sum(axis=1) / denom, 0.0, 1.0)
    dist = np.hypot(*(a + t[:, None] * ab - p).T)
    drop = np.zeros(n, dtype=bool)
    drop[i[dist <= tolerance]] = True
    return drop


def _path_data(
    points: np.ndarray, offsets: np.ndarray, closed: np.ndarray, step: float
) -> list[str]:
    """Path data per stroke for one frame.

    Parameters
    ----------
    points : ndarray, shape (N, 2)
        Points of all strokes, in sketch units.
    offsets : ndarray of int, shape (S + 1,)
    closed : ndarray of bool, shape (S,)
    step : float
        Precision: coordinates become whole multiples of it.

    Returns
    -------
    list of str, length S
    """
    keep = ~redundant_points(points, offsets, 0.5 * step)
    offsets = np.concatenate([[0], np.cumsum(np.add.reduceat(keep, offsets[:-1]))])
    ints = grid_integers(points[keep], step)
    rel = ints.copy()
    rel[1:] -= ints[:-1]
    starts = offsets[:-1]
    rel[starts] = ints[starts]  # each stroke starts absolute
    text = [str(v) for v in rel.ravel().tolist()]
    out = []
    for s in range(len(starts)):
        a, b = int(offsets[s]), int(offsets[s + 1])
        head = join_signed(text[2 * a : 2 * a + 2])
        tail = join_signed(text[2 * a + 2 : 2 * b]) if b - a > 1 else "0 0"
        out.append(f"M{head}l{tail}" + ("z" if closed[s] else ""))
    return out


def _stroke_attrs(color: str, width: float, step: float) -> str:
    r, g, b, a = parse_color(color)
    attrs = f'stroke="#{r:02x}{g:02x}{b:02x}"'
    if a < 255:
        attrs += f' stroke-opacity="{a / 255:.3g}"'
    # Widths live inside the scale(step) group, so they are given in grid units.
    return attrs + f' stroke-width="{float(width) / step:.6g}"'


def write_svg(
    geometry: AnimationGeometry,
    path: str | Path,
    options: ExportOptions,
    progress: Progress = None,
    cancel: Cancel = None,
) -> Path:
    """Write an animated SVG (SMIL, discrete per-frame values, looping).

    Parameters
    ----------
    geometry : AnimationGeometry
    path : path-like
        Destination ``.svg``.
    options : ExportOptions
        ``scale``/``width`` set the SVG's width and height (the viewBox stays the sketch
        canvas), ``precision`` the coordinate rounding, ``loop`` the repeat count.
    progress : callable(done, total), optional
    cancel : callable or threading.Event, optional

    Returns
    -------
    Path
    """
    plan = plan_frames(geometry, options)
    step = float(options.precision)
    offsets = np.asarray(geometry.stroke_offsets, dtype=np.int64)
    closed = np.asarray(geometry.closed, dtype=bool)
    n_out = len(plan.indices)
    total = n_out + 1

    per_frame: list[list[str]] = []
    for k, src in enumerate(plan.indices):
        check_cancel(cancel)
        per_frame.append(_path_data(np.asarray(geometry.frames[src], dtype=np.float64),
                                    offsets, closed, step))
        report(progress, k + 1, total)

    W, H = float(geometry.width), float(geometry.height)
    scale = output_scale(geometry, options)
    w_txt, h_txt = format_number(W), format_number(H)
    vb = f"0 0 {w_txt} {h_txt}"
    width_txt, height_txt = format_number(W * scale, 3), format_number(H * scale, 3)
    # A finite loop ends on the last frame, as a GIF does; without fill="freeze" SMIL would
    # jump back to the path's own d (the first frame).
    repeat = 'repeatCount="indefinite"' if options.loop == 0 else (
        f'repeatCount="{int(options.loop)}" fill="freeze"'
    )
    dur = f"{plan.duration:.6g}s"

    parts = [
        '<?xml version="1.0" encoding="UTF-8"?>\n',
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width_txt}" height="{height_txt}" '
        f'viewBox="{vb}">\n',
    ]
    if not options.transparent:
        r, g, b, a = parse_color(options.background)
        opacity = f' fill-opacity="{a / 255:.3g}"' if a < 255 else ""
        parts.append(
            f'<rect x="0" y="0" width="{w_txt}" height="{h_txt}" '
            f'fill="#{r:02x}{g:02x}{b:02x}"{opacity}/>\n'
        )
    step_txt = format_number(step, 9)
    parts.append(
        f'<g fill="none" stroke-linecap="round" stroke-linejoin="round" '
        f'transform="scale({step_txt})">\n'
    )
    for s in range(geometry.n_strokes):
        check_cancel(cancel)
        first = per_frame[0][s]
        attrs = _stroke_attrs(geometry.colors[s], geometry.widths[s], step)
        values = [frame[s] for frame in per_frame]
        if n_out == 1 or all(v == first for v in values):
            parts.append(f'<path d="{first}" {attrs}/>\n')
            continue
        parts.append(
            f'<path d="{first}" {attrs}><animate attributeName="d" dur="{dur}" '
            f'{repeat} calcMode="discrete" values="{";".join(values)}"/></path>\n'
        )
    parts.append("</g>\n</svg>\n")
    data = "".join(parts).encode("utf-8")

    return common.write_output(
        path, lambda fh: fh.write(data),
        total=total, progress=progress, cancel=cancel,
    )
