"""Two-step ARAP: exact invariances, exact constraints, optimality, degenerate and bad input."""

from __future__ import annotations

import numpy as np
import pytest

from livesketch.core.errors import DeformError
from livesketch.deform.mesh import build_mesh
from livesketch.deform.rig import precompute, solve


def rot(theta):
    return np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]])


@pytest.fixture(scope="module")
def drawing():
    x = np.linspace(0, 120, 40)
    strokes = [
        np.column_stack([x, 15 * np.sin(x / 20)]),
        np.column_stack([60 + 25 * np.cos(np.linspace(0, 3, 30)),
                         30 + 25 * np.sin(np.linspace(0, 3, 30))]),
    ]
    V, F = build_mesh(strokes, np.full(2, 2.0), vertex_budget=500)
    # handles inside triangles, not on vertices: on the strokes
    H = np.array([strokes[0][0], strokes[0][-1], strokes[1][15], strokes[0][20]])
    return strokes, V, F, H


@pytest.fixture(scope="module", params=["plain", "strokes"])
def rig(request, drawing):
    strokes, V, F, H = drawing
    return precompute(V, F, H, strokes=strokes if request.param == "strokes" else None)


def size(V):
    return float(np.max(V.max(0) - V.min(0)))


def test_rigid_motion_of_all_handles_reproduces_it_exactly(rig, drawing):
    _, V, _, H = drawing
    X = rig.solve(H)[0]
    X0 = rig._X[0]
    assert np.abs(X - X0).max() <= 1e-6 * size(V)  # rest targets give the rest mesh
    for theta, shift in ((0.7, (13.0, -4.0)), (-2.5, (0.0, 250.0)), (np.pi, (-40.0, 2.0))):
        R = rot(theta)
        U = rig.solve(H @ R.T + shift)[0]
        assert np.abs(U - (X0 @ R.T + shift)).max() <= 1e-6 * size(V)


def test_step1_alone_reproduces_any_similarity(rig, drawing):
    _, V, _, H = drawing
    X0 = rig._X[0]
    for s, theta, shift in ((2.0, 0.3, (5.0, 5.0)), (0.4, -1.2, (-30.0, 8.0))):
        M = s * rot(theta)
        U1 = rig.solve(H @ M.T + shift, step1_only=True)[0]
        assert np.abs(U1 - (X0 @ M.T + shift)).max() <= 1e-6 * size(V) * max(s, 1)


def test_handles_met_exactly_anywhere_inside_triangles(rig, drawing):
    _, _, _, H = drawing
    T = H + np.array([[0, 0], [10, -30], [-15, 20], [5, 5.0]])
    U = rig.solve(T)
    assert np.abs(rig.handle_positions(U) - T).max() < 1e-8


def test_result_minimises_the_step2_energy_against_perturbations(rig, drawing):
    _, _, _, H = drawing
    T = H + np.array([[0, 0], [10, -30], [-15, 20], [5, 5.0]])
    system = rig.tiers[0].system
    U1 = rig.solve(T, step1_only=True)[0]
    U = rig.solve(T)[0]
    fitted = system._fit(U1)

    def energy(W):
        e = np.array([(0, 1), (1, 2), (2, 0)])
        cur = (W[system.tris[:, e[:, 1]]] - W[system.tris[:, e[:, 0]]]).reshape(-1, 2)
        return float(np.sum(np.repeat(system._tri_w, 3)[:, None] * (cur - fitted) ** 2))

    rng = np.random.default_rng(1)
    C = system.C.toarray()
    # perturbations that keep the constraints: project out the constrained directions
    Q, _ = np.linalg.qr(C.T)
    e0 = energy(U)
    for _ in range(5):
        d = rng.normal(size=U.shape) * 0.5
        d -= Q @ (Q.T @ d)
        assert np.abs(C @ d).max() < 1e-9
        assert energy(U + d) > e0
    # and the refitted ARAP energy of the result is below that of perturbed results
    assert system.energy(U) < system.energy(U + 0.5 * rng.normal(size=U.shape))


def test_no_handle_gives_rest_one_handle_translates(drawing):
    strokes, V, F, H = drawing
    rig0 = precompute(V, F, np.zeros((0, 2)), strokes=strokes)
    assert np.array_equal(solve(rig0, np.zeros((0, 2))), V)
    rig1 = precompute(V, F, H[:1], strokes=strokes)
    U = solve(rig1, H[:1] + [7.0, -3.0])
    assert np.allclose(U, V + [7.0, -3.0], atol=1e-12)


def test_handle_outside_every_mesh_is_named(drawing):
    _, V, F, H = drawing
    bad = np.vstack([H[:2], [[500.0, 500.0]]])
    with pytest.raises(DeformError, match=r"control point 2 at \(500.0, 500.0\) lies outside"):
        precompute(V, F, bad)


def test_coincident_handles_are_refused(drawing):
    _, V, F, H = drawing
    with pytest.raises(DeformError, match="over-constrain"):
        precompute(V, F, np.vstack([H[:2], H[1:2]]))


def test_bad_targets_are_clear_errors(drawing):
    strokes, V, F, H = drawing
    rig = precompute(V, F, H, strokes=strokes)
    T = H.copy()
    T[2, 1] = np.nan
    with pytest.raises(DeformError, match="not finite.*2"):
        rig.solve(T)
    with pytest.raises(DeformError, match="expected targets for 4 control points"):
        rig.solve(H[:3])
    with pytest.raises(DeformError, match="rigidity"):
        rig.set_rigidity([0.5, 1.0])
    with pytest.raises(DeformError, match="finite"):
        precompute(V, F, np.array([[np.nan, 0.0], [1.0, 1.0]]))


