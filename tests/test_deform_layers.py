"""Layers: one mesh each, automatic joints in overlaps, attachment, solve order, z-order."""

from __future__ import annotations

import numpy as np
import pytest

from livesketch.core.errors import DeformError
from livesketch.deform.animate import build_rig, deform_animation
from livesketch.deform.joints import auto_joints

BODY = np.column_stack([np.linspace(0, 100, 40), 50 + 5 * np.sin(np.linspace(0, 3, 40))])
LEG = np.column_stack([60 + 3 * np.sin(np.linspace(0, 3, 30)), np.linspace(40, 120, 30)])
DECO = np.array([[10.0, 10.0], [20.0, 12.0]])


def swing(H, frames=8):
    T = np.repeat(H[None], frames, axis=0).copy()
    for t in range(frames):
        T[t, -1] += [30 * np.sin(t / 2), -5 * (1 - np.cos(t / 2))]
        T[t, 1] += [0, 10 * np.sin(t / 3)]
    return T


def test_auto_joint_at_the_centre_of_the_overlap():
    rig, info = build_rig([BODY, LEG], np.zeros((0, 2)), layers=[0, 1], vertex_budget=600)
    (a, b, p), = info["joints"]
    assert (a, b) == (0, 1)
    # the overlap is the crossing of a horizontal and a vertical band near (60, 52)
    assert abs(p[0] - 60.0) < 3.0 and abs(p[1] - 52.0) < 4.0


def test_no_joint_between_layers_that_do_not_overlap():
    far = LEG + [300.0, 0.0]
    meshes = []
    for s in (BODY, far):
        rig, _ = build_rig([s], np.zeros((0, 2)), vertex_budget=300)
        meshes.append((rig.layers[0].V, rig.layers[0].F))
    assert auto_joints(meshes) == []


@pytest.mark.parametrize("handles", [
    np.array([[0.0, 50.0], [100.0, 50 + 5 * np.sin(3)], [60.0, 120.0]]),  # leg: 1 handle
    np.array([[0.0, 50.0], [100.0, 50 + 5 * np.sin(3)], [62.0, 100.0], [60.0, 120.0]]),
])
def test_joints_keep_layers_attached_on_every_frame(handles):
    T = swing(handles)
    rig, _ = build_rig([BODY, LEG], handles, layers=[0, 1], vertex_budget=600)
    for t in range(len(T)):
        U = rig.solve(T[t])
        assert rig.joint_gaps(U).max() < 1e-9
        assert np.abs(rig.handle_positions(U) - T[t]).max() < 1e-8
    # and the leg really swings about the joint
    assert np.abs(U[1] - rig._X[1]).max() > 10.0


def rotation(deg):
    c, s_ = np.cos(np.radians(deg)), np.sin(np.radians(deg))
    return np.array([[c, -s_], [s_, c]])


def test_layer_held_only_by_a_joint_turns_with_its_parent():
    # The leg has no control point: only its joint to the body. Before, it was solved
    # after the body with the joint fixed and could only translate.
    H = np.array([[0.0, 50.0], [100.0, 50 + 5 * np.sin(3)]])
    rig, _ = build_rig([BODY, LEG], H, layers=[0, 1], vertex_budget=600)
    R, shift = rotation(25.0), np.array([12.0, -7.0])
    U = rig.solve(H @ R.T + shift)
    assert rig.joint_gaps(U).max() < 1e-9
    for layer in (0, 1):  # the whole drawing turns, the leg with the body
        np.testing.assert_allclose(U[layer], rig._X[layer] @ R.T + shift, atol=1e-8)
    assert len(rig.tiers) == 1  # both layers in one system


def test_a_one_handle_layer_pulls_on_its_parent():
    # The leg's foot has a control point: the leg swings about the joint and, solved in
    # one system with the body, pulls the body there (before, the body was solved first
    # and the leg could not push back).
    H = np.array([[0.0, 50.0], [100.0, 50 + 5 * np.sin(3)], [60.0, 120.0]])
    T = H.copy()
    T[2] += [40.0, -10.0]
    rig, _ = build_rig([BODY, LEG], H, layers=[0, 1], vertex_budget=600)
    alone, _ = build_rig([BODY, LEG], H, layers=[0, 1], joints=None, vertex_budget=600)
    U, U_alone = rig.solve(T), alone.solve(T)
    assert rig.joint_gaps(U).max() < 1e-9
    assert np.abs(rig.handle_positions(U) - T).max() < 1e-8
    # the body bends toward the swinging leg: its points near the joint move right
    (_, _, joint), = rig_joints(rig)
    near = np.linalg.norm(rig._X[0] - joint, axis=1) < 10.0
    pulled = (U[0] - U_alone[0])[near]
    assert pulled[:, 0].mean() > 0.5


