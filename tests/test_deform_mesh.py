"""Mesh of the dilated stroke region: budget, containment, holes, joined parts, real sketches."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from livesketch.core.errors import DeformError
from livesketch.deform.contours import iso_loops
from livesketch.deform.locate import locate
from livesketch.deform.mesh import build_mesh


def circle(cx, cy, r, n=80, closed=True):
    t = np.linspace(0, 2 * np.pi, n, endpoint=not closed)
    return np.column_stack([cx + r * np.cos(t), cy + r * np.sin(t)])


def components(V, F) -> int:
    A = sp.coo_matrix((np.ones(F.size), (F.ravel(), np.roll(F, 1, axis=1).ravel())),
                      shape=(len(V), len(V)))
    return connected_components(A, directed=False)[0]


def min_angle_deg(V, F) -> float:
    P = V[F]
    angles = []
    for k in range(3):
        a, b, c = P[:, k], P[:, (k + 1) % 3], P[:, (k + 2) % 3]
        u, v = b - a, c - a
        cos = np.einsum("ij,ij->i", u, v) / np.linalg.norm(u, axis=1) / np.linalg.norm(v, axis=1)
        angles.append(np.degrees(np.arccos(np.clip(cos, -1, 1))))
    return float(np.min(angles))


def test_iso_loops_of_a_disc_has_the_disc_area():
    yy, xx = np.mgrid[0:60, 0:60]
    field = (np.hypot(xx - 30, yy - 30) < 20).astype(float)
    (loop,) = iso_loops(field, 0.5)
    x, y = loop[:, 0], loop[:, 1]
    area = 0.5 * abs(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
    assert abs(area - np.pi * 400) / (np.pi * 400) < 0.02


def _sk_loops(field, level, connected):
    """scikit-image's closed contours of ``field`` padded as iso_loops pads it, in (x, y)."""
    from skimage import measure

    padded = np.pad(field, 1, constant_values=level - 1.0)
    loops = measure.find_contours(padded, level, fully_connected=connected)
    assert all(np.array_equal(c[0], c[-1]) for c in loops)  # every one closed
    return [c[:-1, ::-1] - 1.0 for c in loops]


def _loop_keys(loops):
    return sorted(tuple(map(tuple, np.round(np.unique(lp, axis=0), 9))) for lp in loops)


def test_iso_loops_match_scikit_image_contours_loop_by_loop():
    # Deformation may not import scikit-image (DESIGN.md), so iso_loops is its own
    # marching squares; it must trace the same closed loops through the same sub-pixel
    # crossings. On a 0/1 field every saddle centre equals the level, which iso_loops
    # resolves as scikit-image's default (low values connected).
    rng = np.random.default_rng(3)
    field = (rng.random((30, 40)) > 0.6).astype(float)
    ours = iso_loops(field, 0.5)
    assert len(ours) > 50
    assert _loop_keys(ours) == _loop_keys(_sk_loops(field, 0.5, "low"))
    for lp in ours:  # consecutive points are neighbours along the loop (one cell apart)
        step = np.abs(np.diff(np.vstack([lp, lp[:1]]), axis=0))
        assert step.max() <= 1.0 + 1e-12


@pytest.mark.parametrize("high, low, connected, count", [(0.9, 0.3, "high", 1),
                                                         (0.6, 0.1, "low", 2)])
def test_iso_loops_resolve_a_saddle_by_its_centre(high, low, connected, count):
    field = np.array([[high, low], [low, high]])  # centre above 0.5 joins the two highs
    ours = iso_loops(field, 0.5)
    assert len(ours) == count
    assert _loop_keys(ours) == _loop_keys(_sk_loops(field, 0.5, connected))


def test_mesh_contains_every_stroke_point_and_respects_budget():
    strokes = [
        np.column_stack([np.linspace(0, 100, 30), 20 * np.sin(np.linspace(0, 4, 30))]),  # open
        np.array([[20.0, -30], [80, 30]]),  # crosses the first
        np.array([[50.0, 40.0]]),  # a dot
    ]
    for budget in (300, 1500):
        V, F = build_mesh(strokes, np.full(3, 2.0), vertex_budget=budget)
        assert len(V) <= budget
        assert F.min() >= 0 and F.max() == len(V) - 1
        pts = np.vstack([s for s in strokes])
        tri, _ = locate(V, F, pts)
        assert np.all(tri >= 0)
        # counter-clockwise and quality (triangle's q30 allows slightly less at the boundary)
        P = V[F]
        e1, e2 = P[:, 1] - P[:, 0], P[:, 2] - P[:, 0]
        cross = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
        assert np.all(cross > 0)
        assert min_angle_deg(V, F) > 20.0


def test_disconnected_parts_are_joined_into_one_component():
    strokes = [circle(0, 0, 10, closed=False), circle(80, 0, 10, closed=False),
               np.array([[40.0, 60]])]
    V, F = build_mesh(strokes, np.full(3, 2.0), vertex_budget=800)
    assert components(V, F) == 1
    assert np.all(locate(V, F, np.vstack(strokes))[0] >= 0)


def test_small_enclosed_area_filled_large_kept_unless_it_holds_a_point():
    small = circle(0, 0, 4)
    big = circle(100, 0, 40)
    V, F = build_mesh([small, big], np.full(2, 1.0), vertex_budget=1500, radius=2.0,
                      max_fill_area=200.0)
    tri, _ = locate(V, F, np.array([[0.0, 0.0], [100.0, 0.0]]))
    assert tri[0] >= 0  # inside the small loop: filled
    assert tri[1] < 0  # centre of the big loop: kept as a hole
    V, F = build_mesh([small, big], np.full(2, 1.0), vertex_budget=1500, radius=2.0,
                      max_fill_area=200.0, fill_points=np.array([[110.0, 5.0]]))
    assert locate(V, F, np.array([[100.0, 0.0]]))[0][0] >= 0


def test_bad_input_is_a_clear_error():
    with pytest.raises(DeformError, match="no stroke points"):
        build_mesh([], None)
    with pytest.raises(DeformError, match="no stroke points"):
        build_mesh([np.array([[np.nan, 1.0]])], None)
    with pytest.raises(DeformError, match="budget"):
        build_mesh([circle(0, 0, 10)], None, vertex_budget=5)


def _svg_strokes(path):
    svgpathtools = pytest.importorskip("svgpathtools")
    paths, _attrs = svgpathtools.svg2paths(str(path))
    out = []
    for path_ in paths:
        for sub in path_.continuous_subpaths():
            if len(sub) == 0:
                continue
            t = np.linspace(0, 1, max(2, int(sub.length() / 1.5)))
            z = np.array([sub.point(v) for v in t])
            out.append(np.column_stack([z.real, z.imag]))
    return out


def test_every_shared_sketch_meshes_into_one_component():
    from conftest import shared_data_or_skip

    root = shared_data_or_skip("sketches")
    files = sorted(root.glob("*/*.svg")) + sorted(root.glob("quickdraw/svg/*.svg"))
    assert files
    for f in files:
        strokes = _svg_strokes(f)
        if not strokes:
            continue
        V, F = build_mesh(strokes, np.full(len(strokes), 2.0), vertex_budget=1200)
        assert 30 <= len(V) <= 1200, f.name
        assert components(V, F) == 1, f.name
        tri, _ = locate(V, F, np.vstack(strokes))
        assert np.all(tri >= 0), f.name
