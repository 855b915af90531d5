"""Rigidity strokes: coarse sketch triangles, the paper's energy at 1, a folding outline."""

from __future__ import annotations

import numpy as np
import pytest

from livesketch.core.errors import DeformError
from livesketch.deform.arap import ArapSystem
from livesketch.deform.locate import nearest_in_mesh
from livesketch.deform.mesh import build_mesh
from livesketch.deform.metrics import procrustes_residual
from livesketch.deform.rig import precompute
from livesketch.deform.strokes import coarse_sketch_triangles


def test_coarse_sketch_triangles_span_every_power_of_two_scale():
    tris, owner, span = coarse_sketch_triangles(np.array([5, 9]), np.array([False, True]))
    # open stroke of 5: only d = 2 fits (2d <= k - 1); closed stroke of 9 (samples 5..13):
    # d = 2 and d = 4 (2d < k), nine triangles each, wrapping around
    i = np.arange(9)
    expect = [[0, 2, 4]]
    expect += (np.column_stack([i, (i + 2) % 9, (i + 4) % 9]) + 5).tolist()
    expect += (np.column_stack([i, (i + 4) % 9, (i + 8) % 9]) + 5).tolist()
    assert tris.tolist() == expect
    assert owner.tolist() == [0] + [1] * 18
    assert span.tolist() == [2] + [2] * 9 + [4] * 9
    none = coarse_sketch_triangles(np.array([4, 1]), np.array([False, False]))
    assert [len(a) for a in none] == [0, 0, 0]


@pytest.mark.parametrize("k", [5, 6, 12, 13, 24, 48, 49])
def test_coarse_triangles_of_a_closed_stroke_are_each_there_once(k):
    # at k = 3d the triangles (i, i + d, i + 2d) of i, i + d and i + 2d are one triangle
    tris, _, span = coarse_sketch_triangles(np.array([k]), np.array([True]))
    assert len({tuple(sorted(t)) for t in tris.tolist()}) == len(tris)
    d = 2
    while 2 * d < k:
        assert np.count_nonzero(span == d) == (d if 3 * d == k else k)
        d *= 2
    assert set(span.tolist()) == set(2 ** np.arange(1, d.bit_length() - 1))


def test_coarse_triangles_of_a_hairpin_are_left_out():
    # a stroke that doubles back: samples 0 and 4 nearly meet, so (0, 2, 4) would have an
    # edge 50 times shorter than the others
    P = np.array([[0.0, 0], [1, 0], [2, 0], [1, 0.04], [0, 0.04], [-1, 0.04], [-2, 0.04]])
    tris, _, span = coarse_sketch_triangles(np.array([7]), np.array([False]), points=P)
    assert [0, 2, 4] not in tris.tolist()
    assert [2, 4, 6] in tris.tolist()  # its edges are 2.0, 2.0 and 4.0 long
    assert set(span.tolist()) == {2}


def ring_drawing():
    t = np.linspace(0, 2 * np.pi, 80, endpoint=False)
    ring = np.column_stack([50 + 40 * np.cos(t), 50 + 25 * np.sin(t)])
    # handles inside the outline, three on each side of the fold line x = 50
    H = np.array([[25.0, 40], [25, 60], [40, 50], [60, 50], [75, 40], [75, 60]])
    V, F = build_mesh([ring], np.array([2.0]), vertex_budget=400, closed=[True], fill_points=H)
    return ring, H, V, F


def fold(H, angle):
    """Each half of the handles turned by ``angle`` about a pivot near the middle."""
    T = H.copy()
    for side, pivot in ((-1, np.array([45.0, 50])), (1, np.array([55.0, 50]))):
        sel = side * (H[:, 0] - 50) > 0
        a = side * angle
        R = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
        T[sel] = (H[sel] - pivot) @ R.T + pivot
    return T


def outline_residual(ring, H, V, F, rigidity=None):
    """Worst similarity-Procrustes residual of the outline over two fold angles."""
    if rigidity is None:  # plain ARAP: the outline rides on the mesh
        rig = precompute(V, F, H)
        t, b, _ = nearest_in_mesh(V, F, ring)
        rest, now = ring, lambda U: np.einsum("nk,nkd->nd", b, U[F[t]])
    else:
        rig = precompute(V, F, H, strokes=[ring], closed=[True], rigidity=[rigidity])
        n = rig.layers[0].n_mesh
        rest, now = rig.layers[0].samples[0], lambda U: U[n:]
    return max(procrustes_residual(rest, now(rig.solve(fold(H, a))[0])) for a in (0.3, 0.6))


def test_rigidity_keeps_a_folding_outline_in_shape():
    ring, H, V, F = ring_drawing()
    plain = outline_residual(ring, H, V, F)
    res = {r: outline_residual(ring, H, V, F, r) for r in (1.0, 2.0, 10.0)}
    assert plain > 0.02  # the fold really bends the outline (0.053)
    assert res[1.0] > 0.5 * plain  # the paper's energy alone keeps it only locally (0.028)
    # With consecutive-sample triangles only, x2 left 0.67 of x1 and x10 0.19 (the chain
    # bends as a whole through small turns); the coarse triangles make it 0.19 and 0.025.
    assert res[2.0] <= 0.3 * res[1.0]
    assert res[10.0] <= 0.05 * res[1.0]
    assert res[10.0] <= 0.02 * plain


