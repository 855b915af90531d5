"""Moving a control point's rest position on a built rig: exact, no drift, clear errors."""

from __future__ import annotations

import numpy as np
import pytest

from livesketch.core.errors import DeformError
from livesketch.deform.animate import build_rig
from livesketch.deform.layers import LayeredRig
from livesketch.deform.mesh import build_mesh
from livesketch.deform.rig import precompute

BODY = np.column_stack([np.linspace(0, 100, 40), 50 + 5 * np.sin(np.linspace(0, 3, 40))])
LEG = np.column_stack([60 + 3 * np.sin(np.linspace(0, 3, 30)), np.linspace(40, 120, 30)])
H = np.array([[0.0, 50.0], [100.0, 50 + 5 * np.sin(3)], [62.0, 100.0], [60.0, 120.0]])
T = H + np.array([[0.0, 0.0], [5.0, 10.0], [10.0, -3.0], [25.0, -10.0]])


@pytest.fixture(scope="module")
def built():
    return build_rig([BODY, LEG], H, layers=[0, 1], vertex_budget=500)


def fresh(built):
    """A new rig on the same meshes and joints (the moves must not leak between tests)."""
    rig, info = built
    return LayeredRig(rig.layers, H, joints=info["joints"], rigidity=rig.rigidity)


def rel_err(A, B) -> float:
    return max(float(np.abs(a - b).max() / np.abs(b).max()) for a, b in zip(A, B, strict=True))


def point_in(rig, h, rng):
    """A random point inside a random triangle of handle ``h``'s layer mesh."""
    L = rig.layers[rig.anchors[h].layer]
    t = rng.integers(0, len(L.F))
    return rng.dirichlet([2.0, 2.0, 2.0]) @ L.V[L.F[t]]


def test_twenty_moves_match_a_rebuild_every_time(built):
    rig = fresh(built)
    rng = np.random.default_rng(1)
    rest = H.copy()
    for _ in range(20):
        h = int(rng.integers(0, len(H)))
        while True:
            p = point_in(rig, h, rng)
            try:
                rig.move_handle(h, p)
                break
            except DeformError as exc:  # in the overlap: a rebuild puts it on the leg
                assert "must be rebuilt" in str(exc)
                np.testing.assert_array_equal(rig.handles, rest)
        rest[h] = p
        ref = LayeredRig(rig.layers, rest, joints=built[1]["joints"], rigidity=rig.rigidity)
        assert rel_err(rig.solve(T), ref.solve(T)) < 1e-8
        assert rel_err(rig.solve(T, step1_only=True), ref.solve(T, step1_only=True)) < 1e-8
    np.testing.assert_array_equal(rig.handles, rest)
    # the handles still land exactly on their targets and the joint holds
    U = rig.solve(T)
    assert np.abs(rig.handle_positions(U) - T).max() < 1e-8
    assert rig.joint_gaps(U).max() < 1e-9


def test_moved_rig_reproduces_rest_and_rigid_motions(built):
    rig = fresh(built)
    rng = np.random.default_rng(2)
    for h in (1, 3):
        rig.move_handle(h, point_in(rig, h, rng))
    rest = rig.solve(rig.handles)
    for U, X in zip(rest, rig._X, strict=True):
        np.testing.assert_allclose(U, X, atol=1e-8)
    a = 0.7
    R = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    shift = np.array([13.0, -4.0])
    U = rig.solve(rig.handles @ R.T + shift)
    for Ul, X in zip(U, rig._X, strict=True):
        np.testing.assert_allclose(Ul, X @ R.T + shift, atol=1e-7)


def test_moves_combine_with_a_rigidity_slider(built):
    rig = fresh(built)
    rng = np.random.default_rng(3)
    rig.prepare_rigidity([1])
    r = rig.rigidity.copy()
    r[1] = 7.0
    rig.set_rigidity(r)  # low-rank slider update in place
    p = point_in(rig, 2, rng)
    rig.move_handle(2, p)
    r[1] = 4.0
    rig.set_rigidity(r)  # and a slider step after the move
    rest = H.copy()
    rest[2] = p
    ref = LayeredRig(rig.layers, rest, joints=built[1]["joints"], rigidity=r)
    assert rel_err(rig.solve(T), ref.solve(T)) < 1e-8
    rig.refactor()  # fresh factors keep the moved handle
    assert rel_err(rig.solve(T), ref.solve(T)) < 1e-8


