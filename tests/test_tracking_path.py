"""Shortest path (Eq. 1, Fig. 4) and the joint selection (Eq. 2) on hand-made graphs."""

import numpy as np

from livesketch.tracking.ambiguity import joint_selection
from livesketch.tracking.shortest_path import shortest_paths

DP = dict(lambda_d=0.1, lambda_u=0.5, lambda_o=2.0, skip=10, motion_scale=10.0)


def _line_graph(n_frames=30, n_cand=4, seed=0):
    rng = np.random.default_rng(seed)
    pos = rng.uniform(0, 100, (1, n_frames, n_cand, 2))
    pos[0, :, 0] = np.column_stack([np.arange(n_frames) * 2.0, np.full(n_frames, 50.0)])
    desc = np.zeros((1, n_frames, n_cand, 8), np.float32)
    desc[..., 0] = 1.0
    w = np.full((1, n_frames, n_cand), 1.5)
    w[0, :, 0] = 0.0
    kf = np.zeros((1, n_frames), bool)
    kf[0, 0] = True
    w[0, 0, 1:] = np.inf
    return pos, desc, w, kf


def test_smooth_candidate_chain_is_the_path():
    pos, desc, w, kf = _line_graph()
    res = shortest_paths(pos, desc, w, kf, **DP)
    assert np.all(res.nodes[0] == 0)
    assert res.visible.all()
    # cost = 29 steps of 2 px: 29 * 0.1 * (2/10)^2
    assert np.isclose(res.cost[0], 29 * 0.1 * 0.04)


def test_occluded_stretch_is_skipped_and_interpolated():
    pos, desc, w, kf = _line_graph()
    w[0, 10:16] = np.inf  # no candidate at all on frames 10..15
    w[0, 16:20, 1:] = np.inf
    res = shortest_paths(pos, desc, w, kf, **DP)
    assert not res.visible[0, 10:16].any()
    assert res.visible[0, :10].all() and res.visible[0, 16:].all()
    np.testing.assert_allclose(res.positions[0, 10:16, 0], np.arange(10, 16) * 2.0)
    # one skip edge 9 -> 16: lambda_o + lambda_d * (14/10)^2
    expected = 28 * 0.1 * 0.04 + 2.0 + 0.1 * (14 / 10) ** 2 - 6 * 0.1 * 0.04
    assert np.isclose(res.cost[0], expected)


def test_wrong_candidates_cost_more_than_a_short_skip():
    pos, desc, w, kf = _line_graph()
    w[0, 12:15, 0] = np.inf  # the true point is hidden; only far-off candidates remain
    res = shortest_paths(pos, desc, w, kf, **DP)
    assert not res.visible[0, 12:15].any()


def test_keyframe_forces_the_path():
    pos, desc, w, kf = _line_graph()
    pos[0, 20, 0] = [40.0, 80.0]
    kf[0, 20] = True
    w[0, 20, 1:] = np.inf
    res = shortest_paths(pos, desc, w, kf, **DP)
    assert res.nodes[0, 20] == 0
    np.testing.assert_array_equal(res.positions[0, 20], [40.0, 80.0])
    # a keyframe is never skipped, even when reaching it is expensive
    pos[0, 20, 0] = [0.0, 0.0]
    res = shortest_paths(pos, desc, w, kf, **DP)
    assert res.visible[0, 20] and res.nodes[0, 20] == 0


def test_joint_selection_avoids_collapse():
    t = np.arange(20.0)
    a_true = np.column_stack([t, np.zeros(20)])
    b_true = np.column_stack([20 - t, np.zeros(20)])
    vis = np.ones(20, bool)
    # A's cheapest trajectory follows B (a collapse); its second option is the true one.
    opts_a = [(0.9 * 20, b_true, vis), (1.0 * 20, a_true, vis)]
    opts_b = [(0.8 * 20, b_true, vis)]
    # energies in units of 20: A's true trajectory costs 0.1 more, the collapse 0.25 * 1.0
    choice = joint_selection([opts_a, opts_b], 20, beta=0.25, overlap_radius=3.0,
                             energy_unit=20.0)
    assert choice == [1, 0]
    # with no overlap penalty the collapse would win
    assert joint_selection([opts_a, opts_b], 20, beta=0.0, overlap_radius=3.0,
                           energy_unit=20.0) == [0, 0]
    # and with a coarser energy unit the 0.1 difference outweighs the overlap
    assert joint_selection([opts_a, opts_b], 20, beta=0.25, overlap_radius=3.0,
                           energy_unit=5.0) == [0, 0]
