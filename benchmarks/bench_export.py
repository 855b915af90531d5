"""Export speed and size: 100 frames of a 50-stroke synthetic drawing at 512 px.

Ours (``livesketch.io.writers.write_animation``) beside what a user would otherwise
write: the same rendered frames through ``imageio.mimsave`` (GIF via Pillow, MP4 via
imageio-ffmpeg defaults), and straightforward SVG / Lottie writers (absolute coordinates
with 3 decimals, ``json.dumps`` of the float lists). One table, one run, ratios ours/alt.
Bars (issue 6): GIF <= 3 s, MP4 <= 3 s, SVG <= 1 s and <= 1 MB, Lottie <= 1 s.

Run: ``python benchmarks/bench_export.py [--points N]``.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from livesketch.core.animation import AnimationGeometry  # noqa: E402
from livesketch.io.writers import write_animation  # noqa: E402
from livesketch.render import render_frame_array  # noqa: E402

BARS_S = {"gif": 3.0, "mp4": 3.0, "svg": 1.0, "json": 1.0}
SVG_MAX_BYTES = 1_000_000


def synthetic_drawing(n_strokes=50, n_frames=100, size=512, points=24, seed=0):
    """Gently bent strokes in a 512 px canvas, swaying (rotation plus a travelling wave)."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0, 1, points)
    strokes = []
    for _ in range(n_strokes):
        c = rng.uniform(0.2, 0.8, 2) * size
        a = rng.uniform(0, 2 * np.pi)
        length = rng.uniform(0.08, 0.2) * size
        d = np.array([np.cos(a), np.sin(a)])
        n = np.array([-d[1], d[0]])
        bend = rng.uniform(-0.2, 0.2) * length
        strokes.append(c + np.outer(t - 0.5, d) * length + np.outer(np.sin(np.pi * t), n) * bend)
    rest = np.concatenate(strokes)
    k = np.arange(n_frames)[:, None]
    ang = 0.3 * np.sin(2 * np.pi * k / n_frames)
    rel = rest - size / 2
    rot = np.stack([np.cos(ang) * rel[:, 0] - np.sin(ang) * rel[:, 1],
                    np.sin(ang) * rel[:, 0] + np.cos(ang) * rel[:, 1]], axis=-1)
    wave = 0.03 * size * np.sin(2 * np.pi * k[..., None] / n_frames + rel[None, :, 1:2] / 60)
    palette = ["#222222", "#d62728", "#1f77b4", "#2ca02c", "#ff7f0e80"]
    return AnimationGeometry(
        rest_points=rest, stroke_offsets=np.arange(n_strokes + 1) * points,
        frames=size / 2 + 0.9 * rot + wave, fps=24.0, width=size, height=size,
        colors=[palette[s % 5] for s in range(n_strokes)], widths=rng.uniform(2, 6, n_strokes),
    )


def naive_svg(g: AnimationGeometry, path: Path) -> None:
    dur = g.n_frames / g.fps
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{g.width}" height="{g.height}">']
    for s in range(g.n_strokes):
        ds = ["M" + " L".join(f"{x:.3f},{y:.3f}" for x, y in g.stroke(s, k))
              for k in range(g.n_frames)]
        out.append(f'<path d="{ds[0]}" fill="none" stroke="{g.colors[s][:7]}" '
                   f'stroke-width="{g.widths[s]}"><animate attributeName="d" dur="{dur}s" '
                   f'repeatCount="indefinite" calcMode="discrete" values="{";".join(ds)}"/>'
                   "</path>")
    path.write_text("\n".join(out) + "</svg>")


def naive_lottie(g: AnimationGeometry, path: Path) -> None:
    layers = []
    for s in range(g.n_strokes):
        keys = [{"t": k, "h": 1, "s": [{"v": g.stroke(s, k).tolist(),
                                         "i": [[0, 0]] * len(g.stroke(s)),
                                         "o": [[0, 0]] * len(g.stroke(s)), "c": False}]}
                for k in range(g.n_frames)]
        layers.append({"ty": 4, "ind": s + 1, "ip": 0, "op": g.n_frames, "st": 0,
                       "ks": {}, "shapes": [{"ty": "gr", "it": [
                           {"ty": "sh", "ks": {"a": 1, "k": keys}},
                           {"ty": "st", "c": {"a": 0, "k": [0, 0, 0, 1]},
                            "w": {"a": 0, "k": float(g.widths[s])}}]}]})
    doc = {"v": "5.7.4", "fr": g.fps, "ip": 0, "op": g.n_frames, "w": g.width, "h": g.height,
           "layers": layers}
    path.write_text(json.dumps(doc))