def test_move_outside_the_mesh_raises_and_changes_nothing(built):
    rig = fresh(built)
    before = rig.solve(T)
    outside = np.array([300.0, 300.0])
    with pytest.raises(DeformError) as moved:
        rig.move_handle(0, outside)
    rest = H.copy()
    rest[0] = outside
    with pytest.raises(DeformError) as rebuilt:
        LayeredRig(rig.layers, rest, joints=built[1]["joints"])
    assert str(moved.value) == str(rebuilt.value)
    assert "outside" in str(moved.value) and "(300.0, 300.0)" in str(moved.value)
    np.testing.assert_array_equal(rig.handles, H)
    for a, b in zip(rig.solve(T), before, strict=True):
        np.testing.assert_array_equal(a, b)


def test_move_onto_another_handle_raises_and_changes_nothing(built):
    rig = fresh(built)
    before = rig.solve(T)
    with pytest.raises(DeformError, match="over-constrain"):
        rig.move_handle(0, H[1])
    np.testing.assert_array_equal(rig.handles, H)
    for a, b in zip(rig.solve(T), before, strict=True):
        np.testing.assert_array_equal(a, b)


def test_move_into_a_hole_gives_the_precompute_message():
    t = np.linspace(0, 2 * np.pi, 80, endpoint=False)
    ring = np.column_stack([50 + 40 * np.cos(t), 50 + 40 * np.sin(t)])
    # holes only on request now (by default the ring's inside is meshed)
    V, F = build_mesh([ring], [2.0], 300, closed=[True], max_fill_area=300.0)
    handles = np.array([[90.0, 50.0], [10.0, 50.0]])
    rig = precompute(V, F, handles)
    centre = np.array([50.0, 50.0])
    with pytest.raises(DeformError) as rebuilt:
        precompute(V, F, np.array([[90.0, 50.0], centre]))
    with pytest.raises(DeformError) as moved:
        rig.move_handle(1, centre)
    assert "hole" in str(moved.value)
    assert str(moved.value) == str(rebuilt.value)
    np.testing.assert_array_equal(rig.handles, handles)


def test_bad_index_and_position():
    V = np.array([[0.0, 0.0], [10.0, 0.0], [0.0, 10.0], [10.0, 10.0]])
    F = np.array([[0, 1, 2], [1, 3, 2]])
    rig = precompute(V, F, np.array([[1.0, 1.0], [9.0, 9.0]]))
    with pytest.raises(DeformError, match="no control point 5"):
        rig.move_handle(5, [2.0, 2.0])
    with pytest.raises(DeformError, match="finite"):
        rig.move_handle(0, [np.nan, 2.0])
    # one handle moved across the diagonal into the other triangle, exactly as built there
    rig.move_handle(0, [8.0, 3.0])
    ref = precompute(V, F, np.array([[8.0, 3.0], [9.0, 9.0]]))
    D = np.array([[7.0, 4.0], [12.0, 8.0]])
    np.testing.assert_allclose(rig.solve(D)[0], ref.solve(D)[0], rtol=1e-10, atol=1e-10)


# the joint is a row shared by both layers in one system, whether the leg has two control
# points, one, or none (it is then held by the joint and the overlap links alone)
@pytest.mark.parametrize("pick", [[0, 1, 2, 3], [0, 1, 3], [0, 1]])
def test_moved_joint_matches_a_rebuild(built, pick):
    rig0, info = built
    joints = [(a, b, np.asarray(p, dtype=np.float64)) for a, b, p in info["joints"]]
    handles, targets = H[pick], T[pick]
    rig = LayeredRig(rig0.layers, handles, joints=joints)
    assert len(rig.tiers) == 1 and ("pair", 0) in rig.tiers[0].rows
    (a, b, p0), = joints
    for step in ([1.5, -1.0], [-1.0, 2.0], [0.5, 0.5]):
        p = p0 + np.array(step)
        rig.move_joint(0, p)
        ref = LayeredRig(rig0.layers, handles, joints=[(a, b, p)])
        assert rel_err(rig.solve(targets), ref.solve(targets)) < 1e-8
        U = rig.solve(targets)
        assert rig.joint_gaps(U).max() < 1e-9
    with pytest.raises(DeformError, match="joint 0 at .* is not inside layer"):
        rig.move_joint(0, [0.0, 50.0])  # on the body, off the leg
    np.testing.assert_array_equal(rig.joint_points[0], p)
    assert rel_err(rig.solve(targets), ref.solve(targets)) < 1e-8
