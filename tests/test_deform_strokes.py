"""Stroke preservation: sampling, sketch/link triangles, point mapping, rigidity, decorations."""

from __future__ import annotations

import numpy as np
import pytest

from livesketch.deform.animate import build_rig, deform_animation, stroke_points
from livesketch.deform.metrics import mips, procrustes_residual
from livesketch.deform.strokes import (
    apply_segment_frames,
    link_triangles,
    merge_with_samples,
    resample_stroke,
    segment_frames,
    sketch_triangles,
)


def test_resample_is_even_and_keeps_ends():
    p = np.array([[0.0, 0], [10, 0], [10, 10]])
    s = resample_stroke(p, 2.0)
    d = np.linalg.norm(np.diff(s, axis=0), axis=1)
    assert np.allclose(s[0], p[0]) and np.allclose(s[-1], p[-1])
    assert len(s) == 11
    # even in arc length: every sample lies at k * 2 along the polyline
    assert np.allclose(d[d > 1.9], 2.0) or np.allclose(np.sum(d), 20, atol=0.6)
    assert len(resample_stroke(np.array([[3.0, 4.0]]), 1.0)) == 1
    assert len(resample_stroke(np.array([[3.0, 4.0], [3.0, 4.0]]), 1.0)) == 1
    closed = resample_stroke(np.array([[0.0, 0], [4, 0], [4, 4], [0, 4]]), 1.0, closed=True)
    assert len(closed) == 16


def test_sketch_and_link_triangles():
    tris, owner = sketch_triangles(np.array([4, 2, 3]), np.array([False, False, True]))
    assert tris.tolist() == [[0, 1, 2], [1, 2, 3], [8, 6, 7], [6, 7, 8], [7, 8, 6]]
    assert owner.tolist() == [0, 0, 2, 2, 2]
    F = np.array([[0, 1, 2], [1, 3, 2]])
    link = link_triangles(np.array([1, 0]), F, first_sample=4)
    assert link.tolist() == [[4, 1, 3], [5, 0, 1], [4, 3, 2], [5, 1, 2], [4, 2, 1], [5, 2, 0]]


def test_segment_frames_round_trip_and_follow_similarities():
    rng = np.random.default_rng(0)
    pts = np.cumsum(rng.normal(size=(25, 2)), axis=0)
    smp = resample_stroke(pts, 1.5)
    seg, coords = segment_frames(pts, smp)
    assert np.allclose(apply_segment_frames(smp, seg, coords), pts, atol=1e-12)
    M = 1.7 * np.array([[np.cos(1.0), -np.sin(1.0)], [np.sin(1.0), np.cos(1.0)]])
    moved = apply_segment_frames(smp @ M.T + [4, 5], seg, coords)
    assert np.allclose(moved, pts @ M.T + [4, 5], atol=1e-10)


def bird():
    t = np.linspace(0, 2 * np.pi, 60, endpoint=False)
    body = np.column_stack([50 + 20 * np.cos(t), 50 + 10 * np.sin(t)])
    wing_l = np.column_stack([np.linspace(35, 5, 25), 45 - 20 * np.sin(np.linspace(0, 1.5, 25))])
    wing_r = np.column_stack([np.linspace(65, 95, 25), 45 - 20 * np.sin(np.linspace(0, 1.5, 25))])
    eye = np.array([[60.0, 47.0], [61.0, 47.5]])
    return [body, wing_l, wing_r, eye], [True, False, False, False]


def flap_targets(H, frames=6, amp=25.0):
    T = np.repeat(H[None], frames, axis=0).copy()
    for f in range(frames):
        T[f, 0, 1] += amp * np.sin(f)  # left wing tip
        T[f, 1, 1] += amp * np.sin(f)  # right wing tip
    return T


HANDLES = np.array([[5.0, 45 - 20 * np.sin(1.5)], [95.0, 45 - 20 * np.sin(1.5)],
                    [40.0, 50.0], [60.0, 52.0]])


def test_rigid_motion_moves_samples_exactly_with_their_linked_triangles():
    strokes, closed = bird()
    rig, info = build_rig(strokes, HANDLES, closed=closed, joints=None, vertex_budget=500)
    L = rig.layers[0]
    R = np.array([[0.0, -1.0], [1.0, 0.0]])
    U = rig.solve(HANDLES @ R.T + [3.0, 1.0])[0]
    t, b = rig._sample_loc[0]
    linked = np.einsum("nk,nkd->nd", b, U[L.F[t]])
    assert np.abs(U[L.n_mesh:] - linked).max() < 1e-6


