"""A drag re-solves the dragged point's look-alike group (Eq. 2); the members it did not
touch, whose chosen paths come out the same, keep their tracks exactly
(``TrackerParams.keep_untouched``)."""

import numpy as np
import pytest

from livesketch.io.video import ArrayVideo
from livesketch.tracking import TrackerParams, TrackerSession
from livesketch.tracking.synthetic import limb_clip

# The limb clip's legs carry one texture: the middle points of the two legs (6 and 8)
# are one look-alike group, and so are the tips (7 and 9).
DRAGGED, OTHER, FRAME = 6, 8, 27


@pytest.fixture(scope="module")
def limbs():
    return limb_clip(320, 240, n_frames=48, speed=2.0)


def _drag_and_compare(limbs, **params):
    s = TrackerSession(ArrayVideo(limbs.frames), TrackerParams(**params))
    for i, xy in enumerate(limbs.tracks[0]):
        s.add_point(i, {0: (float(xy[0]), float(xy[1]))})
    s.solve()
    assert [DRAGGED, OTHER] in s._groups({i: s.keyframes(i) for i in range(len(limbs.tracks[0]))})
    before = s.track(OTHER)
    s.set_keyframe(DRAGGED, FRAME, *map(float, limbs.tracks[FRAME, DRAGGED]))
    solved = s.solve()
    assert OTHER in solved  # its group was solved again
    return s, before, s.track(OTHER)


def test_the_other_look_alike_keeps_its_track_when_its_path_stays(limbs):
    s, before, after = _drag_and_compare(limbs)
    np.testing.assert_array_equal(after.positions, before.positions)
    np.testing.assert_array_equal(after.visible, before.visible)
    # The dragged point itself took the drag.
    np.testing.assert_allclose(s.track(DRAGGED).positions[FRAME], limbs.tracks[FRAME, DRAGGED])


def test_without_it_the_check_and_fill_move_the_untouched_point(limbs):
    # The same drag re-checks and re-fills the other leg against the new track of the
    # dragged one: its path is the same, yet frames move (the effect the switch stops).
    _, before, after = _drag_and_compare(limbs, keep_untouched=False)
    moved = np.linalg.norm(after.positions - before.positions, axis=1) > 0.01
    assert moved.sum() >= 10


# Nine of BADJA's dog joints, as a user would place them: head, neck, paws, tail. The
# nose, the right ear, the left hind paw and the tail tip come out one look-alike group.
DOG_JOINTS = ["nose", "right_ear", "neck_lower", "upper_right_3", "upper_left_3",
              "lower_right_3", "lower_left_3", "tail_0", "tail_6"]


def _dog_session(shared_data):
    import json

    from livesketch.io.video import open_video

    labels = json.loads((shared_data / "joints" / "dog.json").read_text())
    gt = np.asarray(labels["points_xy"], dtype=float)
    seen = np.asarray(labels["visible"], dtype=bool)
    s = TrackerSession(open_video(shared_data / "videos" / "dog.mp4"))
    for i, name in enumerate(DOG_JOINTS):
        j = labels["joint_names"].index(name)
        k = int(np.flatnonzero(seen[:, j])[0])
        s.add_point(i, {int(labels["frames"][k]): (float(gt[k, j, 0]), float(gt[k, j, 1]))})
    s.solve()
    paw = DOG_JOINTS.index("lower_left_3")
    j = labels["joint_names"].index("lower_left_3")
    k = labels["frames"].index(55)
    return s, paw, np.asarray(gt[k, j])


@pytest.mark.parametrize(("memory", "given"), [(8, True), (1, True), (0, True), (1, False)])
def test_a_drag_with_live_previews_leaves_the_untouched_points_as_they_were(
        shared_data, monkeypatch, memory, given):
    """The app's live preview solves the group at each position the drag passes; a
    member's path changes on the way and comes back. The member comes back to exactly
    the track it had: by its remembered path, or (with fewer paths remembered, none at
    all) as the track it was given for its keyframes, which the drag never ran into.
    Without either, the nose moved (with one path remembered and no given track)."""
    import livesketch.tracking.session as session_module

    monkeypatch.setattr(session_module, "CHECKED_PATHS", memory)
    if not given:
        import livesketch.tracking.session_keep as keep_module

        monkeypatch.setattr(keep_module, "given_for", lambda pt, keyframes: None)
    s, paw, target = _dog_session(shared_data)
    before = {i: s.track(i) for i in range(len(DOG_JOINTS))}
    start = s.track(paw).positions[55].copy()
    for step in range(1, 7):  # the preview solves during the drag
        xy = start + (target - start) * step / 6 + [0.37, 0.0]
        s.set_keyframe(paw, 55, float(xy[0]), float(xy[1]))
        s.solve(point_ids=[paw])
    s.set_keyframe(paw, 55, float(target[0]), float(target[1]))
    s.solve(point_ids=[paw])
    moved = [DOG_JOINTS[i] for i in range(len(DOG_JOINTS)) if i != paw and not (
        np.array_equal(s.track(i).positions, before[i].positions)
        and np.array_equal(s.track(i).visible, before[i].visible))]
    np.testing.assert_allclose(s.track(paw).positions[55], target)
    if not given:
        assert "nose" in moved
        return
    assert moved == []
    if memory == 8:
        # What the point's fill and votes are taken from agrees with its track: the
        # frames verified and voting when that track was made.
        for i in range(len(DOG_JOINTS)):
            pt = s._points[i]
            made = [e for e in pt.checked_paths
                    if np.array_equal(e.track.positions, s.track(i).positions)
                    and np.array_equal(e.track.visible, s.track(i).visible)]
            assert made, DOG_JOINTS[i]
            np.testing.assert_array_equal(pt.verified, made[-1].verified)
            np.testing.assert_array_equal(pt.voter_frames, made[-1].voter_frames)
