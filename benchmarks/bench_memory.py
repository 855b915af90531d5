"""Peak memory of deformation and of long exports: each must grow at most linearly.

Each run is a separate ``livesketch`` process (its peak RSS is its own), on synthetic
input made here:

- ``deform``, many strokes: N three-point strokes scattered over a 1000 x 1000 drawing
  (20,000 of them were killed at 24 GB before issue 15);
- ``deform``, points per stroke: one path through N random points (one of 20,000 points
  asked for 10.9 GiB);
- ``export``: a 1000-frame GIF of a small drawing at width W (a 2560 px one hit a 10 GB
  cap while the writer held every frame).

The last column is the peak's growth over the row above divided by the input's growth
(both as ratios): at most about 1 means at most linear.

Run: ``python benchmarks/bench_memory.py [--quick]`` (``--quick``: smaller sizes).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from livesketch.core.animation import AnimationGeometry  # noqa: E402
from livesketch.io.geometry_npz import save_npz  # noqa: E402

_MEASURE = (
    "import resource, sys\n"
    "from livesketch.cli import main\n"
    "code = main(sys.argv[1:])\n"
    "sys.stderr.write('\\nPEAK %d\\n' % resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)\n"
    "sys.exit(code)\n"
)


def measure(args: list[str]) -> tuple[float, float]:
    """Peak RSS (MB) and seconds of ``livesketch ARGS`` in its own process."""
    env = {**os.environ, "QT_QPA_PLATFORM": "offscreen", "PYTHONPATH": str(ROOT)}
    t0 = time.perf_counter()
    done = subprocess.run([sys.executable, "-c", _MEASURE, *args], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=1800)
    seconds = time.perf_counter() - t0
    if done.returncode != 0:
        raise SystemExit(f"livesketch {' '.join(args)} failed:\n{done.stderr[-2000:]}")
    peak_kb = int(done.stderr.rsplit("PEAK ", 1)[1].split()[0])
    return peak_kb / 1024, seconds


def _svg(path: Path, ds: list[str]) -> None:
    body = "".join(f'<path d="{d}" fill="none" stroke="#000"/>' for d in ds)
    path.write_text('<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 1000 1000">'
                    f"{body}</svg>")


def _targets(path: Path, on: np.ndarray) -> None:
    picks = [on[0], on[len(on) // 2], on[-1]]
    path.write_text(json.dumps({"fps": 24, "points": [
        {"id": k, "rest": [float(x), float(y)],
         "track": [[float(x) + 2 * t, float(y) + t] for t in range(3)]}
        for k, (x, y) in enumerate(picks)]}))


def many_strokes(folder: Path, n: int) -> list[str]:
    starts = np.random.default_rng(0).uniform(0, 1000, (n, 2))
    _svg(folder / "s.svg", [f"M{x:.1f} {y:.1f} l3 2 l2 -1" for x, y in starts])
    _targets(folder / "t.json", starts)
    return ["deform", str(folder / "s.svg"), "--targets", str(folder / "t.json"), "--out",
            str(folder / "o.npz"), "--overwrite"]


def long_stroke(folder: Path, n: int) -> list[str]:
    pts = np.random.default_rng(2).uniform(50, 950, (n, 2))
    _svg(folder / "s.svg", ["M" + " L".join(f"{x:.1f} {y:.1f}" for x, y in pts)])
    _targets(folder / "t.json", pts)
    return ["deform", str(folder / "s.svg"), "--targets", str(folder / "t.json"), "--out",
            str(folder / "o.npz"), "--overwrite"]


def long_gif(folder: Path, width: int, frames: int = 1000) -> list[str]:
    t = np.linspace(0, 1, 40)
    rest = np.stack([30 + 150 * t, 50 + 20 * np.sin(5 * t)], axis=1)
    wiggle = 20 * np.sin(np.arange(frames) / 7.0)[:, None, None] * np.array([1.0, 0.5])
    g = AnimationGeometry(rest_points=rest, stroke_offsets=np.array([0, len(rest)]),
                          frames=rest[None] + wiggle, fps=24.0, width=240.0, height=180.0,
                          colors=["#d62728"], widths=np.array([4.0]))
    save_npz(dataclasses.replace(g), folder / "a.npz")
    return ["export", str(folder / "a.npz"), str(folder / "a.gif"), "--width", str(width),
            "--overwrite", "--quiet"]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="smaller sizes")
    quick = parser.parse_args().quick
    series = [
        ("deform: strokes", many_strokes,
         [1000, 4000] if quick else [2500, 5000, 10000, 20000]),
        ("deform: points per stroke", long_stroke,
         [2000, 8000] if quick else [2500, 5000, 10000, 20000]),
        ("export 1000-frame GIF: width px", long_gif,
         [320, 640] if quick else [320, 640, 1280, 2560]),
    ]
    rows = []
    for name, make, sizes in series:
        previous = None
        for size in sizes:
            with tempfile.TemporaryDirectory() as tmp:
                peak, seconds = measure(make(Path(tmp), size))
            # raster memory goes with the pixels (width squared), the rest with the count
            amount = size * size if "width" in name else size
            growth = "" if previous is None else (
                f"{(peak / previous[1]) / (amount / previous[0]):.2f}")
            rows.append((name, size, peak, seconds, growth))
            previous = (amount, peak)
    print(f"{'what':<34} {'size':>7} {'peak RSS MB':>12} {'seconds':>8} "
          f"{'growth/input growth':>20}")
    for name, size, peak, seconds, growth in rows:
        print(f"{name:<34} {size:>7} {peak:>12.0f} {seconds:>8.1f} {growth:>20}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
