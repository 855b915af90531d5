"""Two look-alikes that meet and turn back keep their identities
(``synthetic.bounce_clip``, ``TrackerParams.crossing_by_looks``)."""

import numpy as np
import pytest

from livesketch.io.video import ArrayVideo
from livesketch.tracking import TrackerParams, TrackerSession
from livesketch.tracking.synthetic import _disc_radius, bounce_clip


def test_the_discs_go_to_the_meeting_and_back_the_same_way():
    sc = bounce_clip(192, 144, n_frames=21, gap=1.0)
    r = _disc_radius(192, 144)
    np.testing.assert_allclose(sc.tracks, sc.tracks[::-1])  # back the way they came
    gap = np.linalg.norm(sc.tracks[:, 0] - sc.tracks[:, 1], axis=1)
    assert gap[10] == pytest.approx(r) and np.all(np.diff(gap[:11]) < 0)
    np.testing.assert_allclose(sc.tracks[0], [[48.0, 64.8], [144.0, 64.8]])
    # The first disc is hidden where the second covers its centre, and only there.
    np.testing.assert_array_equal(sc.visible[:, 0], gap > 2 * r - 4)
    assert sc.visible[:, 1].all()


def _ends_on_own_disc(params, size=(320, 240), gap=1.0):
    sc = bounce_clip(*size, n_frames=36, gap=gap)
    s = TrackerSession(ArrayVideo(sc.frames), params)
    for i, xy in enumerate(sc.tracks[0]):
        s.add_point(i, {0: (float(xy[0]), float(xy[1]))})
    s.solve()
    end = np.array([s.track(i).positions[-1] for i in range(2)])
    own = np.linalg.norm(end - sc.tracks[-1], axis=1)
    other = np.linalg.norm(end - sc.tracks[-1, ::-1], axis=1)
    return own, other


def test_a_bounce_keeps_each_point_on_its_own_disc():
    own, other = _ends_on_own_disc(TrackerParams())
    assert np.all(own < 3.0) and np.all(other > 50.0)


def test_without_the_looks_the_crossing_check_swaps_them():
    # The motion alone reads the meeting as a crossing (the smaller change of velocity).
    own, other = _ends_on_own_disc(TrackerParams(crossing_by_looks=False))
    assert np.all(other < 3.0)


def test_tails_that_lag_their_discs_are_judged_by_the_disc_they_are_on():
    # At 192x144 with the centres half a radius apart at the meeting both tracks skip
    # it and lag their discs by 5 px of an 8 px radius after it: read at the tracks'
    # own positions, the exchanged tails looked better on every frame, and swapped.
    own, other = _ends_on_own_disc(TrackerParams(), size=(192, 144), gap=0.5)
    assert np.all(own < 3.0) and np.all(other > 50.0)
