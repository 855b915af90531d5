"""Fast motion on small frames: the track must follow, not hide (a regression test)."""

import numpy as np

from livesketch.io.video import ArrayVideo
from livesketch.tracking import TrackerSession
from livesketch.tracking.shortest_path import hidden_end_cost
from livesketch.tracking.synthetic import translation_clip


def test_fast_translation_on_a_small_frame_is_followed_to_the_end():
    # 3 px/frame on 160x120: 1.5 motion scales (2 px) per frame. Hiding the clip's end was
    # cheaper than following such a point, so it was held still and reported hidden.
    frames, shift = translation_clip(n_frames=10, velocity=(3.0, 0.0))
    s = TrackerSession(ArrayVideo(frames))
    starts = {0: (40.0, 50.0), 1: (70.0, 70.0)}
    for pid, xy in starts.items():
        s.add_point(pid, {0: xy})
    res = s.solve()
    for pid, xy in starts.items():
        assert res[pid].visible.all(), pid
        err = np.linalg.norm(res[pid].positions - (np.array(xy) + shift), axis=1)
        assert err.max() <= 0.5, (pid, err)


def test_each_hidden_end_frame_costs_a_whole_skip():
    np.testing.assert_allclose(hidden_end_cost(np.array([0, 1, 7]), 20.0), [0.0, 20.0, 140.0])
