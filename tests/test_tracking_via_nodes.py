"""Via-node tables (the alternatives of Eq. 2): the cheapest path through each node, and
the batched pass over a group's graphs giving each graph's own tables."""

import numpy as np
import pytest

from livesketch.tracking import shortest_path
from livesketch.tracking.shortest_path import path_energy, shortest_paths, via_nodes

T, D = 18, 16
DP = dict(lambda_d=4.0, lambda_u=16.0, lambda_o=20.0, skip=4, motion_scale=2.0)


def _graph(seed, k):
    """Random candidates around a drifting lane, a keyframe on frame 0 and one later."""
    rng = np.random.default_rng(seed)
    t = np.arange(T, dtype=np.float64)
    lane = np.column_stack([10 + 1.2 * t, 30 + 0.4 * t])
    pos = lane[:, None] + rng.normal(0, 3.0, (T, k, 2))
    desc = rng.normal(size=(T, k, D)) + 2.0
    desc /= np.linalg.norm(desc, axis=-1, keepdims=True)
    node_w = rng.uniform(0.0, 1.0, (T, k))
    node_w[rng.uniform(size=(T, k)) < 0.15] = np.inf  # empty slots
    keyframes = np.zeros(T, bool)
    for f in (0, 11):
        keyframes[f] = True
        node_w[f] = np.inf
        node_w[f, 0] = 0.0
    return pos, desc.astype(np.float32), node_w, keyframes


def _reference(seed):
    rng = np.random.default_rng(100 + seed)
    return np.cumsum(rng.normal(0, 1.0, (1, T, 2)), axis=1)


@pytest.mark.parametrize("with_reference", [False, True])
def test_the_cost_through_a_node_is_the_energy_of_the_path_through_it(with_reference):
    pos, desc, node_w, kf = _graph(0, 5)
    dp = dict(DP, reference=_reference(0) if with_reference else None)
    via = via_nodes([(pos, desc, node_w, kf)], **dp)[0]
    best = shortest_paths(pos[None], desc[None], node_w[None], kf[None], **dp)
    # The cheapest path through any node is the shortest path.
    assert np.min(via.cost) == pytest.approx(float(best.cost[0]), rel=1e-9)
    for t, k in zip(*np.nonzero(np.isfinite(via.cost)), strict=True):
        nodes, positions, visible = via.path(int(t), int(k))
        assert nodes[t] == k
        frames = np.flatnonzero(visible)
        d = np.zeros((T, D), np.float32)
        w = np.zeros(T)
        d[frames] = desc[frames, nodes[frames]]
        w[frames] = node_w[frames, nodes[frames]]
        # Float32 descriptor products in the passes, float64 in path_energy.
        assert path_energy(positions, visible, d, w, **dp) == pytest.approx(
            via.cost[t, k], rel=1e-6)
    # Padding and keyframe frames' other slots are no nodes.
    assert not np.isfinite(via.cost[~np.isfinite(node_w)]).any()


@pytest.mark.parametrize("budget", [None, 1])
def test_a_batched_pass_gives_each_graph_its_own_tables(monkeypatch, budget):
    # Graphs of different widths (padded in the batch), with a common reference; a
    # budget of one byte makes one pass per graph.
    if budget is not None:
        monkeypatch.setattr(shortest_path, "VIA_BATCH_BYTES", budget)
    graphs = [_graph(seed, k) for seed, k in ((1, 3), (2, 7), (3, 5))]
    dp = dict(DP, reference=_reference(1))
    batched = via_nodes(graphs, **dp)
    for g, via in zip(graphs, batched, strict=True):
        alone = via_nodes([g], **dp)[0]
        assert via.cost.shape == g[2].shape
        np.testing.assert_array_equal(via.cost, alone.cost)
        for t, k in zip(*np.nonzero(np.isfinite(alone.cost)), strict=True):
            for a, b in zip(via.path(int(t), int(k)), alone.path(int(t), int(k)),
                            strict=True):
                np.testing.assert_array_equal(a, b)


def test_no_graphs_give_no_tables():
    assert via_nodes([], **DP) == []
