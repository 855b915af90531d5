"""A session new to a project's points takes the tracks the user sees (``adopt``): a drag
after reopening moves no point it does not run into, though this session never saw the
edits that made those tracks."""

import numpy as np
import pytest

from livesketch.core.errors import TrackingError
from livesketch.io.video import ArrayVideo
from livesketch.tracking import TrackerSession
from livesketch.tracking.session_keep import given_for
from livesketch.tracking.synthetic import limb_clip
from livesketch.ui.tracking_jobs import SessionMirror, run_job

# The limb clip's legs carry one texture: the middle points of the two legs (6 and 8)
# are one look-alike group. The second drag is a user's small nudge after reopening.
DRAGGED, OTHER, NUDGE = 6, 8, 33


@pytest.fixture(scope="module")
def edited():
    """The limb clip tracked, then both legs' middle points dragged once (as saved)."""
    scene = limb_clip(320, 240, n_frames=48, speed=2.0)
    video = ArrayVideo(scene.frames)
    s = TrackerSession(video)
    for i, xy in enumerate(scene.tracks[0]):
        s.add_point(i, {0: (float(xy[0]), float(xy[1]))})
    s.solve()
    for pid, frame in ((DRAGGED, 27), (OTHER, 40)):
        s.set_keyframe(pid, frame, *map(float, scene.tracks[frame, pid]))
        s.solve()
    keys = {i: s.keyframes(i) for i in range(len(scene.tracks[0]))}
    saved = {i: s.track(i) for i in keys}
    nudge = tuple(map(float, scene.tracks[NUDGE, DRAGGED] + [0.5, 0.0]))
    return video, keys, saved, nudge


def _reopened(edited, adopt=None, provisional=False):
    video, keys, saved, nudge = edited
    s = TrackerSession(video)
    for pid, k in keys.items():
        s.add_point(pid, k)
        if adopt is not None:
            s.adopt(pid, *adopt(pid))
    s.set_keyframe(DRAGGED, NUDGE, *nudge)
    solved = s.solve(point_ids=[DRAGGED], provisional=provisional)
    assert OTHER in solved  # the look-alike group was solved again
    return s


def test_a_reopened_drag_leaves_the_adopted_look_alike_exactly_as_it_was(edited):
    saved = edited[2]
    s = _reopened(edited, lambda pid: (saved[pid].positions, saved[pid].visible))
    np.testing.assert_array_equal(s.track(OTHER).positions, saved[OTHER].positions)
    np.testing.assert_array_equal(s.track(OTHER).visible, saved[OTHER].visible)
    np.testing.assert_allclose(s.track(DRAGGED).positions[NUDGE], edited[3])


def test_without_the_adopted_tracks_the_reopened_drag_moves_the_look_alike(edited):
    # The effect adopting stops: this session's candidates were found against the final
    # keyframes, not in the order the edits came, and the group's re-solve differs.
    saved = edited[2]
    s = _reopened(edited)
    moved = np.linalg.norm(s.track(OTHER).positions - saved[OTHER].positions, axis=1)
    assert (moved > 0.01).sum() >= 10


def test_an_adopted_track_the_drag_runs_into_is_solved_again(edited):
    # The other leg's point shown on the dragged point's own part: the drag's new path
    # runs into it, so the group's joint solution (Eq. 2) decides it again.
    saved = edited[2]
    on_dragged = (saved[DRAGGED].positions, saved[DRAGGED].visible)
    s = _reopened(edited, lambda pid: on_dragged if pid == OTHER else
                  (saved[pid].positions, saved[pid].visible), provisional=True)
    assert not np.array_equal(s.track(OTHER).positions, on_dragged[0])
    # A live preview's solve: it stays the track given for its keyframes (a drag passes
    # over points and leaves them) ...
    given = given_for(s._points[OTHER], s.keyframes(OTHER))
    np.testing.assert_array_equal(given.track.positions, on_dragged[0])
    # ... the released drag's solve gives it the new one, which the user is shown.
    s.set_keyframe(DRAGGED, NUDGE, *edited[3])
    s.solve(point_ids=[DRAGGED])
    given = given_for(s._points[OTHER], s.keyframes(OTHER))
    np.testing.assert_array_equal(given.track.positions, s.track(OTHER).positions)
    assert not np.array_equal(given.track.positions, on_dragged[0])


