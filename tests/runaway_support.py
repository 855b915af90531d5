"""Drawings that used to run away, and a way to run a command under a memory cap."""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]


def write_svg(path: Path, paths_d: list[str], size: float = 1000.0) -> Path:
    body = "".join(f'<path d="{d}" fill="none" stroke="#000"/>' for d in paths_d)
    path.write_text(f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {size:g} '
                    f'{size:g}">{body}</svg>')
    return path


def polyline_d(points: np.ndarray) -> str:
    return "M" + " L".join(f"{x:.1f} {y:.1f}" for x, y in points)


def many_small_paths(folder: Path, n: int = 20_000, seed: int = 0) -> tuple[Path, Path]:
    """``n`` three-point paths scattered over a 1000 x 1000 drawing, and targets."""
    rng = np.random.default_rng(seed)
    starts = rng.uniform(0, 1000, (n, 2))
    svg = write_svg(folder / f"many{n}.svg",
                    [f"M{x:.1f} {y:.1f} l3 2 l2 -1" for x, y in starts])
    return svg, write_targets(folder / f"many{n}.json", starts)


def one_long_path(folder: Path, n: int = 20_000, seed: int = 2) -> tuple[Path, Path]:
    """One path through ``n`` random points of the drawing (a scribble of long jumps)."""
    pts = np.random.default_rng(seed).uniform(50, 950, (n, 2))
    svg = write_svg(folder / f"long{n}.svg", [polyline_d(pts)])
    return svg, write_targets(folder / f"long{n}.json", pts)


def write_targets(path: Path, on_drawing: np.ndarray, frames: int = 3) -> Path:
    picks = [on_drawing[0], on_drawing[len(on_drawing) // 2], on_drawing[-1]]
    doc = {"fps": 24, "points": [
        {"id": k, "rest": [float(x), float(y)],
         "track": [[float(x) + 2 * t, float(y) + t] for t in range(frames)]}
        for k, (x, y) in enumerate(picks)]}
    path.write_text(json.dumps(doc))
    return path


def run_capped(args: list[str], cap_bytes: int, timeout: float) -> tuple[int, float, int, str]:
    """Run ``python -m livesketch ARGS`` with its address space capped at ``cap_bytes``.

    Returns
    -------
    (returncode, seconds, peak RSS in bytes, stderr)
    """

    def cap() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (cap_bytes, cap_bytes))

    env = {**os.environ, "QT_QPA_PLATFORM": "offscreen", "PYTHONPATH": str(REPO)}
    t0 = time.perf_counter()
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    done = subprocess.run([sys.executable, "-m", "livesketch", *args], cwd=REPO, env=env,
                          preexec_fn=cap, capture_output=True, text=True, timeout=timeout)
    seconds = time.perf_counter() - t0
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    # ru_maxrss of the children is the largest of them all so far: only a new maximum
    # is this child's own
    return done.returncode, seconds, max(peak, before) * 1024, done.stderr
