"""The app's tracking job gives the tracks ``livesketch track`` gives (one joint solve)."""

from __future__ import annotations

import numpy as np
from conftest import shared_data_or_skip

from livesketch.io.video import open_video
from livesketch.tracking import TrackerSession
from livesketch.ui.tracking_jobs import SessionMirror, run_job

# Seven clicks of the user test on the cat (ears, face, body, paws): solved one after
# another, as the app did, their tracks were up to 105 px from the command line's.
CAT = [(118, 160), (185, 140), (150, 222), (150, 290), (120, 360), (180, 410), (225, 300)]


def test_the_apps_track_all_equals_one_solve_of_every_point():
    path = shared_data_or_skip("videos", "cat.mp4")
    keys = {i: {0: (float(x), float(y))} for i, (x, y) in enumerate(CAT)}
    with open_video(path) as video:
        session = TrackerSession(video)
        for pid, k in keys.items():
            session.add_point(pid, k)
        direct = session.solve()
        delivered = []
        run_job(SessionMirror(video), keys, sorted(keys), lambda d, t: None,
                delivered.append, lambda: False)
    assert len(delivered) == 1 and sorted(delivered[0]) == sorted(keys)
    for pid in keys:
        np.testing.assert_array_equal(delivered[0][pid].positions, direct[pid].positions)
        np.testing.assert_array_equal(delivered[0][pid].visible, direct[pid].visible)