def test_a_path_that_passes_by_on_one_frame_does_not_run_into_it(edited):
    # The other point shown where the drag's new path is on one frame: a pass, not the
    # same trajectory (Eq. 2's alternatives share at most max_overlap_fraction).
    saved = edited[2]
    first = _reopened(edited, lambda pid: (saved[pid].positions, saved[pid].visible))
    path = first.track(DRAGGED)
    frame = int(np.flatnonzero(first._points[DRAGGED].verified
                               & saved[OTHER].visible)[-1])
    passing = saved[OTHER].positions.copy()
    passing[frame] = path.positions[frame]
    s = _reopened(edited, lambda pid: (passing, saved[pid].visible) if pid == OTHER else
                  (saved[pid].positions, saved[pid].visible))
    np.testing.assert_array_equal(s.track(DRAGGED).positions[frame], path.positions[frame])
    np.testing.assert_array_equal(s.track(OTHER).positions, passing)


def test_a_keyframe_added_after_adopting_gets_a_track_of_its_own(edited):
    video, keys, saved, _ = edited
    s = TrackerSession(video)
    for pid, k in keys.items():
        s.add_point(pid, k)
        s.adopt(pid, saved[pid].positions, saved[pid].visible)
    assert s.dirty == set()  # adopted tracks are up to date for their keyframes
    target = (float(saved[OTHER].positions[20, 0] + 6.0), float(saved[OTHER].positions[20, 1]))
    s.set_keyframe(OTHER, 20, *target)
    s.solve()
    np.testing.assert_allclose(s.track(OTHER).positions[20], target)
    # The adopted track was given for the keyframes before: the drag is solved afresh.
    assert not np.allclose(s.track(OTHER).positions, saved[OTHER].positions)


def test_a_track_that_does_not_fit_is_refused_and_nothing_changes(edited):
    video, keys, saved, _ = edited
    s = TrackerSession(video)
    s.add_point(OTHER, keys[OTHER])
    with pytest.raises(TrackingError, match="48 positions"):
        s.adopt(OTHER, saved[OTHER].positions[:-1], saved[OTHER].visible[:-1])
    bad = saved[OTHER].positions.copy()
    bad[5] = np.nan
    with pytest.raises(TrackingError, match="not numbers"):
        s.adopt(OTHER, bad, saved[OTHER].visible)
    with pytest.raises(TrackingError, match="point 99"):
        s.adopt(99, saved[OTHER].positions, saved[OTHER].visible)
    assert s.track(OTHER) is None and s.dirty == {OTHER}


def test_a_new_tracking_session_in_the_app_keeps_the_tracks_it_is_shown(edited):
    # The helper process starts a new session after a reopened project (or a restart):
    # the drag's job carries the shown tracks, and the untouched look-alike comes back
    # exactly as shown.
    video, keys, saved, nudge = edited
    wanted = {pid: dict(k) for pid, k in keys.items()}
    wanted[DRAGGED][NUDGE] = nudge
    shown = {pid: (t.positions, t.visible, keys[pid]) for pid, t in saved.items()}
    delivered = []
    run_job(SessionMirror(video), wanted, [DRAGGED], lambda d, t: None, delivered.append,
            lambda: False, shown)
    assert OTHER in delivered[0]
    np.testing.assert_array_equal(delivered[0][OTHER].positions, saved[OTHER].positions)
    np.testing.assert_array_equal(delivered[0][OTHER].visible, saved[OTHER].visible)


def test_the_app_session_adopts_only_points_new_to_it_and_skips_tracks_that_do_not_fit(
        edited):
    video, keys, saved, nudge = edited
    wanted = {pid: dict(k) for pid, k in keys.items()}
    bad = saved[OTHER].positions.copy()
    bad[3] = np.nan
    shown = {pid: (t.positions, t.visible, keys[pid]) for pid, t in saved.items()}
    shown[OTHER] = (bad, saved[OTHER].visible, keys[OTHER])  # not numbers: not adopted
    shown[0] = (saved[0].positions[:-1], saved[0].visible[:-1], keys[0])  # a frame short
    mirror = SessionMirror(video)
    delivered = []
    run_job(mirror, wanted, [DRAGGED], lambda d, t: None, delivered.append, lambda: False,
            shown)
    s = mirror.session
    assert given_for(s._points[OTHER], keys[OTHER]) is not None  # its own, solved here
    assert not np.isnan(s.track(OTHER).positions).any()
    np.testing.assert_array_equal(s.track(3).positions, saved[3].positions)  # adopted
    assert s.track(0) is None  # the short one was not, and no solve was asked of it
    # A point the session knows already is not adopted again: what it made stands.
    own = s.track(3).positions.copy()
    shown[3] = (saved[3].positions + 5.0, saved[3].visible, keys[3])
    run_job(mirror, wanted, [DRAGGED], lambda d, t: None, delivered.append, lambda: False,
            shown)
    np.testing.assert_array_equal(s.track(3).positions, own)


