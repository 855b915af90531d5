"""The crossing check after Eq. 2 and the energy of a given trajectory (exact answers)."""

import numpy as np
import pytest

from livesketch.io.video import ArrayVideo
from livesketch.tracking import TrackerSession
from livesketch.tracking.ambiguity import crossing_swaps
from livesketch.tracking.shortest_path import path_energy, shortest_paths
from livesketch.tracking.synthetic import object_clip

T = 21


def _lines():
    t = np.arange(T, dtype=np.float64)
    right = np.column_stack([10.0 + 2.0 * t, np.full(T, 50.0)])
    left = np.column_stack([50.0 - 2.0 * t, np.full(T, 51.0)])
    return right, left  # they meet at t = 10


def test_tracks_that_meet_and_turn_back_are_exchanged_at_the_closest_approach():
    right, left = _lines()
    # Each track turns back where they meet: the first ends where the second started.
    bounce_a = np.concatenate([right[:11], right[9::-1]])
    bounce_b = np.concatenate([left[:11], left[9::-1]])
    vis = np.ones(T, bool)
    assert crossing_swaps([(bounce_a, vis), (bounce_b, vis)], radius=8.0) == [(0, 1, 11)]


def test_a_meeting_after_an_earlier_one_at_the_clip_edge_is_still_checked():
    # Two points clicked 9.5 px apart on frame 0 part, then meet and turn back at t = 23:
    # the first run of near frames touches the clip's start and says nothing, the
    # second is the meeting (only the first run was looked at, and nothing was found).
    t = np.arange(61, dtype=np.float64)
    p = np.column_stack([np.interp(t, [0, 10, 60], [50.0, 30.0, 130.0]), np.full(61, 50.0)])
    q = np.column_stack([np.interp(t, [0, 10, 60], [59.5, 79.5, -20.5]), np.full(61, 51.0)])
    turned_a = np.concatenate([p[:23], q[23:]])
    turned_b = np.concatenate([q[:23], p[23:]])
    vis = np.ones(61, bool)
    assert crossing_swaps([(turned_a, vis), (turned_b, vis)], radius=10.5) == [(0, 1, 23)]
    # The right pair, straight through the crossing: kept.
    assert crossing_swaps([(p, vis), (q, vis)], radius=10.5) == []


def test_tracks_that_cross_straight_are_kept():
    right, left = _lines()
    vis = np.ones(T, bool)
    assert crossing_swaps([(right, vis), (left, vis)], radius=8.0) == []
    # Never meeting: nothing to compare.
    far = right + [0.0, 40.0]
    assert crossing_swaps([(far, vis), (left, vis)], radius=8.0) == []


def test_tracks_that_turn_back_while_both_hidden_are_exchanged():
    # Both skip frames 7-13 (positions interpolated there, as the shortest path reports
    # them) and come back each on its own side: they are never within the radius, but
    # continued at their velocities into the hidden stretch they meet at t = 10.
    right, left = _lines()
    vis = np.ones(T, bool)
    vis[7:14] = False
    bounce_a = np.concatenate([right[:11], right[9::-1]])
    bounce_b = np.concatenate([left[:11], left[9::-1]])
    bounce_a[7:14] = bounce_a[6]  # x 22 at frames 6 and 14
    bounce_b[7:14] = bounce_b[6]
    assert np.linalg.norm(bounce_a - bounce_b, axis=1).min() > 8.0
    assert crossing_swaps([(bounce_a, vis), (bounce_b, vis)], radius=8.0) == [(0, 1, 11)]
    # The same hidden stretch crossed straight (interpolated through it): kept.
    assert crossing_swaps([(right, vis), (left, vis)], radius=8.0) == []


