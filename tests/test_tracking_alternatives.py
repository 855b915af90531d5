"""Candidate trajectories of Eq. 2 (issue 3, item 4): the best path and alternatives
whose pairwise overlap is at most T/4 frames and whose cost is at most 4x the best."""

import numpy as np
import pytest

from livesketch.tracking.ambiguity import alternative_paths, overlap_frames
from livesketch.tracking.shortest_path import path_energy, shortest_paths

T, K = 24, 6
DP = dict(lambda_d=4.0, lambda_u=16.0, lambda_o=20.0, skip=10, motion_scale=2.0)


def _graph(seed):
    """Two look-alike lanes 12 px apart and noise candidates, keyframe on frame 0."""
    rng = np.random.default_rng(seed)
    t = np.arange(T, dtype=np.float64)
    lane_a = np.column_stack([20 + 1.5 * t, np.full(T, 40.0)])
    lane_b = lane_a + [0.0, 12.0]
    pos = np.empty((T, K, 2))
    pos[:, 0], pos[:, 1] = lane_a, lane_b
    pos[:, 2:] = lane_a[:, None] + rng.uniform(-30, 30, (T, K - 2, 2))
    base = rng.normal(size=128)
    desc = base + 0.05 * rng.normal(size=(T, K, 128))
    desc /= np.linalg.norm(desc, axis=-1, keepdims=True)
    node_w = rng.uniform(0.0, 0.3, (T, K))
    node_w[:, 2:] += 0.5  # the noise looks worse than the two lanes
    keyframes = np.zeros(T, bool)
    keyframes[0] = True
    node_w[0, 1:] = np.inf  # the keyframe is frame 0's only node
    return pos, desc.astype(np.float32), node_w, keyframes


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_alternatives_keep_to_the_overlap_and_cost_limits(seed):
    pos, desc, node_w, keyframes = _graph(seed)
    best = shortest_paths(pos[None], desc[None], node_w[None], keyframes[None], **DP)
    limit = T / 4
    paths = alternative_paths(pos, desc, node_w, keyframes, best.positions[0],
                              best.visible[0], float(best.cost[0]), n_paths=4,
                              max_overlap=limit, max_cost_ratio=4.0, overlap_radius=4.5,
                              **DP)
    assert paths[0][0] == pytest.approx(float(best.cost[0]))
    np.testing.assert_array_equal(paths[0][1], best.positions[0])
    assert len(paths) >= 2
    for k, (cost, positions, visible) in enumerate(paths):
        assert cost <= 4.0 * float(best.cost[0]) + 1e-9
        # The reported cost is the trajectory's own Eq. 1 energy.
        frames = np.flatnonzero(visible)
        nodes = np.array([np.flatnonzero(np.all(pos[f] == positions[f], axis=1))[0]
                          for f in frames])
        d = np.zeros((T, desc.shape[-1]), np.float32)
        w = np.zeros(T)
        d[frames], w[frames] = desc[frames, nodes], node_w[frames, nodes]
        assert path_energy(positions, visible, d, w, **DP) == pytest.approx(cost, rel=1e-5)
        for _, other_pos, other_vis in paths[:k]:
            shared = overlap_frames(positions, visible, other_pos, other_vis, 4.5, keyframes)
            assert shared <= limit
    # The best path is the look-alike lane of the keyframe.
    np.testing.assert_array_equal(best.positions[0], pos[:, 0])