def rendered_frames(g: AnimationGeometry) -> list[np.ndarray]:
    return [render_frame_array(g, k)[..., :3] for k in range(g.n_frames)]


def naive_gif(g, path):
    import imageio.v2 as iio

    iio.mimsave(path, rendered_frames(g), duration=1000 / g.fps, loop=0)


def naive_mp4(g, path):
    import imageio.v2 as iio

    iio.mimsave(path, rendered_frames(g), fps=g.fps)


REPEATS = 3  # the machine is shared: report the median of a few runs


def timed(fn) -> float:
    """Median wall time of ``REPEATS`` calls of ``fn``."""
    times = []
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def gif_error(g, path) -> float:
    """Mean |GIF - render| over all frames (0-255 levels): palette quality."""
    from PIL import Image

    errs = []
    with Image.open(path) as im:
        for k in range(im.n_frames):
            im.seek(k)
            got = np.asarray(im.convert("RGB")).astype(float)
            errs.append(np.abs(got - render_frame_array(g, k)[..., :3]).mean())
    return float(np.mean(errs))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=24, help="points per stroke (default 24)")
    args = ap.parse_args()
    g = synthetic_drawing(points=args.points)
    render_frame_array(g, 0)  # Qt start-up is not part of any export's time
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        alts = {"svg": naive_svg, "json": naive_lottie, "gif": naive_gif, "mp4": naive_mp4}
        for ext, alt in alts.items():
            ours_path, alt_path = tmp / f"ours.{ext}", tmp / f"alt.{ext}"
            t_ours = timed(lambda ours_path=ours_path: write_animation(g, ours_path))
            t_alt = timed(lambda alt=alt, alt_path=alt_path: alt(g, alt_path))
            s_ours, s_alt = ours_path.stat().st_size, alt_path.stat().st_size
            note = ""
            if ext == "gif":
                note = f"err {gif_error(g, ours_path):.2f} vs {gif_error(g, alt_path):.2f}"
            bar = BARS_S[ext]
            met = t_ours <= bar and (ext != "svg" or s_ours <= SVG_MAX_BYTES)
            bar_txt = f"<= {bar:g} s" + (" and <= 1 MB" if ext == "svg" else "")
            rows.append((ext, t_ours, s_ours, t_alt, s_alt, bar_txt, met, note))
    print(f"export: {g.n_frames} frames, {g.n_strokes} strokes x {args.points} points, "
          f"{int(g.width)} px, {os.cpu_count()} cores, median of {REPEATS} runs, "
          f"load average {os.getloadavg()[0]:.1f}")
    head = (f"{'format':<7}{'ours s':>8}{'ours KB':>10}{'alt s':>8}{'alt KB':>10}"
            f"{'time x':>8}{'size x':>8}  {'bar':<20}{'met':<7}note")
    print(head)
    print("-" * len(head))
    for ext, t_o, s_o, t_a, s_a, bar_txt, met, note in rows:
        print(f"{ext:<7}{t_o:>8.3f}{s_o / 1000:>10.1f}{t_a:>8.3f}{s_a / 1000:>10.1f}"
              f"{t_o / t_a:>8.2f}{s_o / s_a:>8.2f}  {bar_txt:<20}{'met' if met else 'MISSED':<7}"
              f"{note}")
    print("alt: svg/json = plain writers (absolute coords, 3 decimals / json.dumps); gif/mp4 = "
          "imageio.mimsave of the same renders (render time included); x = ours / alt; "
          "err = mean |frame - render| in 0-255 levels")
    return 0


if __name__ == "__main__":
    sys.exit(main())