def rig_joints(rig):
    return [(ja.layer, jb.layer, p) for (ja, jb), p in zip(rig.joints, rig.joint_points,
                                                           strict=True)]


def test_without_joints_layers_move_independently():
    H = np.array([[0.0, 50.0], [100.0, 50 + 5 * np.sin(3)]])
    rig, _ = build_rig([BODY, LEG], H, layers=[0, 1], joints=None, vertex_budget=600)
    U = rig.solve(H + [[0, 0], [0, 20.0]])
    assert np.array_equal(U[1], rig._X[1])  # no constraint: the leg stays at rest


def test_output_keeps_layer_z_order_and_decorations_still():
    H = np.array([[0.0, 50.0], [100.0, 50 + 5 * np.sin(3)], [60.0, 120.0]])
    T = swing(H)
    g = deform_animation([LEG, DECO, BODY], H, T, layers=[1, 0, 0],
                         roles=["normal", "decoration", "normal"], layer_z={0: 5, 1: 7},
                         colors=["#ff0000", "#00ff00", "#0000ff"])
    # layer 0 (z 5) first in input order (deco, body), then layer 1 (leg)
    assert g.colors == ["#00ff00", "#0000ff", "#ff0000"]
    assert np.array_equal(g.stroke(0), DECO)
    # a deformed stroke is drawn through its own points with its samples inserted
    leg = g.stroke(2)
    assert all(np.any(np.all(leg == p, axis=1)) for p in LEG)
    assert np.array_equal(leg[0], LEG[0]) and np.array_equal(leg[-1], LEG[-1])
    for t in range(g.n_frames):
        assert np.array_equal(g.stroke(0, t), DECO)
    g2 = deform_animation([LEG, DECO, BODY], H, T, layers=[1, 0, 0], layer_z={0: 9, 1: 1})
    assert np.array_equal(g2.stroke(0)[[0, -1]], LEG[[0, -1]])


def test_user_joint_outside_the_overlap_is_refused():
    H = np.array([[0.0, 50.0], [100.0, 50 + 5 * np.sin(3)]])
    with pytest.raises(DeformError, match="joint 0 at \\(5.0, 50.0\\)"):
        build_rig([BODY, LEG], H, layers=[0, 1], joints=np.array([[5.0, 50.0]]))


def test_pins_stay_put():
    H = np.array([[0.0, 50.0]])
    pin = np.array([[100.0, 50 + 5 * np.sin(3)]])
    T = np.repeat(H[None], 4, 0) + np.arange(4)[:, None, None] * [0.0, 5.0]
    g = deform_animation([BODY], H, T, pins=pin, vertex_budget=400)
    assert g.handle_targets.shape == (4, 2, 2)
    assert np.array_equal(g.handle_targets[:, 1], np.repeat(pin, 4, 0))
    end = np.array([g.stroke(0, t)[-1] for t in range(4)])
    assert np.abs(end - BODY[-1]).max() < 0.5  # the end by the pin barely moves
    assert np.abs(g.stroke(0, 3)[0] - (BODY[0] + [0, 15.0])).max() < 0.5


def test_empty_sketch_and_bad_inputs():
    with pytest.raises(DeformError, match="empty"):
        deform_animation([], np.zeros((0, 2)), np.zeros((3, 0, 2)))
    with pytest.raises(DeformError, match=r"shape \(frames, 1, 2\)"):
        deform_animation([BODY], np.zeros((1, 2)), np.zeros((3, 2, 2)))
    T = np.zeros((3, 1, 2))
    T[2, 0, 0] = np.nan
    with pytest.raises(DeformError, match="control point 0 has a non-finite target on frame 2"):
        deform_animation([BODY], BODY[:1], T)
    with pytest.raises(DeformError, match="role"):
        deform_animation([BODY], BODY[:1], np.repeat(BODY[None, :1], 2, 0), roles=["wobbly"])


def test_all_decoration_gives_still_frames_and_no_mesh():
    g = deform_animation([BODY, DECO], BODY[:1], np.repeat(BODY[None, :1], 3, 0) + 4.0,
                         roles=["decoration", "decoration"])
    assert np.array_equal(g.frames, np.repeat(g.rest_points[None], 3, 0))
    assert g.mesh_vertices.shape == (0, 2)
