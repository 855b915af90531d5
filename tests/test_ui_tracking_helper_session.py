"""A new document gets a new tracker session in the helper process, even on the same
video file: the helper is told the video again, and starts its session afresh."""

from __future__ import annotations

import io

from livesketch.ui import tracking_runner
from livesketch.ui.tracking_jobs import read_message, serve, write_message


class _FakeHelper:
    def __init__(self) -> None:
        self.sent = []
        self.video_path = None
        self.video_generation = -1

    def alive(self) -> bool:
        return True

    def send(self, message) -> bool:
        self.sent.append(message)
        return True

    def stop(self) -> None:
        pass


def test_the_video_is_sent_again_for_a_new_document_on_the_same_file(qtbot, monkeypatch):
    monkeypatch.setattr(tracking_runner, "_Helper", _FakeHelper)
    runner = tracking_runner.TrackingRunner(prewarm=False)
    try:
        helper = runner._ensure_helper("/clip.mp4", 1)
        runner._ensure_helper("/clip.mp4", 1)  # the same document: nothing to say
        runner._ensure_helper("/clip.mp4", 2)  # reopened: a new session there
        runner._ensure_helper("/other.mp4", 2)
        assert helper.sent == [("video", "/clip.mp4"), ("video", "/clip.mp4"),
                               ("video", "/other.mp4")]
    finally:
        runner.shutdown()


def test_the_helper_starts_a_new_session_at_each_video_message(tmp_path, monkeypatch):
    made = []

    class _Mirror:
        def __init__(self, video) -> None:
            made.append(self)

    def fake_run_job(mirror, keyframes, point_ids, progress, deliver, cancelled, shown,
                     provisional, serials):
        deliver({})

    from livesketch.ui import tracking_jobs

    monkeypatch.setattr(tracking_jobs, "SessionMirror", _Mirror)
    monkeypatch.setattr(tracking_jobs, "run_job", fake_run_job)
    monkeypatch.setattr("livesketch.io.video.open_video", lambda path, **kw: object())
    inbox = io.BytesIO()
    for message in (("video", "/clip.mp4"), ("job", 1, {}, [], {}, False, {}),
                    ("job", 2, {}, [], {}, True, {}), ("video", "/clip.mp4"),
                    ("job", 3, {}, [], {}, False, {}), ("quit",)):
        write_message(inbox, message)
    inbox.seek(0)
    outbox = io.BytesIO()
    serve(inbox, outbox)
    outbox.seek(0)
    finished = []
    while (message := read_message(outbox)) is not None:
        if message[0] == "finished":
            finished.append(message[1:3])
    assert finished == [(1, "done"), (2, "done"), (3, "done")]
    assert len(made) == 2  # one session for jobs 1 and 2, a new one for job 3
