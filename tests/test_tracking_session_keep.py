"""Which untouched members of a re-solved group keep their tracks
(``livesketch.tracking.session_keep``), on made-up tracks."""

from __future__ import annotations

import numpy as np

from livesketch.tracking.session_keep import give, remember, runs_into, untouched_keeps
from livesketch.tracking.session_state import CheckedPath, TrackResult, _Point

T = 20
KEYS = {0: (0.0, 0.0)}


def _track(x: float, seen=slice(None)) -> TrackResult:
    visible = np.zeros(T, bool)
    visible[seen] = True
    return TrackResult(np.column_stack([np.full(T, x), np.arange(T, dtype=float)]),
                       visible, 1.0)


def _point(given: TrackResult | None = None) -> _Point:
    pt = _Point(keyframes=dict(KEYS))
    if given is not None:
        give(pt, CheckedPath(dict(KEYS), given, given, given.visible, given.visible), 8)
    return pt


def test_a_path_runs_into_a_track_on_more_than_the_share_of_its_seen_frames():
    track = _track(10.0, slice(0, 8))  # seen on 8 frames: a quarter is 2
    near = _track(12.0)  # within 4.5 px everywhere
    assert runs_into(near, track, 4.5, 0.25)
    two = _track(50.0)
    two.positions[:2, 0] = 10.0  # shares 2 frames: not more than a quarter
    assert not runs_into(two, track, 4.5, 0.25)
    two.positions[2, 0] = 10.0
    assert runs_into(two, track, 4.5, 0.25)
    hidden = _track(10.0, slice(10, 20))  # near, but never seen where the track is
    assert not runs_into(hidden, track, 4.5, 0.25)


def test_given_tracks_that_others_run_into_are_given_up_in_turn():
    # 0 is dragged; its new path runs into 1's given track. 1 gives it up and sends its
    # new path, which runs into 2's given track: 2 gives it up too. 3 stays.
    points = {0: _point(), 1: _point(_track(30.0)), 2: _point(_track(60.0)),
              3: _point(_track(90.0))}
    results = {0: _track(31.0), 1: _track(61.0), 2: _track(0.0), 3: _track(120.0)}
    kept = untouched_keeps(points, results, {0}, {p: dict(KEYS) for p in points}, 4.5, 0.25)
    assert sorted(kept) == [3]
    np.testing.assert_array_equal(kept[3].track.positions, _track(90.0).positions)


def test_a_remembered_path_keeps_its_track_before_the_given_one():
    pt = _point(_track(30.0))
    path, checked = _track(40.0), _track(41.0)
    pt.verified, pt.voter_frames = path.visible, None
    remember(pt, KEYS, path, checked, final=False, asked=False, limit=8)
    # A preview's solve, and it had a given track: that stays the given one.
    kept = untouched_keeps({0: _point(), 1: pt}, {0: _track(90.0), 1: path}, {0},
                           {0: KEYS, 1: KEYS}, 4.5, 0.25)
    np.testing.assert_array_equal(kept[1].track.positions, checked.positions)
    other = untouched_keeps({0: _point(), 1: pt}, {0: _track(90.0), 1: _track(70.0)}, {0},
                            {0: KEYS, 1: KEYS}, 4.5, 0.25)
    np.testing.assert_array_equal(other[1].track.positions, _track(30.0).positions)
    # A final solve's track becomes the given one.
    remember(pt, KEYS, path, checked, final=True, asked=False, limit=8)
    again = untouched_keeps({0: _point(), 1: pt}, {0: _track(90.0), 1: _track(70.0)}, {0},
                            {0: KEYS, 1: KEYS}, 4.5, 0.25)
    np.testing.assert_array_equal(again[1].track.positions, checked.positions)


def test_a_given_track_is_for_its_keyframes_only():
    pt = _point(_track(30.0))
    kept = untouched_keeps({0: _point(), 1: pt}, {0: _track(90.0), 1: _track(70.0)}, {0},
                           {0: KEYS, 1: {0: (0.0, 0.0), 5: (1.0, 1.0)}}, 4.5, 0.25)
    assert kept == {}
