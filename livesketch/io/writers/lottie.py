"""Lottie JSON (bodymovin): one shape layer per stroke, its path keyframed on every frame.

Keyframes are "hold" keyframes, so frame ``k`` shows exactly deformed frame ``k``, as
the raster exports do. Loop count is not part of the Lottie format: players (lottie-web,
LottieFiles) loop by default and take the count as a player setting.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np

from livesketch.core.animation import AnimationGeometry
from livesketch.io.writers import common
from livesketch.io.writers.common import Cancel, Progress, check_cancel, report
from livesketch.io.writers.numbers import format_grid_values, grid_integers
from livesketch.io.writers.options import ExportOptions, output_scale, plan_frames
from livesketch.render.colors import parse_color

LOTTIE_VERSION = "5.7.4"


def _static(value) -> dict:
    return {"a": 0, "k": value}


def _transform(three_d: bool) -> dict:
    zero = [0, 0, 0] if three_d else [0, 0]
    hundred = [100, 100, 100] if three_d else [100, 100]
    out = {"o": _static(100), "r": _static(0), "p": _static(zero), "a": _static(zero),
           "s": _static(hundred)}
    if not three_d:
        out.update(ty="tr", sk=_static(0), sa=_static(0))
    return out


def _stroke_layer(index: int, name: str, color: str, width: float, n_frames: int) -> dict:
    r, g, b, a = parse_color(color)
    stroke = {
        "ty": "st", "nm": "stroke",
        "c": _static([round(r / 255, 4), round(g / 255, 4), round(b / 255, 4), 1]),
        "o": _static(round(100 * a / 255, 2)), "w": _static(round(float(width), 4)),
        "lc": 2, "lj": 2, "ml": 4, "bm": 0,  # round caps and joins
    }
    shape = {"ty": "sh", "nm": "path", "ks": f"@@KEYS{index}@@"}
    return {
        "ddd": 0, "ind": index + 1, "ty": 4, "nm": name, "sr": 1, "ks": _transform(True),
        "ao": 0, "shapes": [{"ty": "gr", "nm": name, "it": [shape, stroke, _transform(False)]}],
        "ip": 0, "op": n_frames, "st": 0, "bm": 0,
    }


def _shape_text(numbers: list[str], a: int, b: int, closed: bool, zeros: str) -> str:
    pts = ",".join(f"[{numbers[2 * i]},{numbers[2 * i + 1]}]" for i in range(a, b))
    c = "true" if closed else "false"
    return f'{{"i":{zeros},"o":{zeros},"v":[{pts}],"c":{c}}}'


def write_lottie(
    geometry: AnimationGeometry,
    path: str | Path,
    options: ExportOptions,
    progress: Progress = None,
    cancel: Cancel = None,
) -> Path:
    """Write a Lottie animation that lottie-web and LottieFiles play.

    Parameters
    ----------
    geometry : AnimationGeometry
    path : path-like
        Destination ``.json``.
    options : ExportOptions
        ``scale``/``width`` set ``w``/``h`` (coordinates and widths are scaled with them),
        ``precision`` rounds coordinates (in sketch units), fps/speed set ``fr``.
    progress, cancel : optional
        Progress callback ``(done, total)`` and cancel (callable or threading.Event).

    Returns
    -------
    Path
    """
    plan = plan_frames(geometry, options)
    W, H = float(geometry.width), float(geometry.height)
    scale = output_scale(geometry, options)
    out_w, out_h = max(1, int(round(W * scale))), max(1, int(round(H * scale)))
    step = float(options.precision) * scale
    offsets = np.asarray(geometry.stroke_offsets, dtype=np.int64)
    closed = np.asarray(geometry.closed, dtype=bool)
    n_out, S = len(plan.indices), geometry.n_strokes
    total = n_out + 1
    zeros = {n: "[" + ",".join(["[0,0]"] * n) + "]" for n in set(np.diff(offsets).tolist())}

    shapes: list[list[str]] = [[] for _ in range(S)]
    for k, src in enumerate(plan.indices):
        check_cancel(cancel)
        ints = grid_integers(np.asarray(geometry.frames[src]) * scale, step)
        numbers = format_grid_values(ints, step)
        for s in range(S):
            a, b = int(offsets[s]), int(offsets[s + 1])
            shapes[s].append(_shape_text(numbers, a, b, bool(closed[s]), zeros[b - a]))
        report(progress, k + 1, total)

    # Lottie draws its first layer on top; our strokes are in z-order (first drawn first).
    layers = [
        _stroke_layer(s, f"stroke {s}", geometry.colors[s], geometry.widths[s] * scale, n_out)
        for s in reversed(range(S))
    ]
    if not options.transparent:
        r, g, b, a = parse_color(options.background)
        layers.append({
            "ddd": 0, "ind": S + 1, "ty": 1, "nm": "background", "sr": 1,
            "ks": {**_transform(True), "o": _static(round(100 * a / 255, 2))}, "ao": 0,
            "sc": f"#{r:02x}{g:02x}{b:02x}", "sw": out_w, "sh": out_h,
            "ip": 0, "op": n_out, "st": 0, "bm": 0,
        })
    doc = {
        "v": LOTTIE_VERSION, "fr": round(plan.playback_fps, 6), "ip": 0, "op": n_out,
        "w": out_w, "h": out_h, "nm": "Live Sketch animation", "ddd": 0, "assets": [],
        "layers": layers, "markers": [],
    }
    def path_property(match: re.Match) -> str:
        frames = shapes[int(match.group(1))]
        if all(f == frames[0] for f in frames):
            return '{"a":0,"k":' + frames[0] + "}"  # a still stroke needs no keyframes
        keys = ",".join(f'{{"t":{k},"s":[{f}],"h":1}}' for k, f in enumerate(frames))
        return '{"a":1,"k":[' + keys + "]}"

    check_cancel(cancel)
    text = re.sub(r'"@@KEYS(\d+)@@"', path_property, json.dumps(doc, separators=(",", ":")))

    return common.write_output(
        path, lambda fh: fh.write(text.encode("utf-8")),
        total=total, progress=progress, cancel=cancel,
    )