def test_rigidity_reweight_equals_a_fresh_precompute(drawing):
    strokes, V, F, H = drawing
    T = H + np.array([[0, 0], [10, -30], [-15, 20], [5, 5.0]])
    rig = precompute(V, F, H, strokes=strokes)
    rig.set_rigidity([10.0, 1.0])
    fresh = precompute(V, F, H, strokes=strokes, rigidity=[10.0, 1.0])
    assert np.allclose(rig.solve(T)[0], fresh.solve(T)[0], atol=1e-9)
    plain = precompute(V, F, H, strokes=strokes)
    assert not np.allclose(plain.solve(T)[0], fresh.solve(T)[0], atol=1e-3)


def test_slider_drag_low_rank_updates_match_full_refactors(drawing):
    strokes, V, F, H = drawing
    T = H + np.array([[0, 0], [10, -30], [-15, 20], [5, 5.0]])
    rig = precompute(V, F, H, strokes=strokes)
    for value in (2.0, 5.0, 10.0, 3.0):
        rig.set_rigidity([value, 1.0])  # low-rank path: only stroke 0's unknowns change
        assert rig.tiers[0].system._update is not None
        fresh = precompute(V, F, H, strokes=strokes, rigidity=[value, 1.0])
        assert np.allclose(rig.solve(T)[0], fresh.solve(T)[0], atol=1e-8)
        R = rot(0.4)
        U = rig.solve(H @ R.T + [2.0, 3.0])[0]
        assert np.abs(U - (rig._X[0] @ R.T + [2.0, 3.0])).max() <= 1e-6 * size(V)
    rig.refactor()
    assert rig.tiers[0].system._update is None
    assert np.allclose(rig.solve(T)[0], fresh.solve(T)[0], atol=1e-8)


def test_collinear_sketch_triangles_are_kept_coincident_ones_dropped():
    from livesketch.deform.arap import _degenerate

    P = np.array([[[0.0, 0], [1, 0], [2, 0]],  # three samples on a straight segment: kept
                  [[0.0, 0], [0, 0], [2, 0]],  # a repeated sample: no rest coordinates
                  [[0.0, 0], [1, 0], [0, 1]]])
    assert _degenerate(P).tolist() == [False, True, False]


def test_prepared_rigidity_slider_is_a_low_rank_update(drawing):
    strokes, V, F, H = drawing
    T = H + np.array([[0, 0], [10, -30], [-15, 20], [5, 5.0]])
    rig = precompute(V, F, H, strokes=strokes)
    system = rig.tiers[0].system
    rig.prepare_rigidity([1])
    # stroke 1's groups: its sketch triangles (2 + 1) and its coarse ones (3 + 2 + 1)
    assert list(system._prepared) == [(3, 6)]
    prep = system._prepared[(3, 6)]
    rig.set_rigidity([1.0, 7.0])
    assert system._prepared == {(3, 6): prep}  # nothing recomputed for the drag
    fresh = precompute(V, F, H, strokes=strokes, rigidity=[1.0, 7.0])
    assert np.allclose(rig.solve(T)[0], fresh.solve(T)[0], atol=1e-8)


def test_slider_on_a_second_stroke_keeps_the_first_without_refactoring(drawing):
    strokes, V, F, H = drawing
    T = H + np.array([[0, 0], [10, -30], [-15, 20], [5, 5.0]])
    rig = precompute(V, F, H, strokes=strokes)
    system = rig.tiers[0].system
    factor = system._K1f
    rig.prepare_rigidity([0])
    for value in (2.0, 6.0):
        rig.set_rigidity([value, 1.0])
    rig.prepare_rigidity([1])  # picks stroke 1 while stroke 0 is at 6
    assert (2, 3, 5, 6) in system._prepared
    for value in (3.0, 9.0):
        rig.set_rigidity([6.0, value])
        fresh = precompute(V, F, H, strokes=strokes, rigidity=[6.0, value])
        assert np.allclose(rig.solve(T)[0], fresh.solve(T)[0], atol=1e-8)
    assert system._K1f is factor  # every event was a low-rank update of the first factor


def test_slider_strokes_are_prepared_when_the_rig_is_built():
    from livesketch.deform.animate import build_rig

    t = np.linspace(0, 2 * np.pi, 40, endpoint=False)
    ring = np.column_stack([50 + 30 * np.cos(t), 50 + 20 * np.sin(t)])
    line = np.column_stack([np.linspace(10, 90, 20), np.full(20, 90.0)])
    H = np.array([[20.0, 50.0], [80.0, 50.0], [10.0, 90.0], [90.0, 90.0]])
    rig, _ = build_rig([ring, line], H, closed=[True, False], slider_strokes=[0],
                       vertex_budget=500)
    system = rig.tiers[0].system
    assert list(system._prepared) == [(2, 5)]
    prep = system._prepared[(2, 5)]
    rig.set_rigidity([4.0, 1.0])
    assert system._update is not None and system._prepared == {(2, 5): prep}


def test_step1_solves_by_quarter_turn_equal_direct_solves(drawing):
    strokes, V, F, H = drawing
    rig = precompute(V, F, H, strokes=strokes)
    system = rig.tiers[0].system
    direct = system._K1f.solve(system._C1t)
    assert np.allclose(system._Z1b, direct, atol=1e-12 * np.abs(direct).max())
    rig.prepare_rigidity([0])
    prep = next(iter(system._prepared.values()))
    E1 = np.zeros((2 * system.N, prep.I1.size))
    E1[prep.I1, np.arange(prep.I1.size)] = 1.0
    direct = system._K1f.solve(E1)
    assert np.allclose(prep.Y1, direct, atol=1e-12 * np.abs(direct).max())
