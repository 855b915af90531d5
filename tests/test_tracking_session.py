"""TrackerSession on synthetic clips with exact answers."""

import threading

import numpy as np
import pytest

from livesketch.core.errors import Cancelled, TrackingError, VideoError
from livesketch.io.video import ArrayVideo
from livesketch.tracking import TrackerParams, TrackerSession
from livesketch.tracking.synthetic import translation_clip


def test_static_video_gives_constant_tracks():
    frames, _ = translation_clip(n_frames=8, velocity=(0, 0))
    s = TrackerSession(ArrayVideo(frames))
    pts = {0: (40.5, 30.0), 1: (100.0, 70.25)}
    for pid, xy in pts.items():
        s.add_point(pid, {0: xy})
    res = s.solve()
    for pid, xy in pts.items():
        assert res[pid].visible.all()
        np.testing.assert_allclose(res[pid].positions, np.tile(xy, (8, 1)), atol=1e-6)


# The optional candidate sources (off by default) must keep it exact too.
@pytest.mark.parametrize("options", [{}, {"flow_chains": True}, {"drift_correction": True}])
def test_pure_translation_is_tracked_exactly(options):
    frames, shift = translation_clip(n_frames=16, velocity=(1.5, 0.75))
    s = TrackerSession(ArrayVideo(frames), TrackerParams(**options))
    starts = {0: (50.0, 40.0), 1: (80.0, 60.0), 2: (30.0, 70.0)}
    for pid, xy in starts.items():
        s.add_point(pid, {0: xy})
    res = s.solve()
    for pid, xy in starts.items():
        err = np.linalg.norm(res[pid].positions - (np.array(xy) + shift), axis=1)
        assert err.max() <= 0.5, (pid, err)
        assert res[pid].visible.all()


def test_occluded_stretch_is_reported_hidden():
    frames, shift = translation_clip(n_frames=20, velocity=(1.0, 0.0))
    frames = frames.copy()
    start = np.array([60.0, 60.0])
    hidden = range(8, 13)
    for t in hidden:  # a flat gray square hides the point on frames 8..12
        x, y = (start + shift[t]).astype(int)
        frames[t, y - 14:y + 15, x - 14:x + 15] = 128
    s = TrackerSession(ArrayVideo(frames))
    s.add_point(0, {0: tuple(start)})
    res = s.solve()[0]
    assert not res.visible[list(hidden)].any()
    vis = np.ones(20, bool)
    vis[list(hidden)] = False
    assert res.visible[vis].all()
    err = np.linalg.norm(res.positions - (start + shift), axis=1)
    assert err[vis].max() <= 0.5
    assert err.max() <= 1.5  # interpolated through the occlusion


def test_keyframe_forces_the_track_and_resolves_only_its_group():
    frames, shift = translation_clip(n_frames=16, velocity=(1.0, 0.5))
    s = TrackerSession(ArrayVideo(frames))
    s.add_point(0, {0: (50.0, 40.0)})
    s.add_point(1, {0: (100.0, 80.0)})
    before = s.solve()
    s.set_keyframe(0, 10, 70.0, 45.0)
    assert s.dirty == {0}
    after = s.solve()
    assert set(after) == {0}  # the other point is in another group: not re-solved
    np.testing.assert_allclose(after[0].positions[10], [70.0, 45.0])
    assert after[0].visible[10]
    np.testing.assert_array_equal(s.track(1).positions, before[1].positions)
    s.remove_keyframe(0, 10)
    again = s.solve()
    np.testing.assert_allclose(again[0].positions, before[0].positions, atol=1e-9)


@pytest.mark.xfail(strict=True, reason="known miss: identical 16 px discs moving 3.5 px/frame "
                   "on a 160x120 clip with lambda_o = 1: Lucas-Kanade stalls on the static "
                   "background, the two points are not grouped as look-alikes (so neither "
                   "Eq. 2 nor the crossing check applies), and hiding costs less than "
                   "following; the benchmark's look-alike pairs are not swapped")