def _nudge_other(run, keys, saved):
    """Undo the drag (its keyframe gone), then nudge the other leg's point."""
    wanted = {pid: dict(k) for pid, k in keys.items()}
    x, y = saved[OTHER].positions[30]
    wanted[OTHER][30] = (float(x) + 0.5, float(y))
    return run(wanted, [OTHER])


def test_after_reopening_an_undone_drag_brings_back_the_saved_track(edited):
    # The app's jobs: the drag's live preview (with the dragged point's track, made for
    # its keyframes before the drag), the released drag, then its undo and a nudge of
    # the other leg. The dragged point comes back exactly as saved.
    video, keys, saved, nudge = edited
    mirror = SessionMirror(video)
    shown = {pid: (t.positions, t.visible, keys[pid]) for pid, t in saved.items()}

    def run(wanted, asked, provisional=False, shown=shown):
        out = []
        run_job(mirror, wanted, asked, lambda d, t: None, out.append, lambda: False,
                shown, provisional)
        return out[0]

    preview = {pid: dict(k) for pid, k in keys.items()}
    preview[DRAGGED][NUDGE] = (nudge[0] + 3.0, nudge[1])
    run(preview, [DRAGGED], provisional=True)
    released = {pid: dict(k) for pid, k in keys.items()}
    released[DRAGGED][NUDGE] = nudge
    run(released, [DRAGGED], shown={p: v for p, v in shown.items() if p != DRAGGED})
    assert not np.array_equal(mirror.session.track(DRAGGED).positions,
                              saved[DRAGGED].positions)
    _nudge_other(run, keys, saved)
    np.testing.assert_array_equal(mirror.session.track(DRAGGED).positions,
                                  saved[DRAGGED].positions)


def test_a_long_dragged_preview_does_not_push_out_the_track_an_undo_brings_back(edited):
    video, keys, saved, nudge = edited
    s = TrackerSession(video)
    for pid, k in keys.items():
        s.add_point(pid, k)
    s.solve()
    before = s.track(DRAGGED)
    for step in range(12):  # more passing positions than paths are remembered
        s.set_keyframe(DRAGGED, NUDGE, nudge[0] + 0.4 * step, nudge[1])
        s.solve(point_ids=[DRAGGED], provisional=True)
    s.set_keyframe(DRAGGED, NUDGE, *nudge)
    s.solve(point_ids=[DRAGGED])
    s.remove_keyframe(DRAGGED, NUDGE)  # the undo
    x, y = saved[OTHER].positions[30]
    s.set_keyframe(OTHER, 30, float(x) + 0.5, float(y))
    s.solve(point_ids=[OTHER])
    np.testing.assert_array_equal(s.track(DRAGGED).positions, before.positions)
    np.testing.assert_array_equal(s.track(DRAGGED).visible, before.visible)


def test_a_new_point_with_a_deleted_ones_id_is_tracked_afresh():
    # The last point deleted and a new one added (it takes the same id) before the next
    # job: the app's session must not track the new one against the old one's looks.
    scene = limb_clip(320, 240, n_frames=48, speed=1.0)
    video = ArrayVideo(scene.frames)
    keys = {i: {0: tuple(map(float, xy))} for i, xy in enumerate(scene.tracks[0])}
    serials = {i: 100 + i for i in keys}
    mirror = SessionMirror(video)
    run_job(mirror, keys, list(keys), lambda d, t: None, lambda t: None, lambda: False,
            None, False, serials)
    body = 2
    new = dict(keys)
    new[9] = {10: tuple(map(float, scene.tracks[10, body]))}
    got = {}
    run_job(mirror, new, [9], lambda d, t: None, got.update, lambda: False, None, False,
            {**serials, 9: 999})
    err = np.linalg.norm(got[9].positions - scene.tracks[:, body], axis=1)
    assert np.median(err) < 1.0  # with the old point's candidates: 10.5 px
    # The same id with the same serial is the same point: its keyframes are synced.
    point = mirror.session._points[9]
    again = {}
    moved = {**new, 9: {**new[9], 20: tuple(map(float, scene.tracks[20, body] + [1.0, 0.0]))}}
    run_job(mirror, moved, [9], lambda d, t: None, again.update, lambda: False, None, False,
            {**serials, 9: 999})
    assert mirror.session.keyframes(9) == moved[9]
    assert mirror.session._points[9] is point  # its candidates kept, not made again
