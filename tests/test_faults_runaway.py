"""Runaway work: modest drawings deform in bounded memory and time, and what cannot fit
is refused in words."""

from __future__ import annotations

import numpy as np
import pytest
from runaway_support import many_small_paths, one_long_path, run_capped

from livesketch.core.errors import DeformError

GB = 2**30


@pytest.mark.parametrize("make, seconds", [(many_small_paths, 120), (one_long_path, 60)],
                         ids=["20000 small paths", "one 20000-point path"])
def test_deform_of_a_modest_drawing_stays_within_1_5_gb(tmp_path, make, seconds):
    svg, targets = make(tmp_path)
    code, took, peak, err = run_capped(
        ["deform", str(svg), "--targets", str(targets), "--out", str(tmp_path / "o.npz")],
        cap_bytes=6 * GB, timeout=600)
    assert code == 0, err[-800:]
    assert took < seconds
    assert peak < 1.5 * GB


def test_a_5000_point_scribble_deforms_in_seconds(tmp_path):
    import time

    from livesketch.deform import deform_animation

    pts = np.random.default_rng(2).uniform(50, 950, (5000, 2))
    rest = pts[[0, 2500, 4999]]
    targets = rest[None] + np.arange(3)[:, None, None] * np.array([2.0, 1.0])
    t0 = time.perf_counter()
    g = deform_animation([pts], rest, targets)
    assert time.perf_counter() - t0 < 30
    assert g.frames.shape[0] == 3 and np.isfinite(g.frames).all()
    # the drawing still follows its control points
    assert np.abs(g.frames[2, 0] - (pts[0] + [4.0, 2.0])).max() < 5.0


def test_tiny_strokes_ride_the_mesh_and_still_follow_a_rigid_motion():
    from livesketch.deform import deform_animation

    rng = np.random.default_rng(5)
    starts = rng.uniform(0, 300, (400, 2))
    strokes = [s + np.array([[0.0, 0.0], [1.5, 1.0]]) for s in starts]
    rest = np.array([[0.0, 0.0], [300.0, 0.0], [0.0, 300.0]])
    strokes += [rest[[0, 1]], rest[[0, 2]]]  # long strokes reach the handles
    shift = np.array([25.0, -10.0])
    g = deform_animation(strokes, rest, np.stack([rest, rest + shift]))
    assert np.abs(g.frames[1] - (g.rest_points + shift)).max() < 1e-6


def test_an_animation_too_large_for_memory_is_refused_in_words():
    from livesketch.deform.simplify import check_output_size

    check_output_size(100_000, 100)
    with pytest.raises(DeformError, match=r"GB\); at most 2 GB"):
        check_output_size(2_000_000, 1000)