def test_lookalike_crossing_points_stay_apart():
    # Two copies of one textured disc cross; the second is drawn in front.
    frames, _ = translation_clip(n_frames=24, velocity=(0, 0))
    frames = frames.copy()
    patch = frames[0, 20:36, 20:36].copy()
    yy, xx = np.mgrid[-8:8, -8:8]
    disc = xx**2 + yy**2 < 49
    a = np.column_stack([np.linspace(40, 120, 24), np.full(24, 60.0)])
    b = np.column_stack([np.linspace(120, 40, 24), np.full(24, 64.0)])
    for t in range(24):
        for c in (a[t], b[t]):
            x, y = np.rint(c).astype(int)
            region = frames[t, y - 8:y + 8, x - 8:x + 8]
            region[disc] = patch[disc]
    s = TrackerSession(ArrayVideo(frames), TrackerParams(lambda_o=1.0))
    s.add_point(0, {0: tuple(np.rint(a[0]))})
    s.add_point(1, {0: tuple(np.rint(b[0]))})
    res = s.solve()
    gap = np.linalg.norm(res[0].positions - res[1].positions, axis=1)
    both = res[0].visible & res[1].visible
    assert np.all(gap[both] > 3.0)  # never collapsed onto one disc
    assert both.sum() >= 18


def test_bad_keyframes_are_refused():
    frames, _ = translation_clip(n_frames=5)
    s = TrackerSession(ArrayVideo(frames))
    with pytest.raises(TrackingError, match="outside"):
        s.add_point(0, {0: (500.0, 10.0)})
    with pytest.raises(TrackingError, match="frame 9"):
        s.add_point(0, {9: (10.0, 10.0)})
    s.add_point(0, {0: (10.0, 10.0)})
    with pytest.raises(TrackingError, match="only keyframe"):
        s.remove_keyframe(0, 0)


def test_cancel_raises_and_publishes_nothing():
    frames, _ = translation_clip(n_frames=6)
    s = TrackerSession(ArrayVideo(frames))
    s.add_point(0, {0: (50.0, 40.0)})
    stop = threading.Event()
    stop.set()
    with pytest.raises(Cancelled):
        s.solve(cancel=stop)
    assert s.track(0) is None and s.dirty == {0}


class _FailingVideo:
    """Frames 0..3 decode; later ones fail like a truncated file."""

    def __init__(self, frames):
        self._frames = frames
        self.n_frames, self.height, self.width = frames.shape[:3]
        self.fps = 24.0

    def __len__(self):
        return self.n_frames

    def frame(self, k):
        if k >= 4:
            raise RuntimeError("decoder hit the end of the data")
        return self._frames[k]


def test_video_failing_mid_way_is_a_video_error():
    frames, _ = translation_clip(n_frames=8)
    s = TrackerSession(_FailingVideo(frames))
    s.add_point(0, {0: (50.0, 40.0)})
    with pytest.raises(VideoError, match="frame 4"):
        s.solve()
    assert s.track(0) is None
    # The frame that failed was read ahead in a second thread; it is gone with the solve.
    assert not [t for t in threading.enumerate() if t.name.startswith("livesketch-prefetch")]


def test_solve_in_a_worker_thread_while_the_ui_reads_and_edits():
    frames, shift = translation_clip(n_frames=12, velocity=(1.0, 0.0))
    s = TrackerSession(ArrayVideo(frames))
    for pid, xy in {0: (50.0, 40.0), 1: (100.0, 80.0), 2: (30.0, 90.0)}.items():
        s.add_point(pid, {0: xy})
    started = threading.Event()

    def progress(done, total):
        started.set()

    worker = threading.Thread(target=s.solve, kwargs={"progress": progress})
    worker.start()
    started.wait(10)
    s.remove_point(2)  # while the worker may still be reading it
    assert s.point_ids == [0, 1]
    s.track(0)  # reading never blocks on the solve or fails
    worker.join(60)
    assert not worker.is_alive()
    assert s.track(2) is None
    res = s.solve([0, 1])
    err = np.linalg.norm(res[0].positions - (np.array([50.0, 40.0]) + shift), axis=1)
    assert err.max() <= 0.5
    with pytest.raises(TrackingError, match="no point 2"):
        s.set_keyframe(2, 3, 10.0, 10.0)