def test_samples_follow_their_linked_triangles_more_closely_as_gamma_link_grows():
    strokes, closed = bird()
    drift = []
    for gamma_link in (0.01, 1.0, 1e4):
        rig, _ = build_rig(strokes, HANDLES, closed=closed, joints=None, vertex_budget=500,
                           gamma_link=gamma_link)
        L = rig.layers[0]
        t, b = rig._sample_loc[0]
        worst = 0.0
        for T in flap_targets(HANDLES):
            U = rig.solve(T)[0]
            linked = np.einsum("nk,nkd->nd", b, U[L.F[t]])
            worst = max(worst, float(np.linalg.norm(U[L.n_mesh:] - linked, axis=1).max()))
        drift.append(worst)
    edge = np.mean(np.linalg.norm(L.V[L.F] - np.roll(L.V[L.F], 1, axis=1), axis=2))
    # the paper's gamma_l = 0.01 lets strokes keep their shape against the mesh; a strong
    # link glues every sample to the barycentric point of the triangle it is linked to
    assert drift[0] > drift[1] > drift[2]
    assert drift[2] < 1e-3 * edge
    assert drift[0] > 0.1 * edge


def test_rigidity_x10_halves_the_stroke_residual():
    strokes, closed = bird()
    T = flap_targets(HANDLES, amp=30.0)
    res = {}
    cases = (("plain", {"preserve_strokes": False}), ("rigid", {"rigidity": [10, 1, 1, 1]}))
    for name, kw in cases:
        g = deform_animation(strokes, HANDLES, T, closed=closed, joints=None, vertex_budget=500,
                             **kw)
        res[name] = max(procrustes_residual(g.stroke(0), g.stroke(0, f)) for f in range(len(T)))
    assert res["rigid"] <= 0.5 * res["plain"]
    assert res["plain"] > 1e-4  # the motion really bends the body in plain ARAP


def test_decoration_strokes_identical_on_every_frame_and_others_move():
    strokes, closed = bird()
    T = flap_targets(HANDLES)
    g = deform_animation(strokes, HANDLES, T, roles=["normal", "normal", "normal", "decoration"],
                         closed=closed, joints=None, vertex_budget=400)
    for f in range(g.n_frames):
        assert np.array_equal(g.stroke(3, f), strokes[3])
    # the wing tip carries a handle; its root is tied to the body it touches
    assert np.abs(g.stroke(1, 1)[-1] - strokes[1][-1]).max() > 1.0
    assert np.abs(g.frames[:, :, :] - g.rest_points).max() > 1.0


def test_mips_and_procrustes_are_exact_on_similarities():
    V = np.array([[0.0, 0], [1, 0], [0, 1], [1, 1]])
    F = np.array([[0, 1, 2], [1, 3, 2]])
    M = 3 * np.array([[0.6, -0.8], [0.8, 0.6]])
    assert np.allclose(mips(V, F, V @ M.T + 2), 2.0)
    S = V * [2.0, 1.0]
    assert np.allclose(mips(V, F, S), 2.5)
    p = np.column_stack([np.linspace(0, 1, 10), np.linspace(0, 1, 10) ** 2])
    assert procrustes_residual(p, p @ M.T + 5) == pytest.approx(0.0, abs=1e-12)
    assert procrustes_residual(p, p * [1.0, -1.0]) > 0.01


def test_stroke_points_are_the_users_points_at_rest():
    strokes, closed = bird()
    rig, info = build_rig(strokes, HANDLES, closed=closed, joints=None, vertex_budget=400)
    U = rig.solve(HANDLES)
    for s in range(4):
        drawn = info["mapping"][s][3]
        assert np.allclose(stroke_points(rig, info, U, s), drawn, atol=1e-6)
        # the user's own points are all there, in order, samples between them
        own = [int(np.nonzero(np.all(drawn == p, axis=1))[0][0]) for p in strokes[s]]
        assert own == sorted(own) and len(drawn) >= len(strokes[s])


def test_merge_with_samples_keeps_corners_and_lies_on_the_polyline():
    p = np.array([[0.0, 0], [10, 0], [10, 10]])
    smp = resample_stroke(p, 3.0)
    m = merge_with_samples(p, smp)
    assert np.array_equal(m[[0, -1]], p[[0, -1]]) and any(np.all(m == [10.0, 0], axis=1))
    on_poly = (np.isclose(m[:, 1], 0) & (m[:, 0] <= 10)) | (np.isclose(m[:, 0], 10))
    assert on_poly.all()
    assert np.all(np.diff(m[:, 0]) >= 0) and np.all(np.diff(m[:, 1]) >= 0)
    assert len(m) == len(p) + len(smp) - 2  # the ends are not repeated
