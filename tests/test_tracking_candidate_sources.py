"""The candidate sources of the graph: drift-corrected chains, dense-flow chains, and the
graph's assembly from interchangeable blocks (exact answers on synthetic clips)."""

import numpy as np

from livesketch.io.video import ArrayVideo
from livesketch.tracking import TrackerParams, TrackerSession
from livesketch.tracking.appearance import APPEARANCE_SIZE
from livesketch.tracking.dense_flow import FlowFields
from livesketch.tracking.drift import drift_corrected
from livesketch.tracking.frame_cache import to_gray
from livesketch.tracking.graph import assemble, chain_block
from livesketch.tracking.synthetic import translation_clip


def test_drift_that_grows_linearly_is_removed_exactly():
    truth = np.column_stack([np.linspace(10, 40, 11), np.linspace(5, 25, 11)])
    frames = np.arange(1, 10)  # strictly between keyframes 0 and 10
    drift = np.array([0.8, -0.5])
    chain = truth[frames] + frames[:, None] * drift
    tip = truth[10] + 10 * drift
    out = drift_corrected(frames, chain, 0, 10, tip, truth[10])
    np.testing.assert_allclose(out, truth[frames], atol=1e-12)


def test_a_backward_chain_is_corrected_toward_its_earlier_keyframe():
    frames = np.arange(9, 0, -1)  # from keyframe 10 back toward keyframe 0
    chain = np.zeros((9, 2))
    out = drift_corrected(frames, chain, 10, 0, np.zeros(2), np.array([20.0, 0.0]))
    # No change next to the chain's own keyframe, the whole miss at the other one.
    np.testing.assert_allclose(out[:, 0], 20.0 * (10 - frames) / 10.0)
    np.testing.assert_allclose(out[:, 1], 0.0)


def _gray_of(frames):
    return lambda k: to_gray(frames[int(k)])


def test_flow_chain_on_a_static_video_stays_put_both_ways():
    frames, _ = translation_clip(n_frames=6, velocity=(0, 0))
    flow = FlowFields(_gray_of(frames), 6, frames.shape[2], frames.shape[1])
    for start, stop in ((0, 5), (5, 0)):
        f, pos = flow.chain(start, stop, (60.0, 50.0))
        assert list(f) == list(range(start, stop, 1 if stop > start else -1))[1:] + [stop]
        np.testing.assert_allclose(pos, np.tile([60.0, 50.0], (5, 1)), atol=0.05)


def test_flow_chain_follows_a_translation_forward_and_back():
    frames, shift = translation_clip(n_frames=10, velocity=(2.0, 1.0))
    flow = FlowFields(_gray_of(frames), 10, frames.shape[2], frames.shape[1])
    start = np.array([70.0, 55.0])
    # DIS's fastest preset drifts by up to about 0.3 px a frame on this small clip (it
    # reads 1.75-1.9 px of the 2 px steps): 9 frames of 2.2 px stay within 2.5 px, where
    # a chain going the wrong way would be 20 px off.
    f, pos = flow.chain(0, 9, start)
    assert np.linalg.norm(pos - (start + shift[f]), axis=1).max() <= 2.5
    # Backward chains invert the forward fields (no backward field is computed).
    f, pos = flow.chain(9, 0, start + shift[9])
    assert np.linalg.norm(pos - (start + shift[f]), axis=1).max() <= 2.5
    assert all(src < dst for src, dst in flow._items)


def test_flow_cache_stays_within_its_budget():
    frames, _ = translation_clip(n_frames=8, velocity=(1.0, 0.0))
    one = 2 * 2 * frames.shape[1] * frames.shape[2]  # float16 (h, w, 2)
    flow = FlowFields(_gray_of(frames), 8, frames.shape[2], frames.shape[1], max_bytes=3 * one)
    flow.chain(0, 7, (50.0, 50.0))
    assert len(flow._items) == 3 and flow._bytes <= 3 * one


def test_graph_holds_only_the_keyframe_on_keyframe_frames():
    n = 5
    rng = np.random.default_rng(0)
    block = (rng.uniform(0, 50, (n, 3, 2)),
             rng.normal(size=(n, 3, APPEARANCE_SIZE)).astype(np.float32),
             np.ones((n, 3), bool))
    kf_desc = {2: rng.normal(size=APPEARANCE_SIZE).astype(np.float32)}
    chain = chain_block(np.array([3, 4]), np.array([[1.0, 2.0], [3.0, 4.0]]),
                        np.zeros((2, APPEARANCE_SIZE), np.float32))
    pos, desc, node_w, kf = assemble([block, chain], n, {2: (7.0, 8.0)}, kf_desc)
    assert pos.shape == (n, 4, 2) and kf.tolist() == [False, False, True, False, False]
    assert node_w[2, 0] == 0.0 and np.isinf(node_w[2, 1:]).all()
    np.testing.assert_array_equal(pos[2, 0], [7.0, 8.0])
    # The chain's column is a node only where the chain has a position.
    assert np.isinf(node_w[:3, 3]).all() and np.isfinite(node_w[3:, 3]).all()
    np.testing.assert_array_equal(pos[4, 3], [3.0, 4.0])


def _two_keyframe_session(params):
    frames, shift = translation_clip(n_frames=12, velocity=(1.5, 0.5))
    s = TrackerSession(ArrayVideo(frames), params)
    start = np.array([60.0, 50.0])
    # The user's second keyframe sits 4 px right of where the motion takes the point.
    end = start + shift[11] + [4.0, 0.0]
    s.add_point(0, {0: tuple(start), 11: tuple(end)})
    s.solve()
    return s, start, shift


def test_corrected_chains_meet_both_keyframes():
    s, start, shift = _two_keyframe_session(TrackerParams(drift_correction=True))
    cand = s.candidates(0, ["corrected"])
    # The forward chain follows the translation exactly; corrected, it carries the
    # 4 px miss at frame 11 linearly: 4 * t / 11 px to the right on frame t.
    t = np.arange(1, 11)
    want = start + shift[t] + np.column_stack([4.0 * t / 11.0, np.zeros(10)])
    got = cand[t]
    dist = np.min(np.linalg.norm(got - want[:, None], axis=-1), axis=1)
    assert np.nanmax(dist) <= 0.5, dist


def test_sources_are_off_unless_asked_and_listed_by_name():
    s, _, _ = _two_keyframe_session(TrackerParams())
    assert set(s.candidate_sources(0, s.keyframes(0))) == {"appearance", "lk", "flow"}
    assert np.isnan(s.candidates(0, ["flow"])[1:11]).all()  # flow chains are off
    s, _, _ = _two_keyframe_session(TrackerParams(flow_chains=True, drift_correction=True))
    sources = s.candidate_sources(0, s.keyframes(0))
    assert set(sources) == {"appearance", "lk", "flow", "corrected"}
    # Forward and backward flow chains, and each corrected toward the other keyframe.
    assert len(sources["flow"]) == 2 and len(sources["corrected"]) >= 2
    both = s.candidates(0)
    only = s.candidates(0, ["appearance", "lk"])
    assert both.shape[1] > only.shape[1]