def test_rigidity_one_is_exactly_the_papers_energy():
    ring, H, V, F = ring_drawing()
    system = precompute(V, F, H, strokes=[ring], closed=[True]).tiers[0].system
    coarse_group = 3 + 1  # after mesh, links, the one stroke and the contact triangles
    assert system.weights[coarse_group] == 0.0
    assert np.count_nonzero(system.groups == 3) == 0  # one stroke: no contact triangles
    paper = system.groups <= 2  # the mesh (E0), the links and the stroke's sketch triangles
    assert np.count_nonzero(~paper) > 0  # the coarse triangles are in the pattern
    # Eq. 3 with the paper's weights written out (1, gamma_l = 0.01, gamma_s = 1) and every
    # triangle at its plain Igarashi weight, not the rig's own weights
    eq3 = ArapSystem(system.X, system.tris[paper], system.groups[paper], [1.0, 0.01, 1.0],
                     system.C)
    T = fold(H, 0.5)
    U = system.solve(T)
    assert np.abs(U - eq3.solve(T)).max() <= 1e-9 * np.ptp(V)
    assert system.energy(U) == pytest.approx(eq3.energy(U), rel=1e-12)


def test_group_weights_may_be_zero_but_not_negative():
    ring, H, V, F = ring_drawing()
    system = precompute(V, F, H, strokes=[ring], closed=[True]).tiers[0].system
    w = system.weights.copy()
    w[-1] = -1.0
    with pytest.raises(DeformError, match=">= 0"):
        system.set_weights(w)


def test_a_rigid_stroke_keeps_the_exact_invariances():
    ring, H, V, F = ring_drawing()
    rig = precompute(V, F, H, strokes=[ring], closed=[True], rigidity=[10.0])
    X = rig._X[0]
    scale = float(np.ptp(V))
    assert np.abs(rig.solve(H)[0] - X).max() <= 1e-9 * scale  # rest gives rest
    a = 0.7
    R = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    U = rig.solve(H @ R.T + [5.0, -3.0])[0]
    assert np.abs(U - (X @ R.T + [5.0, -3.0])).max() <= 1e-6 * scale
    U1 = rig.solve(1.6 * H @ R.T + [2.0, 1.0], step1_only=True)[0]  # step 1: any similarity
    assert np.abs(U1 - (1.6 * X @ R.T + [2.0, 1.0])).max() <= 1e-6 * scale


def test_slider_stays_exact_with_the_coarse_groups():
    # an open wave (coarse triangles), a closed ring (coarse triangles wrapping around) and
    # a tick of three samples (no coarse triangle, its coarse group empty)
    x = np.linspace(0, 120, 40)
    wave = np.column_stack([x, 15 * np.sin(x / 20)])
    t = np.linspace(0, 2 * np.pi, 60, endpoint=False)
    ring = np.column_stack([60 + 25 * np.cos(t), 40 + 18 * np.sin(t)])
    tick = np.array([[100.0, 40.0], [104.0, 44.0], [108.0, 40.0]])
    strokes, closed = [wave, ring, tick], [False, True, False]
    # 700 vertices: the ring's inside is meshed too, and the tick keeps three samples
    V, F = build_mesh(strokes, np.full(3, 2.0), vertex_budget=700, closed=closed)
    H = np.array([wave[0], wave[-1], ring[15], wave[20], ring[40]])
    T = H + np.array([[0, 0], [10, -30], [-15, 20], [5, 5.0], [3, -8]])
    rig = precompute(V, F, H, strokes=strokes, closed=closed)
    system = rig.tiers[0].system
    coarse = [np.count_nonzero(system.groups == 3 + 3 + s) for s in range(3)]
    assert coarse[0] > 0 and coarse[1] >= len(rig.layers[0].samples[1]) and coarse[2] == 0
    factor = system._K1f

    def same_as_fresh(r):
        rig.set_rigidity(r)
        assert system._update is not None  # a low-rank update, not a re-factorisation
        fresh = precompute(V, F, H, strokes=strokes, closed=closed, rigidity=r)
        for step1 in (True, False):
            U, W = rig.solve(T, step1_only=step1)[0], fresh.solve(T, step1_only=step1)[0]
            assert np.abs(U - W).max() <= 1e-9

    rig.prepare_rigidity([2])  # the tick
    for v in (2.0, 10.0, 5.0):
        same_as_fresh([1.0, 1.0, v])
    rig.prepare_rigidity([1])  # the ring, with the tick still at 5
    for v in (2.0, 10.0, 3.0):
        same_as_fresh([1.0, v, 5.0])
    rig.prepare_rigidity([0, 1])  # two strokes at once
    for v in (2.0, 10.0, 1.5):
        same_as_fresh([v, 11.0 - v, 5.0])
    same_as_fresh([4.0, 6.0, 8.0])  # all three, not prepared together
    assert system._K1f is factor  # every event above kept the first factors
    rig.refactor()
    assert system._update is None
    same_as_fresh([1.0, 1.0, 1.0])  # back to the paper's energy from the new factors
