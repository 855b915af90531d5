"""Eq. 1's energy split by term (``shortest_path.energy_terms``), and the session's
candidate graph and weights as the solver takes them (``TrackerSession.graph``)."""

import numpy as np
import pytest

from livesketch.io.video import ArrayVideo
from livesketch.tracking import TrackerParams, TrackerSession
from livesketch.tracking.shortest_path import energy_terms, path_energy, shortest_paths
from livesketch.tracking.synthetic import translation_clip

DP = dict(lambda_d=4.0, lambda_u=16.0, lambda_o=20.0, skip=10, motion_scale=2.0)


def test_the_terms_sum_to_the_path_energy_and_each_is_the_paper_term():
    rng = np.random.default_rng(4)
    n = 12
    positions = np.cumsum(rng.normal(size=(n, 2)), axis=0)
    visible = np.ones(n, bool)
    visible[[0, 5, 6, 7]] = False  # a hidden start and one skip edge 4 -> 8
    desc = rng.normal(size=(n, 8))
    node_w = rng.uniform(0, 1, n)
    terms = energy_terms(positions, visible, desc, node_w, **DP)
    assert sum(terms.values()) == pytest.approx(path_energy(positions, visible, desc,
                                                            node_w, **DP), rel=1e-12)
    frames = np.flatnonzero(visible)
    assert terms["appearance"] == pytest.approx(node_w[frames].sum())
    steps = np.diff(positions[frames], axis=0)
    assert terms["velocity"] == pytest.approx(4.0 * np.sum(steps ** 2) / 2.0 ** 2)
    spans = np.diff(frames)
    assert terms["update"] == pytest.approx(
        16.0 * np.sum(np.sum(np.diff(desc[frames], axis=0) ** 2, axis=1) * spans))
    assert terms["occlusion"] == pytest.approx(20.0 * (1 + 1))  # the skip, the hidden start
    too_far = np.zeros(n, bool)
    too_far[[0, -1]] = True  # a jump of 11 frames, longer than the skip
    assert set(energy_terms(positions, too_far, desc, node_w, **DP).values()) == {np.inf}


def test_the_graph_and_weights_give_back_the_solved_path():
    frames, shift = translation_clip(n_frames=10, velocity=(1.5, 0.5))
    s = TrackerSession(ArrayVideo(frames), TrackerParams(verify_visibility=False))
    s.add_point(0, {0: (60.0, 50.0)})
    s.solve()
    pos, desc, node_w, kf = s.graph(0)
    res = shortest_paths(pos[None], desc[None], node_w[None], kf[None], **s.energy_weights())
    np.testing.assert_array_equal(res.positions[0], s.track(0).positions)
    np.testing.assert_array_equal(res.visible[0], s.track(0).visible)
    assert res.cost[0] == pytest.approx(s.track(0).cost)