def test_path_energy_equals_the_shortest_path_cost_of_a_one_candidate_graph():
    rng = np.random.default_rng(3)
    pos = np.cumsum(rng.normal(0, 0.7, (T, 2)), axis=0) + 50
    desc = (1.0 + 0.02 * rng.normal(size=(T, 128))).astype(np.float32)
    desc /= np.linalg.norm(desc, axis=1, keepdims=True)
    node_w = rng.uniform(0, 1, T)
    node_w[0] = 0.0
    node_w[[7, 8, 9]] = np.inf  # no candidate there: the path must skip them
    kf = np.zeros(T, bool)
    kf[0] = True
    ref = pos[None] + rng.normal(0, 0.5, (1, T, 2))
    dp = dict(lambda_d=4.0, lambda_u=16.0, lambda_o=20.0, skip=10, motion_scale=2.0,
              reference=ref)
    res = shortest_paths(pos[None, :, None], desc[None, :, None], node_w[None, :, None],
                         kf[None], **dp)
    vis = res.visible[0]
    assert not vis[[7, 8, 9]].any() and vis.sum() >= 5
    energy = path_energy(pos, vis, desc, np.where(vis, node_w, 0.0), **dp)
    assert np.isfinite(energy)
    assert abs(energy - res.cost[0]) <= 1e-6 * energy  # the DP takes float32 dot products


def test_lookalike_pair_crossing_in_a_small_clip_is_not_swapped():
    # The benchmark's look-alike pair at 192x144: without the crossing check both tracks
    # turned back where the discs met and each ended on the other disc.
    sc = object_clip(192, 144, n_frames=36, n_points=2, occluder=False, seed=0)
    pair = list(sc.lookalike)
    s = TrackerSession(ArrayVideo(sc.frames))
    for i, p in enumerate(sc.tracks[0, pair]):
        s.add_point(i, {0: (float(p[0]), float(p[1]))})
    res = s.solve()
    for i, gt in enumerate(pair):
        end = np.linalg.norm(res[i].positions[-1] - sc.tracks[-1, gt])
        assert end < 8.0, (i, end)


@pytest.mark.parametrize(("size", "seed"), [((320, 240, 48), 0), ((320, 240, 60), 0),
                                            ((160, 120, 30), 0), ((384, 288, 48), 0),
                                            ((160, 120, 60), 1)])
def test_lookalike_pair_never_jumps_onto_the_other_disc(size, seed):
    # The benchmark's 320x240x48 pair: one disc passes behind the other for 10 frames.
    # Point 0 used to follow the front disc from frame 24 to the end, 3.4-3.8 px from
    # point 1 (the common motion of the two points' chains was then the front disc's,
    # so moving with it was free), and without that the two skipped the crossing
    # together and came back turned. Over 60 frames (hidden 12 frames, longer than a
    # skip) it stayed 3-4 px from the other track, which a 3 px overlap radius missed.
    # At 160x120x30 and 384x288x48 the two came back turned from hiding together, and
    # the tails exchanged as they were cost too much (Eq. 1 charges a skip the square of
    # its whole displacement) or were hidden for longer than a skip: each point's own
    # path along its new tail is taken instead. At 160x120x60 (seed 1) both tracks lagged
    # their discs into the crossing and turned back 8.1 px apart at the closest: the
    # crossing check's meeting radius was the 8 px ambiguity radius, and they swapped.
    width, height, n_frames = size
    sc = object_clip(width, height, n_frames=n_frames, n_points=2, occluder=False, seed=seed)
    pair = list(sc.lookalike)
    gt, gt_vis = sc.tracks[:, pair], sc.visible[:, pair]
    s = TrackerSession(ArrayVideo(sc.frames))
    for i, p in enumerate(gt[0]):
        s.add_point(i, {0: (float(p[0]), float(p[1]))})
    res = s.solve()
    apart = gt_vis[:, 0] & gt_vis[:, 1]
    for i in range(2):
        own = np.linalg.norm(res[i].positions - gt[:, i], axis=1)
        other = np.linalg.norm(res[i].positions - gt[:, 1 - i], axis=1)
        wrong = (own > 8.0) & (other < own) & apart
        assert not wrong.any(), (i, np.flatnonzero(wrong))
        # Shown or not, every position while its disc is in view is on that disc.
        assert own[gt_vis[:, i]].max() < 8.0, (i, own)
    gap = np.linalg.norm(res[0].positions - res[1].positions, axis=1)
    both = res[0].visible & res[1].visible
    # Never collapsed onto one disc while the discs are apart (where they overlap, the
    # two right positions are as close as the discs).
    assert np.all(gap[both & apart] > 3.0)
    assert both[:np.flatnonzero(~apart)[0]].all()  # seen up to the crossing
